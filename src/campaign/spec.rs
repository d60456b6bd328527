//! The campaign specification (JSON; the body of `POST /campaigns`): profiles, rig, vehicle,
//! speed, distance, wear law, contact, simulation settings and optional running conditions.
//! Every field has a default; the defaults are the seed paper's full-scale case (S1002 and
//! UIC60 1:40 standing in for its P8 wheel and BS110A rail, 52 m/s, 772 m; section 8).

use serde::{Deserialize, Serialize};

use super::limits::Limits;
use super::route::{self, Directions, Route, RouteBins, RouteInput};
use crate::FieldError;
use crate::contact::FlangeLubrication;
use crate::dynamics::adapters::CreepLaw;
use crate::dynamics::{Track, VehicleParams};
use crate::error::{Num, check_range};
use crate::profile::source::ProfileSource;
use crate::wear::{Brr, KTable, KTableRow, Kth, Usfd, WearModel};

/// Longest simulated running time per step and condition, s.
pub const MAX_TIME_PER_STEP_S: f64 = 20.0;
/// Largest number of profile updates a campaign may make.
pub const MAX_STEPS_LIMIT: u32 = 100_000;
/// Paper's full-scale speed, m/s (section 8).
pub const PAPER_SPEED_M_S: f64 = 52.0;
/// Paper's full-scale running distance, m (section 8).
pub const PAPER_DISTANCE_M: f64 = 772.0;

fn d_wheel() -> ProfileSource {
    ProfileSource::Builtin {
        name: "S1002".into(),
        keyed: true,
    }
}
fn d_rail() -> ProfileSource {
    ProfileSource::Builtin {
        name: "UIC60-1:40".into(),
        keyed: true,
    }
}
fn d_speed() -> f64 {
    PAPER_SPEED_M_S
}
fn d_distance() -> f64 {
    PAPER_DISTANCE_M
}

/// Default length of the line whose rail a track campaign's rail profile stands for, m: a
/// regional line of 100 km.
pub const DEFAULT_LINE_LENGTH_M: f64 = 100_000.0;

/// Default axles per passage of the vehicle over the rail: one four-axle car (the presets'
/// axle load is a 32 t car over four axles).
pub const DEFAULT_AXLES_PER_PASSAGE: f64 = 4.0;

/// What the wheels run on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RigSpec {
    /// Track: tangent, or a constant curve (radius m, positive = curve to the left) with cant (mm).
    Track {
        /// Curve radius, m (positive: curving to the left; `null`/absent: tangent).
        #[serde(default)]
        curve_radius_m: Option<f64>,
        /// Cant (superelevation of the outer rail), mm, ≥ 0.
        #[serde(default)]
        cant_mm: f64,
        /// Length of the line whose rail the rail profile stands for, m (default
        /// [`DEFAULT_LINE_LENGTH_M`]): the vehicle passes each point of it once per
        /// `line_length_m` it runs, so the rail's exposure at a distance does not depend on
        /// the distance asked for or on where the campaign stops.
        #[serde(default)]
        line_length_m: Option<f64>,
        /// Axles that pass each point of the rail per passage of the vehicle (default
        /// [`DEFAULT_AXLES_PER_PASSAGE`]: one four-axle car, as the presets' axle load
        /// assumes). The simulated bogie has two; the rail wear it makes is multiplied by
        /// `axles_per_passage / 2`. Raise it to stand for other traffic on the same rail.
        #[serde(default)]
        axles_per_passage: Option<f64>,
    },
    /// Roller rig with rollers of `roller_radius_m` (default: the vehicle's).
    RollerRig {
        /// Roller radius, m.
        #[serde(default)]
        roller_radius_m: Option<f64>,
    },
}

impl Default for RigSpec {
    fn default() -> Self {
        RigSpec::Track {
            curve_radius_m: None,
            cant_mm: 0.0,
            line_length_m: None,
            axles_per_passage: None,
        }
    }
}

/// The vehicle: a preset (optionally rescaled) or a full parameter set. Read by the keys
/// present (`preset`/`scale` or `params`, nothing else), so an error inside names its own field
/// (`vehicle.preset`, `vehicle.params.wheelset_mass_kg`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum VehicleSpec {
    /// A preset of [`crate::dynamics::PRESET_NAMES`].
    Preset {
        /// Preset name.
        preset: String,
        /// Scale α to apply to the full-scale preset (ideal-similarity scaling), ≥ 1.
        #[serde(default)]
        scale: Option<f64>,
    },
    /// Every parameter given.
    Params {
        /// The parameters (SI).
        params: Box<VehicleParams>,
    },
}

impl Default for VehicleSpec {
    fn default() -> Self {
        VehicleSpec::Preset {
            preset: "full-scale".into(),
            scale: None,
        }
    }
}

impl<'de> Deserialize<'de> for VehicleSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(VehicleVisitor)
    }
}

/// A key of [`VehicleSpec`]'s object; any other is an unknown field, named by its path.
#[derive(Deserialize)]
#[serde(field_identifier, rename_all = "snake_case")]
enum VehicleKey {
    Preset,
    Scale,
    Params,
}

struct VehicleVisitor;

