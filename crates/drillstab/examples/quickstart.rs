//! Rightmost roots of the drill string at the paper's typical point.
use drillstab::presets;
use drillstab::spectrum::{SpectrumConfig, drill_string_spectrum};

fn main() -> Result<(), drillstab::Error> {
    let mut p = presets::paper_typical();
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    if args.len() == 7 {
        p.n_blades = args[0] as u32;
        (p.nu, p.kappa, p.c_axial, p.c_torsional, p.psi, p.omega) =
            (args[1], args[2], args[3], args[4], args[5], args[6]);
    }
    let s = drill_string_spectrum(&p, &SpectrumConfig::default())?;
    println!(
        "verdict {:?}  abscissa {:.6}  unstable {:?}/{:?}  nodes {} windows {} floor {:.3} complete {}",
        s.verdict,
        s.spectral_abscissa,
        s.unstable_count,
        s.spectral_unstable_count,
        s.collocation_nodes,
        s.windows,
        s.floor,
        s.complete
    );
    for r in s.roots.iter().take(12) {
        println!(
            "{:+.12e} {:+.12e}i  res {:.1e}  {:?}",
            r.re, r.im, r.residual, r.mode
        );
    }
    for n in &s.notes {
        println!("note: {n}");
    }
    Ok(())
}
