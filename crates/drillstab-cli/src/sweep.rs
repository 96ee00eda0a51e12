//! `drillstab sweep`: severity along a parameter line, up and down.

use crate::args::SweepArgs;
use crate::{report, roots};
use anyhow::{Result, bail};
use drillstab::Parameter;
use drillstab::boundary::{CrossingConfig, ModeFilter, crossings_along};
use drillstab::simulate::SimulationConfig;
use drillstab::simulate::sweep::{SweepPoint, sweep};
use plotters::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use drillstab::simulate::sweep::{MAX_STEPS, MAX_SWEEP_TIME};

#[derive(Serialize)]
struct Out<'a> {
    parameter: &'static str,
    points: &'a [SweepPoint],
    /// Torsional-mode crossings of the linear analysis along the same line.
    linear_torsional_crossings: Vec<f64>,
}

pub fn run(a: &SweepArgs) -> Result<ExitCode> {
    let vary = Parameter::from_name(&a.vary).ok_or_else(|| {
        anyhow::anyhow!(
            "vary must be one of omega, psi, kappa, nu, ca, ct, got {}",
            a.vary
        )
    })?;
    if a.steps < 2 {
        bail!("steps must be >= 2, got {}", a.steps);
    }
    // Limits before any simulation: each step runs two simulations (up and down).
    let total = 2.0 * a.steps as f64 * a.duration;
    if a.steps > MAX_STEPS {
        bail!(
            "steps must be <= {MAX_STEPS}, got {}: each step runs two simulations of duration {} (up and down), {total:.1e} time units in all; use fewer steps or split the line",
            a.steps,
            a.duration,
        );
    }
    if total > MAX_SWEEP_TIME {
        bail!(
            "duration = {}: {} steps of two simulations each make {total:.1e} time units, more than the {MAX_SWEEP_TIME:.0e} allowed; use a shorter --duration or fewer --steps",
            a.duration,
            a.steps
        );
    }
    let (lo, hi) = (a.from.min(a.to), a.from.max(a.to));
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        bail!(
            "from and to must be finite and different, got {} and {}",
            a.from,
            a.to
        );
    }
    let mut point = a.point.clone();
    roots::set_flag(&mut point, vary, lo);
    let base = roots::point(&point)?;
    let values: Vec<f64> = (0..a.steps)
        .map(|k| lo + (hi - lo) * k as f64 / (a.steps - 1) as f64)
        .collect();
    let config = SimulationConfig {
        duration: a.duration,
        perturbation: a.perturb,
        output_interval: 0.05,
        axial_boundary: drillstab::AxialBoundary::from_name(&a.axial_boundary)?,
        budget: crate::interrupt::cooperative(),
        ..SimulationConfig::default()
    };
    let points = sweep(&base, vary, &values, &config)?;
    let config_lines = CrossingConfig {
        mode: ModeFilter::Torsional,
        ..CrossingConfig::default()
    };
    let linear: Vec<f64> = crossings_along(&base, vary, lo, hi, &config_lines)
        .map(|r| r.transitions.iter().map(|t| t.value).collect())
        .unwrap_or_default();
    if let Some(path) = &a.out {
        report::write_atomic(path, csv(vary, &points).as_bytes())?;
    }
    if let Some(path) = &a.plot {
        plot(vary, &points, &linear, path)?;
    }
    let mut w = std::io::stdout().lock();
    if a.json {
        serde_json::to_writer_pretty(
            &mut w,
            &Out {
                parameter: vary.name(),
                points: &points,
                linear_torsional_crossings: linear,
            },
        )?;
        writeln!(w)?;
    } else {
        let f = |m: &Option<drillstab::simulate::measures::Measures>| {
            m.as_ref()
                .and_then(|m| m.ssi)
                .map_or("-".into(), |v| format!("{v:.4}"))
        };
        writeln!(
            w,
            "{:>14}  {:>10}  {:>10}",
            vary.name(),
            "SSI up",
            "SSI down"
        )?;
        for p in &points {
            writeln!(w, "{:>14.6}  {:>10}  {:>10}", p.value, f(&p.up), f(&p.down))?;
        }
        writeln!(w, "linear torsional crossings: {linear:?}")?;
    }
    w.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn csv(vary: Parameter, points: &[SweepPoint]) -> String {
    let mut s = format!(
        "{},ssi_up,ssi_down,stick_fraction_up,stick_fraction_down,off_bottom_up,off_bottom_down\n",
        vary.name()
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for p in points {
        let (u, d) = (p.up.as_ref(), p.down.as_ref());
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            p.value,
            opt(u.and_then(|m| m.ssi)),
            opt(d.and_then(|m| m.ssi)),
            opt(u.map(|m| m.stick_fraction)),
            opt(d.map(|m| m.stick_fraction)),
            opt(u.map(|m| m.off_bottom_fraction)),
            opt(d.map(|m| m.off_bottom_fraction)),
        ));
    }
    s
}

fn plot(vary: Parameter, points: &[SweepPoint], linear: &[f64], path: &Path) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    report::register_font()?;
    let size = (960, 560);
    match ext {
        "svg" => {
            let mut buf = String::new();
            draw(
                SVGBackend::with_string(&mut buf, size).into_drawing_area(),
                vary,
                points,
                linear,
            )?;
            report::write_atomic(path, buf.as_bytes())
        }
        "png" => report::with_temp(path, |tmp| {
            draw(
                BitMapBackend::new(tmp, size).into_drawing_area(),
                vary,
                points,
                linear,
            )
        }),
        _ => bail!("plot must end in .svg or .png, got {}", path.display()),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    vary: Parameter,
    points: &[SweepPoint],
    linear: &[f64],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |x| anyhow::anyhow!("drawing failed: {x:?}");
    root.fill(&WHITE).map_err(e)?;
    let (lo, hi) = (points[0].value, points[points.len() - 1].value);
    let ssi = |m: &Option<drillstab::simulate::measures::Measures>| m.as_ref().and_then(|m| m.ssi);
    let top = points
        .iter()
        .flat_map(|p| [ssi(&p.up), ssi(&p.down)])
        .flatten()
        .fold(1.0f64, f64::max)
        * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Stick-slip severity along {} (up: from below, down: from above)",
                vary.symbol()
            ),
            ("sans-serif", 16),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(lo..hi, 0.0..top)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} ({})", vary.symbol(), vary.name()))
        .y_desc("SSI = (max − min)/(2·mean) of bit speed")
        .draw()
        .map_err(e)?;
    for &v in linear {
        chart
            .draw_series(DashedLineSeries::new(
                [(v, 0.0), (v, top)],
                5,
                4,
                RGBColor(20, 60, 170).stroke_width(1),
            ))
            .map_err(e)?;
    }
    let blue = RGBColor(20, 60, 170);
    let red = RGBColor(200, 40, 40);
    chart
        .draw_series(LineSeries::new(
            points.iter().filter_map(|p| Some((p.value, ssi(&p.up)?))),
            blue.stroke_width(2),
        ))
        .map_err(e)?
        .label("upward pass")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2)));
    chart
        .draw_series(
            points
                .iter()
                .filter_map(|p| Some(Circle::new((p.value, ssi(&p.down)?), 4, red.filled()))),
        )
        .map_err(e)?
        .label("downward pass")
        .legend(move |(x, y)| Circle::new((x + 9, y), 4, red.filled()));
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(e)?
        .label("linear torsional boundary (dashed)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(1)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}
