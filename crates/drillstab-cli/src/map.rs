//! `drillstab map`: the stability chart of a rig in drilling units (RPM × WOB).
//!
//! Ω is proportional to the RPM and Ψ to the cutting part of the weight on bit (ERRATA §7), so
//! the Ω–Ψ chart of the library is the RPM–WOB map up to two linear changes of scale.

use crate::args::MapArgs;
use crate::config;
use crate::report::{self, CurveSet, Layer, Picture};
use anyhow::{Context, Result, bail};
use drillstab::boundary::{CrossingConfig, crossings_along};
use drillstab::chart::{Axis, ChartConfig, StabilityChart, compute_chart};
use drillstab::params::rig::{Operating, RigDescription};
use drillstab::{DimensionlessParams, Parameter};
use serde::Serialize;
use std::process::ExitCode;

fn range(spec: &str, name: &str, units: &[(&str, f64)]) -> Result<(f64, f64)> {
    let mut s = spec.trim();
    let mut factor = 1.0;
    for (suffix, f) in units {
        if let Some(rest) = s.strip_suffix(suffix) {
            s = rest;
            factor = *f;
            break;
        }
    }
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 2 {
        bail!("{name} must be LO:HI, got {spec}");
    }
    let num = |x: &str| {
        x.trim()
            .parse::<f64>()
            .with_context(|| format!("{name} must be numbers, got {spec}"))
    };
    let (lo, hi) = (num(parts[0])? * factor, num(parts[1])? * factor);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        bail!("{name} range must be finite with LO < HI, got {spec}");
    }
    Ok((lo, hi))
}

/// A labelled polyline drawn dashed.
type Guide = (String, Vec<(f64, f64)>);

#[derive(Serialize)]
struct Margin {
    /// Nearest boundary above / below in WOB (kN), and in RPM.
    wob_increase_kn: Option<f64>,
    wob_decrease_kn: Option<f64>,
    rpm_increase: Option<f64>,
    rpm_decrease: Option<f64>,
}

#[derive(Serialize)]
struct OperatingOut {
    rpm: f64,
    weight_on_bit_kn: f64,
    rate_of_penetration_m_per_h: f64,
    verdict: &'static str,
    dimensionless: DimensionlessParams,
    margin: Margin,
}

/// Distance from `start` to the nearest crossing along `vary` in each direction.
fn margins(
    base: &DimensionlessParams,
    vary: Parameter,
    start: f64,
    lo: f64,
    hi: f64,
) -> (Option<f64>, Option<f64>) {
    let config = CrossingConfig::default();
    let first = |to: f64| {
        if (to - start).abs() <= 1e-12 * start.abs().max(1.0) {
            return None;
        }
        crossings_along(base, vary, start, to, &config)
            .ok()?
            .transitions
            .first()
            .map(|t| t.value)
    };
    (first(hi), first(lo))
}

