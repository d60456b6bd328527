//! The contacts of one wheelset at a prescribed position (CONTACT's "module 1" case,
//! `m_wr_solvecp` for a prescribed lateral shift and yaw with prescribed vertical loads):
//! `railwear wheelset-contact` and `POST /analyses/wheelset-contact`.
//!
//! For the lateral shift y the contact table gives each wheel's contact set (tread, second
//! tread point, flange); every wheel's vertical load Q is shared among its patches by one
//! elastic approach (`dynamics::wheel`), and each patch gets its creep forces from the
//! creepages of a wheelset at yaw ψ spinning at Ω = V/r_e: ξ = 1 − r/r_e, η = −ψ/cos δ,
//! φ = −s·sin δ·(1/r + 1/R_roller) (no yaw rate, no lateral velocity).
//!
//! # Position
//!
//! Either `y_mm`, the shift at rail level (the contact table's lateral coordinate; the wheelset
//! rolls as the table says), or `y_ws_mm`, the shift of the wheelset centre (CONTACT's `Y`),
//! with a prescribed roll `roll_mrad`. The wheelset rolls about its centre, r0 above the rail
//! level, so the shift at rail level is
//!
//! y = y_ws − r0·roll
//!
//! with y and y_ws positive toward the left rail and the roll positive when the left wheel is
//! lower (the table's sign). CONTACT's track axes have y toward the right rail and z down, so
//! its `Y` = −y_ws and its `ROLL` = −roll; the formula reads y = −(Y − r0·ROLL) there. A
//! wheelset shifted toward the left rail climbs on the left wheel (roll < 0), so y > y_ws. The
//! contact geometry is the table's at y (with the table's roll there, reported as `roll_rad`).
//!
//! # Pitch
//!
//! `free` (default): an unpowered, free-rolling wheelset, the spin radius r_e at which the
//! longitudinal creep forces of both wheels have no net torque about the axle, Σ Fx·r = 0
//! ([`crate::dynamics::free_spin::solve`], the solver of the campaign's dynamics). `nominal`:
//! r_e = r0. A number: CONTACT's `VPITCH`, the pitch rate in rad/s about its y axis (toward the
//! right rail), negative for forward rolling: Ω = −VPITCH and r_e = V/Ω.

use serde::{Deserialize, Serialize};

use crate::FieldError;
use crate::contact::{FlangeLubrication, PatchFriction};
use crate::dynamics::creep_adapter::{ContactCreep, CreepLaw};
use crate::dynamics::free_spin::{self, SpinTorque};
use crate::dynamics::interface::ContactPoint;
use crate::dynamics::interface::ContactSet;
use crate::dynamics::params::VehicleParams;
use crate::dynamics::wheel::{PatchContact, WheelLoads, WheelState, wheel_loads};
use crate::error::check_range;
use crate::geometry::request::GeometryRequest;
use crate::geometry::{ContactTable, RailInclination, TablePatch, contact_table};
use crate::profile::ProfileKind;
use crate::profile::source::ProfileSource;

/// One contact patch of a wheel in a report (forces of the rail on the wheel, contact-plane
/// axes: x rolling, y lateral in the contact plane, n into the wheel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PatchReport {
    /// Normal force, N.
    pub normal_n: f64,
    /// Contact angle relative to the track plane, rad (positive: normal leans toward the track
    /// centre).
    pub contact_angle_rad: f64,
    /// Contact point on the wheel profile, mm (profile y of that side, canonical orientation).
    pub contact_y_wheel_mm: f64,
    /// Contact point on the rail profile, mm.
    pub contact_y_rail_mm: f64,
    /// Rolling radius of the wheel at the patch, mm.
    pub rolling_radius_mm: f64,
    /// Normal penetration of the patch, mm.
    pub penetration_mm: f64,
    /// Hertz semi-axis along the rolling direction, mm.
    pub a_mm: f64,
    /// Hertz semi-axis across, mm.
    pub b_mm: f64,
    /// Hertz maximum pressure, Pa.
    pub p_max_pa: f64,
    /// Longitudinal creep force, N.
    pub fx_n: f64,
    /// Lateral creep force in the contact plane, N.
    pub fy_n: f64,
    /// Spin moment, N·mm.
    pub mz_nmm: f64,
    /// Longitudinal creepage ξ.
    pub xi: f64,
    /// Lateral creepage η.
    pub eta: f64,
    /// Spin creepage, 1/m.
    pub spin_per_m: f64,
    /// Coefficient of friction of the patch (dry, or a lubricated flange's).
    pub friction_coefficient: f64,
}

