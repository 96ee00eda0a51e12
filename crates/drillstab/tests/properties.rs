//! Properties that must hold for every parameter set (proptest with a fixed seed; failures
//! found are kept in `properties.proptest-regressions` and replayed first).

use approx::assert_relative_eq;
use drillstab::DimensionlessParams;
use drillstab::characteristic::{CharacteristicFunction, DrillStringCharacteristic};
use drillstab::linear_model::drill_string_system;
use drillstab::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};
use num_complex::Complex64;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn params() -> impl Strategy<Value = DimensionlessParams> {
    (
        1u32..=8,
        -2.0f64..0.0,
        0.0f64..=1.0,
        0.0f64..0.5,
        0.0f64..0.5,
        0.0f64..100.0,
        -2.0f64..3.0,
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

/// A parameter set and a point λ where e^{−λτ} stays representable (|Re λ|·τ ≤ 30).
fn params_and_lambda() -> impl Strategy<Value = (DimensionlessParams, Complex64)> {
    params().prop_flat_map(|p| {
        let left = (30.0 / p.delay()).min(3.0);
        ((-left)..3.0f64, -30.0f64..30.0).prop_map(move |(re, im)| (p, Complex64::new(re, im)))
    })
}

/// ν²·det Δ(λ) from the 4×4 matrices, by a separate LU (the general-system code path).
fn nu2_det(p: &DimensionlessParams, l: Complex64) -> Complex64 {
    let sys = drill_string_system(p).unwrap();
    sys.eval(l).value * p.nu * p.nu
}

proptest! {
    #![proptest_config(ProptestConfig { rng_seed: RngSeed::Fixed(0x5eed), ..ProptestConfig::with_cases(400) })]

    #[test]
    fn closed_form_equals_nu2_det_delta((p, l) in params_and_lambda()) {
        let cf = DrillStringCharacteristic::new(&p).unwrap();
        let v = cf.eval(l);
        let d = nu2_det(&p, l);
        // each side's rounding is bounded by ε times its own term scale
        let det_scale = drill_string_system(&p).unwrap().eval(l).scale * p.nu * p.nu;
        prop_assert!((v.value - d).norm() <= 1e-12 * v.scale.max(det_scale), "{} vs {}", v.value, d);
    }

    #[test]
    fn derivative_matches_central_difference((p, l) in params_and_lambda()) {
        let cf = DrillStringCharacteristic::new(&p).unwrap();
        // central differences with one Richardson step: error O(h⁴·τ⁵) + O(ε/h)
        let h = 1e-3 / (1.0 + p.delay());
        let central = |h: f64| (cf.eval(l + h).value - cf.eval(l - h).value) / (2.0 * h);
        let fd = (4.0 * central(0.5 * h) - central(h)) / 3.0;
        let d = cf.eval(l).derivative;
        let scale = cf.eval(l).scale * (p.delay() + 4.0) / l.norm().max(1.0);
        prop_assert!((fd - d).norm() <= 1e-6 * scale + 1e-6 * d.norm(), "{fd} vs {d}");
        // the general-system derivative (Jacobi's formula) agrees too
        let sys = drill_string_system(&p).unwrap();
        // (its rounding is bounded by ε times the LU path's own term scale, times 1 + τ)
        let dj = sys.eval(l).derivative * p.nu * p.nu;
        let det_scale = sys.eval(l).scale * p.nu * p.nu * (1.0 + p.delay());
        prop_assert!((dj - d).norm() <= 1e-10 * scale.max(det_scale), "{dj} vs {d}");
    }

    #[test]
    fn conjugate_symmetry((p, l) in params_and_lambda()) {
        let cf = DrillStringCharacteristic::new(&p).unwrap();
        let a = cf.eval(l).value;
        let b = cf.eval(l.conj()).value;
        prop_assert!((a.conj() - b).norm() <= 1e-14 * cf.eval(l).scale);
    }

    #[test]
    fn factorisations_and_static_value((p, l) in params_and_lambda()) {
        let e = 1.0 - (-l * p.delay()).exp();
        let a0 = p.nu * p.nu * l * l + 2.0 * p.c_axial * p.nu * l + p.kappa;
        let pt = l * l + 2.0 * p.c_torsional * l + 1.0;
        // κ = 1: D = a₀(p_T − ΨE) (pure torsion, ERRATA §1)
        let q = DimensionlessParams { kappa: 1.0, ..p };
        let cf = DrillStringCharacteristic::new(&q).unwrap();
        let a0q = p.nu * p.nu * l * l + 2.0 * p.c_axial * p.nu * l + 1.0;
        prop_assert!((cf.eval(l).value - a0q * (pt - p.psi * e)).norm() <= 1e-12 * cf.eval(l).scale);
        // Ψ = 0: D = [a₀ + (1−κ)E]p_T (pure axial)
        let q = DimensionlessParams { psi: 0.0, ..p };
        let cf = DrillStringCharacteristic::new(&q).unwrap();
        prop_assert!((cf.eval(l).value - (a0 + (1.0 - p.kappa) * e) * pt).norm() <= 1e-12 * cf.eval(l).scale);
        // D(0) = κ
        let cf = DrillStringCharacteristic::new(&p).unwrap();
        // the constant coefficients are formed as 1·(κ + 1 − κ) − Ψκ and Ψκ − (1 − κ): their
        // rounding is a few ε times the summands 1, κ and Ψκ (which may cancel to far less)
        let zero = cf.eval(Complex64::new(0.0, 0.0));
        prop_assert!((zero.value - p.kappa).norm() <= 8.0 * f64::EPSILON * (1.0 + p.kappa + p.psi * p.kappa));
    }

    #[test]
    fn matrices_reproduce_eqs_18_and_19(p in params(), x in prop::array::uniform4(-1.0f64..1.0), xd in prop::array::uniform4(-1.0f64..1.0)) {
        // x = [u̇, u, φ̇, φ]; (18): ν²ü + 2c_Aνu̇ + κu = (1−κ){−[u − u_d] + Ψ[φ − φ_d]},
        // (19): φ̈ + 2c_Tφ̇ + φ = −[u − u_d] + Ψ[φ − φ_d], with Q⁻¹ = 2c (ERRATA §1).
        let sys = drill_string_system(&p).unwrap();
        let rhs = |i: usize| (0..4).map(|j| sys.a(i, j) * x[j] + sys.b(i, j) * xd[j]).sum::<f64>();
        let cut = -(x[1] - xd[1]) + p.psi * (x[3] - xd[3]);
        let udd = ((1.0 - p.kappa) * cut - 2.0 * p.c_axial * p.nu * x[0] - p.kappa * x[1]) / (p.nu * p.nu);
        let pdd = cut - 2.0 * p.c_torsional * x[2] - x[3];
        prop_assert!((rhs(0) - udd).abs() <= 1e-12 * (1.0 + udd.abs()) / (p.nu * p.nu));
        prop_assert!((rhs(1) - x[0]).abs() == 0.0);
        prop_assert!((rhs(2) - pdd).abs() <= 1e-12 * (1.0 + pdd.abs() + p.psi));
        prop_assert!((rhs(3) - x[2]).abs() == 0.0);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { rng_seed: RngSeed::Fixed(0x5eed), ..ProptestConfig::with_cases(60) })]

    /// Over the whole range (Ω ∈ [0.01, 1000], N ∈ 1..8, κ ∈ [0, 1], ν ∈ [0.01, 1],
    /// Ψ ∈ [0, 100]): the polished roots right of the floor match the argument-principle
    /// count there, every root has residual ≤ 1e-12, and the verdict follows the count.
    #[test]
    fn spectral_roots_agree_with_the_count(p in params()) {
        let p = DimensionlessParams { c_axial: p.c_axial.max(0.01), c_torsional: p.c_torsional.max(0.01), ..p };
        let s = drill_string_spectrum(&p, &SpectrumConfig::default()).unwrap();
        prop_assert!(s.complete, "{p:?}: {:?}", s.notes);
        prop_assert!(s.roots.iter().all(|r| r.residual <= 1e-12));
        prop_assert!(s.roots.len() >= 2.min(s.count_right_of_floor.unwrap()));
        let n0 = s.unstable_count.unwrap();
        if let Some(ns) = s.spectral_unstable_count {
            prop_assert_eq!(ns, n0);
        }
        let expected = if n0 > 0 { Verdict::Unstable } else { Verdict::Stable };
        prop_assert_eq!(s.verdict, expected, "{:?}", s.notes);
    }
}

#[test]
fn hundreds_of_unstable_roots_all_located() {
    // A long delay (Ω = 0.05, Δτ = 31.4) with 160 roots in the right half-plane: with the floor
    // at 0 every one of them is located and polished, and the number equals the count.
    let p = DimensionlessParams {
        n_blades: 4,
        nu: 0.05,
        kappa: 0.3,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 5.0,
        omega: 0.05,
    };
    let config = SpectrumConfig {
        min_real_part: Some(0.0),
        ..SpectrumConfig::default()
    };
    let s = drill_string_spectrum(&p, &config).unwrap();
    assert!(s.complete, "{:?}", s.notes);
    let n0 = s.unstable_count.unwrap();
    assert!(n0 > 100);
    assert_eq!(s.spectral_unstable_count, Some(n0));
    // The rightmost root is real here: a third method, bisection on the sign of the real
    // function D(x) from its tail bound down to 0, must find the same largest real zero.
    assert_eq!(s.roots[0].im, 0.0);
    let cf = DrillStringCharacteristic::new(&p).unwrap();
    let d = |x: f64| cf.eval(Complex64::new(x, 0.0)).value.re;
    let (mut hi, step) = (cf.tail_frequency(0.0), 1e-3);
    while d(hi) * d(hi - step) > 0.0 {
        hi -= step;
        assert!(hi > 0.0, "no real root found");
    }
    let mut lo = hi - step;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if d(mid) * d(hi) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    assert_relative_eq!(s.spectral_abscissa, 0.5 * (lo + hi), max_relative = 1e-12);
}

/// Long-delay asymptotics (an independent estimate of the count): for large τ the roots near
/// the imaginary axis sit at spacing 2π/τ along the frequencies where |P₀(iω)| < |P₁(iω)|
/// (unstable side), so N(0) ≈ (τ/π)·|{ω > 0 : |P₀(iω)| < |P₁(iω)|}|, to within a couple of
/// roots per end of each such interval.
fn asymptotic_unstable_count(p: &DimensionlessParams) -> (f64, usize) {
    let cf = DrillStringCharacteristic::new(p).unwrap();
    let (p0, p1) = cf.polynomials();
    let ev = |c: &[f64], w: f64| {
        let z = Complex64::new(0.0, w);
        c.iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, &k| acc * z + k)
            .norm()
    };
    let (mut measure, mut intervals, mut inside, mut w) = (0.0, 0, false, 1e-9);
    while w < 1e4 {
        let dw = 1e-4 * (1.0 + w);
        let now = ev(p0, w) < ev(p1, w);
        if now {
            measure += dw;
        }
        if now && !inside {
            intervals += 1;
        }
        inside = now;
        w += dw;
    }
    (p.delay() / std::f64::consts::PI * measure, intervals)
}

