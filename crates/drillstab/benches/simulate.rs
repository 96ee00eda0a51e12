//! 1000 torsional periods (τ = 2000π) in full stick-slip at the paper's typical point
//! (N = 4, ν = 0.1, κ = 0.01, c_A = c_T = 0.05, Ψ = 10, Ω = 1), and 60 time units in the
//! linear regime (the span quoted for a compiled Python DDE package), and the classical
//! torsional stick-slip cycle (κ = 1, Ψ = 0.5, Ω = 1) run until it settles.
//!
//! `cargo bench -p drillstab --bench simulate`
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::presets;
use drillstab::simulate::{SimulationConfig, simulate};
use std::hint::black_box;

fn simulation(c: &mut Criterion) {
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    let p = presets::paper_typical();
    let long = SimulationConfig {
        duration: 2000.0 * std::f64::consts::PI,
        perturbation: 1e-3,
        output_interval: 0.1,
        ..SimulationConfig::default()
    };
    group.bench_function("stick-slip, 1000 torsional periods", |b| {
        b.iter(|| simulate(black_box(&p), &long).unwrap())
    });
    // the classical torsional stick-slip cycle (κ = 1, Ψ = 0.5, Ω = 1) until settled
    let torsional = drillstab::DimensionlessParams {
        kappa: 1.0,
        psi: 0.5,
        ..presets::paper_typical()
    };
    let settle = SimulationConfig {
        duration: 5000.0,
        perturbation: 1e-1,
        output_interval: 0.1,
        until_settled: true,
        ..SimulationConfig::default()
    };
    group.bench_function("torsional stick-slip until settled", |b| {
        b.iter(|| simulate(black_box(&torsional), &settle).unwrap())
    });
    let q = presets::cli_example();
    let short = SimulationConfig {
        duration: 60.0,
        perturbation: 1e-9,
        ..SimulationConfig::default()
    };
    group.bench_function("linear regime, 60 time units", |b| {
        b.iter(|| simulate(black_box(&q), &short).unwrap())
    });
    group.finish();
}

criterion_group!(benches, simulation);
criterion_main!(benches);
