//! `railwear run SPEC.json [--out DIR] [--format json|table]`: run a wear campaign with a
//! progress bar (on a terminal), write the history (JSON, CSV), every step's profiles (CSV and
//! SIMPACK .prw) and wear distributions to DIR; Ctrl-C stops after the current step and keeps
//! what is done. `railwear run --resume DIR` goes on from DIR's `checkpoint.json` (after a
//! Ctrl-C, a crash or a kill) and ends with the same files, byte for byte, as a run that was
//! never interrupted.
//!
//! DIR holds, besides the outputs, `spec.json` (a copy of the spec file) and
//! `history.jsonl` (one history entry a line, appended as each step is written); each step's
//! files are written before its line, and the line before `checkpoint.json` (replaced
//! atomically), so the checkpoint never names a step whose outputs are missing.
//!
//! `--out DIR` must be new or empty: a folder holding anything is refused (two runs' step files
//! would mix), unless `--force`, which first removes what `railwear run` writes there
//! ([`clear_run_outputs`]) and leaves every other file alone.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::Serialize;

use super::{CliError, OutputFormat};
use crate::campaign::outputs::history_table;
use crate::campaign::{
    CampaignSpec, Checkpoint, Control, EndStatus, History, StepMetrics, StepOutput, history_csv, run,
};
use crate::profile::io::{write_csv, write_simpack};

/// Flags of `railwear run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Campaign spec (JSON, see docs/campaigns.md); with `--resume`, optional (DIR's
    /// `spec.json` is used; a spec given must be the same).
    #[arg(required_unless_present = "resume")]
    pub spec: Option<PathBuf>,
    /// Output directory (history.json, history.csv, profiles/, wear/, checkpoint.json,
    /// spec.json, history.jsonl); none: print only.
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// With `--out`: if DIR is not empty, first remove what railwear run writes there
    /// (spec.json, history.*, checkpoint.json, profiles/stepNNNNN_*, wear/stepNNNNN.json);
    /// other files are left. Without it a non-empty DIR is refused.
    #[arg(long, requires = "out")]
    pub force: bool,
    /// Resume the run whose output directory is DIR from its `checkpoint.json`, writing on
    /// into DIR.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Output on stdout.
    #[arg(long, value_enum, default_value = "json")]
    pub format: OutputFormat,
}

/// The JSON printed by `railwear run`: the service's vocabulary (`GET /campaigns/{id}`).
#[derive(Debug, Serialize)]
pub struct RunReport {
    /// `succeeded`, `cancelled` or `failed` (as the service's campaign status).
    pub status: String,
    /// `distance`, `limit`, `cancelled` or `failed` (as the service's `end_reason`).
    pub end_reason: String,
    /// The limit crossed, with `end_reason` `limit`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit: Option<crate::campaign::LimitCrossing>,
    /// The history.
    pub history: History,
    /// Wall time, s.
    pub wall_s: f64,
    /// Failure message, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

pub(super) fn io_err(path: &Path, e: std::io::Error) -> CliError {
    CliError {
        message: format!("cannot write {}: {e}", path.display()),
        code: 1,
    }
}

pub(super) fn write(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text).map_err(|e| io_err(path, e))
}

pub(super) fn json_err(e: serde_json::Error) -> CliError {
    CliError {
        message: e.to_string(),
        code: 1,
    }
}

