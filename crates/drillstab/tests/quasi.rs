//! Any quasi-polynomial (issue 11, parts 1 and 3): roots, counts, the essential spectrum and
//! the verdict against closed forms (Lambert W, the neutral scalar chain, the torsional wave
//! model's limits) and a second method (the lumped pipeline, Newton from a grid).

use drillstab::quasi::chart::{CriticalConfig, critical_values};
use drillstab::quasi::count::count_right_of;
use drillstab::quasi::presets::{
    high_speed_critical_product, matched_top_critical_gain, torsional_wave, torsional_wave_template,
};
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
use drillstab::quasi::template::{Expr, QuasiTemplate, TermTemplate};
use drillstab::quasi::{EssentialMethod, QuasiPolynomial, Term};
use drillstab::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};
use drillstab::{Budget, DimensionlessParams, Error, presets};
use num_complex::Complex64;
use std::f64::consts::PI;

fn term(poly: &[f64], delay: f64) -> Term {
    Term {
        poly: poly.to_vec(),
        delay,
    }
}

fn floor_config(floor: f64) -> QuasiConfig {
    QuasiConfig {
        floor: Some(floor),
        ..QuasiConfig::default()
    }
}

/// D evaluated here from the terms, independently of the library's evaluation.
fn eval_terms(terms: &[Term], l: Complex64) -> (Complex64, f64) {
    let mut v = Complex64::new(0.0, 0.0);
    let mut scale = 0.0;
    for t in terms {
        let e = (-l * t.delay).exp();
        for (j, c) in t.poly.iter().enumerate() {
            v += c * l.powu(j as u32) * e;
            scale += c.abs() * l.norm().powi(j as i32) * e.norm();
        }
    }
    (v, scale)
}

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

/// λ − a − b e^{−λτ}: roots a + W_k(bτe^{−aτ})/τ.
fn lambert_qp(a: f64, b: f64, tau: f64) -> QuasiPolynomial {
    QuasiPolynomial::new(&[term(&[-a, 1.0], 0.0), term(&[-b], tau)], false).unwrap()
}

#[test]
fn lambert_w_roots_through_the_quasi_polynomial_path() {
    for &(a, b, tau, floor) in &[
        (0.0, -1.0, 1.0, -3.0),
        (-1.0, 0.5, 2.0, -2.5),
        (0.5, -2.0, 1.0, -2.0),
        (1.0, -3.0, 0.5, -6.0),
        (-2.0, -1.5, 3.0, -1.5),
        (0.2, 0.1, 5.0, -1.0),
    ] {
        let expected = lambert_roots(a, b, tau, floor);
        let s = quasi_spectrum(&lambert_qp(a, b, tau), &floor_config(floor)).unwrap();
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
        let want = if unstable == 0 {
            Verdict::Stable
        } else {
            Verdict::Unstable
        };
        assert_eq!(s.verdict, want, "a={a} b={b} tau={tau}");
        assert_eq!(s.essential.method, EssentialMethod::Retarded);
    }
}

#[test]
fn long_delays_raise_the_automatic_floor_or_are_refused() {
    // λ + e^{−100λ}: e^{−στ} at σ = −1 is e^{100}; the floor moves towards 0 until the
    // roots right of it are few enough, and the list is still every Lambert root there
    let s = quasi_spectrum(&lambert_qp(0.0, -1.0, 100.0), &QuasiConfig::default()).unwrap();
    assert!(s.floor > -1.0 && s.floor < 0.0, "floor {}", s.floor);
    assert!(s.complete, "{:?}", s.notes);
    let expected = lambert_roots(0.0, -1.0, 100.0, s.floor);
    assert_eq!(s.roots.len(), expected.len());
    for l in &expected {
        assert!(
            s.roots
                .iter()
                .any(|r| (r.lambda() - l).norm() <= 1e-10 * l.norm().max(1.0)),
            "Lambert root {l} not found"
        );
    }
    // x′ = −x(t − τ) is stable only for τ < π/2 (Hayes)
    assert_eq!(s.verdict, Verdict::Unstable);
    assert_eq!(
        s.unstable_count,
        Some(expected.iter().filter(|l| l.re > 0.0).count())
    );
    // τ = 1e5: even next to the axis about 1e9 roots; refused before work, naming the floor
    let err = quasi_spectrum(&lambert_qp(0.0, -1.0, 1e5), &QuasiConfig::default()).unwrap_err();
    assert!(
        matches!(&err, Error::TooLarge { name, .. } if name == "floor"),
        "{err}"
    );
}

