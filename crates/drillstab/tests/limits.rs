//! Issue 13: limits checked before the work, the estimates behind them, the quick answers far
//! from the spectrum, and cancellation through a `Budget`.

use drillstab::boundary::{CrossingConfig, crossings_along};
use drillstab::budget::{MAX_COUNTED_ROOTS, MAX_LISTED_ROOTS};
use drillstab::characteristic::{CharacteristicFunction, DrillStringCharacteristic};
use drillstab::chart::{Axis, ChartConfig, compute_chart};
use drillstab::linear_model::LinearDelaySystem;
use drillstab::spectrum::{
    SpectrumConfig, Verdict, WORK_MARGIN, count_roots_right_of, drill_string_spectrum,
    system_spectrum,
};
use drillstab::{Budget, DimensionlessParams, Error, Parameter, presets};
use num_complex::Complex64;

fn long_delay(omega: f64) -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 1,
        nu: 0.01,
        kappa: 0.01,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 10.0,
        omega,
    }
}

/// (τ/π)·|{ω > 0 : |P₀(iω)| < |P₁(iω)|}| by its own sampling (fine uniform steps to 1e3; both
/// polynomials evaluated here from their coefficients), and the number of such intervals.
fn measured_estimate(p: &DimensionlessParams) -> (f64, usize) {
    let cf = DrillStringCharacteristic::new(p).unwrap();
    let (p0, p1) = cf.polynomials();
    let ev = |c: &[f64], w: f64| {
        let z = Complex64::new(0.0, w);
        c.iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, &k| acc * z + k)
            .norm()
    };
    let (mut measure, mut intervals, mut inside) = (0.0, 0, false);
    let dw = 1e-4;
    for k in 0..10_000_000 {
        let w = (k as f64 + 0.5) * dw;
        let now = ev(p0, w) < ev(p1, w);
        if now {
            measure += dw;
        }
        if now && !inside {
            intervals += 1;
        }
        inside = now;
    }
    (p.delay() / std::f64::consts::PI * measure, intervals)
}

#[test]
fn long_delay_estimate_matches_the_count_and_its_own_measure() {
    // Ω = 0.01, N = 1: Δτ = 628; the count right of 0 is in the thousands.
    let p = long_delay(0.01);
    let cf = DrillStringCharacteristic::new(&p).unwrap();
    let estimate = cf.long_delay_estimate(0.0, 1.0);
    let (measured, intervals) = measured_estimate(&p);
    // same set, edges located to 1e-4 here and by bisection there
    assert!(
        (estimate - measured).abs() <= 1e-4 * measured,
        "{estimate} vs {measured}"
    );
    let count = count_roots_right_of(&cf, 0.0).unwrap().count as f64;
    assert!(count > 1000.0);
    // the asymptotic criterion of tests/properties.rs: a couple of roots per interval end
    assert!(
        (count - estimate).abs() <= 2.0 * intervals as f64 + 2.0,
        "count {count}, estimate {estimate:.1}, {intervals} intervals"
    );
    // The work margin widens the band: the estimate with margin 8 is larger, and it
    // decreases as the line moves right.
    let work = cf.long_delay_estimate(0.0, WORK_MARGIN);
    assert!(work > estimate);
    assert!(cf.long_delay_estimate(1e-3, 1.0) < estimate);
    // Far right the delayed term vanishes (e^{−στ} = 0): nothing near the line.
    assert_eq!(cf.long_delay_estimate(10.0, WORK_MARGIN), 0.0);
    // Far left it overflows: unboundedly many.
    assert!(cf.long_delay_estimate(-1e9, 1.0).is_infinite());
}

#[test]
fn a_long_delay_is_refused_naming_omega_with_a_working_value() {
    // Ω = 1e-6, N = 1: Δτ = 6.3e6, an estimated ~1e8 roots near the axis.
    let p = long_delay(1e-6);
    let e = drill_string_spectrum(&p, &SpectrumConfig::default()).unwrap_err();
    let Error::TooLarge {
        name,
        value,
        estimate,
        limit,
        reason,
    } = &e
    else {
        panic!("{e}")
    };
    assert_eq!(
        (name.as_str(), *value, *limit),
        ("omega", 1e-6, MAX_COUNTED_ROOTS)
    );
    assert!(*estimate > 1e3 * MAX_COUNTED_ROOTS, "{estimate}");
    let suggested: f64 = reason
        .split("use omega >= about ")
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    // The estimate grows like the delay, 1/Ω: the suggestion is within the limit.
    let at = DimensionlessParams {
        omega: suggested,
        ..p
    };
    let cf = DrillStringCharacteristic::new(&at).unwrap();
    assert!(cf.long_delay_estimate(0.0, WORK_MARGIN) <= MAX_COUNTED_ROOTS);
    assert!(cf.long_delay_estimate(0.0, WORK_MARGIN) >= 0.1 * MAX_COUNTED_ROOTS);
    // Small ν at an ordinary delay: ν is to blame.
    let p = DimensionlessParams {
        nu: 1e-6,
        ..presets::cli_example()
    };
    let e = drill_string_spectrum(&p, &SpectrumConfig::default()).unwrap_err();
    assert!(
        matches!(&e, Error::TooLarge { name, .. } if name == "nu"),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with("nu = 1e-6: the axial roots near 1/nu = 1.000e6")
    );
}

