//! The simulation over a grid of the domain, counting how runs end.
//!
//! `cargo run --release -p drillstab --example simulation_grid [-- issue|dense|corner|domain] [feed|hook_load] [envelope] [rtol=…] [target=…|target=none] [seed=…] [duration=…] [perturb=…]`
//!
//! With `envelope` each point is classified by `drillstab::envelope::classify` (two runs until
//! settled) against its linear verdict, and the classes are counted.
//!
//! `issue` (default): κ ∈ {0.01, 0.5, 1}, Ω ∈ {0.3, 1, 3, 10}, Ψ ∈ {0.05, 0.2, 0.5, 1.5, 3, 10},
//! the other parameters the CLI defaults, τ = 300, u(0) = 1e-3. `dense`: a seeded random set
//! over Ω 0.1–20, Ψ 0–20, κ 0–1, ν 0.01–1, c 0–0.3, N 1–8. `corner`: the lightly damped
//! corner, where global error grows with the oscillations a run integrates: N ∈ {1, 8},
//! κ ∈ {0, 0.5, 1}, c_A = c_T ∈ {0, 1e-4, 5e-4, 1e-3}, Ψ ∈ {0, 1, 10}, Ω ∈ {0.01, 1, 100},
//! ν = 0.01, τ = 1000, u(0) = 0.3 (216 runs). `target=` sets the energy target (default the
//! library's 1e-6). `domain`: 200 seeded draws over the brief's whole domain, Ω 0.01–1000
//! (log), Ψ 0–100, κ 0–1, ν 0.01–1 (log), c 0–0.3, N 1–8 (`seed=`). `duration=` and `perturb=`
//! override the run's τ and u(0).

use drillstab::simulate::measures::measures;
use drillstab::simulate::{AxialBoundary, SimulationConfig, StopReason, simulate};
use drillstab::{DimensionlessParams, presets};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::time::Instant;

