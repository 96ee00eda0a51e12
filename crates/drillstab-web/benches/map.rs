//! What the explorer computes per interaction, on the example rig
//! (`examples/rgd_oil_well.toml`, embedded): the 100 × 80 linear RPM × WOB map
//! (`drillstab::map::rig_map`, 20–200 RPM × 0–150 kN, with curves and per-cell counts, as
//! `/api/map` does; target ≤ 150 ms so that editing the rig feels live) and the operating
//! point's answer (`/api/point`: verdict, margins, roots), which a drag of the marker asks for.
//!
//! `cargo bench -p drillstab-web --bench map`; dated results in `benches/runs/`.
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::budget::Budget;
use drillstab::chart::ChartConfig;
use drillstab::map::{MapSpec, rig_map};
use drillstab_web::api::{MapParams, MapRange, point_answer};
use drillstab_web::example_rig;
use std::hint::black_box;

fn map(c: &mut Criterion) {
    let mut rig = example_rig();
    let spec = MapSpec {
        rpm: (20.0, 200.0),
        wob_n: (0.0, 150e3),
        rop_m_per_h: None,
        cells: (100, 80),
        axial_boundary: drillstab::AxialBoundary::ImposedFeed,
    };
    let mut group = c.benchmark_group("explorer");
    group.sample_size(20);
    let point = MapParams {
        rig,
        map: MapRange {
            rpm: [20.0, 200.0],
            wob_kn: [0.0, 150.0],
            cells: [100, 80],
        },
    };
    group.bench_function("point 60 RPM 60 kN (verdict, margins, roots)", |b| {
        b.iter(|| point_answer(black_box(&point), Budget::new()).unwrap())
    });
    // the page asks for the map without the operating point (it does not depend on it)
    rig.operating = None;
    group.bench_function("map 100x80 linear", |b| {
        b.iter(|| rig_map(black_box(&rig), &spec, &ChartConfig::default()).unwrap())
    });
    group.finish();
}

criterion_group!(benches, map);
criterion_main!(benches);
