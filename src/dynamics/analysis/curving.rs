//! Steady curving: the bogie on a constant curve with cant, run from the centred position until
//! it settles (`railwear curving`, `POST /analyses/curving`). Reports per wheelset the lateral
//! displacement and the angle of attack, and per wheel its contact patches, Y, Q and Y/Q, with
//! the wheel loads of the quasi-static transfer from cant deficiency
//! ([`crate::dynamics::Model::wheel_loads_n`]).

use serde::{Deserialize, Serialize};

use super::wheelset_contact::WheelReport;
use super::{MAX_STEPS, TableModel, field_error};
use crate::FieldError;
use crate::contact::FlangeLubrication;
use crate::dynamics::creep_adapter::{ContactCreep, CreepLaw};
use crate::dynamics::model::{Configuration, Model, Track};
use crate::dynamics::params::VehicleParams;
use crate::dynamics::table_geometry::build_geometry_pair;
use crate::dynamics::{Cancel, IntegratorOptions, SimulationSpec, SpeedProgram, WheelSide, simulate};
use crate::error::check_range;
use crate::profile::ProfileKind;
use crate::profile::source::ProfileSource;

use super::{rail_default as d_rail, wheel_default as d_wheel};
fn d_preset() -> String {
    "full-scale".into()
}
fn d_duration() -> f64 {
    CURVING_MAX_S
}

/// Longest simulated settling time, s.
pub const CURVING_MAX_S: f64 = 20.0;
/// The state counts as steady when no wheelset moved by more than this over the last second,
/// relative to the scale's 1 mm (1 mm/α): 1e-3 of a millimetre.
pub const STEADY_TOLERANCE: f64 = 1e-3;

/// A steady-curving analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurvingRequest {
    /// Vehicle preset (default `full-scale`).
    #[serde(default = "d_preset")]
    pub preset: String,
    /// Wheel profile at full scale, both wheels (default S1002).
    #[serde(default = "d_wheel")]
    pub wheel: ProfileSource,
    /// Left wheel profile at full scale, in place of `wheel` on the left (e.g. a campaign's
    /// `profiles/stepNNNNN_left.prw`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left_wheel: Option<ProfileSource>,
    /// Right wheel profile at full scale, in place of `wheel` on the right.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right_wheel: Option<ProfileSource>,
    /// Rail profile at full scale (default UIC60-1:40).
    #[serde(default = "d_rail")]
    pub rail: ProfileSource,
    /// Creep law (default `she`).
    #[serde(default)]
    pub creep: CreepLaw,
    /// Curve radius, m; positive for a curve to the left.
    pub curve_radius_m: f64,
    /// Cant (superelevation of the outer rail), mm.
    #[serde(default)]
    pub cant_mm: f64,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// Coefficient of friction (default: the preset's, 0.3).
    #[serde(default)]
    pub friction: Option<f64>,
    /// Flange lubrication: patches from `from_contact_angle_rad` on run at its `friction`
    /// (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_lubrication: Option<FlangeLubrication>,
    /// Longest settling time, s (default and at most [`CURVING_MAX_S`]).
    #[serde(default = "d_duration")]
    pub duration_s: f64,
}

/// One wheelset of a [`CurvingReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvingWheelset {
    /// Lateral displacement from the track centre line, mm (positive to the left).
    pub lateral_displacement_mm: f64,
    /// Yaw relative to the local track tangent, mrad (positive counter-clockwise seen from
    /// above; in a left curve the leading wheelset's angle of attack toward the outer rail is
    /// negative).
    pub angle_of_attack_mrad: f64,
    /// Rolling radius of the wheelset's free spin r_e (Ω = V/r_e, Σ Fx·r = 0 over its
    /// patches), mm.
    pub spin_radius_mm: f64,
    /// Left wheel.
    pub left: WheelReport,
    /// Right wheel.
    pub right: WheelReport,
}

/// Result of a steady-curving analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvingReport {
    /// Cant deficiency, mm: V²·s/(g·R) − cant, s = 1505 mm between the rail centres (negative:
    /// cant excess).
    pub cant_deficiency_mm: f64,
    /// Unbalanced lateral acceleration in the track plane, m/s².
    pub unbalanced_acceleration_m_s2: f64,
    /// Height of the carried mass's centre of gravity used for the load transfer, m.
    pub centre_of_gravity_height_m: f64,
    /// True when every wheelset moved by less than [`STEADY_TOLERANCE`] mm/α over the last
    /// second; false: it still moves (hunting, or not settled in `duration_s`).
    pub steady: bool,
    /// Simulated settling time, s.
    pub settled_after_s: f64,
    /// Leading wheelset first.
    pub wheelsets: Vec<CurvingWheelset>,
}

/// Distance between the rail centres over which cant is measured, m (1435 mm gauge + 70 mm
/// rail head, as the campaign's cant).
pub const CANT_BASE_M: f64 = 1.505;

impl CurvingRequest {
    /// A request for the defaults.
    pub fn new(curve_radius_m: f64, cant_mm: f64, speed_m_s: f64) -> Self {
        Self {
            preset: d_preset(),
            wheel: d_wheel(),
            left_wheel: None,
            right_wheel: None,
            rail: d_rail(),
            creep: CreepLaw::default(),
            curve_radius_m,
            cant_mm,
            speed_m_s,
            friction: None,
            flange_lubrication: None,
            duration_s: d_duration(),
        }
    }

