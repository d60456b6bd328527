//! Calibrating `wear.scale` and `wear.flange_scale` together: synthetic truth, on the CLI and on
//! the workers, with a SIGKILL.
//!
//! Records are made from a campaign run at a known `wear.scale` 2 and `wear.flange_scale` 0.5
//! (the truth), with Gaussian noise of the stated uncertainty (`Metric::default_sigma_mm`):
//! Sd, Sh, qR, rolling radius and hollow of both wheels at six distances. The flange (outer
//! wheel: Sd, qR) wears as scale × flange scale, the tread (inner wheel: hollow, rolling radius)
//! as scale alone, so the two are identifiable. The calibration from (1, 1) must end within
//! its cap of campaigns with both scales and the truth's re-profiling distance inside their
//! intervals. The same request on a `railwear serve` killed with SIGKILL mid-search, restarted
//! on its database, must end with the CLI's result value for value (the search is a function of
//! its finished trials, and each trial resumes from its checkpoint).

mod service_support;
mod synthetic;

use std::process::Command;
use std::time::{Duration, Instant};

use railwear::campaign::History;
use railwear::measure::search::MAX_RUNS;
use railwear::measure::{Metric, Side, predicted};
use serde_json::{Value, json};
use service_support as support;
use synthetic::{Normal, truth_history};

const TRUE_SCALE: f64 = 2.0;
const TRUE_FLANGE: f64 = 0.5;

/// R = −600 m with balanced cant: the outer wheel's flange wears to the qR limit in about 65
/// updates of 1 mm (a 15 × 15 wear grid), while the inner wheel's tread hollows.
fn spec(scale: f64, flange: f64, distance_m: f64) -> Value {
    json!({
        "distance_m": distance_m,
        "rig": {"kind": "track", "curve_radius_m": -600.0, "cant_mm": 120.0},
        "speed_m_s": 22.0,
        "wear": {"scale": scale, "flange_scale": flange, "max_depth_per_step_mm": 1.0},
        "contact": {"fastsim_grid": [15, 15]},
        "simulation": {"time_per_step_s": 0.3, "settle_s": 1.5, "sample_dt_s": 0.01, "max_steps": 200}
    })
}

fn truth() -> History {
    truth_history(&serde_json::from_value(spec(TRUE_SCALE, TRUE_FLANGE, 1e8)).unwrap())
}

const METRICS: [Metric; 5] = [
    Metric::SdMm,
    Metric::ShMm,
    Metric::QrMm,
    Metric::RollingRadiusMm,
    Metric::HollowMm,
];

/// Both wheels at six distances up to 90 % of the truth's re-profiling, every metric with
/// noise of its σ: as JSON records and as the shop's CSV (the same numbers, printed exactly).
fn records(h: &History) -> (Vec<Value>, String) {
    let d_lim = h.limit.unwrap().distance_m;
    let mut rng = Normal(2024);
    let mut recs = Vec::new();
    let mut csv = String::from("distance_m,side,sd_mm,sh_mm,qr_mm,rolling_radius_mm,hollow_mm\n");
    for i in 1..=6 {
        let d = d_lim * 0.15 * i as f64;
        for side in [Side::Left, Side::Right] {
            let v: Vec<f64> = METRICS
                .iter()
                .map(|&m| predicted(h, side, m, d).unwrap() + m.default_sigma_mm() * rng.next())
                .collect();
            recs.push(
                json!({"distance_m": d, "side": side.as_str(), "sd_mm": v[0], "sh_mm": v[1],
                             "qr_mm": v[2], "rolling_radius_mm": v[3], "hollow_mm": v[4]}),
            );
            csv.push_str(&format!(
                "{d},{},{},{},{},{},{}\n",
                side.as_str(),
                v[0],
                v[1],
                v[2],
                v[3],
                v[4]
            ));
        }
    }
    (recs, csv)
}

fn interval(p: &Value) -> (f64, f64, f64) {
    (
        p["value"].as_f64().unwrap(),
        p["interval"][0].as_f64().unwrap(),
        p["interval"][1].as_f64().unwrap(),
    )
}

/// The fit's part of a result (what must not depend on where or how it ran).
fn result_of(v: &Value) -> Value {
    json!({
        "parameters": v["parameters"], "residuals": v["residuals"], "reprofile": v["reprofile"],
        "runs": v["runs"], "n": v["n"], "weighted_ssq": v["weighted_ssq"], "converged": v["converged"],
    })
}