/// Write one step into `dir`: its profiles and wear distribution, then its history line, then
/// the checkpoint (through a temporary file and a rename, so it is never half written).
pub(super) fn write_step(dir: &Path, s: &StepOutput) -> Result<(), CliError> {
    let pd = dir.join("profiles");
    let wd = dir.join("wear");
    for d in [&pd, &wd] {
        std::fs::create_dir_all(d).map_err(|e| io_err(d, e))?;
    }
    for (name, p) in &s.profiles {
        write(&pd.join(format!("step{:05}_{name}.csv", s.step)), &write_csv(p))?;
        write(
            &pd.join(format!("step{:05}_{name}.prw", s.step)),
            &write_simpack(p),
        )?;
    }
    let json = serde_json::to_string(&s.wear_distribution).map_err(json_err)?;
    write(&wd.join(format!("step{:05}.json", s.step)), &json)?;
    let line = serde_json::to_string(&s.metrics).map_err(json_err)?;
    let hl = dir.join(HISTORY_LINES);
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&hl)
        .map_err(|e| io_err(&hl, e))?;
    writeln!(f, "{line}")
        .and_then(|_| f.sync_data())
        .map_err(|e| io_err(&hl, e))?;
    let ck = serde_json::to_string(&s.checkpoint).map_err(json_err)?;
    let tmp = dir.join("checkpoint.json.tmp");
    write(&tmp, &ck)?;
    let target = dir.join("checkpoint.json");
    std::fs::rename(&tmp, &target).map_err(|e| io_err(&target, e))
}

/// The history lines file of an output directory.
pub(super) const HISTORY_LINES: &str = "history.jsonl";

/// The files `railwear run --out` writes at the top of its folder.
const RUN_FILES: [&str; 6] = [
    "spec.json",
    HISTORY_LINES,
    "history.json",
    "history.csv",
    "checkpoint.json",
    "checkpoint.json.tmp",
];

/// Whether `name` is `step` + digits + `rest` followed by one of `exts` (a step file of
/// [`write_step`]: `step00012_left.csv`, `step00012.json`).
fn is_step_file(name: &str, named: bool, exts: &[&str]) -> bool {
    let Some(rest) = name.strip_prefix("step") else {
        return false;
    };
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    let rest = &rest[digits..];
    let Some(stem) = exts.iter().find_map(|e| rest.strip_suffix(e)) else {
        return false;
    };
    let stem_ok = if named {
        stem.strip_prefix('_')
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_lowercase()))
    } else {
        stem.is_empty()
    };
    digits >= 5 && stem_ok
}

fn remove(path: &Path) -> Result<(), CliError> {
    std::fs::remove_file(path).map_err(|e| CliError {
        message: format!("cannot remove {}: {e}", path.display()),
        code: 1,
    })
}

/// Remove from `dir` what `railwear run --out` writes there — [`RUN_FILES`], the step files of
/// `profiles/` and `wear/`, and those two folders once empty — and nothing else.
pub(super) fn clear_run_outputs(dir: &Path) -> Result<(), CliError> {
    for f in RUN_FILES {
        let p = dir.join(f);
        if p.is_file() {
            remove(&p)?;
        }
    }
    for (sub, named, exts) in [
        ("profiles", true, &[".csv", ".prw"][..]),
        ("wear", false, &[".json"][..]),
    ] {
        let d = dir.join(sub);
        if !d.is_dir() {
            continue;
        }
        for e in std::fs::read_dir(&d).map_err(|e| io_err(&d, e))? {
            let p = e.map_err(|e| io_err(&d, e))?.path();
            let ours = p.is_file()
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| is_step_file(n, named, exts));
            if ours {
                remove(&p)?;
            }
        }
        // Only an empty folder goes (remove_dir refuses one that still holds the user's files).
        let _ = std::fs::remove_dir(&d);
    }
    Ok(())
}

/// Make `dir` ready as a new output folder: created when missing;
/// one that holds anything is refused (`hint` says what to do instead) unless `force`, when
/// `clear` first removes railwear's own outputs in it.
pub(super) fn prepare_out(
    dir: &Path,
    force: bool,
    hint: &str,
    clear: fn(&Path) -> Result<(), CliError>,
) -> Result<(), CliError> {
    if dir.is_dir() {
        let mut entries: Vec<String> = std::fs::read_dir(dir)
            .map_err(|e| io_err(dir, e))?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .collect();
        if !entries.is_empty() {
            if !force {
                entries.sort();
                return Err(CliError {
                    message: format!(
                        "--out {}: the folder is not empty ({} entries: {}{}); railwear does not mix \
                         two runs' files in one folder: give a new or empty folder, {hint}, or --force \
                         to remove railwear's outputs in it first",
                        dir.display(),
                        entries.len(),
                        entries.iter().take(3).cloned().collect::<Vec<_>>().join(", "),
                        if entries.len() > 3 { ", …" } else { "" }
                    ),
                    code: 2,
                });
            }
            clear(dir)?;
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))
}

