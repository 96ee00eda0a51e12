//! The nonlinear simulation against the linear theory, against itself at smaller steps, and
//! its event bookkeeping.

use drillstab::DimensionlessParams;
use drillstab::simulate::measures::measures;
use drillstab::simulate::{EventKind, Regime, SimulationConfig, StopReason, simulate};
use drillstab::spectrum::{SpectrumConfig, drill_string_spectrum};
use std::f64::consts::PI;

fn point(kappa: f64, psi: f64, omega: f64) -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi,
        omega,
    }
}

fn advance(p: &DimensionlessParams) -> f64 {
    f64::from(p.n_blades) * p.omega / (2.0 * PI)
}

#[test]
fn linear_limit_growth_and_frequency_match_the_rightmost_root() {
    // started 1e-12 from the steady state, the envelope grows (or decays) at Re λ₁ and
    // oscillates at Im λ₁ of `drillstab roots`, to 1 %
    for (p, duration, perturbation) in [
        (point(0.5, 2.0, 1.0), 40.0, 1e-12),  // axial, unstable
        (point(1.0, 0.3, 1.0), 150.0, 1e-12), // torsional, unstable
        (point(0.5, 0.2, 8.0), 150.0, 1e-6),  // torsional, stable
    ] {
        let root = drill_string_spectrum(&p, &SpectrumConfig::default())
            .unwrap()
            .roots[0];
        let config = SimulationConfig {
            duration,
            perturbation,
            output_interval: 0.005,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        assert_eq!(run.stop, StopReason::Finished);
        let m = measures(&run, p.psi, advance(&p));
        let (g, w) = (m.growth_rate.unwrap(), m.dominant_frequency.unwrap());
        assert!(
            (g - root.re).abs() <= 0.01 * root.re.abs(),
            "{p:?}: growth {g} vs {}",
            root.re
        );
        assert!(
            (w - root.im.abs()).abs() <= 0.01 * root.im.abs(),
            "{p:?}: frequency {w} vs {}",
            root.im
        );
    }
}

#[test]
fn the_delay_is_state_dependent_and_the_run_converges_at_fourth_order() {
    // The bit started 10 % fast at a stable point: the delay τ_n departs from
    // 2π/(NΩ) by more than 1 %, and fixed-step runs converge to a fine-step reference with
    // order ≥ 3.5 (Dormand–Prince 5 with the 4th-order Hermite surface; breaking points where
    // the lookup angle passes a kink of the surface end a step).
    let p = point(0.5, 0.2, 8.0);
    let nominal = p.delay();
    let run = |h: f64| {
        let c = SimulationConfig {
            duration: 3.0,
            perturbation: 0.0,
            speed_perturbation: 0.1,
            fixed_step: Some(h),
            output_interval: 0.05,
            ..SimulationConfig::default()
        };
        simulate(&p, &c).unwrap()
    };
    let reference = run(nominal / 1024.0);
    let dev = reference
        .samples
        .iter()
        .filter(|s| s.delay.is_finite())
        .map(|s| (s.delay / nominal - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(dev > 0.01, "delay deviates by only {dev}");
    let end = |r: &drillstab::simulate::Trajectory| {
        let s = r.samples.last().unwrap();
        [s.u, s.du, s.phi, s.dphi]
    };
    let r_end = end(&reference);
    let err = |h: f64| {
        let e = end(&run(h));
        (0..4).map(|i| (e[i] - r_end[i]).abs()).fold(0.0, f64::max)
    };
    let (e1, e2, e3) = (err(nominal / 8.0), err(nominal / 16.0), err(nominal / 32.0));
    for (a, b) in [(e1, e2), (e2, e3)] {
        let order = (a / b).log2();
        assert!(order >= 3.5, "order {order} ({e1:e} → {e2:e} → {e3:e})");
    }
}

#[test]
fn bit_bounce_events_are_consistent() {
    // Strongly unstable axial point, run until the motion is large: the bit lifts off and
    // lands; in contact the depth of cut is never negative; every lift-off has its landing.
    let p = point(0.5, 0.3, 3.0);
    let config = SimulationConfig {
        duration: 60.0,
        perturbation: 1e-3,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    let lifts = run
        .events
        .iter()
        .filter(|e| e.kind == EventKind::LiftOff)
        .count();
    let lands = run
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Landing)
        .count();
    assert!(lifts > 3, "{:?}", run.stop);
    assert!(lands == lifts || lands + 1 == lifts);
    for s in &run.samples {
        if s.regime == Regime::Cutting {
            assert!(s.depth >= -1e-9, "{s:?}");
        } else {
            assert!(s.depth <= 1e-9 && s.weight == 0.0, "{s:?}");
        }
    }
    // events alternate
    let kinds: Vec<_> = run
        .events
        .iter()
        .filter(|e| e.kind != EventKind::StickStart)
        .map(|e| e.kind)
        .collect();
    assert!(kinds.windows(2).all(|w| w[0] != w[1]));
    // only the last blade spacing of surface is kept
    assert!(run.max_surface_nodes < 2000, "{}", run.max_surface_nodes);
    let m = measures(&run, p.psi, advance(&p));
    assert!(m.off_bottom_fraction > 0.0 && m.lift_off_events == lifts);
}

#[test]
fn bad_input_is_named() {
    let p = point(0.5, 2.0, 1.0);
    let c = SimulationConfig {
        duration: -1.0,
        ..SimulationConfig::default()
    };
    assert_eq!(
        simulate(&p, &c).unwrap_err().to_string(),
        "duration must be finite and > 0, got -1"
    );
    let c = SimulationConfig {
        perturbation: f64::NAN,
        ..SimulationConfig::default()
    };
    assert_eq!(
        simulate(&p, &c).unwrap_err().to_string(),
        "perturb must be finite, got NaN"
    );
}

#[test]
fn stick_slip_events_are_consistent() {
    // The paper's typical point (κ = 0.01, Ψ = 10) and a torsional one: full stick-slip.
    for p in [point(0.01, 10.0, 1.0), point(1.0, 0.3, 1.0)] {
        let config = SimulationConfig {
            duration: 300.0,
            perturbation: 1e-3,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        assert_eq!(run.stop, StopReason::Finished);
        let starts: Vec<f64> = run
            .events
            .iter()
            .filter(|e| e.kind == EventKind::StickStart)
            .map(|e| e.time)
            .collect();
        let ends: Vec<f64> = run
            .events
            .iter()
            .filter(|e| e.kind == EventKind::StickEnd)
            .map(|e| e.time)
            .collect();
        assert!(starts.len() > 3, "{p:?}");
        // every stick start has its end (but possibly the last), in order
        assert!(ends.len() == starts.len() || ends.len() + 1 == starts.len());
        for (a, b) in starts.iter().zip(&ends) {
            assert!(b > a);
        }
        for s in &run.samples {
            match s.regime {
                Regime::Stuck => assert!(s.bit_speed.abs() < 1e-9, "{s:?}"),
                _ => assert!(s.bit_speed > -1e-9, "negative speed while turning: {s:?}"),
            }
            if s.regime == Regime::Cutting {
                assert!(s.depth >= -1e-9, "{s:?}");
            }
        }
        // while stuck the depth of cut is frozen (the bit neither turns nor penetrates)
        for w in run.samples.windows(2) {
            if w[0].regime == Regime::Stuck && w[1].regime == Regime::Stuck {
                assert!((w[0].depth - w[1].depth).abs() < 1e-9);
            }
        }
        let m = measures(&run, p.psi, advance(&p));
        assert!(m.ssi.unwrap() >= 1.0, "{p:?}: SSI {:?}", m.ssi);
        assert!(m.stick_fraction > 0.0 && m.stick_events == starts.len());
        assert!(m.stick_slip_period.is_some());
    }
}

#[test]
fn energy_balances_over_runs_with_stick_slip_and_bounce() {
    // For each DOF: change of stored energy = force work − damping loss − impact loss, to
    // 1e-6 of the terms, through hundreds of events (stick, slip, lift-off, landing).
    for (p, wf, tf) in [
        (point(0.01, 10.0, 1.0), 0.0, 0.0),
        (point(0.5, 0.3, 3.0), 0.5, 0.5),
        (point(0.05, 5.0, 1.5), 1.0, 1.0),
    ] {
        let config = SimulationConfig {
            duration: 200.0,
            perturbation: 1e-3,
            friction_weight_ratio: wf,
            friction_torque_ratio: tf,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        assert!(!run.events.is_empty(), "{p:?}");
        let r = run.energy.relative_residual();
        assert!(
            r <= 1e-6,
            "{p:?}: relative residual {r:e}, {:?}",
            run.energy
        );
        // (EnergyBalance's rig and bit–rock works split the force work: bit–rock = rig − force,
        // so "rig = stored + damping + impact + bit–rock" is this same identity, not a second
        // check, and is not asserted again)
    }
}

#[test]
fn a_resumed_run_continues_the_same_trajectory() {
    // T + T (resumed) = 2T, to the integration tolerance: the frame rebasing of the state and
    // the surface is exact
    let p = point(0.5, 0.2, 8.0);
    let base = SimulationConfig {
        perturbation: 0.05,
        rtol: 1e-11,
        atol: 1e-14,
        ..SimulationConfig::default()
    };
    let whole = simulate(
        &p,
        &SimulationConfig {
            duration: 6.0,
            ..base.clone()
        },
    )
    .unwrap();
    let first = simulate(
        &p,
        &SimulationConfig {
            duration: 3.0,
            ..base.clone()
        },
    )
    .unwrap();
    let second = simulate(
        &p,
        &SimulationConfig {
            duration: 3.0,
            resume: Some(first.final_state.clone()),
            ..base
        },
    )
    .unwrap();
    let (a, b) = (whole.final_state.state, second.final_state.state);
    for i in 0..4 {
        assert!((a[i] - b[i]).abs() < 1e-8, "{a:?} vs {b:?}");
    }
}

#[test]
fn sweep_up_and_down_across_the_torsional_boundary() {
    use drillstab::Parameter;
    use drillstab::boundary::{CrossingConfig, crossings_along};
    use drillstab::simulate::sweep::sweep;
    let p = point(1.0, 0.1, 1.0);
    let values = [0.05, 0.08, 0.4, 0.6];
    let config = SimulationConfig {
        duration: 300.0,
        perturbation: 1e-3,
        ..SimulationConfig::default()
    };
    let pts = sweep(&p, Parameter::Psi, &values, &config).unwrap();
    let boundary = crossings_along(&p, Parameter::Psi, 0.01, 1.0, &CrossingConfig::default())
        .unwrap()
        .first_instability
        .unwrap();
    for pt in &pts {
        let (up, down) = (pt.up.as_ref().unwrap(), pt.down.as_ref().unwrap());
        if pt.value < boundary {
            // reached from the steady state, below the linear boundary: the motion dies out
            assert!(
                up.stick_events == 0 && up.ssi.unwrap() < 0.01,
                "Ψ = {}: {up:?}",
                pt.value
            );
            // reached from the stick-slip branch above, the motion lasts longer (hysteresis or a
            // slow transient near the boundary): never less severe than the upward pass
            assert!(down.ssi.unwrap() >= up.ssi.unwrap(), "Ψ = {}", pt.value);
        } else {
            for m in [up, down] {
                assert!(
                    m.ssi.unwrap() >= 1.0 && m.stick_events > 0,
                    "Ψ = {}: {m:?}",
                    pt.value
                );
            }
        }
    }
    // far below the boundary both passes come to rest
    let lowest = pts[0].down.as_ref().unwrap();
    assert!(lowest.ssi.unwrap() < 0.01, "{lowest:?}");
}

#[test]
fn a_stalling_bit_stops_the_run() {
    // κ = 0.5, Ψ = 2 > 1 with the feed imposed: the bit sinks into micro stick-slip with ever
    // deeper cuts and barely turns; the run stops as Stalled once δ exceeds the stall depth
    let p = point(0.5, 2.0, 1.0);
    let config = SimulationConfig {
        duration: 400.0,
        perturbation: 1e-3,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    match run.stop {
        StopReason::Stalled { time, depth } => assert!(depth > 50.0 && time < 400.0),
        other => panic!("expected a stall, got {other:?}"),
    }
    assert!(run.max_surface_nodes < 50_000, "{}", run.max_surface_nodes);
}
