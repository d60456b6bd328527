//! Creep laws behind one trait: FASTSIM (full slip field) and fast closed-form laws for the
//! dynamics — Kalker's linear theory, Shen–Hedrick–Elkins saturation and Polach's model.
//!
//! All take the same [`FastsimInput`] (SI: semi-axes m, load N, G Pa, spin 1/m) and return
//! [`CreepForces`] with railwear's sign convention (see [`super::fastsim`]): creepages of the
//! wheel relative to the rail, force of the rail on the wheel; Fx = −G c² C11 ξ in the linear
//! limit.

use crate::FieldError;

use super::fastsim::{Fastsim, FastsimInput, Grid};
use super::kalker;

/// Creep forces of the rail on the wheel in the contact-plane axes: the one result type of every
/// creep law, here and in the dynamics ([`crate::dynamics::CreepForceLaw`] returns it too).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CreepForces {
    /// Longitudinal force of the rail on the wheel, N.
    pub fx_n: f64,
    /// Lateral force (in the contact plane), N.
    pub fy_n: f64,
    /// Spin moment about the contact normal, N·m.
    pub mz_nm: f64,
    /// Slipping fraction of the patch when the law knows it (FASTSIM), else `None` (omitted in
    /// JSON).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_fraction: Option<f64>,
}

/// A creep-force law: forces from the contact patch and creepages.
pub trait CreepModel {
    /// Short name (`fastsim`, `linear`, `she`, `polach`).
    fn name(&self) -> &'static str;
    /// Forces for one contact; errors name the field at fault.
    fn forces(&mut self, input: &FastsimInput) -> Result<CreepForces, FieldError>;

    /// The part of the law that does not depend on the creepages of `input`'s patch (its
    /// semi-axes, load, μ, G, ν), for [`CreepModel::forces_prepared`] at many creepages of one
    /// patch (the free-spin iteration varies ξ alone). `None`: the law keeps nothing, and
    /// `forces_prepared` is `forces`.
    fn prepare(&self, input: &FastsimInput) -> Result<Option<LinearPatch>, FieldError> {
        let _ = input;
        Ok(None)
    }

    /// [`CreepModel::forces`] for `input` on the patch `prepared` was made from (same semi-axes,
    /// load, μ, G, ν): the same forces, bit for bit.
    fn forces_prepared(
        &mut self,
        input: &FastsimInput,
        prepared: Option<&LinearPatch>,
    ) -> Result<CreepForces, FieldError> {
        let _ = prepared;
        self.forces(input)
    }
}

/// Kalker's linear creep coefficients of one patch (Kalker 1990, table E.3), with c = √(ab):
/// f11 = G c² C11, f22 = G c² C22 (N), f23 = G c³ C23 (N·m), f33 = G c⁴ C33 (N·m²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearPatch {
    /// Longitudinal coefficient, N.
    pub f11: f64,
    /// Lateral coefficient, N.
    pub f22: f64,
    /// Lateral–spin coefficient, N·m.
    pub f23: f64,
    /// Spin coefficient, N·m².
    pub f33: f64,
    /// Kalker's C11 itself, dimensionless (f11 / (G·a·b)).
    pub c11: f64,
}

impl LinearPatch {
    /// The coefficients of `input`'s patch, after checking every field of it.
    pub fn new(input: &FastsimInput) -> Result<Self, FieldError> {
        input.validate()?;
        let k = kalker::coefficients(input.a / input.b, input.nu)?;
        let c = (input.a * input.b).sqrt();
        let g = input.g_mod;
        Ok(LinearPatch {
            f11: g * c * c * k.c11,
            f22: g * c * c * k.c22,
            f23: g * c.powi(3) * k.c23,
            f33: g * c.powi(4) * k.c33,
            c11: k.c11,
        })
    }

    /// The linear forces (Fx, Fy, Mz) at creepages ξ, η and spin φ (1/m).
    pub fn forces(&self, xi: f64, eta: f64, phi: f64) -> (f64, f64, f64) {
        (
            -self.f11 * xi,
            -self.f22 * eta - self.f23 * phi,
            self.f23 * eta - self.f33 * phi,
        )
    }
}

/// Kalker's linear theory (Kalker 1967/1990, table E.3 coefficients):
/// Fx = −G c² C11 ξ, Fy = −G c² C22 η − G c³ C23 φ, Mz = G c³ C23 η − G c⁴ C33 φ. No saturation.
#[derive(Debug, Clone, Copy, Default)]
pub struct KalkerLinear;

/// The linear forces (fx, fy, mz) of [`KalkerLinear`].
pub fn linear_forces(input: &FastsimInput) -> Result<(f64, f64, f64), FieldError> {
    Ok(LinearPatch::new(input)?.forces(input.xi, input.eta, input.phi))
}

/// The linear forces of `input` from its prepared patch, or from scratch without one.
fn linear_forces_prepared(
    input: &FastsimInput,
    prepared: Option<&LinearPatch>,
) -> Result<(f64, f64, f64), FieldError> {
    match prepared {
        Some(l) => {
            // η and φ were checked with the patch; ξ is what changes.
            crate::error::check_range("xi", input.xi, -10.0, 10.0, "")?;
            Ok(l.forces(input.xi, input.eta, input.phi))
        }
        None => linear_forces(input),
    }
}

