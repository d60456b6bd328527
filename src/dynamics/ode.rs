//! Adaptive embedded explicit Runge–Kutta integrators with error control and sampled output.
//!
//! - Bogacki–Shampine 3(2) (Bogacki & Shampine 1989, Appl. Math. Lett. 2:321; the method of
//!   MATLAB's `ode23`, which the paper used), 4 stages, FSAL.
//! - Dormand–Prince 5(4) (Dormand & Prince 1980, J. Comput. Appl. Math. 6:19; MATLAB `ode45`),
//!   7 stages, FSAL.
//! - Rosenbrock 2(3) (Shampine & Reichelt 1997, SIAM J. Sci. Comput. 18:1, the `ode23s`
//!   scheme), linearly implicit, for stiff cases.
//! - ARK4(3)6L[2]SA (Kennedy & Carpenter 2003, Appl. Numer. Math. 44:139, Tables 4–5), an
//!   additive implicit–explicit Runge–Kutta pair: the system's constant linear part
//!   ([`OdeSystem::linear_part`], the bogie's suspension) is taken implicitly (L-stable
//!   ESDIRK), the rest (contact and creep) explicitly, 6 stages, order 4 with an embedded 3.
//!
//! Local extrapolation (the higher-order solution is propagated). Error norm: RMS over
//! components of err_i / (atol + rtol·max(|x_i|, |x_new_i|)) (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.4). Output at a fixed sample interval by cubic Hermite interpolation
//! between accepted steps (uses the FSAL derivatives, so no extra right-hand-side calls).
//! All work buffers are allocated once per call; the right-hand side is called with slices.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

use super::DynamicsError;
use crate::FieldError;
use crate::error::check_range;

/// A first-order ODE system ẋ = f(t, x).
pub trait OdeSystem {
    /// Number of states.
    fn dim(&self) -> usize;
    /// Write f(t, x) into `dx` (same length as `x`). Must not allocate in hot paths.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError>;
    /// A constant matrix L (row-major, dim × dim) such that f(t, x) − L·x holds none of the
    /// system's stiff linear terms, for [`Method::ImexArk43`] (which takes L·x implicitly).
    /// `None` (the default): no linear part; that method is then explicit.
    fn linear_part(&self) -> Option<Vec<f64>> {
        None
    }
}

/// Which integrator. The explicit methods are limited by the stiffest mode (on the paper's
/// bogie the primary yaw damping, 2d²C_px/I_z ≈ 4.7e3 1/s, and at low speed the creep
/// damping ∝ f/(mV)); [`Method::ImexArk43`] takes the linear suspension implicitly and is
/// the campaign's method (2.4–8× fewer steps on its conditions), [`Method::Rosenbrock23`] takes
/// the whole Jacobian implicitly (e.g. ~20× faster for the 1/5 rig at 0.5 m/s), and the
/// explicit ones are fastest when the flanges are hit often (the paper's 52 m/s hunting).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Bogacki–Shampine 3(2), as MATLAB's ode23.
    BogackiShampine23,
    /// Dormand–Prince 5(4). Default.
    #[default]
    DormandPrince54,
    /// Linearly implicit Rosenbrock 2(3) of Shampine & Reichelt 1997 (MATLAB `ode23s`), with
    /// a finite-difference nalgebra Jacobian and LU each step; for stiff cases (stiff
    /// suspension damping or creep at low speed).
    Rosenbrock23,
    /// The second-order formula of [`Method::Rosenbrock23`] (L-stable, Shampine & Reichelt
    /// 1997) at the fixed step `max_step_s`, with no error control: modes much slower than
    /// 1/step are followed to O((ωh)²), much faster ones are damped rather than resolved. The
    /// campaign's last resort for a conformal worn contact whose stiff, lightly damped lateral
    /// ringing (≈ 500 Hz) the adaptive methods chase at µs steps.
    Rosenbrock2Fixed,
    /// Kennedy & Carpenter's additive ARK4(3)6L[2]SA: [`OdeSystem::linear_part`] implicitly
    /// (one LU of I − h·L/4 per step), the rest explicitly; order 4, embedded 3. On the paper's
    /// bogie the stiff modes (−4.9e3 and −7.5e3 1/s: the primary yaw damping) are all in the
    /// suspension, which is linear, so the step follows the contact and the irregularity
    /// instead of the dampers' relaxation.
    ImexArk43,
}

/// A cancellation flag for a long computation (plain std, no runtime): whoever holds a clone of
/// the `Arc<AtomicBool>` may set it, and the integrators check it before every step, ending
/// with [`DynamicsError::Cancelled`]. The default is a flag nobody can set. Settings that differ
/// only in their flag compare equal (it says who may stop a run, not what the run computes).
#[derive(Debug, Clone, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

impl Cancel {
    /// A flag that is set when `flag` becomes true.
    pub fn new(flag: Arc<AtomicBool>) -> Self {
        Cancel(Some(flag))
    }

