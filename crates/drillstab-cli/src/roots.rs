//! `drillstab roots`: table or JSON of the rightmost roots and the verdict.

use crate::args::{PointArgs, RootsArgs};
use crate::config;
use anyhow::{Context, Result};
use drillstab::spectrum::{Root, Spectrum, SpectrumConfig, drill_string_spectrum, system_spectrum};
use drillstab::{DimensionlessParams, Parameter};
use serde::Serialize;
use std::io::Write;
use std::process::ExitCode;

/// Replace the flag of `vary` by `value` (for ΨΩ: Ψ = value/Ω at the flags' Ω).
pub fn set_flag(point: &mut PointArgs, vary: Parameter, value: f64) {
    match vary {
        Parameter::Omega => point.omega = value,
        Parameter::Psi => point.psi = value,
        Parameter::Kappa => point.kappa = value,
        Parameter::Nu => point.nu = value,
        Parameter::CAxial => point.ca = value,
        Parameter::CTorsional => point.ct = value,
        Parameter::PsiOmega => point.psi = value / point.omega,
    }
}

/// The dimensionless point from the flags, validated by the library.
pub fn point(a: &PointArgs) -> Result<DimensionlessParams> {
    if a.blades < 1 || a.blades > i64::from(u32::MAX) {
        anyhow::bail!("blades must be an integer >= 1, got {}", a.blades);
    }
    let p = DimensionlessParams {
        n_blades: a.blades as u32,
        nu: a.nu,
        kappa: a.kappa,
        c_axial: a.ca,
        c_torsional: a.ct,
        psi: a.psi,
        omega: a.omega,
    };
    p.validate()?;
    Ok(p)
}

/// The dimensionless point of a rig file; an out-of-range group names the file too (the user
/// typed physical values, the message names the group they give, e.g. omega = Ω_rot/ω_T).
pub fn rig_point(path: &std::path::Path) -> Result<DimensionlessParams> {
    config::physical(path)?
        .to_dimensionless()
        .with_context(|| format!("{}: the rig's dimensionless point", path.display()))
}

#[derive(Serialize)]
struct JsonOut<'a> {
    verdict: &'static str,
    spectral_abscissa: Option<f64>,
    unstable_count: Option<usize>,
    spectral_unstable_count: Option<usize>,
    drift_root_removed: bool,
    roots: &'a [Root],
    floor: f64,
    complete: bool,
    count_right_of_floor: Option<usize>,
    collocation_nodes: usize,
    windows: usize,
    notes: &'a [String],
    #[serde(skip_serializing_if = "Option::is_none")]
    parameters: Option<DimensionlessParams>,
}

