//! The loads of one wheel from its contact set: elastic normal contact with one shared
//! approach, then the creep law per patch, summed into the wheel's forces.
//!
//! # Normal contact (CONTACT's prescribed-force problem, Hertz per patch)
//!
//! The wheel has one vertical approach z. Patch i with undeformed vertical gap g_i and contact
//! angle δ_i is penetrated by pen_i = (z − g_i)·cos δ_i along its normal and carries
//! N_i = (pen_i/k_i)^(3/2), k_i the Hertz compliance of its curvatures (δ = k·N^(2/3), Johnson
//! 1985 eq. 4.29; [`HertzShape::compliance`]). z solves the vertical balance
//! Σ N_i·(cos δ_i + s·(F_y,i/N_i)·sin δ_i) = Q (Newton from the single-patch solution, which
//! is an upper bound: f(z) is increasing and convex, so the iteration decreases monotonically).
//! The vertical part of friction, s·F_y·sin δ, uses the creep forces of a first pass without
//! it (one fixed-point correction; its error is O((μ sin δ)²)). A weight below
//! [`MIN_VERTICAL_WEIGHT`]·cos δ (the friction holding the wheel up on a steep flange, the
//! Nadal limit) is held at that value.
//!
//! # Curvatures
//!
//! Rolling direction: cos δ/r for the wheel (the normal curvature of a surface of revolution
//! along its circumference at a point whose normal is inclined by δ to the radius, Meusnier),
//! plus cos δ/R on a roller. Transverse: the contact's equivalent sum (pointwise, or the gap's
//! secant where the pair is conformal), never below [`MIN_CURVATURE_RATIO`] times the
//! longitudinal one (the equivalent ellipse of a conformal, worn pair: at most ≈ 7 times wider
//! than long). A non-Hertzian patch (CONTACT) would be the full answer there.

use serde::{Deserialize, Serialize};

use super::DynamicsError;
use super::interface::{
    ContactPoint, ContactSet, CreepForceLaw, CreepForces, CreepInput, MAX_CONTACTS, PreparedCreep,
};
use crate::FieldError;
use crate::contact::PatchFriction;
use crate::contact::hertz::HertzShape;

/// Smallest vertical weight cos δ + s·(F_y/N)·sin δ of a patch, as a fraction of cos δ.
pub const MIN_VERTICAL_WEIGHT: f64 = 0.1;
/// Smallest ratio of the transverse to the longitudinal curvature sum of a patch (equivalent
/// ellipse of a conformal pair; Hertz axis ratio ≈ 0.14).
pub const MIN_CURVATURE_RATIO: f64 = 0.05;

/// One contact of a wheel with its load and forces: the record the wear reads.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PatchContact {
    /// Geometry of the contact (profile positions, angle, radius, gap).
    pub contact: ContactPoint,
    /// Normal penetration (z − g)·cos δ, m (≤ 0: not touching).
    pub penetration_m: f64,
    /// Hertz semi-axis along the rolling direction, m (0 without load or curvatures).
    pub a_m: f64,
    /// Hertz semi-axis across, m.
    pub b_m: f64,
    /// Hertz maximum pressure, Pa.
    pub pmax_pa: f64,
    /// Longitudinal position of the contact relative to the axle (yawed wheelset), m.
    pub longitudinal_position_m: f64,
    /// Normal load, creepages and curvature sums passed to the creep law.
    pub creep_input: CreepInput,
    /// Creep forces returned by it (contact-plane axes, on the wheel).
    pub forces: CreepForces,
}

/// Kinematics and load of one wheel, the input of [`wheel_loads`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WheelState {
    /// +1 for the left wheel, −1 for the right.
    pub sgn: f64,
    /// Forward speed V, m/s.
    pub speed_m_s: f64,
    /// Rolling radius of the wheelset's spin r_e (it spins at V/r_e; ξ = 1 − r/r_e − …), m.
    pub r0_m: f64,
    /// Nominal half distance of the contacts l0, m.
    pub l0_m: f64,
    /// Longitudinal curvature of the roller, 1/m (0 on track).
    pub roller_curvature_per_m: f64,
    /// Absolute yaw rate ψ̇ + Vκ, rad/s.
    pub yaw_rate_rad_s: f64,
    /// Lateral sliding in the track plane, (ẏ − V·y_t′)/V − (ψ − y_t′).
    pub lateral_slip: f64,
    /// Yaw relative to the rails ψ − y_t′, rad.
    pub yaw_rad: f64,
    /// Vertical load Q of this wheel, N.
    pub vertical_load_n: f64,
    /// Shear modulus G, Pa (for the linear spin stiffness).
    pub shear_modulus_pa: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
    /// μ of each patch: the dry one, or a lubricated flange's by the patch's contact angle.
    pub friction: PatchFriction,
    /// Also compute [`WheelLoads::spin_stiffness_nm2`] (Kalker's C11 per patch).
    pub spin_stiffness: bool,
}

