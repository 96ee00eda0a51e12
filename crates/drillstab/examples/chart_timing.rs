//! Time the benchmark chart: Ω ∈ [0.1, 20] × Ψ ∈ [0, 15], N = 4, ν = 0.1, κ = 0.5,
//! c_A = c_T = 0.05, with and without the per-cell count check.
//!
//! `cargo run --release --example chart_timing -- 1000`
use drillstab::chart::{Axis, ChartConfig, compute_chart};
use drillstab::{Parameter, presets};
use std::time::Instant;

fn main() -> Result<(), drillstab::Error> {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let base = presets::cli_example();
    let x = Axis {
        parameter: Parameter::Omega,
        lo: 0.1,
        hi: 20.0,
        cells: n,
    };
    let y = Axis {
        parameter: Parameter::Psi,
        lo: 0.0,
        hi: 15.0,
        cells: n,
    };
    for verify in [true, false] {
        let config = ChartConfig {
            verify_cells: verify,
            ..ChartConfig::default()
        };
        let t = Instant::now();
        let c = compute_chart(&base, x, y, &config)?;
        println!(
            "{n}x{n} cells, per-cell check {verify}: {:.3} s ({} curves, {} disagreements)",
            t.elapsed().as_secs_f64(),
            c.curves.len(),
            c.disagreements
        );
    }
    Ok(())
}
