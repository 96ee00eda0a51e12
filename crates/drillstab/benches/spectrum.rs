//! Rightmost roots of one parameter point (default configuration: roots to a relative
//! residual of 1e-12, count-checked), at Ω = 0.2, 1 and 3.
//!
//! `cargo bench -p drillstab --bench spectrum`
#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use drillstab::presets;
use drillstab::spectrum::{SpectrumConfig, count_roots_right_of, drill_string_spectrum};
use std::hint::black_box;

fn spectrum(c: &mut Criterion) {
    let config = SpectrumConfig::default();
    for (kappa, psi) in [(0.5, 2.0), (0.01, 0.5)] {
        for omega in [0.2, 1.0, 3.0] {
            let p = drillstab::DimensionlessParams {
                kappa,
                psi,
                omega,
                ..presets::cli_example()
            };
            c.bench_function(
                &format!("spectrum kappa={kappa} psi={psi} omega={omega}"),
                |b| b.iter(|| drill_string_spectrum(black_box(&p), &config).unwrap()),
            );
        }
    }
    let p = drillstab::DimensionlessParams {
        omega: 0.2,
        ..presets::cli_example()
    };
    let cf = drillstab::characteristic::DrillStringCharacteristic::new(&p).unwrap();
    c.bench_function("count right of 0, omega=0.2", |b| {
        b.iter(|| count_roots_right_of(black_box(&cf), 0.0).unwrap())
    });
}

criterion_group!(benches, spectrum);
criterion_main!(benches);
