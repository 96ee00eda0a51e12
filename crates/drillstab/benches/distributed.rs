//! The distributed string (issue 11 part 2) on synthetic Well A at 2500 m (pipe + BHA wave
//! sections, rigid top, k = 0.398 1/s): one point of the torsional model (build with the
//! torus search, build reusing the string's factors, verdict, roots), one verdict of the
//! coupled axial–torsional model, and a 200 × 200 RPM × WOB map of the torsional model;
//! the verdict and the map in both damping forms (the exact form is the default of the CLI).
//! Targets (issue 11): a point ≤ 2 ms, the chart ≤ 5 s on 2 cores.
//!
//! `cargo bench -p drillstab --bench distributed`
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::Budget;
use drillstab::distributed::DampingForm;
use drillstab::distributed::exact::ExactLoop;
use drillstab::distributed::linear::DistributedModel;
use drillstab::distributed::map::{DistributedMapSpec, distributed_map};
use drillstab::params::rig::{RigDescription, parse_rig_toml};
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum, quasi_stability};
use std::hint::black_box;

fn well_a(axial: bool) -> RigDescription {
    let text = include_str!("../../../examples/well_a_distributed.toml");
    let mut rig = parse_rig_toml(text).unwrap().unwrap();
    let mut d = rig.distributed.unwrap();
    d.axial = axial;
    rig.distributed = Some(d);
    rig
}

fn point(c: &mut Criterion) {
    let rig = well_a(false);
    let t_u = 1.0 / rig.torsional_frequency().unwrap();
    let model = DistributedModel::from_rig(&rig, None).unwrap();
    c.bench_function("Well A torsional: build (torus search)", |b| {
        b.iter(|| black_box(&model).quasi_polynomial(t_u).unwrap())
    });
    let reference = model.quasi_polynomial(t_u).unwrap();
    c.bench_function("Well A torsional: build reusing the factors", |b| {
        b.iter(|| {
            black_box(&model)
                .quasi_polynomial_like(t_u, Some(&reference))
                .unwrap()
        })
    });
    c.bench_function("Well A torsional: verdict (count at 0)", |b| {
        b.iter(|| quasi_stability(black_box(&reference), 1e-9, &Budget::unlimited()).unwrap())
    });
    c.bench_function("Well A torsional: build like + verdict", |b| {
        b.iter(|| {
            let qp = black_box(&model)
                .quasi_polynomial_like(t_u, Some(&reference))
                .unwrap();
            quasi_stability(&qp, 1e-9, &Budget::unlimited()).unwrap()
        })
    });
    c.bench_function("Well A torsional: roots + verdict", |b| {
        b.iter(|| quasi_spectrum(black_box(&reference), &QuasiConfig::default()).unwrap())
    });
    let exact = ExactLoop::new(&model, t_u, Some(&reference)).unwrap();
    c.bench_function("Well A torsional: exact form verdict (count at 0)", |b| {
        b.iter(|| {
            black_box(&exact)
                .stability(1e-9, &Budget::unlimited())
                .unwrap()
        })
    });
    c.bench_function("Well A torsional: exact form roots + verdict", |b| {
        b.iter(|| black_box(&exact).spectrum(&QuasiConfig::default()).unwrap())
    });
    let rig = well_a(true);
    let coupled = DistributedModel::from_rig(&rig, None)
        .unwrap()
        .quasi_polynomial(t_u)
        .unwrap();
    let mut g = c.benchmark_group("Well A coupled axial-torsional");
    g.sample_size(10);
    g.bench_function("verdict (count at 0)", |b| {
        b.iter(|| quasi_stability(black_box(&coupled), 1e-9, &Budget::unlimited()).unwrap())
    });
    g.finish();
}

fn chart(c: &mut Criterion) {
    let rig = well_a(false);
    let w_f = rig.friction_weight_n();
    // around the stick-slip boundary (W_crit ≈ 41 kN at 50 RPM); deeper into the unstable
    // region every cell's count costs more (its tail grows with the cutting gain)
    let spec = DistributedMapSpec {
        rpm: (20.0, 200.0),
        wob_n: (w_f + 1e3, 80e3),
        cells: (200, 200),
        marginal_tolerance: 1e-9,
        damping: DampingForm::HighFrequency,
        budget: Budget::unlimited(),
    };
    let mut g = c.benchmark_group("Well A torsional map 200x200");
    g.sample_size(10);
    g.bench_function("rpm 20..200 x wob W_f..80 kN", |b| {
        b.iter(|| distributed_map(black_box(&rig), &spec).unwrap())
    });
    let exact = DistributedMapSpec {
        damping: DampingForm::Exact,
        ..spec.clone()
    };
    g.bench_function(
        "rpm 20..200 x wob W_f..80 kN, exact form (and high-frequency)",
        |b| b.iter(|| distributed_map(black_box(&rig), &exact).unwrap()),
    );
    g.finish();
}

criterion_group!(benches, point, chart);
criterion_main!(benches);