impl CreepModel for KalkerLinear {
    fn name(&self) -> &'static str {
        "linear"
    }
    fn forces(&mut self, input: &FastsimInput) -> Result<CreepForces, FieldError> {
        self.forces_prepared(input, None)
    }
    fn prepare(&self, input: &FastsimInput) -> Result<Option<LinearPatch>, FieldError> {
        LinearPatch::new(input).map(Some)
    }
    fn forces_prepared(
        &mut self,
        input: &FastsimInput,
        prepared: Option<&LinearPatch>,
    ) -> Result<CreepForces, FieldError> {
        let (fx, fy, mz) = linear_forces_prepared(input, prepared)?;
        Ok(CreepForces {
            fx_n: fx,
            fy_n: fy,
            mz_nm: mz,
            slip_fraction: None,
        })
    }
}

/// Shen, Hedrick & Elkins 1983 ("A comparison of alternative creep force models for rail
/// vehicle dynamic analysis", Proc. 8th IAVSD Symposium, 591–605): the linear force
/// resultant β = |(Fx, Fy)| is saturated as
/// F = μN [β/μN − (β/μN)²/3 + (β/μN)³/27] for β ≤ 3μN, F = μN beyond, and Fx, Fy (and, as a
/// railwear choice, the linear Mz) are scaled by F/β. No parameters besides μ.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShenHedrickElkins;

impl CreepModel for ShenHedrickElkins {
    fn name(&self) -> &'static str {
        "she"
    }
    fn forces(&mut self, input: &FastsimInput) -> Result<CreepForces, FieldError> {
        self.forces_prepared(input, None)
    }
    fn prepare(&self, input: &FastsimInput) -> Result<Option<LinearPatch>, FieldError> {
        LinearPatch::new(input).map(Some)
    }
    fn forces_prepared(
        &mut self,
        input: &FastsimInput,
        prepared: Option<&LinearPatch>,
    ) -> Result<CreepForces, FieldError> {
        let (fx, fy, mz) = linear_forces_prepared(input, prepared)?;
        let beta = fx.hypot(fy);
        let mun = input.mu * input.normal;
        let scale = if beta <= 0.0 {
            1.0
        } else {
            let r = beta / mun;
            let f = if r <= 3.0 {
                mun * (r - r * r / 3.0 + r * r * r / 27.0)
            } else {
                mun
            };
            f / beta
        };
        Ok(CreepForces {
            fx_n: fx * scale,
            fy_n: fy * scale,
            mz_nm: mz * scale,
            slip_fraction: None,
        })
    }
}

/// Parameters of Polach's creep-force model.
///
/// Sources: Polach, O. 1999, "A fast wheel–rail forces calculation computer code",
/// Vehicle System Dynamics 33 (suppl.), 728–739 (the force model); Polach, O. 2005,
/// "Creep forces in simulations of traction vehicles running on adhesion limit", Wear 258,
/// 992–1000 (the extension for large creep with falling friction). The defaults
/// (k_A = k_S = 1, A = 1, B = 0) give the 1999 model with constant friction μ0 = μ.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PolachParams {
    /// k_A: reduction of the Kalker coefficient in the area of adhesion (0 < k_A ≤ 1).
    pub k_a: f64,
    /// k_S: reduction of the Kalker coefficient in the area of slip (0 < k_S ≤ k_A).
    pub k_s: f64,
    /// A = μ∞/μ0: ratio of the friction at infinite slip velocity to the maximum μ0 (0 < A ≤ 1).
    pub a_ratio: f64,
    /// B: exponential rate of friction decrease with slip velocity, s/m (≥ 0).
    pub b_s_per_m: f64,
    /// Rolling speed V, m/s, to turn creepage into slip velocity w = V·s (> 0).
    pub speed_m_s: f64,
}

impl Default for PolachParams {
    fn default() -> Self {
        PolachParams {
            k_a: 1.0,
            k_s: 1.0,
            a_ratio: 1.0,
            b_s_per_m: 0.0,
            speed_m_s: 10.0,
        }
    }
}

impl PolachParams {
    /// Check the ranges; errors name `polach.<field>`.
    pub fn validate(&self) -> Result<(), FieldError> {
        use crate::error::check_range;
        check_range("polach.k_a", self.k_a, 1e-6, 1.0, "")?;
        check_range("polach.k_s", self.k_s, 1e-6, 1.0, "")?;
        if self.k_s > self.k_a {
            return Err(FieldError::new(
                "polach.k_s",
                "k_S must not exceed k_A (Polach 2005)",
            ));
        }
        check_range("polach.a_ratio", self.a_ratio, 1e-6, 1.0, "")?;
        check_range("polach.b_s_per_m", self.b_s_per_m, 0.0, 100.0, "s/m")?;
        check_range("polach.speed_m_s", self.speed_m_s, 1e-3, 1000.0, "m/s")?;
        Ok(())
    }
}

