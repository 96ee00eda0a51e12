//! Issue 11 part 2, nonlinear: the wave-string simulation (`distributed::simulate`) against
//! independent truths — the linear closed loop's roots (exact damping form, on the grid
//! string and on the physical one), the period 4L/c, its own convergence with the grid, the
//! energy balance from the sampled fields, and a seeded grid over the physical range.

use drillstab::distributed::linear::DistributedModel;
use drillstab::distributed::simulate::{
    WaveProblem, WaveSimConfig, WaveTrajectory, prony_pair, simulate_waves, wave_measures,
};
use drillstab::distributed::{Impedance, Wave, WaveSection};
use drillstab::params::rig::{RigDescription, parse_rig_toml};
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
use num_complex::Complex64;

fn well_a() -> RigDescription {
    let text = include_str!("../../../examples/well_a_distributed.toml");
    parse_rig_toml(text).unwrap().unwrap()
}

fn problem(rig: &RigDescription) -> WaveProblem {
    WaveProblem::from_rig(rig, None).unwrap()
}

/// The rightmost root of the high-frequency quasi-polynomial (1/s) right of `floor`.
fn rightmost(model: &DistributedModel, floor: Option<f64>) -> Complex64 {
    let qp = model.quasi_polynomial(1.0).unwrap();
    let cfg = QuasiConfig {
        floor,
        ..QuasiConfig::default()
    };
    let sp = quasi_spectrum(&qp, &cfg).unwrap();
    let r = sp
        .roots
        .iter()
        .filter(|r| r.lambda().im >= 0.0)
        .max_by(|a, b| a.lambda().re.total_cmp(&b.lambda().re))
        .unwrap();
    r.lambda()
}

/// Bit-speed deviation from Ω₀ over [t0, t1] of a run.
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

/// Check (1): the growth rate and frequency of a small perturbation against the exact-form
/// root of the grid string (the string the scheme integrates) within 1 %.
fn growth_check(
    name: &str,
    p: &WaveProblem,
    floor: Option<f64>,
    cfg: &WaveSimConfig,
    window: (f64, f64),
) {
    let hf = rightmost(&p.model, floor);
    let exact = p.model.exact_root(hf, 1.0).expect("exact root");
    let run = simulate_waves(p, cfg).unwrap();
    let grid_root = run.grid.exact_root(&p.model, exact).expect("grid root");
    let (x, h) = deviation(&run, window.0, window.1);
    let amp = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (g, w) = prony_pair(&x, h).expect("a complex pair");
    let rel_g = (g - grid_root.re).abs() / grid_root.re.abs();
    let rel_w = (w - grid_root.im).abs() / grid_root.im.abs();
    eprintln!(
        "{name}: high-frequency root {hf:.6}, exact {exact:.6}, grid-string exact {grid_root:.6} (dt {:.4e} s, travel-time error {:.2e}); simulated {g:.6} + {w:.6}i (max |dOmega| {amp:.2e} rad/s): growth {rel_g:.2e}, frequency {rel_w:.2e}",
        run.grid.time_step_s, run.grid.torsional.travel_time_error
    );
    assert!(amp < 1e-3 * run.rotary_speed_rad_per_s, "not small: {amp}");
    assert!(rel_g < 0.01, "{name}: growth rate {g} vs root {grid_root}");
    assert!(rel_w < 0.01, "{name}: frequency {w} vs root {grid_root}");
}

#[test]
fn growth_rate_unstable_coupled_well_a() {
    // Well A as shipped: 60 RPM, 40 kN, coupled: the axial regenerative mode (ERRATA §5)
    // is the rightmost root, Re ≈ +1.48 1/s at ≈ 23.9 rad/s
    let p = problem(&well_a());
    let cfg = WaveSimConfig {
        duration_s: 8.0,
        depth_perturbation: 1e-9,
        output_interval_s: 0.005,
        ..WaveSimConfig::default()
    };
    growth_check("coupled Well A (unstable)", &p, Some(1.0), &cfg, (3.0, 8.0));
}

