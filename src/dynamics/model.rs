//! The equations of motion: a two-axle bogie (12 states, the paper's eqs. 1–6 with the
//! suspension of eqs. 9–12, re-derived; see [`crate::dynamics`] for the sign convention) or a
//! single wheelset on springs to a fixed frame (4 states), on tangent track, on a constant
//! curve with cant, or on a roller rig.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::DynamicsError;
use super::excitation::{IrregularitySpec, SpeedProgram, TrackIrregularity};
use super::free_spin::{self, SpinTorque};
use super::interface::MAX_CONTACTS;
use super::interface::{ContactSet, CreepForceLaw, CreepForces, WheelRailGeometry, WheelSide};
use super::ode::OdeSystem;
use super::params::VehicleParams;
use super::wheel::{
    FrictionRatios, PatchContact, WheelLoads as WheelLoadsOut, WheelNormal, WheelState, patch_constants,
    wheel_loads_with,
};
use crate::FieldError;
use crate::contact::{FlangeLubrication, PatchFriction};
use crate::error::check_range;

/// Smallest curve radius |R| a curve may have, m: below a tram's tightest curves.
pub const MIN_CURVE_RADIUS_M: f64 = 50.0;
/// Largest curve radius |R| a curve may have, m: 1 000 km, a curvature of 1e-6 /m, a
/// thousandth of a 1 000 m curve's and far below what a track survey resolves; straight track
/// is `Tangent`.
pub const MAX_CURVE_RADIUS_M: f64 = 1.0e6;

/// Check a curve radius (m, signed): finite, MIN_CURVE_RADIUS_M ≤ |R| ≤ MAX_CURVE_RADIUS_M. The
/// error names `field`.
pub fn check_curve_radius(field: &str, radius_m: f64) -> Result<f64, FieldError> {
    if radius_m.is_finite() && (MIN_CURVE_RADIUS_M..=MAX_CURVE_RADIUS_M).contains(&radius_m.abs()) {
        Ok(radius_m)
    } else {
        Err(FieldError::new(
            field,
            format!(
                "must be finite with {} m ≤ |R| ≤ {} m (straight track has no radius), got {}",
                crate::error::Num(MIN_CURVE_RADIUS_M),
                crate::error::Num(MAX_CURVE_RADIUS_M),
                crate::error::Num(radius_m)
            ),
        ))
    }
}

/// What the wheels run on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Track {
    /// Straight track.
    Tangent,
    /// Constant curve.
    Curve {
        /// Curve radius, m; positive for a curve to the left (+y side), negative to the right.
        radius_m: f64,
        /// Cant angle, rad (outer rail raised; positive raises the right rail of a left curve,
        /// i.e. has the sign of the radius).
        cant_rad: f64,
    },
    /// Roller rig: rollers of radius [`VehicleParams::roller_radius_m`] whose surface speed is
    /// the "speed"; the roller's longitudinal curvature enters the contact (Jaschinski et al.
    /// 1999).
    RollerRig,
}

/// The vehicle layout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Configuration {
    /// Two wheelsets and a frame (12 states).
    Bogie,
    /// One wheelset on springs and dampers to a fixed frame (4 states).
    SingleWheelset(WheelsetSupport),
}

/// Springs and dampers holding a single wheelset to a fixed frame (total per wheelset).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WheelsetSupport {
    /// Lateral stiffness, N/m. Default 0.
    pub lateral_stiffness_n_m: f64,
    /// Lateral damping, N·s/m. Default 0.
    pub lateral_damping_n_s_m: f64,
    /// Yaw stiffness, N·m/rad. Default 0.
    pub yaw_stiffness_n_m_rad: f64,
    /// Yaw damping, N·m·s/rad. Default 0.
    pub yaw_damping_n_m_s_rad: f64,
}

