//! The closed forms of ERRATA §4 (and eq. 27 of the paper) against the root finder.
//!
//! Each lobe tip or foot is computed from the closed form alone: the crossing frequency and
//! critical parameter come from the formula, the rotary speed Ω of lobe m from the phase of
//! e^{−iωτ}. At that point the root finder must put a root on the imaginary axis at that
//! frequency (verdict marginal), and a small step in the critical parameter must move it to
//! either side.

use drillstab::DimensionlessParams;
use drillstab::characteristic::{CharacteristicFunction, DrillStringCharacteristic};
use drillstab::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};
use num_complex::Complex64;
use std::f64::consts::PI;

fn point(kappa: f64, c_axial: f64, c_torsional: f64, psi: f64, omega: f64) -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa,
        c_axial,
        c_torsional,
        psi,
        omega,
    }
}

fn verdict(p: &DimensionlessParams) -> Verdict {
    drill_string_spectrum(p, &SpectrumConfig::default())
        .unwrap()
        .verdict
}

/// Ω at which lobe m (m = 0, 1, …) has e^{−iωτ} = z at frequency ω (|z| = 1).
fn omega_for_phase(z: Complex64, omega_cross: f64, m: u32, n_blades: u32) -> f64 {
    let theta = (-z.arg()).rem_euclid(2.0 * PI);
    let tau = (theta + 2.0 * PI * f64::from(m)) / omega_cross;
    2.0 * PI / (f64::from(n_blades) * tau)
}

#[test]
fn torsional_lobes_all_touch_two_ct_one_minus_ct() {
    // κ = 1 (rigid axially): D = a₀(p_T − ΨE). Minimum Ψ = 2c_T(1 − c_T) at ω = √(1 − 2c_T).
    for ct in [0.05f64, 0.1, 0.25] {
        let psi_min = 2.0 * ct * (1.0 - ct);
        let w = (1.0 - 2.0 * ct).sqrt();
        let pt = Complex64::new(1.0 - w * w, 2.0 * ct * w);
        let z = 1.0 - pt / psi_min; // e^{−iωτ} on the boundary
        assert!(
            (z.norm() - 1.0).abs() < 1e-14,
            "closed form puts |e^(-i w tau)| = {}",
            z.norm()
        );
        for m in 0..4 {
            let omega = omega_for_phase(z, w, m, 4);
            let at = point(1.0, 0.05, ct, psi_min, omega);
            let s = drill_string_spectrum(&at, &SpectrumConfig::default()).unwrap();
            assert_eq!(
                s.verdict,
                Verdict::Marginal,
                "ct={ct} lobe {m}: {:?}",
                s.roots.first()
            );
            let top = s.roots.iter().find(|r| r.im > 0.0).unwrap();
            assert!(
                top.re.abs() < 1e-9 && (top.im - w).abs() < 1e-9,
                "ct={ct} m={m}: {top:?}"
            );
            // 1e-6 relative moves the root by ~1e-7, far outside the numerical uncertainty
            // (marginal only within 1e-9): the verdict must be confident on both sides.
            for eps in [1e-4, 1e-6] {
                let at = |f: f64| point(1.0, 0.05, ct, psi_min * f, omega);
                assert_eq!(
                    verdict(&at(1.0 - eps)),
                    Verdict::Stable,
                    "ct={ct} m={m} eps={eps}"
                );
                assert_eq!(
                    verdict(&at(1.0 + eps)),
                    Verdict::Unstable,
                    "ct={ct} m={m} eps={eps}"
                );
            }
        }
        // Below the minimum the torsional system is stable at every speed.
        for k in 0..40 {
            let omega = 0.05 * 1.2f64.powi(k);
            assert_eq!(
                verdict(&point(1.0, 0.05, ct, 0.999 * psi_min, omega)),
                Verdict::Stable,
                "Ω={omega}"
            );
        }
    }
}

#[test]
fn torsional_boundary_formula_holds_along_the_lobe() {
    // Ψ(ω) = [(1−ω²)² + 4c_T²ω²] / (2(1−ω²)) for ω ∈ (0, 1): a root at iω for the Ω of the phase.
    let ct: f64 = 0.1;
    for &w in &[0.3f64, 0.6, 0.8, 0.9] {
        let psi = ((1.0 - w * w).powi(2) + 4.0 * ct * ct * w * w) / (2.0 * (1.0 - w * w));
        let pt = Complex64::new(1.0 - w * w, 2.0 * ct * w);
        let z = 1.0 - pt / psi;
        assert!((z.norm() - 1.0).abs() < 1e-13);
        let omega = omega_for_phase(z, w, 1, 4);
        let p = point(1.0, 0.05, ct, psi, omega);
        let cf = DrillStringCharacteristic::new(&p).unwrap();
        let v = cf.eval(Complex64::new(0.0, w));
        assert!(v.value.norm() / v.scale < 1e-14, "D(iω) = {}", v.value);
        let s = drill_string_spectrum(&p, &SpectrumConfig::default()).unwrap();
        assert!(
            s.roots
                .iter()
                .any(|r| r.re.abs() < 1e-9 && (r.im - w).abs() < 1e-9)
        );
    }
}

