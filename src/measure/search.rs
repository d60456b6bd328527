//! Calibrating several parameters: a derivative-free search over campaigns.
//!
//! `wear.scale` never costs a campaign of its own ([`super::fit`]: one history predicts every
//! scale), so it is profiled out of each trial: a trial runs the base spec with the other
//! parameters θ set (at the base's own scale) and its objective is S*(θ) = min_c S(c, θ), the
//! best weighted sum of squares over `wear.scale` in its range (or S at the base's scale when
//! `wear.scale` is not fitted). The other parameters are searched in u = ln θ by argmin's
//! Nelder–Mead (Nelder & Mead 1965, argmin's default coefficients 1, 2, ½, ½):
//!
//! - the initial simplex, evaluated as one batch (its campaigns run in parallel), is the base's
//!   values clamped into the ranges and, per parameter, that point moved by a quarter of the
//!   range in ln θ (towards the range's middle);
//! - trial points are snapped to a lattice 4 % apart in θ ([`LATTICE`]: the numerics' run-to-run
//!   spread, below which two trials differ by the noise of their update sequences, not by
//!   signal) and clamped into the ranges, so that a converging simplex revisits finished trials
//!   instead of running new ones, and the search ends when its simplex has collapsed onto one
//!   lattice point or [`MAX_RUNS`] trials ran;
//! - the search is a pure function of the finished trials ([`next`]): replayed from the start
//!   each time, it asks for the first trial it has not got. A calibration that is interrupted
//!   and resumed (a worker killed, a CLI run stopped) therefore takes the same path and ends
//!   with the same result, to the byte.
//!
//! **Interval** (profile likelihood on a response surface, [`report`]): a full quadratic S̃ in
//! u fitted by least squares to every trial gives the Hessian H at its minimum; the 95 %
//! interval of θ_j is u*_j ± √(2Δ (H⁻¹)_jj) with Δ = χ²₁(95 %)·max(1, S̃_min/(n − p)) (p all
//! fitted parameters), extended to contain the best trial and clamped to the range. The
//! quadratic smooths the noise of S*(θ) (a campaign's metrics move by about σ when a changed
//! parameter changes its update sequence). With too few trials or a surface that is not convex
//! the interval is the whole range: the records do not determine that parameter.
//! `wear.scale`'s interval and the re-profiling distance's follow their trend over the trials
//! (ln c* and ln D, quadratics in u) across that region, widened in quadrature by the best
//! trial's own interval in c, 1.96 × the trials' scatter about the trend, and the numerics'
//! ±4 %.

use std::cell::RefCell;
use std::collections::BTreeMap;

use argmin::core::{CostFunction, Error as ArgminError, Executor, State, TerminationReason};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{DMatrix, DVector};

use super::Metric;
use super::calibration::{CalibrationReport, FittedParam, INTERVAL_METHOD_SEARCH, ParamRange};
use super::fit::{
    NUMERICS_SPREAD, Observations, Reprofile, ScaledHistory, best_scale, limit_name, residuals_at,
    scale_region, ssq_at, threshold, widen,
};

/// Most campaigns a calibration of more than `wear.scale` runs (the initial simplex
/// included); the report says how many ran and whether the search converged before the cap.
pub const MAX_RUNS: usize = 25;

/// Spacing of the trial lattice in ln θ: ln 1.04, trials 4 % apart (the numerics' spread; on
/// the R = −600 m test curve two trials 1 % apart in `wear.flange_scale` differed by 40 in S*,
/// a third of its value: docs/calibration.md).
pub const LATTICE: f64 = 0.039_220_713_153_281_3;

/// A trial: the lattice index of each searched parameter (θ_j = e^(k_j·LATTICE)).
pub type Key = Vec<i64>;

/// What is fitted: the searched parameters (not `wear.scale`) and `wear.scale`'s range if it
/// is fitted too.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Searched parameters, in the request's order without `wear.scale`.
    pub searched: Vec<ParamRange>,
    /// `wear.scale`'s range, when it is fitted.
    pub scale: Option<ParamRange>,
    /// Where each parameter sits in the request's list (`wear.scale` included).
    pub order: Vec<Slot>,
    /// The base's `wear.scale` (the scale every trial runs at).
    pub base_scale: f64,
    /// The base's value of each searched parameter (where the simplex starts).
    pub start: Vec<f64>,
}

/// A request parameter: `wear.scale` or the j-th searched one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// `wear.scale`.
    Scale,
    /// `searched[j]`.
    Searched(usize),
}

