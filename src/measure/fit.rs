//! Fitting `wear.scale` to a measurement set on one campaign's history.
//!
//! Every shipped wear law is linear in its coefficient and the step control acts on the wear
//! (`wear.scale`, [`crate::campaign::spec::WearSpec::scale`]), so a campaign run at scale s0
//! predicts the campaign at any scale c: what the run at s0 shows at distance D, the run at c
//! shows at D·s0/c. One history therefore gives the prediction at every c, and the fit is a
//! 1-D search of
//!
//! S(c) = Σ_records Σ_metrics ((pred_c − measured)/σ_metric)²,  pred_c(d) = H(d·c/s0),
//!
//! on a logarithmic grid over [min, max] (2000 points) refined by golden-section search. A c at which some
//! record lies beyond the history's end is not admissible: where the history ended at a limit,
//! that model would have had the wheel re-profiled before it was measured (a campaign that
//! ended on its distance covers every record at every c up to max by construction, see
//! [`campaign_distance_m`]).
//!
//! **Interval** (profile likelihood): the c with S(c) − S_min ≤ 3.84·max(1, S_min/(n − 1))
//! (χ²₁ at 95 %, the residual variance scaled by the fit's own when the model misfits more
//! than σ says), then widened in log c, in quadrature, by the ±4 % run-to-run spread of the
//! numerics measured on the curved line (docs/campaigns.md). The re-profiling
//! distance is the limit crossing's D_lim·s0/c, and its interval follows from c's.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{MeasurementSet, Metric, measured, predicted};
use crate::campaign::{History, LimitCrossing};
use crate::profile::Profile;

/// Relative run-to-run spread of the numerics, ±4 % (measured on the curved line, docs/campaigns.md).
pub const NUMERICS_SPREAD: f64 = 0.04;
/// χ² of one degree of freedom at 95 %.
const CHI2_1_95: f64 = 3.841_458_820_694_124;
/// Points of the logarithmic grid the search starts from: 0.3 % apart over 0.05..20. S(c) is
/// not smooth at that scale (the metrics of successive worn profiles jitter by a few µm, and
/// the history is linear between steps), so the golden-section refinement finds the minimum of
/// the grid cell, not always the global one: a fit is good to about 1 %, inside the numerics'
/// ±4 % that the interval carries.
const GRID: usize = 2000;

/// What the fit needs of a campaign run at `scale`.
#[derive(Debug, Clone, Copy)]
pub struct ScaledHistory<'a> {
    /// The history (at the history's own units: full scale on track).
    pub history: &'a History,
    /// The `wear.scale` it was run at.
    pub scale: f64,
    /// The limit that ended it, if one did.
    pub limit: Option<&'a LimitCrossing>,
    /// Its new wheel profile, full scale (for the hollowing of measured profiles).
    pub new_wheel: Option<&'a Profile>,
    /// Its length scale α: the history is at 1/α (a rig), the records at full scale.
    pub alpha: f64,
}

/// The fitted scale and what follows from it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScaleFit {
    /// Best `wear.scale`.
    pub value: f64,
    /// Its 95 % interval with the numerics' spread, [lo, hi].
    pub interval: [f64; 2],
    /// The weighted sum of squares at the best scale (dimensionless).
    pub weighted_ssq: f64,
    /// Residuals compared at the best scale.
    pub n: usize,
    /// RMS of prediction − measurement per metric at the best scale, mm.
    pub residuals: BTreeMap<Metric, f64>,
    /// The calibrated model's re-profiling distance, m, its interval and the limit (absent when
    /// the campaign reached no limit).
    pub reprofile: Option<Reprofile>,
}

/// When the calibrated model re-profiles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reprofile {
    /// Distance at which the first limit is crossed, m.
    pub distance_m: f64,
    /// Its interval, m (from the scale's).
    pub interval_m: [f64; 2],
    /// The limit (`qr_min_mm`, …).
    pub limit: String,
}

/// Why a fit cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// No record has a metric the history predicts.
    #[error("no record can be compared with the campaign: {0}")]
    NothingToCompare(String),
}

/// The distance a campaign at `wear.scale` `s0` must run to predict a record at `d_max` m at
/// every scale up to `max`: the wear it must reach is that of d_max at scale max.
pub fn campaign_distance_m(d_max: f64, s0: f64, max: f64) -> f64 {
    d_max * max / s0
}

