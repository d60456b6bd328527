//! The two seams between the dynamics and the rest of the crate: wheel/rail contact geometry
//! ([`WheelRailGeometry`]) and tangential contact ([`CreepForceLaw`]).
//!
//! The geometry module's `ContactTable` and the contact module's creep laws (FASTSIM,
//! Shen–Hedrick–Elkins, Polach) implement them in [`super::table_geometry`] and
//! [`super::creep_adapter`]. Here are the self-contained implementations the tests use: [`ConicalProfile`] (Δr = 2λy, Klingel's classical case) and [`LinearCreep`] (Kalker's
//! linear theory with given coefficients), plus [`SaturatedCreep`] (linear creep with
//! Johnson–Vermeulen saturation of the resultant, so that limit cycles are bounded).
//!
//! Conventions (see the module docs of [`crate::dynamics`]): forces are those of the rail
//! (roller) on the wheel; creepages are (wheel material velocity − rail material velocity)/V at
//! the contact point, in the contact-plane axes (x along the rolling direction, y lateral in the
//! contact plane, n the contact normal pointing into the wheel).

use crate::FieldError;
use crate::error::check_range;
use serde::{Deserialize, Serialize};

/// Which wheel of a wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelSide {
    /// Left wheel, at y = +l0 (y points to the left, see the module docs).
    #[default]
    Left,
    /// Right wheel, at y = −l0.
    Right,
}

/// One contact of one wheel at a given lateral shift of the wheelset (one element of its
/// [`ContactSet`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactPoint {
    /// Rolling radius at the contact point, m.
    pub rolling_radius_m: f64,
    /// Contact angle relative to the track plane, rad; positive when the contact normal on
    /// the wheel leans toward the track centre (tread cone and flange give positive angles).
    pub contact_angle_rad: f64,
    /// Contact angle relative to the wheelset axle, rad (same sign): the angle of the spin
    /// creepage, since the wheel spins about its axle (Kalker 1990, §1.4). It differs from
    /// `contact_angle_rad` by the wheelset roll. `None`: geometries without roll, the same angle.
    #[serde(default)]
    pub axle_angle_rad: Option<f64>,
    /// Lateral offset of the contact point from its nominal position ±l0, m, positive away
    /// from the track centre (so the lateral lever arm of this contact is l0 + offset).
    pub lateral_offset_m: f64,
    /// Transverse curvature of the wheel profile at the contact, 1/m (convex positive).
    pub wheel_transverse_curvature_per_m: f64,
    /// Transverse curvature of the rail/roller profile at the contact, 1/m (convex positive).
    pub rail_transverse_curvature_per_m: f64,
    /// Transverse curvature sum of the equivalent Hertz ellipse, 1/m, when the geometry
    /// measures it (the contact table: the larger of the pointwise sum and the gap's secant
    /// curvature); `None`: the pointwise sum of the two fields above.
    #[serde(default)]
    pub transverse_curvature_sum_per_m: Option<f64>,
    /// Vertical undeformed gap of this contact above the wheel's lowest one, m (0 for a
    /// single contact).
    #[serde(default)]
    pub gap_m: f64,
    /// Contact point on the wheel profile (profile y, canonical orientation), mm; 0 when the
    /// geometry has no profiles (analytic models).
    #[serde(default)]
    pub wheel_y_mm: f64,
    /// Contact point on the rail/roller profile, mm; 0 for analytic models.
    #[serde(default)]
    pub rail_y_mm: f64,
}

impl ContactPoint {
    /// Angle of the spin creepage, rad: [`Self::axle_angle_rad`], else the contact angle.
    pub fn spin_angle_rad(&self) -> f64 {
        self.axle_angle_rad.unwrap_or(self.contact_angle_rad)
    }

    /// Transverse curvature sum used by Hertz, 1/m.
    pub fn transverse_curvature_sum(&self) -> f64 {
        self.transverse_curvature_sum_per_m
            .unwrap_or(self.wheel_transverse_curvature_per_m + self.rail_transverse_curvature_per_m)
    }
}