impl<'de> serde::de::Visitor<'de> for VehicleVisitor {
    type Value = VehicleSpec;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("{\"preset\": NAME, \"scale\": α} or {\"params\": {...}}")
    }

    // Each value is read through the map, so a path-tracking deserializer sees the key.
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<VehicleSpec, A::Error> {
        use serde::de::Error;
        let mut preset: Option<String> = None;
        let mut scale: Option<Option<f64>> = None;
        let mut params: Option<Box<VehicleParams>> = None;
        while let Some(key) = map.next_key::<VehicleKey>()? {
            match key {
                VehicleKey::Preset if preset.is_some() => return Err(A::Error::duplicate_field("preset")),
                VehicleKey::Scale if scale.is_some() => return Err(A::Error::duplicate_field("scale")),
                VehicleKey::Params if params.is_some() => return Err(A::Error::duplicate_field("params")),
                VehicleKey::Preset => preset = Some(map.next_value()?),
                VehicleKey::Scale => scale = Some(map.next_value()?),
                VehicleKey::Params => params = Some(map.next_value()?),
            }
        }
        match (preset, params) {
            (Some(preset), None) => Ok(VehicleSpec::Preset {
                preset,
                scale: scale.flatten(),
            }),
            (None, Some(params)) if scale.is_none() => Ok(VehicleSpec::Params { params }),
            (None, Some(_)) => Err(A::Error::custom(
                "`scale` applies to a preset; `params` are given at the actual scale",
            )),
            (Some(_), Some(_)) => Err(A::Error::custom(
                "give either `preset` (with an optional `scale`) or `params`, not both",
            )),
            (None, None) => Err(A::Error::missing_field("preset")),
        }
    }
}

/// Name of the wear law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawName {
    /// Archard with the KTH k-map (Jendel 2002). Default.
    #[default]
    Kth,
    /// USFD Tγ/A (Braghin et al. 2006).
    Usfd,
    /// BRR Tγ (Pearce & Sherratt 1991).
    Brr,
}

fn d_max_depth() -> f64 {
    crate::wear::update::DEFAULT_MAX_DEPTH_PER_STEP_MM
}
fn d_smoothing() -> f64 {
    0.0
}
fn d_spacing() -> f64 {
    crate::wear::distribution::DEFAULT_SPACING_MM
}

/// Wear-law and profile-update settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WearSpec {
    /// `kth` (default), `usfd` or `brr`.
    #[serde(default)]
    pub law: LawName,
    /// Wheel hardness for KTH, Pa (default the paper's 2.1e9... see [`crate::wear::laws`]).
    #[serde(default)]
    pub hardness_pa: Option<f64>,
    /// Rail/roller hardness for KTH, Pa (default: wheel hardness on track, EN8 650 MPa on a rig).
    #[serde(default)]
    pub rail_hardness_pa: Option<f64>,
    /// KTH k-table rows (default: the paper's/Jendel's map).
    #[serde(default)]
    pub k_table: Option<Vec<KTableRow>>,
    /// Largest wear depth of any profile per update, mm (default 0.1).
    #[serde(default = "d_max_depth")]
    pub max_depth_per_step_mm: f64,
    /// Fixed step distance at `scale` 1, m, instead of depth control (the step run is this
    /// ÷ `scale`).
    #[serde(default)]
    pub fixed_step_m: Option<f64>,
    /// Upper limit of a depth-controlled step at `scale` 1, m (÷ `scale` run).
    #[serde(default)]
    pub max_step_m: Option<f64>,
    /// Extra Gaussian smoothing width of the depth before the update, mm (default 0: every
    /// patch's wear is already spread over the patch's own width, so no feature is narrower
    /// than the patch that made it; a width here stands for lateral wandering beyond that).
    #[serde(default = "d_smoothing")]
    pub smoothing_mm: f64,
    /// Lateral grid of the wear distribution, mm (default 0.1).
    #[serde(default = "d_spacing")]
    pub grid_spacing_mm: f64,
    /// Whether the rail/roller profile wears and is updated too (default true).
    #[serde(default = "d_true")]
    pub wear_rail: bool,
    /// Whether each worn profile is closed by its mate as the cutting tool (default true;
    /// [`crate::wear::envelope`]): the wheels keep no feature the rail's smallest convex radius
    /// could not cut, the rail none the wheels' could not, and the wear that could not be cut
    /// is worn beside it. `false` applies the wear law's depth as it is (to compare with a code
    /// that does not close).
    #[serde(default = "d_true")]
    pub mate_tool: bool,
    /// Factor on every wear law's coefficient, dimensionless (default 1): the scale a
    /// calibration to measured wheels fits. The step controls (`max_depth_per_step_mm`,
    /// `fixed_step_m`, `max_step_m`) act on the wear, so a campaign at scale c wears the same
    /// profiles as at scale 1 and reaches each after 1/c of the distance.
    #[serde(default = "d_one")]
    pub scale: f64,
    /// Further factor on the wear coefficients of flange patches, dimensionless (default 1):
    /// applied in full above `flange_from_contact_angle_rad` + 0.05 rad, not at all below
    /// `flange_from_contact_angle_rad` − 0.05 rad, linear in between (as flange lubrication,
    /// [`crate::contact::lubrication::BLEND_RAD`]).
    #[serde(default = "d_one")]
    pub flange_scale: f64,
    /// Contact angle from which `flange_scale` applies, rad (default 0.35, ≈ 20°: S1002's
    /// flange root, as `contact.flange_lubrication`).
    #[serde(default = "d_flange_from")]
    pub flange_from_contact_angle_rad: f64,
}

