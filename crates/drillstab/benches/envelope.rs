//! The nonlinear envelope (two runs per cell until settled): a 16 × 12 chart of the classical
//! torsional case (κ = 1) over Ω 0.5–3, Ψ 0.02–0.4, and the per-cell cost of the paper's
//! typical point (κ = 0.01, Ψ = 10: bit bounce with stick, which does not settle).
//!
//! `cargo bench -p drillstab --bench envelope`
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::chart::{Axis, ChartConfig};
use drillstab::envelope::{EnvelopeConfig, classify, compute_envelope};
use drillstab::{DimensionlessParams, Parameter, presets};
use std::hint::black_box;

fn envelope(c: &mut Criterion) {
    let mut group = c.benchmark_group("envelope");
    group.sample_size(10);
    let torsional = DimensionlessParams {
        kappa: 1.0,
        ..presets::paper_typical()
    };
    let x = Axis {
        parameter: Parameter::Omega,
        lo: 0.5,
        hi: 3.0,
        cells: 16,
    };
    let y = Axis {
        parameter: Parameter::Psi,
        lo: 0.02,
        hi: 0.4,
        cells: 12,
    };
    let cfg = EnvelopeConfig::default();
    group.bench_function("torsional 16x12 chart", |b| {
        b.iter(|| {
            compute_envelope(black_box(&torsional), x, y, &ChartConfig::default(), &cfg).unwrap()
        })
    });
    let typical = presets::paper_typical();
    group.bench_function("one cell at the typical point", |b| {
        b.iter(|| classify(black_box(&typical), Some(false), &cfg).unwrap())
    });
    group.finish();
}

criterion_group!(benches, envelope);
criterion_main!(benches);
