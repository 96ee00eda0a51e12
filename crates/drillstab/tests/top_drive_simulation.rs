//! Issue 12 in time: the nonlinear run with a top drive against the linear analysis (growth
//! rate = rightmost root, which controller is stable), its energy balance with the motor's work,
//! and the bit-speed swing that a tuned controller removes.

use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum, quasi_stability};
use drillstab::simulate::measures::measures;
use drillstab::simulate::{SimulationConfig, StopReason, simulate};
use drillstab::spectrum::Verdict;
use drillstab::top_drive::linear::{
    ControllerGroups, TopBoundary, TopDriveCharacteristic, ZTorqueGroups,
};
use drillstab::{Budget, DimensionlessParams};
use std::f64::consts::PI;

/// The torsional test point of tests/simulation.rs: κ = 1, Ω = 1 (rigid onset Ψ = 0.0957).
fn point(psi: f64) -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa: 1.0,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi,
        omega: 1.0,
    }
}

/// Groups of the RGD rig's top drive (j = I_TD/I ≈ 25, z = ζ_p/√(k_T I) ≈ 0.93, θ = ω_T·20 s):
/// a PI K_p = a·ζ_p, K_i = r²·I_TD ω_T² (f_c = r f₁).
fn soft(a: f64, r: f64) -> TopBoundary {
    TopBoundary::Controlled(ControllerGroups {
        inertia_ratio: 25.0,
        kp: a * 0.93,
        ki: 25.0 * r * r,
        torque_limit: None,
        z_torque: None,
    })
}

/// Stiff PI, K_p = 100ζ_p, K_i = 5I_TD (ω_T ≈ 2.84 rad/s).
fn stiff() -> TopBoundary {
    TopBoundary::Controlled(ControllerGroups {
        inertia_ratio: 25.0,
        kp: 100.0 * 0.93,
        ki: 5.0 * 25.0 / (2.84 * 2.84),
        torque_limit: None,
        z_torque: None,
    })
}

/// Z-torque: inner PI 50ζ_p, 5I_TD, γ = 0.25, t_hp = 20 s.
fn z_torque() -> TopBoundary {
    TopBoundary::Controlled(ControllerGroups {
        inertia_ratio: 25.0,
        kp: 50.0 * 0.93,
        ki: 5.0 * 25.0 / (2.84 * 2.84),
        torque_limit: None,
        z_torque: Some(ZTorqueGroups {
            gain: 0.25,
            impedance: 0.93,
            highpass: 2.84 * 20.0,
        }),
    })
}

fn advance(p: &DimensionlessParams) -> f64 {
    f64::from(p.n_blades) * p.omega / (2.0 * PI)
}

fn verdict(p: &DimensionlessParams, top: &TopBoundary) -> Verdict {
    let cf = TopDriveCharacteristic::new(p, top).unwrap();
    quasi_stability(&cf.quasi_polynomial().unwrap(), 1e-9, &Budget::unlimited())
        .unwrap()
        .0
}