async fn get(c: &reqwest::Client, srv: &support::Server, path: &str) -> Value {
    support::get_json(c, &srv.url(path)).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_scales_recover_the_truth_on_the_cli_and_on_workers_killed_mid_search() {
    let h = truth();
    let d_lim = h.limit.unwrap().distance_m;
    let (recs, csv) = records(&h);
    let dir = support::temp_dir("calibration-search");
    let base = spec(1.0, 1.0, 1000.0);
    std::fs::write(dir.join("base.json"), base.to_string()).unwrap();
    std::fs::write(dir.join("shop.csv"), &csv).unwrap();
    let params = [("wear.scale", 0.05, 20.0), ("wear.flange_scale", 0.1, 10.0)];

    // The CLI, in a child process while the workers run the same request (two cores, both used).
    let cli_run = Command::new(env!("CARGO_BIN_EXE_railwear"))
        .arg("calibrate")
        .arg(dir.join("base.json"))
        .arg("--measurements")
        .arg(dir.join("shop.csv"))
        .args(
            params
                .iter()
                .flat_map(|(p, lo, hi)| ["--param".to_string(), format!("{p}={lo}..{hi}")]),
        )
        .args(["--format", "json", "--out"])
        .arg(dir.join("cli"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();

    // The workers, killed once a trial past the simplex is running.
    let body = json!({
        "name": "two scales",
        "base": base,
        "measurements": {"records": recs},
        "parameters": params.iter().map(|(p, lo, hi)| json!({"path": p, "min": lo, "max": hi})).collect::<Vec<_>>(),
    });
    let client = reqwest::Client::new();
    let db = dir.join("service.sqlite");
    let flags = ["--workers", "2", "--lease-secs", "1"];
    let mut srv = support::Server::start_with_runner(&db, "campaign", &flags);
    let r = client
        .post(srv.url("/calibrations"))
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let v: Value = r.json().await.unwrap();
    let id = v["id"].as_i64().unwrap();
    assert_eq!(
        v["campaign_ids"].as_array().unwrap().len(),
        2,
        "the simplex, queued at once: {v}"
    );
    let t0 = Instant::now();
    let victim = loop {
        let v = get(&client, &srv, &format!("/calibrations/{id}")).await;
        let ids: Vec<i64> = v["campaign_ids"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_i64().unwrap())
            .collect();
        if ids.len() >= 3 {
            let last = *ids.last().unwrap();
            let camp = get(&client, &srv, &format!("/campaigns/{last}")).await;
            if camp["status"] == "running" && camp["last_step"].as_i64().unwrap_or(-1) >= 2 {
                break last;
            }
        }
        assert!(t0.elapsed() < Duration::from_secs(600), "no third trial: {v}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    srv.kill();
    let srv = support::Server::start_with_runner(&db, "campaign", &flags);
    let t0 = Instant::now();
    let v = loop {
        let v = get(&client, &srv, &format!("/calibrations/{id}")).await;
        if matches!(v["status"].as_str(), Some("succeeded" | "failed" | "cancelled")) {
            break v;
        }
        assert!(t0.elapsed() < Duration::from_secs(900), "calibration {id}: {v}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert_eq!(v["status"], "succeeded", "{v}");
    assert_eq!(v["max_runs"], MAX_RUNS);
    let camp = get(&client, &srv, &format!("/campaigns/{victim}")).await;
    assert!(
        camp["attempts"].as_i64().unwrap() >= 2,
        "the trial was resumed: {camp}"
    );
    // The CLI's result.
    let out = cli_run.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "calibrate failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    println!("{}", result_of(&cli));
    let runs = cli["runs"].as_u64().unwrap() as usize;
    assert!(runs <= MAX_RUNS, "{runs} campaigns: {cli}");
    assert_eq!(cli["converged"], true, "{cli}");
    let trials: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cli/trials.json")).unwrap()).unwrap();
    assert_eq!(trials.len(), runs, "one folder per campaign");
    assert_eq!(cli["parameters"][0]["path"], "wear.scale", "the request's order");
    let (c, c_lo, c_hi) = interval(&cli["parameters"][0]);
    let (f, f_lo, f_hi) = interval(&cli["parameters"][1]);
    assert!(
        c_lo <= TRUE_SCALE && TRUE_SCALE <= c_hi,
        "scale {c} in [{c_lo}, {c_hi}]: {cli}"
    );
    assert!(
        f_lo <= TRUE_FLANGE && TRUE_FLANGE <= f_hi,
        "flange scale {f} in [{f_lo}, {f_hi}]: {cli}"
    );
    // The records settle both: each interval well inside its range (20 / 0.05 = 400 and
    // 10 / 0.1 = 100): the scale's within a ratio of 1.7 (about ±25 % around its value, what
    // σ-size noise on 60 records and the 4 % trial lattice leave), the flange scale's of 4.
    assert!(c_hi / c_lo < 1.7, "scale interval [{c_lo}, {c_hi}]");
    assert!(f_hi / f_lo < 4.0, "flange-scale interval [{f_lo}, {f_hi}]");
    let rp = &cli["reprofile"];
    let (r_lo, r_hi) = (
        rp["interval_m"][0].as_f64().unwrap(),
        rp["interval_m"][1].as_f64().unwrap(),
    );
    assert!(
        r_lo <= d_lim && d_lim <= r_hi,
        "re-profiling {d_lim} m in [{r_lo}, {r_hi}]"
    );
    // The calibrated spec carries both fitted values.
    let calibrated: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cli/calibrated-spec.json")).unwrap())
            .unwrap();
    assert_eq!(calibrated["wear"]["scale"].as_f64().unwrap(), c);
    assert_eq!(calibrated["wear"]["flange_scale"].as_f64().unwrap(), f);

    assert_eq!(
        v["campaign_ids"].as_array().unwrap().len(),
        runs,
        "no trial queued twice: {v}"
    );
    assert_eq!(
        result_of(&v),
        result_of(&cli),
        "the workers' result, value for value, is the CLI's"
    );
    let s = get(&client, &srv, &format!("/calibrations/{id}/spec")).await;
    assert_eq!(s["wear"]["flange_scale"].as_f64().unwrap(), f);
    let l = get(&client, &srv, "/calibrations").await;
    assert_eq!(l["calibrations"][0]["status"], "succeeded");
}