/// Forces of the rail on one wheel in the wheelset frame (before the rotation by ψ).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct WheelLoads {
    /// Longitudinal, N.
    pub fx_n: f64,
    /// Lateral (track plane), N.
    pub fy_n: f64,
    /// Yaw moment about the wheelset centre, N·m.
    pub mz_nm: f64,
    /// Vertical, N.
    pub fz_n: f64,
    /// Vertical approach z of the wheel, m.
    pub approach_m: f64,
    /// Torque of the longitudinal creep forces about the axle, Σ Fx·r, N·m.
    pub spin_torque_nm: f64,
    /// Largest single patch torque |Fx·r|, N·m.
    pub largest_patch_torque_nm: f64,
    /// Linear longitudinal creep stiffness of the patches about the axle, Σ G·c²·C11·r², N·m²
    /// (Kalker 1990 table E.3): −∂(Σ Fx·r)/∂(rolling radius of the spin) × r_e² in the linear
    /// limit, for the Newton step of the free spin.
    pub spin_stiffness_nm2: f64,
}

/// Per-patch constants of one evaluation.
#[derive(Debug, Clone, Copy, Default)]
struct Pre {
    cs: f64,
    sn: f64,
    /// sin of the spin's angle, to the axle ([`ContactPoint::spin_angle_rad`]).
    spin_sn: f64,
    a2: f64,
    b2: f64,
    /// N per m^1.5 of vertical approach beyond the gap: (cos δ/k)^1.5.
    stiff: f64,
}

/// Normal loads of the set for weights `w` (vertical component per unit normal load).
fn solve_normal(
    set: &[ContactPoint],
    pre: &[Pre],
    w: &[f64],
    q: f64,
    out: &mut [f64],
) -> Result<f64, DynamicsError> {
    let n = set.len();
    if q <= 0.0 {
        out[..n].fill(0.0);
        return Ok(0.0);
    }
    // The lowest contact alone.
    let j = (0..n)
        .min_by(|&a, &b| set[a].gap_m.total_cmp(&set[b].gap_m))
        .unwrap_or(0);
    if n == 1 {
        out[0] = q / w[0];
        let z = if pre[0].stiff > 0.0 {
            set[0].gap_m + (out[0] / pre[0].stiff).cbrt().powi(2)
        } else {
            0.0
        };
        return Ok(z);
    }
    if pre
        .iter()
        .take(n)
        .any(|p| !(p.stiff > 0.0 && p.stiff.is_finite()))
    {
        return Err(FieldError::new(
            "contact",
            "a contact of a multi-point set has no Hertz stiffness (degenerate curvatures)",
        )
        .into());
    }
    let mut z = set[j].gap_m + (q / (w[j] * pre[j].stiff)).cbrt().powi(2);
    for _ in 0..100 {
        let (mut f, mut df) = (-q, 0.0);
        for i in 0..n {
            let d = z - set[i].gap_m;
            if d > 0.0 {
                let s = d.sqrt();
                f += w[i] * pre[i].stiff * d * s;
                df += 1.5 * w[i] * pre[i].stiff * s;
            }
        }
        if f.abs() <= 1e-12 * q || df <= 0.0 {
            break;
        }
        let next = z - f / df;
        if next == z {
            break;
        }
        z = next;
    }
    for i in 0..n {
        let d = z - set[i].gap_m;
        out[i] = if d > 0.0 { pre[i].stiff * d * d.sqrt() } else { 0.0 };
    }
    Ok(z)
}

/// Friction ratios F_y/N of a wheel's patches, carried between evaluations.
pub(crate) type FrictionRatios = [f64; MAX_CONTACTS];