impl crate::geometry::Blend for ContactPoint {
    fn key_mm(&self) -> f64 {
        self.wheel_y_mm
    }
    fn gap(&self) -> f64 {
        self.gap_m
    }
    fn with_gap(mut self, gap: f64) -> Self {
        self.gap_m = gap;
        self
    }
    fn lerp(&self, o: &Self, t: f64) -> Self {
        let l = |a: f64, b: f64| a + t * (b - a);
        ContactPoint {
            rolling_radius_m: l(self.rolling_radius_m, o.rolling_radius_m),
            contact_angle_rad: l(self.contact_angle_rad, o.contact_angle_rad),
            axle_angle_rad: match (self.axle_angle_rad, o.axle_angle_rad) {
                (Some(a), Some(b)) => Some(l(a, b)),
                _ => None,
            },
            lateral_offset_m: l(self.lateral_offset_m, o.lateral_offset_m),
            wheel_transverse_curvature_per_m: l(
                self.wheel_transverse_curvature_per_m,
                o.wheel_transverse_curvature_per_m,
            ),
            rail_transverse_curvature_per_m: l(
                self.rail_transverse_curvature_per_m,
                o.rail_transverse_curvature_per_m,
            ),
            transverse_curvature_sum_per_m: match (
                self.transverse_curvature_sum_per_m,
                o.transverse_curvature_sum_per_m,
            ) {
                (Some(a), Some(b)) => Some(l(a, b)),
                _ => None,
            },
            gap_m: l(self.gap_m, o.gap_m),
            wheel_y_mm: l(self.wheel_y_mm, o.wheel_y_mm),
            rail_y_mm: l(self.rail_y_mm, o.rail_y_mm),
        }
    }
}

/// Largest number of contacts of one wheel in a [`ContactSet`].
pub const MAX_CONTACTS: usize = 6;

/// The separate contacts of one wheel at one lateral shift (tread, second tread point, flange
/// root or flank), without allocation. When more than [`MAX_CONTACTS`] are pushed the ones with
/// the largest gaps are dropped.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactSet {
    len: usize,
    points: [ContactPoint; MAX_CONTACTS],
}

impl ContactSet {
    /// A set of one contact.
    pub fn single(c: ContactPoint) -> Self {
        let mut s = Self::default();
        s.push(c);
        s
    }

    /// Remove every contact.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Add a contact (keeping the [`MAX_CONTACTS`] lowest gaps).
    pub fn push(&mut self, c: ContactPoint) {
        if self.len < MAX_CONTACTS {
            self.points[self.len] = c;
            self.len += 1;
            return;
        }
        let (k, worst) = self
            .points
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |acc, (k, p)| {
                if p.gap_m > acc.1 { (k, p.gap_m) } else { acc }
            });
        if c.gap_m < worst {
            self.points[k] = c;
        }
    }

    /// The contacts.
    pub fn as_slice(&self) -> &[ContactPoint] {
        &self.points[..self.len]
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True without contacts.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The contact with the smallest gap (the rigid contact point).
    pub fn lowest(&self) -> Option<&ContactPoint> {
        self.as_slice().iter().min_by(|a, b| a.gap_m.total_cmp(&b.gap_m))
    }
}

/// Wheelset-on-rails contact geometry as a function of the lateral displacement of the
/// wheelset relative to the track (or rollers), y in m (positive to the left).
///
/// The geometry module's `ContactTable` is the production implementation
/// ([`super::table_geometry::TableGeometry`]); [`ConicalProfile`] is the analytic one.
pub trait WheelRailGeometry {
    /// The lowest (rigid) contact of wheel `side` at lateral shift `y_m`; an error when `y_m` is
    /// outside the geometry's range (e.g. beyond a contact table: flange climbing).
    fn contact(&self, side: WheelSide, y_m: f64) -> Result<ContactPoint, ContactGeometryError>;
    /// Every separate contact of wheel `side` at `y_m` into `out` (cleared first). The default
    /// is the single [`WheelRailGeometry::contact`].
    fn contacts(&self, side: WheelSide, y_m: f64, out: &mut ContactSet) -> Result<(), ContactGeometryError> {
        out.clear();
        out.push(self.contact(side, y_m)?);
        Ok(())
    }
    /// True when [`WheelRailGeometry::contacts`] always returns one contact (the analytic
    /// linearisation then applies; otherwise the linear analysis differentiates the full
    /// model numerically).
    fn single_contact(&self) -> bool {
        true
    }
    /// Roll angle of the wheelset at lateral shift `y_m`, rad (positive: left wheel up).
    /// Not used by the equations of motion (contact angles are relative to the track plane);
    /// for output and adapters.
    fn roll_angle(&self, y_m: f64) -> f64;
    /// Nominal rolling radius r0 (centred wheelset), m.
    fn nominal_rolling_radius(&self) -> f64;
    /// Half the lateral distance between the two nominal contact points, l0, m.
    fn contact_half_distance(&self) -> f64;
    /// Extra lateral force on the wheelset from a separate flange-contact model, N, positive
    /// toward +y. Geometry tables that resolve flange contact through the contact angle
    /// return 0 (the default).
    fn flange_force(&self, _y_m: f64) -> f64 {
        0.0
    }
}