/// Polach's model: μ0 is the input μ. With s = √(ξ² + η²), slip velocity w = V s,
/// μ = μ0[(1 − A)e^(−Bw) + A], C = (3/8)(G/a)√((C11 ξ/s)² + (C22 η/s)²),
/// ε = (2/3) C π a² b s/(N μ), F = (2Nμ/π)[k_A ε/(1 + (k_A ε)²) + arctan(k_S ε)],
/// (Fx, Fy) = −F (ξ, η)/s; spin adds to Fy
/// F_yS = −(9/16) a N μ K_M [1 + 6.3(1 − e^(−a/b))] φ/s_C with s_C = √(ξ² + η_C²),
/// η_C = η + aφ if |η + aφ| > |η| else η, ε_S = (8/3) G b √(ab) C23 s_C /(N μ (1 + 6.3(1 − e^(−a/b)))),
/// δ = (ε_S² − 1)/(ε_S² + 1), K_M = |ε_S|[(δ³/3 − δ²/2 + 1/6) − √((1 − δ²)³)/3]
/// (railwear's sign: the force of the rail on the wheel). Both reduce to Kalker's linear theory
/// for small creepage. Mz is not part of the model: the linear Mz scaled by |F|/|F_linear|.
#[derive(Debug, Clone, Copy, Default)]
pub struct Polach {
    /// The model's parameters.
    pub params: PolachParams,
}

impl CreepModel for Polach {
    fn name(&self) -> &'static str {
        "polach"
    }
    fn forces(&mut self, input: &FastsimInput) -> Result<CreepForces, FieldError> {
        self.params.validate()?;
        let (lfx, lfy, lmz) = linear_forces(input)?;
        let pp = self.params;
        let k = kalker::coefficients(input.a / input.b, input.nu)?;
        let (a, b, n, g) = (input.a, input.b, input.normal, input.g_mod);
        let (xi, eta, phi) = (input.xi, input.eta, input.phi);
        let s = xi.hypot(eta);
        let w = pp.speed_m_s * s;
        let mu = input.mu * ((1.0 - pp.a_ratio) * (-pp.b_s_per_m * w).exp() + pp.a_ratio);
        let pi = std::f64::consts::PI;
        let (mut fx, mut fy) = (0.0, 0.0);
        if s > 0.0 {
            let c = 0.375 * (g / a) * ((k.c11 * xi / s).powi(2) + (k.c22 * eta / s).powi(2)).sqrt();
            let eps = (2.0 / 3.0) * c * pi * a * a * b * s / (n * mu);
            let ka = pp.k_a * eps;
            let f = 2.0 * n * mu / pi * (ka / (1.0 + ka * ka) + (pp.k_s * eps).atan());
            fx = -f * xi / s;
            fy = -f * eta / s;
        }
        if phi != 0.0 {
            let etac = if (eta + a * phi).abs() > eta.abs() {
                eta + a * phi
            } else {
                eta
            };
            let sc = xi.hypot(etac);
            let shape = 1.0 + 6.3 * (1.0 - (-a / b).exp());
            let eps_s = (8.0 / 3.0) * g * b * (a * b).sqrt() * k.c23 * sc / (n * mu * shape);
            let d = (eps_s * eps_s - 1.0) / (eps_s * eps_s + 1.0);
            let km = eps_s.abs()
                * ((d * d * d / 3.0 - d * d / 2.0 + 1.0 / 6.0) - (1.0 - d * d).max(0.0).powf(1.5) / 3.0);
            // Polach's F_yS (along the spin's creep) = −(9/16) a N μ K_M shape φ/s_C; force on the
            // wheel is its opposite.
            let fys = -(9.0 / 16.0) * a * n * mu * km * shape * phi / sc;
            fy -= fys;
        }
        let lin = lfx.hypot(lfy);
        let mz = if lin > 0.0 { lmz * fx.hypot(fy) / lin } else { lmz };
        Ok(CreepForces {
            fx_n: fx,
            fy_n: fy,
            mz_nm: mz,
            slip_fraction: None,
        })
    }
}

/// FASTSIM as a creep law (reusable solver inside: no allocation per call).
#[derive(Debug, Clone)]
pub struct FastsimModel {
    solver: Fastsim,
}

impl FastsimModel {
    /// A FASTSIM law on `grid`.
    pub fn new(grid: Grid) -> Result<Self, FieldError> {
        Ok(FastsimModel {
            solver: Fastsim::new(grid)?,
        })
    }

    /// The solver inside (e.g. to ask for the cell field).
    pub fn solver(&mut self) -> &mut Fastsim {
        &mut self.solver
    }
}

impl CreepModel for FastsimModel {
    fn name(&self) -> &'static str {
        "fastsim"
    }
    fn forces(&mut self, input: &FastsimInput) -> Result<CreepForces, FieldError> {
        let r = self.solver.solve(input)?;
        Ok(CreepForces {
            fx_n: r.fx,
            fy_n: r.fy,
            mz_nm: r.mz,
            slip_fraction: Some(r.slip_fraction),
        })
    }
}
