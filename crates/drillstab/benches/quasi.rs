//! The distributed torsional model (issue 11, part 3) through the quasi-polynomial path:
//! one point (count-only verdict, and the full root list), and a 200 × 200 chart over
//! (Ω̄₀, K) for η = 0.7 and 0.9. Targets: a point ≤ 2 ms, the chart ≤ 5 s on 2 cores.
//!
//! `cargo bench -p drillstab --bench quasi`
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::Budget;
use drillstab::quasi::chart::{QuasiAxis, quasi_chart};
use drillstab::quasi::presets::{torsional_wave, torsional_wave_template};
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum, quasi_stability};
use std::hint::black_box;

fn point(c: &mut Criterion) {
    let qp = torsional_wave(0.7, 0.2, 1.0).unwrap();
    c.bench_function("torsional_wave point verdict (count at 0), eta 0.7", |b| {
        b.iter(|| quasi_stability(black_box(&qp), 1e-9, &Budget::unlimited()).unwrap())
    });
    c.bench_function("torsional_wave point roots + verdict, eta 0.7", |b| {
        b.iter(|| quasi_spectrum(black_box(&qp), &QuasiConfig::default()).unwrap())
    });
    let qp = torsional_wave(0.9, 0.5, 0.3).unwrap();
    c.bench_function(
        "torsional_wave point verdict, eta 0.9 K 0.5 omega_bar 0.3",
        |b| b.iter(|| quasi_stability(black_box(&qp), 1e-9, &Budget::unlimited()).unwrap()),
    );
}

fn chart(c: &mut Criterion) {
    let mut g = c.benchmark_group("torsional_wave chart 200x200");
    g.sample_size(10);
    for eta in [0.7, 0.9] {
        let t = torsional_wave_template(eta, 0.1, 1.0).unwrap();
        let x = QuasiAxis {
            name: "omega_bar".into(),
            lo: 0.05,
            hi: 4.0,
            cells: 200,
        };
        let y = QuasiAxis {
            name: "K".into(),
            lo: 0.0,
            hi: 1.0,
            cells: 200,
        };
        g.bench_function(format!("eta {eta}"), |b| {
            b.iter(|| quasi_chart(&t, &x, &y, 1e-9, &Budget::unlimited()).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, point, chart);
criterion_main!(benches);
