//! Issue 11 part 2: the distributed (wave) drill string, linear side. Every expected number
//! is a closed form, a second method (a lumped n-element chain, the lumped model's own
//! spectrum, the torsional preset) or a published table.

use drillstab::distributed::linear::{BitLump, BitRock, DistributedModel};
use drillstab::distributed::{
    DampingForm, Impedance, NaturalTop, Wave, WaveSection, natural_frequencies,
};
use drillstab::quasi::chart::{CriticalConfig, critical_values_of};
use drillstab::quasi::presets::torsional_wave;
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
use drillstab::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};
use num_complex::Complex64;

mod common;
use common::newton_on;
use std::f64::consts::PI;

fn section(length: f64, j: f64, g: f64) -> WaveSection {
    WaveSection {
        length_m: length,
        polar_moment_m4: j,
        area_m2: 1e-2,
        shear_modulus_pa: g,
        youngs_modulus_pa: 2.6 * g,
        density_kg_per_m3: 7850.0,
    }
}

/// Synthetic Well A as deep_strings.md §1.4(a) states it: 146.529/123.024 mm pipe and a
/// 230 m BHA of J_c = 8.494e-5 m⁴, one wave speed c = 2787.6 m/s (G = 61 GPa, ρ = 7850) in
/// both, at measured depth `md`. (With G_c = 67 GPa in the BHA the 1000 m row's period would
/// be 2.1145 s, quoted 2.11, not the table's 2.12; every other digit is the same.)
fn well_a(md: f64) -> Vec<WaveSection> {
    let jp = PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0;
    vec![
        section(md - 230.0, jp, 61e9),
        section(230.0, 8.494e-5, 61e9),
    ]
}

/// Second method: n lumped-mass elements per section (springs GJ/h, node inertias half of
/// each neighbour's ρJh, the top inertia on node 0 or node 0 held), eigenvalues of the
/// symmetric tridiagonal M^{-1/2} K M^{-1/2} by Sturm-sequence bisection.
fn chain_frequencies(
    sections: &[WaveSection],
    per: usize,
    top: NaturalTop,
    count: usize,
) -> Vec<f64> {
    let mut springs = Vec::new();
    let mut masses = vec![0.0];
    for s in sections {
        let h = s.length_m / per as f64;
        let k = s.shear_modulus_pa * s.polar_moment_m4 / h;
        let m = s.density_kg_per_m3 * s.polar_moment_m4 * h;
        for _ in 0..per {
            springs.push(k);
            *masses.last_mut().unwrap() += 0.5 * m;
            masses.push(0.5 * m);
        }
    }
    let fixed = matches!(top, NaturalTop::Fixed);
    if let NaturalTop::Inertia(i) = top {
        masses[0] += i;
    }
    // node j's diagonal: (k_{j−1} + k_j)/m_j; off-diagonal −k_j/√(m_j m_{j+1})
    let first = usize::from(fixed);
    let n = masses.len();
    let diag: Vec<f64> = (first..n)
        .map(|j| {
            let left = if j > 0 { springs[j - 1] } else { 0.0 };
            let right = if j < n - 1 { springs[j] } else { 0.0 };
            (left + right) / masses[j]
        })
        .collect();
    let off: Vec<f64> = (first..n - 1)
        .map(|j| springs[j] / (masses[j] * masses[j + 1]).sqrt())
        .collect();
    let below = |x: f64| {
        // eigenvalues < x: sign changes of the LDLᵀ pivots of T − xI
        let mut d = 1.0;
        let mut c = 0;
        for i in 0..diag.len() {
            let e2 = if i > 0 { off[i - 1].powi(2) } else { 0.0 };
            d = diag[i] - x - if i > 0 { e2 / d } else { 0.0 };
            if d == 0.0 {
                d = 1e-300;
            }
            if d < 0.0 {
                c += 1;
            }
        }
        c
    };
    let skip = usize::from(!fixed); // the rigid-body mode
    let hi0 = diag.iter().fold(0.0f64, |m, d| m.max(*d)) * 4.0;
    (skip..skip + count)
        .map(|k| {
            let (mut lo, mut hi) = (0.0, hi0);
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                if below(m) > k {
                    hi = m;
                } else {
                    lo = m;
                }
            }
            (0.5 * (lo + hi)).sqrt()
        })
        .collect()
}