pub fn run(a: &MapArgs) -> Result<ExitCode> {
    let Some(rig) = config::rig(&a.config)? else {
        bail!(
            "{}: map needs a rig description ([pipe], [collars], ...)",
            a.config.display()
        );
    };
    let (rpm_lo, rpm_hi) = range(
        &a.rpm,
        "rpm",
        &[("rad/s", 60.0 / (2.0 * std::f64::consts::PI)), ("rpm", 1.0)],
    )?;
    if rpm_lo <= 0.0 {
        bail!("rpm must be > 0, got {rpm_lo}");
    }
    let (wob_lo, wob_hi) = range(&a.wob, "wob", &[("kN", 1e3), ("MN", 1e6), ("N", 1.0)])?;
    let w_f = rig.friction_weight_n();
    if wob_hi <= w_f {
        bail!(
            "wob must reach above the wear-flat weight W_f = {:.3} kN (no cutting below it), got {}",
            w_f / 1e3,
            a.wob
        );
    }
    let wob_lo = wob_lo.max(w_f);
    let (nx, ny) = a
        .cells
        .split_once('x')
        .and_then(|(x, y)| Some((x.parse::<usize>().ok()?, y.parse::<usize>().ok()?)))
        .with_context(|| format!("cells must be NXxNY, got {}", a.cells))?;
    // the groups that do not depend on the operating point
    let any_op = Operating {
        rpm: rpm_lo,
        weight_on_bit_n: Some(wob_hi),
        rate_of_penetration_m_per_h: None,
        axial_boundary: None,
    };
    let base = rig.physical(Some(any_op))?.to_dimensionless()?;
    let x = Axis {
        parameter: Parameter::Omega,
        lo: rig.omega_of_rpm(rpm_lo)?,
        hi: rig.omega_of_rpm(rpm_hi)?,
        cells: nx,
    };
    // vertical axis: Ψ (WOB), or ΨΩ (∝ ROP) with --rop
    let rop_range = match &a.rop {
        Some(spec) => {
            let (lo, hi) = range(spec, "rop", &[("m/s", 3600.0), ("m/h", 1.0)])?;
            if lo < 0.0 {
                bail!("rop must be >= 0, got {lo}");
            }
            Some((lo, hi))
        }
        None => None,
    };
    let per = rig.rop_per_psi_omega()?;
    let y = match rop_range {
        Some((lo, hi)) => Axis {
            parameter: Parameter::PsiOmega,
            lo: lo / per,
            hi: hi / per,
            cells: ny,
        },
        None => Axis {
            parameter: Parameter::Psi,
            lo: rig.psi_of_wob(wob_lo)?,
            hi: rig.psi_of_wob(wob_hi)?,
            cells: ny,
        },
    };
    let chart = compute_chart(&base, x, y, &ChartConfig::default())?;
    // the operating point and its margins
    let op = match rig.operating {
        Some(op) => Some(operating(&rig, op, &x, &y)?),
        None => None,
    };
    let (display, guides, y_label, guide_text) = match rop_range {
        None => (
            to_drilling_units(
                &chart,
                &rig,
                rpm_lo,
                rpm_hi,
                wob_lo / 1e3,
                wob_hi / 1e3,
                false,
            )?,
            rop_lines(&rig, rpm_lo, rpm_hi, wob_lo, wob_hi),
            "weight on bit (kN)",
            "Dashed: rate of penetration (m/h).",
        ),
        Some((lo, hi)) => (
            to_drilling_units(&chart, &rig, rpm_lo, rpm_hi, lo, hi, true)?,
            wob_lines(&rig, rpm_lo, rpm_hi, lo, hi)?,
            "rate of penetration (m/h)",
            "Dashed: weight on bit (kN).",
        ),
    };
    let mut caption = vec![
        format!(
            "Shading: whole-system verdict per cell; {} of {} cells disagree with the curves. Torsional boundary = stick-slip limit, axial = bit-bounce limit.",
            chart.disagreements,
            nx * ny
        ),
        format!(
            "{guide_text} Below W_f = {:.2} kN (wear flats) the bit does not cut.",
            w_f / 1e3
        ),
    ];
    if let Some(o) = &op {
        let f = |v: Option<f64>| v.map_or("none in range".into(), |v| format!("{v:.3}"));
        caption.push(format!(
            "Operating point {:.0} RPM, {:.1} kN, {:.1} m/h: {}; nearest boundary +{} / −{} kN, +{} / −{} RPM.",
            o.rpm, o.weight_on_bit_kn, o.rate_of_penetration_m_per_h, o.verdict,
            f(o.margin.wob_increase_kn), f(o.margin.wob_decrease_kn), f(o.margin.rpm_increase), f(o.margin.rpm_decrease)
        ));
    }
    let title = format!(
        "Stick-slip map of {} (N = {}, ν = {:.3}, κ = {:.3}, c_A = {}, c_T = {})",
        a.config
            .file_name()
            .map_or("rig".into(), |n| n.to_string_lossy().to_string()),
        base.n_blades,
        base.nu,
        base.kappa,
        base.c_axial,
        base.c_torsional
    );
    let pic = Picture {
        title,
        caption,
        x_label: Some("rotary speed (RPM)".into()),
        y_label: Some(y_label.into()),
        shade: Some(&display),
        guides,
        markers: op
            .as_ref()
            .map(|o| {
                let y = if rop_range.is_some() {
                    o.rate_of_penetration_m_per_h
                } else {
                    o.weight_on_bit_kn
                };
                ("operating point".to_string(), (o.rpm, y))
            })
            .into_iter()
            .collect(),
        layers: vec![Layer {
            chart: &display,
            curves: CurveSet::All,
            family: None,
        }],
    };
    if let Some(path) = &a.out {
        match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => report::write_atomic(path, report::picture_svg(&pic)?.as_bytes())?,
            Some("png") => report::picture_png(&pic, path)?,
            _ => bail!("out must end in .svg or .png, got {}", path.display()),
        }
    }
    if let Some(path) = &a.csv {
        let header = if rop_range.is_some() {
            "rpm,rop_m_per_h"
        } else {
            "rpm,wob_kn"
        };
        report::write_atomic(
            path,
            report::chart_csv(&display)
                .replacen(&format!("omega,{}", y.parameter.name()), header, 1)
                .as_bytes(),
        )?;
    }
    if let Some(path) = &a.json {
        let v = serde_json::json!({ "chart_dimensionless": chart, "operating_point": op, "friction_weight_kn": w_f / 1e3 });
        report::write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    if !a.quiet {
        println!("{}", pic.caption.join("\n"));
    }
    Ok(ExitCode::SUCCESS)
}

