//! `drillstab critical`: crossings of the imaginary axis along a line.

use crate::args::{CriticalArgs, ModeArg};
use crate::roots;
use anyhow::Result;
use drillstab::Parameter;
use drillstab::boundary::{CrossingConfig, LineCrossings, ModeFilter, crossings_along};
use serde::Serialize;
use std::io::Write;
use std::process::ExitCode;

#[derive(Serialize)]
struct Transition {
    value: f64,
    direction: &'static str,
    frequency: f64,
    mode: &'static str,
    lobe: u32,
    axial_fraction: Option<f64>,
    residual: f64,
    l1: Option<f64>,
    criticality: Option<&'static str>,
}

#[derive(Serialize)]
struct JsonOut<'a> {
    parameter: &'static str,
    from: f64,
    to: f64,
    mode_filter: &'static str,
    transitions: Vec<Transition>,
    unstable_at_start: bool,
    count_at_start: Option<usize>,
    first_instability: Option<f64>,
    counts_agree: bool,
    notes: &'a [String],
}

pub fn run(a: &CriticalArgs) -> Result<ExitCode> {
    if let Some(path) = &a.quasi_polynomial {
        if a.top_drive.any() {
            anyhow::bail!(
                "the top-drive flags apply to a rig (--config), not to --quasi-polynomial"
            );
        }
        if a.damping.is_some() {
            anyhow::bail!(
                "--damping applies to the distributed model (model = \"distributed\" in the rig file, or --model distributed)"
            );
        }
        return run_quasi(a, path);
    }
    if let Some(path) = &a.config
        && let Some(rig) = crate::distributed::distributed_rig(path, a.model.as_deref())?
    {
        let rig = crate::distributed::with_top_drive(&rig, &a.top_drive)?;
        return crate::distributed::critical(a, path, &rig);
    }
    if a.damping.is_some() {
        anyhow::bail!(
            "--damping applies to the distributed model (model = \"distributed\" in the rig file, or --model distributed)"
        );
    }
    if let Some((rig, td)) = crate::top_drive::resolve(&a.top_drive, a.config.as_deref())? {
        for (name, v) in [("from", a.from), ("to", a.to)] {
            if !v.is_finite() {
                anyhow::bail!("{name} must be finite, got {v}");
            }
        }
        return crate::top_drive::run_critical(
            a,
            a.config.as_deref().expect("resolved"),
            &rig,
            &td,
        );
    }
    let vary = Parameter::from_name(&a.vary).ok_or_else(|| {
        anyhow::anyhow!(
            "vary must be one of omega, psi, kappa, nu, ca, ct, got {}",
            a.vary
        )
    })?;
    for (name, v) in [("from", a.from), ("to", a.to)] {
        if !v.is_finite() {
            anyhow::bail!("{name} must be finite, got {v}");
        }
    }
    let mut base = match &a.config {
        Some(path) => roots::rig_point(path)?,
        None => {
            // the varied parameter's own flag is ignored: validate the rest at the start value
            let mut point = a.point.clone();
            roots::set_flag(&mut point, vary, a.from);
            roots::point(&point)?
        }
    };
    base = vary.with(&base, a.from);
    let mode = match a.mode {
        ModeArg::All => ModeFilter::All,
        ModeArg::Axial => ModeFilter::Axial,
        ModeArg::Torsional => ModeFilter::Torsional,
    };
    let budget = crate::interrupt::cooperative();
    let config = CrossingConfig {
        mode,
        budget: budget.clone(),
        ..CrossingConfig::default()
    };
    let r = {
        let _progress = crate::progress::Progress::start("critical", &budget, true);
        crossings_along(&base, vary, a.from, a.to, &config)?
    };
    let mut out = std::io::stdout().lock();
    if a.json {
        let j = JsonOut {
            parameter: vary.name(),
            from: a.from,
            to: a.to,
            mode_filter: match a.mode {
                ModeArg::All => "all",
                ModeArg::Axial => "axial",
                ModeArg::Torsional => "torsional",
            },
            transitions: r
                .transitions
                .iter()
                .map(|t| Transition {
                    value: t.value,
                    direction: match t.direction {
                        drillstab::boundary::Direction::Destabilizing => "destabilizing",
                        drillstab::boundary::Direction::Stabilizing => "stabilizing",
                    },
                    frequency: t.frequency,
                    mode: t.mode.as_str(),
                    lobe: t.lobe,
                    axial_fraction: t.axial_fraction,
                    residual: t.residual,
                    l1: t.l1,
                    criticality: t.criticality.map(|c| c.as_str()),
                })
                .collect(),
            unstable_at_start: r.unstable_at_start,
            count_at_start: r.count_at_start,
            first_instability: r.first_instability,
            counts_agree: r.counts_agree,
            notes: &r.notes,
        };
        serde_json::to_writer_pretty(&mut out, &j)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &r, vary)?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn write_table(out: &mut impl Write, r: &LineCrossings, vary: Parameter) -> Result<()> {
    writeln!(
        out,
        "{} from {} to {}: {} at the start ({} unstable roots)",
        vary.name(),
        r.from,
        r.to,
        if r.unstable_at_start {
            "unstable"
        } else {
            "stable"
        },
        r.count_at_start.map_or("?".into(), |c| c.to_string())
    )?;
    match r.first_instability {
        Some(v) => writeln!(out, "first instability at {} = {v:.10e}", vary.name())?,
        None => writeln!(out, "first instability: none on this line")?,
    }
    writeln!(
        out,
        "{:>4}  {:>18}  {:>14}  {:<14}  {:<9}  {:>4}  {:<13}  {:>11}",
        "#",
        vary.name(),
        "frequency",
        "direction",
        "mode",
        "lobe",
        "hopf",
        "l1"
    )?;
    for (k, t) in r.transitions.iter().enumerate() {
        writeln!(
            out,
            "{:>4}  {:>18.10e}  {:>14.8e}  {:<14}  {:<9}  {:>4}  {:<13}  {:>11}",
            k + 1,
            t.value,
            t.frequency,
            format!("{:?}", t.direction).to_lowercase(),
            t.mode.as_str(),
            t.lobe,
            t.criticality.map_or("-", |c| c.as_str()),
            t.l1.map_or("-".to_string(), |l| format!("{l:+.3e}"))
        )?;
    }
    if !r.counts_agree {
        writeln!(
            out,
            "WARNING: the argument-principle counts disagree with the crossings"
        )?;
    }
    for n in &r.notes {
        writeln!(out, "note: {n}")?;
    }
    Ok(())
}

/// The changes of stability found on a scan line, one per line: the value with its bracket,
/// and the verdict (with the count right of 0) before and after; shared by the
/// quasi-polynomial, top-drive and distributed paths of `critical`.
pub fn write_changes(
    out: &mut impl Write,
    name: &str,
    found: &[drillstab::quasi::chart::Critical],
) -> Result<()> {
    let label = |v: &(drillstab::spectrum::Verdict, Option<usize>)| match v.1 {
        Some(n) => format!("{} ({n} right of 0)", v.0.as_str()),
        None => v.0.as_str().to_string(),
    };
    if found.is_empty() {
        writeln!(out, "no change of stability on the scan")?;
    }
    for c in found {
        writeln!(
            out,
            "{name} = {:.12e}  (+/- {:.1e}): {} -> {}",
            c.value,
            0.5 * c.bracket,
            label(&c.before),
            label(&c.after)
        )?;
    }
    Ok(())
}

/// The first change from a stable side: the first instability of a scan line.
pub fn first_instability(found: &[drillstab::quasi::chart::Critical]) -> Option<f64> {
    found
        .iter()
        .find(|c| c.before.0 == drillstab::spectrum::Verdict::Stable)
        .map(|c| c.value)
}

/// `critical --quasi-polynomial FILE --vary NAME --from A --to B`: every change of the count
/// right of 0 along the named parameter.
fn run_quasi(a: &CriticalArgs, path: &std::path::Path) -> Result<ExitCode> {
    use anyhow::Context;
    use drillstab::quasi::chart::{CriticalConfig, critical_values};
    if a.config.is_some() {
        anyhow::bail!("give either --quasi-polynomial or --config, not both");
    }
    if a.mode != ModeArg::All {
        anyhow::bail!("--mode applies to the drill string, not to --quasi-polynomial");
    }
    let template = crate::config::set_parameters(crate::config::quasi_template(path)?, &a.set)?;
    let config = CriticalConfig {
        scan: a.scan,
        budget: crate::interrupt::cooperative(),
        ..CriticalConfig::default()
    };
    let found = critical_values(&template, &a.vary, a.from, a.to, &config)
        .with_context(|| format!("{}", path.display()))?;
    let mut out = std::io::stdout().lock();
    if a.json {
        let j = serde_json::json!({
            "parameter": a.vary,
            "from": a.from,
            "to": a.to,
            "scan": a.scan,
            "parameters": template.parameters.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
            "critical": found,
            "first_instability": first_instability(&found),
        });
        serde_json::to_writer_pretty(&mut out, &j)?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "{}: {} from {} to {} ({} scan points, then bisection)",
            path.display(),
            a.vary,
            a.from,
            a.to,
            a.scan
        )?;
        write_changes(&mut out, &a.vary, &found)?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
