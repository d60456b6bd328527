//! Worker slots with pools of their own: a campaign's outputs do not depend on how many slots
//! share the machine.
//!
//! Each slot runs its campaign on its own rayon pool of ⌈CPUs / slots⌉ threads, so on a
//! machine of two or more CPUs `--workers 1` runs a campaign on several threads and
//! `--workers 2` on one each (the servers' logs say so). The curved-line example's first three
//! updates, run by a one-slot server and twice at once by a two-slot server, must give the
//! same history and profiles byte for byte (the campaign is a pure function of its spec;
//! `the_outputs_do_not_depend_on_the_threads` in src/campaign/run.rs checks the same for the
//! campaign alone).

mod service_support;

use std::time::Duration;

use serde_json::Value;
use service_support as support;
use support::{Server, campaign_documents, submit, temp_dir, wait_end};

const STEPS: i64 = 3;
const TIMEOUT: Duration = Duration::from_secs(600);

fn spec() -> Value {
    let mut v: Value = serde_json::from_str(include_str!("../examples/curved-line-100000km.json")).unwrap();
    v["simulation"]["max_steps"] = STEPS.into();
    v
}

/// The thread count each slot's pool was started with, from the server's log line.
fn threads_per_slot(srv: &Server) -> usize {
    let log = srv.log.lock().unwrap();
    let line = log
        .iter()
        .find(|l| l.contains("worker slots"))
        .unwrap_or_else(|| panic!("no 'worker slots' line in the log: {log:?}"));
    let tail = &line[line.find("worker slots").unwrap()..];
    tail.split(|c: char| !c.is_ascii_digit())
        .find(|s| !s.is_empty())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no thread count in {line:?}"))
}

async fn finished(c: &reqwest::Client, srv: &Server, id: i64) -> Vec<String> {
    let v = wait_end(c, &srv.base, id, TIMEOUT).await;
    assert_eq!(v["status"], "succeeded", "{v}");
    assert_eq!(v["end_reason"], "max_steps", "{v}");
    campaign_documents(c, &srv.base, id, STEPS).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_is_the_same_on_one_slot_and_beside_another() {
    let dir = temp_dir("fair_slots");
    let c = reqwest::Client::new();
    let spec = spec();

    let one = Server::start_with_runner(&dir.join("one.sqlite"), "campaign", &["--workers", "1"]);
    let id = submit(&c, &one.base, &spec).await;
    let alone = finished(&c, &one, id).await;
    let threads_alone = threads_per_slot(&one);
    drop(one);

    let two = Server::start_with_runner(&dir.join("two.sqlite"), "campaign", &["--workers", "2"]);
    let a = submit(&c, &two.base, &spec).await;
    let b = submit(&c, &two.base, &spec).await;
    let side_by_side = [finished(&c, &two, a).await, finished(&c, &two, b).await];
    let threads_shared = threads_per_slot(&two);

    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert_eq!(threads_alone, cpus, "one slot has the whole machine");
    assert_eq!(threads_shared, cpus.div_ceil(2), "two slots share it");
    for (k, docs) in side_by_side.iter().enumerate() {
        assert_eq!(docs.len(), alone.len());
        for (j, (got, want)) in docs.iter().zip(&alone).enumerate() {
            assert!(
                got == want,
                "campaign {k} of the two-slot server: document {j} differs from the one-slot run"
            );
        }
    }
}