fn d_true() -> bool {
    true
}

fn d_one() -> f64 {
    1.0
}

fn d_flange_from() -> f64 {
    crate::contact::lubrication::DEFAULT_FROM_CONTACT_ANGLE_RAD
}

impl Default for WearSpec {
    fn default() -> Self {
        WearSpec {
            law: LawName::Kth,
            hardness_pa: None,
            rail_hardness_pa: None,
            k_table: None,
            max_depth_per_step_mm: d_max_depth(),
            fixed_step_m: None,
            max_step_m: None,
            smoothing_mm: d_smoothing(),
            grid_spacing_mm: d_spacing(),
            wear_rail: true,
            mate_tool: true,
            scale: 1.0,
            flange_scale: 1.0,
            flange_from_contact_angle_rad: d_flange_from(),
        }
    }
}

fn d_grid() -> [usize; 2] {
    [81, 81]
}

/// Creep law of the dynamics and FASTSIM grid of the wear computation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Creep law of the dynamics: `she` (default), `linear`, `polach`, `fastsim`.
    #[serde(default)]
    pub creep_law: CreepLaw,
    /// FASTSIM grid [mx, my] of the wear patches: mx elements along the rolling direction, my
    /// strips across (default 81 × 81, as in the paper). The spread of each patch's wear over
    /// its own width makes my = 25 enough for the curved-line examples; mx = 41 wore their tread
    /// 9 % less (docs/campaigns.md, "How far the figures depend on the numerics").
    #[serde(default = "d_grid")]
    pub fastsim_grid: [usize; 2],
    /// Flange lubrication in every running condition (an on-board flange lubricator): patches
    /// from `from_contact_angle_rad` on run at its `friction` in the dynamics and in FASTSIM,
    /// and their wear coefficients are multiplied by its `wear_factor`. Default: none (dry).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_lubrication: Option<FlangeLubrication>,
}

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            creep_law: CreepLaw::default(),
            fastsim_grid: d_grid(),
            flange_lubrication: None,
        }
    }
}

fn d_time() -> f64 {
    1.0
}
fn d_settle() -> f64 {
    1.0
}
fn d_sample() -> f64 {
    0.005
}
fn d_max_steps() -> u32 {
    10_000
}

/// Dynamics settings of one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSettings {
    /// Simulated running per step and condition whose wear is recorded, s (default 1). Each
    /// condition's track runs on from update to update, so successive updates record
    /// successive stretches: the dry curved-line example records 0.2 s, which gives the 0.5 s
    /// window's answer at half the CPU (docs/campaigns.md, "The recorded window").
    #[serde(default = "d_time")]
    pub time_per_step_s: f64,
    /// Running before recording starts at a cold start (the first update: the transient from
    /// the initial state), s (default 1). Later updates start where the previous one ended, on
    /// the same track, and record from their start.
    #[serde(default = "d_settle")]
    pub settle_s: f64,
    /// Interval of the contact samples (one wear patch per wheel each), s (default 0.005).
    #[serde(default = "d_sample")]
    pub sample_dt_s: f64,
    /// Initial lateral displacement of the bogie (both wheelsets and frame), mm at the actual
    /// scale (default 0).
    #[serde(default)]
    pub initial_lateral_mm: f64,
    /// RMS lateral track (roller) irregularity, mm (default 0: none). Its phases come from
    /// (`seed`, condition): each condition runs on one deterministic track, each update on
    /// the stretch after the previous update's.
    #[serde(default)]
    pub irregularity_rms_mm: f64,
    /// Seed of the per-step randomness.
    #[serde(default)]
    pub seed: u64,
    /// Largest number of profile updates (default 10 000; 0 = only the new profile).
    #[serde(default = "d_max_steps")]
    pub max_steps: u32,
    /// Also compute the linear critical speed of every worn profile (default false).
    #[serde(default)]
    pub critical_speed: bool,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        SimulationSettings {
            time_per_step_s: d_time(),
            settle_s: d_settle(),
            sample_dt_s: d_sample(),
            initial_lateral_mm: 0.0,
            irregularity_rms_mm: 0.0,
            seed: 0,
            max_steps: d_max_steps(),
            critical_speed: false,
        }
    }
}

/// One running case of a mixed campaign (Jendel's method): its wear rate is weighted by
/// `share` of the distance. Absent fields take the top-level values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Condition {
    /// Speed, m/s.
    #[serde(default)]
    pub speed_m_s: Option<f64>,
    /// Curve radius, m (positive: to the left); absent/null: tangent (on track).
    #[serde(default)]
    pub curve_radius_m: Option<f64>,
    /// Cant, mm.
    #[serde(default)]
    pub cant_mm: Option<f64>,
    /// Coefficient of friction.
    #[serde(default)]
    pub friction: Option<f64>,
    /// Flange lubrication here: `true` runs with the lubricant of `contact.flange_lubrication`
    /// (which must be given), `false` dry; absent: as `contact.flange_lubrication` (lubricated
    /// in every condition when it is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_lubrication: Option<bool>,
    /// Share of the distance (0 < share ≤ 1; shares sum to 1).
    pub share: f64,
}