#[test]
fn pipe_only_fixed_top_fundamental_is_four_l_over_c() {
    let s = [section(2000.0, 2.277e-5, 77e9)];
    let c = (77e9f64 / 7850.0).sqrt();
    let w = natural_frequencies(&s, Wave::Torsional, NaturalTop::Fixed, 0.0, 5).unwrap();
    for (k, w) in w.iter().enumerate() {
        // ω_k = (2k − 1)πc/(2L): cos(ωL/c) = 0
        let exact = (2 * k + 1) as f64 * PI * c / (2.0 * 2000.0);
        assert!((w / exact - 1.0).abs() < 1e-12, "mode {k}: {w} vs {exact}");
    }
    assert!((2.0 * PI / w[0] / (4.0 * 2000.0 / c) - 1.0).abs() < 1e-12);
    // free top, free bit: ω_k = kπc/L; axial waves at c_a = √(E/ρ)
    let w = natural_frequencies(&s, Wave::Axial, NaturalTop::Free, 0.0, 3).unwrap();
    let ca = (2.6 * 77e9f64 / 7850.0).sqrt();
    for (k, w) in w.iter().enumerate() {
        let exact = (k + 1) as f64 * PI * ca / 2000.0;
        assert!(
            (w / exact - 1.0).abs() < 1e-12,
            "axial mode {k}: {w} vs {exact}"
        );
    }
}

#[test]
fn well_a_fixed_top_fundamentals_match_the_table() {
    let s = well_a(2500.0);
    assert!((s[0].impedance(Wave::Torsional) - 498.3).abs() < 0.05);
    assert!((s[0].wave_speed(Wave::Torsional) - 2787.6).abs() < 0.05);
    // deep_strings.md §1.4(a), true J_c: (MD, f₁ Hz, T₁ s), quoted to 3 digits
    let table = [
        (1000.0, 0.473, 2.12),
        (1733.0, 0.305, 3.28),
        (2235.0, 0.248, 4.03),
        (2500.0, 0.226, 4.42),
        (3000.0, 0.194, 5.16),
        (4000.0, 0.151, 6.61),
    ];
    for (md, f, t) in table {
        let s = well_a(md);
        let w = natural_frequencies(&s, Wave::Torsional, NaturalTop::Fixed, 0.0, 1).unwrap()[0];
        let (f1, t1) = (w / (2.0 * PI), 2.0 * PI / w);
        assert!((f1 - f).abs() <= 0.0005, "MD {md}: f1 {f1} vs {f}");
        assert!((t1 - t).abs() <= 0.005, "MD {md}: T1 {t1} vs {t}");
        // the BHA lengthens the period beyond 4L/c of the pipe speed
        assert!(t1 > 4.0 * md / s[0].wave_speed(Wave::Torsional));
    }
}

#[test]
fn lumped_chains_converge_to_the_transfer_matrix_at_second_order() {
    let s = well_a(2500.0);
    let exact = natural_frequencies(&s, Wave::Torsional, NaturalTop::Fixed, 0.0, 3).unwrap();
    let mut errors = Vec::new();
    for per in [25, 50, 100, 200] {
        let w = chain_frequencies(&s, per, NaturalTop::Fixed, 3);
        errors.push(
            w.iter()
                .zip(&exact)
                .map(|(a, b)| (a / b - 1.0).abs())
                .fold(0.0, f64::max),
        );
    }
    for k in 0..3 {
        let order = (errors[k] / errors[k + 1]).log2();
        assert!((1.9..=2.1).contains(&order), "order {order}: {errors:?}");
    }
    assert!(errors[3] < 1e-4, "{errors:?}");
}

#[test]
fn free_top_drive_inertia_modes_by_two_methods() {
    // Top-drive inertia 2900 kg·m², no controller, Well A at 2500 m. The transfer matrix and
    // the lumped chain agree (0.2427, 0.7363, 1.2957, 1.8800 Hz). deep_strings.md quotes 0.207, 0.723, 1.288, 1.875 Hz: below the fixed-top
    // modes, which interlacing forbids (freeing one degree of freedom, the top, can only
    // raise the k-th non-zero mode above the constrained k-th: ω_k(fixed) ≤ ω_k(free) ≤
    // ω_{k+1}(fixed)), so the quoted first mode is not this model's.
    let s = well_a(2500.0);
    let top = NaturalTop::Inertia(2900.0);
    let free = natural_frequencies(&s, Wave::Torsional, top, 0.0, 4).unwrap();
    let fixed = natural_frequencies(&s, Wave::Torsional, NaturalTop::Fixed, 0.0, 5).unwrap();
    for k in 0..4 {
        assert!(
            fixed[k] < free[k] && free[k] < fixed[k + 1],
            "interlacing at {k}"
        );
    }
    // the chain's O(h²) error removed by Richardson extrapolation of 200 and 400 elements
    let (c1, c2) = (
        chain_frequencies(&s, 200, top, 4),
        chain_frequencies(&s, 400, top, 4),
    );
    for k in 0..4 {
        let richardson = (4.0 * c2[k] - c1[k]) / 3.0;
        assert!(
            (c2[k] / free[k] - 1.0).abs() < 5e-5,
            "{} vs {}",
            c2[k],
            free[k]
        );
        assert!(
            (richardson / free[k] - 1.0).abs() < 1e-7,
            "{richardson} vs {}",
            free[k]
        );
    }
}