fn torsion_only(wob: f64) -> WaveProblem {
    let mut rig = well_a();
    let mut d = rig.distributed.unwrap();
    d.axial = false;
    rig.distributed = Some(d);
    let mut op = rig.operating.unwrap();
    op.weight_on_bit_n = Some(wob);
    rig.operating = Some(op);
    problem(&rig)
}

#[test]
fn growth_rate_stable_torsion_only_well_a() {
    // torsion only (axially rigid bit) at 40 kN: below the rigid-top onset (R = 0.22 < 0.257)
    let p = torsion_only(40e3);
    let cfg = WaveSimConfig {
        // the rightmost pair decays at ≈ 0.027 1/s, the next roots at ≤ −0.099 1/s (none
        // in between: the quasi-polynomial's count, and Newton on the exact form from a
        // grid of starts) and the essential spectrum at −k/2: from 80 s the others are
        // below 3e-3 of it. The window ends at 140 s: later, the scheme's undamped
        // grid-scale torque checkerboard (module doc), left by the depth jump at t = 0 at
        // ~1e-4 of it, is no longer negligible against the decayed pair (fits over 20 s
        // windows: 80–100 s −0.02707, 120–140 s −0.02721, 160–180 s −0.0308)
        duration_s: 140.0,
        depth_perturbation: 1e-6,
        output_interval_s: 0.01,
        ..WaveSimConfig::default()
    };
    growth_check(
        "torsion-only Well A 40 kN (stable)",
        &p,
        None,
        &cfg,
        (80.0, 140.0),
    );
}

#[test]
fn growth_rate_unstable_torsion_only_well_a() {
    let p = torsion_only(50e3);
    let cfg = WaveSimConfig {
        duration_s: 40.0,
        speed_perturbation: 1e-9,
        output_interval_s: 0.01,
        ..WaveSimConfig::default()
    };
    growth_check(
        "torsion-only Well A 50 kN (unstable)",
        &p,
        None,
        &cfg,
        (15.0, 40.0),
    );
}

/// A custom string: sections of given torsional travel times (s) with Well A's pipe and
/// BHA impedances, E = 4G so the axial travel times are half the torsional ones (every
/// travel time a multiple of the same steps: the grid string is the physical one).
fn commensurate(t_pipe: f64, t_bha: f64, axial: bool, k: f64) -> WaveProblem {
    let mut p = problem(&well_a());
    let g = 61e9;
    let rho: f64 = 7850.0;
    let c = (g / rho).sqrt();
    let mk = |s: &WaveSection, t: f64| WaveSection {
        length_m: c * t,
        shear_modulus_pa: g,
        youngs_modulus_pa: 4.0 * g,
        density_kg_per_m3: rho,
        ..*s
    };
    p.model.sections = vec![
        mk(&p.model.sections[0], t_pipe),
        mk(&p.model.sections[1], t_bha),
    ];
    p.model.axial_top = axial.then(Impedance::rigid);
    p.model.torsional_damping_per_s = k;
    p.model.axial_damping_per_s = k;
    p
}

