//! Issue 11, "exactness": the distributed string's verdict, roots and onset in the exact
//! damping form (`distributed::exact`), each against an independent truth — the
//! quasi-polynomial itself where the forms coincide (no damping), a frequency scan of the
//! exact D(iω) through the complex transfer matrices (D-subdivision), the wave simulation's
//! growth rate (its damping is the exact form), and Newton on the transfer-matrix D from the
//! exact roots over a seeded grid.

use drillstab::Budget;
use drillstab::distributed::exact::ExactLoop;
use drillstab::distributed::linear::{BitLump, BitRock, DistributedModel};
use drillstab::distributed::simulate::{
    WaveProblem, WaveSimConfig, WaveTrajectory, prony_pair, simulate_waves,
};
use drillstab::distributed::{DampingForm, Impedance, Wave, WaveSection};
use drillstab::params::rig::{RigDescription, parse_rig_toml};
use drillstab::quasi::chart::{CriticalConfig, critical_values_by, critical_values_of};
use drillstab::quasi::count::count_right_of;
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum, quasi_stability};
use drillstab::spectrum::Verdict;
use drillstab::top_drive::TopDrive;
use num_complex::Complex64;
use std::f64::consts::PI;

mod common;
use common::newton_on;

fn well_a() -> RigDescription {
    let text = include_str!("../../../examples/well_a_distributed.toml");
    parse_rig_toml(text).unwrap().unwrap()
}

fn t_u() -> f64 {
    1.0 / well_a().torsional_frequency().unwrap()
}

fn sec(length: f64, j: f64, g: f64) -> WaveSection {
    WaveSection {
        length_m: length,
        polar_moment_m4: j,
        area_m2: 1e-2,
        shear_modulus_pa: g,
        youngs_modulus_pa: 2.6 * g,
        density_kg_per_m3: 7850.0,
    }
}

/// deep_strings.md §2.4's model: Well A at 2500 m (2270 m pipe, G = 61 GPa, over a 230 m BHA,
/// G_c = 67 GPa), torsion only, k = `k` 1/s, N = 5, at `rpm`, cut with R = T_c0/(ζ_p ω₀).
fn section_2_4(rpm: f64, r: f64, k: f64, top: Impedance) -> DistributedModel {
    let jp = PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0;
    let sections = vec![sec(2270.0, jp, 61e9), sec(230.0, 8.494e-5, 67e9)];
    let zeta = sections[0].impedance(Wave::Torsional);
    let omega0 = rpm * 2.0 * PI / 60.0;
    let n = 5.0;
    DistributedModel {
        sections,
        torsional_top: top,
        axial_top: None,
        torsional_damping_per_s: k,
        axial_damping_per_s: 0.0,
        bit: BitLump::default(),
        bit_rock: BitRock {
            cutting_stiffness_n_per_m: 1e8,
            // g K_t = T_c0 N/(2π)
            torque_per_depth_n: r * zeta * omega0 * n / (2.0 * PI) / 1e-3,
            feed_per_radian_m: 1e-3,
            delay_s: 2.0 * PI / (n * omega0),
        },
    }
}

fn upper(roots: &[drillstab::spectrum::Root]) -> Vec<Complex64> {
    let mut v: Vec<Complex64> = roots
        .iter()
        .map(|r| r.lambda())
        .filter(|l| l.im >= 0.0)
        .collect();
    v.sort_by(|a, b| a.im.total_cmp(&b.im));
    v
}