impl From<&PatchContact> for PatchReport {
    fn from(p: &PatchContact) -> Self {
        PatchReport {
            normal_n: p.creep_input.normal_load_n,
            contact_angle_rad: p.contact.contact_angle_rad,
            contact_y_wheel_mm: p.contact.wheel_y_mm,
            contact_y_rail_mm: p.contact.rail_y_mm,
            rolling_radius_mm: p.contact.rolling_radius_m * 1e3,
            penetration_mm: p.penetration_m * 1e3,
            a_mm: p.a_m * 1e3,
            b_mm: p.b_m * 1e3,
            p_max_pa: p.pmax_pa,
            fx_n: p.forces.fx_n,
            fy_n: p.forces.fy_n,
            mz_nmm: p.forces.mz_nm * 1e3,
            xi: p.creep_input.xi,
            eta: p.creep_input.eta,
            spin_per_m: p.creep_input.phi_per_m,
            friction_coefficient: p.creep_input.friction_coefficient,
        }
    }
}

/// One wheel in a report: its patches (the loaded ones) and resultants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelReport {
    /// Every loaded patch, most loaded first.
    pub patches: Vec<PatchReport>,
    /// Lateral force Y of the rail on the wheel, track plane, positive to the left, N.
    pub lateral_force_n: f64,
    /// Vertical force Q of the rail on the wheel, N.
    pub vertical_force_n: f64,
    /// Y/Q in the Nadal sense: positive when the rail pushes the wheel toward the track centre.
    pub y_over_q: f64,
    /// Vertical elastic approach of this wheel, mm.
    pub approach_mm: f64,
}

impl WheelReport {
    /// From the wheel's patches and resultants; `sgn` = +1 left, −1 right.
    pub(crate) fn new(patches: &[PatchContact], fy: f64, fz: f64, approach_m: f64, sgn: f64) -> Self {
        let mut p: Vec<PatchReport> = patches
            .iter()
            .filter(|p| p.creep_input.normal_load_n > 0.0)
            .map(PatchReport::from)
            .collect();
        p.sort_by(|a, b| b.normal_n.total_cmp(&a.normal_n));
        WheelReport {
            patches: p,
            lateral_force_n: fy,
            vertical_force_n: fz,
            y_over_q: if fz > 0.0 { -sgn * fy / fz } else { 0.0 },
            approach_mm: approach_m * 1e3,
        }
    }
}

use super::{rail_default as d_rail, wheel_default as d_wheel};
fn d_creep() -> CreepLaw {
    CreepLaw::Fastsim
}
fn d_friction() -> f64 {
    0.3
}
fn d_speed() -> f64 {
    30.0
}

