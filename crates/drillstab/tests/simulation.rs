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
        .filter_map(|s| s.delay)
        .map(|d| (d / nominal - 1.0).abs())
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
    // lift-offs and landings alternate
    let kinds: Vec<_> = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::LiftOff | EventKind::Landing))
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
    // a run whose samples would not fit is refused before it starts, with what to use
    let c = SimulationConfig {
        duration: 1e12,
        ..SimulationConfig::default()
    };
    let e = simulate(&p, &c).unwrap_err().to_string();
    assert!(
        e.starts_with("duration = 1e12: 5.000e13 samples")
            && e.contains("use a duration <= 2.000e5"),
        "{e}"
    );
    // cancelled: the run stops with Error::Cancelled
    let budget = drillstab::budget::Budget::new();
    budget.cancel();
    let c = SimulationConfig {
        budget,
        ..SimulationConfig::default()
    };
    assert_eq!(simulate(&p, &c).unwrap_err(), drillstab::Error::Cancelled);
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
                // in contact the bit never turns backwards (only off bottom it may)
                Regime::Cutting => assert!(s.bit_speed > -1e-9, "{s:?}"),
                Regime::OffBottom => {}
            }
            if s.regime != Regime::OffBottom {
                assert!(s.depth >= -1e-9, "{s:?}");
            }
            // the contact law: weight δ + w_f in contact, torque δ + t_f while cutting and
            // within the capacity δ + t_f while stuck
            if s.regime == Regime::Stuck {
                assert!(s.torque <= s.depth + 1e-9, "{s:?}");
            }
        }
        let m = measures(&run, p.psi, advance(&p));
        assert!(m.ssi.unwrap() >= 1.0, "{p:?}: SSI {:?}", m.ssi);
        assert!(m.stick_fraction > 0.0 && m.stick_events == starts.len());
        // a torsional stick-slip cycle, not switching chatter
        let period = m.stick_slip_period.unwrap();
        assert!(period >= 0.1 * 2.0 * PI, "{p:?}: period {period}");
        assert!(run.energy.relative_residual() <= 1e-6, "{:?}", run.energy);
    }
}