pub(super) fn read_spec(path: &Path) -> Result<CampaignSpec, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError {
        message: format!("cannot read {}: {e}", path.display()),
        code: 2,
    })?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let f = crate::error::serde_field_error(e.path(), e.inner());
        let field = if f.field.is_empty() { "." } else { f.field.as_str() };
        CliError {
            message: format!("{}: {field}: {}", path.display(), f.message),
            code: 2,
        }
    })
}

/// What `--resume DIR` starts from: the spec, the checkpoint and the history up to it.
pub(super) struct Resume {
    pub(super) spec: CampaignSpec,
    pub(super) checkpoint: Checkpoint,
    pub(super) history: History,
}

pub(super) fn resume_from(dir: &Path, given: Option<&Path>) -> Result<Resume, CliError> {
    let bad = |m: String| CliError {
        message: format!("--resume {}: {m}", dir.display()),
        code: 2,
    };
    let stored = dir.join("spec.json");
    if !stored.is_file() {
        return Err(bad(
            "no spec.json: not an output directory of `railwear run --out`".into(),
        ));
    }
    let spec = read_spec(&stored)?;
    if let Some(p) = given {
        if read_spec(p)? != spec {
            return Err(bad(format!(
                "{} is not the spec this directory was run with (its spec.json)",
                p.display()
            )));
        }
    }
    let cp_path = dir.join("checkpoint.json");
    let text =
        std::fs::read_to_string(&cp_path).map_err(|e| bad(format!("cannot read checkpoint.json: {e}")))?;
    let checkpoint: Checkpoint =
        serde_json::from_str(&text).map_err(|e| bad(format!("checkpoint.json: {e}")))?;
    // The history lines up to the checkpoint's step; a line of a later step (written before a
    // crash, with no checkpoint after it) or a torn last line is dropped and recomputed.
    let hl = dir.join(HISTORY_LINES);
    let lines = std::fs::read_to_string(&hl).map_err(|e| bad(format!("cannot read {HISTORY_LINES}: {e}")))?;
    let mut history = History::default();
    for (i, line) in lines.lines().enumerate() {
        let Ok(m) = serde_json::from_str::<StepMetrics>(line) else {
            break;
        };
        if m.step > checkpoint.step {
            break;
        }
        if m.step as usize != i {
            return Err(bad(format!(
                "{HISTORY_LINES} line {}: step {} out of order",
                i + 1,
                m.step
            )));
        }
        history.steps.push(m);
    }
    if history.steps.len() != checkpoint.step as usize + 1 {
        return Err(bad(format!(
            "{HISTORY_LINES} has {} steps, the checkpoint is at step {}",
            history.steps.len(),
            checkpoint.step
        )));
    }
    let mut kept = String::new();
    for m in &history.steps {
        kept.push_str(&serde_json::to_string(m).map_err(json_err)?);
        kept.push('\n');
    }
    write(&hl, &kept)?;
    Ok(Resume {
        spec,
        checkpoint,
        history,
    })
}

/// How a run ended, in the service's words: (status, end_reason, the limit crossed, the error).
pub(super) fn outcome(
    result: &Result<crate::campaign::RunEnd, crate::campaign::CampaignError>,
) -> (
    &'static str,
    &'static str,
    Option<crate::campaign::LimitCrossing>,
    Option<String>,
) {
    match result {
        Ok(end) => match end.status {
            EndStatus::Distance => ("succeeded", "distance", None, None),
            EndStatus::Limit => ("succeeded", "limit", end.limit, None),
            EndStatus::Cancelled | EndStatus::Stopped => ("cancelled", "cancelled", None, None),
            EndStatus::StepLimit => ("succeeded", "max_steps", None, None),
        },
        Err(e) => ("failed", "failed", None, Some(e.to_string())),
    }
}

