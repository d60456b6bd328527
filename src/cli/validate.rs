//! `railwear validate`: run every comparison with published data and write `VALIDATION.md`,
//! `validation.json` and one SVG per figure into `--out` (see [`crate::validate`]).
//!
//! Exit code: 0 when no row fails, 1 when one does (after writing the report, which names the
//! failing rows), 2 for bad flags or missing reference data with
//! `RAILWEAR_REQUIRE_REFERENCE=1`. A failing comparison is a finding, not a crash, but a script
//! or CI job running the command must be able to see it without parsing the report.

use std::path::PathBuf;

use super::CliError;
use crate::validate::{self, Context, Status};

/// Flags of `railwear validate`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Leave out the long wear campaigns (their rows are listed as not run).
    #[arg(long)]
    pub quick: bool,
    /// Folder to write VALIDATION.md, validation.json and the SVG figures into.
    #[arg(long, default_value = "validation")]
    pub out: PathBuf,
    /// The reference-data folder (the shared `reference/` beside the repository).
    #[arg(long, default_value = "../shared/reference")]
    pub reference: PathBuf,
}

/// Run the validation and write the report.
pub fn run_validate(args: ValidateArgs) -> Result<(), CliError> {
    let require = std::env::var("RAILWEAR_REQUIRE_REFERENCE").is_ok_and(|v| v == "1");
    let ctx = Context::new(&args.reference, args.quick, require).map_err(|e| CliError {
        message: e.0,
        code: 2,
    })?;
    if ctx.reference.is_none() {
        eprintln!(
            "warning: reference data {} not found: its comparisons are not run (set RAILWEAR_REQUIRE_REFERENCE=1 to fail instead)",
            args.reference.display()
        );
    }
    let report = validate::run(&ctx);
    let out = args.out.to_string_lossy().into_owned();
    report.write(&args.out, &out).map_err(|e| CliError {
        message: format!("--out: cannot write {}: {e}", args.out.display()),
        code: 1,
    })?;
    let rows = report.rows();
    let k = validate::counts(&rows);
    let f = k.fail;
    println!(
        "{} pass, {f} fail, {} deviate, {} not run of {} rows; report in {}",
        k.pass,
        k.deviates,
        k.not_run,
        rows.len(),
        args.out.join("VALIDATION.md").display()
    );
    for r in rows.iter().filter(|r| r.status == Status::Fail) {
        println!(
            "FAIL {}: railwear {} vs {} (tolerance {})",
            r.id, r.railwear, r.reference, r.tolerance
        );
    }
    if f > 0 {
        return Err(CliError {
            message: format!("{f} validation row(s) fail"),
            code: 1,
        });
    }
    Ok(())
}