/// A wheelset-contact analysis. Defaults: S1002 on UIC60 1:40, the geometry command's standard
/// gauge setup, steel (G = 82 GPa, ν = 0.28), μ = 0.3, FASTSIM (25 × 25) creep, 30 m/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelsetContactRequest {
    /// Wheel profile (both wheels).
    #[serde(default = "d_wheel")]
    pub wheel: ProfileSource,
    /// Rail (or roller) profile.
    #[serde(default = "d_rail")]
    pub rail: ProfileSource,
    /// Track gauge between the gauge points, mm (default 1435).
    #[serde(default)]
    pub gauge_mm: Option<f64>,
    /// Depth of the gauge point, mm (default 14).
    #[serde(default)]
    pub gauge_height_mm: Option<f64>,
    /// Distance between the back faces, mm (default 1360).
    #[serde(default)]
    pub flange_back_mm: Option<f64>,
    /// Nominal rolling radius, mm (default the full-scale preset's, 500 mm, as the campaign and
    /// `curving` use; CONTACT's Manchester case has 460 mm).
    #[serde(default)]
    pub wheel_radius_mm: Option<f64>,
    /// Inclination applied to the rail profile as given (default none).
    #[serde(default)]
    pub rail_inclination: Option<String>,
    /// Roller radius of a roller rig, mm (absent: track).
    #[serde(default)]
    pub roller_radius_mm: Option<f64>,
    /// Lateral shift of the wheelset at rail level, mm (positive toward the left rail; the
    /// geometry table's coordinate). Exactly one of `y_mm` and `y_ws_mm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_mm: Option<f64>,
    /// Lateral shift of the wheelset centre, mm (positive toward the left rail; CONTACT's `Y`
    /// with the opposite sign), with `roll_mrad`: the shift at rail level is
    /// y = y_ws − r0·roll. Exactly one of `y_mm` and `y_ws_mm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_ws_mm: Option<f64>,
    /// Prescribed roll of the wheelset, mrad (positive when the left wheel is lower, as the
    /// geometry table; CONTACT's `ROLL` × −1000). Required with `y_ws_mm`, refused with `y_mm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_mrad: Option<f64>,
    /// Spin of the wheelset: `free` (default, Σ Fx·r = 0 over both wheels), `nominal`
    /// (Ω = V/r0) or CONTACT's pitch rate `VPITCH` in rad/s (negative rolling forward).
    #[serde(default)]
    pub pitch: Pitch,
    /// Yaw of the wheelset, mrad (positive counter-clockwise seen from above).
    #[serde(default)]
    pub yaw_mrad: f64,
    /// Vertical load of each wheel, N.
    pub vertical_load_n: f64,
    /// Rolling speed, m/s.
    #[serde(default = "d_speed")]
    pub speed_m_s: f64,
    /// Creep law (default `fastsim`).
    #[serde(default = "d_creep")]
    pub creep: CreepLaw,
    /// Coefficient of friction.
    #[serde(default = "d_friction")]
    pub friction: f64,
    /// Flange lubrication: patches from `from_contact_angle_rad` on run at its `friction`
    /// (default: none, every patch at `friction`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_lubrication: Option<FlangeLubrication>,
}

/// The spin of the wheelset in a wheelset-contact analysis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Pitch {
    /// Free rolling: the spin radius at which Σ Fx·r = 0 over both wheels' patches.
    #[default]
    Free,
    /// The nominal radius: Ω = V/r0.
    Nominal,
    /// A prescribed pitch rate, rad/s, in CONTACT's convention (`VPITCH`: about the axis
    /// toward the right rail, negative rolling forward; Ω = −VPITCH).
    Rate(f64),
}

impl Pitch {
    /// Parse `free`, `nominal` or a pitch rate in rad/s (the CLI's `--pitch`).
    pub fn parse(s: &str) -> Result<Pitch, FieldError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "free" => Ok(Pitch::Free),
            "nominal" => Ok(Pitch::Nominal),
            t => t.parse::<f64>().map(Pitch::Rate).map_err(|_| {
                FieldError::new(
                    "pitch",
                    format!("must be free, nominal or a pitch rate in rad/s, got {s:?}"),
                )
            }),
        }
    }

    /// `free`, `nominal` or `rate`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Pitch::Free => "free",
            Pitch::Nominal => "nominal",
            Pitch::Rate(_) => "rate",
        }
    }
}

impl Serialize for Pitch {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Pitch::Rate(r) => s.serialize_f64(*r),
            p => s.serialize_str(p.as_str()),
        }
    }
}