/// Conical wheels on knife-edge rails: r = r0 ± λy, constant contact angle, contact point
/// fixed on the rail (so it moves by ∓y on the wheel), with an optional flange spring.
///
/// This is the classical model of Klingel (1883) and of the linear textbook analyses
/// (Wickens; Iwnicki, Handbook of Railway Vehicle Dynamics, ch. "wheelset dynamics").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConicalProfile {
    /// Nominal rolling radius r0, m. Default 0.5.
    pub r0_m: f64,
    /// Cone slope λ (tan of the cone angle), dimensionless; Δr = r_L − r_R = 2λy. Default 0.15.
    pub lambda: f64,
    /// Half distance between the contact points l0, m. Default 0.75.
    pub l0_m: f64,
    /// Contact angle, rad. `None` (default) uses the cone angle atan(λ).
    pub contact_angle_rad: Option<f64>,
    /// Flange clearance, m: the flange spring acts for |y| beyond it. `None` (default): no flange.
    pub flange_clearance_m: Option<f64>,
    /// Flange lateral stiffness, N/m; required with a clearance. Default `None`.
    pub flange_stiffness_n_m: Option<f64>,
}

impl Default for ConicalProfile {
    fn default() -> Self {
        Self {
            r0_m: 0.5,
            lambda: 0.15,
            l0_m: 0.75,
            contact_angle_rad: None,
            flange_clearance_m: None,
            flange_stiffness_n_m: None,
        }
    }
}

