//! A calibration of `wear.scale` as the CLI and the service run it: the request (parameters
//! and weights) checked by field, the one campaign's spec, and the report read from that
//! campaign's history ([`super::fit`]). Both `railwear calibrate` and `POST /calibrations`
//! produce the same report from the same history; no I/O, no async.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::fit::{Reprofile, ScaledHistory, campaign_distance_m, fit_scale};
use super::{Comparison, MeasurementSet, Metric, compare};
use crate::FieldError;
use crate::campaign::{CampaignSpec, History};
use crate::profile::Profile;

/// How the interval is made (reported with it).
pub const INTERVAL_METHOD: &str =
    "profile likelihood (chi-square 1 dof, 95 %), widened in quadrature by the numerics' ±4 %";

/// How the intervals of a search over campaigns are made ([`super::search`]).
pub const INTERVAL_METHOD_SEARCH: &str = "profile likelihood (chi-square 1 dof, 95 %) on a quadratic response surface over the trials (wear.scale: over each trial's own history), widened in quadrature by the numerics' ±4 %";

/// The widest search range of `wear.scale` (the spec's own range of the field).
pub const SCALE_RANGE: (f64, f64) = (1e-3, 1e3);

/// A parameter and its search range (`parameters[i]` of a request, `--param PATH=MIN..MAX`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamRange {
    /// Spec path (`wear.scale`).
    pub path: String,
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
}

/// Most parameters in one calibration: `wear.scale` and three searched over campaigns.
pub const MAX_PARAMETERS: usize = 4;

/// Check the parameters (errors name `parameters[i].FIELD`): one to [`MAX_PARAMETERS`], each a
/// spec path named once (not `distance_m`, which the calibration sets), with 0 < min < max (the
/// search is in log θ); `wear.scale` within [`SCALE_RANGE`].
pub fn check_parameters(params: &[ParamRange]) -> Result<Vec<ParamRange>, FieldError> {
    if params.is_empty() {
        return Err(FieldError::new(
            "parameters",
            "give the parameters to fit: [{\"path\": \"wear.scale\", \"min\": 0.05, \"max\": 20}]",
        ));
    }
    if params.len() > MAX_PARAMETERS {
        return Err(FieldError::new(
            format!("parameters[{MAX_PARAMETERS}]"),
            format!(
                "at most {MAX_PARAMETERS} parameters (each beyond wear.scale is searched over campaigns, at most {} in all)",
                super::search::MAX_RUNS
            ),
        ));
    }
    for (i, p) in params.iter().enumerate() {
        let f = |field: &str| format!("parameters[{i}].{field}");
        crate::sweep::path::SpecPath::parse(&p.path).map_err(|e| FieldError::new(f("path"), e))?;
        if p.path == "distance_m" {
            return Err(FieldError::new(
                f("path"),
                "distance_m is set by the calibration (its campaigns run far enough for every record)",
            ));
        }
        if params[..i].iter().any(|q| q.path == p.path) {
            return Err(FieldError::new(f("path"), format!("'{}' is named twice", p.path)));
        }
        let (lo, hi) = if p.path == "wear.scale" {
            SCALE_RANGE
        } else {
            (f64::MIN_POSITIVE, f64::MAX)
        };
        for (field, v) in [("min", p.min), ("max", p.max)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FieldError::new(
                    f(field),
                    format!("must be a positive number (the search is in log of the value), got {v}"),
                ));
            }
            crate::error::check_range(&f(field), v, lo, hi, "")?;
        }
        if p.max <= p.min {
            return Err(FieldError::new(
                f("max"),
                format!("must be above min ({}), got {}", p.min, p.max),
            ));
        }
    }
    Ok(params.to_vec())
}

/// `base` with each of `paths` set to `values` (any numeric spec path, as in sweeps).
pub fn with_values(base: &CampaignSpec, paths: &[&str], values: &[f64]) -> Result<CampaignSpec, String> {
    let mut v = serde_json::to_value(base).map_err(|e| e.to_string())?;
    for (p, x) in paths.iter().zip(values) {
        let path = crate::sweep::path::SpecPath::parse(p)?;
        path.set(&mut v, serde_json::json!(x))?;
    }
    serde_json::from_value(v).map_err(|e| e.to_string())
}

/// Check the parameters against the base spec: each a numeric field of it, and the spec valid
/// at both ends of each range (errors name `parameters[i].path`, `.min` or `.max`). Returns the
/// base's value of each.
pub fn check_against(base: &CampaignSpec, params: &[ParamRange]) -> Result<Vec<f64>, FieldError> {
    let v = serde_json::to_value(base).map_err(|e| FieldError::new("base", e.to_string()))?;
    let mut start = Vec::new();
    for (i, p) in params.iter().enumerate() {
        let path = crate::sweep::path::SpecPath::parse(&p.path)
            .map_err(|e| FieldError::new(format!("parameters[{i}].path"), e))?;
        let Some(x) = path.get(&v).and_then(serde_json::Value::as_f64) else {
            return Err(FieldError::new(
                format!("parameters[{i}].path"),
                format!("'{}' is not a numeric field of the spec", p.path),
            ));
        };
        start.push(x);
        for (field, val) in [("min", p.min), ("max", p.max)] {
            let spec = with_values(base, &[&p.path], &[val])
                .map_err(|e| FieldError::new(format!("parameters[{i}].{field}"), e))?;
            spec.validate().map_err(|e| {
                FieldError::new(
                    format!("parameters[{i}].{field}"),
                    format!("the spec with {} = {val} is not valid: {e}", p.path),
                )
            })?;
        }
    }
    Ok(start)
}