#[test]
fn product_of_two_lambert_factors_has_both_root_sets() {
    // (λ − a₁ − b₁e^{−λτ₁})(λ − a₂ − b₂e^{−λτ₂}): four delays 0, τ₁, τ₂, τ₁ + τ₂
    let ((a1, b1, t1), (a2, b2, t2)) = ((0.0, -1.0, 1.0), (-0.5, 0.8, 2.3));
    let terms = [
        term(&[a1 * a2, -(a1 + a2), 1.0], 0.0),
        term(&[b1 * a2, -b1], t1),
        term(&[a1 * b2, -b2], t2),
        term(&[b1 * b2], t1 + t2),
    ];
    let floor = -1.5;
    let qp = QuasiPolynomial::new(&terms, false).unwrap();
    let s = quasi_spectrum(&qp, &floor_config(floor)).unwrap();
    let mut expected = lambert_roots(a1, b1, t1, floor);
    expected.extend(lambert_roots(a2, b2, t2, floor));
    assert!(s.complete, "{:?}", s.notes);
    assert_eq!(s.roots.len(), expected.len());
    for l in &expected {
        assert!(
            s.roots
                .iter()
                .any(|r| (r.lambda() - l).norm() <= 1e-10 * l.norm().max(1.0)),
            "Lambert root {l} not found"
        );
    }
}

fn assert_same_roots(p: &DimensionlessParams) {
    let lumped = drill_string_spectrum(p, &SpectrumConfig::default()).unwrap();
    assert!(lumped.complete);
    let qp = QuasiPolynomial::drill_string(p).unwrap();
    let s = quasi_spectrum(&qp, &floor_config(lumped.floor)).unwrap();
    assert!(s.complete, "{p:?}: {:?}", s.notes);
    assert_eq!(s.zero_deflated, lumped.drift_root_removed);
    assert_eq!(s.roots.len(), lumped.roots.len(), "{p:?}");
    for r in &lumped.roots {
        let d = s
            .roots
            .iter()
            .map(|q| (q.lambda() - r.lambda()).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d <= 1e-10 * r.lambda().norm().max(1.0),
            "{p:?}: root {} off by {d:e}",
            r.lambda()
        );
    }
    assert_eq!(s.verdict, lumped.verdict, "{p:?}");
    assert_eq!(s.unstable_count, lumped.unstable_count, "{p:?}");
}

#[test]
fn lumped_drill_string_through_the_new_path_gives_todays_roots() {
    assert_same_roots(&presets::cli_example());
    assert_same_roots(&presets::paper_typical());
    // κ = 0: the drift root λ = 0 is deflated on both paths
    assert_same_roots(&DimensionlessParams {
        kappa: 0.0,
        ..presets::cli_example()
    });
    assert_same_roots(&DimensionlessParams {
        psi: 0.5,
        omega: 3.0,
        ..presets::paper_typical()
    });
}

/// λ(1 + ηe^{−λ}) + a.
fn neutral_scalar(eta: f64, a: f64) -> QuasiPolynomial {
    QuasiPolynomial::new(&[term(&[a, 1.0], 0.0), term(&[0.0, eta], 1.0)], false).unwrap()
}

