//! Similarity scaling of a vehicle to a scaled roller rig (Jaschinski, Chollet, Iwnicki,
//! Wickens, von Würzen 1999, "The application of roller rigs to railway vehicle dynamics",
//! Vehicle System Dynamics 31, §3; the MMU strategy of the paper's Table 1).
//!
//! Under the MMU strategy with scale α (rig = full scale / α in length), time is unscaled:
//! length ×1/α, mass ×1/α³, inertia ×1/α⁵, stiffness and damping ×1/α³, speed ×1/α, force ×1/α⁴,
//! and exact similarity also needs G ×1/α² and g ×1/α. A real rig keeps steel and gravity
//! (`ideal_similarity = false`), which is why its critical speed is not exactly 1/α of the
//! vehicle's.

use super::params::VehicleParams;
use crate::FieldError;
use crate::error::check_range;
use serde::{Deserialize, Serialize};

/// How the quantities scale with the geometric scale α.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum ScalingStrategy {
    /// Manchester Metropolitan University strategy (time scale 1), Jaschinski et al. 1999.
    Mmu {
        /// Scale G by 1/α² and g by 1/α too (exact similarity); `false` keeps real steel and g.
        ideal_similarity: bool,
    },
}

/// Multiplicative factors (rig value = full-scale value × factor) of one scaling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScaleFactors {
    /// Lengths (and profile coordinates), ×1/α.
    pub length: f64,
    /// Time, ×1 (MMU).
    pub time: f64,
    /// Masses, ×1/α³.
    pub mass: f64,
    /// Moments of inertia, ×1/α⁵.
    pub inertia: f64,
    /// Translational stiffness, ×1/α³ (= mass/time²).
    pub stiffness: f64,
    /// Translational damping, ×1/α³.
    pub damping: f64,
    /// Rotational stiffness (N·m/rad), ×1/α⁵ (stiffness × length²).
    pub rotational_stiffness: f64,
    /// Speeds, ×1/α.
    pub speed: f64,
    /// Forces, ×1/α⁴ (mass × length / time²).
    pub force: f64,
    /// Shear modulus, ×1/α² under ideal similarity, else 1.
    pub shear_modulus: f64,
    /// Gravity, ×1/α under ideal similarity, else 1.
    pub gravity: f64,
}

impl ScalingStrategy {
    /// The factors for scale `alpha` (α > 0; α = 5 for the paper's 1/5 rig).
    pub fn factors(&self, alpha: f64) -> Result<ScaleFactors, FieldError> {
        check_range("alpha", alpha, 1e-3, 1e3, "")?;
        let ScalingStrategy::Mmu { ideal_similarity } = *self;
        let l = 1.0 / alpha;
        Ok(ScaleFactors {
            length: l,
            time: 1.0,
            mass: l.powi(3),
            inertia: l.powi(5),
            stiffness: l.powi(3),
            damping: l.powi(3),
            rotational_stiffness: l.powi(5),
            speed: l,
            force: l.powi(4),
            shear_modulus: if ideal_similarity { l * l } else { 1.0 },
            gravity: if ideal_similarity { l } else { 1.0 },
        })
    }
}

/// Derive a rig of scale α from vehicle `v` (usually full scale) by `strategy`. The result's
/// `scale_alpha` is `v.scale_alpha·α`. Profiles must be scaled by [`ScaleFactors::length`]
/// too (e.g. `ConicalProfile::scaled`, or the profile module's scaling for tables).
pub fn scale(v: &VehicleParams, alpha: f64, strategy: ScalingStrategy) -> Result<VehicleParams, FieldError> {
    v.validate()?;
    let f = strategy.factors(alpha)?;
    Ok(VehicleParams {
        wheelset_mass_kg: v.wheelset_mass_kg * f.mass,
        frame_mass_kg: v.frame_mass_kg * f.mass,
        wheelset_yaw_inertia_kg_m2: v.wheelset_yaw_inertia_kg_m2 * f.inertia,
        frame_yaw_inertia_kg_m2: v.frame_yaw_inertia_kg_m2 * f.inertia,
        primary_lateral_stiffness_n_m: v.primary_lateral_stiffness_n_m * f.stiffness,
        primary_longitudinal_stiffness_n_m: v.primary_longitudinal_stiffness_n_m * f.stiffness,
        primary_lateral_damping_n_s_m: v.primary_lateral_damping_n_s_m * f.damping,
        primary_longitudinal_damping_n_s_m: v.primary_longitudinal_damping_n_s_m * f.damping,
        semi_wheelbase_m: v.semi_wheelbase_m * f.length,
        primary_longitudinal_semi_spacing_m: v.primary_longitudinal_semi_spacing_m * f.length,
        wheel_radius_m: v.wheel_radius_m * f.length,
        roller_radius_m: v.roller_radius_m * f.length,
        contact_half_distance_m: v.contact_half_distance_m * f.length,
        track_gauge_m: v.track_gauge_m * f.length,
        axle_load_mass_kg: v.axle_load_mass_kg * f.mass,
        gravity_m_s2: v.gravity_m_s2 * f.gravity,
        shear_modulus_pa: v.shear_modulus_pa * f.shear_modulus,
        poisson_ratio: v.poisson_ratio,
        friction_coefficient: v.friction_coefficient,
        secondary_lateral_stiffness_n_m: v.secondary_lateral_stiffness_n_m * f.stiffness,
        secondary_lateral_damping_n_s_m: v.secondary_lateral_damping_n_s_m * f.damping,
        secondary_yaw_stiffness_n_m_rad: v.secondary_yaw_stiffness_n_m_rad * f.rotational_stiffness,
        secondary_yaw_damping_n_m_s_rad: v.secondary_yaw_damping_n_m_s_rad * f.rotational_stiffness,
        scale_alpha: v.scale_alpha * alpha,
        centre_of_gravity_height_m: v.centre_of_gravity_height_m * f.length,
    })
}