impl Problem {
    /// Split `params` (already checked) into the searched ones and `wear.scale`; `start` is the
    /// base spec's value of each parameter in `params`' order.
    pub fn new(params: &[ParamRange], start: &[f64], base_scale: f64) -> Problem {
        let mut searched = Vec::new();
        let mut first = Vec::new();
        let mut scale = None;
        let mut order = Vec::new();
        for (p, s) in params.iter().zip(start) {
            if p.path == "wear.scale" {
                scale = Some(p.clone());
                order.push(Slot::Scale);
            } else {
                order.push(Slot::Searched(searched.len()));
                searched.push(p.clone());
                first.push(*s);
            }
        }
        Problem {
            searched,
            scale,
            order,
            base_scale,
            start: first,
        }
    }

    /// The lattice bounds of parameter j.
    fn bounds(&self, j: usize) -> (i64, i64) {
        let p = &self.searched[j];
        let lo = (p.min.ln() / LATTICE).ceil() as i64;
        let hi = (p.max.ln() / LATTICE).floor() as i64;
        (lo, hi.max(lo))
    }

    /// The trial nearest `u` (ln θ): snapped to the lattice and clamped into the ranges.
    pub fn key(&self, u: &[f64]) -> Key {
        u.iter()
            .enumerate()
            .map(|(j, x)| {
                let (lo, hi) = self.bounds(j);
                ((x / LATTICE).round() as i64).clamp(lo, hi)
            })
            .collect()
    }

    /// The parameter values of a trial.
    pub fn values(key: &[i64]) -> Vec<f64> {
        key.iter().map(|k| (*k as f64 * LATTICE).exp()).collect()
    }

    /// The initial simplex in u: the start clamped into the ranges, and per parameter that
    /// point moved by a quarter of its range in ln θ towards the range's middle.
    fn simplex(&self) -> Vec<Vec<f64>> {
        let k = self.searched.len();
        let x0: Vec<f64> = (0..k)
            .map(|j| {
                let p = &self.searched[j];
                self.start[j].clamp(p.min, p.max).ln()
            })
            .collect();
        let mut out = vec![x0.clone()];
        for j in 0..k {
            let p = &self.searched[j];
            let (lmin, lmax) = (p.min.ln(), p.max.ln());
            let d = 0.25 * (lmax - lmin);
            let mut x = x0.clone();
            x[j] += if x0[j] + d <= lmax && x0[j] < 0.5 * (lmin + lmax) + 1e-12 {
                d
            } else {
                -d
            };
            out.push(x);
        }
        out
    }
}

/// What one finished trial gives the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialFit {
    /// S*(θ): the best sum of squares over `wear.scale` (∞ when no scale is admissible).
    pub ssq: f64,
    /// The best `wear.scale` for this trial (the base's when it is not fitted).
    pub scale: f64,
    /// Residuals compared at that scale.
    pub n: usize,
}

/// Fit one trial's history: the best `wear.scale` in its range, or S at the base's scale.
pub fn trial_fit(problem: &Problem, h: &ScaledHistory, obs: &Observations) -> TrialFit {
    let best = match &problem.scale {
        Some(p) => best_scale(h, obs, p.min, p.max),
        None => ssq_at(h, obs, h.scale).map(|(s, _)| (h.scale, s)),
    };
    match best {
        Some((c, s)) => TrialFit {
            ssq: s,
            scale: c,
            n: ssq_at(h, obs, c).map_or(0, |(_, n)| n),
        },
        None => TrialFit {
            ssq: f64::INFINITY,
            scale: h.scale,
            n: 0,
        },
    }
}

/// What the search needs next.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// Run these trials (they may run in parallel), then ask again.
    Run(Vec<Key>),
    /// The search is over: its best trial, and whether it converged before [`MAX_RUNS`].
    Done {
        /// The best trial.
        best: Key,
        /// False when the cap ended it.
        converged: bool,
    },
}

/// Penalty per unit of ln θ² outside the ranges (the simplex is held inside them).
const OUTSIDE: f64 = 1e6;