#[test]
fn neutral_scalar_chain_follows_its_closed_form_asymptotics() {
    // Roots of λ(1 + ηe^{−λ}) + a = 0 approach λ₀ = ln η + i(2m+1)π, where ηe^{−λ₀} = −1;
    // with λ = λ₀ + δ, (λ₀ + δ)(1 − e^{−δ}) = −a gives δ = −a/λ₀ + a²/(2λ₀²) + O(λ₀⁻³), so
    // Re δ ≈ c/Ω² with c = −a ln η − a²/2: the chain lies right of the essential line
    // Re = ln η when c > 0, left of it when c < 0.
    for &(eta, a) in &[(0.5, 0.3), (0.6, 0.4), (0.3, -0.4), (0.8, 1.0)] {
        let qp = neutral_scalar(eta, a);
        let e = qp.essential_spectrum();
        assert_eq!(e.method, EssentialMethod::SingleDelay);
        assert!((e.abscissa - eta.ln()).abs() <= 1e-15);
        // a floor between the chain and the essential line, to hold chain roots up to |λ₀| ≈ 30
        let c = -a * eta.ln() - 0.5 * a * a;
        let floor = eta.ln() + if c > 0.0 { 0.5 * c / 900.0 } else { 0.01 };
        let s = quasi_spectrum(&qp, &floor_config(floor)).unwrap();
        assert!(s.complete, "{:?}", s.notes);
        // every listed chain root above Im = 10 is the m-th of the asymptotic chain
        let mut checked = 0;
        for r in s.roots.iter().filter(|r| r.im > 8.0) {
            let m = ((r.im / PI - 1.0) / 2.0).round();
            let l0 = Complex64::new(eta.ln(), (2.0 * m + 1.0) * PI);
            let approx = l0 - a / l0 + a * a / (2.0 * l0 * l0);
            let err = (r.lambda() - approx).norm();
            let bound = 2.0 * a.abs() * (1.0 + a * a) / l0.norm().powi(3);
            assert!(err <= bound, "eta={eta} a={a} m={m}: {err:e} > {bound:e}");
            checked += 1;
        }
        if c > 0.0 {
            assert!(
                checked >= 3,
                "eta={eta} a={a}: {checked} chain roots checked"
            );
        } else {
            assert_eq!(
                checked, 0,
                "eta={eta} a={a}: the chain lies left of the essential line"
            );
        }
        // stability: no crossing at iω ≠ 0 for η < 1, so stable iff a > 0; for a < 0 one real
        // positive root, from f(0) = a < 0 < f(∞)
        if a > 0.0 {
            assert_eq!(s.verdict, Verdict::Stable);
            assert_eq!(s.unstable_count, Some(0));
        } else {
            assert_eq!(s.verdict, Verdict::Unstable);
            assert_eq!(s.unstable_count, Some(1));
            let f = |x: f64| x * (1.0 + eta * (-x).exp()) + a;
            let (mut lo, mut hi) = (0.0, 10.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid) < 0.0 { lo = mid } else { hi = mid }
            }
            assert!((s.roots[0].re - lo).abs() <= 1e-12 && s.roots[0].im == 0.0);
        }
    }
}

#[test]
fn essential_spectrum_at_or_right_of_zero_is_never_stable() {
    // η = 1: the chain sits on Re λ → 0
    let s = quasi_spectrum(&neutral_scalar(1.0, 0.5), &QuasiConfig::default()).unwrap();
    assert_eq!(s.verdict, Verdict::Marginal);
    assert!(s.essential.abscissa.abs() <= 1e-15);
    // η = 1.5: c_D = ln 1.5 > 0, infinitely many roots right of 0
    let s = quasi_spectrum(&neutral_scalar(1.5, 0.5), &QuasiConfig::default()).unwrap();
    assert_eq!(s.verdict, Verdict::Unstable);
    assert!((s.essential.abscissa - 1.5f64.ln()).abs() <= 1e-15);
    assert!(s.roots.iter().all(|r| r.re > s.floor));
    // a floor at the essential line is refused, naming the floor
    let err = quasi_spectrum(&neutral_scalar(0.5, 0.5), &floor_config(0.5f64.ln())).unwrap_err();
    assert!(
        matches!(&err, Error::InvalidParameter { name, .. } if name == "floor"),
        "{err}"
    );
}