#[test]
fn extreme_corners_of_the_range() {
    // Long delays with thousands of unstable roots: the automatic floor is raised above 0
    // until a dozen remain; those are located and match the count there, and the count at 0
    // agrees with the long-delay asymptotics. Short delays: stable, count 0.
    for (n, nu, kappa, psi, omega) in [
        (1, 0.01, 0.01, 10.0, 0.01),
        (8, 0.01, 0.0, 100.0, 0.01),
        (4, 1.0, 0.5, 0.0, 1000.0),
        (8, 1.0, 1.0, 100.0, 1000.0),
    ] {
        let p = DimensionlessParams {
            n_blades: n,
            nu,
            kappa,
            c_axial: 0.05,
            c_torsional: 0.05,
            psi,
            omega,
        };
        let s = drill_string_spectrum(&p, &SpectrumConfig::default()).unwrap();
        assert!(s.complete, "{p:?}: {:?}", s.notes);
        let count = s.unstable_count.unwrap();
        if omega < 1.0 {
            let (estimate, intervals) = asymptotic_unstable_count(&p);
            assert!(
                (count as f64 - estimate).abs() <= 2.0 * intervals as f64 + 2.0,
                "{p:?}: count {count}, asymptotic estimate {estimate:.1} over {intervals} intervals"
            );
            assert!(count > 1000);
        } else {
            assert_eq!(count, 0, "{p:?}");
        }
        let expected = if count > 0 {
            Verdict::Unstable
        } else {
            Verdict::Stable
        };
        assert_eq!(s.verdict, expected, "{p:?}");
        assert!(s.roots.len() >= 12 || s.floor <= -1.0);
    }
}