struct Objective<'a> {
    problem: &'a Problem,
    done: &'a BTreeMap<Key, TrialFit>,
    missing: &'a RefCell<Option<Key>>,
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
        let key = self.problem.key(u);
        let Some(t) = self.done.get(&key) else {
            *self.missing.borrow_mut() = Some(key);
            return Err(ArgminError::msg("trial not run yet"));
        };
        let outside: f64 = u
            .iter()
            .enumerate()
            .map(|(j, x)| {
                let p = &self.problem.searched[j];
                let e = (p.min.ln() - x).max(0.0) + (x - p.max.ln()).max(0.0);
                e * e
            })
            .sum();
        // An inadmissible trial (no scale predicts every record) is worse than any other.
        let s = if t.ssq.is_finite() { t.ssq } else { 1e12 };
        Ok(s + OUTSIDE * outside)
    }
}

/// The next step of the search given the finished trials (see the module docs).
pub fn next(problem: &Problem, done: &BTreeMap<Key, TrialFit>) -> Next {
    let simplex = problem.simplex();
    let mut first: Vec<Key> = Vec::new();
    for x in &simplex {
        let k = problem.key(x);
        if !done.contains_key(&k) && !first.contains(&k) {
            first.push(k);
        }
    }
    let best_done = || {
        done.iter()
            .min_by(|a, b| a.1.ssq.total_cmp(&b.1.ssq).then(a.0.cmp(b.0)))
            .map(|(k, _)| k.clone())
            .unwrap_or_else(|| problem.key(&simplex[0]))
    };
    if !first.is_empty() {
        if done.len() + first.len() > MAX_RUNS {
            return Next::Done {
                best: best_done(),
                converged: false,
            };
        }
        return Next::Run(first);
    }
    let missing = RefCell::new(None);
    let objective = Objective {
        problem,
        done,
        missing: &missing,
    };
    let Ok(solver) = NelderMead::new(simplex.clone()).with_sd_tolerance(1e-9) else {
        return Next::Done {
            best: best_done(),
            converged: false,
        };
    };
    match Executor::new(objective, solver)
        .configure(|s| s.max_iters(1000))
        .run()
    {
        Ok(r) => {
            let converged = r
                .state()
                .get_termination_reason()
                .is_some_and(|t| matches!(t, TerminationReason::SolverConverged));
            let best = r
                .state()
                .get_best_param()
                .map(|u| problem.key(u))
                .unwrap_or_else(best_done);
            Next::Done { best, converged }
        }
        Err(_) => match missing.into_inner() {
            Some(k) if done.len() < MAX_RUNS => Next::Run(vec![k]),
            _ => Next::Done {
                best: best_done(),
                converged: false,
            },
        },
    }
}

/// A finished trial as the report needs it.
pub struct Trial<'a> {
    /// Its key.
    pub key: Key,
    /// Its history (run at the base's scale).
    pub history: ScaledHistory<'a>,
    /// Its fit.
    pub fit: TrialFit,
}

/// A full quadratic in u fitted by least squares: c0 + gᵀd + Σ_{a≤b} q_ab d_a d_b, d = u − centre.
struct Quadratic {
    centre: Vec<f64>,
    coef: DVector<f64>,
    k: usize,
}

impl Quadratic {
    fn row(centre: &[f64], u: &[f64]) -> Vec<f64> {
        let k = centre.len();
        let d: Vec<f64> = (0..k).map(|j| u[j] - centre[j]).collect();
        let mut r = vec![1.0];
        r.extend(d.iter().copied());
        for a in 0..k {
            for b in a..k {
                r.push(d[a] * d[b]);
            }
        }
        r
    }

    /// The fit through `points` (u, y); `None` with fewer points than coefficients + 1.
    fn fit(points: &[(Vec<f64>, f64)], k: usize) -> Option<Quadratic> {
        let q = (k + 1) * (k + 2) / 2;
        if points.len() < q + 1 {
            return None;
        }
        let centre: Vec<f64> = (0..k)
            .map(|j| points.iter().map(|(u, _)| u[j]).sum::<f64>() / points.len() as f64)
            .collect();
        let a = DMatrix::from_fn(points.len(), q, |i, c| Self::row(&centre, &points[i].0)[c]);
        let y = DVector::from_iterator(points.len(), points.iter().map(|(_, s)| *s));
        let coef = a.svd(true, true).solve(&y, 1e-12).ok()?;
        Some(Quadratic { centre, coef, k })
    }

    fn at(&self, u: &[f64]) -> f64 {
        Self::row(&self.centre, u)
            .iter()
            .zip(self.coef.iter())
            .map(|(a, b)| a * b)
            .sum()
    }

