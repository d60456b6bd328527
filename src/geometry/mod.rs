//! Wheelset-on-rails contact geometry: the contact table over lateral shift, rolling-radius
//! difference, contact angles, roll, curvatures, and equivalent conicity (EN 15302).
//!
//! * [`setup`]: wheelset, track / roller rig and lateral grid, with defaults and validation.
//! * [`contact_table`]: the rigid-wheelset contact search (cubic splines of both profiles,
//!   coarse-to-fine minimum-gap search, Newton on the roll) → [`ContactTable`].
//! * [`conicity`]: EN 15302 Annex B (Klingel integration) and Annex C (regression).
//! * [`report`]: [`GeometryReport`] for the CLI and the HTTP API, and a text rendering.
//!
//! Units: mm for all lengths, rad for angles, 1/mm for curvatures.

pub mod conicity;
pub mod report;
pub mod request;
mod search;
pub mod setup;
mod table;

pub use conicity::{ConicityError, ConicityPoint, conicity_klingel, conicity_regression};
pub use report::{GeometryReport, SideReport};
pub use setup::{
    GeometrySetup, LateralRange, LateralReference, RailInclination, SupportSetup, WheelsetSetup,
};
pub use table::{
    Blend, ContactRow, ContactTable, FLANGE_CONTACT_ANGLE_RAD, PATCH_GAP_MAX_PER_R0, PATCH_MATCH_PER_R0,
    SECANT_HALF_WIDTH_PER_R0, SECOND_CONTACT_GAP_MM, SideRow, SideTable, TablePatch, blend_sets,
    contact_table, gauge_point_y_mm,
};

/// Why a contact table could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A setup field is invalid (the field is named).
    #[error(transparent)]
    Setup(#[from] crate::FieldError),
    /// The rail profile is unusable for the requested setup.
    #[error("rail profile: {0}")]
    Rail(String),
    /// At lateral shift `y_mm` the wheel on `side` lies entirely beside its rail.
    #[error("at y = {y_mm} mm the {side} wheel does not overlap its rail laterally")]
    NoOverlap {
        /// Lateral shift, mm.
        y_mm: f64,
        /// "left" or "right".
        side: &'static str,
    },
    /// The roll iteration did not converge at `y_mm`.
    #[error("the roll iteration did not converge at y = {y_mm} mm")]
    NoConvergence {
        /// Lateral shift, mm.
        y_mm: f64,
    },
    /// [`ContactTable::at`] was asked for a shift outside the table.
    #[error("y = {y_mm} mm is outside the contact table ({min_mm}…{max_mm} mm)")]
    OutOfRange {
        /// Requested shift, mm.
        y_mm: f64,
        /// Table start, mm.
        min_mm: f64,
        /// Table end, mm.
        max_mm: f64,
    },
}
