//! Campaigns side by side on this machine, each on its own share of the cores.
//!
//! `railwear sweep --jobs N` and a calibration's parallel trials run up to N campaigns at once.
//! Each of the N slots has a rayon pool of its own, ⌈CPUs / N⌉ threads, as the service's worker
//! slots do: a slot waiting in `join` steals only its own campaign's tasks, so one campaign's
//! time does not depend on what the others run. A campaign's outputs do not depend on its pool's
//! size (`the_outputs_do_not_depend_on_the_threads` in src/campaign/run.rs).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::CliError;

/// `f(k)` for every k in 0..n, at most `jobs` at once, in the order of k as slots come free;
/// the results in the order of k. A panic in `f` is an error naming its k.
pub fn on_slots<R: Send>(n: usize, jobs: usize, f: impl Fn(usize) -> R + Sync) -> Result<Vec<R>, CliError> {
    let jobs = jobs.clamp(1, n.max(1));
    let cpus = std::thread::available_parallelism().map_or(1, |c| c.get());
    let per_slot = cpus.div_ceil(jobs);
    let pools = (0..jobs)
        .map(|slot| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(per_slot)
                .thread_name(move |i| format!("railwear-slot{slot}-{i}"))
                .build()
                .map_err(|e| CliError {
                    message: format!("cannot start {per_slot} threads for slot {slot}: {e}"),
                    code: 1,
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let next = AtomicUsize::new(0);
    let out: Vec<Mutex<Option<std::thread::Result<R>>>> = (0..n).map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for pool in &pools {
            let (next, out, f) = (&next, &out, &f);
            scope.spawn(move || {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= n {
                        break;
                    }
                    let r = catch_unwind(AssertUnwindSafe(|| pool.install(|| f(k))));
                    *out[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                }
            });
        }
    });
    out.into_iter()
        .enumerate()
        .map(|(k, m)| match m.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(Ok(r)) => Ok(r),
            _ => Err(CliError {
                message: format!("campaign {k} of {n} panicked"),
                code: 1,
            }),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_runs_once_in_order_on_its_slots_own_pool() {
        // Two slots on any machine: each runs on a pool of ⌈CPUs / 2⌉ threads of its own, and
        // the results come back in the items' order.
        let cpus = std::thread::available_parallelism().map_or(1, |c| c.get());
        let got = on_slots(7, 2, |k| {
            (
                k,
                rayon::current_num_threads(),
                std::thread::current().name().map(String::from),
            )
        })
        .unwrap();
        assert_eq!(
            got.iter().map(|g| g.0).collect::<Vec<_>>(),
            (0..7).collect::<Vec<_>>()
        );
        for (_, threads, name) in &got {
            assert_eq!(*threads, cpus.div_ceil(2));
            assert!(
                name.as_deref().is_some_and(|n| n.starts_with("railwear-slot")),
                "{name:?}"
            );
        }
    }

    #[test]
    fn a_panic_is_an_error_naming_its_item() {
        let r = on_slots(3, 3, |k| if k == 1 { panic!("boom") } else { k });
        let e = r.expect_err("the panic is an error");
        assert_eq!(e.message, "campaign 1 of 3 panicked");
    }
}
