//! The wave-string simulation (issue 11 part 2, nonlinear) on synthetic Well A at 2500 m
//! (examples/well_a_distributed.toml: 2270 m pipe + 230 m BHA, rigid top, k = 0.398 1/s,
//! 60 RPM, 40 kN): one run of 100 s, coupled (bit bounce; Δt = 0.712 ms, 1260 + 696 cells)
//! with and without the energy balance, and torsion only (Δt = 1.29 ms, 696 cells).
//!
//! `cargo bench -p drillstab --bench distributed_simulation`
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::distributed::simulate::{WaveProblem, WaveSimConfig, simulate_waves};
use drillstab::params::rig::parse_rig_toml;
use std::hint::black_box;

fn problem(axial: bool) -> WaveProblem {
    let text = include_str!("../../../examples/well_a_distributed.toml");
    let mut rig = parse_rig_toml(text).unwrap().unwrap();
    let mut d = rig.distributed.unwrap();
    d.axial = axial;
    rig.distributed = Some(d);
    WaveProblem::from_rig(&rig, None).unwrap()
}

fn well_a_100s(c: &mut Criterion) {
    let mut g = c.benchmark_group("wave simulation, Well A, 100 s");
    g.sample_size(10);
    for (name, axial, energy) in [
        ("coupled", true, true),
        ("coupled, no energy balance", true, false),
        ("torsion only", false, true),
    ] {
        let p = problem(axial);
        let cfg = WaveSimConfig {
            duration_s: 100.0,
            energy,
            ..WaveSimConfig::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| black_box(simulate_waves(black_box(&p), &cfg).unwrap().steps))
        });
    }
    g.finish();
}

criterion_group!(benches, well_a_100s);
criterion_main!(benches);