    /// The minimum u* and the diagonal of H⁻¹ (H the Hessian); `None` unless H is positive
    /// definite.
    fn minimum(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let k = self.k;
        let g = DVector::from_iterator(k, (0..k).map(|j| self.coef[1 + j]));
        let mut h = DMatrix::zeros(k, k);
        let mut c = 1 + k;
        for i in 0..k {
            for j in i..k {
                if i == j {
                    h[(i, i)] = 2.0 * self.coef[c];
                } else {
                    h[(i, j)] = self.coef[c];
                    h[(j, i)] = self.coef[c];
                }
                c += 1;
            }
        }
        let hinv = h.cholesky()?.inverse();
        let ustar = -(&hinv * g);
        Some((
            (0..k).map(|j| ustar[j] + self.centre[j]).collect(),
            (0..k).map(|j| hinv[(j, j)]).collect(),
        ))
    }
}

/// A trend of y over the trials: a quadratic in u where there are enough trials, else their
/// mean; and the scatter of the trials about it (RMS, corrected for the coefficients fitted).
/// The two-sided 95 % point of a normal distribution: the trials' scatter about a trend is a
/// standard deviation, the interval a 95 % one.
const Z95: f64 = 1.959_963_984_540_054;

/// A function of u (ln θ).
type OfU = Box<dyn Fn(&[f64]) -> f64>;

fn trend(points: &[(Vec<f64>, f64)], k: usize) -> (OfU, f64) {
    let q = (k + 1) * (k + 2) / 2;
    let (f, used): (OfU, usize) = match Quadratic::fit(points, k) {
        Some(quad) if points.len() >= q + 2 => (Box::new(move |u: &[f64]| quad.at(u)), q),
        _ => {
            let mean = points.iter().map(|p| p.1).sum::<f64>() / points.len().max(1) as f64;
            (Box::new(move |_: &[f64]| mean), 1)
        }
    };
    let ss: f64 = points.iter().map(|(u, y)| (y - f(u)).powi(2)).sum();
    let dof = points.len().saturating_sub(used).max(1) as f64;
    (f, (ss / dof).sqrt())
}