/// One lossless pipe section of travel time T = L/c under a reflection η, no bit lumps, the
/// bit axially rigid, cut with the preset's gain K = g K_t T/ζ_t and delay t_N = T/Ω̄₀.
fn torsional_model(eta: f64, k: f64, omega_bar: f64) -> (DistributedModel, f64) {
    let s = section(2000.0, 2.277e-5, 61e9);
    let (t, zeta) = (s.travel_time(Wave::Torsional), s.impedance(Wave::Torsional));
    let model = DistributedModel {
        sections: vec![s],
        torsional_top: Impedance::reflection(eta, zeta).unwrap(),
        axial_top: None,
        torsional_damping_per_s: 0.0,
        axial_damping_per_s: 0.0,
        bit: BitLump::default(),
        bit_rock: BitRock {
            cutting_stiffness_n_per_m: 1e8,
            torque_per_depth_n: k * zeta / t / 1e-3,
            feed_per_radian_m: 1e-3,
            delay_s: t / omega_bar,
        },
    };
    (model, t)
}

fn sorted_roots(s: &drillstab::quasi::roots::QuasiSpectrum) -> Vec<Complex64> {
    let mut r: Vec<Complex64> = s.roots.iter().map(|r| r.lambda()).collect();
    r.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
    r
}

#[test]
fn physical_path_reproduces_the_torsional_wave_preset() {
    for &(eta, k, ob) in &[
        (0.7, 0.1, 1.0),
        (0.5, 0.4, 0.6),
        (0.9, 0.05, 2.0),
        (0.0, 0.5, 0.8),
    ] {
        let (model, t) = torsional_model(eta, k, ob);
        let ours = model.quasi_polynomial(t).unwrap();
        let preset = torsional_wave(eta, k, ob).unwrap();
        let (a, b) = (ours.essential_spectrum(), preset.essential_spectrum());
        assert!(
            (a.abscissa - b.abscissa).abs() <= 1e-12 * b.abscissa.abs().max(1.0)
                || a.abscissa == b.abscissa,
            "{a:?} vs {b:?}"
        );
        let config = QuasiConfig {
            floor: Some(if eta > 0.0 {
                0.9 * eta.ln() / 2.0
            } else {
                -3.0
            }),
            ..QuasiConfig::default()
        };
        let (sa, sb) = (
            quasi_spectrum(&ours, &config).unwrap(),
            quasi_spectrum(&preset, &config).unwrap(),
        );
        assert_eq!(sa.verdict, sb.verdict);
        assert_eq!(sa.count_right_of_floor, sb.count_right_of_floor);
        let (ra, rb) = (sorted_roots(&sa), sorted_roots(&sb));
        assert_eq!(ra.len(), rb.len(), "eta={eta}");
        assert!(!ra.is_empty(), "eta={eta}: {sa:?}");
        for (x, y) in ra.iter().zip(&rb) {
            assert!((x - y).norm() <= 1e-10 * y.norm().max(1.0), "{x} vs {y}");
        }
    }
}

#[test]
fn closed_forms_of_the_torsional_model_through_the_physical_path() {
    let config = CriticalConfig::default();
    // matched top η = 0: K_crit·t_N = 1; the real root through 0 at K = Ω̄₀(1 + η)/(1 − η)
    for &(eta, ob) in &[(0.0, 0.8), (0.5, 0.06)] {
        let k0 = ob * (1.0 + eta) / (1.0 - eta);
        let family = |k: f64| {
            let (m, t) = torsional_model(eta, k, ob);
            m.quasi_polynomial(t)
        };
        let c = critical_values_of(&family, "K", 0.5 * k0, 1.5 * k0, &config).unwrap();
        let first = c.first().expect("a crossing");
        assert!(
            (first.value - k0).abs() <= 1e-9 * k0,
            "eta={eta}: {c:?} vs {k0}"
        );
        assert_eq!(first.before.0, Verdict::Stable);
    }
    // high speed: K_crit·t_N → (1 − η)/(1 + η) from above at second order in t_N (the
    // preset's own test, here through sections, impedances and the bit law)
    let eta = 0.7;
    let limit = (1.0 - eta) / (1.0 + eta);
    let mut errors = Vec::new();
    for ob in [8.0, 16.0, 32.0] {
        let family = |k: f64| {
            let (m, t) = torsional_model(eta, k, ob);
            m.quasi_polynomial(t)
        };
        let config = CriticalConfig {
            scan: 9,
            tolerance: 1e-10,
            ..CriticalConfig::default()
        };
        let c =
            critical_values_of(&family, "K", 0.5 * limit * ob, 1.5 * limit * ob, &config).unwrap();
        errors.push(c[0].value / ob - limit);
    }
    assert!(errors.iter().all(|e| *e > 0.0), "{errors:?}");
    for k in 0..2 {
        let order = (errors[k] / errors[k + 1]).log2();
        assert!((1.8..=2.2).contains(&order), "order {order}: {errors:?}");
    }
    // s = 0 is a root for every K (η < 1) and is deflated: the count right of 0 stays 0
    let (m, t) = torsional_model(0.7, 0.05, 0.8);
    let s = quasi_spectrum(&m.quasi_polynomial(t).unwrap(), &QuasiConfig::default()).unwrap();
    assert!(s.zero_deflated);
    assert_eq!(s.verdict, Verdict::Stable);
    assert!(s.roots.iter().all(|r| r.lambda().norm() > 1e-6));
}