fn operating(rig: &RigDescription, op: Operating, x: &Axis, y: &Axis) -> Result<OperatingOut> {
    let phys = rig.physical(Some(op))?;
    let p = phys.to_dimensionless()?;
    let ss = phys.steady_state()?;
    let verdict = drillstab::spectrum::drill_string_spectrum(
        &p,
        &drillstab::spectrum::SpectrumConfig::default(),
    )?
    .verdict;
    let (psi_up, psi_down) = margins(
        &p,
        Parameter::Psi,
        p.psi,
        y.lo.max(0.0),
        y.hi.max(p.psi * 2.0),
    );
    let (om_up, om_down) = margins(
        &p,
        Parameter::Omega,
        p.omega,
        x.lo.min(p.omega * 0.5),
        x.hi.max(p.omega * 2.0),
    );
    let wob = |psi: f64| rig.wob_of_psi(psi).map(|w| w / 1e3);
    let rpm = |om: f64| rig.rpm_of_omega(om);
    let w0 = ss.weight_on_bit_n / 1e3;
    let r0 = op.rpm;
    Ok(OperatingOut {
        rpm: r0,
        weight_on_bit_kn: w0,
        rate_of_penetration_m_per_h: phys.feed_velocity_m_per_s * 3600.0,
        verdict: verdict.as_str(),
        dimensionless: p,
        margin: Margin {
            wob_increase_kn: psi_up.map(|v| wob(v).map(|w| w - w0)).transpose()?,
            wob_decrease_kn: psi_down.map(|v| wob(v).map(|w| w0 - w)).transpose()?,
            rpm_increase: om_up.map(|v| rpm(v).map(|r| r - r0)).transpose()?,
            rpm_decrease: om_down.map(|v| rpm(v).map(|r| r0 - r)).transpose()?,
        },
    })
}

/// The chart re-scaled to RPM and kN (both maps are linear).
fn to_drilling_units(
    c: &StabilityChart,
    rig: &RigDescription,
    rpm_lo: f64,
    rpm_hi: f64,
    kn_lo: f64,
    kn_hi: f64,
    rop: bool,
) -> Result<StabilityChart> {
    let mut d = c.clone();
    d.x = Axis {
        lo: rpm_lo,
        hi: rpm_hi,
        ..c.x
    };
    d.y = Axis {
        lo: kn_lo,
        hi: kn_hi,
        ..c.y
    };
    for curve in &mut d.curves {
        for p in &mut curve.points {
            p.x = rig.rpm_of_omega(p.x)?;
            p.y = if rop {
                p.y * rig.rop_per_psi_omega()?
            } else {
                rig.wob_of_psi(p.y)? / 1e3
            };
        }
    }
    Ok(d)
}

/// ROP iso-lines: W = W_f + ROP·2πζsa/Ω_rot, for round values spanning the map.
fn rop_lines(
    rig: &RigDescription,
    rpm_lo: f64,
    rpm_hi: f64,
    wob_lo: f64,
    wob_hi: f64,
) -> Vec<Guide> {
    let top = rig.rop_m_per_h(rpm_hi, wob_hi);
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0]
        .into_iter()
        .find(|s| top / s <= 8.0)
        .unwrap_or(500.0);
    let per = rig.rop_m_per_h(1.0, rig.friction_weight_n() + 1.0); // m/h per RPM per N
    (1..=8)
        .map(|k| k as f64 * step)
        .filter(|r| *r < top)
        .map(|rop| {
            let pts: Vec<(f64, f64)> = (0..=100)
                .map(|i| rpm_lo + (rpm_hi - rpm_lo) * i as f64 / 100.0)
                .map(|rpm| (rpm, (rig.friction_weight_n() + rop / (per * rpm)) / 1e3))
                .filter(|&(_, w)| w * 1e3 <= wob_hi && w * 1e3 >= wob_lo)
                .collect();
            (format!("{rop} m/h"), pts)
        })
        .filter(|(_, p)| p.len() >= 2)
        .collect()
}

/// Weight-on-bit iso-lines in the RPM–ROP plane: ROP = (W − W_f)Ω_rot/(2πζsa), straight lines
/// through the origin.
fn wob_lines(
    rig: &RigDescription,
    rpm_lo: f64,
    rpm_hi: f64,
    rop_lo: f64,
    rop_hi: f64,
) -> Result<Vec<Guide>> {
    let w_f = rig.friction_weight_n();
    // the heaviest weight whose line still enters the box (at the lowest speed)
    let per_newton = rig.rop_m_per_h(rpm_lo, w_f + 1.0);
    let w_top = w_f + rop_hi / per_newton.max(f64::MIN_POSITIVE);
    let span = w_top / 1e3;
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0]
        .into_iter()
        .find(|s| span / s <= 8.0)
        .unwrap_or(1000.0);
    Ok((1..=8)
        .map(|k| k as f64 * step)
        .filter(|w_kn| w_kn * 1e3 > w_f)
        .map(|w_kn| {
            let pts: Vec<(f64, f64)> = (0..=100)
                .map(|i| rpm_lo + (rpm_hi - rpm_lo) * i as f64 / 100.0)
                .map(|rpm| (rpm, rig.rop_m_per_h(rpm, w_kn * 1e3)))
                .filter(|&(_, r)| r >= rop_lo && r <= rop_hi)
                .collect();
            (format!("{w_kn:.0} kN"), pts)
        })
        .filter(|(_, p)| p.len() >= 2)
        .collect())
}
