//! Seeded lateral track (or roller) alignment irregularity and the speed programme.

use crate::FieldError;
use crate::error::check_range;
use serde::{Deserialize, Serialize};

/// Specification of a lateral alignment irregularity y_t(s): a sum of `components` cosines with
/// wavelengths log-spaced over [`wavelength_min_m`, `wavelength_max_m`], equal amplitudes
/// chosen so that the RMS is `rms_m`, and phases drawn from a SplitMix64 generator seeded by
/// `seed` (deterministic: same seed, same track).
///
/// [`wavelength_min_m`]: IrregularitySpec::wavelength_min_m
/// [`wavelength_max_m`]: IrregularitySpec::wavelength_max_m
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrregularitySpec {
    /// RMS lateral alignment, m. Default 1e-3.
    pub rms_m: f64,
    /// Shortest wavelength, m. Default 3.
    pub wavelength_min_m: f64,
    /// Longest wavelength, m. Default 30.
    pub wavelength_max_m: f64,
    /// Number of harmonic components (1…1000). Default 32.
    pub components: u32,
    /// RNG seed for the phases. Default 1.
    pub seed: u64,
    /// Track position at which the run starts, m: the run sees y_t(s + start_m), so a run
    /// that starts where another ended with the same seed continues on the same track.
    /// Default 0.
    #[serde(default)]
    pub start_m: f64,
}

impl Default for IrregularitySpec {
    fn default() -> Self {
        Self {
            rms_m: 1e-3,
            wavelength_min_m: 3.0,
            wavelength_max_m: 30.0,
            components: 32,
            seed: 1,
            start_m: 0.0,
        }
    }
}

impl IrregularitySpec {
    /// Check every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("rms_m", self.rms_m, 0.0, 0.1, "m")?;
        check_range("wavelength_min_m", self.wavelength_min_m, 1e-3, 1e4, "m")?;
        check_range(
            "wavelength_max_m",
            self.wavelength_max_m,
            self.wavelength_min_m,
            1e4,
            "m",
        )?;
        check_range("start_m", self.start_m, -1e12, 1e12, "m")?;
        if self.components == 0 || self.components > 1000 {
            return Err(FieldError::new(
                "components",
                format!("must be 1…1000, got {}", self.components),
            ));
        }
        Ok(())
    }
}

/// A built irregularity: wavenumbers, phases and amplitude (allocated once), and optionally a
/// table of it over a stretch ([`TrackIrregularity::tabulate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackIrregularity {
    wavenumbers: Vec<f64>,
    phases: Vec<f64>,
    amplitude_m: f64,
    start_m: f64,
    table: Option<Table>,
}

/// y_t, y_t′ and y_t″ at nodes `ds_m` apart from run distance `s0_m`.
#[derive(Debug, Clone, PartialEq)]
struct Table {
    s0_m: f64,
    ds_m: f64,
    nodes: Vec<[f64; 3]>,
}

/// Nodes per shortest wavelength of a [`TrackIrregularity::tabulate`] table: k·Δs = 2π/64, so
/// the cubic Hermite interpolant's error is at most (kΔs)⁴/384 = 2.4e-7 of the amplitude sum,
/// in y_t and in its slope alike.
pub const TABLE_NODES_PER_WAVELENGTH: f64 = 64.0;

/// Largest number of nodes [`TrackIrregularity::tabulate`] builds (beyond it, the sum is kept).
pub const MAX_TABLE_NODES: usize = 1_000_000;

