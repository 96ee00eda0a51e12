//! `drillstab chart --nonlinear`: the nonlinear envelope of a plane (classes by simulation,
//! the linear boundaries overlaid).

use crate::args::{ChartArgs, MapArgs};
use crate::chart::parse_axis;
use crate::report::{self, CurveSet, Layer, Picture};
use crate::roots;
use anyhow::{Result, bail};
use drillstab::chart::ChartConfig;
use drillstab::envelope::{Class, EnvelopeChart, EnvelopeConfig, compute_envelope};
use drillstab::map::{Vertical, rig_envelope};
use drillstab::{AxialBoundary, DimensionlessParams};
use plotters::style::RGBColor;
use std::io::Write;
use std::process::ExitCode;

/// Colour of a class: light for the steady state, red for stick-slip (darker with the SSI),
/// blue for bounce, purple for both, amber for bistable (stick-slip beside a stable steady
/// state), grey when undetermined.
fn colour(class: Class, ssi: Option<f64>) -> RGBColor {
    let shade = |(r, g, b): (f64, f64, f64)| {
        // intensity from the SSI: 0 → light, ≥ 2 → full
        let k = 0.35 + 0.65 * (ssi.unwrap_or(1.0) / 2.0).clamp(0.0, 1.0);
        let mix = |c: f64| (255.0 - k * (255.0 - c)).round() as u8;
        RGBColor(mix(r), mix(g), mix(b))
    };
    match class {
        Class::Stable => RGBColor(214, 239, 214),
        Class::Bistable => shade((230.0, 150.0, 0.0)),
        Class::LimitCycle => shade((200.0, 170.0, 120.0)),
        Class::StickSlip => shade((200.0, 30.0, 30.0)),
        Class::BitBounce => shade((40.0, 80.0, 200.0)),
        Class::StickSlipAndBounce => shade((140.0, 40.0, 160.0)),
        Class::Stalled => RGBColor(60, 60, 60),
        Class::Undetermined => RGBColor(170, 170, 170),
    }
}

fn csv(e: &EnvelopeChart) -> String {
    let c = &e.linear;
    format!(
        "{},{}{}",
        c.x.parameter.name(),
        c.y.parameter.name(),
        csv_in(e, (c.x.lo, c.x.hi), (c.y.lo, c.y.hi))
    )
}

/// The CSV after its first two column names, with the cell centres on axes `x`, `y`.
fn csv_in(e: &EnvelopeChart, x: (f64, f64), y: (f64, f64)) -> String {
    let c = &e.linear;
    let centre =
        |(lo, hi): (f64, f64), i: usize, n: usize| lo + (i as f64 + 0.5) * (hi - lo) / n as f64;
    let mut s = String::from(
        ",class,ssi,stick_fraction,off_bottom_fraction,period,torque_peak_to_peak,settled,linear\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for j in 0..c.y.cells {
        for i in 0..c.x.cells {
            let cell = &e.cells[j * c.x.cells + i];
            let linear = match cell.linearly_stable {
                Some(true) => "stable",
                Some(false) => "unstable",
                None => "undetermined",
            };
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{linear}\n",
                centre(x, i, c.x.cells),
                centre(y, j, c.y.cells),
                cell.class.name(),
                opt(cell.ssi),
                cell.stick_fraction,
                cell.off_bottom_fraction,
                opt(cell.period),
                opt(cell.torque_peak_to_peak),
                cell.settled,
            ));
        }
    }
    s
}

/// Cells as coloured tiles over axes (lo, hi, cells) in display units.
fn tiles(
    e: &EnvelopeChart,
    (xlo, xhi, nx): (f64, f64, usize),
    (ylo, yhi, ny): (f64, f64, usize),
) -> Vec<((f64, f64, f64, f64), RGBColor)> {
    let (dx, dy) = ((xhi - xlo) / nx as f64, (yhi - ylo) / ny as f64);
    e.cells
        .iter()
        .enumerate()
        .map(|(k, cell)| {
            let (i, j) = ((k % nx) as f64, (k / nx) as f64);
            (
                (
                    xlo + i * dx,
                    xlo + (i + 1.0) * dx,
                    ylo + j * dy,
                    ylo + (j + 1.0) * dy,
                ),
                colour(cell.class, cell.ssi),
            )
        })
        .collect()
}

