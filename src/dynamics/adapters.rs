//! The dynamics' seams to the rest of the crate, by room: the contact set from the table
//! ([`super::table_geometry`]), the creep adapter ([`super::creep_adapter`]) and the analyses
//! ([`super::analysis`]). This module re-exports them under their former path.

pub use super::analysis::*;
pub use super::creep_adapter::*;
pub use super::table_geometry::*;
