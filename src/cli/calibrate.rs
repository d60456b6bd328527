//! `railwear calibrate SPEC.json --measurements shop.csv --param wear.scale=0.05..20 [--param …]
//! --out DIR`: fit the model to a wheel shop's measurements.
//!
//! With `wear.scale` the only parameter one campaign is run, at the spec's own scale s0 and far
//! enough to predict every record at every scale up to the range's top (or until a limit ends
//! it), into `DIR/campaign/` exactly as `railwear run --out` writes a run; the scale is then
//! fitted on its history ([`crate::measure::fit`]). With more parameters the search of
//! [`crate::measure::search`] runs its trials into `DIR/trials/PATH=VALUE,…/` (the simplex's
//! in parallel) and lists them in `DIR/trials.json`. A calibration stopped (Ctrl-C, a crash, a
//! kill) goes on from its campaigns' checkpoints when run again with the same arguments, and
//! ends with the same files. DIR then holds `calibration.json` (the fit, the residuals, the
//! re-profiling distance), `comparison.json` (each record beside the calibrated prediction) and
//! `calibrated-spec.json` (the spec with the fitted values, ready to run).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::run::{execute, json_err, read_spec, resume_from, run_in, write};
use super::{CliError, OutputFormat};
use crate::campaign::{CampaignSpec, Control, EndStatus, History, run};
use crate::measure::calibration::{
    ParamRange, calibrated_spec_of, campaign_spec, check_against, check_parameters, report, trial_spec,
};
use crate::measure::fit::{Observations, ScaledHistory, campaign_distance_m, fit_scale};
use crate::measure::search::{
    Key, MAX_RUNS, Next, Problem, Trial, TrialFit, next, report as search_report, trial_fit,
};
use crate::measure::{MeasurementSet, Metric, read_csv};
use crate::profile::ProfileKind;

/// Flags of `railwear calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The base campaign spec (JSON, docs/campaigns.md).
    pub spec: PathBuf,
    /// The wheel shop's measurements (CSV, docs/calibration.md).
    #[arg(long)]
    pub measurements: PathBuf,
    /// A parameter and its range, `PATH=MIN..MAX` (repeatable, up to four): `wear.scale`,
    /// `wear.flange_scale` or any numeric spec path, 0 < MIN < MAX.
    #[arg(long = "param", value_name = "PATH=MIN..MAX", required = true)]
    pub params: Vec<String>,
    /// A measurement uncertainty, `METRIC=SIGMA_MM` (repeatable; e.g. `sd_mm=0.3`), instead of
    /// the default (docs/calibration.md).
    #[arg(long = "sigma", value_name = "METRIC=MM")]
    pub sigma: Vec<String>,
    /// Output directory (calibration.json, comparison.json, calibrated-spec.json, campaign/);
    /// a folder of an unfinished calibration with the same arguments is resumed.
    #[arg(long)]
    pub out: PathBuf,
    /// Output on stdout.
    #[arg(long, value_enum, default_value = "table")]
    pub format: OutputFormat,
}

/// `calibration.json`: the service's `GET /calibrations/{id}` vocabulary.
#[derive(Serialize)]
struct Finished<'a> {
    status: &'static str,
    #[serde(flatten)]
    report: &'a crate::measure::calibration::CalibrationReport,
}

fn usage(message: String) -> CliError {
    CliError { message, code: 2 }
}

/// `PATH=MIN..MAX`.
pub fn parse_param(text: &str) -> Result<ParamRange, CliError> {
    let bad = |why: &str| {
        usage(format!(
            "--param {text}: {why} (expected PATH=MIN..MAX, e.g. wear.scale=0.05..20)"
        ))
    };
    let (path, range) = text.split_once('=').ok_or_else(|| bad("no '='"))?;
    let (lo, hi) = range
        .split_once("..")
        .ok_or_else(|| bad("no '..' in the range"))?;
    let min: f64 = lo
        .trim()
        .parse()
        .map_err(|_| bad("the minimum is not a number"))?;
    let max: f64 = hi
        .trim()
        .parse()
        .map_err(|_| bad("the maximum is not a number"))?;
    if !(min.is_finite() && max.is_finite() && min > 0.0 && max > min) {
        return Err(bad("the range must be 0 < MIN < MAX"));
    }
    Ok(ParamRange {
        path: path.trim().to_string(),
        min,
        max,
    })
}

