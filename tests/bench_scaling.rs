//! Benchmark (ignored by default): a sweep of N real campaigns (the physics runner) drained by 1
//! and 2 `--role worker` processes (`--workers 1` each) on one PostgreSQL server, beside one
//! member run in this process on the same machine. Prints the drain's wall time, N/W times the
//! in-process campaign, and the overhead per campaign: (drain − N/W · campaign) / (N/W), what
//! the queue, the step commits and the history writes add to each campaign. The in-process
//! campaign runs on the threads one worker process has to itself: all cores for one process,
//! one core each for two on a 2-core machine (a rayon pool of ⌈cores / W⌉ threads). Needs
//! `RAILWEAR_TEST_POSTGRES_URL` (prints SKIPPED without).
//!
//!     RAILWEAR_TEST_POSTGRES_URL=postgres://… cargo test --release --test bench_scaling -- --ignored --nocapture
//!
//! `RAILWEAR_BENCH_MEMBERS` (default 8) changes N. The members are the R = −600 m curve of
//! tests/calibration_scale.rs (balanced cant, 0.5 mm per update, a 25 × 25 wear grid) run
//! to its first limit, differing in `wear.scale` (1.00, 1.01, …) so that each is its own campaign.

#[path = "service_support/mod.rs"]
mod support;

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use serde_json::json;
use support::*;

fn member(scale: f64) -> serde_json::Value {
    json!({
        "distance_m": 1e8,
        "rig": {"kind": "track", "curve_radius_m": -600.0, "cant_mm": 120.0},
        "speed_m_s": 22.0,
        "wear": {"scale": scale, "max_depth_per_step_mm": 0.5},
        "contact": {"fastsim_grid": [25, 25]},
        "simulation": {"time_per_step_s": 0.3, "settle_s": 1.5, "sample_dt_s": 0.01, "max_steps": 200}
    })
}

/// One member in this process on a rayon pool of `threads`, s.
fn in_process(threads: usize) -> f64 {
    let spec: railwear::campaign::spec::CampaignSpec = serde_json::from_value(member(1.0)).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let t = Instant::now();
    pool.install(|| {
        railwear::campaign::run(
            &spec,
            None,
            &mut |_| railwear::campaign::Control::Continue,
            &AtomicBool::new(false),
        )
        .unwrap()
    });
    t.elapsed().as_secs_f64()
}

/// The sweep drained by `workers` processes started before it is submitted: from the submission
/// to the last member's end, s.
async fn drain(workers: usize, n: usize) -> Option<f64> {
    let url = postgres_db(&format!("scaling_{workers}")).await?;
    let c = reqwest::Client::new();
    let api = Server::start_with_runner(std::path::Path::new(&url), "campaign", &["--role", "api"]);
    let procs: Vec<Server> = (0..workers)
        .map(|_| {
            Server::start_with_runner(
                std::path::Path::new(&url),
                "campaign",
                &["--role", "worker", "--workers", "1"],
            )
        })
        .collect();
    let values: Vec<f64> = (0..n).map(|k| 1.0 + 0.01 * k as f64).collect();
    let t0 = Instant::now();
    let r = c
        .post(api.url("/sweeps"))
        .json(&json!({"name": "scaling", "base": member(1.0), "vary": [{"path": "wear.scale", "values": values}]}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202, "{}", r.text().await.unwrap());
    let sid = r.json::<serde_json::Value>().await.unwrap()["id"]
        .as_i64()
        .unwrap();
    loop {
        let s = get_json(&c, &api.url(&format!("/sweeps/{sid}"))).await;
        let members = s["members"].as_array().unwrap();
        assert!(
            members.iter().all(|m| m["status"] != "failed"),
            "a member failed: {s}"
        );
        if members.iter().all(|m| m["status"] == "succeeded") {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(1800), "not drained: {s}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let secs = t0.elapsed().as_secs_f64();
    drop(procs);
    drop(api);
    Some(secs)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "benchmark: run with --ignored --nocapture"]
async fn a_sweep_drained_by_1_and_2_worker_processes() {
    let n: usize = std::env::var("RAILWEAR_BENCH_MEMBERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(8);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut rows = Vec::new();
    for workers in [1, 2] {
        let threads = cores.div_ceil(workers).max(1);
        let one = tokio::task::spawn_blocking(move || in_process(threads))
            .await
            .unwrap();
        eprintln!("one campaign in-process on {threads} thread(s): {one:.2} s");
        let Some(secs) = drain(workers, n).await else {
            return;
        };
        let per = n as f64 / workers as f64;
        let overhead = (secs - per * one) / per;
        eprintln!(
            "workers {workers}: {n} members in {secs:.1} s; N/W × campaign = {:.1} s; overhead {overhead:.2} s per campaign",
            per * one
        );
        rows.push((workers, secs, per * one, overhead));
    }
    eprintln!("| worker processes | {n} members, wall | N/W × one campaign | overhead per campaign |");
    eprintln!("|---|---|---|---|");
    for (w, secs, ideal, o) in rows {
        eprintln!("| {w} | {secs:.1} s | {ideal:.1} s | {o:+.2} s |");
    }
}