impl<'de> Deserialize<'de> for Pitch {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Pitch;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"free\", \"nominal\" or a pitch rate in rad/s")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Pitch, E> {
                match v {
                    "free" => Ok(Pitch::Free),
                    "nominal" => Ok(Pitch::Nominal),
                    _ => Err(E::custom(format!(
                        "pitch must be \"free\", \"nominal\" or a number (rad/s), got {v:?}"
                    ))),
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Pitch, E> {
                Ok(Pitch::Rate(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Pitch, E> {
                Ok(Pitch::Rate(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Pitch, E> {
                Ok(Pitch::Rate(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// Result of a wheelset-contact analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelsetContactReport {
    /// Lateral shift at rail level, mm (the table's coordinate; y_ws − r0·roll when `y_ws_mm`
    /// was given).
    pub y_mm: f64,
    /// Lateral shift of the wheelset centre, mm, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_ws_mm: Option<f64>,
    /// Prescribed roll, mrad, when given (positive: the left wheel lower).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_mrad: Option<f64>,
    /// Yaw, mrad.
    pub yaw_mrad: f64,
    /// Roll of the wheelset in the contact table at `y_mm`, rad (positive when the left wheel is
    /// lower).
    pub roll_rad: f64,
    /// How the spin was set: `free`, `nominal` or `rate`.
    pub pitch: String,
    /// Rolling radius of the wheelset's spin r_e, mm (Ω = V/r_e; ξ = 1 − r/r_e).
    pub spin_radius_mm: f64,
    /// Pitch rate in CONTACT's convention (`VPITCH`), rad/s: −V/r_e.
    pub pitch_rate_rad_s: f64,
    /// Net torque of the longitudinal creep forces about the axle, Σ Fx·r over both wheels, N·m
    /// (≈ 0 with `free` pitch).
    pub spin_torque_nm: f64,
    /// Vertical elastic approach of the axle centre, mm: the mean of the two wheels' approaches
    /// (each side's own is in `left`/`right`).
    pub approach_mm: f64,
    /// Creep law.
    pub creep: String,
    /// Left wheel.
    pub left: WheelReport,
    /// Right wheel.
    pub right: WheelReport,
}

impl WheelsetContactRequest {
    /// A request for the defaults at shift `y_mm` and vertical load `vertical_load_n`.
    pub fn new(y_mm: f64, vertical_load_n: f64) -> Self {
        Self {
            wheel: d_wheel(),
            rail: d_rail(),
            gauge_mm: None,
            gauge_height_mm: None,
            flange_back_mm: None,
            wheel_radius_mm: None,
            rail_inclination: None,
            roller_radius_mm: None,
            y_mm: Some(y_mm),
            y_ws_mm: None,
            roll_mrad: None,
            pitch: Pitch::Free,
            yaw_mrad: 0.0,
            vertical_load_n,
            speed_m_s: d_speed(),
            creep: d_creep(),
            friction: d_friction(),
            flange_lubrication: None,
        }
    }

    /// A request for the defaults with the wheelset centre at `y_ws_mm`, roll `roll_mrad` and
    /// vertical load `vertical_load_n`.
    pub fn at_centre(y_ws_mm: f64, roll_mrad: f64, vertical_load_n: f64) -> Self {
        let mut r = Self::new(0.0, vertical_load_n);
        r.y_mm = None;
        r.y_ws_mm = Some(y_ws_mm);
        r.roll_mrad = Some(roll_mrad);
        r
    }

    /// The nominal radius of the request, mm.
    fn nominal_radius_mm(&self) -> f64 {
        self.wheel_radius_mm
            .unwrap_or(VehicleParams::full_scale().wheel_radius_m * 1e3)
    }

    /// The shift at rail level, mm: `y_mm`, or y_ws − r0·roll.
    pub fn rail_level_shift_mm(&self) -> Result<f64, FieldError> {
        match (self.y_mm, self.y_ws_mm, self.roll_mrad) {
            (Some(y), None, None) => Ok(y),
            (Some(_), Some(_), _) => Err(FieldError::new(
                "y_ws_mm",
                "give exactly one of y_mm (shift at rail level) and y_ws_mm (shift of the wheelset centre)",
            )),
            (Some(_), None, Some(_)) => Err(FieldError::new(
                "roll_mrad",
                "only with y_ws_mm: with y_mm the wheelset rolls as the contact table says",
            )),
            (None, Some(_), None) => Err(FieldError::new(
                "roll_mrad",
                "required with y_ws_mm (the shift at rail level is y_ws_mm − r0·roll)",
            )),
            (None, Some(yws), Some(roll)) => Ok(yws - self.nominal_radius_mm() * roll * 1e-3),
            (None, None, _) => Err(FieldError::new(
                "y_mm",
                "required: give y_mm (shift at rail level) or y_ws_mm with roll_mrad (shift of the wheelset centre)",
            )),
        }
    }

    /// The geometry analysis with this request's setup (the lateral range covers |y| + 1 mm).
    fn geometry(&self, y_mm: f64) -> Result<GeometryRequest, FieldError> {
        let mut g = GeometryRequest::new(self.wheel.clone(), self.rail.clone());
        if let Some(v) = self.gauge_mm {
            g.gauge_mm = v;
        }
        if let Some(v) = self.gauge_height_mm {
            g.gauge_height_mm = v;
        }
        if let Some(v) = self.flange_back_mm {
            g.flange_back_mm = v;
        }
        g.wheel_radius_mm = self.nominal_radius_mm();
        g.rail_inclination = match &self.rail_inclination {
            Some(s) => crate::geometry::request::parse_inclination(s)?,
            None => RailInclination::None,
        };
        g.roller_radius_mm = self.roller_radius_mm;
        g.y_max_mm = (y_mm.abs() + 1.0).max(g.y_max_mm);
        Ok(g)
    }

    /// Check the fields (errors name them).
    pub fn validate(&self) -> Result<(), FieldError> {
        if let Some(y) = self.y_mm {
            check_range("y_mm", y, -30.0, 30.0, "mm")?;
        }
        if let Some(y) = self.y_ws_mm {
            check_range("y_ws_mm", y, -30.0, 30.0, "mm")?;
        }
        if let Some(r) = self.roll_mrad {
            check_range("roll_mrad", r, -50.0, 50.0, "mrad")?;
        }
        if let Some(r) = self.wheel_radius_mm {
            check_range("wheel_radius_mm", r, 10.0, 2000.0, "mm")?;
        }
        let y = self.rail_level_shift_mm()?;
        if self.y_ws_mm.is_some() {
            check_range("y_ws_mm", y, -30.0, 30.0, "mm at rail level (y_ws − r0·roll)")?;
        }
        if let Pitch::Rate(w) = self.pitch {
            // Forward rolling within ±50 % of the nominal spin V/r0.
            let nominal = self.speed_m_s.max(0.01) / (self.nominal_radius_mm() * 1e-3);
            check_range("pitch", w, -1.5 * nominal, -0.5 * nominal, "rad/s")?;
        }
        check_range("yaw_mrad", self.yaw_mrad, -100.0, 100.0, "mrad")?;
        check_range("vertical_load_n", self.vertical_load_n, 1e-3, 1e7, "N")?;
        check_range("speed_m_s", self.speed_m_s, 0.01, 300.0, "m/s")?;
        check_range("friction", self.friction, 1e-3, 2.0, "")?;
        if let Some(l) = &self.flange_lubrication {
            l.validate().map_err(|e| e.within("flange_lubrication"))?;
        }
        Ok(())
    }

    /// Run the analysis.
    pub fn run(&self) -> Result<WheelsetContactReport, FieldError> {
        self.validate()?;
        let y_mm = self.rail_level_shift_mm()?;
        let y_field = if self.y_ws_mm.is_some() { "y_ws_mm" } else { "y_mm" };
        let g = self.geometry(y_mm)?;
        let setup = g.setup()?;
        let wheel = self.wheel.load(ProfileKind::Wheel, "wheel")?;
        let rail = self.rail.load(ProfileKind::Rail, "rail")?;
        let table = contact_table(&wheel, &wheel, &rail, &setup).map_err(|e| match e {
            crate::geometry::GeometryError::Setup(f) => f,
            crate::geometry::GeometryError::Rail(m) => FieldError::new("rail", m),
            other => FieldError::new(y_field, other.to_string()),
        })?;
        let mut params = VehicleParams::full_scale();
        params.friction_coefficient = self.friction;
        let law = ContactCreep::new(self.creep.model(self.speed_m_s)?, &params)?;
        let e_star = params.shear_modulus_pa / (1.0 - params.poisson_ratio);
        let psi = self.yaw_mrad * 1e-3;
        let roll = table_roll(&table, y_mm);
        let r0 = setup.wheelset.nominal_radius_mm * 1e-3;
        let named = |mut e: FieldError| {
            e.field = y_field.into();
            e
        };
        let sets = [
            contact_set(&table, true, y_mm).map_err(named)?,
            contact_set(&table, false, y_mm).map_err(named)?,
        ];
        let state = |sgn: f64, r_e: f64, spin_stiffness: bool| WheelState {
            sgn,
            speed_m_s: self.speed_m_s,
            r0_m: r_e,
            l0_m: table.e_mm * 1e-3,
            roller_curvature_per_m: table.rail_longitudinal_curvature_per_mm * 1e3,
            yaw_rate_rad_s: 0.0,
            lateral_slip: -psi,
            yaw_rad: psi,
            vertical_load_n: self.vertical_load_n,
            shear_modulus_pa: params.shear_modulus_pa,
            poisson_ratio: params.poisson_ratio,
            friction: PatchFriction {
                dry: self.friction,
                lubrication: self.flange_lubrication,
            },
            spin_stiffness,
        };
        // Both wheels at the spin radius r_e; with `rec`, their patches.
        let both = |r_e: f64,
                    stiffness: bool,
                    mut rec: Option<&mut [Vec<PatchContact>; 2]>|
         -> Result<[WheelLoads; 2], FieldError> {
            let mut out = [WheelLoads::default(); 2];
            for (k, sgn) in [(0, 1.0), (1, -1.0)] {
                let r = rec.as_deref_mut().map(|r| &mut r[k]);
                out[k] = wheel_loads(&sets[k], &state(sgn, r_e, stiffness), e_star, &law, None, r)
                    .map_err(super::field_error)?;
            }
            Ok(out)
        };
        let r_e = match self.pitch {
            Pitch::Nominal => r0,
            Pitch::Rate(w) => self.speed_m_s / -w,
            Pitch::Free => {
                // Σ Fx·r = 0 over both wheels (the campaign dynamics' solver), started with the
                // Newton step of Kalker's linear theory at r0.
                let mut first = true;
                free_spin::solve(r0, r0, |r| {
                    let w = both(r, first, None)?;
                    let slope_n = if first {
                        -(w[0].spin_stiffness_nm2 + w[1].spin_stiffness_nm2) / (r * r)
                    } else {
                        0.0
                    };
                    first = false;
                    Ok::<_, FieldError>(SpinTorque {
                        torque_nm: w[0].spin_torque_nm + w[1].spin_torque_nm,
                        largest_nm: w[0].largest_patch_torque_nm.max(w[1].largest_patch_torque_nm),
                        slope_n,
                    })
                })?
                .radius_m
            }
        };
        let mut recs = [Vec::new(), Vec::new()];
        let w = both(r_e, false, Some(&mut recs))?;
        let [rec_l, rec_r] = recs;
        let left = WheelReport::new(&rec_l, w[0].fy_n, w[0].fz_n, w[0].approach_m, 1.0);
        let right = WheelReport::new(&rec_r, w[1].fy_n, w[1].fz_n, w[1].approach_m, -1.0);
        Ok(WheelsetContactReport {
            y_mm,
            y_ws_mm: self.y_ws_mm,
            roll_mrad: self.roll_mrad,
            yaw_mrad: self.yaw_mrad,
            roll_rad: roll,
            pitch: self.pitch.as_str().into(),
            spin_radius_mm: r_e * 1e3,
            pitch_rate_rad_s: -self.speed_m_s / r_e,
            spin_torque_nm: w[0].spin_torque_nm + w[1].spin_torque_nm,
            approach_mm: 0.5 * (left.approach_mm + right.approach_mm),
            creep: self.creep.as_str().into(),
            left,
            right,
        })
    }
}

/// The table's roll at `y_mm`, interpolated.
fn table_roll(t: &ContactTable, y_mm: f64) -> f64 {
    t.at(y_mm).map(|r| r.roll_rad).unwrap_or(f64::NAN)
}

/// The contact set of one side at `y_mm` in the dynamics' SI form; the lever arms are measured
/// from the contact half distance of the table at y = 0.
pub(crate) fn contact_set(t: &ContactTable, left: bool, y_mm: f64) -> Result<ContactSet, FieldError> {
    let patches = t
        .patches_at(left, y_mm)
        .map_err(|e| FieldError::new("y_mm", e.to_string()))?;
    let sgn = if left { 1.0 } else { -1.0 };
    let mut set = ContactSet::default();
    for p in &patches {
        set.push(si_contact(p, sgn, y_mm, t.e_mm));
    }
    Ok(set)
}

/// A table patch in the dynamics' units, its lever arm offset relative to `e_mm`.
fn si_contact(p: &TablePatch, sgn: f64, y_mm: f64, e_mm: f64) -> ContactPoint {
    ContactPoint {
        rolling_radius_m: p.rolling_radius_mm * 1e-3,
        contact_angle_rad: p.contact_angle_rad,
        axle_angle_rad: Some(p.axle_angle_rad),
        lateral_offset_m: (p.contact_y_track_mm - sgn * y_mm - e_mm) * 1e-3,
        wheel_transverse_curvature_per_m: p.wheel_curvature_per_mm * 1e3,
        rail_transverse_curvature_per_m: p.rail_curvature_per_mm * 1e3,
        transverse_curvature_sum_per_m: Some(p.curvature_sum_per_mm * 1e3),
        gap_m: p.gap_mm * 1e-3,
        wheel_y_mm: p.contact_y_wheel_mm,
        rail_y_mm: p.contact_y_rail_mm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The three spins on the defaults (S1002 on UIC60 1:40, r0 = 500 mm, 30 m/s) at a yawed
    /// position: `nominal` spins at r0, a prescribed VPITCH at r_e = V/(−VPITCH), and `free`
    /// leaves no net torque about the axle.
    #[test]
    fn pitch_modes_set_the_spin_radius() {
        let mut r = WheelsetContactRequest::new(2.0, 60e3);
        r.yaw_mrad = 1.0;
        r.pitch = Pitch::Nominal;
        let nominal = r.run().unwrap();
        assert_eq!(nominal.spin_radius_mm, 500.0);
        assert!((nominal.pitch_rate_rad_s + 60.0).abs() < 1e-12);
        r.pitch = Pitch::Rate(-59.9);
        let rate = r.run().unwrap();
        assert!((rate.spin_radius_mm - 30e3 / 59.9).abs() < 1e-9);
        r.pitch = Pitch::Free;
        let free = r.run().unwrap();
        let largest = [&free.left, &free.right]
            .iter()
            .flat_map(|w| &w.patches)
            .map(|p| (p.fx_n * p.rolling_radius_mm * 1e-3).abs())
            .fold(0.0, f64::max);
        assert!(largest > 10.0);
        assert!(
            free.spin_torque_nm.abs() <= 1e-6 * largest,
            "{}",
            free.spin_torque_nm
        );
        assert!(nominal.spin_torque_nm.abs() > 1e-3 * largest);
    }

    /// The wheelset centre's shift with a prescribed roll: y = y_ws − r0·roll at rail level.
    #[test]
    fn centre_shift_gives_the_rail_level_shift() {
        let r = WheelsetContactRequest::at_centre(3.0, -2.0, 60e3);
        let rep = r.run().unwrap();
        assert!((rep.y_mm - (3.0 + 500.0 * 2.0e-3)).abs() < 1e-12);
        assert_eq!((rep.y_ws_mm, rep.roll_mrad), (Some(3.0), Some(-2.0)));
        let mut both = r.clone();
        both.y_mm = Some(1.0);
        assert_eq!(both.run().unwrap_err().field, "y_ws_mm");
        let mut no_roll = r.clone();
        no_roll.roll_mrad = None;
        assert_eq!(no_roll.run().unwrap_err().field, "roll_mrad");
    }

    /// `pitch` reads `free`, `nominal` or a number, and refuses anything else naming itself.
    #[test]
    fn pitch_parses_and_deserializes() {
        assert_eq!(Pitch::parse("free").unwrap(), Pitch::Free);
        assert_eq!(Pitch::parse("nominal").unwrap(), Pitch::Nominal);
        assert_eq!(Pitch::parse("-4.348").unwrap(), Pitch::Rate(-4.348));
        assert_eq!(Pitch::parse("fast").unwrap_err().field, "pitch");
        let p: Pitch = serde_json::from_str("-4").unwrap();
        assert_eq!(p, Pitch::Rate(-4.0));
        assert!(serde_json::from_str::<Pitch>("\"fast\"").is_err());
        assert_eq!(serde_json::to_string(&Pitch::Free).unwrap(), "\"free\"");
    }
}