/// Run the subcommand.
pub fn run_campaign(args: RunArgs) -> Result<(), CliError> {
    let (spec, out, resume) = match &args.resume {
        Some(dir) => {
            let r = resume_from(dir, args.spec.as_deref())?;
            (r.spec, Some(dir.clone()), Some((r.checkpoint, r.history)))
        }
        None => {
            let path = args.spec.as_deref().ok_or_else(|| CliError {
                message: "a spec file or --resume DIR is needed".into(),
                code: 2,
            })?;
            (read_spec(path)?, args.out.clone(), None)
        }
    };
    let shown = args
        .spec
        .as_deref()
        .or(args.resume.as_deref())
        .map(|p| p.display().to_string())
        .unwrap_or_default();
    spec.validate()
        .and_then(|_| crate::campaign::admission::preflight(&spec))
        .map_err(|e| CliError {
            message: format!("{shown}: {e}"),
            code: 2,
        })?;
    if let (Some(d), None) = (&out, &resume) {
        let hint = format!(
            "`railwear run --resume {}` to go on with the run it holds",
            d.display()
        );
        prepare_out(d, args.force, &hint, clear_run_outputs)?;
    }
    if let Some(d) = &out {
        std::fs::create_dir_all(d).map_err(|e| io_err(d, e))?;
        if resume.is_none() {
            // The spec file as given (parsed again on resume exactly as now).
            let _ = std::fs::remove_file(d.join(HISTORY_LINES));
            let _ = std::fs::remove_file(d.join("checkpoint.json"));
            if let Some(p) = &args.spec {
                let text = std::fs::read_to_string(p).map_err(|e| CliError {
                    message: format!("cannot read {}: {e}", p.display()),
                    code: 2,
                })?;
                write(&d.join("spec.json"), &text)?;
            }
        }
    }
    let t0 = Instant::now();
    let (result, history) = execute(&spec, out.as_deref(), resume)?;
    let wall_s = t0.elapsed().as_secs_f64();
    let (status, end_reason, limit, error) = outcome(&result);
    let report = RunReport {
        status: status.into(),
        end_reason: end_reason.into(),
        limit,
        history,
        wall_s,
        error: error.clone(),
    };
    match args.format {
        OutputFormat::Json => println!("{}", serde_json::to_string_pretty(&report).map_err(json_err)?),
        OutputFormat::Table => {
            print!("{}", history_table(&report.history));
            match &report.limit {
                Some(l) => println!(
                    "status: {status}, end_reason: limit ({} = {:.4} beyond {:.4} on {}; re-profile at {:.1} m), wall time {wall_s:.2} s",
                    serde_json::to_value(l.name)
                        .ok()
                        .and_then(|v| v.as_str().map(String::from))
                        .unwrap_or_default(),
                    l.value,
                    l.threshold,
                    serde_json::to_value(l.profile)
                        .ok()
                        .and_then(|v| v.as_str().map(String::from))
                        .unwrap_or_default(),
                    l.distance_m
                ),
                None => println!("status: {status}, end_reason: {end_reason}, wall time {wall_s:.2} s"),
            }
        }
    }
    match error {
        Some(m) => Err(CliError { message: m, code: 1 }),
        None => Ok(()),
    }
}

/// Run `spec` (from `resume`'s checkpoint and history, if given) with a progress bar on a
/// terminal and Ctrl-C stopping after the current step, writing every step into `out` and, at
/// the end, its history.json and history.csv. Returns how the run ended and the history.
pub(super) fn execute(
    spec: &CampaignSpec,
    out: Option<&Path>,
    resume: Option<(Checkpoint, History)>,
) -> Result<
    (
        Result<crate::campaign::RunEnd, crate::campaign::CampaignError>,
        History,
    ),
    CliError,
