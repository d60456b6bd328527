//! Rolling contact mechanics: Hertz, Kalker's coefficients, FASTSIM and fast creep laws.
//!
//! - [`hertz`]: contact ellipse, maximum pressure and approach from the normal load and the
//!   principal curvatures (complete elliptic integrals), or from given semi-axes.
//! - [`kalker`]: C11, C22, C23, C33 (Kalker 1990, table E.3), interpolated in a/b and ν.
//! - [`fastsim`]: Kalker's FASTSIM (1982), parabolic or elliptic traction bound, totals and the
//!   per-cell field the wear model needs; also Kalker's normalised form.
//! - [`fastsim1982`]: scalar reference FASTSIM in Kalker's normalised variables, checked
//!   against his 1982 table.
//! - [`strips`]: the strip layouts across the patch — uniform, or Kalker's 1982 layout around
//!   the spin pole with his strip tolerance.
//! - [`creep`]: one [`creep::CreepModel`] trait for FASTSIM, Kalker linear,
//!   Shen–Hedrick–Elkins and Polach.
//! - [`lubrication`]: flange lubrication, the μ and wear factor of a patch from its contact
//!   angle.
//! - [`analysis`]: the request/report of `railwear contact` and `POST /analyses/contact`
//!   (unit-named fields, validation naming the field).
//!
//! Units are SI inside (m, N, Pa, 1/m for spin). **Sign convention**: creepages ξ, η and spin φ
//! are those of the wheel relative to the rail (rigid slip velocity divided by the rolling
//! speed); forces and moments are those of the rail on the wheel (DESIGN.md §2), in the contact
//! frame (x rolling direction, y lateral). In the linear limit Fx = −G c² C11 ξ,
//! Fy = −G c² C22 η − G c³ C23 φ, Mz = G c³ C23 η − G c⁴ C33 φ. CONTACT (eve70a) reports
//! forces on the rail for the rail's creepages: both signs flip together, so a CONTACT case's
//! numbers (ξ, η, φ → Fx, Fy, Mz) carry over unchanged (see [`fastsim`]).
//! No tokio, no axum here: pure functions and typed errors ([`crate::FieldError`], naming the
//! input field).

pub mod analysis;
pub mod creep;
pub mod fastsim;
pub mod fastsim1982;
pub mod hertz;
pub mod kalker;
pub mod lubrication;
pub mod strips;

pub use creep::{
    CreepForces, CreepModel, FastsimModel, KalkerLinear, LinearPatch, Polach, PolachParams, ShenHedrickElkins,
};
pub use fastsim::{CellField, Fastsim, FastsimInput, FastsimResult, Grid, TractionBound};
pub use hertz::{Curvatures, Hertz};
pub use kalker::KalkerCoefficients;
pub use lubrication::{FlangeLubrication, PatchFriction};
