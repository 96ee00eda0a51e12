//! Energy balance of runs with stick-slip, bounce and backward turns off bottom, in the lab
//! frame: change of kinetic + potential energy = rig work − damping − bit–rock work − impact,
//! per degree of freedom, the works integrated from the trajectory and the contact law.
//!
//! `cargo run --release -p drillstab --example energy_check`
use drillstab::DimensionlessParams;
use drillstab::simulate::{SimulationConfig, simulate};

fn main() -> Result<(), drillstab::Error> {
    for (kappa, psi, omega, wf) in [
        (0.01, 10.0, 1.0, 0.0),
        (0.5, 0.3, 3.0, 0.5),
        (0.05, 5.0, 1.5, 1.0),
        (0.5, 1.5, 1.0, 0.0),
    ] {
        let p = DimensionlessParams {
            n_blades: 4,
            nu: 0.1,
            kappa,
            c_axial: 0.05,
            c_torsional: 0.05,
            psi,
            omega,
        };
        let c = SimulationConfig {
            duration: 200.0,
            perturbation: 1e-3,
            friction_weight_ratio: wf,
            friction_torque_ratio: wf,
            ..SimulationConfig::default()
        };
        let r = simulate(&p, &c)?;
        println!(
            "κ = {kappa}, Ψ = {psi}, Ω = {omega}, w_f = t_f = {wf}: {} events, {:?}, relative residual {:.2e}",
            r.events.len(),
            r.stop,
            r.energy.relative_residual()
        );
    }
    Ok(())
}