fn parse_sigma(items: &[String]) -> Result<BTreeMap<Metric, f64>, CliError> {
    let mut out = BTreeMap::new();
    for t in items {
        let bad = || {
            usage(format!(
                "--sigma {t}: expected METRIC=MM with METRIC one of sd_mm, sh_mm, qr_mm, rolling_radius_mm, hollow_mm and MM > 0"
            ))
        };
        let (m, v) = t.split_once('=').ok_or_else(bad)?;
        let m = Metric::from_name(m.trim()).ok_or_else(bad)?;
        let v: f64 = v.trim().parse().map_err(|_| bad())?;
        if !(v.is_finite() && v > 0.0) {
            return Err(bad());
        }
        out.insert(m, v);
    }
    Ok(out)
}

/// The measurement set of `--measurements`.
pub fn read_measurements(path: &Path) -> Result<MeasurementSet, CliError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_stem()
        .map_or("measurements".into(), |s| s.to_string_lossy().into_owned());
    read_csv(&text, base, &name).map_err(|e| usage(format!("{}: {e}", path.display())))
}

/// Run `spec` in `dir` as `railwear run --out` writes a run: a finished run with the same spec
/// is reused, a stopped one resumed from its checkpoint. With `cancel` the run has no progress
/// bar or Ctrl-C handler of its own (the caller's flag stops it).
fn campaign_in(dir: &Path, spec: &CampaignSpec, cancel: Option<&AtomicBool>) -> Result<History, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| super::run::io_err(dir, e))?;
    let spec_text = serde_json::to_string_pretty(spec).map_err(json_err)?;
    let resumable = dir.join("checkpoint.json").is_file()
        && std::fs::read_to_string(dir.join("spec.json")).is_ok_and(|t| t == spec_text);
    // A finished campaign (not a stopped one, whose history.json is written too) is reused.
    let finished = resumable
        .then(|| std::fs::read_to_string(dir.join("history.json")).ok())
        .flatten()
        .and_then(|t| serde_json::from_str::<History>(&t).ok())
        .filter(|h| matches!(h.end_reason.as_deref(), Some("distance" | "limit" | "max_steps")));
    if let Some(h) = finished {
        return Ok(h);
    }
    let resume = if resumable {
        let r = resume_from(dir, None)?;
        if cancel.is_none() {
            eprintln!(
                "resuming the calibration's campaign from step {}",
                r.checkpoint.step
            );
        }
        Some((r.checkpoint, r.history))
    } else {
        super::run::clear_run_outputs(dir)?;
        write(&dir.join("spec.json"), &spec_text)?;
        None
    };
    let (result, history) = match cancel {
        None => execute(spec, Some(dir), resume)?,
        Some(c) => run_in(spec, Some(dir), resume, c, None)?,
    };
    match result {
        Err(e) => Err(CliError {
            message: format!("the calibration's campaign in {} failed: {e}", dir.display()),
            code: 1,
        }),
        Ok(end) if matches!(end.status, EndStatus::Cancelled | EndStatus::Stopped) => Err(CliError {
            message: format!(
                "stopped; run the same command again to go on from step {}",
                end.steps
            ),
            code: 130,
        }),
        Ok(_) => Ok(history),
    }
}