/// The RGD rig's lumped point (examples/rgd_oil_well.toml).
fn rgd_physical() -> drillstab::PhysicalParams {
    let text = include_str!("../../../examples/rgd_oil_well.toml");
    let rig = drillstab::params::rig::parse_rig_toml(text)
        .unwrap()
        .unwrap();
    rig.physical(None).unwrap()
}

/// A pipe of length L with the lumped stiffnesses k_T = GJ/L, k_A = EA/L held fixed, rigid
/// tops (rotary speed and feed imposed), the lumped inertia, mass and dashpots at the bit,
/// no distributed damping (so the quasi-polynomial is exact, and neutral with c_D = 0: the
/// string's own fixed–fixed modes are undamped).
fn short_string(p: &drillstab::PhysicalParams, length: f64) -> DistributedModel {
    let (g, e, rho) = (80e9, 210e9, 7850.0);
    DistributedModel {
        sections: vec![WaveSection {
            length_m: length,
            polar_moment_m4: p.torsional_stiffness_n_m_per_rad * length / g,
            area_m2: p.axial_stiffness_n_per_m * length / e,
            shear_modulus_pa: g,
            youngs_modulus_pa: e,
            density_kg_per_m3: rho,
        }],
        torsional_top: Impedance::rigid(),
        axial_top: Some(Impedance::rigid()),
        torsional_damping_per_s: 0.0,
        axial_damping_per_s: 0.0,
        bit: BitLump {
            inertia_kg_m2: p.inertia_kg_m2,
            mass_kg: p.mass_kg,
            torsional_damping_n_m_s_per_rad: p.torsional_damping_n_m_s_per_rad,
            axial_damping_n_s_per_m: p.axial_damping_n_s_per_m,
        },
        bit_rock: BitRock::from_physical(p).unwrap(),
    }
}

/// Newton on D from `start`, to |step| ≤ 1e-11|λ| (quadratic: the next step would be ~1e-22).
fn newton(qp: &drillstab::quasi::QuasiPolynomial, start: Complex64) -> Complex64 {
    let mut l = start;
    for _ in 0..100 {
        let v = qp.eval(l);
        let step = v.value / v.derivative;
        l -= step;
        if step.norm() <= 1e-11 * l.norm().max(1.0) {
            return l;
        }
    }
    panic!("Newton from {start} did not converge (at {l})");
}

#[test]
fn short_strings_converge_to_the_lumped_roots_at_second_order() {
    let p = rgd_physical();
    let d = p.to_dimensionless().unwrap();
    let lumped = drill_string_spectrum(&d, &SpectrumConfig::default()).unwrap();
    let omega_t = (p.torsional_stiffness_n_m_per_rad / p.inertia_kg_m2).sqrt();
    // the lumped roots right of −0.3 (units of ω_T): axial pair, torsional pair, real root
    let targets: Vec<Complex64> = lumped
        .roots
        .iter()
        .map(|r| r.lambda())
        .filter(|l| l.re > -0.3 && l.im >= 0.0)
        .collect();
    assert!(targets.len() >= 3, "{:?}", lumped.roots);
    let lengths = [40.0, 20.0, 10.0, 5.0];
    let mut errors = Vec::new();
    for &l in &lengths {
        let model = short_string(&p, l);
        let qp = model.quasi_polynomial(1.0 / omega_t).unwrap();
        // c_D = 0 (lossless string between a rigid top and the bit's inertia)
        assert!(qp.essential_spectrum().abscissa.abs() < 1e-9);
        let mut worst = 0.0f64;
        for t in &targets {
            let r = newton(&qp, *t);
            // the same root of D(s) through the complex transfer matrices
            let s = r * omega_t;
            let v = model.characteristic(s, DampingForm::Exact);
            let h = 1e-7 * s.norm();
            let dv = (model.characteristic(s + h, DampingForm::Exact)
                - model.characteristic(s - h, DampingForm::Exact))
                / (2.0 * h);
            assert!(
                (v / dv).norm() <= 1e-6 * s.norm(),
                "L = {l}: {r} not a root of D"
            );
            worst = worst.max((r - t).norm() / t.norm());
        }
        errors.push(worst);
    }
    println!("relative root errors at L = {lengths:?}: {errors:?}");
    for k in 0..lengths.len() - 1 {
        let order = (errors[k] / errors[k + 1]).log2();
        assert!((1.9..=2.1).contains(&order), "order {order}: {errors:?}");
    }
    // the error is the pipe-to-bit inertia ratio's order: ρJL/I = ρk_T L²/(G I)
    let ratio = 7850.0 * p.torsional_stiffness_n_m_per_rad * 25.0 / (80e9 * p.inertia_kg_m2);
    assert!(
        errors[3] < 10.0 * ratio && errors[3] > 0.01 * ratio,
        "{errors:?} vs {ratio}"
    );
}

