//! Issue 12 on the distributed (wave) string: the top drive as the top impedance Z_td(s).
//! Every expected number is a closed form, a second method or a published value.

use drillstab::distributed::exact::ExactLoop;
use drillstab::distributed::linear::DistributedModel;
use drillstab::distributed::top_drive::{first_torsional_mode_hz, rig_sections, rig_top_drive};
use drillstab::distributed::{DampingForm, Impedance, Wave};
use drillstab::params::rig::{DistributedOptions, RigDescription, parse_rig_toml};
use drillstab::quasi::chart::{CriticalConfig, critical_values_by, critical_values_of};
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
use drillstab::spectrum::Verdict;
use drillstab::top_drive::{TopDrive, TopDriveSpec, Tuning};
use num_complex::Complex64;

mod common;
use common::newton_on;
use std::f64::consts::PI;

fn well_a(axial: bool) -> RigDescription {
    let text = include_str!("../../../examples/well_a_distributed.toml");
    let mut rig = parse_rig_toml(text).unwrap().unwrap();
    let d = rig.distributed.unwrap();
    rig.distributed = Some(DistributedOptions { axial, ..d });
    rig
}

fn with_top(rig: &RigDescription, spec: Option<TopDriveSpec>) -> RigDescription {
    RigDescription {
        top_drive: spec,
        ..*rig
    }
}

fn t_u(rig: &RigDescription) -> f64 {
    1.0 / rig.torsional_frequency().unwrap()
}

fn sec(length: f64, j: f64, g: f64) -> drillstab::distributed::WaveSection {
    drillstab::distributed::WaveSection {
        length_m: length,
        polar_moment_m4: j,
        area_m2: 1e-2,
        shear_modulus_pa: g,
        youngs_modulus_pa: 2.6 * g,
        density_kg_per_m3: 7850.0,
    }
}

fn section_2_4(rpm: f64, r: f64, top: Impedance) -> DistributedModel {
    section_2_4_with_damping(rpm, r, top, 0.398)
}

/// [`section_2_4`] with the string's damping rate `k` (1/s).
fn section_2_4_with_damping(rpm: f64, r: f64, top: Impedance, k: f64) -> DistributedModel {
    use drillstab::distributed::linear::{BitLump, BitRock};
    let jp = PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0;
    let sections = vec![sec(2270.0, jp, 61e9), sec(230.0, 8.494e-5, 67e9)];
    let zeta = sections[0].impedance(Wave::Torsional);
    let omega0 = rpm * 2.0 * PI / 60.0;
    let n = 5.0;
    let tc0 = r * zeta * omega0;
    DistributedModel {
        sections,
        torsional_top: top,
        axial_top: None,
        torsional_damping_per_s: k,
        axial_damping_per_s: 0.0,
        bit: BitLump::default(),
        bit_rock: BitRock {
            cutting_stiffness_n_per_m: 1e8,
            torque_per_depth_n: tc0 * n / (2.0 * PI) / 1e-3,
            feed_per_radian_m: 1e-3,
            delay_s: 2.0 * PI / (n * omega0),
        },
    }
}

/// Newton on the quasi-polynomial from `start` (|step| ≤ 1e-11 |λ|).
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

/// The roots right of `floor` of a model (time unit `tu`), upper half plane, by imaginary part.
fn roots(m: &DistributedModel, tu: f64, floor: f64) -> Vec<Complex64> {
    let qp = m.quasi_polynomial(tu).unwrap();
    let s = quasi_spectrum(
        &qp,
        &QuasiConfig {
            floor: Some(floor),
            ..QuasiConfig::default()
        },
    )
    .unwrap();
    assert!(s.complete, "{:?}", s.notes);
    let mut r: Vec<Complex64> = s.roots.iter().map(|r| r.lambda()).collect();
    r.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
    r
}

/// The Well A rig (torsion only) at `rpm` and `wob` with a `[top_drive]` of `spec`.
fn model_at(rig: &RigDescription, rpm: f64, wob: f64) -> DistributedModel {
    let mut op = rig.operating.unwrap();
    op.rpm = rpm;
    op.weight_on_bit_n = Some(wob);
    DistributedModel::from_rig(rig, Some(op)).unwrap()
}

