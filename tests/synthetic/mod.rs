//! Synthetic wheel-shop records for the calibration tests: a campaign's history at a known
//! truth, and a deterministic noise source.
#![allow(dead_code)]

use std::sync::atomic::AtomicBool;

use railwear::campaign::{CampaignSpec, Control, History, run};

/// The whole history of `spec` run to its end (every step's metrics and the limit it crossed),
/// panicking unless it ends at a limit.
pub fn truth_history(spec: &CampaignSpec) -> History {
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
    .expect("the truth runs");
    h.limit = end.limit;
    assert!(h.limit.is_some(), "the truth ends at a limit: {:?}", end.status);
    h
}

/// A deterministic standard normal sequence (a 64-bit LCG, Knuth's MMIX constants, and the
/// Box–Muller transform).
pub struct Normal(pub u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// The next sample of N(0, 1).
    pub fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}