#[test]
fn commensurate_and_independent_neutral_delays() {
    // A = 1 + 0.3e^{−λ} − 0.4e^{−2λ}: z = e^{−λ} solves 1 + 0.3z − 0.4z² = 0
    let qp = QuasiPolynomial::new(
        &[
            term(&[1.0, 1.0], 0.0),
            term(&[0.0, 0.3], 1.0),
            term(&[0.0, -0.4], 2.0),
        ],
        false,
    )
    .unwrap();
    let e = qp.essential_spectrum();
    assert!(matches!(e.method, EssentialMethod::Commensurate { .. }));
    let disc = (0.09f64 + 1.6).sqrt();
    let z = [(0.3 + disc) / 0.8, (0.3 - disc) / 0.8];
    let c = z
        .iter()
        .map(|z| -z.abs().ln())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((e.abscissa - c).abs() <= 1e-12, "{} vs {c}", e.abscissa);
    // Hale bound: 1 = 0.3e^{−x} + 0.4e^{−2x}
    let hb = -((-0.3 + (0.09f64 + 1.6).sqrt()) / 0.8).ln();
    assert!((e.strong_abscissa - hb).abs() <= 1e-12);
    // delays 1 and √2 (independent): the Hale bound is c_D
    let qp = QuasiPolynomial::new(
        &[
            term(&[1.0, 1.0], 0.0),
            term(&[0.0, 0.3], 1.0),
            term(&[0.0, -0.4], 2f64.sqrt()),
        ],
        false,
    )
    .unwrap();
    assert_eq!(qp.essential_spectrum().method, EssentialMethod::HaleBound);
}

/// A small seeded generator (splitmix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

#[test]
fn counts_agree_with_the_spectrum_on_random_neutral_quasi_polynomials() {
    let mut rng = Rng(11);
    for case in 0..12 {
        let n = 1 + case % 3;
        let delays = [0.0, rng.range(0.5, 2.0), rng.range(0.5, 3.0)];
        let mut terms = Vec::new();
        for (k, &d) in delays.iter().enumerate() {
            let mut poly: Vec<f64> = (0..=n).map(|_| rng.range(-2.0, 2.0)).collect();
            poly[n] = if k == 0 { 1.0 } else { rng.range(-0.4, 0.4) };
            terms.push(term(&poly, d));
        }
        let qp = QuasiPolynomial::new(&terms, false).unwrap();
        let c_d = qp.essential_spectrum().abscissa;
        let floor = c_d + 0.3;
        let s = quasi_spectrum(&qp, &floor_config(floor)).unwrap();
        assert!(s.complete, "case {case}: {:?}", s.notes);
        // every listed root is a root of D as evaluated here
        for r in &s.roots {
            let (v, scale) = eval_terms(&terms, r.lambda());
            assert!(
                v.norm() <= 1e-11 * scale,
                "case {case}: |D| = {:e}",
                v.norm()
            );
        }
        // the count on other lines (other contours) against the one list
        for k in 1..4 {
            let sigma = floor + 0.37 * k as f64;
            let listed = s.roots.iter().filter(|r| r.re > sigma).count();
            let count = count_right_of(&qp, sigma, &Budget::unlimited())
                .unwrap()
                .count;
            assert_eq!(count, listed, "case {case}: sigma = {sigma}");
        }
        // second method: Newton from a grid of seeds; every root it finds is listed
        for i in 0..12 {
            for j in 0..24 {
                let mut z = Complex64::new(floor + 0.25 * i as f64, 0.5 * j as f64);
                for _ in 0..50 {
                    let v = qp.eval(z);
                    z -= v.value / v.derivative;
                }
                let v = qp.eval(z);
                let converged = v.value.norm() <= 1e-12 * v.scale; // false for NaN
                if !converged || z.re <= floor + 1e-6 {
                    continue;
                }
                assert!(
                    s.roots
                        .iter()
                        .any(|r| (r.lambda() - z).norm() <= 1e-8 * z.norm().max(1.0)),
                    "case {case}: Newton found {z}, not listed"
                );
            }
        }
    }
}