/// State names of the bogie, in state-vector order.
pub const BOGIE_STATES: [&str; 12] = [
    "y1_m",
    "y1_dot_m_s",
    "psi1_rad",
    "psi1_dot_rad_s",
    "y2_m",
    "y2_dot_m_s",
    "psi2_rad",
    "psi2_dot_rad_s",
    "yb_m",
    "yb_dot_m_s",
    "psib_rad",
    "psib_dot_rad_s",
];

/// State names of the single wheelset, in state-vector order.
pub const WHEELSET_STATES: [&str; 4] = ["y_m", "y_dot_m_s", "psi_rad", "psi_dot_rad_s"];

/// A vehicle model: parameters, contact geometry, creep law, track and layout.
#[derive(Debug, Clone)]
pub struct Model<G, C> {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// Wheel/rail (roller) contact geometry.
    pub geometry: G,
    /// Creep force law (called 4 times per bogie right-hand side).
    pub creep: C,
    /// Track or rig.
    pub track: Track,
    /// Bogie or single wheelset.
    pub configuration: Configuration,
    irregularity: Option<TrackIrregularity>,
    /// Flange lubrication (μ of the patches from their contact angle); `None`: every patch at
    /// `params.friction_coefficient`.
    lubrication: Option<FlangeLubrication>,
}

/// Lateral force (track frame, N) and yaw moment (N·m) on one wheelset from its contacts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct WheelsetLoads {
    fy: f64,
    mz: f64,
}

/// State of one wheel's contact at one instant: its load, its resultant forces and every
/// patch (for wear post-processing and output).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WheelContact {
    /// Which wheel of its wheelset.
    pub side: WheelSide,
    /// Lateral shift of the wheelset relative to the rails (irregularity removed), m.
    pub lateral_shift_m: f64,
    /// Vertical load Q of this wheel (static load with the quasi-static transfer of a curve), N.
    pub vertical_load_n: f64,
    /// Vertical elastic approach of the wheel (shared by its patches), m.
    pub approach_m: f64,
    /// Lateral force Y of the rail on the wheel, wheelset frame, positive to the left, N.
    pub lateral_force_n: f64,
    /// Vertical force of the rail on the wheel, N (= Q within the solver's tolerance).
    pub vertical_force_n: f64,
    /// Rolling radius of the wheelset's free spin (it turns at V/r), m: the radius at which the
    /// longitudinal creep forces of its wheels have no net torque about the axle.
    pub spin_radius_m: f64,
    /// Every contact patch of this wheel, lowest gap first as the geometry gave them.
    pub patches: Vec<PatchContact>,
}

impl WheelContact {
    /// Y/Q in the Nadal sense: the lateral force of the rail pushing this wheel toward the
    /// track centre (the flange force) over its vertical force; positive when flanging.
    pub fn y_over_q(&self) -> f64 {
        let s = match self.side {
            WheelSide::Left => 1.0,
            WheelSide::Right => -1.0,
        };
        if self.vertical_force_n > 0.0 {
            -s * self.lateral_force_n / self.vertical_force_n
        } else {
            0.0
        }
    }

    /// The most loaded patch, if any.
    pub fn main_patch(&self) -> Option<&PatchContact> {
        self.patches.iter().max_by(|a, b| {
            a.creep_input
                .normal_load_n
                .total_cmp(&b.creep_input.normal_load_n)
        })
    }
}