/// A campaign's route: a stored route's id (`GET /routes/{id}`; the service puts the route in
/// the spec at submission) or the route itself ([`RouteInput`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum RouteRef {
    /// A stored route's id.
    Id(i64),
    /// The route inline.
    Inline(Box<RouteInput>),
}

impl<'de> Deserialize<'de> for RouteRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(RouteRefVisitor)
    }
}

struct RouteRefVisitor;

impl<'de> serde::de::Visitor<'de> for RouteRefVisitor {
    type Value = RouteRef;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(
            "a stored route's id (a positive integer) or a route {\"segments\": [...]} / {\"csv\": TEXT}",
        )
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<RouteRef, E> {
        match i64::try_from(v) {
            Ok(id) if id > 0 => Ok(RouteRef::Id(id)),
            _ => Err(E::custom(format!("a route id is a positive integer, got {v}"))),
        }
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<RouteRef, E> {
        if v > 0 {
            Ok(RouteRef::Id(v))
        } else {
            Err(E::custom(format!("a route id is a positive integer, got {v}")))
        }
    }

    // Read through the map, so a path-tracking deserializer names fields inside.
    fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<RouteRef, A::Error> {
        let r = RouteInput::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
        Ok(RouteRef::Inline(Box::new(r)))
    }
}

/// A wear campaign (see the module docs of [`crate::campaign`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// Wheel profile (full scale; default S1002), worn separately on the left and right.
    #[serde(default = "d_wheel")]
    pub wheel: ProfileSource,
    /// Rail or roller profile (full scale; default UIC60 1:40).
    #[serde(default = "d_rail")]
    pub rail: ProfileSource,
    /// Track or roller rig.
    #[serde(default)]
    pub rig: RigSpec,
    /// Vehicle.
    #[serde(default)]
    pub vehicle: VehicleSpec,
    /// Speed (roller surface speed on a rig), m/s (default 52).
    #[serde(default = "d_speed")]
    pub speed_m_s: f64,
    /// Running distance, m (default 772).
    #[serde(default = "d_distance")]
    pub distance_m: f64,
    /// Coefficient of friction (default: the vehicle's, 0.3).
    #[serde(default)]
    pub friction: Option<f64>,
    /// Wear law and update settings.
    #[serde(default)]
    pub wear: WearSpec,
    /// Creep law and FASTSIM grid.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Dynamics settings.
    #[serde(default)]
    pub simulation: SimulationSettings,
    /// Running cases whose wear is summed by share (default: one, from the fields above).
    #[serde(default)]
    pub conditions: Option<Vec<Condition>>,
    /// The line as a route instead of `conditions` ([`super::route`]): its segments binned
    /// into the conditions by `route_bins`, run in `directions`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<RouteRef>,
    /// Which ways the route is run (default `one`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub directions: Option<Directions>,
    /// Class edges of the route's binning (default [`RouteBins::default`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route_bins: Option<RouteBins>,
    /// Maintenance limits that end the campaign when crossed ([`super::limits`]): absent = the
    /// EN 15313 defaults, `null` = none (run to the distance).
    #[serde(default = "d_limits")]
    pub limits: Option<Limits>,
}

fn d_limits() -> Option<Limits> {
    Some(Limits::default())
}

impl Default for CampaignSpec {
    fn default() -> Self {
        serde_json::from_str("{}").expect("empty spec has defaults")
    }
}

/// One resolved running case (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedCondition {
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// Track for the dynamics.
    pub track: Track,
    /// Friction coefficient.
    pub friction: f64,
    /// Flange lubrication of this condition (None: dry).
    pub flange_lubrication: Option<FlangeLubrication>,
    /// Share of the distance.
    pub share: f64,
}

/// The spec checked and resolved: vehicle parameters, wear laws, conditions.
#[derive(Debug, Clone)]
pub struct ValidatedSpec {
    /// Vehicle parameters (scale applied; roller radius from the rig).
    pub params: VehicleParams,
    /// Whether the rig is a roller rig.
    pub roller_rig: bool,
    /// Length of the line the rail stands for, m (track only).
    pub line_length_m: f64,
    /// Axles over each point of the rail per passage of the vehicle (track only).
    pub axles_per_passage: f64,
    /// Wheel wear law.
    pub wheel_law: WearModel,
    /// Rail/roller wear law.
    pub rail_law: WearModel,
    /// Running cases (shares sum to 1).
    pub conditions: Vec<ResolvedCondition>,
}

fn positive(field: &str, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(FieldError::new(
            field,
            format!("must be a positive finite number, got {}", Num(v)),
        ))
    }
}

