//! `railwear validate`: every comparison of railwear with published data, as rows (what,
//! railwear's value, the reference's value and source, the tolerance and its source, pass or
//! fail) and one figure per comparison, written as `VALIDATION.md`, `validation.json` and SVGs.
//!
//! One file per comparison; each exposes `compare(&Context) -> Comparison`. The integration
//! tests call the same functions, so a test and the report cannot disagree. Reference data is
//! read from a folder (`../shared/reference` by default) and never copied; a comparison whose
//! files are absent reports its rows as skipped (an error with `RAILWEAR_REQUIRE_REFERENCE=1`).
//! The report holds no timestamp or path: it changes only when a result does.

pub mod contact;
pub mod en15302;
pub mod mbench;
pub mod statics;
pub mod svg;
pub mod wear;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

pub use svg::{Figure, Series, Style};

/// The outcome of one row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Within the tolerance.
    Pass,
    /// Outside the tolerance.
    Fail,
    /// Outside the stated tolerance, within a bound that the comparison names with its reason
    /// ([`Row::note`]): a known limit of the model, not a regression (one beyond the bound fails).
    Deviates,
    /// Not run: left out by `--quick`, or its reference data is absent ([`Row::note`] says).
    NotRun,
}

impl Status {
    /// Pass when `ok`, else fail.
    pub fn of(ok: bool) -> Self {
        if ok { Status::Pass } else { Status::Fail }
    }
    fn word(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "**FAIL**",
            Status::Deviates => "deviates",
            Status::NotRun => "not run",
        }
    }
}

/// One compared quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Stable identifier (`comparison/quantity`), the key that tests/validate.rs compares.
    pub id: String,
    /// What is compared (quantity, case, units).
    pub what: String,
    /// railwear's value, formatted with its unit.
    pub railwear: String,
    /// The reference's value, formatted with its unit.
    pub reference: String,
    /// Where the reference value comes from.
    pub source: String,
    /// The tolerance (e.g. "±0.05", "1 %").
    pub tolerance: String,
    /// Where the tolerance comes from.
    pub tolerance_source: String,
    /// Pass, fail or not run.
    pub status: Status,
    /// Why a row was not run, or a remark; empty when none.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// A comparison: its rows and (when it ran) its figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Identifier, also the figure's file stem.
    pub id: String,
    /// Title of its section.
    pub title: String,
    /// One paragraph: the case and how railwear is set up.
    pub description: String,
    /// The rows.
    pub rows: Vec<Row>,
    /// railwear beside the reference (empty when the comparison did not run).
    #[serde(skip)]
    pub figures: Vec<Figure>,
}

impl Comparison {
    /// An empty comparison.
    pub fn new(id: &str, title: &str, description: &str) -> Self {
        Comparison {
            id: id.into(),
            title: title.into(),
            description: description.into(),
            rows: Vec::new(),
            figures: Vec::new(),
        }
    }

    /// Add a row; `id` is prefixed with the comparison's id.
    #[allow(clippy::too_many_arguments)]
    pub fn row(
        &mut self,
        id: &str,
        what: impl Into<String>,
        railwear: impl Into<String>,
        reference: impl Into<String>,
        source: impl Into<String>,
        tolerance: impl Into<String>,
        tolerance_source: impl Into<String>,
        ok: bool,
    ) {
        self.rows.push(Row {
            id: format!("{}/{id}", self.id),
            what: what.into(),
            railwear: railwear.into(),
            reference: reference.into(),
            source: source.into(),
            tolerance: tolerance.into(),
            tolerance_source: tolerance_source.into(),
            status: Status::of(ok),
            note: String::new(),
        });
    }

    /// A row that was not run, with the reason.
    pub fn not_run(
        &mut self,
        id: &str,
        what: impl Into<String>,
        source: impl Into<String>,
        note: impl Into<String>,
    ) {
        self.rows.push(Row {
            id: format!("{}/{id}", self.id),
            what: what.into(),
            railwear: "—".into(),
            reference: "—".into(),
            source: source.into(),
            tolerance: "—".into(),
            tolerance_source: "—".into(),
            status: Status::NotRun,
            note: note.into(),
        });
    }

    /// The rows that failed.
    pub fn failures(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.status == Status::Fail)
    }
}

/// Where the reference data is and what is left out.
#[derive(Debug, Clone)]
pub struct Context {
    /// The reference folder (`../shared/reference` of the repository), if present.
    pub reference: Option<PathBuf>,
    /// Leave out the long campaigns.
    pub quick: bool,
    /// The long campaigns' results by spec (JSON text): each distinct spec runs once.
    pub runs: RunCache,
}

/// Campaign results by spec (JSON text), shared by the comparisons of one report.
pub type RunCache =
    std::sync::Arc<std::sync::Mutex<std::collections::HashMap<String, Result<wear::Run, String>>>>;

/// Why a reference file could not be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ReferenceError(pub String);

impl Context {
    /// `dir` if it is a folder, else no reference: its comparisons are skipped, or an error
    /// names the folder when `require` (the CLI passes `RAILWEAR_REQUIRE_REFERENCE=1`).
    pub fn new(dir: &Path, quick: bool, require: bool) -> Result<Context, ReferenceError> {
        if dir.is_dir() {
            return Ok(Context {
                reference: Some(dir.to_path_buf()),
                quick,
                runs: Default::default(),
            });
        }
        if require {
            return Err(ReferenceError(format!(
                "--reference: reference data {} is missing and RAILWEAR_REQUIRE_REFERENCE=1",
                dir.display()
            )));
        }
        Ok(Context {
            reference: None,
            quick,
            runs: Default::default(),
        })
    }