/// The forces of the rail on one wheel with contact set `set`, kinematics `st`, material
/// E* = G/(1 − ν) `e_star` (Pa) and creep law `creep`; with `record`, every patch's state is
/// appended to it. No allocation without `record`.
///
/// Friction's vertical part: with `ratios` = None, a first pass without it and a second with the
/// first pass's F_y/N; with `ratios` = Some(r), one pass with the ratios in `r` (from a nearby
/// evaluation, e.g. the previous step of the free-spin iteration), after which `r` holds this
/// pass's ratios.
pub(crate) fn wheel_loads<C: CreepForceLaw>(
    set: &ContactSet,
    st: &WheelState,
    e_star: f64,
    creep: &C,
    ratios: Option<&mut FrictionRatios>,
    record: Option<&mut Vec<PatchContact>>,
) -> Result<WheelLoads, DynamicsError> {
    let pre = patch_constants(set, st.roller_curvature_per_m, e_star)?;
    wheel_loads_with(set, &pre, st, e_star, creep, ratios, record)
}

/// The per-patch constants of a contact set (angle, curvature sums, Hertz stiffness) for a
/// roller curvature `kr` (1/m) and E* (Pa): what [`wheel_loads_with`] needs besides the
/// kinematics, the same for every evaluation of one set.
pub(crate) fn patch_constants(
    set: &ContactSet,
    kr: f64,
    e_star: f64,
) -> Result<PatchConstants, DynamicsError> {
    let shape = HertzShape::get();
    let mut pre = [Pre::default(); MAX_CONTACTS];
    for (p, c) in pre.iter_mut().zip(set.as_slice()) {
        let (sn, cs) = c.contact_angle_rad.sin_cos();
        let a2 = cs * (1.0 / c.rolling_radius_m + kr);
        let b2 = c.transverse_curvature_sum().max(MIN_CURVATURE_RATIO * a2);
        if !(a2.is_finite() && b2.is_finite() && cs > 0.0) {
            return Err(FieldError::new(
                "contact",
                format!(
                    "contact at wheel y = {:.3} mm: angle {} rad / curvatures not usable",
                    c.wheel_y_mm, c.contact_angle_rad
                ),
            )
            .into());
        }
        let stiff = match shape.compliance(0.5 * a2, 0.5 * b2, e_star) {
            Some(k) if k > 0.0 => (cs / k) * (cs / k).sqrt(),
            _ => 0.0,
        };
        *p = Pre {
            cs,
            sn,
            spin_sn: c.spin_angle_rad().sin(),
            a2,
            b2,
            stiff,
        };
    }
    Ok(PatchConstants(pre))
}

/// Per-patch constants of a contact set ([`patch_constants`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PatchConstants([Pre; MAX_CONTACTS]);

/// [`wheel_loads`] with the set's constants `pre` from [`patch_constants`] (same set, `kr` and
/// E*).
pub(crate) fn wheel_loads_with<C: CreepForceLaw>(
    set: &ContactSet,
    pre: &PatchConstants,
    st: &WheelState,
    e_star: f64,
    creep: &C,
    ratios: Option<&mut FrictionRatios>,
    record: Option<&mut Vec<PatchContact>>,
) -> Result<WheelLoads, DynamicsError> {
    let n = set.as_slice().len();
    if n == 0 {
        return Ok(WheelLoads::default());
    }
    let mut forces = [CreepForces::default(); MAX_CONTACTS];
    let (passes, mut mu_in) = match &ratios {
        Some(r) => (1, **r),
        None => (2, [0.0; MAX_CONTACTS]),
    };
    let mut normal = WheelNormal::new(set, pre, st, creep, &mu_in)?;
    normal.forces(set, st, creep, &mut forces)?;
    for _ in 1..passes {
        mu_in = normal.ratios(&forces);
        normal = WheelNormal::new(set, pre, st, creep, &mu_in)?;
        normal.forces(set, st, creep, &mut forces)?;
    }
    if let Some(r) = ratios {
        *r = normal.ratios(&forces);
    }
    Ok(normal.loads(set, pre, st, e_star, &forces, record))
}