/// SplitMix64 (Steele, Lea & Flood 2014): a small, well-mixed deterministic generator.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl TrackIrregularity {
    /// Build from a validated spec.
    pub fn new(spec: &IrregularitySpec) -> Result<Self, FieldError> {
        spec.validate()?;
        let n = spec.components as usize;
        let mut state = spec.seed;
        let mut wavenumbers = Vec::with_capacity(n);
        let mut phases = Vec::with_capacity(n);
        let (l0, l1) = (spec.wavelength_min_m.ln(), spec.wavelength_max_m.ln());
        for i in 0..n {
            let f = if n == 1 { 0.0 } else { i as f64 / (n - 1) as f64 };
            let wl = (l0 + f * (l1 - l0)).exp();
            wavenumbers.push(2.0 * std::f64::consts::PI / wl);
            let u = (splitmix64(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
            phases.push(2.0 * std::f64::consts::PI * u);
        }
        Ok(Self {
            wavenumbers,
            phases,
            amplitude_m: spec.rms_m * (2.0 / n as f64).sqrt(),
            start_m: spec.start_m,
            table: None,
        })
    }

    /// Tabulate y_t, y_t′ and y_t″ over run distances `s_lo_m` … `s_hi_m` (m) at
    /// [`TABLE_NODES_PER_WAVELENGTH`] nodes per shortest wavelength, so that [`Self::eval`]
    /// reads two cubic Hermite interpolants there instead of summing every component (a
    /// simulation evaluates the alignment six times per step and wheelset). Outside the stretch,
    /// or when it would need more than [`MAX_TABLE_NODES`] nodes, the sum is kept.
    pub fn tabulate(&mut self, s_lo_m: f64, s_hi_m: f64) {
        let k_max = self.wavenumbers.iter().fold(0.0f64, |m, &k| m.max(k));
        let ds_m = std::f64::consts::TAU / k_max / TABLE_NODES_PER_WAVELENGTH;
        let n = ((s_hi_m - s_lo_m) / ds_m).ceil() + 1.0;
        if !(n.is_finite() && n >= 2.0 && n <= MAX_TABLE_NODES as f64) {
            self.table = None;
            return;
        }
        let nodes = (0..n as usize)
            .map(|i| self.sum(s_lo_m + i as f64 * ds_m))
            .collect();
        self.table = Some(Table {
            s0_m: s_lo_m,
            ds_m,
            nodes,
        });
    }

    /// y_t, y_t′ and y_t″ at run distance `s_m` from the sum of the components.
    fn sum(&self, s_m: f64) -> [f64; 3] {
        let s_m = s_m + self.start_m;
        let (mut y, mut dy, mut d2y) = (0.0, 0.0, 0.0);
        for (k, p) in self.wavenumbers.iter().zip(&self.phases) {
            let (sn, cs) = (k * s_m + p).sin_cos();
            y += cs;
            dy -= k * sn;
            d2y -= k * k * cs;
        }
        let a = self.amplitude_m;
        [a * y, a * dy, a * d2y]
    }

    /// Lateral alignment y_t (m) and its slope dy_t/ds (rad) at run distance `s_m` (track
    /// position `s_m` + [`IrregularitySpec::start_m`]).
    pub fn eval(&self, s_m: f64) -> (f64, f64) {
        if let Some(t) = &self.table {
            let u = (s_m - t.s0_m) / t.ds_m;
            if u >= 0.0 && u < (t.nodes.len() - 1) as f64 {
                let i = u as usize;
                let (a, b) = (t.nodes[i], t.nodes[i + 1]);
                let [h00, h10, h01, h11] = crate::profile::ops::hermite_basis(u - i as f64);
                let h = t.ds_m;
                return (
                    h00 * a[0] + h10 * h * a[1] + h01 * b[0] + h11 * h * b[1],
                    h00 * a[1] + h10 * h * a[2] + h01 * b[1] + h11 * h * b[2],
                );
            }
        }
        let [y, dy, _] = self.sum(s_m);
        (y, dy)
    }
}

/// Forward speed (track) or roller surface speed (rig) against time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum SpeedProgram {
    /// Constant speed, m/s.
    Constant {
        /// Speed, m/s.
        speed_m_s: f64,
    },
    /// Linear change from `initial_m_s` to `final_m_s` over `duration_s`, constant after.
    Ramp {
        /// Speed at t = 0, m/s.
        initial_m_s: f64,
        /// Speed from t = duration on, m/s.
        final_m_s: f64,
        /// Ramp duration, s.
        duration_s: f64,
    },
}

impl SpeedProgram {
    /// Check the speeds (0.001…1000 m/s) and the duration.
    pub fn validate(&self) -> Result<(), FieldError> {
        match *self {
            SpeedProgram::Constant { speed_m_s } => {
                check_range("speed_m_s", speed_m_s, 1e-3, 1e3, "m/s")?;
            }
            SpeedProgram::Ramp {
                initial_m_s,
                final_m_s,
                duration_s,
            } => {
                check_range("initial_m_s", initial_m_s, 1e-3, 1e3, "m/s")?;
                check_range("final_m_s", final_m_s, 1e-3, 1e3, "m/s")?;
                check_range("duration_s", duration_s, 1e-6, 1e7, "s")?;
            }
        }
        Ok(())
    }