#[test]
fn far_right_floor_is_answered_by_the_bound_and_far_left_refused() {
    let p = presets::cli_example();
    let cf = DrillStringCharacteristic::new(&p).unwrap();
    // The bound holds for the roots found by collocation + Newton (an independent method):
    // every root right of 0 has |λ| below it.
    let s = drill_string_spectrum(&p, &SpectrumConfig::default()).unwrap();
    let bound = cf.abscissa_bound();
    assert!(s.roots.iter().filter(|r| r.re > 0.0).count() == 6);
    for r in s.roots.iter().filter(|r| r.re > 0.0) {
        assert!(r.lambda().norm() < bound, "{r:?} vs {bound}");
    }
    for floor in [1e9, 1e308] {
        let s = drill_string_spectrum(
            &p,
            &SpectrumConfig {
                min_real_part: Some(floor),
                ..SpectrumConfig::default()
            },
        )
        .unwrap();
        assert!(s.complete && s.roots.is_empty());
        assert_eq!(s.count_right_of_floor, Some(0));
        assert_eq!(s.unstable_count, Some(6));
        assert_eq!(s.verdict, Verdict::Unstable, "{:?}", s.notes);
    }
    // Between the rightmost root (0.443) and the bound the count itself answers, and steps
    // over the quiet frequencies: a few thousand evaluations, not 4τ per unit of frequency.
    let c = count_roots_right_of(&cf, 0.5 * bound).unwrap();
    assert_eq!(c.count, 0);
    assert!(c.evaluations < 5000, "{}", c.evaluations);
    // Far left: refused, with a floor that lists about MAX_LISTED_ROOTS roots.
    let e = drill_string_spectrum(
        &p,
        &SpectrumConfig {
            min_real_part: Some(-1e9),
            ..SpectrumConfig::default()
        },
    )
    .unwrap_err();
    let Error::TooLarge { name, reason, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(name, "floor");
    let floor: f64 = reason
        .split("use a floor >= ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let s = drill_string_spectrum(
        &p,
        &SpectrumConfig {
            min_real_part: Some(floor),
            ..SpectrumConfig::default()
        },
    )
    .unwrap();
    assert!(s.complete, "{:?}", s.notes);
    let n = s.count_right_of_floor.unwrap();
    assert!(
        (MAX_LISTED_ROOTS / 4..=MAX_LISTED_ROOTS).contains(&n),
        "{n}"
    );
}

#[test]
fn a_positive_floor_answers_when_the_count_at_zero_is_out_of_reach() {
    // Ω = 1e-5 (Δτ = 6.3e5): too many roots near the axis to count right of 0, but none
    // right of Re λ = 1e-3 (all roots have Re λ ≤ ln max|P₁/P₀| / τ ≈ 1e-5).
    let p = long_delay(1e-5);
    let s = drill_string_spectrum(
        &p,
        &SpectrumConfig {
            min_real_part: Some(1e-3),
            ..SpectrumConfig::default()
        },
    )
    .unwrap();
    assert_eq!(s.count_right_of_floor, Some(0));
    assert_eq!(s.unstable_count, None);
    assert_eq!(s.verdict, Verdict::Marginal);
    assert!(
        s.notes.iter().any(|n| n.contains("not attempted")),
        "{:?}",
        s.notes
    );
}

#[test]
fn a_general_system_names_tau() {
    // x' = −x(t − τ) with τ = 1e9: the delay makes the roots uncountable.
    let sys = LinearDelaySystem::new(vec![vec![0.0]], vec![vec![-1.0]], 1e9).unwrap();
    let e = system_spectrum(&sys, &SpectrumConfig::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("tau = 1e9: the delay makes the roots too many"),
        "{e}"
    );
}

#[test]
fn a_cancelled_budget_stops_spectrum_line_and_chart() {
    let budget = Budget::new();
    budget.cancel();
    let p = presets::cli_example();
    let e = drill_string_spectrum(
        &p,
        &SpectrumConfig {
            budget: budget.clone(),
            ..SpectrumConfig::default()
        },
    )
    .unwrap_err();
    assert_eq!(e, Error::Cancelled);
    let e = crossings_along(
        &p,
        Parameter::Psi,
        0.0,
        10.0,
        &CrossingConfig {
            budget: budget.clone(),
            ..CrossingConfig::default()
        },
    )
    .unwrap_err();
    assert_eq!(e, Error::Cancelled);
    // A chart cancelled from another thread while it runs: it stops early with Cancelled,
    // having done part of the planned work.
    let budget = Budget::new();
    let watcher = {
        let b = budget.clone();
        std::thread::spawn(move || {
            while b.progress().0 < 50 {
                std::thread::yield_now();
            }
            b.cancel();
        })
    };
    let axis = |parameter, lo, hi| Axis {
        parameter,
        lo,
        hi,
        cells: 60,
    };
    let e = compute_chart(
        &p,
        axis(Parameter::Omega, 0.5, 5.0),
        axis(Parameter::Psi, 0.0, 10.0),
        &ChartConfig {
            budget: budget.clone(),
            ..ChartConfig::default()
        },
    )
    .unwrap_err();
    watcher.join().unwrap();
    assert_eq!(e, Error::Cancelled);
    let (done, total) = budget.progress();
    assert!(done >= 50 && done < total, "{done} of {total}");
}

#[test]
fn chart_size_is_refused_before_the_work() {
    let axis = |parameter, cells| Axis {
        parameter,
        lo: 0.5,
        hi: 1.0,
        cells,
    };
    let p = presets::cli_example();
    let e = compute_chart(
        &p,
        axis(Parameter::Omega, 100_000),
        axis(Parameter::Psi, 8),
        &ChartConfig::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "omega cells must be <= 20000 per axis, got 100000"
    );
    let e = compute_chart(
        &p,
        axis(Parameter::Omega, 5000),
        axis(Parameter::Psi, 5000),
        &ChartConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::TooLarge { name, value, .. } if name == "cells" && *value == 2.5e7),
        "{e}"
    );
    // Few cells but long delays: the cell counts together are refused before any is done.
    // The work estimate grows like the delay, 1/Ω; at Ω ∈ [3e-4, 1e-3] it is above 1e4 roots
    // per count in every cell (checked here on the cheap end), so 1e4 cells exceed 3e7.
    let cheap_end = DimensionlessParams { omega: 1e-3, ..p };
    let per_cell = DrillStringCharacteristic::new(&cheap_end)
        .unwrap()
        .long_delay_estimate(0.0, WORK_MARGIN);
    assert!(per_cell > 3e3, "{per_cell}");
    let e = compute_chart(
        &p,
        Axis {
            parameter: Parameter::Omega,
            lo: 3e-4,
            hi: 1e-3,
            cells: 100,
        },
        Axis {
            parameter: Parameter::Psi,
            lo: 0.0,
            hi: 10.0,
            cells: 100,
        },
        &ChartConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::TooLarge { name, estimate, limit, .. }
            if name == "cells" && *estimate > *limit && *limit == drillstab::budget::MAX_CHART_WORK),
        "{e}"
    );
}