/// The longitudinal creepage ξ = 1 − r/r_e − s·l·(ψ̇ + Vκ)/V of a patch on rolling radius `r`
/// (m) at lateral distance `l` (m) from the wheelset centre, r_e = `st.r0_m`.
fn longitudinal_creepage(st: &WheelState, r: f64, l: f64) -> f64 {
    1.0 - r / st.r0_m - st.sgn * l * st.yaw_rate_rad_s / st.speed_m_s
}

/// One wheel's normal contact for given friction ratios (its approach and patch loads) with its
/// patches prepared for the creep law: all that stays while only the spin's rolling radius
/// r_e moves, so that the free-spin iteration re-evaluates the creep forces alone
/// ([`WheelNormal::forces`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WheelNormal {
    /// Vertical approach z, m.
    approach_m: f64,
    /// Normal load of each patch, N.
    normal: [f64; MAX_CONTACTS],
    /// Each patch's creep input (ξ at the state's r_e) prepared by the law.
    prep: [PreparedCreep; MAX_CONTACTS],
}

impl WheelNormal {
    /// The normal loads of `set` under the wheel's load with friction's vertical part from the
    /// ratios F_y/N `mu_in`, and the patches prepared.
    pub(crate) fn new<C: CreepForceLaw>(
        set: &ContactSet,
        pre: &PatchConstants,
        st: &WheelState,
        creep: &C,
        mu_in: &FrictionRatios,
    ) -> Result<Self, DynamicsError> {
        let pts = set.as_slice();
        let n = pts.len();
        let (kr, sgn) = (st.roller_curvature_per_m, st.sgn);
        let pre = &pre.0;
        let mut w = [0.0; MAX_CONTACTS];
        for i in 0..n {
            w[i] = (pre[i].cs + sgn * mu_in[i] * pre[i].sn).max(MIN_VERTICAL_WEIGHT * pre[i].cs);
        }
        let mut normal = [0.0; MAX_CONTACTS];
        let approach_m = if n == 0 {
            0.0
        } else {
            solve_normal(pts, &pre[..n], &w[..n], st.vertical_load_n, &mut normal)?
        };
        let mut prep = [PreparedCreep::default(); MAX_CONTACTS];
        for i in 0..n {
            let c = &pts[i];
            let p = &pre[i];
            let r = c.rolling_radius_m;
            let l = st.l0_m + c.lateral_offset_m;
            let input = CreepInput {
                normal_load_n: normal[i],
                xi: longitudinal_creepage(st, r, l),
                eta: st.lateral_slip / p.cs,
                phi_per_m: st.yaw_rate_rad_s * p.cs / st.speed_m_s - sgn * p.spin_sn * (1.0 / r + kr),
                longitudinal_curvature_sum_per_m: p.a2,
                transverse_curvature_sum_per_m: p.b2,
                speed_m_s: st.speed_m_s,
                friction_coefficient: st.friction.at(c.contact_angle_rad),
            };
            prep[i] = if normal[i] > 0.0 {
                creep.prepare(&input)?
            } else {
                PreparedCreep::unloaded(&input)
            };
        }
        Ok(WheelNormal {
            approach_m,
            normal,
            prep,
        })
    }

    /// The creep forces of the patches with the wheelset spinning at V/`st.r0_m` (the rest of
    /// `st` as in [`WheelNormal::new`]) into `out`; returns the torque about the axle Σ Fx·r and
    /// the largest patch torque |Fx·r|, N·m.
    pub(crate) fn forces<C: CreepForceLaw>(
        &self,
        set: &ContactSet,
        st: &WheelState,
        creep: &C,
        out: &mut [CreepForces; MAX_CONTACTS],
    ) -> Result<(f64, f64), DynamicsError> {
        let (mut torque, mut largest) = (0.0, 0.0_f64);
        for (i, c) in set.as_slice().iter().enumerate() {
            let r = c.rolling_radius_m;
            out[i] = if self.normal[i] > 0.0 {
                let xi = longitudinal_creepage(st, r, st.l0_m + c.lateral_offset_m);
                creep.creep_forces_prepared(&self.prep[i], xi)?
            } else {
                CreepForces::default()
            };
            torque += out[i].fx_n * r;
            largest = largest.max((out[i].fx_n * r).abs());
        }
        Ok((torque, largest))
    }

