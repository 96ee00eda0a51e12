//! Crossings along lines (D-subdivision) against closed forms, against each other, and
//! against the argument-principle count on either side.

use drillstab::boundary::{CrossingConfig, Direction, crossings_along};
use drillstab::characteristic::DrillStringCharacteristic;
use drillstab::spectrum::count_roots_right_of;
use drillstab::{DimensionlessParams, Parameter};
use num_complex::Complex64;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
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

fn count(p: &DimensionlessParams) -> usize {
    count_roots_right_of(&DrillStringCharacteristic::new(p).unwrap(), 0.0)
        .unwrap()
        .count
}

#[test]
fn first_torsional_instability_is_two_ct_one_minus_ct_at_every_lobe_tip() {
    let ct: f64 = 0.05;
    let psi_min = 2.0 * ct * (1.0 - ct);
    let w = (1.0 - 2.0 * ct).sqrt();
    let z = 1.0 - Complex64::new(1.0 - w * w, 2.0 * ct * w) / psi_min;
    let theta = (-z.arg()).rem_euclid(2.0 * PI);
    for m in 0..4 {
        let omega = 2.0 * PI * w / (4.0 * (theta + 2.0 * PI * f64::from(m)));
        let base = point(1.0, 0.0, omega);
        let r =
            crossings_along(&base, Parameter::Psi, 0.0, 2.0, &CrossingConfig::default()).unwrap();
        assert!(!r.unstable_at_start);
        let first = r.first_instability.unwrap();
        assert!(
            (first / psi_min - 1.0).abs() < 1e-8,
            "lobe {m}: {first} vs {psi_min}"
        );
        let t = r.transitions[0];
        assert!((t.frequency - w).abs() < 1e-6, "{t:?}");
        assert_eq!(t.lobe, m + 1);
        assert!(r.counts_agree);
    }
}

#[test]
fn torsional_crossings_lie_on_the_closed_form_boundary() {
    // κ = 1: Ψ(ω) = [(1−ω²)² + 4c_T²ω²] / (2(1−ω²)) at every crossing, any Ω.
    let ct = 0.05;
    for omega in [0.15, 0.4, 1.0, 2.5, 7.0] {
        let r = crossings_along(
            &point(1.0, 0.0, omega),
            Parameter::Psi,
            0.0,
            30.0,
            &CrossingConfig::default(),
        )
        .unwrap();
        assert!(!r.transitions.is_empty());
        for t in &r.transitions {
            let w = t.frequency;
            let psi = ((1.0 - w * w).powi(2) + 4.0 * ct * ct * w * w) / (2.0 * (1.0 - w * w));
            assert!(
                (t.value / psi - 1.0).abs() < 1e-10,
                "Ω={omega}: {t:?} vs {psi}"
            );
        }
        assert!(r.counts_agree, "{:?}", r.notes);
    }
}

#[test]
fn walking_kappa_down_from_one_finds_kappa_max_at_the_axial_tip() {
    let (ca, nu): (f64, f64) = (0.05, 0.1);
    let kappa_max = 1.0 - 2.0 * ca * (1.0 - ca * ca).sqrt();
    let w = (1.0 - 2.0 * ca * ca).sqrt() / nu;
    let a0 = Complex64::new(kappa_max - nu * nu * w * w, 2.0 * ca * nu * w);
    let z = 1.0 + a0 / (1.0 - kappa_max);
    let theta = (-z.arg()).rem_euclid(2.0 * PI);
    let omega = 2.0 * PI * w / (4.0 * theta);
    let r = crossings_along(
        &point(1.0, 0.0, omega),
        Parameter::Kappa,
        1.0,
        0.0,
        &CrossingConfig::default(),
    )
    .unwrap();
    let first = r.first_instability.unwrap();
    assert!((first - kappa_max).abs() < 1e-8, "{first} vs {kappa_max}");
}