    /// Whether the computation should stop now.
    pub fn is_set(&self) -> bool {
        self.0.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// `Err(DynamicsError::Cancelled)` when set.
    pub fn check(&self) -> Result<(), DynamicsError> {
        if self.is_set() {
            Err(DynamicsError::Cancelled)
        } else {
            Ok(())
        }
    }
}

impl PartialEq for Cancel {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorOptions {
    /// Method. Default Dormand–Prince 5(4).
    pub method: Method,
    /// Relative tolerance, dimensionless. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance, in state units (m, m/s, rad, rad/s). Default 1e-9.
    pub atol: f64,
    /// Absolute tolerance of each state in its own units, instead of `atol` (its length must
    /// be the system's dimension). Default none. The campaign gives rates a looser one than
    /// displacements (see `campaign::run`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol_per_state: Option<Vec<f64>>,
    /// Largest step, s. Default 0.01.
    pub max_step_s: f64,
    /// Maximum number of attempted steps before giving up. Default 5 000 000.
    pub max_steps: u64,
    /// Checked before every step: when set, the run ends with [`DynamicsError::Cancelled`]
    /// (default: never; not serialised).
    #[serde(skip)]
    pub cancel: Cancel,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            method: Method::DormandPrince54,
            rtol: 1e-6,
            atol: 1e-9,
            atol_per_state: None,
            max_step_s: 0.01,
            max_steps: 5_000_000,
            cancel: Cancel::default(),
        }
    }
}

impl IntegratorOptions {
    /// The absolute tolerance of state `i`.
    fn atol_of(&self, i: usize) -> f64 {
        self.atol_per_state
            .as_ref()
            .and_then(|a| a.get(i).copied())
            .unwrap_or(self.atol)
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("rtol", self.rtol, 1e-14, 1.0, "")?;
        check_range("atol", self.atol, 1e-20, 1.0, "")?;
        for (i, a) in self.atol_per_state.iter().flatten().enumerate() {
            check_range(&format!("atol_per_state[{i}]"), *a, 1e-20, 1.0, "")?;
        }
        check_range("max_step_s", self.max_step_s, 1e-9, 1e3, "s")?;
        if self.max_steps == 0 {
            return Err(FieldError::new("max_steps", "must be positive"));
        }
        Ok(())
    }
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct IntegrationStats {
    /// Accepted steps.
    pub accepted_steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
}

struct Tableau {
    c: &'static [f64],
    a: &'static [&'static [f64]],
    /// Weights of the propagated (higher-order) solution.
    b: &'static [f64],
    /// b − b̂ (error estimate weights).
    e: &'static [f64],
    /// Order of the embedded (lower-order) solution, for the step-size exponent.
    lower_order: i32,
}

const BS23: Tableau = Tableau {
    c: &[0.0, 0.5, 0.75, 1.0],
    a: &[&[], &[0.5], &[0.0, 0.75], &[2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0]],
    b: &[2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0],
    e: &[
        2.0 / 9.0 - 7.0 / 24.0,
        1.0 / 3.0 - 0.25,
        4.0 / 9.0 - 1.0 / 3.0,
        -0.125,
    ],
    lower_order: 2,
};