fn caption(e: &EnvelopeChart) -> Vec<String> {
    let counts: Vec<String> = e
        .counts
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(class, n)| format!("{} {n}", class.name()))
        .collect();
    vec![
        "cells: green stable, amber bistable (stick-slip beside a stable steady state), red stick-slip,".into(),
        "blue bit bounce, purple both (darker: larger SSI), grey undetermined, black stalled".into(),
        format!("curves: linear boundaries; counts: {}", counts.join(", ")),
    ]
}

fn json(e: &EnvelopeChart, extra: serde_json::Value) -> serde_json::Value {
    let c = &e.linear;
    let mut v = serde_json::json!({
        "x": c.x,
        "y": c.y,
        "base": c.base,
        "counts": e.counts.iter().map(|(k, n)| (k.name(), *n)).collect::<std::collections::BTreeMap<_, _>>(),
        "cells": e.cells.iter().map(|cell| serde_json::json!({
            "class": cell.class,
            "ssi": cell.ssi,
            "stick_fraction": cell.stick_fraction,
            "off_bottom_fraction": cell.off_bottom_fraction,
            "period": cell.period,
            "torque_peak_to_peak": cell.torque_peak_to_peak,
            "settled": cell.settled,
            "linearly_stable": cell.linearly_stable,
        })).collect::<Vec<_>>(),
        "linear": c,
    });
    if let (Some(o), serde_json::Value::Object(x)) = (v.as_object_mut(), extra) {
        o.extend(x);
    }
    v
}

fn summary(e: &EnvelopeChart, what: &str, duration: f64) -> Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "nonlinear envelope, {what}, runs up to tau = {duration}:"
    )?;
    for (class, n) in &e.counts {
        if *n > 0 {
            writeln!(out, "  {:<22} {n}", class.name())?;
        }
    }
    Ok(())
}