/// Write calibration.json, comparison.json and calibrated-spec.json, and print the report.
fn finish(
    args: &CalibrateArgs,
    base: &CampaignSpec,
    report: &crate::measure::calibration::CalibrationReport,
    comparison: &crate::measure::Comparison,
) -> Result<(), CliError> {
    let calibrated = calibrated_spec_of(base, report).map_err(usage)?;
    let shown_report = Finished {
        status: "succeeded",
        report,
    };
    write(
        &args.out.join("calibration.json"),
        &serde_json::to_string_pretty(&shown_report).map_err(json_err)?,
    )?;
    write(
        &args.out.join("comparison.json"),
        &serde_json::to_string_pretty(comparison).map_err(json_err)?,
    )?;
    write(
        &args.out.join("calibrated-spec.json"),
        &serde_json::to_string_pretty(&calibrated).map_err(json_err)?,
    )?;
    match args.format {
        OutputFormat::Json => println!(
            "{}",
            serde_json::to_string_pretty(&shown_report).map_err(json_err)?
        ),
        OutputFormat::Table => {
            for f in &report.parameters {
                println!(
                    "{} = {:.4} (95 % interval {:.4}..{:.4})",
                    f.path, f.value, f.interval[0], f.interval[1]
                );
            }
            println!(
                "{} residuals, {} campaign(s){}",
                report.n,
                report.runs,
                match report.converged {
                    Some(false) => format!(", the search stopped at its cap of {MAX_RUNS} campaigns"),
                    _ => String::new(),
                }
            );
            for (m, rms) in &report.residuals {
                println!("  {:<18} RMS {:.3} mm", m.as_str(), rms);
            }
            match &report.reprofile {
                Some(r) => println!(
                    "re-profile at {:.0} km ({:.0}..{:.0} km), limit {}",
                    r.distance_m * 1e-3,
                    r.interval_m[0] * 1e-3,
                    r.interval_m[1] * 1e-3,
                    r.limit
                ),
                None => println!("no limit crossed within the campaign's distance"),
            }
        }
    }
    Ok(())
}

/// Run the subcommand.
pub fn run_calibrate(args: CalibrateArgs) -> Result<(), CliError> {
    let base = read_spec(&args.spec)?;
    let shown = args.spec.display().to_string();
    base.validate().map_err(|e| usage(format!("{shown}: {e}")))?;
    let set = read_measurements(&args.measurements)?;
    let sigma = parse_sigma(&args.sigma)?;
    let params = args
        .params
        .iter()
        .map(|p| parse_param(p))
        .collect::<Result<Vec<_>, _>>()?;
    let field = |e: crate::FieldError| usage(format!("--param: {}: {}", e.field, e.message));
    let params = check_parameters(&params).map_err(field)?;
    let start = check_against(&base, &params).map_err(field)?;
    if params.len() > 1 || params[0].path != "wear.scale" {
        return search(&args, &base, &set, &sigma, &params, &start);
    }
    let p = &params[0];
    let spec = campaign_spec(&base, &set, p.max);
    let alpha = spec
        .validate()
        .map_err(|e| usage(format!("{shown}: {e}")))?
        .params
        .scale_alpha;
    crate::campaign::admission::preflight(&spec).map_err(|e| {
        usage(format!(
            "{shown} (run to {:.0} m for the calibration): {e}",
            spec.distance_m
        ))
    })?;
    let new_wheel = spec
        .wheel
        .load(ProfileKind::Wheel, "wheel")
        .map_err(|e| usage(format!("{shown}: {e}")))?;
    // The one campaign, in DIR/campaign/ as `railwear run --out` writes it; resumed when an
    // earlier calibration with the same spec stopped.
    let history = campaign_in(&args.out.join("campaign"), &spec, None)?;
    let (report, comparison) =
        report(&base, &set, p, &sigma, &history, alpha, Some(&new_wheel)).map_err(|e| CliError {
            message: format!("{e}"),
            code: 1,
        })?;
    finish(&args, &base, &report, &comparison)
}

/// A trial's folder under DIR/trials/: its parameter values.
fn trial_dir(out: &Path, problem: &Problem, key: &[i64]) -> PathBuf {
    let name: Vec<String> = problem
        .searched
        .iter()
        .zip(Problem::values(key))
        .map(|(p, v)| format!("{}={v:.6}", p.path))
        .collect();
    out.join("trials").join(name.join(","))
}