const DP54: Tableau = Tableau {
    c: &[0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0],
    a: &[
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    b: &[
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    e: &[
        35.0 / 384.0 - 5179.0 / 57600.0,
        0.0,
        500.0 / 1113.0 - 7571.0 / 16695.0,
        125.0 / 192.0 - 393.0 / 640.0,
        -2187.0 / 6784.0 + 92097.0 / 339200.0,
        11.0 / 84.0 - 187.0 / 2100.0,
        -1.0 / 40.0,
    ],
    lower_order: 4,
};

/// Integrate `sys` from `(t0, x0)` to `t_end`, calling `sample(t, x)` at t0, t0 + dt, … ≤ t_end
/// (and at t_end). `sample` may return `false` to stop early. Returns the counters.
pub fn integrate<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &[f64],
    t_end: f64,
    sample_dt: f64,
    opts: &IntegratorOptions,
    mut sample: impl FnMut(f64, &[f64]) -> bool,
) -> Result<IntegrationStats, DynamicsError> {
    opts.validate()
        .map_err(|e| DynamicsError::Field(e.within("integrator")))?;
    check_range("sample_dt_s", sample_dt, 1e-9, 1e6, "s")?;
    if !(t_end.is_finite() && t0.is_finite() && t_end > t0) {
        return Err(FieldError::new("duration_s", "must be a positive finite duration").into());
    }
    let n = sys.dim();
    if x0.len() != n {
        return Err(FieldError::new("initial_state", format!("needs {n} values, got {}", x0.len())).into());
    }
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return Err(FieldError::new(format!("initial_state[{i}]"), "must be finite").into());
    }
    if let Some(a) = &opts.atol_per_state
        && a.len() != n
    {
        return Err(FieldError::new(
            "integrator.atol_per_state",
            format!("needs {n} values, got {}", a.len()),
        )
        .into());
    }
    let tab = match opts.method {
        Method::BogackiShampine23 => &BS23,
        Method::DormandPrince54 => &DP54,
        Method::Rosenbrock23 => return rosenbrock23(sys, t0, x0, t_end, sample_dt, opts, false, sample),
        Method::Rosenbrock2Fixed => return rosenbrock23(sys, t0, x0, t_end, sample_dt, opts, true, sample),
        Method::ImexArk43 => return ark43(sys, t0, x0, t_end, sample_dt, opts, false, sample),
    };
    let s = tab.c.len();
    let mut k: Vec<Vec<f64>> = vec![vec![0.0; n]; s];
    let mut x = x0.to_vec();
    let mut xn = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut stats = IntegrationStats::default();

    let mut t = t0;
    sys.rhs(t, &x, &mut k[0])?;
    stats.rhs_evaluations += 1;
    if !sample(t, &x) {
        return Ok(stats);
    }
    let mut samples = Sampler::new(t0, sample_dt, t_end, n);

    // Initial step (Hairer et al. §II.4, simplified).
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..n {
        let sc = opts.atol_of(i) + opts.rtol * x[i].abs();
        d0 += (x[i] / sc).powi(2);
        d1 += (k[0][i] / sc).powi(2);
    }
    let (d0, d1) = ((d0 / n as f64).sqrt(), (d1 / n as f64).sqrt());
    let mut h = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h = h.min(opts.max_step_s).min(t_end - t0).max(1e-12);

    let q = tab.lower_order as f64;
    let mut attempts = 0u64;
    while t < t_end {
        h = next_attempt(&mut attempts, opts, t, h, t_end)?;
        // Stages.
        for st in 1..s {
            for i in 0..n {
                let mut acc = x[i];
                for (j, a) in tab.a[st].iter().enumerate() {
                    acc += h * a * k[j][i];
                }
                tmp[i] = acc;
            }
            let (head, tail) = k.split_at_mut(st);
            let _ = head;
            sys.rhs(t + tab.c[st] * h, &tmp, &mut tail[0])?;
            stats.rhs_evaluations += 1;
        }
        // Solution: for FSAL tableaux the last stage is at the new point with b = a[last].
        let fsal = tab.b[s - 1] == 0.0 && tab.c[s - 1] == 1.0;
        let mut err = 0.0;
        for i in 0..n {
            let mut acc = x[i];
            let mut e = 0.0;
            for ((kj, bj), ej) in k.iter().zip(tab.b).zip(tab.e) {
                acc += h * bj * kj[i];
                e += h * ej * kj[i];
            }
            xn[i] = acc;
            let sc = opts.atol_of(i) + opts.rtol * x[i].abs().max(acc.abs());
            err += (e / sc).powi(2);
        }
        err = (err / n as f64).sqrt();
        if !err.is_finite() || xn.iter().any(|v| !v.is_finite()) {
            stats.rejected_steps += 1;
            h *= 0.25;
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(DynamicsError::NonFinite { t_s: t });
            }
            continue;
        }
        if err <= 1.0 {
            let t_new = t + h;
            // Derivative at the new point.
            if fsal {
                // k[s-1] is f(t+h, xn) because the last stage equals the solution.
            } else {
                let (head, tail) = k.split_at_mut(s - 1);
                let _ = head;
                sys.rhs(t_new, &xn, &mut tail[0])?;
                stats.rhs_evaluations += 1;
            }
            // Sampling by cubic Hermite on [t, t_new] with f(t) = k[0], f(t_new) = k[s-1].
            if !samples.emit(t, h, &x, &k[0], &xn, &k[s - 1], &mut sample) {
                stats.accepted_steps += 1;
                return Ok(stats);
            }
            t = t_new;
            x.copy_from_slice(&xn);
            k.swap(0, s - 1);
            stats.accepted_steps += 1;
            if t >= t_end {
                break;
            }
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-1.0 / (q + 1.0))).clamp(0.2, 5.0)
            };
            h = (h * fac).min(opts.max_step_s);
        } else {
            stats.rejected_steps += 1;
            let fac = (0.9 * err.powf(-1.0 / (q + 1.0))).clamp(0.1, 0.9);
            h *= fac;
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(DynamicsError::StepTooSmall { t_s: t });
            }
        }
    }
    Ok(stats)
}

fn next_sample_time_le(ts: f64, t_new: f64, t_end: f64) -> bool {
    ts <= t_new + 1e-12 * t_end.abs().max(1.0)
}

/// Count one more attempted step (checking the cancel flag and the budget) and clip `h` to
/// the end: the step to attempt from `t`.
fn next_attempt(
    attempts: &mut u64,
    opts: &IntegratorOptions,
    t: f64,
    h: f64,
    t_end: f64,
) -> Result<f64, DynamicsError> {
    *attempts += 1;
    opts.cancel.check()?;
    if *attempts > opts.max_steps {
        return Err(DynamicsError::TooManySteps {
            t_s: t,
            steps: opts.max_steps,
        });
    }
    Ok(if t + h > t_end { t_end - t } else { h })
}

/// The first step of the linearly implicit and additive methods, s: `max_step_s` at a fixed
/// step, else 0.1 ms (at most `max_step_s`), never past the end.
fn first_step(opts: &IntegratorOptions, fixed: bool, span: f64) -> f64 {
    if fixed {
        opts.max_step_s
    } else {
        1e-4f64.min(opts.max_step_s)
    }
    .min(span)
}

/// The fixed-interval output: t0, t0 + dt, … ≤ t_end (and t_end), each by cubic Hermite
/// interpolation on the accepted step that covers it.
struct Sampler {
    t0: f64,
    dt: f64,
    t_end: f64,
    next: u64,
    interp: Vec<f64>,
}

impl Sampler {
    fn new(t0: f64, dt: f64, t_end: f64, n: usize) -> Self {
        Self {
            t0,
            dt,
            t_end,
            next: 1,
            interp: vec![0.0; n],
        }
    }

    fn time(&self, i: u64) -> f64 {
        (self.t0 + i as f64 * self.dt).min(self.t_end)
    }

    /// Hand `sample` every output time in (t, t + h] from (x0, f0) at t and (x1, f1) at t + h;
    /// false when `sample` asked to stop.
    #[allow(clippy::too_many_arguments)]
    fn emit(
        &mut self,
        t: f64,
        h: f64,
        x0: &[f64],
        f0: &[f64],
        x1: &[f64],
        f1: &[f64],
        sample: &mut impl FnMut(f64, &[f64]) -> bool,
    ) -> bool {
        while next_sample_time_le(self.time(self.next), t + h, self.t_end) {
            let ts = self.time(self.next);
            hermite((ts - t) / h, h, x0, f0, x1, f1, &mut self.interp);
            let keep_going = sample(ts, &self.interp);
            self.next += 1;
            if !keep_going {
                return false;
            }
            if ts >= self.t_end {
                break;
            }
        }
        true
    }
}