/// Upward crossings of the mean level (linear interpolation between samples).
fn up_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut out = Vec::new();
    for i in 1..x.len() {
        let (a, b) = (x[i - 1] - mean, x[i] - mean);
        if a < 0.0 && b >= 0.0 {
            out.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    out
}

#[test]
fn pipe_only_period_is_4l_over_c() {
    // one 2000 m pipe section, rigid top, the bit far off bottom (free end), no damping:
    // the released bit torque rings at T₁ = 4L/c (ω₁ = πc/2L)
    let mut p = problem(&well_a());
    let pipe = p.model.sections[0];
    let pipe = WaveSection {
        length_m: 2000.0,
        ..pipe
    };
    p.model.sections = vec![pipe];
    p.model.axial_top = None;
    p.model.torsional_damping_per_s = 0.0;
    let four_l_c = 4.0 * pipe.travel_time(Wave::Torsional);
    for (label, dt, tol) in [
        (
            "commensurate step",
            pipe.travel_time(Wave::Torsional) / 400.0,
            1e-9,
        ),
        (
            "step L/c / 1000.4",
            pipe.travel_time(Wave::Torsional) / 1000.4,
            2e-3,
        ),
    ] {
        let cfg = WaveSimConfig {
            duration_s: 10.0 * four_l_c,
            time_step_s: Some(dt),
            output_interval_s: dt,
            depth_perturbation: -1e6,
            energy: false,
            ..WaveSimConfig::default()
        };
        let run = simulate_waves(&p, &cfg).unwrap();
        assert!(
            run.samples
                .iter()
                .all(|s| s.regime == drillstab::simulate::Regime::OffBottom)
        );
        let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
        let x: Vec<f64> = run.samples.iter().map(|s| s.bit_speed_rad_per_s).collect();
        let c = up_crossings(&t, &x);
        let period = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
        let rel = (period - four_l_c).abs() / four_l_c;
        eprintln!(
            "pipe only, {label}: period {period:.9} s vs 4L/c {four_l_c:.9} s: {rel:.2e} ({} cycles)",
            c.len() - 1
        );
        assert!(rel < tol, "{label}: {period} vs {four_l_c}");
    }
}

/// The bit speed of a run at every sample of a coarse common grid.
fn series(run: &WaveTrajectory, every: f64) -> Vec<f64> {
    let h = run.samples[1].t - run.samples[0].t;
    let k = (every / h).round() as usize;
    run.samples
        .iter()
        .step_by(k)
        .map(|s| s.bit_speed_rad_per_s)
        .collect()
}

#[test]
fn convergence_order_with_the_grid() {
    // coupled, damped, smooth (cutting throughout): the bit-speed history on [0, 3] s for
    // Δt = 5 ms / 2^m; the travel times are multiples of every Δt, so the differences
    // measure the scheme alone: the damping source and the surface interpolation, order 2
    // (smooth initial data: the speed profile sin²(πx/L); a jump of the bit's depth at
    // t = 0 would come back a blade pass later as a jump of the surface, located to a grid
    // cell: first order)
    let p = commensurate(0.8, 0.08, true, 0.398);
    let mut runs = Vec::new();
    for m in 0..4 {
        let dt = 0.005 / f64::from(1u32 << m);
        let cfg = WaveSimConfig {
            duration_s: 3.0,
            time_step_s: Some(dt),
            output_interval_s: dt,
            depth_perturbation: 0.0,
            speed_perturbation: 1e-3,
            energy: false,
            ..WaveSimConfig::default()
        };
        let run = simulate_waves(&p, &cfg).unwrap();
        assert_eq!(run.events.len(), 0, "not smooth");
        assert!(run.grid.torsional.travel_time_error < 1e-9);
        runs.push(series(&run, 0.01));
    }
    let diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max)
    };
    let e: Vec<f64> = (0..3).map(|i| diff(&runs[i], &runs[i + 1])).collect();
    let orders: Vec<f64> = (0..2).map(|i| (e[i] / e[i + 1]).log2()).collect();
    eprintln!("convergence: max differences {e:?}, observed orders {orders:?}");
    for q in &orders {
        assert!((q - 2.0).abs() < 0.2, "order {q}");
    }
}

#[test]
fn energy_balance_lossless_stick_slip_is_exact() {
    // coupled, no damping: stick-slip and bit bounce; the discrete balance of the undamped
    // characteristics is exact, so the residual is rounding
    let p = commensurate(0.8, 0.08, true, 0.0);
    let cfg = WaveSimConfig {
        duration_s: 20.0,
        time_step_s: Some(1e-3),
        depth_perturbation: 1e-3,
        ..WaveSimConfig::default()
    };
    let run = simulate_waves(&p, &cfg).unwrap();
    let m = wave_measures(&run);
    let e = run.energy;
    eprintln!(
        "lossless stick-slip: {} sticks, stick fraction {:.3}, energy {e:?}, relative residual {:.2e}",
        m.stick_events,
        m.stick_fraction,
        e.relative_residual()
    );
    assert!(m.stick_events > 3 && m.lift_off_events > 3);
    assert!(e.relative_residual() < 1e-10);
}