#[test]
fn torsional_wave_essential_spectrum_and_deflated_zero() {
    for &eta in &[0.5, 0.7, 0.9] {
        for &k in &[0.05, 0.5, 2.0] {
            let qp = torsional_wave(eta, k, 0.8).unwrap();
            assert!(qp.deflates_zero());
            let (v, scale) = eval_terms(&qp.terms(), Complex64::new(0.0, 0.0));
            assert!(v.norm() <= 1e-15 * scale.max(1.0), "D(0) = {v}");
            let e = qp.essential_spectrum();
            assert!((e.abscissa - 0.5 * eta.ln()).abs() <= 1e-15);
            let s = quasi_spectrum(&qp, &QuasiConfig::default()).unwrap();
            assert!(s.complete, "{:?}", s.notes);
            assert!(s.roots.iter().all(|r| r.lambda().norm() > 1e-6));
        }
    }
    // small gain: stable (the chain at Re = ln(η)/2, s = 0 set aside)
    let s = quasi_spectrum(
        &torsional_wave(0.7, 0.05, 0.8).unwrap(),
        &QuasiConfig::default(),
    )
    .unwrap();
    assert_eq!(s.verdict, Verdict::Stable);
}

#[test]
fn matched_top_critical_gain_is_one_over_t_n() {
    // η = 0: s = K(1 − e^{−s t_N}); for K t_N < 1 |z| ≤ K t_N|1 − e^{−z}| ≤ K t_N |z| on Re ≥ 0
    for &ob in &[0.3, 0.8, 2.0] {
        let t = torsional_wave_template(0.0, 0.1, ob).unwrap();
        let kc = matched_top_critical_gain(ob);
        let c = critical_values(&t, "K", 0.01, 3.0 * kc, &CriticalConfig::default()).unwrap();
        assert_eq!(c.len(), 1, "omega_bar = {ob}: {c:?}");
        assert!(
            (c[0].value - kc).abs() <= 1e-9 * kc,
            "{} vs {kc}",
            c[0].value
        );
        assert_eq!(c[0].before.0, Verdict::Stable);
        assert_eq!(c[0].after.0, Verdict::Unstable);
    }
}

#[test]
fn high_speed_critical_gain_tends_to_the_closed_form() {
    // K t_N = a fixed, t_N → 0: D/s → (1 − a) + η(1 + a)e^{−2s}, whose chain crosses at
    // a = (1 − η)/(1 + η). The first root to cross is the slowest (ω ≈ π/2), where
    // (1 − e^{−st})/(st) = 1 − st/2 + (st)²/6 …: Re of it departs from 1 by O(t_N²), so
    // K_crit·t_N approaches the limit from above at second order.
    for &eta in &[0.5, 0.7, 0.9] {
        let limit = high_speed_critical_product(eta);
        let mut errors = Vec::new();
        for &ob in &[8.0, 16.0, 32.0] {
            let t = torsional_wave_template(eta, 0.1, ob).unwrap();
            let config = CriticalConfig {
                scan: 9,
                tolerance: 1e-10,
                ..CriticalConfig::default()
            };
            let (lo, hi) = (0.5 * limit * ob, 1.5 * limit * ob);
            let c = critical_values(&t, "K", lo, hi, &config).unwrap();
            let first = c.first().expect("a critical gain");
            assert_eq!(first.before.0, Verdict::Stable);
            assert_eq!(
                first.after,
                (Verdict::Unstable, Some(2)),
                "eta={eta} ob={ob}"
            );
            errors.push(first.value / ob - limit);
        }
        assert!(errors.iter().all(|&e| e > 0.0), "eta={eta}: {errors:?}");
        for k in 0..2 {
            let order = (errors[k] / errors[k + 1]).log2();
            assert!(
                (1.8..=2.2).contains(&order),
                "eta={eta}: order {order} ({errors:?})"
            );
        }
    }
}