impl ConicalProfile {
    /// Check every field; the error names the field.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("r0_m", self.r0_m, 1e-3, 10.0, "m")?;
        check_range("lambda", self.lambda, 0.0, 1.0, "")?;
        check_range("l0_m", self.l0_m, 1e-3, 10.0, "m")?;
        if let Some(d) = self.contact_angle_rad {
            check_range("contact_angle_rad", d, -1.0, 1.0, "rad")?;
        }
        if let Some(c) = self.flange_clearance_m {
            check_range("flange_clearance_m", c, 0.0, 1.0, "m")?;
            match self.flange_stiffness_n_m {
                Some(k) => {
                    check_range("flange_stiffness_n_m", k, 0.0, 1e12, "N/m")?;
                }
                None => {
                    return Err(FieldError::new(
                        "flange_stiffness_n_m",
                        "required when flange_clearance_m is given",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The same profile scaled by 1/α in length (cone slope and angle unchanged, flange
    /// stiffness scaled as a stiffness, ×1/α³ under the MMU strategy via `stiffness_factor`).
    pub fn scaled(&self, length_factor: f64, stiffness_factor: f64) -> Self {
        Self {
            r0_m: self.r0_m * length_factor,
            lambda: self.lambda,
            l0_m: self.l0_m * length_factor,
            contact_angle_rad: self.contact_angle_rad,
            flange_clearance_m: self.flange_clearance_m.map(|c| c * length_factor),
            flange_stiffness_n_m: self.flange_stiffness_n_m.map(|k| k * stiffness_factor),
        }
    }

    fn delta0(&self) -> f64 {
        self.contact_angle_rad.unwrap_or_else(|| self.lambda.atan())
    }
}

/// Error from the dynamics' contact geometry (e.g. a lateral shift outside the contact table:
/// flange climbing); distinct from [`crate::geometry::GeometryError`], which the table
/// construction raises.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("contact geometry: {0}")]
pub struct ContactGeometryError(pub String);

impl WheelRailGeometry for ConicalProfile {
    fn contact(&self, side: WheelSide, y_m: f64) -> Result<ContactPoint, ContactGeometryError> {
        if !y_m.is_finite() {
            return Err(ContactGeometryError(format!(
                "lateral shift {y_m} m is not finite"
            )));
        }
        let s = match side {
            WheelSide::Left => 1.0,
            WheelSide::Right => -1.0,
        };
        Ok(ContactPoint {
            rolling_radius_m: self.r0_m + s * self.lambda * y_m,
            contact_angle_rad: self.delta0(),
            // The rail stays at ±l0; the wheelset centre moved by y.
            lateral_offset_m: -s * y_m,
            ..Default::default()
        })
    }

    fn roll_angle(&self, y_m: f64) -> f64 {
        // Left wheel rises by λy, right one falls by λy, over the base 2·l0.
        (self.lambda * y_m / self.l0_m).atan()
    }

    fn nominal_rolling_radius(&self) -> f64 {
        self.r0_m
    }

    fn contact_half_distance(&self) -> f64 {
        self.l0_m
    }

    fn flange_force(&self, y_m: f64) -> f64 {
        match (self.flange_clearance_m, self.flange_stiffness_n_m) {
            (Some(c), Some(k)) if y_m.abs() > c => -k * (y_m.abs() - c) * y_m.signum(),
            _ => 0.0,
        }
    }
}

/// Inputs of a creep-force evaluation at one contact.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CreepInput {
    /// Normal load N, N (≥ 0).
    pub normal_load_n: f64,
    /// Longitudinal creepage ξ, dimensionless.
    pub xi: f64,
    /// Lateral creepage η (in the contact plane), dimensionless.
    pub eta: f64,
    /// Spin creepage φ, 1/m.
    pub phi_per_m: f64,
    /// Sum of the two bodies' curvatures in the rolling direction, 1/m (Hertz's 2A): the
    /// wheel's normal curvature along its circumference at a contact of angle δ is cos δ/r
    /// (Meusnier), plus cos δ/R_roller on a roller rig, 0 for a rail.
    pub longitudinal_curvature_sum_per_m: f64,
    /// Sum of the transverse curvatures, 1/m (Hertz's 2B; the equivalent ellipse's).
    pub transverse_curvature_sum_per_m: f64,
    /// Forward speed V, m/s (for laws whose coefficients depend on it).
    pub speed_m_s: f64,
    /// Coefficient of friction μ of this patch, dimensionless: the condition's, or a lubricated
    /// flange's ([`crate::contact::PatchFriction`]). The laws that saturate use it.
    #[serde(default)]
    pub friction_coefficient: f64,
}

pub use crate::contact::CreepForces;

/// A patch made ready for a creep law ([`CreepForceLaw::prepare`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PreparedCreep {
    /// The input it was made from (its ξ is replaced at each evaluation).
    pub input: CreepInput,
    /// The law's Hertz semi-axes (a, b), m, where it computed them.
    pub semi_axes_m: Option<(f64, f64)>,
    /// The law's linear coefficients of the patch, where it has them.
    pub linear: Option<crate::contact::LinearPatch>,
}

impl PreparedCreep {
    /// The input alone, nothing computed.
    pub fn unloaded(input: &CreepInput) -> Self {
        PreparedCreep {
            input: *input,
            semi_axes_m: None,
            linear: None,
        }
    }
}

/// Error from a creep law (e.g. a degenerate Hertz patch in an adapter).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("creep law: {0}")]
pub struct CreepError(pub String);

/// A tangential contact law: creepages and normal load → creep forces.
///
/// Sign convention: forces of the rail on the wheel, opposing the creepage for a passive law
/// (Kalker linear: Fx = −f11ξ, Fy = −f22η − f23φ, Mz = f23η − f33φ). Implementations own their
/// material data (G, ν, μ) and compute their own Hertz patch from the curvatures in
/// [`CreepInput`]; [`super::creep_adapter::ContactCreep`] adapts the contact module's laws
/// (FASTSIM, SHE, Polach). Called 4 times per right-hand-side evaluation of the
/// bogie model, so implementations should not allocate.
pub trait CreepForceLaw {
    /// Creep forces for `input`.
    fn creep_forces(&self, input: &CreepInput) -> Result<CreepForces, CreepError>;

    /// What of `input` does not depend on its longitudinal creepage ξ, for
    /// [`CreepForceLaw::creep_forces_prepared`]: the free-spin iteration evaluates one patch
    /// (load, curvatures, η, φ, μ) at several ξ. The default keeps the input alone.
    fn prepare(&self, input: &CreepInput) -> Result<PreparedCreep, CreepError> {
        Ok(PreparedCreep::unloaded(input))
    }

    /// [`CreepForceLaw::creep_forces`] of the prepared patch at creepage `xi`: the same forces
    /// as for its input with ξ = `xi`, bit for bit.
    fn creep_forces_prepared(&self, prepared: &PreparedCreep, xi: f64) -> Result<CreepForces, CreepError> {
        self.creep_forces(&CreepInput { xi, ..prepared.input })
    }

    /// Partial derivatives of (Fx, Fy, Mz) with respect to (ξ, η, φ, N) at `input`, as rows
    /// `[dF/dξ, dF/dη, dF/dφ, dF/dN]` for F = Fx, Fy, Mz. The default uses central differences;
    /// linear laws override it with exact values. Used by the linear stability analysis.
    fn jacobian(&self, input: &CreepInput) -> Result<[[f64; 4]; 3], CreepError> {
        let mut out = [[0.0; 4]; 3];
        let steps = [1e-7, 1e-7, 1e-7, (input.normal_load_n.abs() * 1e-6).max(1e-6)];
        for (k, h) in steps.iter().enumerate() {
            let mut p = *input;
            let mut m = *input;
            match k {
                0 => {
                    p.xi += h;
                    m.xi -= h;
                }
                1 => {
                    p.eta += h;
                    m.eta -= h;
                }
                2 => {
                    p.phi_per_m += h;
                    m.phi_per_m -= h;
                }
                _ => {
                    p.normal_load_n += h;
                    m.normal_load_n -= h;
                }
            }
            let fp = self.creep_forces(&p)?;
            let fm = self.creep_forces(&m)?;
            out[0][k] = (fp.fx_n - fm.fx_n) / (2.0 * h);
            out[1][k] = (fp.fy_n - fm.fy_n) / (2.0 * h);
            out[2][k] = (fp.mz_nm - fm.mz_nm) / (2.0 * h);
        }
        Ok(out)
    }
}

/// Kalker's linear creep law with given coefficients (N, N·m, N·m, N·m²):
/// Fx = −f11ξ, Fy = −f22η − f23φ, Mz = f23η − f33φ (Kalker 1967; Garg & Dukkipati 1984).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearCreep {
    /// Longitudinal creep coefficient f11 = G·c²·C11, N. Default 1e7.
    pub f11: f64,
    /// Lateral creep coefficient f22 = G·c²·C22, N. Default 1e7.
    pub f22: f64,
    /// Lateral/spin creep coefficient f23 = G·c³·C23, N·m. Default 0.
    pub f23: f64,
    /// Spin creep coefficient f33 = G·c⁴·C33, N·m². Default 0.
    pub f33: f64,
}

impl Default for LinearCreep {
    fn default() -> Self {
        Self {
            f11: 1e7,
            f22: 1e7,
            f23: 0.0,
            f33: 0.0,
        }
    }
}

pub use crate::contact::KalkerCoefficients;

impl LinearCreep {
    /// Coefficients from Kalker's C_ij for a patch with semi-axes `a_m`, `b_m` (m) and shear
    /// modulus `g_pa` (Pa): f11 = Gc²C11, f22 = Gc²C22, f23 = Gc³C23, f33 = Gc⁴C33, c = √(ab).
    pub fn from_kalker(c: KalkerCoefficients, a_m: f64, b_m: f64, g_pa: f64) -> Result<Self, FieldError> {
        check_range("a_m", a_m, 1e-9, 1.0, "m")?;
        check_range("b_m", b_m, 1e-9, 1.0, "m")?;
        check_range("g_pa", g_pa, 1.0, 1e13, "Pa")?;
        let cc = (a_m * b_m).sqrt();
        Ok(Self {
            f11: g_pa * cc * cc * c.c11,
            f22: g_pa * cc * cc * c.c22,
            f23: g_pa * cc.powi(3) * c.c23,
            f33: g_pa * cc.powi(4) * c.c33,
        })
    }

    /// Check every field (finite, f11, f22, f33 ≥ 0).
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("f11", self.f11, 0.0, 1e13, "N")?;
        check_range("f22", self.f22, 0.0, 1e13, "N")?;
        check_range("f23", self.f23, -1e13, 1e13, "N·m")?;
        check_range("f33", self.f33, 0.0, 1e13, "N·m²")?;
        Ok(())
    }
}

impl CreepForceLaw for LinearCreep {
    fn creep_forces(&self, i: &CreepInput) -> Result<CreepForces, CreepError> {
        Ok(CreepForces {
            fx_n: -self.f11 * i.xi,
            fy_n: -self.f22 * i.eta - self.f23 * i.phi_per_m,
            mz_nm: self.f23 * i.eta - self.f33 * i.phi_per_m,
            slip_fraction: None,
        })
    }

    fn jacobian(&self, _i: &CreepInput) -> Result<[[f64; 4]; 3], CreepError> {
        Ok([
            [-self.f11, 0.0, 0.0, 0.0],
            [0.0, -self.f22, -self.f23, 0.0],
            [0.0, self.f23, -self.f33, 0.0],
        ])
    }
}

/// Linear creep with the resultant tangential force saturated to the friction limit μN by
/// the Johnson–Vermeulen cubic (as in Shen, Hedrick & Elkins 1983, without their spin
/// refinement): with F_lin = |(Fx, Fy)| and β = F_lin/(μN), the resultant becomes
/// μN(β − β²/3 + β³/27) for β < 3 and μN beyond; Fx, Fy and Mz are scaled by the same ratio.
/// A minimal nonlinear law for tests of limit cycles; the contact module provides SHE/Polach.
/// μ is the patch's ([`CreepInput::friction_coefficient`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SaturatedCreep {
    /// The underlying linear law.
    pub linear: LinearCreep,
}

impl SaturatedCreep {
    /// Check every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        self.linear.validate().map_err(|e| e.within("linear"))
    }
}

