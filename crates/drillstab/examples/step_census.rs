//! Where the steps of a run go: accepted steps and time by regime, the energy residual (a
//! profiling aid for the speed work of issue 8).
//!
//! `cargo run --release -p drillstab --example step_census -- [kappa psi omega duration rtol [n nu c_axial c_torsional atol [perturbation]]]`
//! (defaults: the paper's typical point, 1000 torsional periods, the library's tolerance,
//! u(0) = 1e-3).
use drillstab::presets;
use drillstab::simulate::{Regime, SimulationConfig, Simulator, StepOutcome};
use std::time::Instant;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("numbers"))
        .collect();
    let get = |i: usize, d: f64| a.get(i).copied().unwrap_or(d);
    let base = presets::paper_typical();
    let p = drillstab::DimensionlessParams {
        kappa: get(0, base.kappa),
        psi: get(1, base.psi),
        omega: get(2, base.omega),
        n_blades: get(5, f64::from(base.n_blades)) as u32,
        nu: get(6, base.nu),
        c_axial: get(7, base.c_axial),
        c_torsional: get(8, base.c_torsional),
    };
    let config = SimulationConfig {
        duration: get(3, 2000.0 * std::f64::consts::PI),
        perturbation: get(10, 1e-3),
        rtol: get(4, SimulationConfig::default().rtol),
        atol: get(9, SimulationConfig::default().atol),
        output_interval: 0.1,
        ..SimulationConfig::default()
    };
    let start = Instant::now();
    let mut sim = Simulator::new(&p, &config).expect("valid parameters");
    let (mut count, mut time) = ([0usize; 3], [0.0f64; 3]);
    loop {
        let (regime, t) = (sim.regime(), sim.time());
        let i = match regime {
            Regime::Cutting => 0,
            Regime::OffBottom => 1,
            Regime::Stuck => 2,
        };
        match sim.step().expect("the run") {
            StepOutcome::Finished(_) => break,
            _ => {
                count[i] += 1;
                time[i] += sim.time() - t;
            }
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let tr = sim.into_trajectory();
    println!(
        "{elapsed:.3} s, accepted {} rejected {}; cutting {} steps over {:.1}, off bottom {} over {:.1}, stuck {} over {:.1}; energy residual {:.2e}",
        tr.steps,
        tr.rejected,
        count[0],
        time[0],
        count[1],
        time[1],
        count[2],
        time[2],
        tr.energy.relative_residual()
    );
}