    /// Speed at time `t` (s), m/s.
    pub fn speed(&self, t: f64) -> f64 {
        match *self {
            SpeedProgram::Constant { speed_m_s } => speed_m_s,
            SpeedProgram::Ramp {
                initial_m_s,
                final_m_s,
                duration_s,
            } => {
                if t >= duration_s {
                    final_m_s
                } else {
                    initial_m_s + (final_m_s - initial_m_s) * t.max(0.0) / duration_s
                }
            }
        }
    }

    /// Distance travelled from t = 0 to `t`, m.
    pub fn distance(&self, t: f64) -> f64 {
        match *self {
            SpeedProgram::Constant { speed_m_s } => speed_m_s * t,
            SpeedProgram::Ramp {
                initial_m_s,
                final_m_s,
                duration_s,
            } => {
                let tr = t.clamp(0.0, duration_s);
                let d = initial_m_s * tr + 0.5 * (final_m_s - initial_m_s) * tr * tr / duration_s;
                d + final_m_s * (t - duration_s).max(0.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The RMS over a long stretch approaches the requested RMS (equal-amplitude cosines with
    /// incommensurate wavelengths: mean square = N·A²/2), and the slope is the derivative.
    #[test]
    fn irregularity_rms_and_slope() {
        let spec = IrregularitySpec::default();
        let ir = TrackIrregularity::new(&spec).unwrap();
        let n = 200_000;
        let ds = 0.05;
        let ms: f64 = (0..n).map(|i| ir.eval(i as f64 * ds).0.powi(2)).sum::<f64>() / n as f64;
        assert!((ms.sqrt() / spec.rms_m - 1.0).abs() < 0.05, "rms {}", ms.sqrt());
        let h = 1e-5;
        for s in [0.0, 3.3, 17.0, 123.4] {
            let fd = (ir.eval(s + h).0 - ir.eval(s - h).0) / (2.0 * h);
            assert!((fd - ir.eval(s).1).abs() < 1e-6 * (1.0 + fd.abs()));
        }
        let other = TrackIrregularity::new(&IrregularitySpec { seed: 2, ..spec }).unwrap();
        assert_ne!(ir.eval(5.0), other.eval(5.0));
        assert_eq!(
            IrregularitySpec {
                components: 0,
                ..spec
            }
            .validate()
            .unwrap_err()
            .field,
            "components"
        );
    }

    /// The table reads what the sum gives: within (kΔs)⁴/384 = 2.4e-7 of the amplitude sum
    /// N·A (the cubic Hermite interpolant's bound at 64 nodes per shortest wavelength), exactly
    /// at its nodes, and bit for bit the sum outside its stretch.
    #[test]
    fn a_tabulated_irregularity_reads_the_sum() {
        let spec = IrregularitySpec {
            start_m: 12_345.6,
            ..IrregularitySpec::default()
        };
        let exact = TrackIrregularity::new(&spec).unwrap();
        let mut table = exact.clone();
        table.tabulate(-2.0, 80.0);
        let n = f64::from(spec.components);
        let amp = exact.amplitude_m * n;
        let k_max = 2.0 * std::f64::consts::PI / spec.wavelength_min_m;
        let (mut worst_y, mut worst_dy) = (0.0f64, 0.0f64);
        for i in 0..=20_000 {
            let s = -2.0 + 82.0 * i as f64 / 20_000.0 - 1e-9;
            let (y0, d0) = exact.eval(s);
            let (y1, d1) = table.eval(s);
            worst_y = worst_y.max((y1 - y0).abs() / amp);
            worst_dy = worst_dy.max((d1 - d0).abs() / (amp * k_max));
        }
        assert!(worst_y < 2.4e-7 && worst_dy < 2.4e-7, "{worst_y:e} {worst_dy:e}");
        assert!(worst_y > 0.0, "the table must be read");
        for s in [-2.5, 80.5, 1e4] {
            assert_eq!(table.eval(s), exact.eval(s), "s = {s}");
        }
    }

    /// Distance is the integral of speed (trapezoid rule is exact for a linear ramp).
    #[test]
    fn ramp_distance_is_integral_of_speed() {
        let p = SpeedProgram::Ramp {
            initial_m_s: 40.0,
            final_m_s: 10.0,
            duration_s: 30.0,
        };
        let mut d = 0.0;
        let dt = 0.01;
        for i in 0..5000 {
            let t = i as f64 * dt;
            d += 0.5 * (p.speed(t) + p.speed(t + dt)) * dt;
        }
        assert!((d - p.distance(50.0)).abs() < 1e-9 * d);
        assert_eq!(p.speed(100.0), 10.0);
    }
}