#[test]
fn without_damping_the_exact_form_is_the_quasi_polynomial() {
    // k = 0: γ = Ts and ζ(s) = ζ, so the exact closed loop is the quasi-polynomial itself
    // (a second implementation: the chain in complex numbers with a forward derivative, not
    // the exponential-polynomial algebra); the top reflects with η = 0.7 so that c_D < 0
    let tu = t_u();
    let zeta =
        section_2_4(60.0, 0.3, 0.0, Impedance::rigid()).sections[0].impedance(Wave::Torsional);
    for (rpm, r) in [(40.0, 0.15), (60.0, 0.4), (120.0, 0.9)] {
        let top = Impedance::reflection(0.7, zeta).unwrap();
        let m = section_2_4(rpm, r, 0.0, top);
        let exact = ExactLoop::new(&m, tu, None).unwrap();
        let qp = exact.quasi_polynomial();
        for l in [
            Complex64::new(0.3, 0.2),
            Complex64::new(-0.05, 4.0),
            Complex64::new(0.0, 40.0),
        ] {
            let want = qp.eval_reduced(l);
            for form in [DampingForm::Exact, DampingForm::HighFrequency] {
                let (v, d) = exact.reduced(l, form);
                assert!(
                    (v - want.value).norm() <= 1e-12 * want.scale,
                    "{form:?} {l}"
                );
                assert!((d - want.derivative).norm() <= 1e-11 * want.derivative.norm().max(1.0));
            }
        }
        let config = QuasiConfig::default();
        let hf = quasi_spectrum(qp, &config).unwrap();
        let s = exact.spectrum(&config).unwrap();
        assert!(s.exact.complete, "{:?}", s.exact.notes);
        assert_eq!(s.exact.verdict, hf.verdict);
        assert_eq!(s.exact.unstable_count, hf.unstable_count);
        assert_eq!(s.exact.count_right_of_floor, hf.count_right_of_floor);
        let (a, b) = (upper(&s.exact.roots), upper(&hf.roots));
        assert_eq!(a.len(), b.len());
        assert!(!a.is_empty());
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).norm() <= 1e-10 * y.norm(), "{x} vs {y}");
        }
        println!(
            "undamped, {rpm} RPM, R = {r}: {} roots, verdict {:?} in both forms",
            a.len() * 2,
            hf.verdict
        );
    }
}

#[test]
fn exact_counts_equal_the_continued_roots_and_a_second_newton() {
    // Well A torsion only at the §2.4 damping: every exact root is a zero of D(s) evaluated
    // independently (transfer matrices, Newton with a central difference), and the count on
    // lines between the roots steps by their number
    let tu = t_u();
    let m = section_2_4(40.0, 0.25, 0.398, Impedance::rigid());
    let exact = ExactLoop::new(&m, tu, None).unwrap();
    let s = exact
        .spectrum(&QuasiConfig {
            floor: Some(-0.1),
            ..QuasiConfig::default()
        })
        .unwrap();
    assert!(s.exact.complete, "{:?}", s.exact.notes);
    assert!(s.exact.roots.len() >= 4);
    for r in &s.exact.roots {
        let l = r.lambda();
        let second = newton_on(&m, DampingForm::Exact, l / tu) * tu;
        assert!((second - l).norm() <= 1e-9 * l.norm(), "{l} vs {second}");
        assert!(r.residual < 1e-12);
    }
    let mut res: Vec<f64> = s.exact.roots.iter().map(|r| r.re).collect();
    res.dedup();
    for w in res.windows(2) {
        let sigma = 0.5 * (w[0] + w[1]);
        let n = exact
            .count_right_of(sigma, &Budget::unlimited())
            .unwrap()
            .count;
        let want = s.exact.roots.iter().filter(|r| r.re > sigma).count();
        assert_eq!(n, want, "line {sigma}");
    }
}

