//! The nonlinear envelope (issue 9): classes consistent with the linear verdict, and the
//! bistable band confirmed by an independent start.

use drillstab::chart::{Axis, ChartConfig};
use drillstab::envelope::{Class, EnvelopeConfig, compute_envelope};
use drillstab::simulate::measures::measures;
use drillstab::simulate::{SimulationConfig, simulate};
use drillstab::{DimensionlessParams, Parameter, presets};

fn torsional() -> DimensionlessParams {
    DimensionlessParams {
        kappa: 1.0,
        ..presets::paper_typical()
    }
}

#[test]
fn classes_agree_with_the_linear_verdict_and_bistability_is_real() {
    let base = torsional();
    let x = Axis {
        parameter: Parameter::Omega,
        lo: 2.0,
        hi: 3.0,
        cells: 4,
    };
    let y = Axis {
        parameter: Parameter::Psi,
        lo: 0.05,
        hi: 0.3,
        cells: 6,
    };
    let e = compute_envelope(
        &base,
        x,
        y,
        &ChartConfig::default(),
        &EnvelopeConfig::default(),
    )
    .unwrap();
    assert_eq!(e.cells.len(), 24);
    assert_eq!(e.counts.iter().map(|(_, n)| n).sum::<usize>(), 24);
    for c in &e.cells {
        // a linearly unstable cell is never stable; bistable only where the steady state is
        // linearly stable
        if c.linearly_stable == Some(false) {
            assert_ne!(c.class, Class::Stable);
        }
        if c.class == Class::Bistable {
            assert_eq!(c.linearly_stable, Some(true));
            assert!(c.stick_fraction > 0.0 && c.ssi.unwrap() >= 1.0);
        }
        if c.class == Class::StickSlip {
            assert!(c.stick_fraction > 0.0);
        }
    }
    // the bistable band below the linear boundary at high speed: a second, independent start
    // (the bit all but stopped, not a continuation) lands on stick-slip too, while the small
    // disturbance dies out
    let bistable: Vec<usize> = (0..24)
        .filter(|&k| e.cells[k].class == Class::Bistable)
        .collect();
    assert!(!bistable.is_empty(), "counts {:?}", e.counts);
    let k = bistable[0];
    let p = DimensionlessParams {
        omega: x.centre(k % 4),
        psi: y.centre(k / 4),
        ..base
    };
    let run = |speed: f64, u0: f64| {
        let cfg = SimulationConfig {
            duration: 600.0,
            perturbation: u0,
            speed_perturbation: speed,
            until_settled: true,
            output_interval: 0.05,
            ..SimulationConfig::default()
        };
        let tr = simulate(&p, &cfg).unwrap();
        let advance = f64::from(p.n_blades) * p.omega / (2.0 * std::f64::consts::PI);
        measures(&tr, p.psi, advance)
    };
    let stopped = run(-0.999, 0.5);
    assert!(stopped.stick_fraction > 0.0, "{stopped:?}");
    let small = run(0.0, 1e-3);
    assert_eq!(small.stick_fraction, 0.0);
    assert!(small.ssi.unwrap() < 1e-2, "{small:?}");
}
