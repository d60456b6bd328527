//! The dry curved-line example as shipped, run to its re-profiling limit: it records 0.2 s per
//! condition and update, and must give the answer of the 0.5 s window it was measured against.
//!
//! Reference (docs/campaigns.md, "The recorded window"; the same spec with
//! `simulation.time_per_step_s` 0.5, one thread, measured 2026-12-25): the qR limit at
//! 14 555 km; in the first 10 000 km the left / right wheels lose 2.79 / 2.94 mm of Sd and
//! 2.76 / 2.90 mm of qR. Issue 26 asks for the limit distance within ±4 % of 14 793 km (the
//! spread of the numerics measured when the issue was filed), and `railwear validate` holds the
//! numerics' comparisons to 5 % (the update chain's reproducibility rounded up,
//! docs/campaigns.md). A window that biased the wear (the bogie's drift after each profile
//! change weighing more in a shorter window) would move these by more.

use std::sync::atomic::AtomicBool;

use railwear::campaign::{CampaignSpec, Control, EndStatus, LimitName, run};

const DRY: &str = include_str!("../examples/curved-line-100000km.json");

/// Sd and qR of the left and right wheels at one update, mm.
struct Measures {
    sd: [f64; 2],
    qr: [f64; 2],
}

#[test]
fn the_curved_line_keeps_its_answer_at_the_shipped_window() {
    let spec: CampaignSpec = serde_json::from_str(DRY).unwrap();
    assert_eq!(
        spec.simulation.time_per_step_s, 0.2,
        "the window this test was measured for"
    );
    let cancel = AtomicBool::new(false);
    let mut first: Option<Measures> = None;
    let mut at_10k: Option<Measures> = None;
    let end = run(
        &spec,
        None,
        &mut |s| {
            let w = &s.metrics.wheels;
            let now = Measures {
                // NaN where a measure is missing: the comparisons below then fail.
                sd: [w.left.sd_mm, w.right.sd_mm].map(|v| v.unwrap_or(f64::NAN)),
                qr: [w.left.qr_mm, w.right.qr_mm].map(|v| v.unwrap_or(f64::NAN)),
            };
            if first.is_none() {
                first = Some(now);
            } else if s.distance_m <= 1e7 {
                at_10k = Some(now);
            }
            Control::Continue
        },
        &cancel,
    )
    .expect("the example runs");
    assert_eq!(end.status, EndStatus::Limit, "{end:?}");
    let limit = end.limit.expect("a limit crossed");
    assert_eq!(limit.name, LimitName::QrMinMm, "{limit:?}");
    let km = limit.distance_m / 1e3;
    for (reference, what) in [(14_793.0, "issue 26's band"), (14_555.0, "the 0.5 s window")] {
        let rel = km / reference - 1.0;
        assert!(
            rel.abs() <= 0.04,
            "re-profiling at {km:.0} km, {rel:+.3} against {what}"
        );
    }
    let (new, worn) = (first.unwrap(), at_10k.expect("an update within 10 000 km"));
    for (i, side) in ["left", "right"].into_iter().enumerate() {
        for (lost, reference, what) in [
            (new.sd[i] - worn.sd[i], [2.79, 2.94][i], "Sd"),
            (new.qr[i] - worn.qr[i], [2.76, 2.90][i], "qR"),
        ] {
            let rel = lost / reference - 1.0;
            assert!(
                rel.abs() <= 0.05,
                "{side} {what} lost in 10 000 km: {lost:.3} mm, {rel:+.3} against the 0.5 s window's {reference} mm"
            );
        }
    }
}