/// The report of a finished search: every parameter in the request's order with its interval,
/// the residuals and re-profiling distance of the best trial (the calibrated model is a
/// campaign that ran). `converged` from [`next`].
///
/// Intervals (see the module docs): a quadratic response surface S̃(u) through every trial
/// gives the searched parameters' region S̃ ≤ S̃_min + Δ; `wear.scale` and the re-profiling
/// distance follow their trend over the trials (ln c*, ln D, each a quadratic in u) across that
/// region, widened in quadrature by the best trial's own conditional interval, 1.96 × the
/// trials' scatter about the trend (the numerics' noise as this search met it, a standard
/// deviation) and the ±4 % measured on the curved line.
pub fn report(
    problem: &Problem,
    trials: &[Trial],
    best: &[i64],
    converged: bool,
    obs: &Observations,
    sigma: &BTreeMap<Metric, f64>,
) -> Option<CalibrationReport> {
    let b = trials.iter().find(|t| t.key == best)?;
    if !b.fit.ssq.is_finite() {
        return None;
    }
    let k = problem.searched.len();
    let p_total = k + usize::from(problem.scale.is_some());
    // In key order, so that the fits do not depend on the order the trials finished in.
    let mut ok: Vec<&Trial> = trials.iter().filter(|t| t.fit.ssq.is_finite()).collect();
    ok.sort_by(|a, b| a.key.cmp(&b.key));
    let u_of = |t: &Trial| -> Vec<f64> { Problem::values(&t.key).iter().map(|v| v.ln()).collect() };
    let pts: Vec<(Vec<f64>, f64)> = ok.iter().map(|t| (u_of(t), t.fit.ssq)).collect();
    let surface = Quadratic::fit(&pts, k).and_then(|q| q.minimum().map(|m| (q, m)));
    let s_ref = match &surface {
        Some((q, (ustar, _))) => q.at(ustar).max(0.0).min(b.fit.ssq),
        None => b.fit.ssq,
    };
    let delta = threshold(s_ref, b.fit.n, p_total) - s_ref;
    let spread = (1.0 + NUMERICS_SPREAD).ln();

    // The searched parameters' region.
    let best_u = u_of(b);
    let ranges: Vec<(f64, f64)> = problem
        .searched
        .iter()
        .map(|p| (p.min.ln(), p.max.ln()))
        .collect();
    let boxed: Vec<(f64, f64)> = (0..k)
        .map(|j| match &surface {
            Some((_, (ustar, hdiag))) => {
                let d = (2.0 * delta * hdiag[j]).sqrt();
                (
                    (ustar[j] - d).min(best_u[j]).max(ranges[j].0),
                    (ustar[j] + d).max(best_u[j]).min(ranges[j].1),
                )
            }
            None => ranges[j],
        })
        .collect();
    let best_vals = Problem::values(best);
    let searched: Vec<FittedParam> = (0..k)
        .map(|j| {
            let p = &problem.searched[j];
            let v = best_vals[j];
            FittedParam {
                path: p.path.clone(),
                value: v,
                interval: widen(v, [boxed[j].0.exp(), boxed[j].1.exp()]),
                range: [p.min, p.max],
            }
        })
        .collect();
    // Points of the region: a grid over its box, those inside S̃ ≤ S̃_min + Δ.
    let per: usize = match k {
        1 => 201,
        2 => 41,
        _ => 15,
    };
    let mut region: Vec<Vec<f64>> = vec![best_u.clone()];
    let total = per.pow(k as u32);
    for n in 0..total {
        let mut m = n;
        let u: Vec<f64> = (0..k)
            .map(|j| {
                let i = m % per;
                m /= per;
                boxed[j].0 + (boxed[j].1 - boxed[j].0) * i as f64 / (per - 1) as f64
            })
            .collect();
        let inside = match &surface {
            Some((q, _)) => q.at(&u) <= s_ref + delta,
            None => true,
        };
        if inside {
            region.push(u);
        }
    }
    let span = |f: &dyn Fn(&[f64]) -> f64, own: f64| {
        region
            .iter()
            .map(|u| f(u))
            .fold((own, own), |(lo, hi), y| (lo.min(y), hi.max(y)))
    };

    // wear.scale: the best trial's own conditional interval, the trend's span and its scatter.
    let c_best = b.fit.scale;
    let cond = match &problem.scale {
        Some(p) => {
            let r = scale_region(&b.history, obs, c_best, b.fit.ssq + delta, p.min, p.max);
            ((c_best / r[0]).ln(), (r[1] / c_best).ln())
        }
        None => (0.0, 0.0),
    };
    let c_pts: Vec<(Vec<f64>, f64)> = ok.iter().map(|t| (u_of(t), t.fit.scale.ln())).collect();
    let (c_trend, c_scatter) = trend(&c_pts, k);
    let c_scatter = Z95 * c_scatter;
    let (c_lo, c_hi) = span(&*c_trend, c_best.ln());
    let c_interval = [
        (c_lo - cond.0.hypot(c_scatter).hypot(spread)).exp(),
        (c_hi + cond.1.hypot(c_scatter).hypot(spread)).exp(),
    ];
    let scale_param = problem.scale.as_ref().map(|p| FittedParam {
        path: p.path.clone(),
        value: c_best,
        interval: c_interval,
        range: [p.min, p.max],
    });

    // The re-profiling distance: likewise, over the trials that reached a limit.
    let reprofile = b.history.limit.map(|l| {
        let d = l.distance_m * b.history.scale / c_best;
        let d_pts: Vec<(Vec<f64>, f64)> = ok
            .iter()
            .filter_map(|t| {
                t.history
                    .limit
                    .map(|lt| (u_of(t), (lt.distance_m * t.history.scale / t.fit.scale).ln()))
            })
            .collect();
        let (d_trend, d_scatter) = trend(&d_pts, k);
        let d_scatter = Z95 * d_scatter;
        let (d_lo, d_hi) = span(&*d_trend, d.ln());
        Reprofile {
            distance_m: d,
            interval_m: [
                (d_lo - cond.1.hypot(d_scatter).hypot(spread)).exp(),
                (d_hi + cond.0.hypot(d_scatter).hypot(spread)).exp(),
            ],
            limit: limit_name(l),
        }
    });
    let parameters = problem
        .order
        .iter()
        .filter_map(|s| match s {
            Slot::Scale => scale_param.clone(),
            Slot::Searched(j) => searched.get(*j).cloned(),
        })
        .collect();
    let sigma_mm = Metric::ALL
        .into_iter()
        .map(|m| (m, sigma.get(&m).copied().unwrap_or_else(|| m.default_sigma_mm())))
        .collect();
    Some(CalibrationReport {
        parameters,
        residuals: residuals_at(&b.history, obs, c_best),
        reprofile,
        runs: trials.len() as u32,
        weighted_ssq: b.fit.ssq,
        n: b.fit.n,
        sigma_mm,
        interval_method: INTERVAL_METHOD_SEARCH,
        converged: Some(converged),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(start: f64) -> Problem {
        Problem::new(
            &[
                ParamRange {
                    path: "wear.scale".into(),
                    min: 0.05,
                    max: 20.0,
                },
                ParamRange {
                    path: "wear.flange_scale".into(),
                    min: 0.1,
                    max: 10.0,
                },
            ],
            &[1.0, start],
            1.0,
        )
    }

    /// Drive the search on an analytic S*(θ) = 40 + 30 (ln θ − ln θ₀)², returning the trials
    /// in the order asked and the end.
    fn drive(p: &Problem, theta0: f64) -> (Vec<Key>, Key, bool) {
        let mut done = BTreeMap::new();
        let mut asked = Vec::new();
        loop {
            match next(p, &done) {
                Next::Run(keys) => {
                    for k in keys {
                        let u = Problem::values(&k)[0].ln();
                        let s = 40.0 + 30.0 * (u - theta0.ln()).powi(2);
                        asked.push(k.clone());
                        done.insert(
                            k,
                            TrialFit {
                                ssq: s,
                                scale: 1.0,
                                n: 10,
                            },
                        );
                    }
                }
                Next::Done { best, converged } => return (asked, best, converged),
            }
        }
    }

    /// A convex objective: the search ends converged within a lattice step of the minimum,
    /// well inside the cap, and never asks for a trial twice.
    #[test]
    fn the_search_finds_a_convex_minimum_within_a_lattice_step() {
        for (start, theta0) in [(1.0, 0.5), (1.0, 3.0), (0.2, 0.15), (5.0, 9.0)] {
            let p = problem(start);
            let (asked, best, converged) = drive(&p, theta0);
            assert!(converged, "start {start}, θ₀ {theta0}: {asked:?}");
            assert!(asked.len() <= MAX_RUNS, "{} trials", asked.len());
            let mut unique = asked.clone();
            unique.sort();
            unique.dedup();
            assert_eq!(unique.len(), asked.len(), "a trial asked twice");
            let v = Problem::values(&best)[0];
            assert!(
                (v / theta0).ln().abs() <= LATTICE * 0.5 + 1e-12,
                "start {start}: best {v} vs {theta0} after {} trials",
                asked.len()
            );
        }
    }

    /// The first batch is the simplex (two trials, run in parallel); every later step asks for
    /// one trial; replaying from the same finished trials asks for the same next one.
    #[test]
    fn the_search_is_a_function_of_its_finished_trials() {
        let p = problem(1.0);
        let first = next(&p, &BTreeMap::new());
        let Next::Run(keys) = first else {
            panic!("{first:?}")
        };
        assert_eq!(keys.len(), 2, "the simplex of one searched parameter");
        assert_eq!(Problem::values(&keys[0])[0], 1.0, "the start");
        let (asked, _, _) = drive(&p, 0.5);
        for n in 2..asked.len() {
            let done: BTreeMap<Key, TrialFit> = asked[..n]
                .iter()
                .rev()
                .map(|k| {
                    let u = Problem::values(k)[0].ln();
                    (
                        k.clone(),
                        TrialFit {
                            ssq: 40.0 + 30.0 * (u - 0.5f64.ln()).powi(2),
                            scale: 1.0,
                            n: 10,
                        },
                    )
                })
                .collect();
            assert_eq!(
                next(&p, &done),
                Next::Run(vec![asked[n].clone()]),
                "after {n} trials"
            );
        }
    }

    /// An objective the trials cannot settle (flat: every trial equal) still ends, at the cap
    /// at the latest.
    #[test]
    fn a_flat_objective_ends_within_the_cap() {
        let p = problem(1.0);
        let mut done = BTreeMap::new();
        let mut runs = 0;
        let end = loop {
            match next(&p, &done) {
                Next::Run(keys) => {
                    for k in keys {
                        runs += 1;
                        done.insert(
                            k,
                            TrialFit {
                                ssq: 10.0,
                                scale: 1.0,
                                n: 10,
                            },
                        );
                    }
                }
                d @ Next::Done { .. } => break d,
            }
            assert!(runs <= MAX_RUNS, "over the cap");
        };
        assert!(matches!(end, Next::Done { .. }));
    }
}
