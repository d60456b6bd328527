//! The creep adapter: [`ContactCreep`] implements the dynamics' [`CreepForceLaw`] with any
//! contact-module [`CreepModel`] (Kalker linear, Shen–Hedrick–Elkins, Polach, FASTSIM),
//! computing the Hertz patch of each contact from its normal load and curvature sums
//! ([`HertzShape`], `contact::hertz`). [`CreepLaw`] names the laws in the API.

use std::cell::{Cell, RefCell};

use serde::{Deserialize, Serialize};

use super::interface::{CreepError, CreepForceLaw, CreepForces, CreepInput, PreparedCreep};
use super::params::VehicleParams;
use crate::FieldError;
use crate::contact::creep::{
    CreepModel, FastsimModel, KalkerLinear, LinearPatch, Polach, PolachParams, ShenHedrickElkins,
};
use crate::contact::fastsim::{FastsimInput, Grid, TractionBound};
use crate::contact::hertz::{Curvatures, Hertz, HertzShape};

/// The contact-module creep laws selectable by name, behind one [`CreepModel`].
#[derive(Debug, Clone)]
pub enum AnyCreepModel {
    /// Kalker's linear theory.
    Linear(KalkerLinear),
    /// Shen–Hedrick–Elkins saturation.
    She(ShenHedrickElkins),
    /// Polach 1999/2005.
    Polach(Polach),
    /// FASTSIM (Kalker 1982).
    Fastsim(Box<FastsimModel>),
}

impl CreepModel for AnyCreepModel {
    fn name(&self) -> &'static str {
        match self {
            AnyCreepModel::Linear(m) => m.name(),
            AnyCreepModel::She(m) => m.name(),
            AnyCreepModel::Polach(m) => m.name(),
            AnyCreepModel::Fastsim(m) => m.name(),
        }
    }
    #[inline]
    fn forces(&mut self, input: &FastsimInput) -> Result<crate::contact::CreepForces, FieldError> {
        match self {
            AnyCreepModel::Linear(m) => m.forces(input),
            AnyCreepModel::She(m) => m.forces(input),
            AnyCreepModel::Polach(m) => m.forces(input),
            AnyCreepModel::Fastsim(m) => m.forces(input),
        }
    }
    fn prepare(&self, input: &FastsimInput) -> Result<Option<LinearPatch>, FieldError> {
        match self {
            AnyCreepModel::Linear(m) => m.prepare(input),
            AnyCreepModel::She(m) => m.prepare(input),
            AnyCreepModel::Polach(m) => m.prepare(input),
            AnyCreepModel::Fastsim(m) => m.prepare(input),
        }
    }
    #[inline]
    fn forces_prepared(
        &mut self,
        input: &FastsimInput,
        prepared: Option<&LinearPatch>,
    ) -> Result<crate::contact::CreepForces, FieldError> {
        match self {
            AnyCreepModel::Linear(m) => m.forces_prepared(input, prepared),
            AnyCreepModel::She(m) => m.forces_prepared(input, prepared),
            AnyCreepModel::Polach(m) => m.forces_prepared(input, prepared),
            AnyCreepModel::Fastsim(m) => m.forces_prepared(input, prepared),
        }
    }
}

/// Creep-law names of the analyses (`--creep`, `"creep"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CreepLaw {
    /// Kalker linear (no saturation).
    Linear,
    /// Shen–Hedrick–Elkins (the paper's "heuristic non-linear creep"). Default.
    #[default]
    She,
    /// Polach (default parameters, the rolling speed set to the vehicle speed).
    Polach,
    /// FASTSIM on a [`FASTSIM_GRID`] grid, parabolic traction bound.
    Fastsim,
}

/// FASTSIM grid used in the dynamics (25 × 25 cells: within ≈ 1 % of 81 × 81 in the totals
/// on CONTACT's example, and ≈ 10 × faster).
pub const FASTSIM_GRID: Grid = Grid { mx: 25, my: 25 };