#[test]
fn energy_balance_damped_within_1e6() {
    // coupled Well A-like commensurate string, damped, with stick-slip and bit bounce: the
    // independent quadrature ∫∫kρJΩ² differs from the scheme's dissipation by O(Δt²) on
    // smooth stretches; these runs are chaotic (the event counts differ with Δt), so the
    // residual is not monotone in Δt (seen: 1.5e-8, 1.0e-10, 4.8e-10)
    let mut res = Vec::new();
    for dt in [2e-3, 1e-3, 5e-4] {
        let p = commensurate(0.8, 0.08, true, 0.398);
        let cfg = WaveSimConfig {
            duration_s: 20.0,
            time_step_s: Some(dt),
            depth_perturbation: 1e-3,
            ..WaveSimConfig::default()
        };
        let run = simulate_waves(&p, &cfg).unwrap();
        let m = wave_measures(&run);
        eprintln!(
            "damped, dt {dt:e}: {} lift-offs, {} sticks, energy {:?}, relative residual {:.3e}",
            m.lift_off_events,
            m.stick_events,
            run.energy,
            run.energy.relative_residual()
        );
        res.push(run.energy.relative_residual());
    }
    assert!(res.iter().all(|r| *r < 1e-6), "{res:?}");
}

/// A small seeded generator (splitmix64), uniform in [0, 1).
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
fn seeded_grid_over_the_physical_range() {
    // Well A's pipe, BHA, bit and rock; string length 500–6000 m (BHA 230 m), WOB from just
    // above the wear-flat share (32.4 kN) to 150 kN, 30–200 RPM, damping 0–1 1/s, the top
    // rigid or a reflection η ∈ [0, 1], coupled or torsion only; 20 s from the steady state
    // with a 1e-3 d₀ offset. Outcomes: the run's regime at the end, or a failure.
    let mut rng = Rng(11);
    let mut counts = std::collections::BTreeMap::new();
    let runs = 30;
    for i in 0..runs {
        let mut rig = well_a();
        let length = rng.range(500.0, 6000.0);
        rig.pipe.length_m = length - rig.collars.length_m;
        let mut op = rig.operating.unwrap();
        op.rpm = rng.range(30.0, 200.0);
        op.weight_on_bit_n = Some(rng.range(33e3, 150e3));
        rig.operating = Some(op);
        let mut d = rig.distributed.unwrap();
        d.torsional_damping_per_s = rng.range(0.0, 1.0);
        d.axial_damping_per_s = rng.range(0.0, 1.0);
        d.top_reflection = if rng.next() < 0.5 {
            1.0
        } else {
            rng.range(0.0, 1.0)
        };
        d.axial = rng.next() < 0.7;
        rig.distributed = Some(d);
        let label = format!(
            "#{i}: L {length:.0} m, {:.0} RPM, {:.1} kN, k_t {:.3}, k_a {:.3}, eta {:.3}, axial {}",
            op.rpm,
            op.weight_on_bit_n.unwrap() / 1e3,
            d.torsional_damping_per_s,
            d.axial_damping_per_s,
            d.top_reflection,
            d.axial
        );
        let p = match WaveProblem::from_rig(&rig, None) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("grid {label}: refused: {e}");
                *counts.entry("refused".to_string()).or_insert(0) += 1;
                continue;
            }
        };
        let cfg = WaveSimConfig {
            duration_s: 20.0,
            depth_perturbation: 1e-3,
            ..WaveSimConfig::default()
        };
        let outcome = match simulate_waves(&p, &cfg) {
            Err(e) => format!("failed: {e}"),
            Ok(run) => {
                assert!(
                    run.samples.iter().all(|s| s.bit_speed.is_finite()
                        && s.depth.is_finite()
                        && s.torque_on_bit_n_m.is_finite()
                        && s.weight_on_bit_n.is_finite()
                        && s.surface_torque_n_m.is_finite()),
                    "{label}: NaN"
                );
                let m = wave_measures(&run);
                match run.stop {
                    drillstab::distributed::simulate::WaveStop::Stalled { .. } => {
                        "stalled".to_string()
                    }
                    _ => match (m.stick_events > 0, m.lift_off_events > 0) {
                        (true, true) => "stick-slip and bit bounce".to_string(),
                        (true, false) => "stick-slip".to_string(),
                        (false, true) => "bit bounce".to_string(),
                        (false, false) => "smooth (no stick, no lift-off)".to_string(),
                    },
                }
            }
        };
        eprintln!("grid {label}: {outcome}");
        let key = if outcome.starts_with("failed") {
            "failed".to_string()
        } else {
            outcome
        };
        *counts.entry(key).or_insert(0) += 1;
    }
    eprintln!("grid counts over {runs} runs: {counts:?}");
    assert_eq!(counts.get("failed"), None, "{counts:?}");
}