#[test]
fn energy_balances_over_runs_with_stick_slip_and_bounce() {
    // Lab frame, per DOF: change of kinetic + potential energy = rig work − damping loss −
    // bit–rock work − impact loss, the works integrated from the trajectory's dense output
    // and the contact law (not from the integrated right-hand side), to 1e-6 of the terms,
    // through hundreds of events: stick, slip, lift-off, landing, backward turns off bottom,
    // long sticks.
    for (p, wf, tf) in [
        (point(0.01, 10.0, 1.0), 0.0, 0.0),
        (point(0.5, 0.3, 3.0), 0.5, 0.5),
        (point(0.05, 5.0, 1.5), 1.0, 1.0),
        (point(0.5, 1.5, 1.0), 0.0, 0.0), // backward turns off bottom, long sticks
    ] {
        let config = SimulationConfig {
            duration: 200.0,
            perturbation: 1e-3,
            friction_weight_ratio: wf,
            friction_torque_ratio: tf,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        assert!(run.events.len() > 20, "{p:?}");
        let r = run.energy.relative_residual();
        assert!(
            r <= 1e-6,
            "{p:?}: relative residual {r:e}, {:?}",
            run.energy
        );
    }
    // the backward turns really happened in the last run
    let run = simulate(
        &point(0.5, 1.5, 1.0),
        &SimulationConfig {
            duration: 200.0,
            perturbation: 1e-3,
            ..SimulationConfig::default()
        },
    )
    .unwrap();
    assert!(run.samples.iter().any(|s| s.bit_speed < -1.0));
    assert!(run.energy.torsional_impact_loss > 0.0);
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
fn a_stuck_bit_stalls_exactly_when_psi_kappa_reaches_one() {
    // While stuck the string winds up at NΩ/(2πΨ) and the feed pushes the bit in at κ·NΩ/(2π)
    // (the axial balance at rest): the torque excess drifts at (NΩ/2π)(1/Ψ − κ). With the feed
    // imposed a run stalls (the bit stuck for good, certified by the energy bound on the
    // axial transient) when Ψκ ≥ 1, and never otherwise; under a hook load never.
    for (kappa, psi, stalls) in [
        (0.5, 3.0, true),
        (1.0, 1.5, true),
        (0.5, 1.5, false),
        (1.0, 0.5, false),
    ] {
        let p = point(kappa, psi, 1.0);
        let config = SimulationConfig {
            duration: 300.0,
            perturbation: 1e-3,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        match run.stop {
            StopReason::Stalled {
                onset,
                decided,
                depth,
            } => {
                assert!(stalls, "κ = {kappa}, Ψ = {psi}: stalled");
                assert!(onset <= decided && depth > 0.0);
                // the bit did stick at the onset and never turned again
                let last_start = run
                    .events
                    .iter()
                    .rfind(|e| e.kind == EventKind::StickStart)
                    .unwrap();
                assert_eq!(last_start.time, onset);
                assert!(
                    run.samples
                        .iter()
                        .filter(|s| s.t > onset)
                        .all(|s| s.regime == Regime::Stuck)
                );
            }
            StopReason::Finished => {
                assert!(!stalls, "κ = {kappa}, Ψ = {psi}: no stall");
                assert!(run.events.iter().any(|e| e.kind == EventKind::StickStart));
            }
            other => panic!("{other:?}"),
        }
        assert!(run.max_surface_nodes < 50_000, "{}", run.max_surface_nodes);
    }
}

#[test]
fn psi_zero_is_the_axial_model() {
    // Ψ = 0: the torsion cannot move the bit (Θ = Ωτ exactly) and the axial motion is the
    // paper's Fig. 5 model; its growth rate is the rightmost root of D = [a₀ + (1−κ)E]p_T
    let p = point(0.5, 0.0, 1.0);
    let root = drill_string_spectrum(&p, &SpectrumConfig::default())
        .unwrap()
        .roots[0];
    let config = SimulationConfig {
        duration: 30.0,
        perturbation: 1e-12,
        output_interval: 0.005,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    let m = measures(&run, p.psi, advance(&p));
    let g = m.growth_rate.unwrap();
    assert!(
        (g - root.re).abs() <= 0.01 * root.re.abs(),
        "growth {g} vs {}",
        root.re
    );
    assert!(
        run.samples
            .iter()
            .all(|s| (s.bit_speed - 1.0).abs() < 1e-15)
    );
}

#[test]
fn hook_load_linearises_to_kappa_zero_with_rescaled_nu_and_damping() {
    use drillstab::AxialBoundary;
    use drillstab::linear_model::LinearDelaySystem;
    use drillstab::spectrum::system_spectrum;
    let p = point(0.5, 2.0, 1.0);
    let q = AxialBoundary::HookLoad.linearised(&p).unwrap();
    // second method: the hook-load equations' own A, B (eq. 18 without the κu spring),
    // x = [u′, u, φ′, φ], through the general delay-system path
    let (nu2, k1) = (p.nu * p.nu, 1.0 - p.kappa);
    let a = vec![
        vec![-2.0 * p.c_axial / p.nu, -k1 / nu2, 0.0, k1 * p.psi / nu2],
        vec![1.0, 0.0, 0.0, 0.0],
        vec![0.0, -1.0, -2.0 * p.c_torsional, p.psi - 1.0],
        vec![0.0, 0.0, 1.0, 0.0],
    ];
    let b = vec![
        vec![0.0, k1 / nu2, 0.0, -k1 * p.psi / nu2],
        vec![0.0; 4],
        vec![0.0, 1.0, 0.0, -p.psi],
        vec![0.0; 4],
    ];
    let sys = LinearDelaySystem::new(a, b, p.delay()).unwrap();
    let direct = system_spectrum(&sys, &SpectrumConfig::default()).unwrap();
    let mapped = drill_string_spectrum(&q, &SpectrumConfig::default()).unwrap();
    // the general path keeps the drift root λ = 0; compare the rightmost non-zero roots
    let r = direct
        .roots
        .iter()
        .find(|r| r.lambda().norm() > 1e-6)
        .unwrap()
        .lambda();
    let s = mapped.roots[0].lambda();
    assert!((r - s).norm() <= 1e-10 * s.norm(), "{r} vs {s}");
    // and the simulation under a hook load grows at that root
    let config = SimulationConfig {
        duration: 40.0,
        perturbation: 1e-12,
        output_interval: 0.005,
        axial_boundary: AxialBoundary::HookLoad,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    let g = measures(&run, p.psi, advance(&p)).growth_rate.unwrap();
    assert!(
        (g - s.re).abs() <= 0.01 * s.re.abs(),
        "growth {g} vs {}",
        s.re
    );
}

#[test]
fn hook_load_keeps_the_mean_weight_on_bit() {
    use drillstab::AxialBoundary;
    // a settled bit-bounce cycle under a hook load: the mean weight on bit is the set value
    // (1 + w_f in units of W_c0) up to the mean damping force 2c_Aν⟨u′⟩/(1 − κ) (the
    // damper acts relative to the frame moving at the steady rate of penetration)
    let p = point(0.7, 0.5, 3.0);
    let wf = 0.3;
    let config = SimulationConfig {
        duration: 1000.0,
        perturbation: 1e-2,
        friction_weight_ratio: wf,
        axial_boundary: AxialBoundary::HookLoad,
        until_settled: true,
        output_interval: 1e-3,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    let settled = run.settled.expect("settles");
    assert!(!settled.steady && matches!(run.stop, StopReason::Settled { .. }));
    let m = measures(&run, p.psi, advance(&p));
    assert!(m.lift_off_events > 0 && m.off_bottom_fraction > 0.0);
    // trapezoid means over the settled cycles (fine samples, whole periods)
    let period = settled.period.unwrap();
    let (a, b) = (settled.window_start, settled.window_start + 3.0 * period);
    let window: Vec<_> = run
        .samples
        .iter()
        .filter(|s| s.t >= a && s.t <= b)
        .collect();
    let mean = |f: &dyn Fn(&drillstab::simulate::Sample) -> f64| {
        let area: f64 = window
            .windows(2)
            .map(|w| 0.5 * (f(w[0]) + f(w[1])) * (w[1].t - w[0].t))
            .sum();
        area / (window.last().unwrap().t - window[0].t)
    };
    let (mean_w, mean_du) = (mean(&|s| s.weight), mean(&|s| s.du));
    let expected = 1.0 + wf - 2.0 * p.c_axial * p.nu * mean_du / (1.0 - p.kappa);
    assert!(
        (mean_w - expected).abs() <= 2e-3 * expected,
        "{mean_w} vs {expected}"
    );
    assert!((mean_w / (1.0 + wf) - 1.0).abs() <= 0.01, "{mean_w}");
}

#[test]
fn a_run_settles_on_its_limit_cycle() {
    // the classical torsional stick-slip cycle (κ = 1): until_settled stops once three
    // returns to the section φ′ = 0 match, and a longer run finds the same period
    let p = point(1.0, 0.5, 1.0);
    let short = simulate(
        &p,
        &SimulationConfig {
            duration: 2000.0,
            perturbation: 1e-3,
            until_settled: true,
            ..SimulationConfig::default()
        },
    )
    .unwrap();
    let s = short.settled.unwrap();
    let long = simulate(
        &p,
        &SimulationConfig {
            duration: s.time + 200.0,
            perturbation: 1e-3,
            ..SimulationConfig::default()
        },
    )
    .unwrap();
    let (ms, ml) = (
        measures(&short, p.psi, advance(&p)),
        measures(&long, p.psi, advance(&p)),
    );
    let (ps, pl) = (ms.stick_slip_period.unwrap(), ml.stick_slip_period.unwrap());
    assert!((ps / pl - 1.0).abs() < 1e-3, "{ps} vs {pl}");
    assert!((s.period.unwrap() / ps - 1.0).abs() < 1e-3);
    assert!((ms.ssi.unwrap() / ml.ssi.unwrap() - 1.0).abs() < 1e-3);
    // a stable point settles to the steady state
    let q = point(0.5, 0.2, 8.0);
    let run = simulate(
        &q,
        &SimulationConfig {
            duration: 2000.0,
            perturbation: 1e-3,
            until_settled: true,
            ..SimulationConfig::default()
        },
    )
    .unwrap();
    assert!(run.settled.unwrap().steady);
}

#[test]
fn a_long_stick_under_a_hook_load_converges_without_bounce() {
    // The one failure of the dense seeded hook-load grid (session 3): at τ ≈ 200 the bit spun
    // up to 25–60 Ω, lifted off and landed in turn without time passing. The cause was not
    // the jump it sat on but the stuck phase before it: the angle Θ = Ωτ + ψφ of the bit,
    // stuck 97 % of the run, drifted by rounding onto its own fresh track, which it then
    // read as the rock ahead. With the stuck angle held, the run is the same at two
    // tolerances: two sticks, no lift-off at all, the same SSI. (The earlier code failed at
    // an explicit rtol of 1e-9 and of 1e-11 on this point.)
    let p = DimensionlessParams {
        n_blades: 2,
        nu: 0.09428446285531626,
        kappa: 0.9947256044087979,
        c_axial: 0.28500106341560516,
        c_torsional: 0.06006989410991957,
        psi: 18.75557303790991,
        omega: 6.227643188787862,
    };
    let run_at = |rtol: f64| {
        let cfg = SimulationConfig {
            duration: 300.0,
            perturbation: 1e-3,
            axial_boundary: drillstab::AxialBoundary::HookLoad,
            rtol,
            atol: 1e-3 * rtol,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &cfg).unwrap();
        assert_eq!(run.stop, StopReason::Finished);
        let e = run.energy.relative_residual();
        assert!(e < 1e-6, "energy residual {e:e}");
        let count = |k: EventKind| run.events.iter().filter(|e| e.kind == k).count();
        let m = measures(&run, p.psi, advance(&p));
        (
            count(EventKind::StickStart),
            count(EventKind::LiftOff),
            m.ssi,
        )
    };
    let (coarse, fine) = (run_at(1e-9), run_at(1e-11));
    assert_eq!((coarse.0, coarse.1), (2, 0), "{coarse:?}");
    assert_eq!((fine.0, fine.1), (2, 0), "{fine:?}");
    let (a, b) = (coarse.2.unwrap(), fine.2.unwrap());
    assert!((a - b).abs() < 1e-6 * b, "SSI {a} vs {b}");
}

#[test]
fn a_stuck_bit_holds_its_angle_exactly_through_long_sticks() {
    // A stuck bit does not turn, but its angle Θ = Ωτ + ψφ is a sum of two growing terms:
    // summed step by step over a long stick their roundings carried the bit of this
    // dense-grid point 7.5e-12 rad behind the front (beyond the front tolerance), where it
    // read its own fresh cut and the run failed ("step size fell below rounding"). Every
    // stuck sample of a stick phase is now at the angle the bit stuck at, to the rounding of
    // the sum, and the run reaches its end.
    let p = DimensionlessParams {
        n_blades: 8,
        nu: 0.014171282376121313,
        kappa: 0.032969401573279655,
        c_axial: 0.15209111087056712,
        c_torsional: 0.22958573319720046,
        psi: 17.190724613385775,
        omega: 0.17718132605286005,
    };
    let config = SimulationConfig {
        duration: 300.0,
        perturbation: 1e-3,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    assert_eq!(run.stop, StopReason::Finished);
    let psi_s = 2.0 * PI * p.psi / f64::from(p.n_blades);
    let angle = |s: &drillstab::simulate::Sample| p.omega * s.t + psi_s * s.phi;
    // a stick phase is told by the events, not by the samples: a slip shorter than the output
    // interval falls between two stuck samples
    let phase = |t: f64| {
        run.events
            .iter()
            .filter(|e| e.time <= t && matches!(e.kind, EventKind::StickEnd | EventKind::LiftOff))
            .count()
    };
    let (mut phases, mut held, mut worst) = (0, None::<(usize, f64)>, 0.0f64);
    for s in &run.samples {
        match (s.regime, held) {
            (Regime::Stuck, Some((k, a))) if k == phase(s.t) => {
                worst = worst.max((angle(s) - a).abs() / a.abs());
            }
            (Regime::Stuck, _) => {
                phases += 1;
                held = Some((phase(s.t), angle(s)));
            }
            _ => held = None,
        }
    }
    assert!(phases > 20, "{phases} stick phases");
    assert!(worst < 1e-14, "angle drift {worst:e} relative");
}

#[test]
fn the_typical_point_runs_alike_at_every_tolerance_the_cli_accepts() {
    // The paper's typical point (κ = 0.01, Ψ = 10, Ω = 1) in full stick-slip with bounce,
    // 2500 τ at rtol from 1e-3 to 1e-9 (atol = 1e-3 rtol, as `--rtol`). Three failures were
    // found this way and fixed: at 1e-3 a tangent of 3.7e12 d₀/rad left at the end of a short
    // segment bent the cubic out by 10⁶ d₀ (the lookup then left the stored range); at 1e-7
    // the same garbage gave a stuck bit a depth of 1.1e6 and the run a bogus "stuck for good";
    // at 1e-4 a bit that had just slipped was found stopped again at s ≈ 1e-17 of every step
    // (the cubic of φ′ dips below zero next to a start at rest). The attractor's statistics
    // agree across the tolerances, as a chaotic run's can.
    let p = point(0.01, 10.0, 1.0);
    for rtol in [1e-3, 1e-4, 1e-5, 1e-7, 1e-9] {
        let config = SimulationConfig {
            duration: 2500.0,
            perturbation: 1e-3,
            rtol,
            atol: 1e-3 * rtol,
            output_interval: 0.05,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap_or_else(|e| panic!("rtol {rtol}: {e}"));
        assert_eq!(run.stop, StopReason::Finished, "rtol {rtol}");
        let m = measures(&run, p.psi, advance(&p));
        assert!(
            (0.55..0.70).contains(&m.stick_fraction),
            "rtol {rtol}: stick fraction {}",
            m.stick_fraction
        );
        let ssi = m.ssi.unwrap();
        assert!((7.0..13.0).contains(&ssi), "rtol {rtol}: SSI {ssi}");
        let swing = m.axial_peak_to_peak.unwrap();
        assert!(swing < 200.0, "rtol {rtol}: axial swing {swing}");
    }
}

/// No sample of `run` has the bit cutting while turning backwards (contact forbids it:
/// `simulate::contact`).
fn cuts_backwards(run: &drillstab::simulate::Trajectory) -> usize {
    run.samples
        .iter()
        .filter(|s| s.regime == Regime::Cutting && s.bit_speed < 0.0)
        .count()
}

#[test]
fn the_energy_balance_closes_where_each_defect_once_broke_it() {
    // Each run broke the balance (lab frame, from the trajectory) before a fix of session 7:
    // - feed, κ 0.5, Ψ 1.5, Ω 3 (1.1e-6): after a step ending on a wrap of the lookup the
    //   derivative starting the next step was read a blade spacing away;
    // - hook load, κ 0.5, Ψ 3, Ω 0.3 (3.4e-6, and 19 samples cutting backwards): the cubic
    //   Hermite surface jumped in G″ at every node; a bit put at rest by landing while turning
    //   backwards was never seen stopping again and cut backwards;
    // - hook load, ν 0.01, κ 0.376, Ψ 19.7, Ω 2.47 at rtol 1e-11 (2.3e-7, not falling with the
    //   tolerance): the last stage of a step ending on a jump of G read its far side, and the
    //   4-point Gauss rule over a stuck piece missed 1e-7 of a fast axial bounce's work.
    use drillstab::AxialBoundary;
    let violent = DimensionlessParams {
        n_blades: 4,
        nu: 0.01,
        kappa: 0.376,
        c_axial: 0.273,
        c_torsional: 0.213,
        psi: 19.665,
        omega: 2.465,
    };
    for (p, boundary, rtol, duration, bound) in [
        (
            point(0.5, 1.5, 3.0),
            AxialBoundary::ImposedFeed,
            None,
            300.0,
            1e-6,
        ),
        (
            point(0.5, 3.0, 0.3),
            AxialBoundary::HookLoad,
            None,
            300.0,
            1e-6,
        ),
        (violent, AxialBoundary::HookLoad, Some(1e-11), 150.0, 1e-9),
    ] {
        let mut config = SimulationConfig {
            duration,
            perturbation: 1e-3,
            axial_boundary: boundary,
            ..SimulationConfig::default()
        };
        if let Some(r) = rtol {
            config.rtol = r;
            config.atol = 1e-3 * r;
        }
        let run = simulate(&p, &config).unwrap();
        assert_eq!(run.stop, StopReason::Finished, "{p:?}");
        assert!(run.events.len() > 50, "{p:?}: {} events", run.events.len());
        let r = run.energy.relative_residual();
        assert!(r <= bound, "{p:?} {boundary:?}: residual {r:e}");
        assert_eq!(cuts_backwards(&run), 0, "{p:?} {boundary:?}");
    }
}

#[test]
fn the_issue_grid_runs_with_both_boundaries_and_the_balance_closes() {
    // Issue 8's grid (κ ∈ {0.01, 0.5, 1}, Ω ∈ {0.3, 1, 3, 10}, Ψ ∈ {0.05 … 10}, τ = 300,
    // u(0) = 1e-3), the hook load where it exists (κ < 1): every run reaches τ = 300 or stalls
    // (the feed imposed and Ψκ ≥ 1, `a_stuck_bit_stalls_exactly_when_psi_kappa_reaches_one`),
    // its energy balance closes to 1e-6 and no sample cuts backwards.
    use drillstab::AxialBoundary;
    let mut cases = Vec::new();
    for kappa in [0.01, 0.5, 1.0] {
        for omega in [0.3, 1.0, 3.0, 10.0] {
            for psi in [0.05, 0.2, 0.5, 1.5, 3.0, 10.0] {
                cases.push((point(kappa, psi, omega), AxialBoundary::ImposedFeed));
                if kappa < 1.0 {
                    cases.push((point(kappa, psi, omega), AxialBoundary::HookLoad));
                }
            }
        }
    }
    let cases: Vec<_> = cases.into_iter().map(|(p, b)| (p, b, 1e-3)).collect();
    let (finished, stalled, _, worst) = run_and_check(&cases, 300.0);
    eprintln!("issue grid: {finished} finished, {stalled} stalled; worst residual {worst:.1e}");
    assert_eq!(finished + stalled, 120);
}

#[test]
fn runs_over_the_whole_domain_reach_their_end_or_stall_where_the_theory_says() {
    // A seeded set over the brief's full ranges (Ω 0.01–1000 log-uniform, Ψ 0–100, κ 0–1,
    // ν 0.01–1, c 0–0.3, N 1–8), the corners of the Ω × Ψ plane added, both boundaries in
    // turn (the hook load where it exists), 30 τ from u(0) log-uniform in [1e-3, 1] (drawn
    // apart: three defects of session 9 showed only from u(0) = 0.3): every run reaches its end
    // or stalls where `the_issue_grid_runs_with_both_boundaries_and_the_balance_closes` says
    // (feed, Ψκ ≥ 1), its energy balance closes to 1e-6 and no sample cuts backwards. The
    // same draw over 200 points (examples/simulation_grid-like, τ = 100) found a landing on a
    // wrap of the lookup off bottom, located an ulp of Θ before the wrap, that alternated with
    // lift-offs without end (`events::SAME_POINT`): that point is added.
    use drillstab::AxialBoundary;
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cases: Vec<(DimensionlessParams, AxialBoundary)> = Vec::new();
    for i in 0..64 {
        let p = DimensionlessParams {
            n_blades: 1 + (next() * 8.0) as u32 % 8,
            nu: 0.01 * 100f64.powf(next()),
            kappa: next(),
            c_axial: 0.3 * next(),
            c_torsional: 0.3 * next(),
            psi: 100.0 * next(),
            omega: 0.01 * 1e5f64.powf(next()),
        };
        cases.push((
            p,
            if i % 2 == 1 {
                AxialBoundary::HookLoad
            } else {
                AxialBoundary::ImposedFeed
            },
        ));
    }
    cases.push((
        DimensionlessParams {
            n_blades: 3,
            nu: 0.276658777746507,
            kappa: 0.8887832169535578,
            c_axial: 0.015268580197293546,
            c_torsional: 0.10175938297172997,
            psi: 24.848038778762703,
            omega: 0.334859205039506,
        },
        AxialBoundary::HookLoad,
    ));
    for omega in [0.01, 1000.0] {
        for psi in [0.0, 100.0] {
            for boundary in [AxialBoundary::ImposedFeed, AxialBoundary::HookLoad] {
                cases.push((point(0.5, psi, omega), boundary));
            }
        }
    }
    let cases: Vec<_> = cases
        .into_iter()
        .map(|(p, b)| {
            (
                p,
                if b.validate(&p).is_ok() {
                    b
                } else {
                    AxialBoundary::ImposedFeed
                },
            )
        })
        .collect();
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let cases: Vec<_> = cases
        .into_iter()
        .map(|(p, b)| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            (p, b, 1e-3 * 1e3f64.powf(u))
        })
        .collect();
    let (finished, stalled, hook, worst) = run_and_check(&cases, 30.0);
    eprintln!(
        "whole domain: {finished} finished, {stalled} stalled ({hook} under a hook load); worst residual {worst:.1e}"
    );
    assert_eq!(finished + stalled, 73);
}

#[test]
fn a_bit_put_at_rest_by_rounding_slightly_forward_is_at_rest() {
    // A bit put at rest (φ′ = −Ω/ψ) has Θ′ of an ulp of Ω either way. At +5.6e-17 it counted
    // as turning, the continuous extension's φ′ dipped by that much just after the start of
    // each step (at --rtol 1e-3), and each step ended there on a "stop" that the slipping bit
    // (torque excess +2e-4) did not make: 41 million steps of 4e-8 τ, 150 s for this dense-grid
    // point under a hook load. At rest now means within the rounding of Θ′.
    use drillstab::AxialBoundary;
    let p = DimensionlessParams {
        n_blades: 5,
        nu: 0.010796140806167228,
        kappa: 0.1586620154012378,
        c_axial: 0.023667042053880014,
        c_torsional: 0.19257735423157638,
        psi: 14.515652797834235,
        omega: 0.4104906357234261,
    };
    let config = SimulationConfig {
        duration: 300.0,
        perturbation: 1e-3,
        axial_boundary: AxialBoundary::HookLoad,
        rtol: 1e-3,
        atol: 1e-6,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    assert_eq!(run.stop, StopReason::Finished);
    // the run's own pace: about 100 steps per τ outside the crawl
    assert!(run.steps < 300_000, "{} steps", run.steps);
}

#[test]
fn a_blade_that_meets_a_break_on_a_wrap_of_its_lookup_passes_the_wrap() {
    // κ 0.5, Ψ 1.5, Ω 1 under the feed at rtol 1e-9, atol 1e-3 × rtol (what `--rtol 1e-9`
    // sets, an ulp off the default atol): at τ 135.5 a blade re-cutting its own track met the
    // track's end (a break at W₀, the front) at the same point as the wrap W₁ of its lookup.
    // The break was taken, the wrap counted as passed without re-pinning the lookup, and the
    // bit read the front's height for 0.4 rad on; at rest it then read 18 d₀ deeper than its
    // stuck phase did, and stick and slip alternated without end ("events alternate" at
    // τ = 135.67). Either rule alone (the wrap first at one point, a pass ending when its
    // angle passes a wrap whatever hit ended the step) lets it run to the end.
    let config = SimulationConfig {
        duration: 300.0,
        perturbation: 1e-3,
        rtol: 1e-9,
        atol: 1e-3 * 1e-9,
        ..SimulationConfig::default()
    };
    let run = simulate(&point(0.5, 1.5, 1.0), &config).unwrap();
    assert_eq!(run.stop, StopReason::Finished);
    let residual = run.energy.relative_residual();
    assert!(residual <= 1e-6, "energy residual {residual:e}");
    assert_eq!(cuts_backwards(&run), 0);
}

#[test]
fn a_bit_stuck_on_a_jump_at_its_stop_reads_one_height_all_through_its_stick() {
    // Hook load, ν 0.95, Ψ 8.6, Ω 5.5 from u(0) = 0.3 (a point of the brief's whole-domain
    // draw): at τ 82.6 the bit sticks at an angle where the surface it reads jumps by 1.07 d₀
    // an ulp above. Its closed-form motion moves on the height at the stop, but Θ = Ωτ + ψφ
    // wobbles by an ulp within each piece, and the works of the energy balance, read along
    // the piece, took the far side at some quadrature points: 0.46 of the axial balance lost
    // in one piece, 4.1e-4 of the whole run. A stuck bit's lookup is now held exactly
    // (`Pin::At`): 7.6e-9.
    use drillstab::AxialBoundary;
    let p = DimensionlessParams {
        n_blades: 4,
        nu: 0.9461976012500647,
        kappa: 0.3398785247826577,
        c_axial: 0.015431172972905005,
        c_torsional: 0.22255859393679822,
        psi: 8.556030666605064,
        omega: 5.466617695830226,
    };
    let config = SimulationConfig {
        duration: 100.0,
        perturbation: 0.3,
        axial_boundary: AxialBoundary::HookLoad,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    assert_eq!(run.stop, StopReason::Finished);
    let residual = run.energy.relative_residual();
    assert!(residual <= 1e-6, "energy residual {residual:e}");
}

#[test]
fn a_blade_re_cutting_its_track_past_each_wrap_reads_beyond_the_joins_of_earlier_passes() {
    // Feed, N 5, ν 0.25, Ψ 94.6, Ω 0.1, c_T 0.005 from u(0) = 0.3 (a point of the brief's
    // whole-domain draw): the bit turns back 27 rad, then re-cuts its own track forward at
    // 60 rad/τ, passing a wrap of its lookup 50 times per τ. Each pass leaves a jump at the
    // window's start where it joined the old surface, and two passes' joins lay 2e-13 rad
    // apart: read from between them, the step after each wrap stood on a jump of a whole
    // cut's depth that no break marked (within rounding of the start), with 7 rejections and
    // 7e-4 of torsional energy lost at each wrap: 1.1e-6 of the balance, 10 % of the trials
    // rejected (7e-6 before the stuck bit's lookup was held). Past a wrap the lookups now
    // stand on a floor there, beyond all of them.
    let p = DimensionlessParams {
        n_blades: 5,
        nu: 0.25486985834931214,
        kappa: 0.18617830623715292,
        c_axial: 0.17089404118049953,
        c_torsional: 0.00458021174578227,
        psi: 94.6087228355353,
        omega: 0.10316418465418738,
    };
    let config = SimulationConfig {
        duration: 100.0,
        perturbation: 0.3,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    // Ψκ = 17.6 ≥ 1 under the feed: the stall is the model's
    assert!(
        matches!(run.stop, StopReason::Stalled { .. }),
        "{:?}",
        run.stop
    );
    let residual = run.energy.relative_residual();
    assert!(residual <= 1e-6, "energy residual {residual:e}");
    assert!(
        run.rejected * 20 < run.steps,
        "{} of {} steps rejected",
        run.rejected,
        run.steps
    );
}

/// Every number of `m` is finite (JSON would write a NaN as null, silently).
fn assert_measures_finite(m: &drillstab::simulate::measures::Measures, what: &str) {
    let numbers = [
        ("growth_rate", m.growth_rate),
        ("dominant_frequency", m.dominant_frequency),
        ("ssi", m.ssi),
        ("ssi_peak_to_peak", m.ssi_peak_to_peak),
        ("stick_fraction", Some(m.stick_fraction)),
        ("stick_slip_period", m.stick_slip_period),
        ("off_bottom_fraction", Some(m.off_bottom_fraction)),
        ("peak_speed_ratio", m.peak_speed_ratio),
        ("min_bit_speed", m.min_bit_speed),
        ("axial_peak_to_peak", m.axial_peak_to_peak),
        ("mean_rop_ratio", m.mean_rop_ratio),
        ("mean_torque", m.mean_torque),
        ("torque_peak_to_peak", m.torque_peak_to_peak),
        ("mean_weight", m.mean_weight),
        ("settle_time", m.settle_time),
        ("cycle_period", m.cycle_period),
        ("window_start", Some(m.window_start)),
    ];
    for (name, v) in numbers {
        assert!(v.is_none_or(f64::is_finite), "{what}: {name} = {v:?}");
    }
}

#[test]
fn a_bit_stuck_throughout_the_window_has_no_ratio_to_its_mean_speed() {
    // A whole-domain draw (1000 τ, u(0) 0.3): the bit sticks at τ 0.23 and never slips again
    // (Ψκ = 15 ≥ 1 under the feed), so the window (the second half of the run) holds a bit at
    // rest: (max − min)/(2·mean) of its speed was 0/0, a NaN that the JSON wrote as null.
    let p = DimensionlessParams {
        n_blades: 8,
        nu: 0.414,
        kappa: 0.229,
        c_axial: 0.03,
        c_torsional: 0.16,
        psi: 66.766,
        omega: 5.612,
    };
    let config = SimulationConfig {
        duration: 1000.0,
        perturbation: 0.3,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    assert!(
        matches!(run.stop, StopReason::Stalled { .. }),
        "{:?}",
        run.stop
    );
    let m = measures(&run, p.psi, advance(&p));
    assert_eq!(m.stick_fraction, 1.0);
    assert_eq!(m.min_bit_speed, Some(0.0));
    assert_eq!(
        (m.ssi, m.ssi_peak_to_peak, m.peak_speed_ratio),
        (None, None, None)
    );
    assert_measures_finite(&m, "stuck throughout");
}

/// Runs each case for `duration` from its u(0) (in parallel) and checks what both grid
/// tests require: it reaches its end or stalls where the theory says (the feed imposed and
/// Ψκ ≥ 1), its energy balance closes to 1e-6 and no sample cuts backwards. Returns the
/// finished and stalled counts, the runs under a hook load and the worst residual.
fn run_and_check(
    cases: &[(DimensionlessParams, drillstab::AxialBoundary, f64)],
    duration: f64,
) -> (usize, usize, usize, f64) {
    use drillstab::AxialBoundary;
    use rayon::prelude::*;
    let outcomes: Vec<(StopReason, f64, usize)> = cases
        .par_iter()
        .map(|(p, boundary, perturbation)| {
            let config = SimulationConfig {
                duration,
                perturbation: *perturbation,
                axial_boundary: *boundary,
                ..SimulationConfig::default()
            };
            let run = simulate(p, &config).unwrap_or_else(|e| panic!("{p:?} {boundary:?}: {e}"));
            let m = measures(&run, p.psi, advance(p));
            assert_measures_finite(&m, &format!("{p:?} {boundary:?}"));
            (
                run.stop,
                run.energy.relative_residual(),
                cuts_backwards(&run),
            )
        })
        .collect();
    let (mut finished, mut stalled, mut hook, mut worst) = (0, 0, 0, 0.0f64);
    for ((p, boundary, _), (stop, residual, back)) in cases.iter().zip(&outcomes) {
        match stop {
            StopReason::Finished => finished += 1,
            StopReason::Stalled { .. } => {
                assert_eq!(*boundary, AxialBoundary::ImposedFeed, "{p:?}");
                assert!(p.psi * p.kappa >= 1.0, "{p:?} stalled");
                stalled += 1;
            }
            other => panic!("{p:?} {boundary:?}: {other:?}"),
        }
        hook += usize::from(*boundary == AxialBoundary::HookLoad);
        assert!(
            *residual <= 1e-6,
            "{p:?} {boundary:?}: residual {residual:e}"
        );
        assert_eq!(*back, 0, "{p:?} {boundary:?}: cutting backwards");
        worst = worst.max(*residual);
    }
    (finished, stalled, hook, worst)
}

#[test]
fn a_blade_that_lands_on_a_wall_ends_its_step_on_the_wall_and_stays_in_contact() {
    // The paper's typical point (κ 0.01, Ψ 10, Ω 1) from u(0) = 1e-3: each stick leaves a wall
    // in the rock (the blade moved axially while at rest), and a blade flying forward off
    // bottom lands by meeting such a wall, where δ jumps from −2.5 to +2.2 d₀. Located on the
    // step's continuous extension, the cut step ended up to 4e-11 rad short of the wall and
    // read the rock above it as air: a lift-off at once, a landing 1e-11 τ later (262 of the
    // 884 lift-offs over 1000 τ were such, and each landing's next trials failed six times on
    // the wall's steep face continued: 38 % of all trials rejected). The end of a step cut at
    // a landing where δ jumps is now put on the jump of G (Newton on the lookup), and a
    // rejected trial crossing a break is retried to just past it.
    let p = point(0.01, 10.0, 1.0);
    let config = SimulationConfig {
        duration: 1000.0,
        perturbation: 1e-3,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    assert_eq!(run.stop, StopReason::Finished);
    let lift_offs = run
        .events
        .iter()
        .filter(|e| e.kind == EventKind::LiftOff)
        .count();
    let flickers = run
        .events
        .windows(2)
        .filter(|w| w[0].kind == EventKind::LiftOff && w[1].time - w[0].time < 1e-6)
        .count();
    assert!(lift_offs > 100, "{lift_offs} lift-offs");
    assert_eq!(
        flickers, 0,
        "{flickers} of {lift_offs} off-bottom phases shorter than 1e-6"
    );
    assert!(
        run.rejected * 4 < run.steps,
        "{} of {} steps rejected",
        run.rejected,
        run.steps
    );
    let residual = run.energy.relative_residual();
    assert!(residual <= 1e-8, "energy residual {residual:e}");
}

#[test]
fn steps_over_a_path_cut_while_landing_are_held_to_the_tolerance() {
    // A run of the whole-domain draw (N 8, hook load, from u(0) = 1): each cycle a blade lands
    // on the stretch the previous blade cut while landing, where d³G/dθ³ jumps by up to 1e8
    // d₀/rad³ at the surface's C² joins and a quintic falls steeply. Steps across them erred
    // 50 times past the tolerance while the embedded estimate said 0.85 (an error of order 4
    // at the joins, which an estimate built for order 5 misses), and at rtol 1e-8 they summed
    // to 1.0e-6 of the energy balance; with the surface's own error in the step's error norm
    // (its Peano kernels on the stored quintics) the run holds the balance to 7e-9.
    let p = DimensionlessParams {
        n_blades: 8,
        nu: 0.7471276572916957,
        kappa: 0.19935085652755946,
        c_axial: 0.048609654804241495,
        c_torsional: 0.12604332775649946,
        psi: 39.41046894842949,
        omega: 3.3774157773315485,
    };
    let config = SimulationConfig {
        duration: 300.0,
        perturbation: 1.0,
        rtol: 1e-8,
        axial_boundary: drillstab::AxialBoundary::HookLoad,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    assert_eq!(run.stop, StopReason::Finished);
    let lift_offs = run.events.iter().filter(|e| e.kind == EventKind::LiftOff);
    assert!(lift_offs.count() > 20, "too few lift-offs");
    let residual = run.energy.relative_residual();
    assert!(
        residual <= 5.0 * config.rtol,
        "energy residual {residual:e}"
    );
}

#[test]
fn a_landing_on_a_pile_of_jumps_is_put_past_the_last_of_them() {
    // A run of the whole-domain draw (N 1, hook load, from u(0) = 0.3): at τ 207.7 the bit,
    // spinning off bottom at 470Ω, lands where passes over its own track piled six nodes within
    // 2e-12 rad at the window's start, G jumping from 8.46 to 4.88 to 6.66 d₀ between them.
    // The landing was put past the first jump of the pile, which lay below its lookup: read
    // from below the next one the depth was −0.91 again, the bit lifted off at once, and the
    // events alternated without time passing until the run failed (on ee02528..f50122c).
    let p = DimensionlessParams {
        n_blades: 1,
        nu: 0.011908367667549316,
        kappa: 0.6951022375582696,
        c_axial: 0.023376108980657395,
        c_torsional: 0.07051317310631845,
        psi: 47.63645784580971,
        omega: 0.09265526827291912,
    };
    let config = SimulationConfig {
        duration: 300.0,
        perturbation: 0.3,
        axial_boundary: drillstab::AxialBoundary::HookLoad,
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &config).unwrap();
    assert_eq!(run.stop, StopReason::Finished);
    let landings = run.events.iter().filter(|e| e.kind == EventKind::Landing);
    assert!(landings.count() > 10, "too few landings");
    let residual = run.energy.relative_residual();
    assert!(residual <= 1e-6, "energy residual {residual:e}");
}

#[test]
fn an_axial_only_bit_bounces_and_cuts_through_the_breaks_of_its_track() {
    // Ψ = 0 (Θ = Ωτ, the angle cannot be nudged past a break): steps straddled the kink where
    // the cut surface meets the initial one (no ceiling was set), and a landing on a ledge
    // was read from its near side (no floor), so these runs failed: the first at τ 157.08
    // ("the step size fell below rounding", one blade spacing in, the motion decayed), the
    // second at τ 314.16 (events alternating). Both are stated runs now, through lift-offs,
    // with the energy balanced independently of the right-hand side.
    for (omega, min_lift_offs) in [(0.01, 10), (0.1, 1000)] {
        let p = DimensionlessParams {
            n_blades: 4,
            nu: 0.02,
            kappa: 0.5,
            c_axial: 0.01,
            c_torsional: 0.01,
            psi: 0.0,
            omega,
        };
        let config = SimulationConfig {
            duration: 400.0,
            perturbation: 0.3,
            ..SimulationConfig::default()
        };
        let run = simulate(&p, &config).unwrap();
        assert_eq!(run.stop, StopReason::Finished, "Omega {omega}");
        let lift_offs = run.events.iter().filter(|e| e.kind == EventKind::LiftOff);
        assert!(lift_offs.count() >= min_lift_offs, "Omega {omega}");
        assert!(
            run.samples
                .iter()
                .all(|s| (s.bit_speed - 1.0).abs() < 1e-15),
            "Omega {omega}: the bit turns at Omega"
        );
        let residual = run.energy.relative_residual();
        assert!(
            residual <= 1e-6,
            "Omega {omega}: energy residual {residual:e}"
        );
    }
}

#[test]
fn a_motion_that_grows_without_bound_is_stated_before_its_energy_overflows() {
    // an axial-only bit (Ψ = 0, κ 0.5, ν 0.01, Ω 1) kicked by u(0) = 1 grows as e^{0.4τ}
    // through 12,000 lift-offs and passes the bound at τ 545 (from u(0) = 1e20 or 1e90 it
    // settles on a bounce instead). Carried on, its energies overflowed by τ 1000 (u ~ 1e184)
    // and the balance of infinite terms read as 0
    let p = DimensionlessParams {
        n_blades: 4,
        nu: 0.01,
        kappa: 0.5,
        c_axial: 0.01,
        c_torsional: 0.01,
        psi: 0.0,
        omega: 1.0,
    };
    let config = SimulationConfig {
        duration: 600.0,
        perturbation: 1.0,
        ..SimulationConfig::default()
    };
    match simulate(&p, &config) {
        Err(drillstab::Error::SimulationFailed { reason, .. }) => {
            assert!(reason.contains("grew without bound"), "{reason}");
        }
        other => panic!("{:?}", other.map(|r| r.stop)),
    }
}

/// The degenerate corner of the domain: an undamped axial-only bit (N 1, ν 0.01, κ 0, c 0,
/// Ψ 0, Ω 0.01) bouncing from u(0) = 0.3, 16,000 axial periods in 1000 τ.
fn undamped_bounce() -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 1,
        nu: 0.01,
        kappa: 0.0,
        c_axial: 0.0,
        c_torsional: 0.0,
        psi: 0.0,
        omega: 0.01,
    }
}

#[test]
fn an_undamped_bounce_is_run_again_until_its_energy_balance_closes() {
    // Its residual is the integration's global error, proportional to the tolerance (the
    // 5th-order solution's per-step error ∝ rtol^(6/5) over ∝ rtol^(-1/5) steps): once at
    // rtol 1e-8, the rerun's tolerance follows from the first residual in closed form and its
    // residual from the proportionality, within a factor 2
    let p = undamped_bounce();
    let base = SimulationConfig {
        duration: 150.0,
        perturbation: 0.3,
        energy_target: None,
        ..SimulationConfig::default()
    };
    let once = simulate(&p, &base).unwrap();
    let first = once.energy.relative_residual();
    assert_eq!((once.reruns, once.rtol), (0, 1e-8));
    assert_eq!(once.energy.integration_residual(), first, "above rounding");
    let target = 1e-7;
    assert!(first > target, "{first:e}");
    let run = simulate(
        &p,
        &SimulationConfig {
            energy_target: Some(target),
            ..base.clone()
        },
    )
    .unwrap();
    let factor = drillstab::simulate::RERUN_AIM * target / first;
    assert_eq!(run.reruns, 1);
    assert!(
        (run.rtol - 1e-8 * factor).abs() <= 1e-15 * run.rtol,
        "{}",
        run.rtol
    );
    let residual = run.energy.relative_residual();
    assert!(residual <= target, "{residual:e}");
    let ratio = residual / (first * factor);
    assert!(
        (0.5..=2.0).contains(&ratio),
        "{residual:e} vs {first:e}: {ratio}"
    );
    assert_eq!(run.stop, StopReason::Finished);
    // the bounce itself is the same motion: as many lift-offs and landings
    assert_eq!(run.events.len(), once.events.len());
}

#[test]
fn the_undamped_corner_closes_its_energy_balance_at_the_default_target() {
    // session 15's open corner: 1.2e-5 at the default rtol 1e-8 over 1000 τ
    let config = SimulationConfig {
        duration: 1000.0,
        perturbation: 0.3,
        ..SimulationConfig::default()
    };
    let run = simulate(&undamped_bounce(), &config).unwrap();
    let residual = run.energy.relative_residual();
    assert!(residual <= 1e-6, "{residual:e} at rtol {:e}", run.rtol);
    assert!(
        run.reruns >= 1 && run.rtol < 1e-9,
        "{} {:e}",
        run.reruns,
        run.rtol
    );
    assert!(run.events.len() > 7000, "{}", run.events.len());
}

#[test]
fn a_near_linear_residual_of_rounding_is_not_run_again() {
    // κ 1, Ω 10, Ψ 0.5, ν 1 decaying from u(0) = 1e-5: the relative residual (4e-6) is the
    // rounding of O(1) stored energies against O(u²) changes, not integration error: a
    // second method, the run at a 1000 times tighter tolerance, leaves an absolute residual
    // of the same size (an integration error would be 1000 times smaller), and both are
    // within the balance's rounding bound, so no rerun is made for the target
    let p = DimensionlessParams {
        n_blades: 4,
        nu: 1.0,
        kappa: 1.0,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 0.5,
        omega: 10.0,
    };
    let at = |rtol: f64| {
        simulate(
            &p,
            &SimulationConfig {
                duration: 300.0,
                perturbation: 1e-5,
                rtol,
                atol: rtol * 1e-4,
                ..SimulationConfig::default()
            },
        )
        .unwrap()
    };
    let (loose, tight) = (at(1e-8), at(1e-11));
    assert!(
        loose.energy.relative_residual() > 1e-6,
        "{:?}",
        loose.energy
    );
    assert_eq!(loose.reruns, 0);
    assert_eq!(loose.energy.integration_residual(), 0.0);
    for run in [&loose, &tight] {
        let e = run.energy;
        assert!(
            e.axial_residual().abs() <= e.axial_rounding
                && e.torsional_residual().abs() <= e.torsional_rounding,
            "{e:?}"
        );
    }
    let ratio = tight.energy.axial_residual().abs() / loose.energy.axial_residual().abs();
    assert!(ratio > 0.1, "{ratio}");
}

#[test]
fn an_undamped_axial_oscillation_at_kappa_1_is_measured_against_the_energy_it_holds() {
    // At κ = 1 the bit–rock force drops out of the axial equation (18): ν²u″ = −κu, a free
    // oscillator, u = u₀cos(τ/ν), that holds ½κu₀² and exchanges with the rig only the
    // feed's ∫a·W_s (1.5e-6 over 100 τ). Relative to that flow the integrator's error reads
    // 1.0 at rtol 1e-8; relative to the energy held it is the energy drift of the end state,
    // a second measure from the closed form's invariant, which it must equal
    let p = DimensionlessParams {
        n_blades: 1,
        nu: 0.01,
        kappa: 1.0,
        c_axial: 0.0,
        c_torsional: 0.0,
        psi: 0.0,
        omega: 0.01,
    };
    let u0 = 0.3;
    let held = 0.5 * p.kappa * u0 * u0;
    let drift = |run: &drillstab::simulate::Trajectory| {
        let y = run.final_state.state;
        (0.5 * (p.nu * p.nu * y[1] * y[1] + p.kappa * y[0] * y[0]) - held) / held
    };
    let base = SimulationConfig {
        duration: 100.0,
        perturbation: u0,
        energy_target: None,
        ..SimulationConfig::default()
    };
    let once = simulate(&p, &base).unwrap();
    let e = once.energy;
    let flow = e.axial_stored_change.abs() + e.axial_rig_work.abs();
    assert!(flow < 1e-4 * held, "{e:?}");
    assert!((e.axial_motion_peak - held).abs() <= 1e-12 * held, "{e:?}");
    let (figure, second) = (e.relative_residual(), drift(&once).abs());
    assert!(figure > 1e-6, "{figure:e}");
    assert!(
        (figure - second).abs() <= 1e-6 * second,
        "{figure:e} vs the end state's drift {second:e}"
    );
    // the default target runs it again and the end state's drift follows
    let run = simulate(
        &p,
        &SimulationConfig {
            energy_target: Some(1e-6),
            ..base
        },
    )
    .unwrap();
    assert_eq!(run.reruns, 1);
    let (figure, second) = (run.energy.relative_residual(), drift(&run).abs());
    assert!(figure <= 1e-6 && second <= 1e-6, "{figure:e} {second:e}");
}