impl CreepLaw {
    /// Name as in the API.
    pub fn as_str(self) -> &'static str {
        match self {
            CreepLaw::Linear => "linear",
            CreepLaw::She => "she",
            CreepLaw::Polach => "polach",
            CreepLaw::Fastsim => "fastsim",
        }
    }

    /// Parse a name (`linear`, `she`, `polach`, `fastsim`); the error names `creep`.
    pub fn parse(s: &str) -> Result<Self, FieldError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "linear" => Ok(CreepLaw::Linear),
            "she" => Ok(CreepLaw::She),
            "polach" => Ok(CreepLaw::Polach),
            "fastsim" => Ok(CreepLaw::Fastsim),
            other => Err(FieldError::new(
                "creep",
                format!("unknown creep law '{other}'; known: linear, she, polach, fastsim"),
            )),
        }
    }

    /// The model, for a vehicle running at about `speed_m_s` (Polach's slip velocity).
    pub fn model(self, speed_m_s: f64) -> Result<AnyCreepModel, FieldError> {
        Ok(match self {
            CreepLaw::Linear => AnyCreepModel::Linear(KalkerLinear),
            CreepLaw::She => AnyCreepModel::She(ShenHedrickElkins),
            CreepLaw::Polach => AnyCreepModel::Polach(Polach {
                params: PolachParams {
                    speed_m_s: speed_m_s.clamp(1e-3, 1e3),
                    ..PolachParams::default()
                },
            }),
            CreepLaw::Fastsim => AnyCreepModel::Fastsim(Box::new(FastsimModel::new(FASTSIM_GRID)?)),
        })
    }
}

/// Memo of the last exact Hertz solution: the semi-axes at unit load for one set of
/// curvatures (a, b ∝ N^(1/3) at fixed curvatures, Johnson 1985 eq. 4.27), so repeated
/// curvatures (finite-difference Jacobians) cost one cube root.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PatchMemo {
    key: [f64; 2],
    a_unit: f64,
    b_unit: f64,
}

/// How [`ContactCreep`] solves the Hertz problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HertzMode {
    /// [`Hertz::from_curvatures`] at every call (bisection on the ellipse eccentricity with
    /// complete elliptic integrals, ≈ 5 µs), memoised on identical curvatures.
    Exact,
    /// The same solution through its shape functions, tabulated once from
    /// [`Hertz::from_curvatures`] (see [`HertzShape`]); ≈ 1e-10 relative to `Exact`, ≈ 50 ns.
    /// Default.
    #[default]
    Tabulated,
}

/// A contact-module [`CreepModel`] as the dynamics' [`CreepForceLaw`].
///
/// Per call: Hertz ellipse from the normal load and the curvatures in the [`CreepInput`]
/// (wheel: 1/r longitudinally and the table's transverse curvature; rail: 0 longitudinally on
/// track, 1/R_roller on a rig, and its transverse curvature) by [`Hertz::from_curvatures`],
/// then the model on a [`FastsimInput`] with G, ν of the vehicle and the patch's μ
/// ([`CreepInput::friction_coefficient`]). Frames and signs are the
/// same on both sides of the seam (creepages of the wheel relative to the rail, forces of the
/// rail on the wheel in the contact plane, x rolling, y lateral to the left, n into the
/// wheel; both state Kalker's linear law as Fx = −f11ξ, Fy = −f22η − f23φ, Mz = f23η − f33φ),
/// so the mapping is the identity. No allocation per call (the FASTSIM solver is reused).
/// Interior mutability (the solver's scratch, the Hertz memo) makes it `!Sync`: build one
/// per thread.
#[derive(Debug)]
pub struct ContactCreep<M> {
    model: RefCell<M>,
    shear_modulus_pa: f64,
    poisson_ratio: f64,
    bound: TractionBound,
    hertz: HertzMode,
    e_star: f64,
    memo: Cell<Option<PatchMemo>>,
}

impl<M: CreepModel> ContactCreep<M> {
    /// Wrap `model` with the material (G, ν) of `params` (whose μ, the dry one, must be
    /// positive; each call takes its patch's μ from the input).
    pub fn new(model: M, params: &VehicleParams) -> Result<Self, FieldError> {
        params.validate().map_err(|e| e.within("vehicle"))?;
        if params.friction_coefficient <= 0.0 {
            return Err(FieldError::new(
                "vehicle.friction_coefficient",
                "must be positive for a creep law",
            ));
        }
        Ok(Self {
            model: RefCell::new(model),
            shear_modulus_pa: params.shear_modulus_pa,
            poisson_ratio: params.poisson_ratio,
            bound: TractionBound::Parabolic,
            hertz: HertzMode::Tabulated,
            e_star: params.shear_modulus_pa / (1.0 - params.poisson_ratio),
            memo: Cell::new(None),
        })
    }