/// Well A at 2500 m (pipe + BHA sections), rigid top, k = 0.398 s⁻¹ (30 % per round trip at
/// 2500 m), torsion only, cut at 60 RPM with N = 5 and T_c0/(ζ_p ω₀) = `r`.
fn well_a_torsional(r: f64) -> DistributedModel {
    let sections = well_a(2500.0);
    let zeta = sections[0].impedance(Wave::Torsional);
    let (omega0, n) = (2.0 * PI, 5.0);
    let tc0 = r * zeta * omega0;
    DistributedModel {
        sections,
        torsional_top: Impedance::rigid(),
        axial_top: None,
        torsional_damping_per_s: 0.398,
        axial_damping_per_s: 0.0,
        bit: BitLump::default(),
        bit_rock: BitRock {
            cutting_stiffness_n_per_m: 1e8,
            // g K_t = T_c0 N/(2π)
            torque_per_depth_n: tc0 * n / (2.0 * PI) / 1e-3,
            feed_per_radian_m: 1e-3,
            delay_s: 2.0 * PI / (n * omega0),
        },
    }
}

#[test]
fn high_frequency_damping_form_against_the_exact_one() {
    let model = well_a_torsional(0.2);
    let qp = model.quasi_polynomial(1.0).unwrap();
    // each factor is the lossless chain's (zeros on the axis: a self-adjoint string) shifted
    // by −k/2, so c_D = −0.199; the torus bound is above it by at most its grid margin
    let c_d = qp.essential_spectrum().abscissa;
    assert!(
        (-0.199..=-0.194).contains(&c_d),
        "{:?}",
        qp.essential_spectrum()
    );
    let spectrum = quasi_spectrum(
        &qp,
        &QuasiConfig {
            floor: Some(-0.15),
            ..QuasiConfig::default()
        },
    )
    .unwrap();
    assert!(spectrum.complete, "{:?}", spectrum.notes);
    let mut roots: Vec<Complex64> = spectrum
        .roots
        .iter()
        .map(|r| r.lambda())
        .filter(|l| l.im > 0.0)
        .collect();
    roots.sort_by(|a, b| a.im.total_cmp(&b.im));
    assert!(roots.len() >= 2, "{roots:?}");
    let mut scaled_shifts = Vec::new();
    for r in &roots {
        // the quasi-polynomial's roots are the roots of D through the complex transfer
        // matrices in the same (high-frequency) form
        let same = newton_on(&model, DampingForm::HighFrequency, *r);
        assert!((same - r).norm() <= 1e-8 * r.norm(), "{r} vs {same}");
        // the exact √(s(s+k)) form moves them by O(k/|s|) relative (ζ(s) = ζ(1 + k/2s + …),
        // √(s(s+k)) = s + k/2 − k²/8s + …): the shift times |s| is about constant
        let exact = newton_on(&model, DampingForm::Exact, *r);
        let shift = (exact - r).norm();
        assert!(shift < 0.01 * r.norm(), "{r} -> {exact}");
        scaled_shifts.push(shift * r.norm());
        println!("hf root {r} -> exact {exact}: shift {shift:.3e}");
    }
    let first = scaled_shifts[0];
    assert!(
        scaled_shifts
            .iter()
            .all(|x| (0.7..=1.4).contains(&(x / first))),
        "{scaled_shifts:?}"
    );
}