/// A calibration of more than `wear.scale`: the search of [`crate::measure::search`], its trials
/// run two at a time (or as many as the machine has cores) in DIR/trials/, each resumable.
fn search(
    args: &CalibrateArgs,
    base: &CampaignSpec,
    set: &MeasurementSet,
    sigma: &BTreeMap<Metric, f64>,
    params: &[ParamRange],
    start: &[f64],
) -> Result<(), CliError> {
    let shown = args.spec.display().to_string();
    let problem = Problem::new(params, start, base.wear.scale);
    let alpha = base
        .validate()
        .map_err(|e| usage(format!("{shown}: {e}")))?
        .params
        .scale_alpha;
    let new_wheel = base
        .wheel
        .load(ProfileKind::Wheel, "wheel")
        .map_err(|e| usage(format!("{shown}: {e}")))?;
    let obs = Observations::new(set, sigma, Some(&new_wheel));
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        let _ = ctrlc::set_handler(move || {
            if c.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\nstopping the running trials after their current step (Ctrl-C again to abort)…");
        });
    }
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(MAX_RUNS as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} campaigns {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let jobs = std::thread::available_parallelism().map_or(2, |n| n.get());
    let mut histories: BTreeMap<Key, History> = BTreeMap::new();
    let mut done: BTreeMap<Key, TrialFit> = BTreeMap::new();
    let fit_of = |h: &History| {
        trial_fit(
            &problem,
            &ScaledHistory {
                history: h,
                scale: base.wear.scale,
                limit: h.limit.as_ref(),
                new_wheel: Some(&new_wheel),
                alpha,
            },
            &obs,
        )
    };
    let (best, converged) = loop {
        match next(&problem, &done) {
            Next::Done { best, converged } => break (best, converged),
            Next::Run(keys) => {
                let mut specs = Vec::new();
                for k in &keys {
                    let spec =
                        trial_spec(base, &problem, k, set).map_err(|e| usage(format!("{shown}: {e}")))?;
                    crate::campaign::admission::preflight(&spec).map_err(|e| {
                        usage(format!(
                            "{shown} (trial {}): {e}",
                            trial_dir(&args.out, &problem, k).display()
                        ))
                    })?;
                    specs.push((k.clone(), spec));
                }
                // The simplex's trials at once, each on its own share of the cores; a later step's
                // single trial on the whole machine.
                let results = super::slots::on_slots(specs.len(), jobs, |i| {
                    let (k, spec) = &specs[i];
                    let r = campaign_in(&trial_dir(&args.out, &problem, k), spec, Some(&cancel));
                    if let Some(b) = &bar {
                        b.inc(1);
                    }
                    r
                })?;
                for ((k, _), r) in specs.iter().zip(results) {
                    let h = r?;
                    done.insert(k.clone(), fit_of(&h));
                    histories.insert(k.clone(), h);
                }
                if let Some(b) = &bar {
                    b.set_position(done.len() as u64);
                    let s = done.values().map(|t| t.ssq).fold(f64::INFINITY, f64::min);
                    b.set_message(format!("· best weighted sum of squares {s:.2}"));
                }
            }
        }
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let trials: Vec<Trial> = histories
        .iter()
        .map(|(k, h)| Trial {
            key: k.clone(),
            history: ScaledHistory {
                history: h,
                scale: base.wear.scale,
                limit: h.limit.as_ref(),
                new_wheel: Some(&new_wheel),
                alpha,
            },
            fit: done[k],
        })
        .collect();
    let report = search_report(&problem, &trials, &best, converged, &obs, sigma).ok_or_else(|| CliError {
        message: "no trial's campaign predicts the records at any admissible wear.scale".into(),
        code: 1,
    })?;
    // Every record beside the best trial's prediction at the fitted scale.
    let mut at_fit = histories[&best].clone();
    let c = done[&best].scale;
    for s in &mut at_fit.steps {
        s.distance_m *= base.wear.scale / c;
    }
    if let Some(l) = &mut at_fit.limit {
        l.distance_m *= base.wear.scale / c;
    }
    let comparison = crate::measure::compare(&at_fit, set, Some(&new_wheel), alpha);
    let rows: Vec<serde_json::Value> = trials
        .iter()
        .map(|t| {
            let values: serde_json::Map<String, serde_json::Value> = problem
                .searched
                .iter()
                .zip(Problem::values(&t.key))
                .map(|(p, v)| (p.path.clone(), serde_json::json!(v)))
                .collect();
            serde_json::json!({"values": values, "wear_scale": t.fit.scale,
                "weighted_ssq": t.fit.ssq.is_finite().then_some(t.fit.ssq), "n": t.fit.n,
                "dir": trial_dir(&args.out, &problem, &t.key)})
        })
        .collect();
    write(
        &args.out.join("trials.json"),
        &serde_json::to_string_pretty(&rows).map_err(json_err)?,
    )?;
    finish(args, base, &report, &comparison)
}

/// The benches' case as JSON: the R = −600 m curve of tests/calibration_scale.rs (balanced
/// cant, 0.5 mm per update, a 25 × 25 wear grid) at `wear.scale` `scale` and
/// `wear.flange_scale` `flange`, over `distance_m`.
fn bench_spec_json(scale: f64, flange: f64, distance_m: f64) -> serde_json::Value {
    serde_json::json!({
        "distance_m": distance_m,
        "rig": {"kind": "track", "curve_radius_m": -600.0, "cant_mm": 120.0},
        "speed_m_s": 22.0,
        "wear": {"scale": scale, "flange_scale": flange, "max_depth_per_step_mm": 0.5},
        "contact": {"fastsim_grid": [25, 25]},
        "simulation": {"time_per_step_s": 0.3, "settle_s": 1.5, "sample_dt_s": 0.01, "max_steps": 200}
    })
}

/// [`bench_spec_json`] over 100 000 km (to its first limit), parsed.
fn bench_spec(scale: f64, flange: f64) -> Result<CampaignSpec, CliError> {
    serde_json::from_value(bench_spec_json(scale, flange, 1e8)).map_err(json_err)
}

/// `spec` run to its end in memory: every step's metrics and the limit crossed.
fn history_of(spec: &CampaignSpec) -> Result<History, CliError> {
    let mut h = History::default();
    let end = run(
        spec,
        None,
        &mut |s| {
            h.steps.push(s.metrics);
            Control::Continue
        },
        &AtomicBool::new(false),
    )
    .map_err(|e| CliError {
        message: e.to_string(),
        code: 1,
    })?;
    h.limit = end.limit;
    Ok(h)
}

/// `railwear bench calibration`: the R = −600 m curve of tests/calibration_scale.rs (0.5 mm
/// per update, a 25 × 25 wear grid) run once as a campaign to its first limit, then calibrated
/// (its one campaign and the fit) to records made from that campaign as if the truth were at
/// `wear.scale` 2; prints both wall times, their ratio and the fitted scale.
pub fn bench() -> Result<(), CliError> {
    let spec = bench_spec(1.0, 1.0)?;
    let once = history_of;
    let t0 = std::time::Instant::now();
    let campaign = once(&spec)?;
    let campaign_s = t0.elapsed().as_secs_f64();
    let Some(limit) = campaign.limit else {
        return Err(CliError {
            message: "the bench campaign reached no limit".into(),
            code: 1,
        });
    };
    // Records of a truth at scale 2: what the run at scale 1 shows at d, the truth shows at d/2.
    let mut records = Vec::new();
    for i in 1..=6 {
        let d = limit.distance_m * 0.15 * f64::from(i);
        for side in [crate::measure::Side::Left, crate::measure::Side::Right] {
            let v = |m| crate::measure::predicted(&campaign, side, m, d);
            records.push(crate::measure::RecordInput {
                distance_m: d / 2.0,
                side,
                sd_mm: v(Metric::SdMm),
                sh_mm: None,
                qr_mm: v(Metric::QrMm),
                rolling_radius_mm: v(Metric::RollingRadiusMm),
                hollow_mm: None,
                profile: None,
            });
        }
    }
    let set = crate::measure::MeasurementInput { name: None, records }
        .validate()
        .map_err(|e| usage(e.to_string()))?;
    let (lo, hi) = (0.05, 20.0);
    let t1 = std::time::Instant::now();
    let mut cal_spec = spec.clone();
    cal_spec.distance_m = campaign_distance_m(set.max_distance_m(), cal_spec.wear.scale, hi).min(1e10);
    let h = once(&cal_spec)?;
    let t_fit = std::time::Instant::now();
    let new_wheel = cal_spec
        .wheel
        .load(ProfileKind::Wheel, "wheel")
        .map_err(|e| usage(e.to_string()))?;
    let fit = fit_scale(
        &ScaledHistory {
            history: &h,
            scale: cal_spec.wear.scale,
            limit: h.limit.as_ref(),
            new_wheel: Some(&new_wheel),
            alpha: 1.0,
        },
        &set,
        &BTreeMap::new(),
        lo,
        hi,
    )
    .map_err(|e| usage(e.to_string()))?;
    let (cal_s, fit_s) = (t1.elapsed().as_secs_f64(), t_fit.elapsed().as_secs_f64());
    println!(
        "calibration of wear.scale (R = -600 m curve to its {} limit, {} updates): campaign {campaign_s:.2} s, \
         calibration {cal_s:.2} s (1 campaign + a fit of {:.1} ms), ratio {:.3}; fitted scale {:.6} (truth 2) in [{:.4}, {:.4}]",
        serde_json::to_value(limit.name)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        campaign.steps.len().saturating_sub(1),
        fit_s * 1e3,
        cal_s / campaign_s,
        fit.value,
        fit.interval[0],
        fit.interval[1]
    );
    Ok(())
}

/// `railwear bench calibration-search`: the case of [`bench`] with records of a truth at
/// `wear.scale` 2 and `wear.flange_scale` 0.5 (Sd, Sh, qR, rolling radius and hollow of both
/// wheels at six distances, noise-free), calibrated for both from (1, 1) over 0.05..20 and
/// 0.1..10 in a temporary folder; prints the campaigns it ran (the cap is
/// [`MAX_RUNS`]), its wall time beside one campaign's, and the fitted values.
pub fn bench_search() -> Result<(), CliError> {
    let truth = bench_spec(2.0, 0.5)?;
    let t0 = std::time::Instant::now();
    let h = history_of(&truth)?;
    let campaign_s = t0.elapsed().as_secs_f64();
    let Some(limit) = h.limit else {
        return Err(CliError {
            message: "the bench truth reached no limit".into(),
            code: 1,
        });
    };
    let mut csv = String::from("distance_m,side,sd_mm,sh_mm,qr_mm,rolling_radius_mm,hollow_mm\n");
    for i in 1..=6 {
        let d = limit.distance_m * 0.15 * f64::from(i);
        for side in [crate::measure::Side::Left, crate::measure::Side::Right] {
            let v = |m| crate::measure::predicted(&h, side, m, d).unwrap_or(f64::NAN);
            csv.push_str(&format!(
                "{d},{},{},{},{},{},{}\n",
                side.as_str(),
                v(Metric::SdMm),
                v(Metric::ShMm),
                v(Metric::QrMm),
                v(Metric::RollingRadiusMm),
                v(Metric::HollowMm)
            ));
        }
    }
    let dir = std::env::temp_dir().join(format!("railwear-bench-search-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| super::run::io_err(&dir, e))?;
    write(
        &dir.join("base.json"),
        &bench_spec_json(1.0, 1.0, 1000.0).to_string(),
    )?;
    write(&dir.join("shop.csv"), &csv)?;
    let args = CalibrateArgs {
        spec: dir.join("base.json"),
        measurements: dir.join("shop.csv"),
        params: vec!["wear.scale=0.05..20".into(), "wear.flange_scale=0.1..10".into()],
        sigma: Vec::new(),
        out: dir.join("out"),
        format: OutputFormat::Table,
    };
    let t1 = std::time::Instant::now();
    let result = run_calibrate(args);
    let cal_s = t1.elapsed().as_secs_f64();
    let report = std::fs::read_to_string(dir.join("out/calibration.json"));
    let _ = std::fs::remove_dir_all(&dir);
    result?;
    let v: serde_json::Value =
        serde_json::from_str(&report.map_err(|e| usage(e.to_string()))?).map_err(json_err)?;
    println!(
        "calibration of wear.scale and wear.flange_scale (R = -600 m curve, truth 2 and 0.5): {} campaigns (cap {MAX_RUNS}, converged {}), \
         {cal_s:.1} s = {:.1} x one campaign ({campaign_s:.2} s); wear.scale {:.4}, wear.flange_scale {:.4}",
        v["runs"],
        v["converged"],
        cal_s / campaign_s,
        v["parameters"][0]["value"].as_f64().unwrap_or(f64::NAN),
        v["parameters"][1]["value"].as_f64().unwrap_or(f64::NAN)
    );
    Ok(())
}
