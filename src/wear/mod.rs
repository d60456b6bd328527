//! Wear: KTH/Archard (Jendel 2002), USFD Tγ/A and BRR Tγ laws on FASTSIM cell fields, wear
//! distribution on the profile, profile update, step control and the step metrics.
//!
//! The pieces the campaign loop calls, in order (all pure and deterministic; buffers reused):
//! 1. [`PatchWear::compute`] — per FASTSIM patch ([`crate::contact::CellField`]) and law
//!    ([`WearModel`] / any [`WearLaw`]): depth per passage of every strip (m) and its lateral
//!    position in the patch ([`patch`], [`laws`], [`ktable`]).
//! 2. [`WearAccumulator::add_patch`] — places the strips on the profile's lateral grid around
//!    the contact point along the contact tangent, weighted by the passages the sample stands
//!    for ([`Body::weight`]: distance/(2πr) for a wheel or roller, distance/L for a rail)
//!    ([`distribution`]).
//! 3. [`StepControl::step_m`] — step distance from the deepest accumulated depth over the
//!    simulated distance; [`apply_wear`] — extrapolate (scale = d_step/d_sim), smooth, offset
//!    along the normal, resample, validate ([`update`]).
//! 4. [`metrics`] — depth statistics, worn area/volume/mass, rolling radius at the taping line,
//!    EN 15313 Sh, Sd, qR.
//!
//! The rail or roller wears from the same patch: the sliding distance per cell is the same for
//! both bodies, so compute a second [`PatchWear`] with the rail's law (its own hardness, e.g.
//! [`Kth::en8_roller`]) and place it on the rail's accumulator at the contact point and contact
//! angle on the rail profile, weighted by [`Body::Roller`] or [`Body::Rail`]. Left-side
//! contacts are placed on the canonical (right-hand) profile; [`LateralSense`] says whether the
//! contact frame's lateral axis points toward the profile's field side.
//!
//! A typical step: keep one [`WearAccumulator`] per profile, call `compute` + `add_patch` per
//! contact and time sample (weight = [`Body::weight`] of the distance run in the sample), then
//! `d_step = StepControl::step_m(max over profiles of max_depth_mm(), d_sim, remaining)`,
//! `apply_wear(profile, acc, d_step / d_sim, opts)` per profile, and the metrics of the worn
//! profiles; `WearAccumulator::add_scaled(acc, d_step / d_sim)` keeps a cumulative depth.
//!
//! Units: SI inside the laws (m, Pa, m/s, kg/m³); profile coordinates and depths on the profile
//! in mm. No tokio, no I/O.

pub mod distribution;
pub mod envelope;
pub mod ktable;
pub mod laws;
pub mod metrics;
pub mod patch;
pub mod update;

pub use distribution::{Body, LateralSense, WearAccumulator};
pub use ktable::{KTable, KTableRow};
pub use laws::{Brr, Kth, Usfd, WearLaw, WearModel};
pub use metrics::{
    DepthStats, FlangeMetrics, ProfileMetrics, WornAmount, applied_amount, depth_stats, flange_metrics,
    profile_metrics, worn_amount,
};
pub use patch::PatchWear;
pub use update::{StepControl, UpdateOptions, apply_wear, apply_wear_recorded};

use crate::FieldError;
use crate::profile::ProfileError;

/// Errors of the wear module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WearError {
    /// A bad input value; `field` names it.
    #[error(transparent)]
    Input(#[from] FieldError),
    /// The worn profile failed validation (the wear step would make it invalid).
    #[error("worn profile '{name}' is invalid: {source}")]
    WornProfile {
        /// Name of the profile being worn.
        name: String,
        /// Why the worn points are not a valid profile.
        source: ProfileError,
    },
}