impl CreepForceLaw for SaturatedCreep {
    fn creep_forces(&self, i: &CreepInput) -> Result<CreepForces, CreepError> {
        let lin = self.linear.creep_forces(i)?;
        let f = lin.fx_n.hypot(lin.fy_n);
        let limit = i.friction_coefficient.max(0.0) * i.normal_load_n.max(0.0);
        if f <= 0.0 || limit <= 0.0 {
            return Ok(if limit <= 0.0 { CreepForces::default() } else { lin });
        }
        let beta = f / limit;
        let sat = if beta < 3.0 {
            limit * (beta - beta * beta / 3.0 + beta * beta * beta / 27.0)
        } else {
            limit
        };
        let k = sat / f;
        Ok(CreepForces {
            fx_n: lin.fx_n * k,
            fy_n: lin.fy_n * k,
            mz_nm: lin.mz_nm * k,
            slip_fraction: None,
        })
    }
}

/// Semi-axis of a circular Hertz patch equivalent to curvatures A, B (A = (1/r_wheel +
/// κ_rail_longitudinal)/2, B = (κ_wheel_transverse + κ_rail_transverse)/2, 1/m) under
/// `normal_load_n`, for steel on steel with shear modulus `g_pa` and Poisson ratio `nu`:
/// R_e = 1/(2√(AB)), E* = G/(1 − ν), a = (3 N R_e / (4 E*))^(1/3) (Johnson, Contact
/// Mechanics, §4.2, with the ellipse replaced by the circle of equal √(ab)). An estimate
/// for presets and tests; the contact module computes the real ellipse.
pub fn circular_hertz_radius(
    normal_load_n: f64,
    a_curv: f64,
    b_curv: f64,
    g_pa: f64,
    nu: f64,
) -> Result<f64, FieldError> {
    check_range("normal_load_n", normal_load_n, 0.0, 1e8, "N")?;
    check_range("a_curv", a_curv, 1e-6, 1e6, "1/m")?;
    check_range("b_curv", b_curv, 1e-6, 1e6, "1/m")?;
    check_range("g_pa", g_pa, 1.0, 1e13, "Pa")?;
    check_range("nu", nu, 0.0, 0.5, "")?;
    let re = 1.0 / (2.0 * (a_curv * b_curv).sqrt());
    let e_star = g_pa / (1.0 - nu);
    Ok((3.0 * normal_load_n * re / (4.0 * e_star)).cbrt())
}