> {
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        // A second Ctrl-C while stopping falls through to the default (the handler is set once).
        let _ = ctrlc::set_handler(move || {
            if c.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\nstopping after the current step (Ctrl-C again to abort)…");
        });
    }
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent}% {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    run_in(spec, out, resume, &cancel, bar)
}

/// [`execute`] without its own Ctrl-C handler: stopped by `cancel`, with `bar` (if any) showing
/// this run's progress.
pub(super) fn run_in(
    spec: &CampaignSpec,
    out: Option<&Path>,
    resume: Option<(Checkpoint, History)>,
    cancel: &AtomicBool,
    bar: Option<indicatif::ProgressBar>,
) -> Result<
    (
        Result<crate::campaign::RunEnd, crate::campaign::CampaignError>,
        History,
    ),
    CliError,
> {
    let total = spec.total_distance_m();
    let (checkpoint, mut history) = match resume {
        Some((c, h)) => (Some(c), h),
        None => (None, History::default()),
    };
    let mut write_error = None;
    let mut on_step = |s: StepOutput| -> Control {
        if let Some(b) = &bar {
            b.set_position((1000.0 * s.distance_m / total).round() as u64);
            b.set_message(format!(
                "step {} · {:.1} km · max depth L {:.3e} R {:.3e} mm",
                s.step,
                s.distance_m * 1e-3,
                s.metrics.wheels.left.max_depth_mm,
                s.metrics.wheels.right.max_depth_mm
            ));
        }
        if let Some(d) = out {
            if let Err(e) = write_step(d, &s) {
                write_error = Some(e);
                return Control::Stop;
            }
        }
        history.steps.push(s.metrics);
        Control::Continue
    };
    let result = run(spec, checkpoint.as_ref(), &mut on_step, cancel);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(e) = write_error {
        return Err(e);
    }
    let (_, end_reason, limit, _) = outcome(&result);
    history.end_reason = Some(end_reason.to_string());
    history.limit = limit;
    if let Some(d) = out {
        let hj = serde_json::to_string_pretty(&history).map_err(json_err)?;
        write(&d.join("history.json"), &hj)?;
        write(&d.join("history.csv"), &history_csv(&history))?;
    }
    Ok((result, history))
}

/// `railwear bench campaign`: wall time of examples/paper-full-scale.json,
/// examples/regional-100000km.json and the first 40 updates of
/// examples/curved-line-100000km.json (median of 3 runs each), steps and time per step.
pub fn bench() -> Result<(), CliError> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    for (name, reps, max_steps) in [
        ("paper-full-scale.json", 3, None),
        ("regional-100000km.json", 3, None),
        ("curved-line-100000km.json", 3, Some(40)),
    ] {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).map_err(|e| CliError {
            message: format!("cannot read {}: {e}", path.display()),
            code: 2,
        })?;
        let mut spec: CampaignSpec = serde_json::from_str(&text).map_err(|e| CliError {
            message: format!("{}: {e}", path.display()),
            code: 2,
        })?;
        if let Some(m) = max_steps {
            spec.simulation.max_steps = m;
        }
        let mut times = Vec::new();
        let mut steps = 0;
        let mut status = String::new();
        for _ in 0..reps {
            let cancel = AtomicBool::new(false);
            let t0 = Instant::now();
            let mut last = (0u32, 0.0f64);
            let end = run(
                &spec,
                None,
                &mut |s| {
                    last = (s.step, s.distance_m);
                    Control::Continue
                },
                &cancel,
            );
            times.push(t0.elapsed().as_secs_f64());
            steps = last.0;
            status = match end {
                Ok(e) => format!("{:?} at {:.0} m", e.status, last.1),
                Err(e) => format!("failed after {:.0} m ({e})", last.1),
            };
        }
        times.sort_by(f64::total_cmp);
        let med = times[times.len() / 2];
        println!(
            "campaign {name}: median {med:.3} s over {reps} run(s), {steps} profile updates ({:.3} s per update), status {status}",
            med / steps.max(1) as f64
        );
    }
    Ok(())
}