#[test]
fn sweeps_are_bounded_and_cancellable_in_the_library() {
    use drillstab::simulate::SimulationConfig;
    use drillstab::simulate::sweep::{MAX_STEPS, MAX_SWEEP_TIME, sweep};
    let p = presets::cli_example();
    let config = SimulationConfig::default();
    // too many values: refused before any run, naming steps with the work it would be
    let values: Vec<f64> = (0..=MAX_STEPS).map(|k| 0.5 + k as f64 * 1e-3).collect();
    match sweep(&p, Parameter::Psi, &values, &config) {
        Err(Error::TooLarge { name, value, .. }) => {
            assert_eq!(name, "steps");
            assert_eq!(value, (MAX_STEPS + 1) as f64);
        }
        other => panic!("{other:?}"),
    }
    // too long: named by duration, 2·n·duration over the limit
    let long = SimulationConfig {
        duration: MAX_SWEEP_TIME,
        ..SimulationConfig::default()
    };
    match sweep(&p, Parameter::Psi, &[1.0, 2.0], &long) {
        Err(Error::TooLarge { name, estimate, .. }) => {
            assert_eq!(name, "duration");
            assert_eq!(estimate, 4.0 * MAX_SWEEP_TIME);
        }
        other => panic!("{other:?}"),
    }
    // a cancelled budget ends the sweep with Cancelled (not a line of failed runs)
    let budget = Budget::new();
    budget.cancel();
    let cancelled = SimulationConfig {
        budget,
        ..SimulationConfig::default()
    };
    assert!(matches!(
        sweep(&p, Parameter::Psi, &[1.0, 2.0], &cancelled),
        Err(Error::Cancelled)
    ));
}

#[test]
fn a_cancelled_map_stops_in_its_margin_search_too() {
    use drillstab::map::operating_point_within;
    use drillstab::params::rig::{Operating, RigDescription};
    let rig: RigDescription = toml::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/rgd_oil_well.toml"
        ))
        .unwrap(),
    )
    .unwrap();
    let op: Operating = rig.operating.unwrap();
    let axis = |parameter, lo, hi| Axis {
        parameter,
        lo,
        hi,
        cells: 10,
    };
    let (x, y) = (
        axis(Parameter::Omega, 0.5, 5.0),
        axis(Parameter::Psi, 0.1, 20.0),
    );
    let free = operating_point_within(&rig, op, &x, &y, &Budget::new()).unwrap();
    assert!(free.margin.wob_increase_kn.is_some() || free.margin.wob_decrease_kn.is_some());
    let budget = Budget::new();
    budget.cancel();
    assert!(matches!(
        operating_point_within(&rig, op, &x, &y, &budget),
        Err(Error::Cancelled)
    ));
}
