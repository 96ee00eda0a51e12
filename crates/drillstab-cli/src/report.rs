//! Writing results: atomic file writes, CSV/JSON of charts, and SVG pictures (plotters).

use anyhow::{Context, Result, bail};
use drillstab::characteristic::Mode;
use drillstab::chart::{CellState, StabilityChart};
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` through a temporary file in the same folder, then rename, so that a
/// failure never leaves a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    with_temp(path, |tmp| {
        let mut f = std::fs::File::create(tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
        Ok(())
    })
}

/// The chart's cells as CSV: x, y, state, count, implied count, spectral abscissa (if computed).
pub fn chart_csv(c: &StabilityChart) -> String {
    let mut s = format!(
        "{},{},state,unstable_count,implied_count,spectral_abscissa\n",
        c.x.parameter.name(),
        c.y.parameter.name()
    );
    for j in 0..c.y.cells {
        for i in 0..c.x.cells {
            let k = j * c.x.cells + i;
            let state = match c.states[k] {
                CellState::Stable => "stable",
                CellState::Unstable => "unstable",
                CellState::Undetermined => "undetermined",
            };
            let opt = |v: Option<usize>| v.map_or(String::new(), |v| v.to_string());
            s.push_str(&format!(
                "{},{},{state},{},{},{}\n",
                c.x.centre(i),
                c.y.centre(j),
                opt(c.counts[k]),
                opt(c.implied[k]),
                c.abscissa
                    .as_ref()
                    .and_then(|a| a[k])
                    .map_or(String::new(), |v| v.to_string())
            ));
        }
    }
    s
}

/// Title line with the fixed parameters.
pub fn fixed_parameters(c: &StabilityChart) -> String {
    let b = &c.base;
    let mut parts = vec![format!("N = {}", b.n_blades)];
    for (p, v) in [
        (drillstab::Parameter::Nu, b.nu),
        (drillstab::Parameter::Kappa, b.kappa),
        (drillstab::Parameter::CAxial, b.c_axial),
        (drillstab::Parameter::CTorsional, b.c_torsional),
        (drillstab::Parameter::Psi, b.psi),
        (drillstab::Parameter::Omega, b.omega),
    ] {
        let derived_psi = p == drillstab::Parameter::Psi
            && (c.x.parameter == drillstab::Parameter::PsiOmega
                || c.y.parameter == drillstab::Parameter::PsiOmega);
        if p != c.x.parameter && p != c.y.parameter && !derived_psi {
            parts.push(format!("{} = {v}", p.symbol()));
        }
    }
    parts.join(", ")
}

/// Which curves to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveSet {
    /// Both modes.
    All,
    /// Torsional only (the stick-slip limit).
    Torsional,
}

/// One set of curves drawn into a picture.
pub struct Layer<'a> {
    /// Where the curves come from.
    pub chart: &'a StabilityChart,
    /// Which of them.
    pub curves: CurveSet,
    /// One colour and legend entry for the whole layer (family members); `None`: colour by mode.
    pub family: Option<(RGBColor, String)>,
}

/// A picture: optional shading by one chart's verdicts, curve layers, labels and caption.
pub struct Picture<'a> {
    /// Title line.
    pub title: String,
    /// Caption lines under the plot.
    pub caption: Vec<String>,
    /// Axis labels (default: symbol and name of the parameter).
    pub x_label: Option<String>,
    /// Vertical axis label.
    pub y_label: Option<String>,
    /// Shade cells by this chart's verdicts.
    pub shade: Option<&'a StabilityChart>,
    /// Curves.
    pub layers: Vec<Layer<'a>>,
    /// Extra labelled polylines (dashed grey: ROP iso-lines and the like).
    pub guides: Vec<(String, Vec<(f64, f64)>)>,
    /// Labelled points (the operating point).
    pub markers: Vec<(String, (f64, f64))>,
    /// Coloured cells ([x0, x1] × [y0, y1], colour) drawn under the curves (the classes of a
    /// nonlinear chart).
    pub tiles: Vec<((f64, f64, f64, f64), RGBColor)>,
    /// Solid coloured polylines with a legend entry each (the stick-slip boundary of each
    /// top-drive controller); a NaN point breaks the line.
    pub lines: Vec<Line>,
}

/// A labelled, coloured polyline of [`Picture::lines`].
pub type Line = (String, RGBColor, Vec<(f64, f64)>);

/// Distinct colours for family members.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(20, 60, 170),
    RGBColor(200, 40, 40),
    RGBColor(30, 140, 60),
    RGBColor(150, 60, 170),
    RGBColor(220, 140, 0),
    RGBColor(0, 150, 160),
];

/// The embedded font (DejaVu Sans, see `assets/DejaVuSans-LICENSE.txt`): text renders the
/// same on a machine without any fonts installed.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Register the embedded font under `sans-serif` (once).
pub fn register_font() -> Result<()> {
    static ONCE: std::sync::Once = std::sync::Once::new();
    let mut ok = true;
    ONCE.call_once(|| {
        ok = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        bail!("the embedded font could not be loaded")
    }
}

fn size(pic: &Picture) -> (u32, u32) {
    (960, 640 + 24 + 18 * pic.caption.len() as u32)
}

/// Render a picture as SVG.
pub fn picture_svg(pic: &Picture) -> Result<String> {
    register_font()?;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size(pic)).into_drawing_area();
        render(root, pic)?;
    }
    Ok(buf)
}

/// Run `write` on a temporary file beside `path`, then rename it to `path`; on failure the
/// temporary file is removed.
pub fn with_temp(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .context("output path has no file name")?
        .to_string_lossy();
    // keep the extension last: image encoders choose the format from it
    let ext = path
        .extension()
        .map_or(String::new(), |e| format!(".{}", e.to_string_lossy()));
    let tmp = dir.join(format!(".{name}.{}.tmp{ext}", std::process::id()));
    // Ctrl-C: nothing is started after it, and a write in progress is not renamed into place
    // (the temporary file is removed here, or by the interrupt handler on a second Ctrl-C).
    if crate::interrupt::interrupted() {
        return Err(drillstab::Error::Cancelled.into());
    }
    crate::interrupt::register_temp(&tmp);
    let result = write(&tmp).and_then(|_| {
        if crate::interrupt::interrupted() {
            return Err(drillstab::Error::Cancelled.into());
        }
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    crate::interrupt::forget_temp(&tmp);
    result
}

/// Refuse a picture path that [`write_picture`] cannot write, before any work is done.
pub fn check_picture_path(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg" | "png") => Ok(()),
        _ => anyhow::bail!("out must end in .svg or .png, got {}", path.display()),
    }
}

/// Write a picture as SVG or PNG by the extension of `path` (atomically).
pub fn write_picture(pic: &Picture, path: &Path) -> Result<()> {
    check_picture_path(path)?;
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => write_atomic(path, picture_svg(pic)?.as_bytes()),
        _ => picture_png(pic, path),
    }
}

/// Render a picture as PNG into `path` (through a temporary file, then renamed).
pub fn picture_png(pic: &Picture, path: &Path) -> Result<()> {
    register_font()?;
    with_temp(path, |tmp| {
        render(BitMapBackend::new(tmp, size(pic)).into_drawing_area(), pic)
    })
}

fn render<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    pic: &Picture,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let first = pic
        .shade
        .or(pic.layers.first().map(|l| l.chart))
        .context("nothing to draw")?;
    let (xa, ya) = (first.x, first.y);
    {
        root.fill(&WHITE).map_err(plot_err)?;
        let (main, bottom) = root.split_vertically(640);
        let mut chart = ChartBuilder::on(&main)
            .caption(&pic.title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(xa.lo..xa.hi, ya.lo..ya.hi)
            .map_err(plot_err)?;
        let x_label = pic
            .x_label
            .clone()
            .unwrap_or_else(|| format!("{} ({})", xa.parameter.symbol(), xa.parameter.name()));
        let y_label = pic
            .y_label
            .clone()
            .unwrap_or_else(|| format!("{} ({})", ya.parameter.symbol(), ya.parameter.name()));
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot_err)?;
        chart
            .draw_series(pic.tiles.iter().map(|&((x0, x1, y0, y1), color)| {
                Rectangle::new([(x0, y0), (x1, y1)], color.filled())
            }))
            .map_err(plot_err)?;
        let stable = RGBColor(214, 239, 214);
        let unstable = RGBColor(246, 208, 200);
        let undetermined = RGBColor(170, 170, 170);
        if let Some(c) = pic.shade {
            let (dx, dy) = (
                (c.x.hi - c.x.lo) / c.x.cells as f64,
                (c.y.hi - c.y.lo) / c.y.cells as f64,
            );
            // one rectangle per run of equal cells in a row keeps the SVG small
            let mut runs = Vec::new();
            for j in 0..c.y.cells {
                let mut i = 0;
                while i < c.x.cells {
                    let state = c.states[j * c.x.cells + i];
                    let mut e = i + 1;
                    while e < c.x.cells && c.states[j * c.x.cells + e] == state {
                        e += 1;
                    }
                    runs.push((i, e, j, state));
                    i = e;
                }
            }
            chart
                .draw_series(runs.into_iter().map(|(i, e, j, state)| {
                    let x0 = c.x.lo + i as f64 * dx;
                    let y0 = c.y.lo + j as f64 * dy;
                    let color = match state {
                        CellState::Stable => stable,
                        CellState::Unstable => unstable,
                        CellState::Undetermined => undetermined,
                    };
                    Rectangle::new(
                        [(x0, y0), (c.x.lo + e as f64 * dx, y0 + dy)],
                        color.filled(),
                    )
                }))
                .map_err(plot_err)?;
            if let Some(field) = &c.abscissa {
                // colour by max Re λ on a symmetric square-root scale
                let top = field
                    .iter()
                    .flatten()
                    .fold(0.0f64, |m, v| m.max(v.abs()))
                    .max(1e-12);
                chart
                    .draw_series((0..c.x.cells * c.y.cells).filter_map(|k| {
                        let v = field[k]?;
                        let t = (v.abs() / top).sqrt();
                        let mix =
                            |a: u8, b: u8| (f64::from(a) + t * (f64::from(b) - f64::from(a))) as u8;
                        let color = if v < 0.0 {
                            RGBColor(mix(235, 30), mix(245, 120), mix(235, 40))
                        } else {
                            RGBColor(mix(250, 180), mix(230, 20), mix(225, 20))
                        };
                        let (i, j) = (k % c.x.cells, k / c.x.cells);
                        let (x0, y0) = (c.x.lo + i as f64 * dx, c.y.lo + j as f64 * dy);
                        Some(Rectangle::new(
                            [(x0, y0), (x0 + dx, y0 + dy)],
                            color.filled(),
                        ))
                    }))
                    .map_err(plot_err)?;
            }
            let mut legend = vec![
                (stable, "stable (whole system)"),
                (unstable, "unstable (whole system)"),
            ];
            if c.disagreements > 0 {
                legend.push((undetermined, "undetermined (grid and curves disagree)"));
            }
            for (color, label) in legend {
                chart
                    .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                    .map_err(plot_err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 18, y + 5)], color.filled())
                    });
            }
        }
        let torsional = RGBColor(20, 60, 170);
        let axial = RGBColor(210, 110, 20);
        for layer in &pic.layers {
            let c = layer.chart;
            let mut labelled = [false, false];
            let mut labelled_sub = false;
            for curve in &c.curves {
                if layer.curves == CurveSet::Torsional && curve.mode != Mode::Torsional {
                    continue;
                }
                let (color, width, idx, label) = match &layer.family {
                    Some((color, label)) => (*color, 2, 0, label.clone()),
                    None if curve.mode == Mode::Torsional => (
                        torsional,
                        3,
                        0,
                        "torsional-mode boundary (stick-slip limit)".to_string(),
                    ),
                    None => (axial, 2, 1, "axial-mode boundary".to_string()),
                };
                let pts: Vec<(f64, f64)> = curve.points.iter().map(|p| (p.x, p.y)).collect();
                let series = chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(width)))
                    .map_err(plot_err)?;
                if !labelled[idx] {
                    labelled[idx] = true;
                    series.label(label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(width))
                    });
                }
                // subcritical stretches: white dashes over the line (stick-slip can exist on
                // the stable side there)
                for run in subcritical_runs(&curve.points) {
                    chart
                        .draw_series(DashedLineSeries::new(
                            run,
                            5,
                            5,
                            WHITE.stroke_width(width.max(2) - 1),
                        ))
                        .map_err(plot_err)?;
                    if !labelled_sub {
                        labelled_sub = true;
                        chart
                            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                            .map_err(plot_err)?
                            .label(
                                "dashed: subcritical Hopf (stick-slip possible on the stable side)",
                            )
                            .legend(move |(x, y)| {
                                EmptyElement::at((x, y))
                                    + PathElement::new(vec![(0, 0), (18, 0)], color.stroke_width(3))
                                    + PathElement::new(vec![(4, 0), (8, 0)], WHITE.stroke_width(2))
                                    + PathElement::new(
                                        vec![(12, 0), (16, 0)],
                                        WHITE.stroke_width(2),
                                    )
                            });
                    }
                }
                // lobe label at the lowest point inside the box
                if let Some(p) = curve
                    .points
                    .iter()
                    .filter(|p| p.x > c.x.lo && p.x < c.x.hi && p.y > c.y.lo && p.y < c.y.hi)
                    .min_by(|a, b| a.y.total_cmp(&b.y))
                {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("k={}", p.lobe),
                            (p.x, p.y),
                            ("sans-serif", 11).into_font().color(&color),
                        )))
                        .map_err(plot_err)?;
                }
            }
        }
        for (label, pts) in &pic.guides {
            let grey = RGBColor(110, 110, 110);
            chart
                .draw_series(DashedLineSeries::new(
                    pts.iter().copied(),
                    6,
                    4,
                    grey.stroke_width(1),
                ))
                .map_err(plot_err)?;
            if let Some(&(x, y)) = pts
                .iter()
                .rev()
                .find(|(x, y)| *x > xa.lo && *x < xa.hi && *y > ya.lo && *y < ya.hi)
            {
                chart
                    .draw_series(std::iter::once(Text::new(
                        label.clone(),
                        (x, y),
                        ("sans-serif", 11).into_font().color(&grey),
                    )))
                    .map_err(plot_err)?;
            }
        }
        for (label, color, pts) in &pic.lines {
            let color = *color;
            let mut first = true;
            for run in pts.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
                if run.is_empty() {
                    continue;
                }
                let series = chart
                    .draw_series(LineSeries::new(run.iter().copied(), color.stroke_width(3)))
                    .map_err(plot_err)?;
                if first {
                    first = false;
                    series.label(label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
                    });
                }
            }
        }
        for (label, (x, y)) in &pic.markers {
            chart
                .draw_series(std::iter::once(Circle::new((*x, *y), 6, BLACK.filled())))
                .map_err(plot_err)?
                .label(label.clone())
                .legend(|(x, y)| Circle::new((x + 9, y), 5, BLACK.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(plot_err)?;
        for (k, line) in pic.caption.iter().enumerate() {
            bottom
                .draw_text(
                    line,
                    &("sans-serif", 13).into_font().color(&BLACK),
                    (20, 8 + 18 * k as i32),
                )
                .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(())
}

fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
}

/// The stretches of a boundary curve where the Hopf bifurcation is subcritical, as polylines
/// (each includes the neighbouring points so that the stretches meet the rest of the curve).
fn subcritical_runs(points: &[drillstab::chart::CurvePoint]) -> Vec<Vec<(f64, f64)>> {
    use drillstab::criticality::Criticality;
    let sub = |i: usize| points[i].criticality == Some(Criticality::Subcritical);
    let mut runs = vec![];
    let mut i = 0;
    while i < points.len() {
        if !sub(i) {
            i += 1;
            continue;
        }
        let start = i.saturating_sub(1);
        while i < points.len() && sub(i) {
            i += 1;
        }
        let end = (i + 1).min(points.len());
        runs.push(points[start..end].iter().map(|p| (p.x, p.y)).collect());
    }
    runs
}