/// Smallest Ψ at which the torsional system (κ = 1) is unstable at speed Ω, by bisection on
/// the verdict.
fn torsional_critical_psi(omega: f64, ct: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    while verdict(&point(1.0, 0.05, ct, hi, omega)) != Verdict::Unstable {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..45 {
        let mid = 0.5 * (lo + hi);
        if verdict(&point(1.0, 0.05, ct, mid, omega)) == Verdict::Unstable {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn large_speed_asymptote_is_approached_from_above() {
    // Eq. (28): Ψ → NΩc_T/π as Ω → ∞, from above (ERRATA §4).
    let ct = 0.05;
    let mut previous = f64::INFINITY;
    for omega in [20.0, 50.0, 200.0, 1000.0] {
        let asymptote = 4.0 * omega * ct / PI;
        let ratio = torsional_critical_psi(omega, ct) / asymptote;
        assert!(ratio > 1.0 && ratio < previous, "Ω={omega}: ratio {ratio}");
        previous = ratio;
    }
    assert!(previous < 1.001, "ratio at Ω = 1000 is {previous}");
}

#[test]
fn axial_lobe_tips_at_kappa_max() {
    // Ψ = 0: D = [a₀ + (1−κ)E]p_T. κ_max = 1 − 2c_A√(1 − c_A²) at ω = √(1 − 2c_A²)/ν.
    for ca in [0.05f64, 0.25] {
        let nu = 0.1;
        let kappa_max = 1.0 - 2.0 * ca * (1.0 - ca * ca).sqrt();
        let w = (1.0 - 2.0 * ca * ca).sqrt() / nu;
        let a0 = Complex64::new(kappa_max - nu * nu * w * w, 2.0 * ca * nu * w);
        let z = 1.0 + a0 / (1.0 - kappa_max);
        assert!((z.norm() - 1.0).abs() < 1e-13, "|z| = {}", z.norm());
        for m in 0..3 {
            let omega = omega_for_phase(z, w, m, 4);
            let s = drill_string_spectrum(
                &point(kappa_max, ca, 0.05, 0.0, omega),
                &SpectrumConfig::default(),
            )
            .unwrap();
            assert_eq!(s.verdict, Verdict::Marginal, "ca={ca} m={m}");
            let top = s.roots.iter().find(|r| r.im > 0.0).unwrap();
            assert!(
                top.re.abs() < 1e-9 && (top.im - w).abs() < 1e-8 * w,
                "{top:?}"
            );
            assert_eq!(
                verdict(&point(kappa_max + 1e-4, ca, 0.05, 0.0, omega)),
                Verdict::Stable
            );
            assert_eq!(
                verdict(&point(kappa_max - 1e-4, ca, 0.05, 0.0, omega)),
                Verdict::Unstable
            );
        }
    }
}

#[test]
fn axial_region_ends_at_omega_max_of_eq_27() {
    // κ = 0 foot of the principal lobe: crossing at ω = √(2 − 4c_A²)/ν, and eq. (27)
    // Ω_max = (1/(νN))·2π√(2 − 4c_A²)/(2π − arccos(4c_A² − 1)).
    for ca in [0.05f64, 0.25] {
        let nu = 0.1;
        let w = (2.0 - 4.0 * ca * ca).sqrt() / nu;
        let z = Complex64::new(1.0 - nu * nu * w * w, 2.0 * ca * nu * w);
        assert!((z.norm() - 1.0).abs() < 1e-13);
        let omega_phase = omega_for_phase(z, w, 0, 4);
        let omega_max = 1.0 / (nu * 4.0) * 2.0 * PI * (2.0 - 4.0 * ca * ca).sqrt()
            / (2.0 * PI - (4.0 * ca * ca - 1.0).acos());
        assert!(
            (omega_phase / omega_max - 1.0).abs() < 1e-12,
            "{omega_phase} vs {omega_max}"
        );
        let below = drill_string_spectrum(
            &point(0.0, ca, 0.05, 0.0, omega_max * (1.0 - 1e-3)),
            &SpectrumConfig::default(),
        )
        .unwrap();
        assert!(below.drift_root_removed);
        assert_eq!(below.verdict, Verdict::Unstable);
        for f in [1.001, 1.1, 2.0, 10.0] {
            assert_eq!(
                verdict(&point(0.0, ca, 0.05, 0.0, omega_max * f)),
                Verdict::Stable,
                "Ω = {f}·Ω_max"
            );
        }
    }
}

#[test]
fn no_axial_instability_above_kappa_max() {
    for ca in [0.05f64, 0.25] {
        let kappa_max = 1.0 - 2.0 * ca * (1.0 - ca * ca).sqrt();
        for k in 0..30 {
            let omega = 0.1 * 1.25f64.powi(k);
            assert_eq!(
                verdict(&point(kappa_max + 1e-3, ca, 0.05, 0.0, omega)),
                Verdict::Stable,
                "ca={ca} Ω={omega}"
            );
        }
    }
}