    /// The friction ratios F_y/N of `forces` (0 where a patch carries nothing).
    fn ratios(&self, forces: &[CreepForces; MAX_CONTACTS]) -> FrictionRatios {
        std::array::from_fn(|i| {
            if self.normal[i] > 0.0 {
                forces[i].fy_n / self.normal[i]
            } else {
                0.0
            }
        })
    }

    /// The wheel's loads from the patches' creep `forces` (from [`WheelNormal::forces`] at
    /// `st`); with `record`, every patch's state appended to it.
    pub(crate) fn loads(
        &self,
        set: &ContactSet,
        pre: &PatchConstants,
        st: &WheelState,
        e_star: f64,
        forces: &[CreepForces; MAX_CONTACTS],
        mut record: Option<&mut Vec<PatchContact>>,
    ) -> WheelLoads {
        let shape = HertzShape::get();
        let (kr, sgn) = (st.roller_curvature_per_m, st.sgn);
        let pre = &pre.0;
        let z = self.approach_m;
        let mut out = WheelLoads {
            approach_m: z,
            ..Default::default()
        };
        let psr = st.yaw_rad;
        for (i, c) in set.as_slice().iter().enumerate() {
            let p = &pre[i];
            let (nn, f) = (self.normal[i], forces[i]);
            let r = c.rolling_radius_m;
            let l = st.l0_m + c.lateral_offset_m;
            let tn = p.sn / p.cs;
            // Longitudinal contact position on the wheel of a yawed wheelset (0 on a straight
            // rail only for δ = 0) and inclination β of the normal about the lateral axis.
            let xc = sgn * r * psr * (l * kr + tn) / (1.0 + r * kr);
            let beta = sgn * psr * kr * (r * tn - l) / (1.0 + r * kr);
            let fxl = f.fx_n + nn * p.cs * beta;
            let fyl = f.fy_n * p.cs - sgn * nn * p.sn;
            out.fx_n += fxl;
            out.fy_n += fyl;
            out.mz_nm += xc * fyl - sgn * l * fxl + f.mz_nm * p.cs;
            out.fz_n += nn * p.cs + sgn * f.fy_n * p.sn;
            out.spin_torque_nm += f.fx_n * r;
            out.largest_patch_torque_nm = out.largest_patch_torque_nm.max((f.fx_n * r).abs());
            if nn > 0.0 && st.spin_stiffness {
                // The creep law's Hertz patch and C11 where it prepared them (with the tabulated
                // Hertz solution, the same function of the same load and curvatures as here).
                let prepared = &self.prep[i];
                let patch = prepared.semi_axes_m.or_else(|| {
                    shape
                        .patch(0.5 * p.a2, 0.5 * p.b2, nn, e_star)
                        .map(|h| (h.a_m, h.b_m))
                });
                if let Some((a, b)) = patch {
                    let c11 = match prepared.linear {
                        Some(l) if prepared.semi_axes_m.is_some() => l.c11,
                        _ => crate::contact::kalker::coefficients(a / b, st.poisson_ratio)
                            .map_or(4.0, |k| k.c11),
                    };
                    out.spin_stiffness_nm2 += st.shear_modulus_pa * a * b * c11 * r * r;
                }
            }
            if let Some(rec) = record.as_deref_mut() {
                let hz = if nn > 0.0 {
                    shape.patch(0.5 * p.a2, 0.5 * p.b2, nn, e_star)
                } else {
                    None
                };
                rec.push(PatchContact {
                    contact: *c,
                    penetration_m: (z - c.gap_m) * p.cs,
                    a_m: hz.map_or(0.0, |h| h.a_m),
                    b_m: hz.map_or(0.0, |h| h.b_m),
                    pmax_pa: hz.map_or(0.0, |h| h.pmax_pa),
                    longitudinal_position_m: xc,
                    creep_input: CreepInput {
                        xi: longitudinal_creepage(st, r, l),
                        ..self.prep[i].input
                    },
                    forces: f,
                });
            }
        }
        out
    }
}