/// Cubic Hermite interpolation on [t, t + h] from (x0, f0) and (x1, f1), θ = (ts − t)/h.
fn hermite(th: f64, h: f64, x0: &[f64], f0: &[f64], x1: &[f64], f1: &[f64], out: &mut [f64]) {
    let h00 = (1.0 + 2.0 * th) * (1.0 - th).powi(2);
    let h10 = th * (1.0 - th).powi(2);
    let h01 = th * th * (3.0 - 2.0 * th);
    let h11 = th * th * (th - 1.0);
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
    }
}

/// Shampine & Reichelt's Rosenbrock 2(3) (ode23s): with d = 1/(2 + √2), W = I − h·d·J,
/// T = ∂f/∂t,
///   k1 = W⁻¹(F0 + h·d·T), F1 = f(t + h/2, x + h·k1/2), k2 = W⁻¹(F1 − k1) + k1,
///   x_new = x + h·k2, F2 = f(t + h, x_new),
///   k3 = W⁻¹(F2 − e32(k2 − F1) − 2(k1 − F0) + h·d·T), e32 = 6 + √2,
///   error ≈ h(k1 − 2k2 + k3)/6.
/// J and T by forward differences (n + 1 extra right-hand sides per step). `fixed`: every step
/// `max_step_s` long and accepted ([`Method::Rosenbrock2Fixed`]; k3 and the error unused).
#[allow(clippy::too_many_arguments)]
fn rosenbrock23<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &[f64],
    t_end: f64,
    sample_dt: f64,
    opts: &IntegratorOptions,
    fixed: bool,
    mut sample: impl FnMut(f64, &[f64]) -> bool,
) -> Result<IntegrationStats, DynamicsError> {
    use nalgebra::{DMatrix, DVector};
    let n = x0.len();
    let d = 1.0 / (2.0 + std::f64::consts::SQRT_2);
    let e32 = 6.0 + std::f64::consts::SQRT_2;
    let mut stats = IntegrationStats::default();
    let mut x = x0.to_vec();
    let mut f0 = vec![0.0; n];
    let mut f1 = vec![0.0; n];
    let mut f2 = vec![0.0; n];
    let mut ft = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut xn = vec![0.0; n];
    let mut jac = DMatrix::<f64>::zeros(n, n);
    let mut t = t0;
    sys.rhs(t, &x, &mut f0)?;
    stats.rhs_evaluations += 1;
    if !sample(t, &x) {
        return Ok(stats);
    }
    let mut samples = Sampler::new(t0, sample_dt, t_end, n);
    let mut h = first_step(opts, fixed, t_end - t0);
    let mut attempts = 0u64;
    let mut need_jac = true;
    let mut tdot = vec![0.0; n];
    while t < t_end {
        h = next_attempt(&mut attempts, opts, t, h, t_end)?;
        if need_jac {
            for j in 0..n {
                let dj = 1.5e-8 * x[j].abs().max(1e-3);
                tmp.copy_from_slice(&x);
                tmp[j] += dj;
                sys.rhs(t, &tmp, &mut ft)?;
                for i in 0..n {
                    jac[(i, j)] = (ft[i] - f0[i]) / dj;
                }
            }
            let dt = 1e-8 * t.abs().max(1.0);
            sys.rhs(t + dt, &x, &mut ft)?;
            for i in 0..n {
                tdot[i] = (ft[i] - f0[i]) / dt;
            }
            stats.rhs_evaluations += n as u64 + 1;
            need_jac = false;
        }
        let w = DMatrix::<f64>::identity(n, n) - &jac * (h * d);
        let lu = w.lu();
        let solve = |rhs: DVector<f64>| lu.solve(&rhs);
        let k1 = solve(DVector::from_fn(n, |i, _| f0[i] + h * d * tdot[i]));
        let Some(k1) = k1 else {
            if fixed {
                return Err(DynamicsError::StepTooSmall { t_s: t });
            }
            h *= 0.5;
            stats.rejected_steps += 1;
            continue;
        };
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        sys.rhs(t + 0.5 * h, &tmp, &mut f1)?;
        let Some(k2) = solve(DVector::from_fn(n, |i, _| f1[i] - k1[i])) else {
            if fixed {
                return Err(DynamicsError::StepTooSmall { t_s: t });
            }
            h *= 0.5;
            stats.rejected_steps += 1;
            continue;
        };
        let k2 = k2 + &k1;
        for i in 0..n {
            xn[i] = x[i] + h * k2[i];
        }
        sys.rhs(t + h, &xn, &mut f2)?;
        stats.rhs_evaluations += 2;
        let err = if fixed {
            if xn.iter().any(|v| !v.is_finite()) {
                return Err(DynamicsError::NonFinite { t_s: t });
            }
            0.0
        } else {
            let Some(k3) = solve(DVector::from_fn(n, |i, _| {
                f2[i] - e32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i]) + h * d * tdot[i]
            })) else {
                h *= 0.5;
                stats.rejected_steps += 1;
                continue;
            };
            let mut err = 0.0;
            for i in 0..n {
                let e = h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i]);
                let sc = opts.atol_of(i) + opts.rtol * x[i].abs().max(xn[i].abs());
                err += (e / sc).powi(2);
            }
            (err / n as f64).sqrt()
        };
        if !err.is_finite() {
            stats.rejected_steps += 1;
            h *= 0.25;
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(DynamicsError::NonFinite { t_s: t });
            }
            continue;
        }
        if err <= 1.0 {
            let t_new = t + h;
            if !samples.emit(t, h, &x, &f0, &xn, &f2, &mut sample) {
                stats.accepted_steps += 1;
                return Ok(stats);
            }
            t = t_new;
            x.copy_from_slice(&xn);
            f0.copy_from_slice(&f2);
            stats.accepted_steps += 1;
            need_jac = true;
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 5.0)
            };
            h = (h * fac).min(opts.max_step_s);
            if fixed {
                h = opts.max_step_s;
            }
        } else {
            stats.rejected_steps += 1;
            h *= (0.9 * err.powf(-1.0 / 3.0)).clamp(0.1, 0.9);
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(DynamicsError::StepTooSmall { t_s: t });
            }
        }
    }
    Ok(stats)
}