impl<G: WheelRailGeometry, C: CreepForceLaw> Model<G, C> {
    /// Build and validate a model. `irregularity` (optional) is a lateral alignment of the
    /// track or rollers, seen by each wheelset at its own longitudinal position.
    pub fn new(
        params: VehicleParams,
        geometry: G,
        creep: C,
        track: Track,
        configuration: Configuration,
        irregularity: Option<&IrregularitySpec>,
    ) -> Result<Self, DynamicsError> {
        params.validate().map_err(|e| e.within("vehicle"))?;
        check_range("geometry.r0", geometry.nominal_rolling_radius(), 1e-3, 10.0, "m")?;
        check_range("geometry.l0", geometry.contact_half_distance(), 1e-3, 10.0, "m")?;
        if let Track::Curve { radius_m, cant_rad } = track {
            if !radius_m.is_finite() || radius_m.abs() < 1.0 {
                return Err(FieldError::new("track.radius_m", "must be finite with |R| ≥ 1 m").into());
            }
            check_range("track.cant_rad", cant_rad, -0.3, 0.3, "rad")?;
        }
        if let Configuration::SingleWheelset(s) = configuration {
            let f = |e: FieldError| e.within("configuration");
            check_range("lateral_stiffness_n_m", s.lateral_stiffness_n_m, 0.0, 1e13, "N/m").map_err(f)?;
            check_range(
                "lateral_damping_n_s_m",
                s.lateral_damping_n_s_m,
                0.0,
                1e13,
                "N·s/m",
            )
            .map_err(f)?;
            check_range(
                "yaw_stiffness_n_m_rad",
                s.yaw_stiffness_n_m_rad,
                0.0,
                1e13,
                "N·m/rad",
            )
            .map_err(f)?;
            check_range(
                "yaw_damping_n_m_s_rad",
                s.yaw_damping_n_m_s_rad,
                0.0,
                1e13,
                "N·m·s/rad",
            )
            .map_err(f)?;
        }
        let irregularity = match irregularity {
            Some(spec) => Some(TrackIrregularity::new(spec).map_err(|e| e.within("irregularity"))?),
            None => None,
        };
        Ok(Self {
            params,
            geometry,
            creep,
            track,
            configuration,
            irregularity,
            lubrication: None,
        })
    }

    /// The same model with its irregularity tabulated over run distances `s_lo_m` … `s_hi_m`
    /// (m; [`TrackIrregularity::tabulate`]); without an irregularity, unchanged.
    pub fn with_irregularity_tabulated(mut self, s_lo_m: f64, s_hi_m: f64) -> Self {
        if let Some(ir) = &mut self.irregularity {
            ir.tabulate(s_lo_m, s_hi_m);
        }
        self
    }

    /// The same model with the flange lubricated ([`FlangeLubrication`]; `None`: dry).
    pub fn with_flange_lubrication(
        mut self,
        lubrication: Option<FlangeLubrication>,
    ) -> Result<Self, DynamicsError> {
        if let Some(l) = &lubrication {
            l.validate().map_err(|e| e.within("flange_lubrication"))?;
        }
        self.lubrication = lubrication;
        Ok(self)
    }

    /// The flange lubrication, if any.
    pub fn flange_lubrication(&self) -> Option<FlangeLubrication> {
        self.lubrication
    }

    /// Number of states: 12 (bogie) or 4 (single wheelset).
    pub fn dim(&self) -> usize {
        match self.configuration {
            Configuration::Bogie => 12,
            Configuration::SingleWheelset(_) => 4,
        }
    }