    /// The same law with Hertz solved by `mode`.
    pub fn with_hertz(mut self, mode: HertzMode) -> Self {
        self.hertz = mode;
        self
    }

    /// The wrapped model's name.
    pub fn name(&self) -> &'static str {
        self.model.borrow().name()
    }

    /// Hertz semi-axes (a rolling, b lateral), m, for the load and curvature sums of `i`.
    pub fn patch(&self, i: &CreepInput) -> Result<(f64, f64), CreepError> {
        let key = [
            i.longitudinal_curvature_sum_per_m,
            i.transverse_curvature_sum_per_m,
        ];
        if self.hertz == HertzMode::Tabulated {
            if let Some(p) = HertzShape::get().patch(0.5 * key[0], 0.5 * key[1], i.normal_load_n, self.e_star)
            {
                return Ok((p.a_m, p.b_m));
            }
            // Degenerate curvatures: the exact solver names the problem.
        }
        let memo = match self.memo.get() {
            Some(m) if m.key == key => m,
            _ => {
                let c = Curvatures {
                    wheel_x: key[0],
                    wheel_y: key[1],
                    rail_x: 0.0,
                    rail_y: 0.0,
                };
                let h = Hertz::from_curvatures(c, 1.0, self.shear_modulus_pa, self.poisson_ratio)
                    .map_err(|e| CreepError(format!("Hertz contact: {e}")))?;
                let m = PatchMemo {
                    key,
                    a_unit: h.a,
                    b_unit: h.b,
                };
                self.memo.set(Some(m));
                m
            }
        };
        let s = i.normal_load_n.cbrt();
        Ok((memo.a_unit * s, memo.b_unit * s))
    }

    fn input(&self, i: &CreepInput) -> Result<FastsimInput, CreepError> {
        let (a, b) = self.patch(i)?;
        Ok(FastsimInput {
            a,
            b,
            normal: i.normal_load_n,
            mu: i.friction_coefficient,
            g_mod: self.shear_modulus_pa,
            nu: self.poisson_ratio,
            xi: i.xi,
            eta: i.eta,
            phi: i.phi_per_m,
            bound: self.bound,
        })
    }
}

impl<M: CreepModel> ContactCreep<M> {
    /// The checks of every call: a finite load and a positive μ.
    fn check(i: &CreepInput) -> Result<(), CreepError> {
        if !(i.normal_load_n.is_finite()) {
            return Err(CreepError(format!(
                "normal load {} N is not finite",
                i.normal_load_n
            )));
        }
        if !(i.friction_coefficient.is_finite() && i.friction_coefficient > 0.0) {
            return Err(CreepError(format!(
                "friction coefficient {} of the patch must be positive",
                i.friction_coefficient
            )));
        }
        Ok(())
    }
}

impl<M: CreepModel> CreepForceLaw for ContactCreep<M> {
    fn creep_forces(&self, i: &CreepInput) -> Result<CreepForces, CreepError> {
        Self::check(i)?;
        if i.normal_load_n <= 0.0 {
            // Wheel lift: no contact, no creep force.
            return Ok(CreepForces::default());
        }
        let fi = self.input(i)?;
        self.model
            .borrow_mut()
            .forces(&fi)
            .map_err(|e| CreepError(e.to_string()))
    }

    /// The Hertz patch and the model's linear coefficients once per patch.
    fn prepare(&self, i: &CreepInput) -> Result<PreparedCreep, CreepError> {
        Self::check(i)?;
        if i.normal_load_n <= 0.0 {
            return Ok(PreparedCreep::unloaded(i));
        }
        let fi = self.input(i)?;
        let linear = self
            .model
            .borrow()
            .prepare(&fi)
            .map_err(|e| CreepError(e.to_string()))?;
        Ok(PreparedCreep {
            input: *i,
            semi_axes_m: Some((fi.a, fi.b)),
            linear,
        })
    }

