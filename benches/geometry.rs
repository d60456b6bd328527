//! Benchmark `geometry`: one ContactTable of built-in S1002 on UIC60-1:40 over ±12 mm at
//! 0.05 mm (481 positions), default setup (gauge 1435, flange-back 1360, r0 460). Target:
//! below 20 ms on one core. `geometry_report_conicity` times the
//! report with both conicity sweeps (EN 15302 Annexes B and C, 76 amplitudes each).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use railwear::geometry::{GeometryReport, GeometrySetup, contact_table};
use railwear::profile::builtin::builtin;

fn bench(c: &mut Criterion) {
    let wheel = builtin("S1002").unwrap();
    let rail = builtin("UIC60-1:40").unwrap();
    let setup = GeometrySetup::default();
    c.bench_function("geometry", |b| {
        b.iter(|| contact_table(black_box(&wheel), black_box(&wheel), black_box(&rail), &setup).unwrap())
    });
    let table = contact_table(&wheel, &wheel, &rail, &setup).unwrap();
    c.bench_function("geometry_report_conicity", |b| {
        b.iter(|| GeometryReport::new(black_box(&table)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