/// ARK4(3)6L[2]SA of Kennedy & Carpenter (2003, Appl. Numer. Math. 44:139–181, Tables 4 and
/// 5): abscissae, explicit and implicit (ESDIRK, γ = 1/4) stage coefficients (row i: a_i1 …
/// a_i,i−1; the implicit diagonal is γ), the shared weights b and the embedded weights b̂.
mod ark436 {
    pub const GAMMA: f64 = 0.25;
    pub const C: [f64; 6] = [0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0];
    pub const AE: [[f64; 5]; 6] = [
        [0.0; 5],
        [0.5, 0.0, 0.0, 0.0, 0.0],
        [13861.0 / 62500.0, 6889.0 / 62500.0, 0.0, 0.0, 0.0],
        [
            -116923316275.0 / 2393684061468.0,
            -2731218467317.0 / 15368042101831.0,
            9408046702089.0 / 11113171139209.0,
            0.0,
            0.0,
        ],
        [
            -451086348788.0 / 2902428689909.0,
            -2682348792572.0 / 7519795681897.0,
            12662868775082.0 / 11960479115383.0,
            3355817975965.0 / 11060851509271.0,
            0.0,
        ],
        [
            647845179188.0 / 3216320057751.0,
            73281519250.0 / 8382639484533.0,
            552539513391.0 / 3454668386233.0,
            3354512671639.0 / 8306763924573.0,
            4040.0 / 17871.0,
        ],
    ];
    pub const AI: [[f64; 5]; 6] = [
        [0.0; 5],
        [0.25, 0.0, 0.0, 0.0, 0.0],
        [8611.0 / 62500.0, -1743.0 / 31250.0, 0.0, 0.0, 0.0],
        [
            5012029.0 / 34652500.0,
            -654441.0 / 2922500.0,
            174375.0 / 388108.0,
            0.0,
            0.0,
        ],
        [
            15267082809.0 / 155376265600.0,
            -71443401.0 / 120774400.0,
            730878875.0 / 902184768.0,
            2285395.0 / 8070912.0,
            0.0,
        ],
        [
            82889.0 / 524892.0,
            0.0,
            15625.0 / 83664.0,
            69875.0 / 102672.0,
            -2260.0 / 8211.0,
        ],
    ];
    pub const B: [f64; 6] = [
        82889.0 / 524892.0,
        0.0,
        15625.0 / 83664.0,
        69875.0 / 102672.0,
        -2260.0 / 8211.0,
        0.25,
    ];
    pub const B_HAT: [f64; 6] = [
        4586570599.0 / 29645900160.0,
        0.0,
        178811875.0 / 945068544.0,
        814220225.0 / 1159782912.0,
        -3700637.0 / 11593932.0,
        61727.0 / 225920.0,
    ];
}