#[test]
fn grid_string_root_converges_to_the_physical_root() {
    // the travel-time quantisation is an O(Δt) change of the model (each section's travel
    // time within Δt/2): the grid string's exact-form root approaches the physical string's
    // (coupled Well A's rightmost root). Not strictly monotone: 16 and 64 cells happen to
    // round every section to the same travel times (the same grid string, the same root)
    let p = problem(&well_a());
    let exact = p
        .model
        .exact_root(Complex64::new(1.480971, 23.915841), 1.0)
        .unwrap();
    let mut errors = Vec::new();
    for cells in [16usize, 64, 256, 1024] {
        let dt = drillstab::distributed::simulate::GridString::default_step(&p.model, cells);
        let g = drillstab::distributed::simulate::GridString::new(&p.model, dt).unwrap();
        let r = g.exact_root(&p.model, exact).unwrap();
        errors.push((
            cells,
            (r - exact).norm() / exact.norm(),
            g.torsional
                .travel_time_error
                .max(g.axial.as_ref().unwrap().travel_time_error),
        ));
    }
    eprintln!("grid string root vs physical exact root {exact:.6}: {errors:?}");
    for w in errors.windows(2) {
        assert!(w[1].1 <= w[0].1, "{errors:?}");
    }
    for e in &errors {
        // the root moves by less than the largest relative travel-time change
        assert!(e.1 < e.2, "{errors:?}");
    }
    assert!(errors[3].1 < 1e-4, "{errors:?}");
}

#[test]
fn growth_rate_with_a_pi_top_drive_follows_its_own_root() {
    // torsion-only Well A at 50 kN with a PI top drive (I_TD = 2900 kg·m², K_p = 2ζ_p,
    // K_i = 5 I_TD: Z = (K_i + K_p s + I s²)/s at the top): the simulated growth rate and
    // frequency are the controlled closed loop's exact-form root (1 %), not the rigid top's
    let rigid = torsion_only(50e3);
    let mut p = torsion_only(50e3);
    let zeta = p.model.sections[0].impedance(Wave::Torsional);
    let i_td = 2900.0;
    p.model.torsional_top = Impedance {
        num: vec![5.0 * i_td, 2.0 * zeta, i_td],
        den: vec![0.0, 1.0],
    };
    let r_rigid = rigid
        .model
        .exact_root(rightmost(&rigid.model, None), 1.0)
        .unwrap();
    let r_pi = p.model.exact_root(rightmost(&p.model, None), 1.0).unwrap();
    eprintln!("rigid-top root {r_rigid:.6}, PI-top root {r_pi:.6}");
    // the check can tell the two tops apart
    assert!(
        (r_pi.re - r_rigid.re).abs() > 0.05 * r_rigid.re.abs(),
        "{r_pi} vs {r_rigid}"
    );
    // unperturbed, the top drive starts at the grid string's steady state (its steady torque
    // taken from the initial profile, `TopSeam::start`): nothing grows from an offset
    let still = WaveSimConfig {
        duration_s: 40.0,
        speed_perturbation: 0.0,
        depth_perturbation: 0.0,
        output_interval_s: 0.5,
        ..WaveSimConfig::default()
    };
    let run = simulate_waves(&p, &still).unwrap();
    let worst = run
        .samples
        .iter()
        .map(|x| (x.bit_speed_rad_per_s - run.rotary_speed_rad_per_s).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "unperturbed drift {worst} rad/s");
    let window = if r_pi.re > 0.0 {
        (15.0, 40.0)
    } else {
        (20.0, 60.0)
    };
    let cfg = WaveSimConfig {
        duration_s: window.1,
        speed_perturbation: 1e-9,
        output_interval_s: 0.01,
        ..WaveSimConfig::default()
    };
    growth_check(
        "torsion-only Well A 50 kN, PI top drive",
        &p,
        None,
        &cfg,
        window,
    );
}