#[test]
fn linear_limit_growth_matches_the_rightmost_top_drive_root() {
    // the published soft tuning (4ζ_p, f₁) at Ψ = 0.3 is unstable; Z-torque at Ψ = 0.6 too, slowly
    // (Re λ₁ = 0.027, with a real root at −0.024: the envelope needs 800 τ to show λ₁ alone)
    for (p, top, duration) in [
        (point(0.3), soft(4.0, 1.0), 200.0),
        (point(0.6), z_torque(), 800.0),
    ] {
        let cf = TopDriveCharacteristic::new(&p, &top).unwrap();
        let s = quasi_spectrum(&cf.quasi_polynomial().unwrap(), &QuasiConfig::default()).unwrap();
        let root = s.roots[0];
        assert!(root.re > 0.0);
        // the absolute tolerance below the motion's size (1e-12): with the default 1e-12 the
        // error control is absolute at the size of the motion itself, and once the stored
        // surface is smooth (quintic) the steps grow to h ≈ 0.2 and the phase drifts by 4 %
        // (the cubic surface's own error had kept them small)
        let config = SimulationConfig {
            duration,
            perturbation: 1e-12,
            output_interval: 0.005,
            top_drive: top,
            atol: 1e-16,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        assert_eq!(run.stop, StopReason::Finished);
        let m = measures(&run, p.psi, advance(&p));
        let (g, w) = (m.growth_rate.unwrap(), m.dominant_frequency.unwrap());
        assert!(
            (g - root.re).abs() <= 0.01 * root.re.abs(),
            "growth {g} vs {}",
            root.re
        );
        assert!(
            (w - root.im.abs()).abs() <= 0.01 * root.im.abs(),
            "frequency {w} vs {}",
            root.im
        );
    }
}

#[test]
fn energy_balance_includes_the_motors_work() {
    // stick-slip under the published soft PI and the stiff PI; under Z-torque the stuck bit
    // never slips again (the imposed feed digs it in while the yielding top winds the string
    // up slower than Ω), one stick and a long stuck phase
    for (p, top, tf, events) in [
        (point(0.3), soft(4.0, 1.0), 0.0, 10),
        (point(0.3), stiff(), 0.5, 10),
        (point(0.8), z_torque(), 0.0, 1),
    ] {
        let config = SimulationConfig {
            duration: 300.0,
            perturbation: 1e-3,
            speed_perturbation: 0.05,
            friction_torque_ratio: tf,
            top_drive: top,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        assert!(
            run.events.len() >= events,
            "{top:?}: {} events",
            run.events.len()
        );
        let r = run.energy.relative_residual();
        assert!(r <= 1e-6, "{top:?}: {r:e} {:?}", run.energy);
        // the motor did work that differs from a rigid top's Ω∫ψT_s
        assert!(run.energy.torsional_rig_work > 0.0);
    }
}

/// max − min of the bit speed (over Ω) over the second half of a run from a 1e-3 perturbation.
fn swing(p: &DimensionlessParams, top: &TopBoundary) -> (f64, f64) {
    let config = SimulationConfig {
        duration: 400.0,
        perturbation: 1e-3,
        top_drive: *top,
        ..SimulationConfig::default()
    };
    let run = simulate(p, &config).unwrap();
    let half = &run.samples[run.samples.len() / 2..];
    let hi = half.iter().map(|s| s.bit_speed).fold(f64::MIN, f64::max);
    let lo = half.iter().map(|s| s.bit_speed).fold(f64::MAX, f64::min);
    let m = measures(&run, p.psi, advance(p));
    (hi - lo, m.stick_fraction)
}

#[test]
fn tuned_controllers_remove_the_stick_slip_of_the_stiff_one() {
    // Z-torque at Ψ = 0.3, a soft PI tuned below f₁ (6.66ζ_p, f_c = 0.86 f₁) at Ψ = 0.2: the
    // linear analysis calls them stable and the stiff PI unstable; in time the stiff PI sticks
    // (full stick-slip) and the tuned controller's bit-speed swing is an order of magnitude less
    for (psi, tuned) in [(0.3, z_torque()), (0.2, soft(6.66, 0.86))] {
        let p = point(psi);
        assert_eq!(verdict(&p, &stiff()), Verdict::Unstable);
        assert_eq!(verdict(&p, &tuned), Verdict::Stable);
        let (s_stiff, stick) = swing(&p, &stiff());
        let (s_tuned, stick_tuned) = swing(&p, &tuned);
        eprintln!(
            "Psi = {psi}: swing stiff {s_stiff}, stick fraction {stick}; tuned {s_tuned}, {stick_tuned}"
        );
        assert!(stick > 0.0 && s_stiff >= 1.0, "{s_stiff} {stick}");
        assert!(s_tuned <= 0.1 * s_stiff, "{s_tuned} vs {s_stiff}");
        assert_eq!(stick_tuned, 0.0);
    }
}

#[test]
fn a_rigid_top_drive_configuration_is_todays_run() {
    let p = point(0.3);
    let a = simulate(
        &p,
        &SimulationConfig {
            duration: 50.0,
            perturbation: 1e-3,
            ..SimulationConfig::default()
        },
    )
    .unwrap();
    let b = simulate(
        &p,
        &SimulationConfig {
            duration: 50.0,
            perturbation: 1e-3,
            top_drive: TopBoundary::Rigid,
            ..SimulationConfig::default()
        },
    )
    .unwrap();
    assert_eq!(a.samples, b.samples);
    // a very stiff, heavy top drive follows the rigid run (O(1/G))
    let g = 1e6;
    let c = simulate(
        &p,
        &SimulationConfig {
            duration: 50.0,
            perturbation: 1e-3,
            top_drive: TopBoundary::Controlled(ControllerGroups {
                inertia_ratio: g,
                kp: 1.4 * g,
                ki: g,
                torque_limit: None,
                z_torque: None,
            }),
            ..SimulationConfig::default()
        },
    )
    .unwrap();
    let d = a
        .samples
        .iter()
        .zip(&c.samples)
        .map(|(x, y)| (x.bit_speed - y.bit_speed).abs())
        .fold(0.0, f64::max);
    assert!(d < 1e-4, "{d}");
}

#[test]
fn a_torque_limit_clamps_the_motor_and_the_balance_still_closes() {
    // the stiff PI in stick-slip at Ψ = 0.3 asks for more than 1.3 T_c0 and for braking (< 0)
    let p = point(0.3);
    let TopBoundary::Controlled(g) = stiff() else {
        unreachable!()
    };
    let run_with = |limit: Option<f64>| {
        let top = TopBoundary::Controlled(ControllerGroups {
            torque_limit: limit,
            ..g
        });
        simulate(
            &p,
            &SimulationConfig {
                duration: 300.0,
                perturbation: 1e-3,
                top_drive: top,
                ..SimulationConfig::default()
            },
        )
        .unwrap()
    };
    let free = run_with(None);
    let hi = free
        .samples
        .iter()
        .map(|s| s.motor_torque)
        .fold(f64::MIN, f64::max);
    let lo = free
        .samples
        .iter()
        .map(|s| s.motor_torque)
        .fold(f64::MAX, f64::min);
    assert!(hi > 1.3 && lo < 0.0, "{lo} {hi}");
    let limited = run_with(Some(1.3));
    for s in &limited.samples {
        assert!((0.0..=1.3).contains(&s.motor_torque), "{s:?}");
    }
    let at_limit = limited
        .samples
        .iter()
        .filter(|s| s.motor_torque == 1.3 || s.motor_torque == 0.0)
        .count();
    assert!(at_limit > 0);
    let r = limited.energy.relative_residual();
    assert!(r <= 1e-6, "{r:e} {:?}", limited.energy);
    // under a rigid top the new sample columns are the rig's: speed 1, T_m = T_s
    let rigid = simulate(&p, &SimulationConfig::default()).unwrap();
    assert!(rigid.samples.iter().all(|s| s.top_speed == 1.0));
}

#[test]
fn the_envelope_runs_the_top_drive_and_judges_cells_by_its_verdict() {
    // κ = 1, Ω = 1, cells at Ψ = 0.2 and 0.3 (the rigid onset is Ψ = 0.0957): the rigid chart
    // calls both unstable; with Z-torque the controlled characteristic calls Ψ = 0.3 stable and
    // the run from the steady state returns to it, while the stiff PI sticks at both
    use drillstab::Parameter;
    use drillstab::chart::{Axis, ChartConfig};
    use drillstab::envelope::{Class, EnvelopeConfig, Motion, compute_envelope};
    let x = Axis {
        parameter: Parameter::Omega,
        lo: 0.95,
        hi: 1.05,
        cells: 2,
    };
    let y = Axis {
        parameter: Parameter::Psi,
        lo: 0.15,
        hi: 0.35,
        cells: 2,
    };
    let envelope = |top: TopBoundary| {
        let cfg = EnvelopeConfig {
            top_drive: top,
            ..EnvelopeConfig::default()
        };
        compute_envelope(&point(0.2), x, y, &ChartConfig::default(), &cfg).unwrap()
    };
    for (name, top) in [
        ("rigid", TopBoundary::Rigid),
        ("stiff", stiff()),
        ("z_torque", z_torque()),
    ] {
        let e = envelope(top);
        for (k, c) in e.cells.iter().enumerate() {
            let p = DimensionlessParams {
                omega: x.centre(k % 2),
                psi: y.centre(k / 2),
                ..point(0.2)
            };
            // the cell's linear verdict is its own top's, by the spectrum (roots and count)
            let s = quasi_spectrum(
                &TopDriveCharacteristic::new(&p, &top)
                    .unwrap()
                    .quasi_polynomial()
                    .unwrap(),
                &QuasiConfig::default(),
            )
            .unwrap();
            let want = match s.verdict {
                Verdict::Stable => Some(true),
                Verdict::Unstable => Some(false),
                Verdict::Marginal => None,
            };
            eprintln!(
                "{name}: Omega {:.3} Psi {:.2}: {:?}, linearly stable {:?}",
                p.omega, p.psi, c.class, c.linearly_stable
            );
            assert_eq!(c.linearly_stable, want, "{name} at {p:?}");
            if c.linearly_stable == Some(false) {
                assert_ne!(c.class, Class::Stable);
            }
            match name {
                "rigid" | "stiff" => assert_eq!(c.class, Class::StickSlip, "{name} at {p:?}"),
                _ if p.psi > 0.25 => {
                    assert_eq!(c.linearly_stable, Some(true));
                    assert_eq!(c.runs[0].motion, Some(Motion::Steady), "{name} at {p:?}");
                    assert!(matches!(c.class, Class::Stable | Class::Bistable));
                }
                _ => {}
            }
        }
    }
}