#[test]
fn the_axial_region_ends_at_omega_max() {
    // κ = 0, Ψ = 0, walking Ω down from 20: the first crossing is Ω_max of eq. (27).
    let (ca, nu): (f64, f64) = (0.05, 0.1);
    let omega_max = 1.0 / (nu * 4.0) * 2.0 * PI * (2.0 - 4.0 * ca * ca).sqrt()
        / (2.0 * PI - (4.0 * ca * ca - 1.0).acos());
    let r = crossings_along(
        &point(0.0, 0.0, 1.0),
        Parameter::Omega,
        20.0,
        0.5,
        &CrossingConfig::default(),
    )
    .unwrap();
    assert!(!r.unstable_at_start);
    let first = r.first_instability.unwrap();
    assert!(
        (first / omega_max - 1.0).abs() < 1e-8,
        "{first} vs {omega_max}"
    );
    assert_eq!(r.transitions[0].direction, Direction::Destabilizing);
}

#[test]
fn crossings_along_psi_reappear_along_omega() {
    let base = point(0.5, 0.0, 1.3);
    let r = crossings_along(&base, Parameter::Psi, 0.0, 30.0, &CrossingConfig::default()).unwrap();
    assert!(!r.transitions.is_empty());
    for t in &r.transitions {
        let q = point(0.5, t.value, 1.0);
        let s =
            crossings_along(&q, Parameter::Omega, 1.2, 1.4, &CrossingConfig::default()).unwrap();
        assert!(
            s.transitions
                .iter()
                .any(|u| (u.value - 1.3).abs() < 1e-8 && (u.frequency - t.frequency).abs() < 1e-7),
            "crossing {t:?} not found along omega: {:?}",
            s.transitions
        );
    }
}

fn base_params() -> impl Strategy<Value = DimensionlessParams> {
    (
        1u32..=8,
        -1.5f64..0.0,
        0.0f64..=1.0,
        0.01f64..0.3,
        0.01f64..0.3,
        0.0f64..20.0,
        -1.0f64..1.5,
    )
        .prop_map(|(n, lnu, kappa, ca, ct, psi, lomega)| DimensionlessParams {
            n_blades: n,
            nu: 10f64.powf(lnu),
            kappa,
            c_axial: ca,
            c_torsional: ct,
            psi,
            omega: 10f64.powf(lomega),
        })
}

fn line(p: DimensionlessParams, which: usize) -> (Parameter, f64, f64) {
    match which {
        0 => (Parameter::Psi, 0.0, 30.0),
        1 => (Parameter::Omega, 0.2 * p.omega, 5.0 * p.omega),
        2 => (Parameter::Kappa, 1.0, 0.0),
        3 => (Parameter::Nu, 0.5 * p.nu, 2.0 * p.nu),
        4 => (Parameter::CAxial, 0.01, 0.3),
        _ => (Parameter::CTorsional, 0.3, 0.01),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { rng_seed: RngSeed::Fixed(0xc055), ..ProptestConfig::with_cases(64) })]

    /// At every crossing the count of unstable roots changes by two across it (1e-4
    /// relative either side), in the stated direction (summing crossings that fall within
    /// the same step).
    #[test]
    fn count_steps_by_two_across_every_crossing(p in base_params(), which in 0usize..6) {
        let (vary, from, to) = line(p, which);
        let base = vary.with(&p, from);
        let r = crossings_along(&base, vary, from, to, &CrossingConfig::default()).unwrap();
        prop_assert!(r.counts_agree, "{:?}", r.notes);
        let up = to > from;
        for t in &r.transitions {
            let h = 1e-4 * t.value.abs().max(1e-3);
            let (before, after) = if up { (t.value - h, t.value + h) } else { (t.value + h, t.value - h) };
            if [before, after].iter().any(|&v| vary.with(&p, v).validate().is_err()) {
                continue; // the crossing sits within 1e-4 of the parameter's own range limit
            }
            let expected: i64 = r.transitions.iter()
                .filter(|u| (u.value - t.value).abs() <= h)
                .map(|u| if u.direction == Direction::Destabilizing { 2 } else { -2 })
                .sum();
            let c0 = count(&vary.with(&p, before)) as i64;
            let c1 = count(&vary.with(&p, after)) as i64;
            prop_assert_eq!(c1 - c0, expected, "{:?} at {} = {}: {:?}", p, vary.name(), t.value, t);
        }
    }
}
