//! Wear of one 81×81 FASTSIM patch: `PatchWear::compute` + `WearAccumulator::add_patch`
//! (the campaign loop does this ~2 × time samples per step). Target: a few µs. And the
//! campaign's `add_patch_spread` (the strips on the cells, convolved with a Hann kernel), twice
//! per patch and sample.
//! And one profile update (`apply_wear`, once per profile per step) with and without the mate's
//! tool closing (`UpdateOptions::tool_radius_mm`, UIC60's 13 mm): on a tread band it can cut
//! (the placements are tested, nothing moves) and on a narrow flank band it cannot (lifted and
//! worn as a layer, up to four rounds). Target: well under the ≈ 1.7 s of dynamics per update.

use criterion::{Criterion, criterion_group, criterion_main};
use railwear::contact::{Fastsim, FastsimInput, Grid, TractionBound};
use railwear::profile::builtin::builtin;
use railwear::wear::{
    Brr, Kth, LateralSense, PatchWear, UpdateOptions, Usfd, WearAccumulator, WearModel, apply_wear,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let inp = FastsimInput {
        a: 6e-3,
        b: 4e-3,
        normal: 60e3,
        mu: 0.3,
        g_mod: 8.2e10,
        nu: 0.28,
        xi: 0.003,
        eta: 0.001,
        phi: 0.5,
        bound: TractionBound::Parabolic,
    };
    let mut fs = Fastsim::new(Grid::default()).unwrap();
    let field = fs.solve_with_field(&inp).unwrap().1.clone();
    let wheel = builtin("S1002").unwrap();
    let mut acc = WearAccumulator::for_profile(&wheel, 0.1).unwrap();
    let mut pw = PatchWear::new();
    for (name, law) in [
        ("kth", WearModel::Kth(Kth::default())),
        ("usfd", WearModel::Usfd(Usfd::default())),
        ("brr", WearModel::Brr(Brr::default())),
    ] {
        c.bench_function(&format!("wear_patch_81x81_{name}"), |b| {
            b.iter(|| {
                pw.compute(black_box(&field), 30.0, &law).unwrap();
                acc.add_patch(black_box(0.5), 0.03, &pw, LateralSense::Same, 1e-3)
                    .unwrap();
            })
        });
    }
    // The campaign's spreading (run.rs: every patch of every sample, wheel and rail): the patch's
    // strips on the cells, convolved with a Hann kernel of half-width max(2b, 2 mm)·cos δ, on the
    // tread and on a 70° flank.
    pw.compute(&field, 30.0, &WearModel::Kth(Kth::default())).unwrap();
    for (case, y, angle) in [("tread", 0.5, 0.03), ("flank", -38.0, 1.22)] {
        let spread = 8.0f64.max(2.0) * f64::cos(angle);
        c.bench_function(&format!("add_patch_spread_81x81_{case}"), |b| {
            b.iter(|| {
                acc.add_patch_spread(black_box(y), angle, &pw, LateralSense::Same, 1e-3, spread)
                    .unwrap();
            })
        });
    }
    for (case, lo, hi, depth) in [("tread", -20.0, 20.0, 0.1), ("flank_band", -41.25, -40.75, 0.1)] {
        let mut band = WearAccumulator::for_profile(&wheel, 0.1).unwrap();
        band.add_band(lo, hi, depth).unwrap();
        for (tool, radius) in [("no_tool", None), ("tool_13mm", Some(13.0))] {
            let opts = UpdateOptions {
                tool_radius_mm: radius,
                ..UpdateOptions::default()
            };
            c.bench_function(&format!("apply_wear_s1002_{case}_{tool}"), |b| {
                b.iter(|| apply_wear(black_box(&wheel), &band, 1.0, &opts).unwrap())
            });
        }
    }
    c.bench_function("fastsim_81x81_with_field (for scale)", |b| {
        b.iter(|| {
            fs.solve_with_field(black_box(&inp)).unwrap();
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
