//! The root finder on scalar DDEs x′ = a x + b x(t − τ), whose roots are known in closed form:
//! λ_k = a + W_k(bτe^{−aτ})/τ over the branches W_k of the Lambert W function (ERRATA §4),
//! and whose stability region is Hayes' (1950).

use drillstab::linear_model::LinearDelaySystem;
use drillstab::spectrum::{SpectrumConfig, Verdict, system_spectrum};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Lambert W on branch k by Halley's iteration on w e^w = z, started from the asymptotic
/// expansion (Corless et al. 1996, eq. 4.20) or, near the branch point, from its series.
fn lambert_w(k: i32, z: Complex64) -> Complex64 {
    let e = std::f64::consts::E;
    let near_branch_point = (z * e + 1.0).norm() < 2.0;
    let real_lower = z.im == 0.0 && z.re >= -1.0 / e && z.re < 0.0;
    let mut w = if near_branch_point && (k == 0 || (k == -1 && real_lower)) {
        // series about the branch point z = −1/e (Corless et al. eq. 4.22); on
        // (−1/e, 0) the real branch W_{−1} takes the other square root
        let p = (2.0 * (z * e + 1.0)).sqrt();
        let p = if k == -1 { -p } else { p };
        -1.0 + p - p * p / 3.0 + 11.0 / 72.0 * p * p * p
    } else if k == 0 && z.norm() < 1.0 {
        z
    } else {
        let l1 = z.ln() + Complex64::new(0.0, 2.0 * PI * f64::from(k));
        let l2 = l1.ln();
        l1 - l2 + l2 / l1
    };
    for _ in 0..100 {
        let ew = w.exp();
        let f = w * ew - z;
        let step = f / (ew * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
        w -= step;
        if step.norm() <= 1e-16 * w.norm().max(1.0) {
            break;
        }
    }
    w
}

fn lambert_roots(a: f64, b: f64, tau: f64, floor: f64) -> Vec<Complex64> {
    let z = Complex64::new(b * tau * (-a * tau).exp(), 0.0);
    let mut out: Vec<Complex64> = Vec::new();
    for k in -400..=400 {
        let w = lambert_w(k, z);
        // the closed form must itself be right: w e^w = z
        assert!(
            (w * w.exp() - z).norm() <= 1e-12 * z.norm().max(1.0),
            "W_{k}({z})"
        );
        let l = a + w / tau;
        if l.re > floor && !out.iter().any(|o| (o - l).norm() < 1e-9) {
            out.push(l);
        }
    }
    out.sort_by(|x, y| y.re.total_cmp(&x.re));
    out
}

fn scalar(a: f64, b: f64, tau: f64) -> LinearDelaySystem {
    LinearDelaySystem::new(vec![vec![a]], vec![vec![b]], tau).unwrap()
}

#[test]
fn x_prime_equals_minus_x_delayed_rightmost_pair() {
    // Published: the rightmost pair of x′ = −x(t − 1) is −0.318132 ± 1.337236i (W_0(−1)).
    let s = system_spectrum(&scalar(0.0, -1.0, 1.0), &SpectrumConfig::default()).unwrap();
    assert_eq!(s.verdict, Verdict::Stable);
    assert!(
        (s.roots[0].re - (-0.318132)).abs() < 5e-7,
        "{:?}",
        s.roots[0]
    );
    assert!((s.roots[0].im.abs() - 1.337236).abs() < 5e-7);
    assert!(
        (s.roots[1].im + s.roots[0].im).abs() < 1e-15,
        "conjugates both listed"
    );
}

#[test]
fn every_lambert_branch_in_the_window_is_found() {
    for &(a, b, tau, floor) in &[
        (0.0, -1.0, 1.0, -3.0),
        (-1.0, 0.5, 2.0, -2.5),
        (0.5, -2.0, 1.0, -2.0),
        (1.0, -3.0, 0.5, -6.0),
        (-2.0, -1.5, 3.0, -1.5),
        (0.2, 0.1, 5.0, -1.0),
        (-0.5, 0.3, 20.0, -0.3),
    ] {
        let expected = lambert_roots(a, b, tau, floor);
        let config = SpectrumConfig {
            min_real_part: Some(floor),
            ..SpectrumConfig::default()
        };
        let s = system_spectrum(&scalar(a, b, tau), &config).unwrap();
        assert!(s.complete, "a={a} b={b} tau={tau}: {:?}", s.notes);
        assert_eq!(s.roots.len(), expected.len(), "a={a} b={b} tau={tau}");
        for l in &expected {
            let hit = s
                .roots
                .iter()
                .any(|r| (r.lambda() - l).norm() <= 1e-10 * l.norm().max(1.0));
            assert!(hit, "a={a} b={b} tau={tau}: Lambert root {l} not found");
        }
        let unstable = expected.iter().filter(|l| l.re > 0.0).count();
        assert_eq!(s.unstable_count, Some(unstable));
    }
}

/// Hayes (1950): x′ = a x + b x(t − 1) is asymptotically stable iff a < 1, a + b < 0 and
/// b > −√(a² + ξ²), ξ ∈ (0, π) the root of ξ = a tan ξ (ξ = π/2 for a = 0).
fn hayes_stable(a: f64, b: f64) -> Option<bool> {
    if a >= 1.0 {
        return Some(false);
    }
    // ξ cot ξ = a, ξ cot ξ decreases from 1 to −∞ on (0, π): bisection.
    let (mut lo, mut hi) = (1e-12, PI - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid / mid.tan() > a {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let bound = -(a * a + lo * lo).sqrt();
    if (a + b).abs() < 0.02 || (b - bound).abs() < 0.02 || (a - 1.0).abs() < 0.02 {
        return None; // too close to the boundary to call
    }
    Some(a + b < 0.0 && b > bound)
}

#[test]
fn hayes_stability_region() {
    let mut checked = 0;
    for i in 0..25 {
        for j in 0..25 {
            let a = -3.0 + 4.2 * f64::from(i) / 24.0;
            let b = -4.0 + 6.0 * f64::from(j) / 24.0;
            let Some(stable) = hayes_stable(a, b) else {
                continue;
            };
            let s = system_spectrum(&scalar(a, b, 1.0), &SpectrumConfig::default()).unwrap();
            let expected = if stable {
                Verdict::Stable
            } else {
                Verdict::Unstable
            };
            assert_eq!(s.verdict, expected, "a={a} b={b}: {:?}", s.notes);
            checked += 1;
        }
    }
    assert!(checked > 500);
}

#[test]
fn a_two_dimensional_system_matches_its_scalar_factors() {
    // Block-diagonal 2×2: the roots are the union of the two scalar problems' roots.
    let sys = LinearDelaySystem::new(
        vec![vec![0.0, 0.0], vec![0.0, -1.0]],
        vec![vec![-1.0, 0.0], vec![0.0, 0.5]],
        1.0,
    )
    .unwrap();
    let floor = -3.0;
    let mut expected = lambert_roots(0.0, -1.0, 1.0, floor);
    expected.extend(lambert_roots(-1.0, 0.5, 1.0, floor));
    let config = SpectrumConfig {
        min_real_part: Some(floor),
        ..SpectrumConfig::default()
    };
    let s = system_spectrum(&sys, &config).unwrap();
    assert!(
        s.complete,
        "{:?} {} {} {:?}",
        s.notes, s.collocation_nodes, s.windows, s.roots
    );
    assert_eq!(s.roots.len(), expected.len());
    for l in &expected {
        assert!(
            s.roots
                .iter()
                .any(|r| (r.lambda() - l).norm() <= 1e-10 * l.norm().max(1.0))
        );
    }
}