/// The first R at which the §2.4 model (rigid top, exact damping) has a root on the imaginary
/// axis, by a frequency scan of the exact D(iω) through the transfer matrices: D is affine in
/// R, D = A(s) − R c E(s), so R(ω) = A(iω)/(c E(iω)) and the crossings are the zeros of
/// Im R(ω) with R real and positive (poles of A skipped); the smallest such R.
fn onset_by_frequency_scan(rpm: f64, k: f64) -> (f64, f64) {
    let m0 = section_2_4(rpm, 0.0, k, Impedance::rigid());
    let m1 = section_2_4(rpm, 1.0, k, Impedance::rigid());
    let r_of = |w: f64| {
        let s = Complex64::new(0.0, w);
        let a = m0.characteristic(s, DampingForm::Exact);
        let c = a - m1.characteristic(s, DampingForm::Exact); // c E(s) for R = 1
        a / c
    };
    let mut best: Option<(f64, f64)> = None;
    let (w_max, n) = (40.0, 40_000);
    let mut w0 = 1e-3;
    let mut f0 = r_of(w0).im;
    for i in 1..=n {
        let w1 = 1e-3 + (w_max - 1e-3) * i as f64 / n as f64;
        let f1 = r_of(w1).im;
        if f0 * f1 < 0.0 {
            let (mut lo, mut hi, mut flo) = (w0, w1, f0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let fm = r_of(mid).im;
                if fm * flo > 0.0 {
                    (lo, flo) = (mid, fm);
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-15 * hi {
                    break;
                }
            }
            let w = 0.5 * (lo + hi);
            let r = r_of(w);
            // a zero of Im R, not a pole (where |R| blows up and Im R changes sign through ∞)
            if r.re > 0.0 && r.im.abs() <= 1e-9 * r.norm() && best.is_none_or(|b| r.re < b.0) {
                best = Some((r.re, w));
            }
        }
        (w0, f0) = (w1, f1);
    }
    best.expect("a crossing")
}

#[test]
fn exact_onset_at_40_rpm_matches_a_frequency_scan_of_the_exact_d() {
    // deep_strings.md §2.4, rigid top, k = 0.398 1/s: R_crit = 0.257 at 0.220 Hz at 40 RPM
    let tu = t_u();
    for rpm in [40.0, 80.0] {
        let (r_scan, w_scan) = onset_by_frequency_scan(rpm, 0.398);
        let config = CriticalConfig {
            scan: 9,
            tolerance: 1e-9,
            ..CriticalConfig::default()
        };
        // the exact form's verdict (its own count) bisected along R
        let state = |r: f64| {
            ExactLoop::new(&section_2_4(rpm, r, 0.398, Impedance::rigid()), tu, None)?
                .stability(1e-9, &Budget::unlimited())
        };
        let c = critical_values_by(&state, "R", 0.1, 0.5, &config).unwrap();
        assert_eq!(c[0].before, (Verdict::Stable, Some(0)));
        assert_eq!(c[0].after, (Verdict::Unstable, Some(2)));
        let r_exact = c[0].value;
        // the high-frequency quasi-polynomial's onset
        let family = |r: f64| section_2_4(rpm, r, 0.398, Impedance::rigid()).quasi_polynomial(tu);
        let r_hf = critical_values_of(&family, "R", 0.1, 0.5, &config).unwrap()[0].value;
        println!(
            "{rpm} RPM: R_crit exact form {r_exact:.7} (count), frequency scan {r_scan:.7} at {:.5} Hz; high-frequency form {r_hf:.7} (+{:.2} %)",
            w_scan / (2.0 * PI),
            100.0 * (r_hf / r_exact - 1.0)
        );
        assert!(
            (r_exact - r_scan).abs() <= 1e-7 * r_scan,
            "{r_exact} vs {r_scan}"
        );
        if rpm == 40.0 {
            assert!((r_exact - 0.257).abs() <= 0.0005, "{r_exact}");
            assert!((w_scan / (2.0 * PI) - 0.220).abs() <= 0.0005);
            // the high-frequency form overstates it by 2.4 % (the unsafe side)
            assert!(
                (r_hf / r_exact - 1.024).abs() < 0.002,
                "{r_hf} vs {r_exact}"
            );
        }
        // at the onset the exact root sits on the axis at the scanned frequency
        let s = ExactLoop::new(
            &section_2_4(rpm, r_exact * (1.0 + 1e-6), 0.398, Impedance::rigid()),
            tu,
            None,
        )
        .unwrap()
        .spectrum(&QuasiConfig::default())
        .unwrap();
        let top = s.exact.roots[0].lambda() / tu;
        assert!(top.re.abs() < 1e-5, "{top}");
        assert!(
            (top.im.abs() / w_scan - 1.0).abs() < 1e-6,
            "{top} vs {w_scan}"
        );
    }
}

fn torsion_only(wob: f64) -> WaveProblem {
    let mut rig = well_a();
    let mut d = rig.distributed.unwrap();
    d.axial = false;
    rig.distributed = Some(d);
    let mut op = rig.operating.unwrap();
    op.weight_on_bit_n = Some(wob);
    rig.operating = Some(op);
    WaveProblem::from_rig(&rig, None).unwrap()
}

fn deviation(run: &WaveTrajectory, t0: f64, t1: f64) -> (Vec<f64>, f64) {
    let s = &run.samples;
    let h = s[1].t - s[0].t;
    let x = s
        .iter()
        .filter(|x| x.t >= t0 && x.t <= t1)
        .map(|x| x.bit_speed_rad_per_s - run.rotary_speed_rad_per_s)
        .collect();
    (x, h)
}

#[test]
fn simulated_growth_rate_is_the_exact_forms_rightmost_root_not_the_high_frequency_one() {
    // The wave simulation integrates the damping −kΩ along the characteristics (the exact
    // form, no high-frequency approximation): its growth rate is the second method. Well A
    // torsion only (as shipped, 60 RPM): stable at 40 kN, unstable at 50 kN.
    for (wob, cfg, window) in [
        (
            40e3,
            WaveSimConfig {
                duration_s: 140.0,
                depth_perturbation: 1e-6,
                output_interval_s: 0.01,
                ..WaveSimConfig::default()
            },
            (80.0, 140.0),
        ),
        (
            50e3,
            WaveSimConfig {
                duration_s: 40.0,
                speed_perturbation: 1e-9,
                output_interval_s: 0.01,
                ..WaveSimConfig::default()
            },
            (15.0, 40.0),
        ),
    ] {
        let p = torsion_only(wob);
        // the library's exact-form spectrum, in 1/s (time unit 1 s)
        let s = ExactLoop::new(&p.model, 1.0, None)
            .unwrap()
            .spectrum(&QuasiConfig::default())
            .unwrap();
        assert!(s.exact.complete, "{:?}", s.exact.notes);
        let exact = s.exact.roots[0].lambda();
        let hf = s.high_frequency.roots[0].lambda();
        let run = simulate_waves(&p, &cfg).unwrap();
        let (x, h) = deviation(&run, window.0, window.1);
        let (g, w) = prony_pair(&x, h).expect("a complex pair");
        let err_exact = (g - exact.re).abs() / exact.re.abs();
        let err_hf = (g - hf.re).abs() / exact.re.abs();
        println!(
            "torsion only, {:.0} kN: simulated {g:.6} + {w:.6}i 1/s; exact-form root {exact:.6} (growth {err_exact:.2e} off), high-frequency root {hf:.6} ({err_hf:.2e} off); verdicts exact {:?}, hf {:?}",
            wob / 1e3,
            s.exact.verdict,
            s.high_frequency.verdict
        );
        // within 1 % of the exact form (the grid string's quantised travel times move it by
        // ≤ 3e-3); the high-frequency form's growth rate is 9 % off at the stable point, its
        // frequency 3 % off at the unstable one
        let err_w = (w - exact.im.abs()).abs() / exact.im.abs();
        let err_w_hf = (w - hf.im.abs()).abs() / exact.im.abs();
        assert!(err_exact < 0.01, "{g} vs {exact}");
        assert!(err_w < 0.01, "{w} vs {exact}");
        if wob == 40e3 {
            assert!(err_hf > 0.08, "{g}: hf {hf}, exact {exact}");
        } else {
            assert!(err_w_hf > 0.025, "{w}: hf {hf}, exact {exact}");
        }
    }
}

/// A deterministic uniform stream (LCG, as the other seeded grids).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

#[test]
fn seeded_grid_counts_where_the_damping_forms_disagree() {
    const VERDICT_DISAGREEMENTS: usize = 2;
    const COUNT_DISAGREEMENTS: usize = 11;
    // Over the rig ranges (torsion only; RPM 20–200, WOB W_f–150 kN, k 0.05–1 1/s, the top
    // rigid, a reflection η ∈ [0.3, 1) or a soft-torque top drive): the exact verdict of each
    // point is checked by an independent method — Newton on the transfer-matrix D from the
    // exact rightmost root gives the same root, whose real part has the verdict's sign — and
    // the points where the two damping forms disagree are counted.
    let base = well_a();
    let mut rng = Lcg(20261216);
    let tu = t_u();
    let (mut n, mut verdicts, mut counts, mut unsafe_side, mut marginal) = (0, 0, 0, 0, 0);
    let mut empty = 0;
    let mut shifts = Vec::new();
    for case in 0..80 {
        let mut rig = base;
        let mut d = rig.distributed.unwrap();
        d.axial = false;
        d.torsional_damping_per_s = rng.range(0.05, 1.0);
        let top = rng.next();
        let mut op = rig.operating.unwrap();
        op.rpm = rng.range(20.0, 200.0);
        let w_f = rig.friction_weight_n();
        op.weight_on_bit_n = Some(rng.range(w_f + 1e3, 150e3));
        rig.operating = Some(op);
        let m = if top < 0.2 {
            let zeta =
                drillstab::distributed::top_drive::rig_sections(&rig)[0].impedance(Wave::Torsional);
            rig.distributed = Some(d);
            let mut m = DistributedModel::from_rig(&rig, None).unwrap();
            m.torsional_top =
                Impedance::top_drive(&TopDrive::soft(2900.0, zeta, 4.0, 0.226).unwrap()).unwrap();
            m
        } else {
            if top < 0.6 {
                d.top_reflection = rng.range(0.3, 0.99);
            }
            rig.distributed = Some(d);
            DistributedModel::from_rig(&rig, None).unwrap()
        };
        m.validate().unwrap();
        let exact = ExactLoop::new(&m, tu, None).unwrap();
        let s = exact.spectrum(&QuasiConfig::default()).unwrap();
        let e = &s.exact;
        let h = &s.high_frequency;
        n += 1;
        if e.verdict == Verdict::Marginal {
            marginal += 1;
            println!(
                "case {case}: marginal, {:.0} RPM, {:.1} kN, k {:.3}, top {top:.2}; {:?}; hf roots {:?} continued {:?}",
                op.rpm,
                op.weight_on_bit_n.unwrap() / 1e3,
                m.torsional_damping_per_s,
                e.notes,
                h.roots.iter().map(|r| r.lambda()).collect::<Vec<_>>(),
                s.continued
            );
            continue;
        }
        assert!(e.complete, "case {case}: {:?}", e.notes);
        // count-only (map, critical) and the full spectrum give the same verdict and count
        assert_eq!(
            exact.stability(1e-9, &Budget::unlimited()).unwrap(),
            (e.verdict, e.unstable_count),
            "case {case}"
        );
        // the independent check of the rightmost root (none right of a floor below 0: stable)
        match e.roots.first() {
            Some(r) => {
                let top = r.lambda();
                let second = newton_on(&m, DampingForm::Exact, top / tu) * tu;
                assert!(
                    (second - top).norm() <= 1e-8 * top.norm(),
                    "case {case}: {top} vs {second}"
                );
                assert_eq!(
                    second.re > 0.0,
                    e.verdict == Verdict::Unstable,
                    "case {case}"
                );
            }
            None => {
                assert!(e.floor < 0.0 && e.verdict == Verdict::Stable, "case {case}");
                empty += 1;
            }
        }
        // the high-frequency answer is the quasi-polynomial's own count
        assert_eq!(
            quasi_stability(exact.quasi_polynomial(), 1e-9, &Budget::unlimited()).unwrap(),
            (h.verdict, h.unstable_count)
        );
        assert_eq!(
            count_right_of(exact.quasi_polynomial(), 0.0, &Budget::unlimited())
                .unwrap()
                .count,
            h.unstable_count.unwrap()
        );
        if e.verdict != h.verdict {
            verdicts += 1;
            if h.verdict == Verdict::Stable {
                unsafe_side += 1;
            }
        }
        if e.unstable_count != h.unstable_count {
            counts += 1;
        }
        if let (Some(a), Some(b)) = (e.roots.first(), h.roots.first()) {
            shifts.push((a.re - b.re) / tu);
            println!(
                "case {case}: {:.0} RPM, {:.1} kN, k {:.3}, top {top:.2}: exact {:?} {:?} {:.5}, hf {:?} {:?} {:.5}",
                op.rpm,
                op.weight_on_bit_n.unwrap() / 1e3,
                m.torsional_damping_per_s,
                e.verdict,
                e.unstable_count,
                a.lambda() / tu,
                h.verdict,
                h.unstable_count,
                b.lambda() / tu
            );
        }
    }
    let mean = shifts.iter().sum::<f64>() / shifts.len() as f64;
    println!(
        "seeded grid: {n} points, {marginal} marginal, {empty} without a root right of the floor; the forms disagree on {verdicts} verdicts ({unsafe_side} of them high-frequency stable, exact unstable) and {counts} counts right of 0; rightmost real part exact − hf: mean {mean:+.4e} 1/s"
    );
    // every point answered, none marginal; the disagreements as measured for this seed
    // (each point's exact verdict checked above by the independent Newton)
    assert_eq!(marginal, 0);
    assert_eq!(
        (verdicts, counts),
        (VERDICT_DISAGREEMENTS, COUNT_DISAGREEMENTS)
    );
}
