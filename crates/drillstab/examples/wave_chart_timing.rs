//! Wall time of the 200 × 200 chart of the distributed torsional model (issue 11's speed
//! target: ≤ 5 s on 2 cores at η = 0.9), the same axes as `benches/quasi.rs`, and a digest of
//! the cells so two builds can be compared for identical answers.
//!
//! `cargo run --release -p drillstab --example wave_chart_timing [-- REPEATS]`

use drillstab::Budget;
use drillstab::quasi::chart::{QuasiAxis, quasi_chart};
use drillstab::quasi::presets::torsional_wave_template;
use std::time::Instant;

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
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
    for eta in [0.7, 0.9] {
        let t = torsional_wave_template(eta, 0.1, 1.0).expect("preset");
        for _ in 0..repeats {
            let start = Instant::now();
            let c = quasi_chart(&t, &x, &y, 1e-9, &Budget::unlimited()).expect("chart");
            let secs = start.elapsed().as_secs_f64();
            let digest: usize = c
                .counts
                .iter()
                .enumerate()
                .map(|(k, n)| (k + 1) * n.map_or(7919, |n| n + 1))
                .sum();
            println!("eta {eta}: {secs:.3} s, cell digest {digest}");
        }
    }
}