#[test]
fn the_real_root_crosses_zero_at_k_t_n_equal_to_the_reflection_ratio() {
    // D(s)/s at s = 0 is (1 + η) − K t_N (1 − η): a real root passes through 0, changing the
    // count by one, exactly at K = Ω̄₀(1 + η)/(1 − η). Beyond it D/s < 0 at 0 and → 1 as
    // s → +∞, so the positive real roots are odd in number, the count (pairs aside) odd too.
    // At low speed (η = 0.5, Ω̄₀ = 0.06) it is the first instability.
    for &(eta, ob) in &[(0.5, 0.06), (0.7, 0.3), (0.9, 0.05)] {
        let k0 = ob * (1.0 + eta) / (1.0 - eta);
        let t = torsional_wave_template(eta, 0.1, ob).unwrap();
        let config = CriticalConfig {
            scan: 3,
            ..CriticalConfig::default()
        };
        let c = critical_values(&t, "K", 0.97 * k0, 1.03 * k0, &config).unwrap();
        let hit = c
            .iter()
            .find(|c| (c.value - k0).abs() <= 1e-9 * k0)
            .unwrap_or_else(|| panic!("eta={eta} ob={ob}: {c:?} misses {k0}"));
        let (a, b) = (hit.before.1.unwrap(), hit.after.1.unwrap());
        assert_eq!(a.abs_diff(b), 1, "eta={eta} ob={ob}: {hit:?}");
        assert_eq!(b % 2, 1, "eta={eta} ob={ob}: {hit:?}");
    }
    let t = torsional_wave_template(0.5, 0.1, 0.06).unwrap();
    let c = critical_values(&t, "K", 0.01, 0.3, &CriticalConfig::default()).unwrap();
    assert!((c[0].value - 0.18).abs() <= 1e-9, "{c:?}");
}

#[test]
fn bad_input_is_refused_with_the_field_named() {
    let err =
        QuasiPolynomial::new(&[term(&[1.0, 1.0], 0.0), term(&[0.5], -1.0)], false).unwrap_err();
    assert!(err.to_string().contains("term 2: delay"), "{err}");
    let err = QuasiPolynomial::new(&[term(&[1.0, 1.0], 0.0)], true).unwrap_err();
    assert!(err.to_string().contains("deflate_zero"), "{err}");
    // advanced: λe^{−λ} + 1
    let err =
        QuasiPolynomial::new(&[term(&[1.0], 0.0), term(&[0.0, 1.0], 1.0)], false).unwrap_err();
    assert!(err.to_string().contains("advanced"), "{err}");
    let err = Expr::parse("K*(eta", "term 1: poly[0]").unwrap_err();
    assert!(err.to_string().contains("term 1: poly[0]"), "{err}");
    let t = QuasiTemplate::new(
        vec![TermTemplate {
            poly: vec![Expr::parse("1/x", "t").unwrap(), Expr::Num(1.0)],
            delay: Expr::Num(0.0),
        }],
        vec![("x".into(), 0.0)],
        false,
    )
    .unwrap();
    let err = t.instantiate().unwrap_err();
    assert!(err.to_string().contains("term 1: poly[0]"), "{err}");
}

#[test]
fn the_fused_evaluation_equals_the_separate_ones() {
    let mut rng = Rng(5);
    for deflate in [false, true] {
        let qp = torsional_wave(0.7, 0.4, 0.6).unwrap();
        let terms = [
            term(&[1.0, -0.5, 1.0], 0.0),
            term(&[0.3, 0.2, 0.4], 1.3),
            term(&[-1.3, 0.1], 2.1),
        ];
        let other = QuasiPolynomial::new(&terms, false).unwrap();
        let q = if deflate { &qp } else { &other };
        for _ in 0..50 {
            let l = Complex64::new(rng.range(-1.0, 3.0), rng.range(-30.0, 30.0));
            let [g, dg, a, da] = q.eval_with_operator(l);
            let v = q.eval_reduced(l);
            let (a2, da2) = q.difference_operator(l);
            for (x, y) in [(g, v.value), (dg, v.derivative), (a, a2), (da, da2)] {
                assert!(
                    (x - y).norm() <= 1e-13 * v.scale.max(y.norm()),
                    "{l}: {x} vs {y}"
                );
            }
        }
    }
}