/// Uniform draws in [0, 1) from a seeded xorshift: reproducible without a dependency. A zero
/// seed (the one fixed point of xorshift) is replaced by a fixed odd constant.
fn xorshift(seed: u64) -> impl FnMut() -> f64 {
    let mut state = if seed == 0 {
        0x2545_F491_4F6C_DD1D
    } else {
        seed
    };
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn points(which: &str, seed: u64) -> Vec<DimensionlessParams> {
    let base = presets::cli_example();
    match which {
        "corner" => {
            let mut v = Vec::new();
            for n_blades in [1, 8] {
                for kappa in [0.0, 0.5, 1.0] {
                    for c in [0.0, 1e-4, 5e-4, 1e-3] {
                        for psi in [0.0, 1.0, 10.0] {
                            for omega in [0.01, 1.0, 100.0] {
                                v.push(DimensionlessParams {
                                    n_blades,
                                    nu: 0.01,
                                    kappa,
                                    c_axial: c,
                                    c_torsional: c,
                                    psi,
                                    omega,
                                });
                            }
                        }
                    }
                }
            }
            v
        }
        "domain" => draws(seed, 100.0, (0.01, 1000.0)),
        "dense" => draws(0x9E37_79B9_7F4A_7C15, 20.0, (0.1, 20.0)),
        _ => {
            let mut v = Vec::new();
            for kappa in [0.01, 0.5, 1.0] {
                for omega in [0.3, 1.0, 3.0, 10.0] {
                    for psi in [0.05, 0.2, 0.5, 1.5, 3.0, 10.0] {
                        v.push(DimensionlessParams {
                            kappa,
                            omega,
                            psi,
                            ..base
                        });
                    }
                }
            }
            v
        }
    }
}

/// 200 seeded draws: N 1–8, ν 0.01–1 (log), κ 0–1, c_A and c_T 0–0.3, Ψ 0–`psi_max`, Ω over
/// `omega` (log).
fn draws(seed: u64, psi_max: f64, omega: (f64, f64)) -> Vec<DimensionlessParams> {
    let mut next = xorshift(seed);
    (0..200)
        .map(|_| DimensionlessParams {
            n_blades: 1 + (next() * 8.0) as u32 % 8,
            nu: 0.01 * 100f64.powf(next()),
            kappa: next(),
            c_axial: 0.3 * next(),
            c_torsional: 0.3 * next(),
            psi: psi_max * next(),
            omega: omega.0 * (omega.1 / omega.0).powf(next()),
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map_or("issue", String::as_str).to_string();
    let boundary = args.get(1).map_or(AxialBoundary::ImposedFeed, |b| {
        AxialBoundary::from_name(b).expect("feed or hook_load")
    });
    let number = |name: &str| {
        args.iter().find_map(|a| {
            a.strip_prefix(name).map(|v| {
                v.parse::<f64>()
                    .unwrap_or_else(|_| panic!("{name}<number>"))
            })
        })
    };
    let seed = number("seed=").map_or(0x9E37_79B9_7F4A_7C15, |s| s as u64);
    let pts: Vec<DimensionlessParams> = points(&which, seed)
        .into_iter()
        .filter(|p| boundary.validate(p).is_ok())
        .collect();
    if args.get(2).map(String::as_str) == Some("envelope") {
        envelope(&which, boundary, &pts);
        return;
    }
    // `rtol=…` anywhere after the grid's name: the tolerance (atol = 1e-3 rtol), as the CLI's --rtol
    let rtol = number("rtol=");
    let target = args.iter().find_map(|a| {
        a.strip_prefix("target=").map(|v| match v {
            "none" => None,
            v => Some(v.parse::<f64>().expect("target=<number>|none")),
        })
    });
    let defaults = SimulationConfig::default();
    let corner = which == "corner";
    let config = SimulationConfig {
        duration: number("duration=").unwrap_or(if corner { 1000.0 } else { 300.0 }),
        perturbation: number("perturb=").unwrap_or(if corner { 0.3 } else { 1e-3 }),
        energy_target: target.unwrap_or(defaults.energy_target),
        axial_boundary: boundary,
        rtol: rtol.unwrap_or(defaults.rtol),
        atol: rtol.map_or(defaults.atol, |r| 1e-3 * r),
        ..defaults
    };
    let start = Instant::now();
    let results: Vec<(DimensionlessParams, String, f64)> = pts
        .par_iter()
        .map(|p| {
            let t0 = Instant::now();
            let line = match simulate(p, &config) {
                Ok(run) => {
                    let adv = f64::from(p.n_blades) * p.omega / (2.0 * std::f64::consts::PI);
                    let m = measures(&run, p.psi, adv);
                    let outcome = match run.stop {
                        StopReason::Finished => "finished",
                        StopReason::Settled { .. } => "settled",
                        StopReason::Stalled { .. } => "stalled",
                    };
                    format!(
                        "{outcome} t_end={:.1} settled={} ssi={:?} stick={:.3} off={:.3} min_speed={:?} period={:?} sticks={} lifts={} energy={:.1e} integration={:.1e} reruns={} rtol={:.2e} steps={} note={:?} stop={:?}",
                        run.samples.last().map_or(0.0, |s| s.t),
                        run.settled.is_some(),
                        m.ssi.map(|v| (v * 1e3).round() / 1e3),
                        m.stick_fraction,
                        m.off_bottom_fraction,
                        m.min_bit_speed.map(|v| (v * 1e3).round() / 1e3),
                        m.stick_slip_period.map(|v| (v * 1e3).round() / 1e3),
                        m.stick_events,
                        m.lift_off_events,
                        run.energy.relative_residual(),
                        run.energy.integration_residual(),
                        run.reruns,
                        run.rtol,
                        run.steps,
                        m.stick_slip_note,
                        run.stop,
                    )
                }
                Err(e) => format!("failed {e} (exact point: {p:?})"),
            };
            (*p, line, t0.elapsed().as_secs_f64())
        })
        .collect();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut worst_energy: f64 = 0.0;
    let mut worst_integration: f64 = 0.0;
    let mut reruns: BTreeMap<String, usize> = BTreeMap::new();
    for (p, line, secs) in &results {
        println!(
            "N={} nu={:.3} kappa={:.3} ca={:.1e} ct={:.1e} psi={:.3} omega={:.3} [{secs:.2}s] {line}",
            p.n_blades, p.nu, p.kappa, p.c_axial, p.c_torsional, p.psi, p.omega
        );
        let key = line.split_whitespace().next().unwrap_or("").to_string();
        *counts.entry(key).or_default() += 1;
        if let Some(r) = line.split("reruns=").nth(1) {
            let r = r.split_whitespace().next().unwrap_or("");
            *reruns.entry(format!("{r} reruns")).or_default() += 1;
        }
        let field = |name: &str| {
            line.split(name)
                .nth(1)
                .and_then(|e| e.split_whitespace().next())
                .and_then(|x| x.parse::<f64>().ok())
                .unwrap_or(0.0)
        };
        worst_energy = worst_energy.max(field(" energy="));
        worst_integration = worst_integration.max(field(" integration="));
    }
    println!(
        "{which} grid, {} boundary: {} runs in {:.1} s: {counts:?} {reruns:?}; worst energy residual {worst_energy:.1e}, above rounding {worst_integration:.1e}",
        boundary.name(),
        results.len(),
        start.elapsed().as_secs_f64()
    );
}

/// Classify every point and count the classes (and how the linear verdict sits with them).
fn envelope(which: &str, boundary: AxialBoundary, pts: &[DimensionlessParams]) {
    use drillstab::envelope::{EnvelopeConfig, classify};
    use drillstab::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};
    let cfg = EnvelopeConfig {
        axial_boundary: boundary,
        ..EnvelopeConfig::default()
    };
    let start = Instant::now();
    let results: Vec<(String, f64)> = pts
        .par_iter()
        .map(|p| {
            let t0 = Instant::now();
            let linear = boundary
                .linearised(p)
                .and_then(|q| drill_string_spectrum(&q, &SpectrumConfig::default()))
                .map(|s| match s.verdict {
                    Verdict::Stable => Some(true),
                    Verdict::Unstable => Some(false),
                    _ => None,
                })
                .unwrap_or(None);
            let line = match classify(p, linear, &cfg) {
                Ok(c) => format!("{} linear={:?}", c.class.name(), linear),
                Err(e) => format!("error {e}"),
            };
            (line, t0.elapsed().as_secs_f64())
        })
        .collect();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for (line, _) in &results {
        *counts.entry(line.clone()).or_default() += 1;
    }
    let worst = results.iter().map(|r| r.1).fold(0.0, f64::max);
    for (k, n) in &counts {
        println!("{n:5}  {k}");
    }
    println!(
        "{which} grid, {} boundary, envelope: {} points in {:.1} s (slowest {worst:.2} s)",
        boundary.name(),
        results.len(),
        start.elapsed().as_secs_f64()
    );
}