/// What each record measured, read once for a whole search (a measured profile's hollowing is
/// measured here, not at every trial scale): per record its distance, side and
/// (metric, value, σ) triples.
#[derive(Debug, Clone)]
pub struct Observations(Vec<Observed>);

/// One record's distance, side and (metric, value, σ) triples.
type Observed = (f64, super::Side, Vec<(Metric, f64, f64)>);

impl Observations {
    /// The values of `set` with their σ (`sigma` overrides [`Metric::default_sigma_mm`]);
    /// hollowing of measured profiles against `new_wheel`.
    pub fn new(set: &MeasurementSet, sigma: &BTreeMap<Metric, f64>, new_wheel: Option<&Profile>) -> Self {
        Observations(
            set.records
                .iter()
                .map(|r| {
                    let vals = Metric::ALL
                        .into_iter()
                        .filter_map(|m| {
                            let sg = sigma.get(&m).copied().unwrap_or_else(|| m.default_sigma_mm());
                            measured(r, m, new_wheel).map(|v| (m, v, sg))
                        })
                        .collect();
                    (r.distance_m, r.side, vals)
                })
                .collect(),
        )
    }
}

/// The weighted sum of squares, the count and the per-metric residuals of `h` read at scale
/// `c`; `None` when a record lies beyond the history's end.
fn ssq(h: &ScaledHistory, meas: &Observations, c: f64) -> Option<(f64, usize, BTreeMap<Metric, Vec<f64>>)> {
    let end = h.history.steps.last().map_or(0.0, |s| s.distance_m);
    let mut s = 0.0;
    let mut n = 0;
    let mut by_metric: BTreeMap<Metric, Vec<f64>> = BTreeMap::new();
    for (distance_m, side, vals) in &meas.0 {
        let d = distance_m * c / h.scale;
        if d > end * (1.0 + 1e-12) {
            return None;
        }
        for &(m, v, sg) in vals {
            let Some(pred) = predicted(h.history, *side, m, d) else {
                continue;
            };
            let e = pred * h.alpha - v;
            s += (e / sg) * (e / sg);
            n += 1;
            by_metric.entry(m).or_default().push(e);
        }
    }
    Some((s, n, by_metric))
}

/// The weighted sum of squares of `h` read at `wear.scale` `c` and the residuals counted;
/// `None` when c is not admissible (a record beyond the history) or nothing compares.
pub fn ssq_at(h: &ScaledHistory, meas: &Observations, c: f64) -> Option<(f64, usize)> {
    ssq(h, meas, c).filter(|(_, n, _)| *n > 0).map(|(s, n, _)| (s, n))
}