/// deep_strings.md §2.4's model: Well A at 2500 m with G_c = 67 GPa in the BHA, rigid top,
/// k = 0.398 s⁻¹, N = 5, at `rpm`, cut with R = T_c0/(ζ_p ω₀).
fn section_2_4(rpm: f64, r: f64) -> DistributedModel {
    let mut m = well_a_torsional(r);
    m.sections[1].shear_modulus_pa = 67e9;
    let omega0 = rpm * 2.0 * PI / 60.0;
    let zeta = m.sections[0].impedance(Wave::Torsional);
    m.bit_rock.torque_per_depth_n = r * zeta * omega0 * 5.0 / (2.0 * PI) / 1e-3;
    m.bit_rock.delay_s = 2.0 * PI / (5.0 * omega0);
    m
}

#[test]
fn rigid_top_stick_slip_onset_matches_the_published_row_in_the_exact_damping_form() {
    // deep_strings.md §2.4, rigid top: R_crit = 0.257 (0.220 Hz), 0.253, 0.252 at 40, 80,
    // 160 RPM ("checked by Newton"), A&vdW's exact damped impedance √(1 + k/s)
    for (rpm, quoted) in [(40.0, 0.257), (80.0, 0.253), (160.0, 0.252)] {
        // the quasi-polynomial (high-frequency form): the first crossing in R
        let family = |r: f64| section_2_4(rpm, r).quasi_polynomial(1.0);
        let config = CriticalConfig {
            scan: 9,
            ..CriticalConfig::default()
        };
        let c = critical_values_of(&family, "R", 0.1, 0.5, &config).unwrap();
        let r_hf = c[0].value;
        assert_eq!(c[0].before.0, Verdict::Stable);
        let s = quasi_spectrum(
            &family(r_hf * 1.0001).unwrap(),
            &QuasiConfig {
                floor: Some(-0.01),
                ..QuasiConfig::default()
            },
        )
        .unwrap();
        let start = s.roots[0].lambda();
        // the exact form: the same root tracked by Newton, its real part bisected in R
        let re = |r: f64| newton_on(&section_2_4(rpm, r), DampingForm::Exact, start).re;
        let (mut lo, mut hi) = (0.8 * r_hf, 1.2 * r_hf);
        assert!(re(lo) < 0.0 && re(hi) > 0.0);
        while hi - lo > 1e-7 {
            let m = 0.5 * (lo + hi);
            if re(m) < 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        let f = newton_on(&section_2_4(rpm, lo), DampingForm::Exact, start).im / (2.0 * PI);
        assert!(
            (lo - quoted).abs() <= 0.0005,
            "{rpm} RPM: exact R_crit {lo} vs {quoted}"
        );
        if rpm == 40.0 {
            assert!((f - 0.220).abs() <= 0.0005, "crossing at {f} Hz");
        }
        // the high-frequency form overestimates R_crit (the unsafe side): 2.4 % at 40 RPM,
        // 1.0 % at 80, 0.2 % at 160
        assert!(
            r_hf > lo && r_hf / lo - 1.0 < 0.03,
            "{rpm} RPM: hf {r_hf} vs exact {lo}"
        );
        println!("{rpm} RPM: R_crit exact {lo:.4} ({f:.4} Hz), high-frequency form {r_hf:.4}");
    }
}

#[test]
fn distributed_map_cells_follow_the_matched_top_closed_form() {
    use drillstab::distributed::map::{DistributedMapSpec, distributed_map};
    // a uniform lossless string under a matched top, torsion only: stable iff
    // T_c0 < ζ_t ω₀ (K t_N < 1), i.e. W < W_f + 2ζ ζ_t ω₀/a, a line in RPM
    let text = include_str!("../../../examples/well_a_distributed.toml");
    let mut rig = drillstab::params::rig::parse_rig_toml(text)
        .unwrap()
        .unwrap();
    rig.collars = drillstab::params::rig::Section {
        length_m: 230.0,
        ..rig.pipe
    };
    rig.distributed = Some(drillstab::params::rig::DistributedOptions {
        top_reflection: 0.0,
        axial: false,
        ..Default::default()
    });
    let zeta = WaveSection::tube(&rig.pipe, &rig.material).impedance(Wave::Torsional);
    let w_f = rig.friction_weight_n();
    let spec = DistributedMapSpec {
        rpm: (20.0, 200.0),
        wob_n: (w_f + 1e3, w_f + 2.0e5),
        cells: (24, 20),
        marginal_tolerance: 1e-9,
        damping: drillstab::distributed::DampingForm::Exact,
        budget: drillstab::Budget::unlimited(),
    };
    let m = distributed_map(&rig, &spec).unwrap();
    let mut unstable = 0;
    for (j, w) in m.wob_n.iter().enumerate() {
        for (i, r) in m.rpm.iter().enumerate() {
            let crit = w_f
                + 2.0 * rig.rock.cutting_force_ratio * zeta * r * 2.0 * PI
                    / 60.0
                    / rig.bit.radius_m;
            let state = m.states[j * m.rpm.len() + i];
            let want = if *w < crit {
                Verdict::Stable
            } else {
                Verdict::Unstable
            };
            assert_eq!(state, want, "{r} RPM, {w} N (critical {crit})");
            unstable += usize::from(state == Verdict::Unstable);
        }
    }
    assert!(
        unstable > 50 && unstable < 430,
        "{unstable} of 480 unstable"
    );
    // refusals name the range
    let bad = DistributedMapSpec {
        wob_n: (0.0, 1e5),
        ..spec.clone()
    };
    let e = distributed_map(&rig, &bad).unwrap_err().to_string();
    assert!(
        e.starts_with("wob must start above the wear-flat weight"),
        "{e}"
    );
}

#[test]
fn torus_abscissa_of_a_product_is_the_larger_factor_abscissa() {
    use drillstab::quasi::neutral::{EssentialMethod, TorusFactor, essential_spectrum};
    use drillstab::quasi::{QuasiPolynomial, Term};
    // A = (1 + a z₁)(1 + b z₂), z = e^{−λh}, h₂/h₁ = √2: zeros at Re = ln(a)/h₁ and ln(b)/h₂
    let (a, b, h1, h2): (f64, f64, f64, f64) = (0.6, 0.8, 1.0, 2f64.sqrt());
    let exact = (a.ln() / h1).max(b.ln() / h2);
    let factor = TorusFactor {
        bases: vec![h1, h2],
        terms: vec![
            (1.0, vec![0, 0]),
            (a, vec![1, 0]),
            (b, vec![0, 1]),
            (a * b, vec![1, 1]),
        ],
    };
    let expanded = [(1.0, 0.0), (a, h1), (b, h2), (a * b, h1 + h2)];
    let hale = essential_spectrum(&expanded);
    assert_eq!(hale.method, EssentialMethod::HaleBound);
    assert!(
        hale.abscissa > 0.0,
        "{hale:?}: the expanded Hale bound is right of 0"
    );
    // a neutral first-order quasi-polynomial with that operator: λA(λ) + 1
    let terms: Vec<Term> = expanded
        .iter()
        .map(|&(c, d)| Term {
            poly: if d == 0.0 { vec![1.0, c] } else { vec![0.0, c] },
            delay: d,
        })
        .collect();
    let qp = QuasiPolynomial::new(&terms, false)
        .unwrap()
        .with_factored_operator(std::slice::from_ref(&factor))
        .unwrap();
    let e = qp.essential_spectrum();
    assert_eq!(e.method, EssentialMethod::Torus);
    // an upper bound, tight to the grid's Lipschitz margin
    assert!(
        e.abscissa >= exact && e.abscissa - exact < 2e-3,
        "{e:?} vs {exact}"
    );
    // the two factors given separately: each a single delay, exact
    let one = |c: f64, h: f64| TorusFactor {
        bases: vec![h],
        terms: vec![(1.0, vec![0]), (c, vec![1])],
    };
    let qp2 = QuasiPolynomial::new(&terms, false)
        .unwrap()
        .with_factored_operator(&[one(a, h1), one(b, h2)])
        .unwrap();
    assert!((qp2.essential_spectrum().abscissa - exact).abs() < 1e-12);
    // factors whose product is not the operator are refused
    let err = QuasiPolynomial::new(&terms, false)
        .unwrap()
        .with_factored_operator(&[one(a, h1), one(0.5, h2)])
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("differs from the difference operator"),
        "{err}"
    );
    // counts right of a line between the true c_D and the Hale bound are possible now
    let s = quasi_spectrum(
        &qp,
        &QuasiConfig {
            floor: Some(exact + 0.05),
            ..QuasiConfig::default()
        },
    )
    .unwrap();
    assert!(s.complete, "{:?}", s.notes);
}