    /// Check the fields (errors name them).
    pub fn validate(&self) -> Result<(), FieldError> {
        crate::dynamics::model::check_curve_radius("curve_radius_m", self.curve_radius_m)?;
        check_range("cant_mm", self.cant_mm, 0.0, 200.0, "mm")?;
        check_range("speed_m_s", self.speed_m_s, 0.1, 150.0, "m/s")?;
        check_range("duration_s", self.duration_s, 1.0, CURVING_MAX_S, "s")?;
        if let Some(f) = self.friction {
            check_range("friction", f, 1e-3, 2.0, "")?;
        }
        if let Some(l) = &self.flange_lubrication {
            l.validate().map_err(|e| e.within("flange_lubrication"))?;
        }
        Ok(())
    }

    fn model(&self) -> Result<TableModel, FieldError> {
        let mut params = VehicleParams::preset(&self.preset)?;
        if let Some(f) = self.friction {
            params.friction_coefficient = f;
        }
        let load = |side: &Option<ProfileSource>, field: &str| match side {
            Some(s) => s.load(ProfileKind::Wheel, field),
            None => self.wheel.load(ProfileKind::Wheel, "wheel"),
        };
        let wl = load(&self.left_wheel, "left_wheel")?;
        let wr = load(&self.right_wheel, "right_wheel")?;
        let r = self.rail.load(ProfileKind::Rail, "rail")?;
        // The campaign's table: axle-centre shift, widened by the flange thickness lost.
        let (geo, _) = build_geometry_pair(&params, &wl, &wr, &r, Track::Tangent).map_err(field_error)?;
        let law = ContactCreep::new(self.creep.model(self.speed_m_s)?, &params)?;
        let alpha = params.scale_alpha;
        let cant_rad = (self.cant_mm * 1e-3 / (CANT_BASE_M / alpha)).asin() * self.curve_radius_m.signum();
        let track = Track::Curve {
            radius_m: self.curve_radius_m,
            cant_rad,
        };
        Model::new(params, geo, law, track, Configuration::Bogie, None)
            .and_then(|m| m.with_flange_lubrication(self.flange_lubrication))
            .map_err(field_error)
    }

    /// Run the analysis: 1 s chunks until every wheelset moved by less than the tolerance over
    /// the last one, at most `duration_s`.
    pub fn run(&self) -> Result<CurvingReport, FieldError> {
        self.run_with(&Cancel::default())
    }

    /// [`Self::run`], stopped when `cancel` is set (checked before every integrator step).
    pub fn run_with(&self, cancel: &Cancel) -> Result<CurvingReport, FieldError> {
        self.validate()?;
        let model = self.model()?;
        let p = &model.params;
        let alpha = p.scale_alpha;
        let v = self.speed_m_s;
        let (cant_rad, kappa) = match model.track {
            Track::Curve { radius_m, cant_rad } => (cant_rad, 1.0 / radius_m),
            _ => (0.0, 0.0),
        };
        let g = p.gravity_m_s2;
        let a_cd = v * v * kappa.abs() * cant_rad.cos() - g * cant_rad.abs().sin();
        let base_mm = CANT_BASE_M / alpha * 1e3;
        let cant_deficiency_mm = v * v * kappa.abs() * base_mm / g - self.cant_mm;
        let mut x = vec![0.0; model.dim()];
        let mut t = 0.0;
        let mut steady = false;
        let tol_m = STEADY_TOLERANCE * 1e-3 / alpha;
        while t < self.duration_s - 1e-9 {
            let chunk = (self.duration_s - t).min(1.0);
            let h = simulate(
                &model,
                &SimulationSpec {
                    speed: SpeedProgram::Constant { speed_m_s: v },
                    initial_state: x.clone(),
                    duration_s: chunk,
                    sample_dt_s: chunk / 50.0,
                    integrator: IntegratorOptions {
                        max_steps: MAX_STEPS,
                        cancel: cancel.clone(),
                        ..Default::default()
                    },
                    record_contacts: false,
                },
            )
            .map_err(field_error)?;
            t += chunk;
            let mut moved: f64 = 0.0;
            for k in [0, 4] {
                let col = &h.states[k];
                let (lo, hi) = col.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
                    (a.min(y), b.max(y))
                });
                moved = moved.max(hi - lo);
            }
            x = h.states.iter().map(|c| *c.last().expect("samples")).collect();
            if moved < tol_m && chunk >= 1.0 - 1e-9 {
                steady = true;
                break;
            }
        }
        let contacts = model.wheel_contacts(v, v * t, &x).map_err(field_error)?;
        let report = |c: &crate::dynamics::WheelContact| {
            let sgn = if c.side == WheelSide::Left { 1.0 } else { -1.0 };
            WheelReport::new(
                &c.patches,
                c.lateral_force_n,
                c.vertical_force_n,
                c.approach_m,
                sgn,
            )
        };
        let wheelsets = [(0usize, 0usize), (4, 2)]
            .iter()
            .map(|&(k, w)| CurvingWheelset {
                lateral_displacement_mm: x[k] * 1e3,
                angle_of_attack_mrad: x[k + 2] * 1e3,
                spin_radius_mm: contacts[w].spin_radius_m * 1e3,
                left: report(&contacts[w]),
                right: report(&contacts[w + 1]),
            })
            .collect();
        Ok(CurvingReport {
            cant_deficiency_mm,
            unbalanced_acceleration_m_s2: a_cd,
            centre_of_gravity_height_m: p.centre_of_gravity_height_m,
            steady,
            settled_after_s: t,
            wheelsets,
        })
    }
}