/// The two-point split of the statics worked by hand: a right wheel under Q = `q_n` with a
/// tread contact (δ1 = 0, r 0.46 m, transverse curvature sum 1/0.3 1/m) and a flange contact
/// (δ2 = `flange_angle_rad`, r 0.475 m, 1/0.013 − 1/0.016 1/m), no tangential forces, steel
/// (G 82 GPa, ν 0.28). The flange gap is bisected until the wheel's lateral force is `y_n`;
/// the hand statics then give N2 = Y/sin δ2 and N1 = Q − N2·cos δ2.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoPointSplit {
    /// Flange gap relative to the tread found by the bisection, m.
    pub gap_m: f64,
    /// Tread normal force N1, N.
    pub n1_n: f64,
    /// Flange normal force N2, N.
    pub n2_n: f64,
    /// The wheel's lateral force, N.
    pub fy_n: f64,
    /// The wheel's vertical force, N.
    pub fz_n: f64,
    /// The shared vertical approach, m.
    pub approach_m: f64,
    /// The two patch records (tread, flange).
    pub(crate) patches: Vec<PatchContact>,
}

/// Solve [`TwoPointSplit`] for Q = `q_n`, |Y| = `y_n` and flange angle `flange_angle_rad`.
pub fn two_point_split(q_n: f64, y_n: f64, flange_angle_rad: f64) -> Result<TwoPointSplit, DynamicsError> {
    let no_creep = super::LinearCreep {
        f11: 0.0,
        f22: 0.0,
        f23: 0.0,
        f33: 0.0,
    };
    let st = WheelState {
        sgn: -1.0,
        speed_m_s: 30.0,
        r0_m: 0.46,
        l0_m: 0.75,
        roller_curvature_per_m: 0.0,
        yaw_rate_rad_s: 0.0,
        lateral_slip: 0.0,
        yaw_rad: 0.0,
        vertical_load_n: q_n,
        shear_modulus_pa: 82e9,
        poisson_ratio: 0.28,
        friction: PatchFriction {
            dry: 0.3,
            lubrication: None,
        },
        spin_stiffness: false,
    };
    let point = |angle: f64, gap_m: f64, r: f64, curv: f64| ContactPoint {
        rolling_radius_m: r,
        contact_angle_rad: angle,
        transverse_curvature_sum_per_m: Some(curv),
        gap_m,
        ..Default::default()
    };
    let e_star = 82e9 / 0.72;
    let solve = |gap: f64| {
        let mut set = ContactSet::default();
        set.push(point(0.0, 0.0, 0.46, 1.0 / 0.3));
        set.push(point(flange_angle_rad, gap, 0.475, 1.0 / 0.013 - 1.0 / 0.016));
        let mut rec = Vec::new();
        let w = wheel_loads(&set, &st, e_star, &no_creep, None, Some(&mut rec))?;
        Ok::<_, DynamicsError>((w, rec))
    };
    // Bisection on the flange gap (relative to the tread; negative: the flange is the lower
    // contact): more gap, less flange load.
    let (mut lo, mut hi) = (-1e-3, 1e-3);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if solve(m)?.0.fy_n.abs() > y_n {
            lo = m
        } else {
            hi = m
        }
    }
    let gap_m = 0.5 * (lo + hi);
    let (w, rec) = solve(gap_m)?;
    Ok(TwoPointSplit {
        gap_m,
        n1_n: rec[0].creep_input.normal_load_n,
        n2_n: rec[1].creep_input.normal_load_n,
        fy_n: w.fy_n,
        fz_n: w.fz_n,
        approach_m: w.approach_m,
        patches: rec,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::LinearCreep;

    /// No tangential forces: a law with zero coefficients.
    const NO_CREEP: LinearCreep = LinearCreep {
        f11: 0.0,
        f22: 0.0,
        f23: 0.0,
        f33: 0.0,
    };

    fn state(q: f64) -> WheelState {
        WheelState {
            sgn: -1.0,
            speed_m_s: 30.0,
            r0_m: 0.46,
            l0_m: 0.75,
            roller_curvature_per_m: 0.0,
            yaw_rate_rad_s: 0.0,
            lateral_slip: 0.0,
            yaw_rad: 0.0,
            vertical_load_n: q,
            shear_modulus_pa: 82e9,
            poisson_ratio: 0.28,
            friction: PatchFriction {
                dry: 0.3,
                lubrication: None,
            },
            spin_stiffness: false,
        }
    }

    fn patch(angle: f64, gap_m: f64, r: f64, curv: f64) -> ContactPoint {
        ContactPoint {
            rolling_radius_m: r,
            contact_angle_rad: angle,
            transverse_curvature_sum_per_m: Some(curv),
            gap_m,
            ..Default::default()
        }
    }

    /// The two-point split worked by hand (the check): tread δ1 ≈ 0, flange δ2 = 70°,
    /// tangential forces neglected, Q = 80 kN and Y = 30 kN give N2 = Y/sin δ2 ≈ 32 kN and
    /// N1 = Q − N2·cos δ2 ≈ 69 kN. The elastic solve fixes the split from the flange gap: the
    /// gap for which the wheel's lateral force is 30 kN must give that split.
    #[test]
    fn two_point_split_matches_the_hand_statics() {
        let (q, y_target) = (80e3, 30e3);
        let d2 = 70f64.to_radians();
        let e_star = 82e9 / 0.72;
        let sp = two_point_split(q, y_target, d2).unwrap();
        let (n1, n2) = (sp.n1_n, sp.n2_n);
        let (w, rec) = (&sp, &sp.patches);
        println!(
            "gap {:.4} mm: N1 = {n1:.0} N, N2 = {n2:.0} N, Y = {:.0} N, Q = {:.0} N",
            sp.gap_m * 1e3,
            w.fy_n,
            w.fz_n
        );
        assert!((w.fy_n.abs() - y_target).abs() < 1.0);
        assert!((n2 - y_target / d2.sin()).abs() < 2.0, "N2 {n2}");
        assert!((n1 - (q - n2 * d2.cos())).abs() < 2.0, "N1 {n1}");
        assert!((n2 / 1e3 - 31.9).abs() < 0.1 && (n1 / 1e3 - 69.1).abs() < 0.1);
        assert!((w.fz_n - q).abs() < 1e-6 * q);
        // The shared approach: both patches are penetrated by (z − g)·cos δ and carry
        // N = (pen/k)^1.5 with their own Hertz compliance.
        for p in rec {
            let c = &p.contact;
            let k = HertzShape::get()
                .compliance(
                    0.5 * p.creep_input.longitudinal_curvature_sum_per_m,
                    0.5 * p.creep_input.transverse_curvature_sum_per_m,
                    e_star,
                )
                .unwrap();
            let n = (p.penetration_m / k).powf(1.5);
            assert!((n / p.creep_input.normal_load_n - 1.0).abs() < 1e-9);
            assert!((p.penetration_m - (w.approach_m - c.gap_m) * c.contact_angle_rad.cos()).abs() < 1e-15);
        }
    }

    /// The wheel's curvature along its circumference at a contact of angle δ is cos δ/r
    /// (Meusnier), not 1/r: at a flange contact of 70° it is 0.34/r.
    #[test]
    fn longitudinal_curvature_is_cos_delta_over_r() {
        let d: f64 = 1.2;
        let set = ContactSet::single(patch(d, 0.0, 0.48, 40.0));
        let mut rec = Vec::new();
        wheel_loads(&set, &state(50e3), 82e9 / 0.72, &NO_CREEP, None, Some(&mut rec)).unwrap();
        let ci = rec[0].creep_input;
        assert!((ci.longitudinal_curvature_sum_per_m - d.cos() / 0.48).abs() < 1e-12);
        // One patch carries the whole load: N cos δ = Q without friction.
        assert!((ci.normal_load_n * d.cos() - 50e3).abs() < 1e-6);
    }

    /// A conformal or concave pair (worn profiles) gets the equivalent ellipse, never an error:
    /// the transverse sum is held at MIN_CURVATURE_RATIO of the longitudinal one.
    #[test]
    fn concave_curvature_sum_gets_the_equivalent_ellipse() {
        let set = ContactSet::single(patch(0.05, 0.0, 0.46, -3.0));
        let mut rec = Vec::new();
        wheel_loads(&set, &state(50e3), 82e9 / 0.72, &NO_CREEP, None, Some(&mut rec)).unwrap();
        let ci = rec[0].creep_input;
        let ratio = ci.transverse_curvature_sum_per_m / ci.longitudinal_curvature_sum_per_m;
        assert!((ratio - MIN_CURVATURE_RATIO).abs() < 1e-12);
        let p = &rec[0];
        assert!(
            p.a_m > 0.0 && p.b_m > p.a_m && p.b_m < 10.0 * p.a_m,
            "{} {}",
            p.a_m,
            p.b_m
        );
    }
}