    /// The text of reference file `rel` (relative to the reference folder), or `None` when the
    /// folder is absent.
    pub fn file(&self, rel: &str) -> Option<Result<String, ReferenceError>> {
        let dir = self.reference.as_ref()?;
        let path = dir.join(rel);
        Some(
            std::fs::read_to_string(&path)
                .map_err(|e| ReferenceError(format!("cannot read {}: {e}", path.display()))),
        )
    }
}

/// The message of a row skipped for want of reference data.
pub const NO_REFERENCE: &str = "reference data absent (--reference)";

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Whether the long campaigns were left out.
    pub quick: bool,
    /// The comparisons in report order.
    pub comparisons: Vec<Comparison>,
}

/// Run every comparison (the long ones unless `ctx.quick`).
pub fn run(ctx: &Context) -> Report {
    if !ctx.quick {
        wear::prefetch(ctx);
    }
    let comparisons = vec![
        en15302::compare(ctx),
        contact::kalker_1982(ctx),
        contact::contact_fastsim(ctx),
        mbench::compare(ctx),
        statics::two_point(),
        statics::steady_curving(),
        wear::regional_laws(ctx),
        wear::curved_laws(ctx),
        wear::step_convergence(ctx),
        wear::grid_convergence(ctx),
    ];
    Report {
        quick: ctx.quick,
        comparisons,
    }
}

/// Count of rows by status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Counts {
    /// Within the tolerance.
    pub pass: usize,
    /// Outside it.
    pub fail: usize,
    /// Outside it, within a named bound ([`Status::Deviates`]).
    pub deviates: usize,
    /// Not run.
    pub not_run: usize,
}

/// Count of rows by status.
pub fn counts(rows: &[&Row]) -> Counts {
    let n = |s| rows.iter().filter(|r| r.status == s).count();
    Counts {
        pass: n(Status::Pass),
        fail: n(Status::Fail),
        deviates: n(Status::Deviates),
        not_run: n(Status::NotRun),
    }
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

impl Report {
    /// Every row, in report order.
    pub fn rows(&self) -> Vec<&Row> {
        self.comparisons.iter().flat_map(|c| &c.rows).collect()
    }

    /// The command that writes this report (named at the top of the file).
    pub fn command(&self, out: &str) -> String {
        if self.quick {
            format!("railwear validate --quick --out {out}")
        } else {
            format!("railwear validate --out {out}")
        }
    }

    /// `VALIDATION.md`: summary, then one section per comparison (table and figure).
    pub fn to_markdown(&self, out: &str) -> String {
        let rows = self.rows();
        let k = counts(&rows);
        let mut s = String::new();
        let _ = writeln!(s, "# Validation\n");
        let _ = writeln!(
            s,
            "Written by `{}` from the repository root (reference data in `../shared/reference`); \
             do not edit by hand. `tests/validate.rs` runs `--quick` and fails when a row's \
             pass/fail differs from this file's `validation.json` (the long rows excepted, which \
             `--quick` lists as not run).\n",
            self.command(out)
        );
        let _ = writeln!(
            s,
            "**{} pass, {} fail, {} deviate, {} not run** of {} rows. A row that deviates is \
             outside its tolerance and within the bound its note names, with the reason.\n",
            k.pass,
            k.fail,
            k.deviates,
            k.not_run,
            rows.len()
        );
        let _ = writeln!(
            s,
            "| comparison | rows | pass | fail | deviate | not run |\n|---|---|---|---|---|---|"
        );
        for c in &self.comparisons {
            let r: Vec<&Row> = c.rows.iter().collect();
            let k = counts(&r);
            let _ = writeln!(
                s,
                "| [{}](#{}) | {} | {} | {} | {} | {} |",
                c.title,
                c.id,
                r.len(),
                k.pass,
                k.fail,
                k.deviates,
                k.not_run
            );
        }
        s.push('\n');
        for c in &self.comparisons {
            let _ = writeln!(
                s,
                "<a id=\"{}\"></a>\n## {}\n\n{}\n",
                c.id, c.title, c.description
            );
            let _ = writeln!(
                s,
                "| what | railwear | reference | source | tolerance | tolerance from | result |\n|---|---|---|---|---|---|---|"
            );
            for r in &c.rows {
                let result = if r.note.is_empty() {
                    r.status.word().to_string()
                } else {
                    format!("{} ({})", r.status.word(), r.note)
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    cell(&r.what),
                    cell(&r.railwear),
                    cell(&r.reference),
                    cell(&r.source),
                    cell(&r.tolerance),
                    cell(&r.tolerance_source),
                    cell(&result)
                );
            }
            for fig in &c.figures {
                let _ = writeln!(s, "\n![{}](validation/{}.svg)", fig.title, fig.name);
            }
            s.push('\n');
        }
        s
    }

    /// `validation.json`: the rows of every comparison.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("the report serialises");
        s.push('\n');
        s
    }

    /// Write `VALIDATION.md` and `validation.json` into `dir` and the figures into
    /// `dir/validation/` (created if missing). `out` is how the folder is named at the top of
    /// the markdown.
    pub fn write(&self, dir: &Path, out: &str) -> std::io::Result<()> {
        let figures = dir.join("validation");
        std::fs::create_dir_all(&figures)?;
        std::fs::write(dir.join("VALIDATION.md"), self.to_markdown(out))?;
        std::fs::write(dir.join("validation.json"), self.to_json())?;
        for c in &self.comparisons {
            for f in &c.figures {
                std::fs::write(figures.join(format!("{}.svg", f.name)), f.to_svg())?;
            }
        }
        Ok(())
    }
}

/// Format with `d` decimals; a value that rounds to zero prints without a sign.
pub(crate) fn f(v: f64, d: usize) -> String {
    let s = format!("{v:.d$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}