fn track_of(radius: Option<f64>, cant_mm: f64, gauge_m: f64, field: &str) -> Result<Track, FieldError> {
    check_range(&format!("{field}cant_mm"), cant_mm, 0.0, 200.0, "mm")?;
    match radius {
        None => {
            if cant_mm != 0.0 {
                return Err(FieldError::new(
                    format!("{field}cant_mm"),
                    "cant needs a curve radius",
                ));
            }
            Ok(Track::Tangent)
        }
        Some(r) => {
            crate::dynamics::model::check_curve_radius(&format!("{field}curve_radius_m"), r)?;
            let cant_rad = (cant_mm * 1e-3 / (gauge_m + 0.07)).asin() * r.signum();
            Ok(Track::Curve {
                radius_m: r,
                cant_rad,
            })
        }
    }
}

/// A field of a campaign spec that has no effect on the campaign, and what overrides it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SpecWarning {
    /// The field, as a spec path (`speed_m_s`, `friction`, `rig.curve_radius_m`).
    pub field: String,
    /// What overrides it.
    pub message: String,
}

impl CampaignSpec {
    /// The top-level fields this spec sets that every one of its `conditions` overrides, so
    /// that they do nothing: `speed_m_s` (set: other than the default 52 m/s) where every
    /// condition sets its own speed, `friction` (set: not null) where every condition sets its
    /// own, and a track rig's curve (`rig.curve_radius_m` or `rig.cant_mm` set) where every
    /// condition sets its own radius or cant. None without `conditions`.
    pub fn warnings(&self) -> Vec<SpecWarning> {
        let Some(list) = self.condition_list().filter(|l| !l.is_empty()) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        if self.speed_m_s != d_speed() && list.iter().all(|c| c.speed_m_s.is_some()) {
            out.push(SpecWarning {
                field: "speed_m_s".into(),
                message: format!(
                    "{} m/s is not used: every condition sets its own conditions[i].speed_m_s",
                    Num(self.speed_m_s)
                ),
            });
        }
        if let Some(f) = self.friction
            && list.iter().all(|c| c.friction.is_some())
        {
            out.push(SpecWarning {
                field: "friction".into(),
                message: format!(
                    "{} is not used: every condition sets its own conditions[i].friction",
                    Num(f)
                ),
            });
        }
        if let RigSpec::Track {
            curve_radius_m,
            cant_mm,
            ..
        } = self.rig
            && (curve_radius_m.is_some() || cant_mm != 0.0)
            && list
                .iter()
                .all(|c| c.curve_radius_m.is_some() || c.cant_mm.is_some())
        {
            let field = if curve_radius_m.is_some() {
                "rig.curve_radius_m"
            } else {
                "rig.cant_mm"
            };
            out.push(SpecWarning {
                field: field.into(),
                message: "the rig's curve is not used: every condition sets its own conditions[i].curve_radius_m or cant_mm"
                    .into(),
            });
        }
        out
    }