/// RMS of prediction − measurement per metric of `h` at scale `c`, mm.
pub fn residuals_at(h: &ScaledHistory, meas: &Observations, c: f64) -> BTreeMap<Metric, f64> {
    ssq(h, meas, c)
        .map(|(_, _, by_metric)| {
            by_metric
                .into_iter()
                .map(|(m, e)| (m, (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()))
                .collect()
        })
        .unwrap_or_default()
}

/// The best `wear.scale` in [min, max] for `h` and its sum of squares: a logarithmic grid of
/// [`GRID`] points refined by golden-section search on the best cell. `None` when no scale is
/// admissible.
pub fn best_scale(h: &ScaledHistory, meas: &Observations, min: f64, max: f64) -> Option<(f64, f64)> {
    let (lmin, lmax) = (min.ln(), max.ln());
    let at = |i: usize| (lmin + (lmax - lmin) * i as f64 / (GRID - 1) as f64).exp();
    let f = |c: f64| ssq_at(h, meas, c).map(|(s, _)| s);
    let grid: Vec<(f64, Option<f64>)> = (0..GRID).map(|i| (at(i), f(at(i)))).collect();
    let (ib, _) = grid
        .iter()
        .enumerate()
        .filter_map(|(i, (_, s))| s.map(|s| (i, s)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    // Golden-section search in log c on the grid cell either side of the best point.
    let (mut a, mut b) = (at(ib.saturating_sub(1)).ln(), at((ib + 1).min(GRID - 1)).ln());
    let g = |l: f64| f(l.exp()).unwrap_or(f64::INFINITY);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - phi * (b - a), a + phi * (b - a));
    let (mut f1, mut f2) = (g(x1), g(x2));
    while b - a > 1e-10 {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - phi * (b - a);
            f1 = g(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + phi * (b - a);
            f2 = g(x2);
        }
    }
    let mut best = (0.5 * (a + b)).exp();
    let mut s_min = g(best.ln());
    if grid[ib].1.is_some_and(|s| s < s_min) {
        best = grid[ib].0;
        s_min = grid[ib].1.unwrap_or(s_min);
    }
    Some((best, s_min))
}

/// The scales about `best` in [min, max] whose sum of squares on `h` is at most `threshold`:
/// each edge is the last grid point inside walking out from `best`, refined by bisection.
pub fn scale_region(
    h: &ScaledHistory,
    meas: &Observations,
    best: f64,
    threshold: f64,
    min: f64,
    max: f64,
) -> [f64; 2] {
    let (lmin, lmax) = (min.ln(), max.ln());
    let inside = |c: f64| ssq_at(h, meas, c).is_some_and(|(s, _)| s <= threshold);
    let edge = |dir: f64| -> f64 {
        let step = (lmax - lmin) / (GRID - 1) as f64;
        let (mut lo, mut hi);
        let mut last_in = best.ln();
        loop {
            let next = last_in + dir * step;
            if (dir < 0.0 && next < lmin) || (dir > 0.0 && next > lmax) {
                return (if dir < 0.0 { lmin } else { lmax }).exp();
            }
            if !inside(next.exp()) {
                (lo, hi) = (last_in, next);
                break;
            }
            last_in = next;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if inside(mid.exp()) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo.exp()
    };
    [edge(-1.0), edge(1.0)]
}

/// The profile-likelihood threshold above a minimum `s_min` of `n` residuals with `p` fitted
/// parameters: χ²₁(95 %) × max(1, s_min/(n − p)).
pub fn threshold(s_min: f64, n: usize, p: usize) -> f64 {
    let dof = n.saturating_sub(p).max(1) as f64;
    s_min + CHI2_1_95 * (s_min / dof).max(1.0)
}

/// `value`'s interval [lo, hi] widened in log, in quadrature, by the numerics' spread.
pub fn widen(value: f64, interval: [f64; 2]) -> [f64; 2] {
    let w = |c: f64, dir: f64| {
        let d = (c / value).ln().abs();
        (value.ln() + dir * d.hypot((1.0 + NUMERICS_SPREAD).ln())).exp()
    };
    [w(interval[0], -1.0), w(interval[1], 1.0)]
}

/// The name of a limit as the API spells it (`qr_min_mm`).
pub fn limit_name(l: &LimitCrossing) -> String {
    serde_json::to_value(l.name)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

/// Fit `wear.scale` in [min, max] to `set` on `h` (see the module docs); `sigma` overrides the
/// default uncertainties per metric ([`Metric::default_sigma_mm`]).
pub fn fit_scale(
    h: &ScaledHistory,
    set: &MeasurementSet,
    sigma: &BTreeMap<Metric, f64>,
    min: f64,
    max: f64,
) -> Result<ScaleFit, FitError> {
    let meas = Observations::new(set, sigma, h.new_wheel);
    let Some((best, s_min)) = best_scale(h, &meas, min, max) else {
        return Err(FitError::NothingToCompare(format!(
            "at no wear.scale in {min}..{max} does the campaign predict a measured metric at the records' distances"
        )));
    };
    let (_, n) = ssq_at(h, &meas, best).expect("the best scale is admissible");
    let region = scale_region(h, &meas, best, threshold(s_min, n, 1), min, max);
    let interval = widen(best, region);
    let residuals = residuals_at(h, &meas, best);
    let reprofile = h.limit.map(|l| {
        let d0 = l.distance_m * h.scale;
        Reprofile {
            distance_m: d0 / best,
            interval_m: [d0 / interval[1], d0 / interval[0]],
            limit: limit_name(l),
        }
    });
    Ok(ScaleFit {
        value: best,
        interval,
        weighted_ssq: s_min,
        n,
        residuals,
        reprofile,
    })
}
