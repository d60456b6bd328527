//! `railwear validate --quick`: the committed report (docs/VALIDATION.md, docs/validation.json,
//! figures in docs/validation/) is what a fresh run gives. The committed report is the full
//! run (`railwear validate --out docs`, its long campaigns included); a quick run must give the
//! same status for every row it runs, and list the long ones as not run. A physics change that
//! turns a row from pass to fail (or back), adds or removes a row, fails here until the report
//! is regenerated with the command named at its top.

mod common;

use std::collections::BTreeMap;

use railwear::validate::{self, Context, Status};

const COMMITTED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs");

/// Row id → status of a `validation.json`.
fn statuses(json: &str) -> BTreeMap<String, String> {
    let v: serde_json::Value = serde_json::from_str(json).expect("validation.json parses");
    v["comparisons"]
        .as_array()
        .expect("comparisons")
        .iter()
        .flat_map(|c| c["rows"].as_array().expect("rows").iter())
        .map(|r| {
            (
                r["id"].as_str().unwrap().to_string(),
                r["status"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

/// The binary writes the report and its figures, exits 0 (no row fails in the quick set), and
/// every row's pass/fail equals the committed report's.
#[test]
fn the_committed_report_matches_a_fresh_quick_run() {
    let Some(reference) = common::reference_dir() else {
        return;
    };
    let out = std::env::temp_dir().join(format!("railwear-validate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (code, stdout, stderr) = common::run_cli(&[
        "validate",
        "--quick",
        "--out",
        out.to_str().unwrap(),
        "--reference",
        reference.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let fresh = std::fs::read_to_string(out.join("validation.json")).unwrap();
    let committed = std::fs::read_to_string(format!("{COMMITTED}/validation.json")).unwrap();
    let (a, b) = (statuses(&fresh), statuses(&committed));
    let full = committed.contains("\"quick\": false");
    let differ: Vec<String> = a
        .keys()
        .chain(b.keys())
        .filter(|k| {
            let long = a.get(*k).is_some_and(|s| s == "not_run") && b.get(*k).is_some_and(|s| s != "not_run");
            a.get(*k) != b.get(*k) && !(full && long)
        })
        .map(|k| format!("{k}: fresh {:?}, committed {:?}", a.get(k), b.get(k)))
        .collect();
    assert!(
        differ.is_empty(),
        "docs/VALIDATION.md is stale (run `railwear validate --out docs` from the repository root): {differ:#?}"
    );
    assert!(a.values().all(|s| s != "fail"), "{stdout}");
    // The committed markdown names the command that writes it and links a figure per comparison
    // that ran; a figure of a comparison the quick run leaves out is only in the committed one.
    let md = std::fs::read_to_string(format!("{COMMITTED}/VALIDATION.md")).unwrap();
    let command = if full {
        "`railwear validate --out docs`"
    } else {
        "`railwear validate --quick --out docs`"
    };
    assert!(md.contains(command), "the report names {command}");
    let fresh_md = std::fs::read_to_string(out.join("VALIDATION.md")).unwrap();
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = line.rsplit_once('(').unwrap().1.trim_end_matches(')');
        assert!(
            std::path::Path::new(COMMITTED).join(file).is_file(),
            "committed report lacks {file}"
        );
        if fresh_md.contains(line) {
            assert!(out.join(file).is_file(), "fresh run lacks {file}");
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The long comparisons are listed, not silently dropped, when --quick leaves them out; and a
/// missing reference folder skips its rows rather than failing them.
#[test]
fn quick_lists_the_long_rows_and_absent_reference_skips() {
    let ctx = Context::new(std::path::Path::new("/nonexistent/reference"), true, false).unwrap();
    let rep = validate::run(&ctx);
    let rows = rep.rows();
    for id in [
        "regional_wear/kth_max_depth",
        "step_convergence/depth_0.1",
        "grid_convergence/grid_81x25",
        "curved_wear/kth_reprofile",
        "en15302/tan_gamma_e_3mm",
    ] {
        let r = rows
            .iter()
            .find(|r| r.id == id)
            .unwrap_or_else(|| panic!("row {id}"));
        assert_eq!(r.status, Status::NotRun, "{id}");
        assert!(!r.note.is_empty());
    }
    // Rows with no reference files (hand statics, Kalker's quoted cases) still run.
    assert!(
        rows.iter()
            .any(|r| r.id == "two_point/n2" && r.status == Status::Pass)
    );
    assert!(
        rows.iter()
            .any(|r| r.id == "kalker1982/case3_tx" && r.status == Status::Pass)
    );
    assert!(Context::new(std::path::Path::new("/nonexistent/reference"), true, true).is_err());
}

/// `GET /validation` serves the committed report as markdown, without a token.
#[tokio::test]
async fn the_service_serves_the_committed_report() {
    let base = common::serve_app().await;
    let r = reqwest::get(format!("{base}/validation")).await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(
        r.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/markdown")
    );
    let text = r.text().await.unwrap();
    let md = std::fs::read_to_string(format!("{COMMITTED}/VALIDATION.md")).unwrap();
    assert_eq!(text, md);
}