    /// State names in state-vector order ([`BOGIE_STATES`] or [`WHEELSET_STATES`]).
    pub fn state_names(&self) -> &'static [&'static str] {
        match self.configuration {
            Configuration::Bogie => &BOGIE_STATES,
            Configuration::SingleWheelset(_) => &WHEELSET_STATES,
        }
    }

    /// This model driven by `speed` as an [`OdeSystem`].
    pub fn at_speed(&self, speed: SpeedProgram) -> Result<ModelAtSpeed<'_, G, C>, DynamicsError> {
        speed.validate().map_err(|e| e.within("speed"))?;
        Ok(ModelAtSpeed { model: self, speed })
    }

    fn roller_curvature(&self) -> f64 {
        match self.track {
            Track::RollerRig => 1.0 / self.params.roller_radius_m,
            _ => 0.0,
        }
    }

    fn track_curvature(&self) -> (f64, f64) {
        match self.track {
            Track::Curve { radius_m, cant_rad } => (1.0 / radius_m, cant_rad),
            _ => (0.0, 0.0),
        }
    }

    /// Vertical loads (left, right) of a wheelset at speed `v` on curvature `kc` with cant
    /// `cant` (rad): the normal-to-track component of weight and centrifugal force, shared with
    /// the quasi-static transfer ΔQ = m_axle·a_cd·h/(2 l0) toward the outer wheel (a_cd the
    /// unbalanced lateral acceleration, h = [`VehicleParams::centre_of_gravity_height_m`]).
    pub fn wheel_loads_n(&self, v: f64) -> (f64, f64) {
        let p = &self.params;
        let (kc, cant) = self.track_curvature();
        let q = p.wheel_load_n();
        let g = p.gravity_m_s2;
        if kc == 0.0 || g <= 0.0 {
            return (q, q);
        }
        let (sc, cc) = cant.sin_cos();
        let base = q * (cc + v * v * kc * sc / g);
        let a_cd = v * v * kc * cc - g * sc;
        let l0 = self.geometry.contact_half_distance();
        let dq = q * a_cd * p.centre_of_gravity_height_m / (g * l0);
        (base - dq, base + dq)
    }

    /// Contact loads on one wheelset (see the module docs of `dynamics` for every term).
    #[allow(clippy::too_many_arguments)]
    fn wheelset_loads(
        &self,
        v: f64,
        s_pos: f64,
        kc: f64,
        y: f64,
        yd: f64,
        psi: f64,
        psid: f64,
        mut record: Option<&mut [WheelContact]>,
    ) -> Result<WheelsetLoads, DynamicsError> {
        let (yt, dyt) = match &self.irregularity {
            Some(ir) => ir.eval(s_pos),
            None => (0.0, 0.0),
        };
        let yr = y - yt;
        let psr = psi - dyt;
        let geo = &self.geometry;
        let (ql, qr) = self.wheel_loads_n(v);
        let e_star = self.params.shear_modulus_pa / (1.0 - self.params.poisson_ratio);
        let r0 = geo.nominal_rolling_radius();
        let mut sets = [ContactSet::default(); 2];
        geo.contacts(WheelSide::Left, yr, &mut sets[0])?;
        geo.contacts(WheelSide::Right, yr, &mut sets[1])?;
        let pre = [
            patch_constants(&sets[0], self.roller_curvature(), e_star)?,
            patch_constants(&sets[1], self.roller_curvature(), e_star)?,
        ];
        let state = |sgn: f64, q: f64, r_e: f64, spin_stiffness: bool| WheelState {
            sgn,
            speed_m_s: v,
            r0_m: r_e,
            l0_m: geo.contact_half_distance(),
            roller_curvature_per_m: self.roller_curvature(),
            yaw_rate_rad_s: psid + v * kc,
            lateral_slip: (yd - v * dyt) / v - psr,
            yaw_rad: psr,
            vertical_load_n: q,
            shear_modulus_pa: self.params.shear_modulus_pa,
            poisson_ratio: self.params.poisson_ratio,
            friction: PatchFriction {
                dry: self.params.friction_coefficient,
                lubrication: self.lubrication,
            },
            spin_stiffness,
        };
        // Both wheels for the wheelset spinning at V/r_e, one pass each with the friction ratios
        // `mu` of the previous evaluation (updated); with `rec`, their patches.
        let both = |r_e: f64,
                    mu: &mut [FrictionRatios; 2],
                    stiffness: bool,
                    rec: Option<&mut [Vec<PatchContact>; 2]>|
         -> Result<[WheelLoadsOut; 2], DynamicsError> {
            let (rl, rr) = match rec {
                Some([a, b]) => (Some(a), Some(b)),
                None => (None, None),
            };
            let [ml, mr] = mu;
            Ok([
                wheel_loads_with(
                    &sets[0],
                    &pre[0],
                    &state(1.0, ql, r_e, stiffness),
                    e_star,
                    &self.creep,
                    Some(ml),
                    rl,
                )?,
                wheel_loads_with(
                    &sets[1],
                    &pre[1],
                    &state(-1.0, qr, r_e, stiffness),
                    e_star,
                    &self.creep,
                    Some(mr),
                    rr,
                )?,
            ])
        };
        // Free spin (an unpowered wheelset): the longitudinal creep forces have no net torque
        // about the axle, Σ Fx·r = 0, solved for the spin's rolling radius r_e to
        // `free_spin::TORQUE_TOLERANCE` of the largest patch torque (`free_spin::solve`).
        // Friction's vertical part takes the ratios F_y/N at the linear theory's free-spin radius
        // r1 (Kalker's C11 Newton step from r0, evaluated with the ratios of a first pass at r0
        // without it), held fixed through the solve from r1: so the torque is one function of
        // r_e and the loads one function of the state. The loads are those of the last
        // evaluation, at the solution.
        let torque = |w: &[WheelLoadsOut; 2]| w[0].spin_torque_nm + w[1].spin_torque_nm;
        let mut mu = [[0.0; MAX_CONTACTS]; 2];
        let w0 = both(r0, &mut mu, true, None)?;
        let t0 = torque(&w0);
        let slope_lin = -(w0[0].spin_stiffness_nm2 + w0[1].spin_stiffness_nm2) / (r0 * r0);
        let in_range = |r: f64| r.clamp(0.95 * r0, 1.05 * r0);
        let r1 = if t0 != 0.0 && slope_lin < 0.0 {
            in_range(r0 - t0 / slope_lin)
        } else {
            r0
        };
        let w1 = both(r1, &mut mu, false, None)?;
        let mu_fixed = mu;
        // The secant of the first two evaluations where it falls, else the linear slope.
        let secant = if r1 != r0 {
            (torque(&w1) - t0) / (r1 - r0)
        } else {
            0.0
        };
        let slope_start = if secant < 0.0 { secant } else { slope_lin };
        // With the ratios fixed, the normal loads and the patches' Hertz solutions are the same
        // at every r_e: solved once, and the iteration re-evaluates the creep forces alone.
        let normals = [
            WheelNormal::new(
                &sets[0],
                &pre[0],
                &state(1.0, ql, r1, false),
                &self.creep,
                &mu_fixed[0],
            )?,
            WheelNormal::new(
                &sets[1],
                &pre[1],
                &state(-1.0, qr, r1, false),
                &self.creep,
                &mu_fixed[1],
            )?,
        ];
        let mut forces = [[CreepForces::default(); MAX_CONTACTS]; 2];
        let at =
            |r: f64, forces: &mut [[CreepForces; MAX_CONTACTS]; 2]| -> Result<SpinTorque, DynamicsError> {
                let [fl, fr] = forces;
                let (tl, ll) = normals[0].forces(&sets[0], &state(1.0, ql, r, false), &self.creep, fl)?;
                let (tr, lr) = normals[1].forces(&sets[1], &state(-1.0, qr, r, false), &self.creep, fr)?;
                Ok(SpinTorque {
                    torque_nm: tl + tr,
                    largest_nm: ll.max(lr),
                    slope_n: 0.0,
                })
            };
        let mut first = true;
        let spin = free_spin::solve(r0, r1, |r| {
            let mut t = at(r, &mut forces)?;
            if first {
                t.slope_n = slope_start;
            }
            first = false;
            Ok::<_, DynamicsError>(t)
        })?;
        // `forces` are the last evaluation's, which `free_spin::solve` makes at the radius it
        // returns.
        let r_e = spin.radius_m;
        let mut recs: Option<[Vec<PatchContact>; 2]> = record.as_ref().map(|_| [Vec::new(), Vec::new()]);
        let (rl, rr) = match recs.as_mut() {
            Some([a, b]) => (Some(a), Some(b)),
            None => (None, None),
        };
        let w = [
            normals[0].loads(
                &sets[0],
                &pre[0],
                &state(1.0, ql, r_e, false),
                e_star,
                &forces[0],
                rl,
            ),
            normals[1].loads(
                &sets[1],
                &pre[1],
                &state(-1.0, qr, r_e, false),
                e_star,
                &forces[1],
                rr,
            ),
        ];
        let (mut fx_sum, mut fy_sum, mut mz) = (0.0, 0.0, 0.0);
        for (k, (side, q)) in [(WheelSide::Left, ql), (WheelSide::Right, qr)]
            .into_iter()
            .enumerate()
        {
            fx_sum += w[k].fx_n;
            fy_sum += w[k].fy_n;
            mz += w[k].mz_nm;
            if let (Some(rec), Some(pr)) = (record.as_deref_mut(), recs.as_mut()) {
                rec[k] = WheelContact {
                    side,
                    lateral_shift_m: yr,
                    vertical_load_n: q,
                    approach_m: w[k].approach_m,
                    lateral_force_n: w[k].fy_n,
                    vertical_force_n: w[k].fz_n,
                    spin_radius_m: r_e,
                    patches: std::mem::take(&mut pr[k]),
                };
            }
        }
        fy_sum += geo.flange_force(yr);
        let (sp, cp) = psr.sin_cos();
        let out = WheelsetLoads {
            fy: fy_sum * cp + fx_sum * sp,
            mz,
        };
        if !(out.fy.is_finite() && out.mz.is_finite()) {
            return Err(DynamicsError::NonFinite { t_s: f64::NAN });
        }
        Ok(out)
    }

    /// Suspension forces: for the bogie [F1, M1, F2, M2, Fb, Mb], for a single wheelset [F, M].
    fn suspension(&self, x: &[f64], kc: f64, out: &mut [f64; 6]) {
        let p = &self.params;
        match self.configuration {
            Configuration::Bogie => {
                let b = p.semi_wheelbase_m;
                let d2 = p.primary_longitudinal_semi_spacing_m.powi(2);
                let (kpy, cpy) = (
                    2.0 * p.primary_lateral_stiffness_n_m,
                    2.0 * p.primary_lateral_damping_n_s_m,
                );
                let (kpx, cpx) = (
                    2.0 * d2 * p.primary_longitudinal_stiffness_n_m,
                    2.0 * d2 * p.primary_longitudinal_damping_n_s_m,
                );
                let (yb, ybd, pb, pbd) = (x[8], x[9], x[10], x[11]);
                let off = 0.5 * kc * b * b;
                let f1 = -kpy * (x[0] + off - yb - b * pb) - cpy * (x[1] - ybd - b * pbd);
                let m1 = -kpx * (x[2] + kc * b - pb) - cpx * (x[3] - pbd);
                let f2 = -kpy * (x[4] + off - yb + b * pb) - cpy * (x[5] - ybd + b * pbd);
                let m2 = -kpx * (x[6] - kc * b - pb) - cpx * (x[7] - pbd);
                let fb = -(f1 + f2)
                    - p.secondary_lateral_stiffness_n_m * yb
                    - p.secondary_lateral_damping_n_s_m * ybd;
                let mb = -(m1 + m2) - b * f1 + b * f2
                    - p.secondary_yaw_stiffness_n_m_rad * pb
                    - p.secondary_yaw_damping_n_m_s_rad * pbd;
                *out = [f1, m1, f2, m2, fb, mb];
            }
            Configuration::SingleWheelset(s) => {
                out[0] = -s.lateral_stiffness_n_m * x[0] - s.lateral_damping_n_s_m * x[1];
                out[1] = -s.yaw_stiffness_n_m_rad * x[2] - s.yaw_damping_n_m_s_rad * x[3];
            }
        }
    }

    /// The contacts of every wheel at state `x`, speed `v` (m/s) and distance `s` (m): left and
    /// right of wheelset 1, then (bogie) of wheelset 2.
    pub fn wheel_contacts(&self, v: f64, s: f64, x: &[f64]) -> Result<Vec<WheelContact>, DynamicsError> {
        let n = self.dim();
        if x.len() != n {
            return Err(FieldError::new("state", format!("needs {n} values, got {}", x.len())).into());
        }
        check_range("speed_m_s", v, 1e-3, 1e3, "m/s")?;
        let (kc, _) = self.track_curvature();
        let wheels = match self.configuration {
            Configuration::Bogie => 4,
            Configuration::SingleWheelset(_) => 2,
        };
        let mut out = vec![WheelContact::default(); wheels];
        match self.configuration {
            Configuration::Bogie => {
                let b = self.params.semi_wheelbase_m;
                let (w1, w2) = out.split_at_mut(2);
                self.wheelset_loads(v, s + b, kc, x[0], x[1], x[2], x[3], Some(w1))?;
                self.wheelset_loads(v, s - b, kc, x[4], x[5], x[6], x[7], Some(w2))?;
            }
            Configuration::SingleWheelset(_) => {
                self.wheelset_loads(v, s, kc, x[0], x[1], x[2], x[3], Some(&mut out))?;
            }
        }
        Ok(out)
    }

    /// Right-hand side ẋ = f(t, x) at speed `v` (m/s) after distance `s` (m).
    pub fn rhs_at(&self, v: f64, s: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        let n = self.dim();
        if x.len() != n || dx.len() != n {
            return Err(FieldError::new("state", format!("needs {n} values, got {}", x.len())).into());
        }
        if !(v.is_finite() && v > 0.0) {
            return Err(FieldError::new("speed_m_s", format!("must be positive, got {v}")).into());
        }
        let p = &self.params;
        let (kc, cant) = self.track_curvature();
        // Lateral acceleration not compensated by cant, outward (−y for a left curve).
        let a_cd = v * v * kc * cant.cos() - p.gravity_m_s2 * cant.sin();
        let m = p.wheelset_mass_kg;
        let iz = p.wheelset_yaw_inertia_kg_m2;
        let mut sus = [0.0; 6];
        self.suspension(x, kc, &mut sus);
        match self.configuration {
            Configuration::Bogie => {
                let b = p.semi_wheelbase_m;
                let w1 = self.wheelset_loads(v, s + b, kc, x[0], x[1], x[2], x[3], None)?;
                let w2 = self.wheelset_loads(v, s - b, kc, x[4], x[5], x[6], x[7], None)?;
                dx[0] = x[1];
                dx[1] = (w1.fy + sus[0] - m * a_cd) / m;
                dx[2] = x[3];
                dx[3] = (w1.mz + sus[1]) / iz;
                dx[4] = x[5];
                dx[5] = (w2.fy + sus[2] - m * a_cd) / m;
                dx[6] = x[7];
                dx[7] = (w2.mz + sus[3]) / iz;
                let carried = 2.0 * (p.axle_load_mass_kg - m);
                dx[8] = x[9];
                dx[9] = (sus[4] - carried * a_cd) / p.frame_mass_kg;
                dx[10] = x[11];
                dx[11] = sus[5] / p.frame_yaw_inertia_kg_m2;
            }
            Configuration::SingleWheelset(_) => {
                let w = self.wheelset_loads(v, s, kc, x[0], x[1], x[2], x[3], None)?;
                dx[0] = x[1];
                dx[1] = (w.fy + sus[0] - m * a_cd) / m;
                dx[2] = x[3];
                dx[3] = (w.mz + sus[1]) / iz;
            }
        }
        Ok(())
    }

    /// The suspension's part of ẋ: the kinematic rows (ẏ, ψ̇) and the primary and secondary
    /// spring and damper forces over the masses and inertias, without the track's constant
    /// offsets. Linear in `x`.
    fn suspension_rates(&self, x: &[f64], dx: &mut [f64]) {
        let p = &self.params;
        let mut sus = [0.0; 6];
        self.suspension(x, 0.0, &mut sus);
        let (m, iz) = (p.wheelset_mass_kg, p.wheelset_yaw_inertia_kg_m2);
        let masses: &[f64] = match self.configuration {
            Configuration::Bogie => &[m, iz, m, iz, p.frame_mass_kg, p.frame_yaw_inertia_kg_m2],
            Configuration::SingleWheelset(_) => &[m, iz],
        };
        for (k, mass) in masses.iter().enumerate() {
            dx[2 * k] = x[2 * k + 1];
            dx[2 * k + 1] = sus[k] / mass;
        }
    }

    /// The constant matrix L (row-major, [`Model::dim`]²) of the suspension's part of ẋ =
    /// f(x): kinematic rows, springs and dampers over masses. On the paper's bogie it holds the
    /// stiff modes (the primary yaw damping 2d²C_px = 4.7e6 N·m·s on I_z = 1000 kg·m²), which
    /// [`super::Method::ImexArk43`] takes implicitly. Exact: the suspension is linear, so
    /// column j is its rate at the unit state e_j.
    pub fn suspension_matrix(&self) -> Vec<f64> {
        let n = self.dim();
        let mut l = vec![0.0; n * n];
        let (mut e, mut col) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            e.fill(0.0);
            e[j] = 1.0;
            self.suspension_rates(&e, &mut col);
            for i in 0..n {
                l[i * n + j] = col[i];
            }
        }
        l
    }

    /// The system matrix A of ẋ = A·x linearised about the centred equilibrium at constant
    /// speed `v` (m/s): central differences of the full right-hand side (step 1e-7 in every
    /// state, inside one 0.05 mm row of a contact table, where the geometry is linear), so the
    /// linear analysis sees exactly the nonlinear model — contact set, elastic load split,
    /// friction's vertical part. Only for tangent track or the roller rig without
    /// irregularity (a curve has no centred equilibrium); otherwise an error naming `track`.
    pub fn linear_jacobian(&self, v: f64) -> Result<DMatrix<f64>, DynamicsError> {
        check_range("speed_m_s", v, 1e-3, 1e3, "m/s")?;
        if matches!(self.track, Track::Curve { .. }) {
            return Err(
                FieldError::new("track", "linear analysis needs tangent track or a roller rig").into(),
            );
        }
        if self.irregularity.is_some() {
            return Err(FieldError::new("irregularity", "linear analysis needs no irregularity").into());
        }
        let n = self.dim();
        let h = 1e-7;
        let mut a = DMatrix::<f64>::zeros(n, n);
        let (mut xp, mut xm) = (vec![0.0; n], vec![0.0; n]);
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            xp.fill(0.0);
            xm.fill(0.0);
            xp[j] = h;
            xm[j] = -h;
            self.rhs_at(v, 0.0, &xp, &mut fp)?;
            self.rhs_at(v, 0.0, &xm, &mut fm)?;
            for i in 0..n {
                a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        Ok(a)
    }
}