/// Run `map --nonlinear`: the envelope of a rig in drilling units.
pub fn run_map(a: &MapArgs) -> Result<ExitCode> {
    let (rig, spec) = crate::map::spec(a)?;
    // the envelope simulates the rig file's own top drive ([top_drive]); the flags that draw
    // other controllers' linear onsets do not apply to it
    if !a.controllers.is_empty() || a.td_inertia.is_some() {
        bail!(
            "--controllers and --td-inertia draw linear onset lines; map --nonlinear simulates the rig file's [top_drive] (set it there)"
        );
    }
    if !(a.duration.is_finite() && a.duration > 0.0) {
        bail!("duration must be finite and > 0, got {}", a.duration);
    }
    let budget = crate::interrupt::cooperative();
    let cfg = EnvelopeConfig {
        duration: a.duration,
        budget: budget.clone(),
        ..EnvelopeConfig::default()
    };
    let chart_config = ChartConfig {
        budget: budget.clone(),
        ..ChartConfig::default()
    };
    let (m, e) = {
        let label = format!("nonlinear map {} x {} cells", spec.cells.0, spec.cells.1);
        let _progress = crate::progress::Progress::start(&label, &budget, !a.quiet);
        rig_envelope(&rig, &spec, &chart_config, &cfg)?
    };
    let d = &m.display;
    let rop_map = m.vertical == Vertical::RateOfPenetration;
    // a controlled top: its linear stick-slip onset over the tiles (the curves are the rigid
    // top's)
    let (lines, controllers) =
        crate::map::controller_lines(a, &rig, &spec, rop_map, m.top_drive_onset.as_ref())?;
    let mut caption = caption(&e);
    if !controllers.is_empty() {
        caption.push(
            "Runs and per-cell linear verdicts with the rig's top drive; mode boundaries: rigid top; coloured line: the stick-slip onset with the top drive."
                .into(),
        );
    }
    if let Some(path) = &a.out {
        let pic = Picture {
            title: format!(
                "nonlinear stick-slip envelope of {} ({} boundary)",
                a.config.display(),
                spec.axial_boundary.name()
            ),
            caption,
            x_label: Some("rotary speed (RPM)".into()),
            y_label: Some(
                if rop_map {
                    "rate of penetration (m/h)"
                } else {
                    "weight on bit (kN)"
                }
                .into(),
            ),
            shade: None,
            guides: Vec::new(),
            markers: crate::map::operating_marker(m.operating.as_ref(), rop_map),
            tiles: tiles(&e, (d.x.lo, d.x.hi, d.x.cells), (d.y.lo, d.y.hi, d.y.cells)),
            lines,
            layers: vec![Layer {
                chart: d,
                curves: CurveSet::All,
                family: None,
            }],
        };
        report::write_picture(&pic, path)?;
    }
    if let Some(path) = &a.csv {
        let header = if rop_map {
            "rpm,rop_m_per_h"
        } else {
            "rpm,wob_kn"
        };
        let body = csv_in(&e, (d.x.lo, d.x.hi), (d.y.lo, d.y.hi));
        report::write_atomic(path, format!("{header}{body}").as_bytes())?;
    }
    if let Some(path) = &a.json {
        let v = json(
            &e,
            serde_json::json!({
                "axial_boundary": spec.axial_boundary.name(),
                "duration": cfg.duration,
                "operating_point": m.operating,
                "display": { "x": d.x, "y": d.y },
                "top_drive": rig.top_drive,
            }),
        );
        report::write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    if !a.quiet {
        summary(
            &e,
            &format!("{} x {} cells", spec.cells.0, spec.cells.1),
            cfg.duration,
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Run `chart --nonlinear`.
pub fn run(a: &ChartArgs) -> Result<ExitCode> {
    let x = parse_axis(&a.x, 40)?;
    let y = parse_axis(&a.y, 30)?;
    let base: DimensionlessParams = {
        let mut point = a.point.clone();
        for ax in [x, y] {
            roots::set_flag(&mut point, ax.parameter, ax.lo);
        }
        roots::point(&point)?
    };
    if !(a.duration.is_finite() && a.duration > 0.0) {
        bail!("duration must be finite and > 0, got {}", a.duration);
    }
    let budget = crate::interrupt::cooperative();
    let cfg = EnvelopeConfig {
        duration: a.duration,
        axial_boundary: AxialBoundary::from_name(&a.axial_boundary)?,
        budget: budget.clone(),
        ..EnvelopeConfig::default()
    };
    let chart_config = ChartConfig {
        budget: budget.clone(),
        ..ChartConfig::default()
    };
    let e = {
        let label = format!("nonlinear chart {} x {} cells", x.cells, y.cells);
        let _progress = crate::progress::Progress::start(&label, &budget, !a.quiet);
        compute_envelope(&base, x, y, &chart_config, &cfg)?
    };
    let c = &e.linear;
    if let Some(path) = &a.out {
        let pic = Picture {
            title: format!(
                "nonlinear envelope in the {}–{} plane ({} boundary)",
                x.parameter.symbol(),
                y.parameter.symbol(),
                cfg.axial_boundary.name()
            ),
            caption: caption(&e),
            x_label: None,
            y_label: None,
            shade: None,
            guides: Vec::new(),
            markers: Vec::new(),
            tiles: tiles(&e, (x.lo, x.hi, x.cells), (y.lo, y.hi, y.cells)),
            lines: Vec::new(),
            layers: vec![Layer {
                chart: c,
                curves: CurveSet::All,
                family: None,
            }],
        };
        report::write_picture(&pic, path)?;
    }
    if let Some(path) = &a.csv {
        report::write_atomic(path, csv(&e).as_bytes())?;
    }
    if let Some(path) = &a.json {
        let v = json(
            &e,
            serde_json::json!({
                "axial_boundary": cfg.axial_boundary.name(),
                "duration": cfg.duration,
            }),
        );
        report::write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    if !a.quiet {
        summary(
            &e,
            &format!("{} x {} cells", x.cells, y.cells),
            cfg.duration,
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