#[test]
fn too_many_sections_are_refused_with_the_estimate() {
    // Well A's six BHA sections (deep_strings.md §1.2) under 2270 m of pipe, coupled: up to
    // 2⁷ delay combinations per wave, 3·2⁷·2⁷ terms: refused before the product is formed
    let (mut model, _) = torsional_model(0.7, 0.1, 1.0);
    let pipe = model.sections[0];
    model.sections = std::iter::once(pipe)
        .chain(
            [19.08, 10.24, 57.24, 9.75, 95.4, 38.75]
                .iter()
                .enumerate()
                .map(|(i, &l)| section(l, 8.494e-5 * (1.0 + 0.1 * i as f64), 61e9)),
        )
        .collect();
    model.axial_top = Some(Impedance::rigid());
    let err = model.quasi_polynomial(1.0).unwrap_err();
    match &err {
        drillstab::Error::TooLarge {
            name,
            estimate,
            limit,
            ..
        } => {
            assert_eq!(name, "sections");
            assert!(*estimate > *limit, "{err}");
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("merge BHA sections"), "{err}");
    // torsion only, the same seven sections fit (2·2⁷ terms at most)
    model.axial_top = None;
    let qp = model.quasi_polynomial(1.0).unwrap();
    assert!(qp.terms().len() <= 2 * 128);
    // more than MAX_SECTIONS are refused outright
    model.sections = vec![pipe; drillstab::distributed::linear::MAX_SECTIONS + 1];
    let err = model.quasi_polynomial(1.0).unwrap_err().to_string();
    assert!(err.starts_with("sections = 13"), "{err}");
}

#[test]
fn overflowing_sections_are_refused_not_answered_with_nan() {
    // G/ρ overflows: c = ∞, travel time 0
    let mut s = section(1000.0, 2.277e-5, 1e300);
    s.density_kg_per_m3 = 1e-300;
    let err = natural_frequencies(&[s], Wave::Torsional, NaturalTop::Fixed, 0.0, 2)
        .unwrap_err()
        .to_string();
    assert!(err.contains("not finite and positive"), "{err}");
}

#[test]
fn closed_loop_without_cutting_has_the_natural_frequencies_of_an_inertial_top() {
    // no cutting gain (g K_t = 0): D̂ = s·f_t and f_t = N_t vanishes where T(L) = 0 at a free
    // bit, i.e. at the natural frequencies; the top drive 2900 kg·m² enters as the rational
    // impedance I s through the exponential-polynomial chain, the scan through the real
    // recursion: two paths to the same iω_k
    let sections = well_a(2500.0);
    let freq = natural_frequencies(
        &sections,
        Wave::Torsional,
        NaturalTop::Inertia(2900.0),
        0.0,
        4,
    )
    .unwrap();
    let model = DistributedModel {
        sections,
        torsional_top: Impedance::inertia(2900.0),
        axial_top: None,
        torsional_damping_per_s: 0.0,
        axial_damping_per_s: 0.0,
        bit: BitLump::default(),
        bit_rock: BitRock {
            cutting_stiffness_n_per_m: 0.0,
            torque_per_depth_n: 0.0,
            feed_per_radian_m: 0.0,
            delay_s: 0.2,
        },
    };
    let qp = model.quasi_polynomial(1.0).unwrap();
    for w in freq {
        let r = newton(&qp, Complex64::new(0.0, w * (1.0 + 1e-3)));
        assert!(
            r.re.abs() < 1e-9 && (r.im / w - 1.0).abs() < 1e-10,
            "{r} vs i{w}"
        );
    }
}

#[test]
fn merged_bha_keeps_a_split_section_and_the_low_modes() {
    use drillstab::distributed::merge_sections;
    // a uniform section split in three merges back to itself
    let s = section(230.0, 8.494e-5, 67e9);
    let parts: Vec<WaveSection> = [50.0, 80.0, 100.0]
        .iter()
        .map(|&l| WaveSection { length_m: l, ..s })
        .collect();
    let m = merge_sections(&parts).unwrap();
    for (a, b) in [
        (m.length_m, s.length_m),
        (m.polar_moment_m4, s.polar_moment_m4),
        (m.area_m2, s.area_m2),
        (m.shear_modulus_pa, s.shear_modulus_pa),
        (m.youngs_modulus_pa, s.youngs_modulus_pa),
        (m.density_kg_per_m3, s.density_kg_per_m3),
    ] {
        assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
    }
    // six BHA pieces of Well A's lengths (J within ±25 %) under 2270 m of pipe: merged, the
    // closed loop fits the torus method, and the fixed-top fundamental moves by 0.03 %
    // (the BHA is short against the mode's wavelength); higher modes move more
    let jp = PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0;
    let pipe = section(2270.0, jp, 61e9);
    let bha: Vec<WaveSection> = [19.08, 10.24, 57.24, 9.75, 95.4, 38.75]
        .iter()
        .enumerate()
        .map(|(i, &l)| section(l, 8.494e-5 * (0.75 + 0.1 * i as f64), 61e9))
        .collect();
    let full: Vec<WaveSection> = std::iter::once(pipe).chain(bha.iter().copied()).collect();
    let merged = vec![pipe, merge_sections(&bha).unwrap()];
    let f_full = natural_frequencies(&full, Wave::Torsional, NaturalTop::Fixed, 0.0, 3).unwrap();
    let f_merged =
        natural_frequencies(&merged, Wave::Torsional, NaturalTop::Fixed, 0.0, 3).unwrap();
    let rel: Vec<f64> = f_full
        .iter()
        .zip(&f_merged)
        .map(|(a, b)| (b / a - 1.0).abs())
        .collect();
    println!("relative change of the first three modes: {rel:?}");
    assert!(rel[0] < 1e-3, "{rel:?}");
}
