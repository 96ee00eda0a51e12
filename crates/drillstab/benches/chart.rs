//! One stability chart of the coupled model (Ω ∈ [0.1, 20] × Ψ ∈ [0, 15], N = 4, ν = 0.1,
//! κ = 0.5, c_A = c_T = 0.05) at 200 × 200 cells, with curves, with and without the per-cell
//! count; and one line of crossings. The 1000 × 1000 chart: `examples/chart_timing.rs`.
//!
//! `cargo bench -p drillstab --bench chart`
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::boundary::{CrossingConfig, crossings_along};
use drillstab::chart::{Axis, ChartConfig, compute_chart};
use drillstab::{Parameter, presets};
use std::hint::black_box;

fn chart(c: &mut Criterion) {
    let base = presets::cli_example();
    let x = Axis {
        parameter: Parameter::Omega,
        lo: 0.1,
        hi: 20.0,
        cells: 200,
    };
    let y = Axis {
        parameter: Parameter::Psi,
        lo: 0.0,
        hi: 15.0,
        cells: 200,
    };
    let mut group = c.benchmark_group("chart");
    group.sample_size(10);
    for verify in [true, false] {
        let config = ChartConfig {
            verify_cells: verify,
            ..ChartConfig::default()
        };
        group.bench_function(format!("200x200 per-cell check {verify}"), |b| {
            b.iter(|| compute_chart(black_box(&base), x, y, &config).unwrap())
        });
    }
    group.bench_function("crossings along psi 0..30 at omega=1", |b| {
        b.iter(|| {
            crossings_along(
                black_box(&base),
                Parameter::Psi,
                0.0,
                30.0,
                &CrossingConfig::default(),
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, chart);
criterion_main!(benches);