/// The campaign of one trial of a search: `base` with the trial's values of the searched
/// parameters, run far enough to predict every record at every `wear.scale` up to its range's
/// top (the base's scale when it is not fitted).
pub fn trial_spec(
    base: &CampaignSpec,
    problem: &super::search::Problem,
    key: &[i64],
    set: &MeasurementSet,
) -> Result<CampaignSpec, String> {
    let paths: Vec<&str> = problem.searched.iter().map(|p| p.path.as_str()).collect();
    let spec = with_values(base, &paths, &super::search::Problem::values(key))?;
    let top = problem.scale.as_ref().map_or(spec.wear.scale, |p| p.max);
    Ok(campaign_spec(&spec, set, top))
}

/// The base spec with every fitted value: the calibrated model, ready to run.
pub fn calibrated_spec_of(base: &CampaignSpec, report: &CalibrationReport) -> Result<CampaignSpec, String> {
    let paths: Vec<&str> = report.parameters.iter().map(|p| p.path.as_str()).collect();
    let values: Vec<f64> = report.parameters.iter().map(|p| p.value).collect();
    with_values(base, &paths, &values)
}

/// Check the uncertainties (errors name `sigma_mm.METRIC`): each positive and finite, at most
/// 10 mm.
pub fn check_sigma(sigma: &BTreeMap<Metric, f64>) -> Result<(), FieldError> {
    for (m, v) in sigma {
        crate::error::check_range(&format!("sigma_mm.{}", m.as_str()), *v, 1e-6, 10.0, "mm")?;
        if *v <= 0.0 {
            return Err(FieldError::new(
                format!("sigma_mm.{}", m.as_str()),
                "must be positive",
            ));
        }
    }
    Ok(())
}

/// The one campaign of a calibration: `base` run far enough to predict every record at every
/// scale up to `max` (it ends at its first limit as any campaign).
pub fn campaign_spec(base: &CampaignSpec, set: &MeasurementSet, max: f64) -> CampaignSpec {
    let mut spec = base.clone();
    let d_max = set.max_distance_m().max(1.0);
    spec.distance_m = campaign_distance_m(d_max, base.wear.scale, max).min(1e10);
    spec
}

/// The base spec with the fitted scale: the calibrated model, ready to run.
pub fn calibrated_spec(base: &CampaignSpec, scale: f64) -> CampaignSpec {
    let mut s = base.clone();
    s.wear.scale = scale;
    s
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedParam {
    /// Spec path.
    pub path: String,
    /// Fitted value.
    pub value: f64,
    /// 95 % interval with the numerics' spread, [lo, hi].
    pub interval: [f64; 2],
    /// The search range.
    pub range: [f64; 2],
}

/// What a calibration found (`calibration.json`, `GET /calibrations/{id}`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationReport {
    /// Each parameter's fitted value and interval.
    pub parameters: Vec<FittedParam>,
    /// RMS of prediction − measurement per metric at the fitted values, mm.
    pub residuals: BTreeMap<Metric, f64>,
    /// The calibrated model's re-profiling distance (absent when the campaign crossed no limit).
    pub reprofile: Option<Reprofile>,
    /// Campaigns run.
    pub runs: u32,
    /// Weighted sum of squares at the fit (dimensionless).
    pub weighted_ssq: f64,
    /// Residuals compared.
    pub n: usize,
    /// The uncertainty each metric was weighted with, mm.
    pub sigma_mm: BTreeMap<Metric, f64>,
    /// How the interval was made.
    pub interval_method: &'static str,
    /// Whether the search converged before its cap on campaigns (a search over campaigns only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub converged: Option<bool>,
}

/// The report of a calibration whose one campaign (`campaign_spec`, at the base's scale) left
/// `history`; and every record beside the calibrated prediction. `alpha` is the campaign's
/// length scale, `new_wheel` its new wheel profile (full scale).
pub fn report(
    base: &CampaignSpec,
    set: &MeasurementSet,
    param: &ParamRange,
    sigma: &BTreeMap<Metric, f64>,
    history: &History,
    alpha: f64,
    new_wheel: Option<&Profile>,
) -> Result<(CalibrationReport, Comparison), super::fit::FitError> {
    let s0 = base.wear.scale;
    let h = ScaledHistory {
        history,
        scale: s0,
        limit: history.limit.as_ref(),
        new_wheel,
        alpha,
    };
    let fit = fit_scale(&h, set, sigma, param.min, param.max)?;
    // The prediction at the fitted scale: the run's distances × s0/c.
    let mut at_fit = history.clone();
    for s in &mut at_fit.steps {
        s.distance_m *= s0 / fit.value;
    }
    if let Some(l) = &mut at_fit.limit {
        l.distance_m *= s0 / fit.value;
    }
    let comparison = compare(&at_fit, set, new_wheel, alpha);
    let sigma_mm = Metric::ALL
        .into_iter()
        .map(|m| (m, sigma.get(&m).copied().unwrap_or_else(|| m.default_sigma_mm())))
        .collect();
    Ok((
        CalibrationReport {
            parameters: vec![FittedParam {
                path: param.path.clone(),
                value: fit.value,
                interval: fit.interval,
                range: [param.min, param.max],
            }],
            residuals: fit.residuals,
            reprofile: fit.reprofile,
            runs: 1,
            weighted_ssq: fit.weighted_ssq,
            n: fit.n,
            sigma_mm,
            interval_method: INTERVAL_METHOD,
            converged: None,
        },
        comparison,
    ))
}