/// The additive pair of [`ark436`] on f = L·x + g with L = [`OdeSystem::linear_part`]:
///   Z_1 = x;  (I − hγL)·Z_i = x + h·Σ_{j<i} (aE_ij·g(Z_j) + aI_ij·L·Z_j),  i = 2…6;
///   x_new = x + h·Σ b_i·f(Z_i),  error = h·Σ (b_i − b̂_i)·f(Z_i),
/// with g(Z) = f(Z) − L·Z, so each stage costs one right-hand side and a solve with the one
/// matrix (I − hγL)⁻¹ of the step; f(x_new) is the next step's first stage and the sampling's
/// end slope (6 right-hand sides per step, as Dormand–Prince). `fixed`: every step
/// `max_step_s` long and accepted (tests of the order).
#[allow(clippy::too_many_arguments)]
fn ark43<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &[f64],
    t_end: f64,
    sample_dt: f64,
    opts: &IntegratorOptions,
    fixed: bool,
    mut sample: impl FnMut(f64, &[f64]) -> bool,
) -> Result<IntegrationStats, DynamicsError> {
    use ark436::{AE, AI, B, B_HAT, C, GAMMA};
    use nalgebra::DMatrix;
    let n = x0.len();
    let lin = sys
        .linear_part()
        .filter(|l| l.len() == n * n && l.iter().all(|v| v.is_finite()));
    let matvec = |m: &[f64], v: &[f64], out: &mut [f64]| {
        for (i, o) in out.iter_mut().enumerate() {
            *o = m[i * n..(i + 1) * n].iter().zip(v).map(|(a, b)| a * b).sum();
        }
    };
    let mut stats = IntegrationStats::default();
    let mut x = x0.to_vec();
    // f(Z_i), g(Z_i) = f − L·Z and L·Z_i of the six stages.
    let mut f: Vec<Vec<f64>> = vec![vec![0.0; n]; 6];
    let mut ge: Vec<Vec<f64>> = vec![vec![0.0; n]; 6];
    let mut gi: Vec<Vec<f64>> = vec![vec![0.0; n]; 6];
    let mut f_new = vec![0.0; n];
    let mut rhs_v = vec![0.0; n];
    let mut z = vec![0.0; n];
    let mut xn = vec![0.0; n];
    // (I − hγL)⁻¹ of the step, row-major, and the h it was formed for.
    let mut minv = vec![0.0; n * n];
    let mut minv_h = f64::NAN;
    let mut t = t0;
    sys.rhs(t, &x, &mut f[0])?;
    stats.rhs_evaluations += 1;
    if !sample(t, &x) {
        return Ok(stats);
    }
    let mut samples = Sampler::new(t0, sample_dt, t_end, n);
    let mut h = first_step(opts, fixed, t_end - t0);
    let mut attempts = 0u64;
    while t < t_end {
        h = next_attempt(&mut attempts, opts, t, h, t_end)?;
        if let Some(l) = &lin
            && minv_h != h
        {
            let m = DMatrix::<f64>::from_fn(n, n, |i, j| {
                f64::from(u8::from(i == j)) - h * GAMMA * l[i * n + j]
            });
            let Some(inv) = m.try_inverse() else {
                return Err(DynamicsError::StepTooSmall { t_s: t });
            };
            for i in 0..n {
                for j in 0..n {
                    minv[i * n + j] = inv[(i, j)];
                }
            }
            minv_h = h;
        }
        // Stage 1 at x: f(x) is known.
        match &lin {
            Some(l) => {
                matvec(l, &x, &mut gi[0]);
                for i in 0..n {
                    ge[0][i] = f[0][i] - gi[0][i];
                }
            }
            None => ge[0].copy_from_slice(&f[0]),
        }
        let mut bad = false;
        for st in 1..6 {
            for i in 0..n {
                let mut acc = x[i];
                for j in 0..st {
                    acc += h * (AE[st][j] * ge[j][i] + AI[st][j] * gi[j][i]);
                }
                rhs_v[i] = acc;
            }
            if lin.is_some() {
                matvec(&minv, &rhs_v, &mut z);
            } else {
                z.copy_from_slice(&rhs_v);
            }
            if z.iter().any(|v| !v.is_finite()) {
                bad = true;
                break;
            }
            let (head, tail) = f.split_at_mut(st);
            let _ = head;
            sys.rhs(t + C[st] * h, &z, &mut tail[0])?;
            stats.rhs_evaluations += 1;
            match &lin {
                Some(l) => {
                    matvec(l, &z, &mut gi[st]);
                    for i in 0..n {
                        ge[st][i] = f[st][i] - gi[st][i];
                    }
                }
                None => ge[st].copy_from_slice(&f[st]),
            }
        }
        let mut err = 0.0;
        if !bad {
            for i in 0..n {
                let mut acc = x[i];
                let mut e = 0.0;
                for st in 0..6 {
                    acc += h * B[st] * f[st][i];
                    e += h * (B[st] - B_HAT[st]) * f[st][i];
                }
                xn[i] = acc;
                rhs_v[i] = e;
            }
            // The estimate filtered by (I − hγL)⁻¹ (Hairer & Wanner, Solving ODEs II, §IV.8,
            // eq. 8.20): the embedded b̂ is not stiffly accurate, so in the stiff components the
            // raw difference overstates the error by ≈ h·|λ|·γ and would hold the step to the
            // stiff time scale again.
            if lin.is_some() {
                matvec(&minv, &rhs_v, &mut z);
            } else {
                z.copy_from_slice(&rhs_v);
            }
            for i in 0..n {
                let sc = opts.atol_of(i) + opts.rtol * x[i].abs().max(xn[i].abs());
                err += (z[i] / sc).powi(2);
            }
            err = (err / n as f64).sqrt();
        }
        if fixed {
            if bad || xn.iter().any(|v| !v.is_finite()) {
                return Err(DynamicsError::NonFinite { t_s: t });
            }
            err = 0.0;
        }
        if bad || !err.is_finite() || xn.iter().any(|v| !v.is_finite()) {
            stats.rejected_steps += 1;
            h *= 0.25;
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(DynamicsError::NonFinite { t_s: t });
            }
            continue;
        }
        if err <= 1.0 {
            let t_new = t + h;
            sys.rhs(t_new, &xn, &mut f_new)?;
            stats.rhs_evaluations += 1;
            if !samples.emit(t, h, &x, &f[0], &xn, &f_new, &mut sample) {
                stats.accepted_steps += 1;
                return Ok(stats);
            }
            t = t_new;
            x.copy_from_slice(&xn);
            f[0].copy_from_slice(&f_new);
            stats.accepted_steps += 1;
            if t >= t_end {
                break;
            }
            h = if fixed {
                opts.max_step_s
            } else if err == 0.0 {
                (h * 5.0).min(opts.max_step_s)
            } else {
                (h * (0.9 * err.powf(-0.25)).clamp(0.2, 5.0)).min(opts.max_step_s)
            };
        } else {
            stats.rejected_steps += 1;
            h *= (0.9 * err.powf(-0.25)).clamp(0.1, 0.9);
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(DynamicsError::StepTooSmall { t_s: t });
            }
        }
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Prothero–Robinson: x′ = λ(x − cos t) − sin t, exact x = cos t, with λ = −1e6.
    struct ProtheroRobinson;
    impl OdeSystem for ProtheroRobinson {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
            dx[0] = -1e6 * (x[0] - t.cos()) - t.sin();
            Ok(())
        }
    }

    /// Two decoupled damped oscillators (x, ẋ): a slow one (5 Hz, ζ = 0.02, a bogie mode) and a
    /// fast one (490 Hz, ζ = 0.08, the ringing of a conformal worn contact on rigid rails).
    struct TwoModes;
    const SLOW: (f64, f64) = (2.0 * std::f64::consts::PI * 5.0, 0.02);
    const FAST: (f64, f64) = (2.0 * std::f64::consts::PI * 490.0, 0.08);
    impl OdeSystem for TwoModes {
        fn dim(&self) -> usize {
            4
        }
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
            for (k, (w, z)) in [SLOW, FAST].into_iter().enumerate() {
                dx[2 * k] = x[2 * k + 1];
                dx[2 * k + 1] = -w * w * x[2 * k] - 2.0 * z * w * x[2 * k + 1];
            }
            Ok(())
        }
    }

    fn last(
        sys: &dyn OdeSystem,
        x0: &[f64],
        t_end: f64,
        opts: &IntegratorOptions,
    ) -> Result<Vec<f64>, DynamicsError> {
        let mut out = x0.to_vec();
        integrate(sys, 0.0, x0, t_end, t_end, opts, |_, x| {
            out.copy_from_slice(x);
            true
        })?;
        Ok(out)
    }

    fn fixed(step: f64, t_end: f64) -> IntegratorOptions {
        IntegratorOptions {
            method: Method::Rosenbrock2Fixed,
            max_step_s: step,
            max_steps: (t_end / step).ceil() as u64 + 2,
            ..Default::default()
        }
    }

    /// L-stability: at |λh| = 250 the fixed step stays on the smooth solution (the error of an
    /// L-stable second-order W-method on Prothero–Robinson is O(h²/|λ|) there), while the
    /// adaptive explicit method needs |λh| < 3.3 and exhausts a budget that would be ample at
    /// the fixed step.
    #[test]
    fn the_fixed_l_stable_step_follows_a_stiff_problem_the_explicit_one_cannot() {
        let x = last(&ProtheroRobinson, &[1.0], 1.0, &fixed(2.5e-4, 1.0)).unwrap();
        assert!((x[0] - 1f64.cos()).abs() < 1e-6, "{} vs {}", x[0], 1f64.cos());
        let explicit = IntegratorOptions {
            max_steps: 40_000,
            ..Default::default()
        };
        assert!(matches!(
            last(&ProtheroRobinson, &[1.0], 1.0, &explicit),
            Err(DynamicsError::TooManySteps { .. })
        ));
    }

    /// At the campaign's 0.25 ms the slow mode (ωh = 0.008) is followed to second order: after
    /// 1 s (5 periods) within 1e-3 of the exact damped cosine's amplitude. The fast one (ωh =
    /// 0.77) is damped at least as fast as it really decays: it is not amplified.
    #[test]
    fn the_fixed_step_follows_slow_modes_and_damps_fast_ones() {
        let exact = |(w, z): (f64, f64), t: f64| {
            let wd = w * (1.0 - z * z).sqrt();
            (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin())
        };
        let x = last(&TwoModes, &[1.0, 0.0, 1.0, 0.0], 1.0, &fixed(2.5e-4, 1.0)).unwrap();
        assert!(
            (x[0] - exact(SLOW, 1.0)).abs() < 1e-3,
            "{} vs {}",
            x[0],
            exact(SLOW, 1.0)
        );
        let y = last(&TwoModes, &[1.0, 0.0, 1.0, 0.0], 0.01, &fixed(2.5e-4, 0.01)).unwrap();
        let envelope = (-FAST.1 * FAST.0 * 0.01).exp();
        assert!(
            y[2].abs() <= envelope,
            "fast mode {} above its envelope {envelope}",
            y[2]
        );
    }

    /// Kennedy & Carpenter's tables satisfy the order conditions they were built for (rooted
    /// trees to order 4, Hairer, Nørsett & Wanner I, §II.2): row sums equal c, the weights b
    /// make each table and every explicit–implicit coupling of order 4, the embedded b̂ of
    /// order 3. The rationals of the paper are 13-digit approximations: 1e-10.
    #[test]
    fn the_additive_tables_satisfy_their_order_conditions() {
        use ark436::{AE, AI, B, B_HAT, C, GAMMA};
        let ae = |i: usize, j: usize| if j < i { AE[i][j] } else { 0.0 };
        let ai = |i: usize, j: usize| {
            if j < i {
                AI[i][j]
            } else if j == i && i > 0 {
                GAMMA
            } else {
                0.0
            }
        };
        let tables: [&dyn Fn(usize, usize) -> f64; 2] = [&ae, &ai];
        let tol = 1e-10;
        for a in tables {
            for (i, c) in C.iter().enumerate() {
                let row: f64 = (0..6).map(|j| a(i, j)).sum();
                assert!((row - c).abs() < tol, "row {i}: {row} vs c {c}");
            }
        }
        let dot = |w: &[f64; 6], v: &dyn Fn(usize) -> f64| (0..6).map(|i| w[i] * v(i)).sum::<f64>();
        for (w, order) in [(&B, 4), (&B_HAT, 3)] {
            let mut conds: Vec<(f64, f64)> = vec![
                (dot(w, &|_| 1.0), 1.0),
                (dot(w, &|i| C[i]), 0.5),
                (dot(w, &|i| C[i] * C[i]), 1.0 / 3.0),
            ];
            for a in tables {
                conds.push((dot(w, &|i| (0..6).map(|j| a(i, j) * C[j]).sum()), 1.0 / 6.0));
            }
            if order == 4 {
                conds.push((dot(w, &|i| C[i].powi(3)), 0.25));
                for a in tables {
                    conds.push((
                        dot(w, &|i| C[i] * (0..6).map(|j| a(i, j) * C[j]).sum::<f64>()),
                        0.125,
                    ));
                    conds.push((
                        dot(w, &|i| (0..6).map(|j| a(i, j) * C[j] * C[j]).sum()),
                        1.0 / 12.0,
                    ));
                    for a2 in tables {
                        let inner = |j: usize| (0..6).map(|k| a2(j, k) * C[k]).sum::<f64>();
                        conds.push((dot(w, &|i| (0..6).map(|j| a(i, j) * inner(j)).sum()), 1.0 / 24.0));
                    }
                }
            }
            for (k, (got, want)) in conds.iter().enumerate() {
                assert!(
                    (got - want).abs() < tol,
                    "order {order}, condition {k}: {got} vs {want}"
                );
            }
        }
    }

    /// The unit circle x1 = cos t, x2 = sin t of x1′ = −x2·r², x2′ = x1·r² (r² = x1² + x2²), split
    /// with an arbitrary linear part L = [[−3, 1], [−1, −2]] (f − L·x explicit): the splitting
    /// is exact, so the fixed-step error after 2 s must fall as h⁴.
    struct SplitCircle;
    impl OdeSystem for SplitCircle {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
            let r2 = x[0] * x[0] + x[1] * x[1];
            dx[0] = -x[1] * r2;
            dx[1] = x[0] * r2;
            Ok(())
        }
        fn linear_part(&self) -> Option<Vec<f64>> {
            Some(vec![-3.0, 1.0, -1.0, -2.0])
        }
    }

    #[test]
    fn the_additive_method_converges_at_fourth_order() {
        let err = |h: f64| {
            let mut out = [0.0; 2];
            let opts = IntegratorOptions {
                max_step_s: h,
                max_steps: (2.0 / h).ceil() as u64 + 2,
                ..Default::default()
            };
            ark43(&SplitCircle, 0.0, &[1.0, 0.0], 2.0, 2.0, &opts, true, |_, x| {
                out.copy_from_slice(x);
                true
            })
            .unwrap();
            (out[0] - 2f64.cos()).hypot(out[1] - 2f64.sin())
        };
        let (e1, e2) = (err(0.05), err(0.025));
        let order = (e1 / e2).log2();
        assert!(
            (3.7..4.5).contains(&order),
            "observed order {order} ({e1:e} → {e2:e})"
        );
    }

    /// A slow 2 Hz oscillator (ζ = 0.02) pulled by a relaxing state z′ = −7500·(z − x), the
    /// relaxation as fast as the paper's primary yaw damping (−7.5e3 1/s). Given that stiff
    /// term as the linear part, the additive method's steps follow the 2 Hz mode: far fewer
    /// than Dormand–Prince's, which must keep |λh| < 3.3, and it lands on the same state.
    struct SlowWithStiffLinear;
    const RELAX: f64 = 7500.0;
    const W2: f64 = 2.0 * 2.0 * std::f64::consts::PI;
    impl OdeSystem for SlowWithStiffLinear {
        fn dim(&self) -> usize {
            3
        }
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
            dx[0] = x[1];
            dx[1] = -W2 * W2 * x[0] - 2.0 * 0.02 * W2 * x[1] + 10.0 * (x[2] - x[0]);
            dx[2] = -RELAX * (x[2] - x[0]);
            Ok(())
        }
        fn linear_part(&self) -> Option<Vec<f64>> {
            Some(vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, RELAX, 0.0, -RELAX])
        }
    }

    #[test]
    fn the_additive_method_steps_over_a_stiff_linear_relaxation() {
        let run = |method| {
            let opts = IntegratorOptions {
                method,
                rtol: 1e-4,
                atol: 1e-8,
                ..Default::default()
            };
            let mut out = vec![0.0; 3];
            let stats = integrate(
                &SlowWithStiffLinear,
                0.0,
                &[1.0, 0.0, 0.0],
                2.0,
                2.0,
                &opts,
                |_, x| {
                    out.copy_from_slice(x);
                    true
                },
            )
            .unwrap();
            (stats, out)
        };
        let (imex, xi) = run(Method::ImexArk43);
        let (dp, xd) = run(Method::DormandPrince54);
        // Dormand–Prince is held near h = 3.3/7500 s: at least 2 s / 0.5 ms = 4 000 steps.
        assert!(dp.accepted_steps > 4000, "{dp:?}");
        assert!(imex.accepted_steps * 5 < dp.accepted_steps, "{imex:?} vs {dp:?}");
        assert!((xi[0] - xd[0]).abs() < 1e-4, "{} vs {}", xi[0], xd[0]);
    }

    /// Per-state absolute tolerances must match the system's dimension.
    #[test]
    fn a_per_state_tolerance_of_the_wrong_length_is_refused_by_name() {
        let opts = IntegratorOptions {
            atol_per_state: Some(vec![1e-8; 3]),
            ..Default::default()
        };
        let e = integrate(&TwoModes, 0.0, &[1.0, 0.0, 1.0, 0.0], 0.1, 0.1, &opts, |_, _| {
            true
        })
        .unwrap_err();
        assert!(e.to_string().contains("atol_per_state"), "{e}");
    }
}