    /// The spec as it runs: the fields of [`CampaignSpec::warnings`] back at their defaults, so
    /// that two specs that differ only in fields without effect are equal.
    pub fn effective(&self) -> CampaignSpec {
        let mut s = self.clone();
        for w in self.warnings() {
            match w.field.as_str() {
                "speed_m_s" => s.speed_m_s = d_speed(),
                "friction" => s.friction = None,
                _ => {
                    if let RigSpec::Track {
                        curve_radius_m,
                        cant_mm,
                        ..
                    } = &mut s.rig
                    {
                        *curve_radius_m = None;
                        *cant_mm = 0.0;
                    }
                }
            }
        }
        s
    }
    /// The running conditions as written (`conditions`) or derived from the route (None when
    /// neither is given or the route is not valid).
    pub fn condition_list(&self) -> Option<std::borrow::Cow<'_, [Condition]>> {
        match &self.route {
            Some(_) => self
                .route_conditions()
                .ok()
                .flatten()
                .map(|(_, c)| std::borrow::Cow::Owned(c)),
            None => self.conditions.as_deref().map(std::borrow::Cow::Borrowed),
        }
    }

    /// The checked route and the conditions it makes ([`route::conditions`]); None without a
    /// route. Errors name `route…`, `route_bins…`, `directions` or the field in conflict.
    pub fn route_conditions(&self) -> Result<Option<(Route, Vec<Condition>)>, FieldError> {
        let Some(r) = &self.route else {
            if self.directions.is_some() {
                return Err(FieldError::new("directions", "applies to a route: give route"));
            }
            if self.route_bins.is_some() {
                return Err(FieldError::new("route_bins", "applies to a route: give route"));
            }
            return Ok(None);
        };
        if self.conditions.is_some() {
            return Err(FieldError::new("route", "give conditions or a route, not both"));
        }
        match self.rig {
            RigSpec::RollerRig { .. } => {
                return Err(FieldError::new(
                    "route",
                    "a route is a line: it needs rig.kind = track",
                ));
            }
            RigSpec::Track {
                curve_radius_m,
                cant_mm,
                ..
            } => {
                if curve_radius_m.is_some() || cant_mm != 0.0 {
                    let f = if curve_radius_m.is_some() {
                        "rig.curve_radius_m"
                    } else {
                        "rig.cant_mm"
                    };
                    return Err(FieldError::new(
                        f,
                        "the route gives the curves: leave the rig's curve out",
                    ));
                }
            }
        }
        let input = match r {
            RouteRef::Id(id) => {
                return Err(FieldError::new(
                    "route",
                    format!(
                        "route {id} is stored on the service, which puts it in the spec at submission; \
                         `railwear run` needs the route inline (`railwear route import FILE` prints it)"
                    ),
                ));
            }
            RouteRef::Inline(i) => i,
        };
        let route = input.validate().map_err(|e| e.within("route"))?;
        if self.contact.flange_lubrication.is_none()
            && let Some(s) = route.segments.iter().find(|s| s.flange_lubrication == Some(true))
        {
            return Err(FieldError::new(
                "contact.flange_lubrication",
                format!(
                    "the route's segment {}–{} km is greased: give the lubricant (friction, wear_factor) here",
                    Num(s.from_km),
                    Num(s.to_km)
                ),
            ));
        }
        let bins = self.route_bins.clone().unwrap_or_default();
        let conditions =
            route::conditions(&route, self.directions.unwrap_or_default(), &bins, self.speed_m_s)?;
        Ok(Some((route, conditions)))
    }

    /// What the spec runs, in one line: wheel on rail, vehicle, and the route (its name and
    /// the number of conditions it makes), the conditions' number, or the rig's track, e.g.
    /// `S1002 on UIC60-1:40 · full-scale · route Line 7 (7 conditions)`.
    pub fn about(&self) -> String {
        let profile = |p: &ProfileSource| match p {
            ProfileSource::Builtin { name, .. } => name.clone(),
            ProfileSource::Points(_) => "points".into(),
            ProfileSource::Text { name, format, .. } => {
                name.clone().unwrap_or_else(|| format!("{format:?} file"))
            }
        };
        let vehicle = match &self.vehicle {
            VehicleSpec::Preset { preset, scale: None } => preset.clone(),
            VehicleSpec::Preset {
                preset,
                scale: Some(a),
            } => format!("{preset} 1:{}", Num(*a)),
            VehicleSpec::Params { .. } => "own parameters".into(),
        };
        let running = match (&self.route, &self.conditions, &self.rig) {
            (Some(r), _, _) => {
                let name = match r {
                    RouteRef::Id(id) => format!("route {id}"),
                    RouteRef::Inline(i) => match (&i.name, i.id) {
                        (Some(n), _) => format!("route {n}"),
                        (None, Some(id)) => format!("route {id}"),
                        (None, None) => "route".into(),
                    },
                };
                let both = if self.directions == Some(Directions::Both) {
                    ", both ways"
                } else {
                    ""
                };
                match self.route_conditions() {
                    Ok(Some((_, c))) => format!("{name} ({} conditions{both})", c.len()),
                    _ => name,
                }
            }
            (None, Some(c), _) => format!("{} conditions", c.len()),
            (None, None, RigSpec::RollerRig { .. }) => "roller rig".into(),
            (
                None,
                None,
                RigSpec::Track {
                    curve_radius_m: Some(r),
                    ..
                },
            ) => format!("R {} m", Num(*r)),
            (None, None, RigSpec::Track { .. }) => "tangent".into(),
        };
        format!(
            "{} on {} · {vehicle} · {running}",
            profile(&self.wheel),
            profile(&self.rail)
        )
    }

    /// Total running distance, m.
    pub fn total_distance_m(&self) -> f64 {
        self.distance_m
    }

    /// Check every field; errors name it with a dotted path (`wear.k_table[2].p_max_pa`,
    /// `conditions[1].share`). The profiles are loaded and validated here too (a bad point or an
    /// unknown built-in is refused at submission, not found by the run).
    pub fn validate(&self) -> Result<ValidatedSpec, FieldError> {
        self.wheel.load(crate::profile::ProfileKind::Wheel, "wheel")?;
        self.rail.load(crate::profile::ProfileKind::Rail, "rail")?;
        positive("speed_m_s", self.speed_m_s)?;
        check_range("speed_m_s", self.speed_m_s, 0.1, 150.0, "m/s")?;
        positive("distance_m", self.distance_m)?;
        check_range("distance_m", self.distance_m, 1e-3, 1e10, "m")?;
        if let Some(f) = self.friction {
            check_range("friction", f, 0.01, 1.0, "")?;
        }
        if let Some(l) = &self.limits {
            l.validate()?;
        }
        let routed = self.route_conditions()?;
        // Vehicle.
        let mut params = match &self.vehicle {
            VehicleSpec::Preset { preset, scale } => {
                let base = VehicleParams::preset(preset)
                    .map_err(|e| FieldError::new("vehicle.preset", e.message))?;
                match scale {
                    None => base,
                    Some(a) => {
                        check_range("vehicle.scale", *a, 1.0, 20.0, "")?;
                        if base.scale_alpha != 1.0 {
                            return Err(FieldError::new(
                                "vehicle.scale",
                                "only a full-scale preset can be rescaled",
                            ));
                        }
                        crate::dynamics::scale(
                            &base,
                            *a,
                            crate::dynamics::ScalingStrategy::Mmu {
                                ideal_similarity: true,
                            },
                        )
                        .map_err(|e| e.within("vehicle"))?
                    }
                }
            }
            VehicleSpec::Params { params } => (**params).clone(),
        };
        params.validate().map_err(|e| e.within("vehicle.params"))?;
        let (roller_rig, (line_length_m, axles_per_passage), rig_track) = match self.rig {
            RigSpec::Track {
                curve_radius_m,
                cant_mm,
                line_length_m,
                axles_per_passage,
            } => {
                let t = track_of(curve_radius_m, cant_mm, params.track_gauge_m, "rig.")?;
                // A route stands for its own line.
                let l = line_length_m
                    .or(routed.as_ref().map(|(r, _)| route::length_m(r)))
                    .unwrap_or(DEFAULT_LINE_LENGTH_M);
                check_range("rig.line_length_m", l, 1.0, 1e9, "m")?;
                let n = axles_per_passage.unwrap_or(DEFAULT_AXLES_PER_PASSAGE);
                check_range("rig.axles_per_passage", n, 1.0, 1e6, "")?;
                (false, (l, n), t)
            }
            RigSpec::RollerRig { roller_radius_m } => {
                if let Some(r) = roller_radius_m {
                    check_range("rig.roller_radius_m", r, 0.01, 10.0, "m")?;
                    params.roller_radius_m = r;
                }
                (true, (1.0, 2.0), Track::RollerRig)
            }
        };
        let friction = self.friction.unwrap_or(params.friction_coefficient);
        params.friction_coefficient = friction;
        // Wear.
        let w = &self.wear;
        positive("wear.max_depth_per_step_mm", w.max_depth_per_step_mm)?;
        check_range(
            "wear.max_depth_per_step_mm",
            w.max_depth_per_step_mm,
            1e-6,
            2.0,
            "mm",
        )?;
        if let Some(f) = w.fixed_step_m {
            positive("wear.fixed_step_m", f)?;
        }
        if let Some(f) = w.max_step_m {
            positive("wear.max_step_m", f)?;
        }
        check_range("wear.smoothing_mm", w.smoothing_mm, 0.0, 20.0, "mm")?;
        // Wider than any published spread of wear coefficients (Enblom 2004: one decade
        // either side of a map's value); a calibration's search range stays inside.
        check_range("wear.scale", w.scale, 1e-3, 1e3, "")?;
        check_range("wear.flange_scale", w.flange_scale, 1e-3, 1e3, "")?;
        check_range(
            "wear.flange_from_contact_angle_rad",
            w.flange_from_contact_angle_rad,
            crate::contact::lubrication::BLEND_RAD,
            1.5 - crate::contact::lubrication::BLEND_RAD,
            "rad",
        )?;
        check_range("wear.grid_spacing_mm", w.grid_spacing_mm, 0.01, 2.0, "mm")?;
        let hardness = match w.hardness_pa {
            Some(h) => positive("wear.hardness_pa", h)
                .and_then(|h| check_range("wear.hardness_pa", h, 1e7, 1e11, "Pa"))?,
            None => crate::wear::ktable::KTH_HARDNESS_PA,
        };
        let rail_hardness = match w.rail_hardness_pa {
            Some(h) => positive("wear.rail_hardness_pa", h)
                .and_then(|h| check_range("wear.rail_hardness_pa", h, 1e7, 1e11, "Pa"))?,
            None if roller_rig => crate::wear::laws::EN8_HARDNESS_PA,
            None => hardness,
        };
        let k_table = match &w.k_table {
            Some(rows) => {
                for (i, r) in rows.iter().enumerate() {
                    if let Some(p) = r.p_max_pa {
                        if p.is_nan() || p <= r.p_min_pa {
                            return Err(FieldError::new(
                                format!("wear.k_table[{i}].p_max_pa"),
                                format!("must exceed p_min_pa = {}, got {}", Num(r.p_min_pa), Num(p)),
                            ));
                        }
                    }
                    if let Some(v) = r.v_max_m_s {
                        if v.is_nan() || v <= r.v_min_m_s {
                            return Err(FieldError::new(
                                format!("wear.k_table[{i}].v_max_m_s"),
                                format!("must exceed v_min_m_s = {}, got {}", Num(r.v_min_m_s), Num(v)),
                            ));
                        }
                    }
                }
                Some(KTable::new(rows.clone()).map_err(|e| e.within("wear"))?)
            }
            None => None,
        };
        if w.law != LawName::Kth && (w.k_table.is_some() || w.hardness_pa.is_some()) {
            return Err(FieldError::new(
                "wear.law",
                "k_table and hardness_pa apply to the kth law only",
            ));
        }
        // Jendel's map is drawn in p/H (the seizure boundary at p = 0.8·H; Jendel 2002, Fig. 5;
        // seed paper Table 2 prints it as 2.1 GPa for wheel steel): without a table of the user's,
        // each body gets the map with its own boundary, so an EN8 roller (H = 650 MPa) is in the
        // severe region from 520 MPa on. A table given in `k_table` is in absolute pressure and
        // is used as given for both bodies.
        let make = |h: f64| match w.law {
            LawName::Kth => WearModel::Kth(Kth {
                k_table: k_table.clone().unwrap_or_else(|| KTable::kth_scaled(h)),
                hardness_pa: h,
            }),
            LawName::Usfd => WearModel::Usfd(Usfd::default()),
            LawName::Brr => WearModel::Brr(Brr::default()),
        };
        let wheel_law = make(hardness);
        let rail_law = make(rail_hardness);
        // Contact.
        let [mx, my] = self.contact.fastsim_grid;
        crate::contact::Grid { mx, my }
            .validate()
            .map_err(|e| FieldError::new("contact.fastsim_grid", e.message))?;
        if let Some(l) = &self.contact.flange_lubrication {
            l.validate().map_err(|e| e.within("contact.flange_lubrication"))?;
        }
        // Simulation.
        let s = &self.simulation;
        check_range(
            "simulation.time_per_step_s",
            s.time_per_step_s,
            1e-3,
            MAX_TIME_PER_STEP_S,
            "s",
        )?;
        check_range("simulation.settle_s", s.settle_s, 0.0, MAX_TIME_PER_STEP_S, "s")?;
        check_range(
            "simulation.sample_dt_s",
            s.sample_dt_s,
            1e-5,
            s.time_per_step_s,
            "s",
        )?;
        if s.time_per_step_s / s.sample_dt_s > 100_000.0 {
            return Err(FieldError::new(
                "simulation.sample_dt_s",
                "more than 100 000 samples per step",
            ));
        }
        check_range(
            "simulation.initial_lateral_mm",
            s.initial_lateral_mm,
            -50.0,
            50.0,
            "mm",
        )?;
        check_range(
            "simulation.irregularity_rms_mm",
            s.irregularity_rms_mm,
            0.0,
            20.0,
            "mm",
        )?;
        if s.max_steps > MAX_STEPS_LIMIT {
            return Err(FieldError::new(
                "simulation.max_steps",
                format!("must be ≤ {MAX_STEPS_LIMIT}, got {}", s.max_steps),
            ));
        }
        // Conditions.
        let lubricant = self.contact.flange_lubrication;
        let (list, cname) = match &routed {
            Some((_, c)) => (Some(c.as_slice()), "route.conditions"),
            None => (self.conditions.as_deref(), "conditions"),
        };
        let conditions = match list {
            None => vec![ResolvedCondition {
                speed_m_s: self.speed_m_s,
                track: rig_track,
                friction,
                flange_lubrication: lubricant,
                share: 1.0,
            }],
            Some(list) => {
                if list.is_empty() {
                    return Err(FieldError::new(
                        "conditions",
                        "must not be empty (omit it for one case)",
                    ));
                }
                if list.len() > route::MAX_CONDITIONS {
                    return Err(FieldError::new("conditions", "at most 64 conditions"));
                }
                let mut out = Vec::with_capacity(list.len());
                let mut sum = 0.0;
                for (i, c) in list.iter().enumerate() {
                    let f = |n: &str| format!("{cname}[{i}].{n}");
                    let speed = c.speed_m_s.unwrap_or(self.speed_m_s);
                    check_range(&f("speed_m_s"), speed, 0.1, 150.0, "m/s")?;
                    let fr = c.friction.unwrap_or(friction);
                    check_range(&f("friction"), fr, 0.01, 1.0, "")?;
                    if !(c.share.is_finite() && c.share > 0.0 && c.share <= 1.0) {
                        return Err(FieldError::new(
                            f("share"),
                            format!("must be in (0, 1], got {}", Num(c.share)),
                        ));
                    }
                    sum += c.share;
                    let track = if roller_rig {
                        if c.curve_radius_m.is_some() || c.cant_mm.is_some() {
                            return Err(FieldError::new(f("curve_radius_m"), "a roller rig has no curves"));
                        }
                        Track::RollerRig
                    } else {
                        let (r, cant) = match self.rig {
                            RigSpec::Track {
                                curve_radius_m,
                                cant_mm,
                                ..
                            } if c.curve_radius_m.is_none() && c.cant_mm.is_none() => {
                                (curve_radius_m, cant_mm)
                            }
                            _ => (c.curve_radius_m, c.cant_mm.unwrap_or(0.0)),
                        };
                        track_of(r, cant, params.track_gauge_m, &format!("{cname}[{i}]."))?
                    };
                    let flange_lubrication = match c.flange_lubrication {
                        None => lubricant,
                        Some(false) => None,
                        Some(true) => Some(lubricant.ok_or_else(|| {
                            FieldError::new(
                                f("flange_lubrication"),
                                "true needs the lubricant (friction, wear_factor) in contact.flange_lubrication",
                            )
                        })?),
                    };
                    out.push(ResolvedCondition {
                        speed_m_s: speed,
                        track,
                        friction: fr,
                        flange_lubrication,
                        share: c.share,
                    });
                }
                if (sum - 1.0).abs() > 1e-6 {
                    return Err(FieldError::new(
                        cname,
                        format!("shares must sum to 1, got {}", Num(sum)),
                    ));
                }
                out
            }
        };
        Ok(ValidatedSpec {
            params,
            roller_rig,
            line_length_m,
            axles_per_passage,
            wheel_law,
            rail_law,
            conditions,
        })
    }
}