pub fn run(a: &RootsArgs) -> Result<ExitCode> {
    if let Some(k) = a.count
        && k == 0
    {
        anyhow::bail!("count must be >= 1, got 0");
    }
    let cfg = SpectrumConfig {
        min_real_part: a.floor,
        budget: crate::interrupt::cooperative(),
        ..SpectrumConfig::default()
    };
    if let Some(f) = a.floor
        && !f.is_finite()
    {
        anyhow::bail!("floor must be finite, got {f}");
    }
    if let Some(path) = &a.quasi_polynomial {
        if a.config.is_some() {
            anyhow::bail!("give either --quasi-polynomial or --config, not both");
        }
        return run_quasi(a, path);
    }
    if a.system.is_some() && a.top_drive.any() {
        anyhow::bail!("the top-drive flags apply to a rig (--config), not to --system");
    }
    if a.system.is_none()
        && let Some(path) = &a.config
        && let Some(rig) = crate::distributed::distributed_rig(path, a.model.as_deref())?
    {
        let rig = crate::distributed::with_top_drive(&rig, &a.top_drive)?;
        return crate::distributed::roots(a, path, &rig);
    }
    if a.damping.is_some() {
        anyhow::bail!(
            "--damping applies to the distributed model (model = \"distributed\" in the rig file, or --model distributed)"
        );
    }
    if let Some((rig, td)) = crate::top_drive::resolve(&a.top_drive, a.config.as_deref())? {
        return crate::top_drive::run_roots(a, a.config.as_deref().expect("resolved"), &rig, &td);
    }
    let (spectrum, params, title) = if let Some(path) = &a.system {
        let sys = config::system(path)?;
        let title = format!(
            "linear system of dimension {} with delay tau = {}",
            sys.dim(),
            sys.tau()
        );
        (system_spectrum(&sys, &cfg)?, None, title)
    } else {
        if a.exact_damping {
            anyhow::bail!(
                "--exact-damping applies to the distributed model (model = \"distributed\" in the rig file, or --model distributed)"
            );
        }
        let p = match &a.config {
            Some(path) => rig_point(path)?,
            None => point(&a.point)?,
        };
        // under a hook load the axial spring drops out: the same roots as the feed model at
        // κ = 0 with ν/√(1−κ), c_A/√(1−κ) (params::AxialBoundary)
        let p = drillstab::AxialBoundary::from_name(&a.axial_boundary)?.linearised(&p)?;
        let title = format!(
            "{}drill string: N = {}, nu = {}, kappa = {}, c_A = {}, c_T = {}, Psi = {}, Omega = {} (delay {:.6})",
            if a.config.is_some() {
                "model: lumped; "
            } else {
                ""
            },
            p.n_blades,
            p.nu,
            p.kappa,
            p.c_axial,
            p.c_torsional,
            p.psi,
            p.omega,
            p.delay(),
        );
        let spectrum = drill_string_spectrum(&p, &cfg);
        let spectrum = match &a.config {
            Some(path) => spectrum
                .with_context(|| format!("{}: at the rig's dimensionless point", path.display()))?,
            None => spectrum?,
        };
        (spectrum, Some(p), title)
    };
    let shown = a.count.unwrap_or(usize::MAX).min(spectrum.roots.len());
    let mut out = std::io::stdout().lock();
    if a.json {
        let j = JsonOut {
            verdict: spectrum.verdict.as_str(),
            spectral_abscissa: spectrum
                .spectral_abscissa
                .is_finite()
                .then_some(spectrum.spectral_abscissa),
            unstable_count: spectrum.unstable_count,
            spectral_unstable_count: spectrum.spectral_unstable_count,
            drift_root_removed: spectrum.drift_root_removed,
            roots: &spectrum.roots[..shown],
            floor: spectrum.floor,
            complete: spectrum.complete,
            count_right_of_floor: spectrum.count_right_of_floor,
            collocation_nodes: spectrum.collocation_nodes,
            windows: spectrum.windows,
            notes: &spectrum.notes,
            parameters: params,
        };
        serde_json::to_writer_pretty(&mut out, &j)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &title, &spectrum, shown)?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn write_table(out: &mut impl Write, title: &str, s: &Spectrum, shown: usize) -> Result<()> {
    writeln!(out, "{title}")?;
    let count = s.unstable_count.map_or("count failed".to_string(), |c| {
        format!("{c} roots with Re > 0")
    });
    writeln!(out, "verdict: {} ({count})", s.verdict.as_str())?;
    if s.spectral_abscissa.is_finite() {
        writeln!(out, "spectral abscissa: {:+.12e}", s.spectral_abscissa)?;
    }
    if s.drift_root_removed {
        writeln!(
            out,
            "drift root lambda = 0 (kappa = 0, rigid axial drift) set aside"
        )?;
    }
    writeln!(
        out,
        "{:>4}  {:>20}  {:>20}  {:>9}  {:<9}  {:>6}",
        "#", "Re lambda", "Im lambda", "residual", "mode", "axial"
    )?;
    for (k, r) in s.roots.iter().take(shown).enumerate() {
        let axial = r
            .axial_fraction
            .map_or("-".to_string(), |x| format!("{x:.3}"));
        let mult = if r.multiplicity > 1 { " (double?)" } else { "" };
        writeln!(
            out,
            "{:>4}  {:>+20.12e}  {:>+20.12e}  {:>9.1e}  {:<9}  {:>6}{mult}",
            k + 1,
            r.re,
            r.im,
            r.residual,
            r.mode.as_str(),
            axial
        )?;
    }
    if shown < s.roots.len() {
        writeln!(out, "  ... {} more (use --count)", s.roots.len() - shown)?;
    }
    writeln!(
        out,
        "{} roots right of Re = {:.4e} ({}), {} collocation nodes, {} window(s)",
        s.roots.len(),
        s.floor,
        if s.complete {
            "all, confirmed by the argument principle"
        } else {
            "INCOMPLETE"
        },
        s.collocation_nodes,
        s.windows
    )?;
    for n in &s.notes {
        writeln!(out, "note: {n}")?;
    }
    Ok(())
}

#[derive(Serialize)]
struct QuasiJson<'a> {
    verdict: &'static str,
    spectral_abscissa: Option<f64>,
    unstable_count: Option<usize>,
    spectral_unstable_count: Option<usize>,
    zero_deflated: bool,
    essential_abscissa: Option<f64>,
    essential_method: drillstab::quasi::EssentialMethod,
    strong_abscissa: Option<f64>,
    neutral: bool,
    degree: usize,
    delays: Vec<f64>,
    delay_shift: f64,
    roots: &'a [Root],
    floor: f64,
    complete: bool,
    count_right_of_floor: Option<usize>,
    notes: &'a [String],
    parameters: std::collections::BTreeMap<String, f64>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// `roots --quasi-polynomial FILE`.
fn run_quasi(a: &RootsArgs, path: &std::path::Path) -> Result<ExitCode> {
    use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
    let template = config::set_parameters(config::quasi_template(path)?, &a.set)?;
    let qp = template
        .instantiate()
        .with_context(|| format!("{}", path.display()))?;
    let cfg = QuasiConfig {
        floor: a.floor,
        budget: crate::interrupt::cooperative(),
        ..QuasiConfig::default()
    };
    let s = quasi_spectrum(&qp, &cfg)?;
    let params: Vec<String> = template
        .parameters
        .iter()
        .map(|(n, v)| format!("{n} = {v}"))
        .collect();
    let header = format!(
        "quasi-polynomial {}: degree {}, {} ({} terms, delays {:?}){}",
        path.display(),
        qp.degree(),
        if qp.is_neutral() {
            "neutral"
        } else {
            "retarded"
        },
        qp.terms().len(),
        qp.terms().iter().map(|t| t.delay).collect::<Vec<_>>(),
        if params.is_empty() {
            String::new()
        } else {
            format!(", {}", params.join(", "))
        }
    );
    write_quasi(
        a,
        &[header],
        &qp,
        &s,
        template.parameters.iter().cloned().collect(),
        None,
    )
}

/// What the distributed model adds to the quasi-polynomial's JSON.
#[derive(Serialize)]
pub struct ModelJson {
    /// `distributed`.
    pub model: &'static str,
    /// The time unit of λ (s): 1/ω_T of the rig's lumped model.
    pub time_unit_s: f64,
    /// The damping form of `verdict`, `roots` and the counts: `exact` or `high_frequency`.
    pub damping: &'static str,
    /// In the exact form: the high-frequency quasi-polynomial's own answer to the same floor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub high_frequency: Option<HighFrequencyJson>,
    /// With --exact-damping: the exact root each of `high_frequency.roots` was continued to
    /// (`null` where the continuation failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_damping_roots: Option<Vec<Option<ExactRoot>>>,
    /// The top drive on the distributed string's top (`null`: `[distributed] top_reflection`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub top_drive: Option<drillstab::top_drive::TopDrive>,
}

/// The high-frequency form's verdict, count and roots beside the exact form's.
#[derive(Serialize)]
pub struct HighFrequencyJson {
    /// stable, unstable or marginal.
    pub verdict: &'static str,
    /// Roots with Re > 0 by its argument principle.
    pub unstable_count: Option<usize>,
    /// Its spectral abscissa.
    pub spectral_abscissa: Option<f64>,
    /// Whether its list is confirmed by its count on the floor's line.
    pub complete: bool,
    /// Its roots right of the floor.
    pub roots: Vec<drillstab::spectrum::Root>,
}

/// A root of the exact damping form.
#[derive(Serialize, Clone, Copy)]
pub struct ExactRoot {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// The table or JSON of a quasi-polynomial's spectrum, after the `header` lines.
pub fn write_quasi(
    a: &RootsArgs,
    header: &[String],
    qp: &drillstab::quasi::QuasiPolynomial,
    s: &drillstab::quasi::roots::QuasiSpectrum,
    parameters: std::collections::BTreeMap<String, f64>,
    model: Option<ModelJson>,
) -> Result<ExitCode> {
    let shown = a.count.unwrap_or(usize::MAX).min(s.roots.len());
    let delays: Vec<f64> = qp.terms().iter().map(|t| t.delay).collect();
    let mut out = std::io::stdout().lock();
    if a.json {
        #[derive(Serialize)]
        struct WithModel<'a> {
            #[serde(flatten)]
            spectrum: QuasiJson<'a>,
            #[serde(flatten, skip_serializing_if = "Option::is_none")]
            model: Option<ModelJson>,
        }
        let j = QuasiJson {
            verdict: s.verdict.as_str(),
            spectral_abscissa: finite(s.spectral_abscissa),
            unstable_count: s.unstable_count,
            spectral_unstable_count: s.spectral_unstable_count,
            zero_deflated: s.zero_deflated,
            essential_abscissa: finite(s.essential.abscissa),
            essential_method: s.essential.method,
            strong_abscissa: finite(s.essential.strong_abscissa),
            neutral: qp.is_neutral(),
            degree: qp.degree(),
            delays,
            delay_shift: qp.shift(),
            roots: &s.roots[..shown],
            floor: s.floor,
            complete: s.complete,
            count_right_of_floor: s.count_right_of_floor,
            notes: &s.notes,
            parameters,
        };
        serde_json::to_writer_pretty(&mut out, &WithModel { spectrum: j, model })?;
        writeln!(out)?;
    } else {
        for h in header {
            writeln!(out, "{h}")?;
        }
        let count = s.unstable_count.map_or("not counted".to_string(), |c| {
            format!("{c} roots with Re > 0")
        });
        writeln!(out, "verdict: {} ({count})", s.verdict.as_str())?;
        if s.essential.abscissa.is_finite() {
            // a factored operator's strong abscissa is its torus abscissa, not the Hale bound
            let strong = if s.essential.method == drillstab::quasi::EssentialMethod::Torus {
                "strong abscissa (base delays perturbed)"
            } else {
                "Hale bound c_H"
            };
            writeln!(
                out,
                "essential spectrum: Re = c_D = {:+.12e} ({:?}); {strong} = {:+.6e}",
                s.essential.abscissa, s.essential.method, s.essential.strong_abscissa
            )?;
        }
        if s.spectral_abscissa.is_finite() {
            writeln!(out, "spectral abscissa: {:+.12e}", s.spectral_abscissa)?;
        }
        if s.zero_deflated {
            writeln!(out, "lambda = 0 (deflate_zero) set aside")?;
        }
        writeln!(
            out,
            "{:>4}  {:>20}  {:>20}  {:>9}",
            "#", "Re lambda", "Im lambda", "residual"
        )?;
        for (k, r) in s.roots.iter().take(shown).enumerate() {
            let mult = if r.multiplicity > 1 { " (double?)" } else { "" };
            writeln!(
                out,
                "{:>4}  {:>+20.12e}  {:>+20.12e}  {:>9.1e}{mult}",
                k + 1,
                r.re,
                r.im,
                r.residual
            )?;
        }
        if shown < s.roots.len() {
            writeln!(out, "  ... {} more (use --count)", s.roots.len() - shown)?;
        }
        writeln!(
            out,
            "{} roots right of Re = {:.4e} ({})",
            s.roots.len(),
            s.floor,
            if s.complete {
                "all, confirmed by the argument principle on the floor's line"
            } else {
                "INCOMPLETE"
            }
        )?;
        for n in &s.notes {
            writeln!(out, "note: {n}")?;
        }
        if let Some(hf) = model.as_ref().and_then(|m| m.high_frequency.as_ref()) {
            writeln!(
                out,
                "high-frequency damping form (the quasi-polynomial alone): verdict {} ({}), spectral abscissa {}",
                hf.verdict,
                hf.unstable_count
                    .map_or("not counted".to_string(), |c| format!(
                        "{c} roots with Re > 0"
                    )),
                hf.spectral_abscissa
                    .map_or("-".to_string(), |x| format!("{x:+.12e}"))
            )?;
            if let Some(exact) = model.as_ref().and_then(|m| m.exact_damping_roots.as_ref()) {
                writeln!(
                    out,
                    "exact sqrt(s(s+k)) damping: each high-frequency root continued to the exact form:"
                )?;
                writeln!(
                    out,
                    "{:>4}  {:>20}  {:>20}  {:>20}  {:>20}",
                    "#",
                    "Re lambda (hf)",
                    "Im lambda (hf)",
                    "Re lambda (exact)",
                    "Im lambda (exact)"
                )?;
                for (k, (e, r)) in exact.iter().zip(&hf.roots).take(shown).enumerate() {
                    match e {
                        Some(e) => writeln!(
                            out,
                            "{:>4}  {:>+20.12e}  {:>+20.12e}  {:>+20.12e}  {:>+20.12e}",
                            k + 1,
                            r.re,
                            r.im,
                            e.re,
                            e.im
                        )?,
                        None => writeln!(
                            out,
                            "{:>4}  {:>+20.12e}  {:>+20.12e}  continuation failed",
                            k + 1,
                            r.re,
                            r.im
                        )?,
                    }
                }
            }
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