    fn creep_forces_prepared(&self, p: &PreparedCreep, xi: f64) -> Result<CreepForces, CreepError> {
        let Some((a, b)) = p.semi_axes_m else {
            return Ok(CreepForces::default());
        };
        let i = &p.input;
        let fi = FastsimInput {
            a,
            b,
            normal: i.normal_load_n,
            mu: i.friction_coefficient,
            g_mod: self.shear_modulus_pa,
            nu: self.poisson_ratio,
            xi,
            eta: i.eta,
            phi: i.phi_per_m,
            bound: self.bound,
        };
        self.model
            .borrow_mut()
            .forces_prepared(&fi, p.linear.as_ref())
            .map_err(|e| CreepError(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::kalker;
    use crate::dynamics::LinearCreep;

    fn input(n: f64, xi: f64, eta: f64, phi: f64) -> CreepInput {
        CreepInput {
            normal_load_n: n,
            xi,
            eta,
            phi_per_m: phi,
            // Wheel r = 0.5 m on a rail; tread R −330 mm on a R300 crown.
            longitudinal_curvature_sum_per_m: 1.0 / 0.5,
            transverse_curvature_sum_per_m: 1.0 / 0.3 - 1.0 / 0.33,
            speed_m_s: 30.0,
            friction_coefficient: 0.3,
        }
    }
    /// Kalker's linear theory is the small-creepage limit of every law: with the Hertz patch
    /// (a, b) of the adapter and C_ij = kalker::coefficients(a/b, ν), the dynamics' LinearCreep
    /// with f11 = G c² C11, f22 = G c² C22, f23 = G c³ C23, f33 = G c⁴ C33 (c = √(ab)) must
    /// give the same forces: exactly for KalkerLinear, to O(creepage) for SHE, Polach and
    /// FASTSIM (saturation starts at second order).
    #[test]
    fn adapter_matches_linear_creep_in_the_small_creepage_limit() {
        let p = VehicleParams::full_scale();
        let (g, nu) = (p.shear_modulus_pa, p.poisson_ratio);
        let probe = input(p.wheel_load_n(), 0.0, 0.0, 0.0);
        let lin_adapter = ContactCreep::new(KalkerLinear, &p).unwrap();
        let (a, b) = lin_adapter.patch(&probe).unwrap();
        let k = kalker::coefficients(a / b, nu).unwrap();
        let c = (a * b).sqrt();
        let reference = LinearCreep {
            f11: g * c * c * k.c11,
            f22: g * c * c * k.c22,
            f23: g * c.powi(3) * k.c23,
            f33: g * c.powi(4) * k.c33,
        };
        let laws: Vec<(CreepLaw, f64)> = vec![
            (CreepLaw::Linear, 1e-12),
            (CreepLaw::She, 1e-3),
            (CreepLaw::Polach, 2e-3),
            (CreepLaw::Fastsim, 0.03),
        ];
        for (law, tol) in laws {
            let adapter = ContactCreep::new(law.model(30.0).unwrap(), &p).unwrap();
            for (xi, eta, phi) in [
                (1e-6, 0.0, 0.0),
                (0.0, 1e-6, 0.0),
                (0.0, 0.0, 1e-5),
                (-7e-7, 4e-7, 0.0),
            ] {
                if law == CreepLaw::Polach && xi != 0.0 && eta != 0.0 {
                    // Polach's combined creepage uses one resultant coefficient along (ξ, η)
                    // (Polach 1999), which is Kalker's only for pure creepages.
                    continue;
                }
                let i = input(p.wheel_load_n(), xi, eta, phi);
                let f = adapter.creep_forces(&i).unwrap();
                let r = reference.creep_forces(&i).unwrap();
                let scale = r.fx_n.abs().max(r.fy_n.abs()).max(1e-300);
                let mscale = r.mz_nm.abs().max(c * scale);
                assert!(
                    (f.fx_n - r.fx_n).abs() <= tol * scale,
                    "{law:?} {xi} {eta} {phi}: {f:?} vs {r:?}"
                );
                assert!(
                    (f.fy_n - r.fy_n).abs() <= tol * scale,
                    "{law:?} {xi} {eta} {phi}: {f:?} vs {r:?}"
                );
                if matches!(law, CreepLaw::Linear | CreepLaw::She) {
                    // Polach's Fy spin term is its own; FASTSIM's single spin flexibility L3
                    // matches C23 but not C33 (Kalker 1982), so their Mz differ from linear.
                    assert!(
                        (f.mz_nm - r.mz_nm).abs() <= tol * mscale,
                        "{law:?}: {f:?} vs {r:?}"
                    );
                }
            }
        }
    }

    /// A prepared patch gives every law's forces at any ξ bit for bit as the whole call does
    /// (the free-spin iteration relies on it: its outputs must not depend on the path), and an
    /// unloaded patch none; a ξ out of range is still refused, naming it.
    #[test]
    fn a_prepared_patch_gives_the_same_forces_bit_for_bit() {
        let p = VehicleParams::full_scale();
        for law in [
            CreepLaw::Linear,
            CreepLaw::She,
            CreepLaw::Polach,
            CreepLaw::Fastsim,
        ] {
            let adapter = ContactCreep::new(law.model(30.0).unwrap(), &p).unwrap();
            let base = input(p.wheel_load_n(), 1e-3, -2e-3, 0.4);
            let prepared = adapter.prepare(&base).unwrap();
            for xi in [-0.02, -1e-3, 0.0, 3e-4, 5e-3, 0.05] {
                let whole = adapter.creep_forces(&CreepInput { xi, ..base }).unwrap();
                let part = adapter.creep_forces_prepared(&prepared, xi).unwrap();
                assert_eq!(whole, part, "{law:?} at ξ = {xi}");
            }
            let e = adapter.creep_forces_prepared(&prepared, 20.0).unwrap_err();
            assert!(e.0.contains("xi"), "{law:?}: {e}");
            let lifted = adapter.prepare(&input(0.0, 1e-3, 0.0, 0.0)).unwrap();
            assert_eq!(
                adapter.creep_forces_prepared(&lifted, 1e-3).unwrap(),
                CreepForces::default()
            );
        }
    }

    /// Hertz and creep under the presets' scaling (Johnson 4.27: c ∝ (N·R/E*)^(1/3)). Ideal
    /// similarity (N ×α⁻⁴, R ×α⁻¹, G ×α⁻²): the patch scales as a length and the creep forces
    /// at equal ξ, η (and φ ×α) as forces, ×α⁻⁴. Real rig (N ×α⁻³, G ×1): c ×α^(−4/3) and
    /// the linear creep coefficients G·c²·C ×α^(−8/3) (the paper's §6 scaling imperfection).
    #[test]
    fn presets_scale_the_hertz_patch_and_creep_forces() {
        let full = VehicleParams::full_scale();
        let ideal = VehicleParams::roller_rig_1_5(true);
        let real = VehicleParams::roller_rig_1_5(false);
        let alpha: f64 = 5.0;
        let at = |p: &VehicleParams, scale: f64| {
            let mut i = input(p.wheel_load_n(), 1e-4, -2e-4, 0.05 * scale);
            i.longitudinal_curvature_sum_per_m = scale / 0.5 + scale / 0.9;
            i.transverse_curvature_sum_per_m *= scale;
            i
        };
        let law = |p: &VehicleParams| ContactCreep::new(KalkerLinear, p).unwrap();
        let (af, bf) = law(&full).patch(&at(&full, 1.0)).unwrap();
        let (ai, bi) = law(&ideal).patch(&at(&ideal, alpha)).unwrap();
        let (ar, br) = law(&real).patch(&at(&real, alpha)).unwrap();
        assert!((ai * alpha / af - 1.0).abs() < 1e-9 && (bi * alpha / bf - 1.0).abs() < 1e-9);
        let k = alpha.powf(-4.0 / 3.0);
        assert!((ar / (af * k) - 1.0).abs() < 1e-9 && (br / (bf * k) - 1.0).abs() < 1e-9);
        let ff = law(&full).creep_forces(&at(&full, 1.0)).unwrap();
        let fi = law(&ideal).creep_forces(&at(&ideal, alpha)).unwrap();
        let fr = law(&real).creep_forces(&at(&real, alpha)).unwrap();
        assert!((fi.fy_n * alpha.powi(4) / ff.fy_n - 1.0).abs() < 1e-9);
        assert!((fi.mz_nm * alpha.powi(5) / ff.mz_nm - 1.0).abs() < 1e-9);
        assert!((fr.fx_n * alpha.powf(8.0 / 3.0) / ff.fx_n - 1.0).abs() < 1e-9);
    }
}