/// A [`Model`] with a speed programme: the [`OdeSystem`] that the integrators run.
#[derive(Debug, Clone, Copy)]
pub struct ModelAtSpeed<'a, G, C> {
    /// The model.
    pub model: &'a Model<G, C>,
    /// Speed against time.
    pub speed: SpeedProgram,
}

impl<G: WheelRailGeometry, C: CreepForceLaw> OdeSystem for ModelAtSpeed<'_, G, C> {
    fn dim(&self) -> usize {
        self.model.dim()
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        self.model
            .rhs_at(self.speed.speed(t), self.speed.distance(t), x, dx)
            .map_err(|e| match e {
                DynamicsError::NonFinite { .. } => DynamicsError::NonFinite { t_s: t },
                other => other,
            })
    }

    fn linear_part(&self) -> Option<Vec<f64>> {
        Some(self.model.suspension_matrix())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn track_and_configuration_serde_round_trip() {
        for t in [
            Track::Tangent,
            Track::RollerRig,
            Track::Curve {
                radius_m: -800.0,
                cant_rad: -0.1,
            },
        ] {
            let j = serde_json::to_string(&t).unwrap();
            assert_eq!(serde_json::from_str::<Track>(&j).unwrap(), t);
        }
        let c = Configuration::SingleWheelset(WheelsetSupport {
            lateral_stiffness_n_m: 1.0,
            ..Default::default()
        });
        let j = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<Configuration>(&j).unwrap(), c);
        assert!(serde_json::from_str::<Track>(r#"{"kind":"curve","radius_m":500}"#).is_err());
    }
}