#[test]
fn rigid_and_very_stiff_pi_reproduce_the_rigid_top_roots() {
    let rig = well_a(false);
    let tu = t_u(&rig);
    // at 60 RPM and 55 kN (one unstable pair, one stable pair right of the floor)
    let rigid = model_at(&rig, 60.0, 55e3);
    let floor = -0.1; // right of c_D = −k t_u/2 = −0.1385 and of the PI's slow root −K_i t_u/K_p
    let want = roots(&rigid, tu, floor);
    assert!(want.len() >= 4, "{want:?}");
    // `controller = "rigid"` is the rigid top itself: the same impedance, the same roots
    let r = with_top(&rig, Some(TopDriveSpec::of(Tuning::Rigid, None)));
    let m = model_at(&r, 60.0, 55e3);
    assert_eq!(m.torsional_top, rigid.torsional_top);
    assert_eq!(roots(&m, tu, floor), want);
    // the stiff PI (K_p = 100ζ_p, K_i = 5 I_TD) on a top drive made heavier and stiffer by G:
    // Z_td = G(I s + K_p + K_i/s), r = (Z_td − ζ)/(Z_td + ζ) → 1 at every frequency, roots move
    // by O(1/G). (Scaling the gains alone, with I_TD fixed, puts the corner K_p/I_TD where the
    // top turns into an inertia at ~G·17 rad/s, and the count's tail beyond it: at G = 1e2 the
    // count right of −0.1 is refused as too large, `TooLarge { name: "floor" }`.)
    let zeta = rig_sections(&rig)[0].impedance(Wave::Torsional);
    let mut errors = Vec::new();
    for g in [1e2, 1e4, 1e6, 1e8] {
        let td = TopDrive::pi(2900.0 * g, 100.0 * zeta * g, 5.0 * 2900.0 * g).unwrap();
        let m = DistributedModel {
            torsional_top: Impedance::top_drive(&td).unwrap(),
            ..rigid.clone()
        };
        let got = roots(&m, tu, floor);
        assert_eq!(got.len(), want.len(), "G = {g}: {got:?}");
        let worst = want
            .iter()
            .map(|w| {
                got.iter()
                    .map(|z| (z - w).norm() / w.norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        errors.push(worst);
    }
    println!("worst relative root distance at G = 1e2, 1e4, 1e6, 1e8: {errors:?}");
    for w in errors.windows(2) {
        assert!(w[1] < w[0] / 50.0, "{errors:?}");
    }
    assert!(errors[3] <= 1e-8, "{errors:?}");
}

/// D(s) of the torsional loop evaluated independently of the rational impedance: the top
/// drive's Z_td from `TopDrive::impedance`, the sections' high-frequency transfer matrices
/// multiplied here from cosh/sinh, D = s(Z_bit) − gK_t(1 − e^{−s t_N}). Returns (D, scale).
fn independent_d(m: &DistributedModel, td: &TopDrive, s: Complex64) -> (Complex64, f64) {
    let z_td = td.impedance(s).unwrap();
    let (mut t, mut w) = (-z_td, Complex64::new(1.0, 0.0));
    for sec in &m.sections {
        let g = sec.travel_time(Wave::Torsional) * (s + 0.5 * m.torsional_damping_per_s);
        let z = sec.impedance(Wave::Torsional);
        (t, w) = (
            g.cosh() * t - z * g.sinh() * w,
            -g.sinh() / z * t + g.cosh() * w,
        );
    }
    let z_bit = -t / w;
    let b = &m.bit_rock;
    let cut = b.feed_per_radian_m * b.torque_per_depth_n * (1.0 - (-s * b.delay_s).exp());
    let a = s * s * m.bit.inertia_kg_m2 + s * z_bit;
    (a - cut, a.norm() + cut.norm())
}

#[test]
fn controlled_roots_are_zeros_of_an_independent_characteristic() {
    let rig = well_a(false);
    let tu = t_u(&rig);
    let mut checked = 0;
    for (name, bit_inertia) in [
        ("stiff", 0.0),
        ("soft_torque", 0.0),
        ("z_torque", 0.0),
        ("soft_torque", 300.0),
    ] {
        let mut r = with_top(
            &rig,
            Some(TopDriveSpec::of(
                Tuning::from_name(name).unwrap(),
                Some(2900.0),
            )),
        );
        r.distributed.as_mut().unwrap().bit_inertia_kg_m2 = bit_inertia;
        let m = model_at(&r, 60.0, 60e3);
        let td = rig_top_drive(&r, None).unwrap().unwrap();
        for l in roots(&m, tu, -0.1) {
            let s = l / tu;
            let (d, scale) = independent_d(&m, &td, s);
            assert!(
                d.norm() <= 1e-9 * scale,
                "{name}: |D({s})| = {:e} of {scale:e}",
                d.norm()
            );
            // and the library's complex transfer-matrix path in the same form
            let c = m.characteristic(s, DampingForm::HighFrequency);
            assert!(c.norm() <= 1e-9 * scale, "{name}: characteristic {c}");
            checked += 1;
        }
    }
    assert!(checked >= 12, "{checked}");
}

#[test]
fn soft_torque_reflection_is_smallest_at_the_wave_strings_first_mode() {
    let rig = well_a(false);
    let sections = rig_sections(&rig);
    let zeta = sections[0].impedance(Wave::Torsional);
    let f1 = first_torsional_mode_hz(&sections, 0.0).unwrap();
    // deep_strings.md §1.4(a): Well A fixed-top fundamental 0.226 Hz at 2500 m
    assert_eq!(format!("{f1:.3}"), "0.226");
    let spec = TopDriveSpec::of(Tuning::SoftTorque, Some(2900.0));
    let td = rig_top_drive(&with_top(&rig, Some(spec)), None)
        .unwrap()
        .unwrap();
    let (kp, ki) = td.gains().unwrap();
    assert!((ki / (2900.0 * (2.0 * PI * f1).powi(2)) - 1.0).abs() < 1e-14);
    let top = Impedance::top_drive(&td).unwrap();
    let r = |f: f64| {
        top.reflection_at(Complex64::new(0.0, 2.0 * PI * f), zeta)
            .norm()
    };
    // scan, then golden section around the smallest sample
    let k = (1..2000)
        .map(|k| k as f64 * 1e-3)
        .min_by(|a, b| r(*a).total_cmp(&r(*b)))
        .unwrap();
    let (mut a, mut b) = (k - 1e-3, k + 1e-3);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-12 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if r(c) < r(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let f_min = 0.5 * (a + b);
    assert!(
        (f_min / f1 - 1.0).abs() < 0.02,
        "minimum at {f_min} Hz, f_c = {f1}"
    );
    // the closed form of the gains: |K_p − ζ|/(K_p + ζ) = 3/5 at K_p = 4ζ
    let closed = (kp - zeta).abs() / (kp + zeta);
    assert!((r(f1) - closed).abs() < 1e-12 && (closed - 0.6).abs() < 1e-12);
    println!(
        "|r| minimal at {f_min:.6} Hz (f_c = {f1:.6} Hz), |r(f_c)| = {:.12}",
        r(f1)
    );
}

#[test]
fn inertia_only_top_drive_modes_satisfy_the_tan_relation() {
    use drillstab::distributed::linear::{BitLump, BitRock};
    use drillstab::distributed::{NaturalTop, natural_frequencies};
    // A pipe of length L (ζ, c) with a free bit under a free inertia I: the standing wave
    // θ = cos(k(L − x)) has θ'(L) = 0, and the top body obeys I θ̈(0) = GJ θ'(0), so
    // −Iω² cos kL = GJ k sin kL, i.e. (GJ k = ζω)
    //         ζ tan(ωL/c) = −I ω,
    // one root θ = ωL/c in each ((n − ½)π, nπ): between fixed–free and free–free.
    let pipe = sec(2000.0, 1.6e-5, 61e9);
    let (zeta, c, l) = (
        pipe.impedance(Wave::Torsional),
        pipe.wave_speed(Wave::Torsional),
        pipe.length_m,
    );
    for inertia in [100.0, 2900.0, 2e4] {
        let f = |theta: f64| zeta * theta.tan() + inertia * theta * c / l;
        let closed: Vec<f64> = (1..=4)
            .map(|n| {
                let n = n as f64;
                let (mut lo, mut hi) = ((n - 0.5) * PI + 1e-12, n * PI);
                for _ in 0..200 {
                    let m = 0.5 * (lo + hi);
                    if f(m) < 0.0 { lo = m } else { hi = m }
                }
                0.5 * (lo + hi) * c / l
            })
            .collect();
        // the inertia-only top drive (K_p = K_i = 0) through the distributed seam
        let td = TopDrive::pi(inertia, 0.0, 0.0).unwrap();
        let model = DistributedModel {
            sections: vec![pipe],
            torsional_top: Impedance::top_drive(&td).unwrap(),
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
        let scan = natural_frequencies(
            &[pipe],
            Wave::Torsional,
            NaturalTop::Inertia(inertia),
            0.0,
            4,
        )
        .unwrap();
        for (w, w_scan) in closed.iter().zip(&scan) {
            let root = newton(&qp, Complex64::new(0.0, w * (1.0 + 1e-3)));
            assert!(
                root.re.abs() < 1e-9 && (root.im / w - 1.0).abs() < 1e-10,
                "{root} vs i{w}"
            );
            assert!((w_scan / w - 1.0).abs() < 1e-12, "{w_scan} vs {w}");
        }
    }
}

/// The first stability change along x ∈ [lo, hi] of `model(x)` in the quasi-polynomial's
/// high-frequency damping form, and the same crossing in the exact √(s(s+k)) form (the
/// crossing root tracked by Newton on the complex transfer matrices, its real part bisected).
fn onset_both_forms(
    model: &(dyn Fn(f64) -> DistributedModel + Sync),
    lo: f64,
    hi: f64,
) -> (f64, f64) {
    let family = |x: f64| model(x).quasi_polynomial(1.0);
    let config = CriticalConfig {
        scan: 9,
        ..CriticalConfig::default()
    };
    let c = critical_values_of(&family, "x", lo, hi, &config).unwrap();
    assert_eq!(c[0].before, (Verdict::Stable, Some(0)));
    assert_eq!(c[0].after, (Verdict::Unstable, Some(2)));
    let x_hf = c[0].value;
    let s = quasi_spectrum(
        &family(x_hf * 1.0001).unwrap(),
        &QuasiConfig {
            floor: Some(-0.01),
            ..QuasiConfig::default()
        },
    )
    .unwrap();
    let start = s.roots[0].lambda();
    let re = |x: f64| newton_on(&model(x), DampingForm::Exact, start).re;
    let (mut a, mut b) = (0.7 * x_hf, 1.3 * x_hf);
    assert!(re(a) < 0.0 && re(b) > 0.0);
    while b - a > 1e-7 * x_hf {
        let m = 0.5 * (a + b);
        if re(m) < 0.0 { a = m } else { b = m }
    }
    (x_hf, 0.5 * (a + b))
}

#[test]
fn soft_torque_moves_the_stick_slip_onset_as_published() {
    const F_C: f64 = 0.226;
    // deep_strings.md §2.4 (Well A, G_c = 67 GPa, k = 0.398 1/s, N = 5, I_TD = 2900 kg m²):
    // R_crit = T_c0/(ζ_p ω₀) rigid 0.257 / 0.252 and SoftTorque (4ζ_p, f_c = f₁) 0.512 /
    // 0.537 at 40 / 160 RPM, soft 2ζ_p 0.442 at 40 RPM, "checked by Newton" in the exact
    // damped impedance.
    let jp = PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0;
    let sections = [sec(2270.0, jp, 61e9), sec(230.0, 8.494e-5, 67e9)];
    let zeta = sections[0].impedance(Wave::Torsional);
    let f1 = first_torsional_mode_hz(&sections, 0.0).unwrap();
    assert_eq!(format!("{f1:.3}"), "0.226");
    for (rpm, kp_factor, quoted) in [
        (40.0, None, 0.257),
        (40.0, Some(4.0), 0.512),
        (40.0, Some(2.0), 0.442),
        (160.0, None, 0.252),
        // quoted 0.537; at k = 0.398 exactly the exact form gives 0.53644, 6e-5 short of
        // rounding to it: the table was computed with k unrounded (all twelve quoted values
        // hold for k in [0.39811, 0.39816], which rounds to the quoted 0.398; not the damping
        // form, not a second mode:
        // `published_onset_table_holds_within_the_rounding_of_its_damping_rate`)
        (160.0, Some(4.0), 0.5364),
    ] {
        let top = match kp_factor {
            None => Impedance::rigid(),
            Some(a) => {
                Impedance::top_drive(&TopDrive::soft(2900.0, zeta, a, F_C).unwrap()).unwrap()
            }
        };
        let (hf, exact) = onset_both_forms(&|r| section_2_4(rpm, r, top.clone()), 0.1, 0.8);
        println!(
            "{rpm} RPM, K_p/ζ = {kp_factor:?}: R_crit exact {exact:.4}, high-frequency form {hf:.4}"
        );
        assert!(
            (exact - quoted).abs() <= 0.0005,
            "{rpm} RPM {kp_factor:?}: {exact} vs {quoted}"
        );
    }
    // the example rig (G = 61 GPa in both sections, 60 RPM): the onset weight on bit
    let rig = well_a(false);
    let soft = with_top(
        &rig,
        Some(TopDriveSpec::of(Tuning::SoftTorque, Some(2900.0))),
    );
    let w_f = rig.friction_weight_n();
    // along the cutting part x = W − W_f
    let (rigid_hf, rigid_exact) =
        onset_both_forms(&|x| model_at(&rig, 60.0, w_f + x), 100.0, 100e3);
    let (soft_hf, soft_exact) = onset_both_forms(&|x| model_at(&soft, 60.0, w_f + x), 100.0, 100e3);
    let [rigid_hf, rigid_exact, soft_hf, soft_exact] =
        [rigid_hf, rigid_exact, soft_hf, soft_exact].map(|x| x + w_f);
    println!(
        "Well A, 60 RPM, W_f = {:.3} kN: onset WOB rigid {:.3} kN, soft torque {:.3} kN (high-frequency form); exact form {:.3} -> {:.3} kN",
        w_f / 1e3,
        rigid_hf / 1e3,
        soft_hf / 1e3,
        rigid_exact / 1e3,
        soft_exact / 1e3
    );
    // the cutting part W − W_f ∝ R_crit roughly doubles in the exact form
    let ratio = (soft_exact - w_f) / (rigid_exact - w_f);
    assert!((1.8..2.2).contains(&ratio), "{ratio}");
    assert!(soft_hf > rigid_hf * 1.1);
}

/// The first R in [0.1, 0.8] where the §2.4 model at damping rate `k` turns unstable, by
/// bisection on the exact damping form's own count ([`ExactLoop::stability`]).
fn exact_onset(rpm: f64, top: &Impedance, k: f64) -> f64 {
    let config = CriticalConfig {
        scan: 9,
        tolerance: 1e-7,
        ..CriticalConfig::default()
    };
    let state = |r: f64| {
        ExactLoop::new(&section_2_4_with_damping(rpm, r, top.clone(), k), 1.0, None)?
            .stability(1e-9, &drillstab::Budget::unlimited())
    };
    let c = critical_values_by(&state, "R", 0.1, 0.8, &config).unwrap();
    assert_eq!(c[0].before, (Verdict::Stable, Some(0)), "{rpm} RPM, k {k}");
    c[0].value
}

#[test]
fn published_onset_table_holds_within_the_rounding_of_its_damping_rate() {
    // deep_strings.md §2.4's twelve onsets R_crit (rigid; SoftTorque 4ζ_p, 2ζ_p and matched
    // ζ_p at f_c = 0.226 Hz) in the exact damping form. At the quoted k = 0.398 1/s eleven
    // hold to their digit and SoftTorque at 160 RPM gives 0.53644 (0.537 quoted, 6e-5 below
    // the rounding threshold 0.5365). The table is consistent with its own parameters up to
    // their rounding: at k = 0.39813 (which the table rounds to 0.398; the window where all
    // twelve hold is [0.39811, 0.39816]) every quoted digit holds. The other roundings do not
    // explain it: f_c = 0.2259 Hz would fix 160 RPM but move 40 RPM to 0.513, ζ_p = 498.2
    // moves it by 3e-5, G_c = 61 GPa away (0.5358); only the 0.2226 Hz pair crosses there
    // (the next, 0.727 Hz, sits at Re = −0.0139 1/s), and the high-frequency form gives 0.4703.
    let jp = PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0;
    let zeta = sec(2270.0, jp, 61e9).impedance(Wave::Torsional);
    let soft =
        |a: f64| Impedance::top_drive(&TopDrive::soft(2900.0, zeta, a, 0.226).unwrap()).unwrap();
    let table = [
        (
            Impedance::rigid(),
            [(40.0, 0.257), (80.0, 0.253), (120.0, 0.252), (160.0, 0.252)],
        ),
        (
            soft(4.0),
            [(40.0, 0.512), (80.0, 0.531), (120.0, 0.536), (160.0, 0.537)],
        ),
    ];
    let others = [
        (soft(2.0), [(40.0, 0.442), (160.0, 0.463)]),
        (soft(1.0), [(40.0, 0.373), (160.0, 0.343)]),
    ];
    let rows: Vec<(&Impedance, f64, f64)> = table
        .iter()
        .flat_map(|(t, r)| r.iter().map(move |(rpm, q)| (t, *rpm, *q)))
        .chain(
            others
                .iter()
                .flat_map(|(t, r)| r.iter().map(move |(rpm, q)| (t, *rpm, *q))),
        )
        .collect();
    for (top, rpm, quoted) in &rows {
        let r = exact_onset(*rpm, top, 0.39813);
        println!("k = 0.39813, {rpm} RPM: R_crit {r:.5} (quoted {quoted})");
        assert!((r - quoted).abs() <= 0.0005, "{rpm} RPM: {r} vs {quoted}");
    }
    // at the rounded k the one row outside its digit
    let r = exact_onset(160.0, &soft(4.0), 0.398);
    assert!((r - 0.53644).abs() < 1e-5, "{r}");
}

#[test]
fn seeded_grid_of_top_drives_counts_outcomes() {
    use drillstab::quasi::roots::quasi_stability;
    // xorshift, seeded: reproducible without a dependency
    let mut state = 0x1234_5678_9abc_def1u64;
    let mut uniform = move |lo: f64, hi: f64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let base = well_a(false);
    let w_f = base.friction_weight_n();
    let tu = t_u(&base);
    let tunings = [
        Tuning::Stiff,
        Tuning::SoftTorque,
        Tuning::SoftSpeed,
        Tuning::ZTorque,
    ];
    let (mut stable, mut unstable, mut marginal) = (0, 0, 0);
    let (mut refused, mut too_large) = (Vec::new(), Vec::new());
    for case in 0..48 {
        let mut spec = TopDriveSpec::of(
            tunings[case % 4],
            Some(uniform(f64::ln(100.0), f64::ln(2e4)).exp()),
        );
        spec.kp_factor = Some(uniform(f64::ln(0.25), f64::ln(100.0)).exp());
        spec.f_c_hz = Some(uniform(f64::ln(0.05), f64::ln(2.0)).exp());
        if case % 5 == 0 {
            spec.ki = Some(0.0);
        }
        if case % 7 == 0 {
            spec.kp = Some(uniform(f64::ln(10.0), f64::ln(1e6)).exp());
        }
        if tunings[case % 4] == Tuning::ZTorque {
            spec.z_gain = Some(uniform(f64::ln(0.02), f64::ln(2.0)).exp());
            spec.highpass_s = Some(uniform(f64::ln(1.0), f64::ln(100.0)).exp());
        }
        // every sixth case out of range, one parameter at a time
        let bad = case % 6 == 5;
        if bad {
            match (case / 6) % 4 {
                0 => spec.inertia_kg_m2 = Some(-5.0),
                1 => spec.kp = Some(f64::NAN),
                2 => spec.f_c_hz = Some(0.0),
                _ => spec.ki = Some(2e12),
            }
        }
        let mut rig = with_top(&base, Some(spec));
        let mut op = rig.operating.unwrap();
        op.rpm = uniform(20.0, 200.0);
        op.weight_on_bit_n = Some(w_f + uniform(1e3, 100e3));
        rig.operating = Some(op);
        let result = DistributedModel::from_rig(&rig, None)
            .and_then(|m| m.quasi_polynomial(tu))
            .and_then(|qp| quasi_stability(&qp, 1e-9, &drillstab::Budget::unlimited()));
        match result {
            Ok((Verdict::Stable, Some(0))) => stable += 1,
            Ok((Verdict::Unstable, Some(n))) if n > 0 => unstable += 1,
            Ok((Verdict::Marginal, _)) => marginal += 1,
            Ok(other) => panic!("case {case}: inconsistent {other:?}"),
            // a corner K_p/I_TD far above the string's frequencies puts the count's tail far
            // out: refused before work with the estimate (issue 13), not answered wrongly
            Err(e @ drillstab::Error::TooLarge { .. }) if !bad => {
                let msg = e.to_string();
                assert!(msg.contains("more than the limit"), "case {case}: {msg}");
                too_large.push(msg);
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(bad, "case {case} {spec:?}: {msg}");
                assert!(msg.starts_with("top_drive."), "case {case}: {msg}");
                refused.push(msg);
            }
        }
        if bad {
            assert!(
                refused.len() == (case + 1) / 6,
                "case {case} was accepted: {spec:?}"
            );
        }
    }
    println!(
        "48 cases: {stable} stable, {unstable} unstable, {marginal} marginal, {} refused (bad input), {} too large to count",
        refused.len(),
        too_large.len()
    );
    for m in refused.iter().chain(&too_large) {
        println!("  {m}");
    }
    assert_eq!(refused.len(), 8);
    assert_eq!(marginal, 0);
    assert!(stable > 0 && unstable > 0, "{stable} {unstable}");
    assert!(too_large.len() <= 4, "{too_large:?}");
    // coupled (axial waves on, feed and hook load): the closed loop builds with finite
    // coefficients, and a P-only top drive under a hook load is refused by name
    let coupled = well_a(true);
    for (ki, hook) in [
        (None, false),
        (None, true),
        (Some(0.0), false),
        (Some(0.0), true),
    ] {
        let mut spec = TopDriveSpec::of(Tuning::SoftTorque, Some(2900.0));
        spec.ki = ki;
        let mut rig = with_top(&coupled, Some(spec));
        let mut op = rig.operating.unwrap();
        op.axial_boundary = hook.then_some(drillstab::AxialBoundary::HookLoad);
        rig.operating = Some(op);
        match DistributedModel::from_rig(&rig, None) {
            Ok(m) => {
                let qp = m.quasi_polynomial(tu).unwrap();
                let v = qp.eval(Complex64::new(0.3, 1.1));
                assert!(v.value.is_finite() && v.derivative.is_finite());
                assert!(!(ki == Some(0.0) && hook));
            }
            Err(e) => {
                assert!(ki == Some(0.0) && hook, "{e}");
                assert!(
                    e.to_string()
                        .starts_with("top_drive.ki must be > 0 under a hook load"),
                    "{e}"
                );
            }
        }
    }
}
