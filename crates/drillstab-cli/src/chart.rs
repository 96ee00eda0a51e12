//! `drillstab chart`: a stability chart in any plane of two parameters.

use crate::args::ChartArgs;
use crate::report::{self, CurveSet};
use crate::roots;
use anyhow::{Context, Result, bail};
use drillstab::chart::{Axis, ChartConfig, StabilityChart, compute_chart};
use drillstab::{DimensionlessParams, Parameter};
use std::path::Path;
use std::process::ExitCode;

/// Parse NAME:LO:HI[:CELLS].
pub fn parse_axis(spec: &str, default_cells: usize) -> Result<Axis> {
    let parts: Vec<&str> = spec.split(':').collect();
    if !(3..=4).contains(&parts.len()) {
        bail!("axis must be NAME:LO:HI[:CELLS], got {spec}");
    }
    let parameter = Parameter::from_name(parts[0]).with_context(|| {
        format!(
            "axis parameter must be one of omega, psi, kappa, nu, ca, ct, got {}",
            parts[0]
        )
    })?;
    let num = |s: &str, what: &str| -> Result<f64> {
        s.parse::<f64>()
            .with_context(|| format!("{} {what} must be a number, got {s}", parameter.name()))
    };
    let (lo, hi) = (num(parts[1], "lower end")?, num(parts[2], "upper end")?);
    let cells = match parts.get(3) {
        Some(c) => c
            .parse::<usize>()
            .with_context(|| format!("cells must be a whole number, got {c}"))?,
        None => default_cells,
    };
    let axis = Axis {
        parameter,
        lo,
        hi,
        cells,
    };
    axis.validate()?;
    Ok(axis)
}

/// Write what was asked for: picture, CSV, JSON.
pub fn write_outputs(
    c: &StabilityChart,
    title: &str,
    caption: &[String],
    out: Option<&Path>,
    csv: Option<&Path>,
    json: Option<&Path>,
    curves: CurveSet,
) -> Result<()> {
    if let Some(path) = out {
        let pic = report::Picture {
            title: title.to_string(),
            caption: caption.to_vec(),
            x_label: None,
            y_label: None,
            shade: (curves == CurveSet::All).then_some(c),
            guides: Vec::new(),
            markers: Vec::new(),
            tiles: Vec::new(),
            layers: vec![report::Layer {
                chart: c,
                curves,
                family: None,
            }],
        };
        match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => report::write_atomic(path, report::picture_svg(&pic)?.as_bytes())?,
            Some("png") => report::picture_png(&pic, path)?,
            _ => bail!("out must end in .svg or .png, got {}", path.display()),
        }
    }
    if let Some(path) = csv {
        report::write_atomic(path, report::chart_csv(c).as_bytes())?;
    }
    if let Some(path) = json {
        let v = serde_json::json!({
            "title": title,
            "caption": caption,
            "chart": c,
            "undetermined": c.disagreements,
        });
        report::write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    Ok(())
}

pub fn run(a: &ChartArgs) -> Result<ExitCode> {
    if a.nonlinear {
        return crate::envelope::run(a);
    }
    let x = parse_axis(&a.x, 160)?;
    let y = parse_axis(&a.y, 120)?;
    let base: DimensionlessParams = {
        let mut point = a.point.clone();
        // the axes' own flags are replaced by the axis ranges: validate the rest at a corner
        for ax in [x, y] {
            roots::set_flag(&mut point, ax.parameter, ax.lo);
        }
        roots::point(&point)?
    };
    let budget = crate::interrupt::cooperative();
    let config = ChartConfig {
        abscissa: a.abscissa,
        budget: budget.clone(),
        ..ChartConfig::default()
    };
    let chart = {
        let label = format!("chart {} x {} cells", x.cells, y.cells);
        let _progress = crate::progress::Progress::start(&label, &budget, !a.quiet);
        compute_chart(&base, x, y, &config)?
    };
    let what = if a.torsional_only {
        "torsional-mode boundary"
    } else {
        "whole-system stability"
    };
    let title = format!(
        "{what} in the {}–{} plane ({})",
        x.parameter.symbol(),
        y.parameter.symbol(),
        report::fixed_parameters(&chart)
    );
    let caption = vec![
        format!(
            "Shading: verdict of every cell (argument-principle count); {} of {} cells disagree with the curves.",
            chart.disagreements,
            x.cells * y.cells
        ),
        "Curves: D-subdivision boundaries (a root pair on the imaginary axis); k = lobe, U = ωΔτ/2π in [k−1, k).".into(),
    ];
    let mut caption = caption;
    if chart.abscissa.is_some() {
        caption.push(format!(
            "Colour: spectral abscissa max Re λ (green < 0 < red); {} cells where it contradicts the count.",
            chart.abscissa_disagreements
        ));
    }
    let curves = if a.torsional_only {
        CurveSet::Torsional
    } else {
        CurveSet::All
    };
    write_outputs(
        &chart,
        &title,
        &caption,
        a.out.as_deref(),
        a.csv.as_deref(),
        a.json.as_deref(),
        curves,
    )?;
    if !a.quiet {
        let stable = chart
            .states
            .iter()
            .filter(|s| **s == drillstab::chart::CellState::Stable)
            .count();
        println!(
            "{title}\n{} x {} cells: {stable} stable, {} undetermined; {} boundary curves",
            x.cells,
            y.cells,
            chart.disagreements,
            chart.curves.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}
