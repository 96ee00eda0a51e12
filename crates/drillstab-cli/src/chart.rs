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
            lines: Vec::new(),
            layers: vec![report::Layer {
                chart: c,
                curves,
                family: None,
            }],
        };
        report::write_picture(&pic, path)?;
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
    if let Some(path) = &a.quasi_polynomial {
        if a.top_drive.any() {
            bail!("the --td-* groups apply to the drill string, not to --quasi-polynomial");
        }
        if a.nonlinear {
            bail!("--nonlinear simulates the drill string; it does not take --quasi-polynomial");
        }
        return run_quasi(a, path);
    }
    let top = top_boundary(&a.top_drive)?;
    if a.nonlinear {
        if top.is_some() {
            bail!(
                "--nonlinear takes no --td-* groups (the envelope is checked against the rigid chart)"
            );
        }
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
        match &top {
            None => compute_chart(&base, x, y, &config)?,
            Some(t) => {
                if a.abscissa {
                    bail!("--abscissa is not available with a top drive (--td-*)");
                }
                drillstab::top_drive::chart::top_drive_chart(&base, t, &x, &y, &budget)?
            }
        }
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
    let mut caption = vec![
        format!(
            "Shading: verdict of every cell (argument-principle count); {} of {} cells disagree with the curves.",
            chart.disagreements,
            x.cells * y.cells
        ),
        "Curves: D-subdivision boundaries (a root pair on the imaginary axis); k = lobe, U = ωΔτ/2π in [k−1, k).".into(),
    ];
    if let Some(drillstab::top_drive::linear::TopBoundary::Controlled(g)) = &top {
        caption[1] = "Curves: count changes bisected along y, each checked as a root on the imaginary axis; k = lobe.".into();
        caption.push(match g.z_torque {
            None => format!(
                "Top drive: PI, j = {}, g_p = {}, g_i = {}.",
                g.inertia_ratio, g.kp, g.ki
            ),
            Some(z) => format!(
                "Top drive: Z-torque, j = {}, g_p = {}, g_i = {}, γ = {}, z = {}, θ = {}.",
                g.inertia_ratio, g.kp, g.ki, z.gain, z.impedance, z.highpass
            ),
        });
    }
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

/// The `--td-*` groups as a controlled top (`None`: none given, the rigid top). Each flag is
/// checked against its documented range by name.
fn top_boundary(
    t: &crate::args::ChartTopDriveArgs,
) -> Result<Option<drillstab::top_drive::linear::TopBoundary>> {
    use drillstab::top_drive::linear::{ControllerGroups, TopBoundary, ZTorqueGroups};
    if !t.any() {
        return Ok(None);
    }
    let check = |name: &str, v: Option<f64>, lo: f64, open: bool, hi: f64| -> Result<f64> {
        let hi_text = if hi >= 1e3 {
            format!("{hi:e}")
        } else {
            format!("{hi}")
        };
        let Some(v) = v else {
            bail!(
                "--{name} is needed with a top drive: give --td-j, --td-gp and --td-gi (and --td-gamma, --td-z, --td-theta for Z-torque)"
            );
        };
        let ok = v.is_finite() && (if open { v > lo } else { v >= lo }) && v <= hi;
        if !ok {
            let l = if open { "(" } else { "[" };
            bail!("--{name} must be in {l}{lo}, {hi_text}], got {v}");
        }
        Ok(v)
    };
    let j = check("td-j", t.td_j, 0.0, true, 1e12)?;
    let gp = check("td-gp", t.td_gp, 0.0, false, 1e12)?;
    let gi = check("td-gi", t.td_gi, 0.0, false, 1e12)?;
    let z_torque = if t.td_gamma.is_some() || t.td_z.is_some() || t.td_theta.is_some() {
        Some(ZTorqueGroups {
            gain: check("td-gamma", t.td_gamma, 0.0, false, 10.0)?,
            impedance: check("td-z", t.td_z, 0.0, true, 1e6)?,
            highpass: check("td-theta", t.td_theta, 0.0, true, 1e6)?,
        })
    } else {
        None
    };
    Ok(Some(TopBoundary::Controlled(ControllerGroups {
        inertia_ratio: j,
        kp: gp,
        ki: gi,
        z_torque,
        torque_limit: None,
    })))
}

/// Parse NAME:LO:HI[:CELLS] for a quasi-polynomial's named parameter.
fn parse_quasi_axis(
    spec: &str,
    default_cells: usize,
) -> Result<drillstab::quasi::chart::QuasiAxis> {
    let parts: Vec<&str> = spec.split(':').collect();
    if !(3..=4).contains(&parts.len()) {
        bail!("axis must be NAME:LO:HI[:CELLS], got {spec}");
    }
    let name = parts[0];
    let num = |s: &str, what: &str| -> Result<f64> {
        s.parse::<f64>()
            .with_context(|| format!("{name} {what} must be a number, got {s}"))
    };
    let cells = match parts.get(3) {
        Some(c) => c
            .parse::<usize>()
            .with_context(|| format!("cells must be a whole number, got {c}"))?,
        None => default_cells,
    };
    Ok(drillstab::quasi::chart::QuasiAxis {
        name: name.to_string(),
        lo: num(parts[1], "lower end")?,
        hi: num(parts[2], "upper end")?,
        cells,
    })
}

/// The chart as SVG: one rectangle per run of equal cells in a row (stable light green,
/// unstable light red, marginal grey), axes with ticks.
fn quasi_chart_svg(
    c: &drillstab::quasi::chart::QuasiChart,
    title: &str,
    caption: &[String],
) -> String {
    use drillstab::spectrum::Verdict;
    use std::fmt::Write as _;
    let (w, h, l, t) = (640.0, 480.0, 70.0, 40.0);
    let (nx, ny) = (c.x.cells, c.y.cells);
    let (cw, ch) = (w / nx as f64, h / ny as f64);
    let mut s = String::new();
    let height = t + h + 60.0 + 16.0 * caption.len() as f64;
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{height}" font-family="sans-serif" font-size="12">"#,
        l + w + 30.0
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{l}" y="24" font-size="14">{}</text>"#,
        escape(title)
    );
    let colour = |v: Verdict| match v {
        Verdict::Stable => "#cfe8cf",
        Verdict::Unstable => "#f4c7c3",
        Verdict::Marginal => "#bbbbbb",
    };
    for j in 0..ny {
        let y = t + h - (j + 1) as f64 * ch;
        let mut i = 0;
        while i < nx {
            let v = c.states[j * nx + i];
            let start = i;
            while i < nx && c.states[j * nx + i] == v {
                i += 1;
            }
            let _ = writeln!(
                s,
                r#"<rect x="{:.3}" y="{y:.3}" width="{:.3}" height="{:.3}" fill="{}"/>"#,
                l + start as f64 * cw,
                (i - start) as f64 * cw + 0.05,
                ch + 0.05,
                colour(v)
            );
        }
    }
    let _ = writeln!(
        s,
        r#"<rect x="{l}" y="{t}" width="{w}" height="{h}" fill="none" stroke="black"/>"#
    );
    for k in 0..=5 {
        let f = k as f64 / 5.0;
        let xv = c.x.lo + f * (c.x.hi - c.x.lo);
        let yv = c.y.lo + f * (c.y.hi - c.y.lo);
        let (px, py) = (l + f * w, t + h - f * h);
        let _ = writeln!(
            s,
            r#"<line x1="{px}" y1="{}" x2="{px}" y2="{}" stroke="black"/><text x="{px}" y="{}" text-anchor="middle">{}</text>"#,
            t + h,
            t + h + 5.0,
            t + h + 18.0,
            tick(xv)
        );
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{py}" x2="{l}" y2="{py}" stroke="black"/><text x="{}" y="{}" text-anchor="end">{}</text>"#,
            l - 5.0,
            l - 8.0,
            py + 4.0,
            tick(yv)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        l + 0.5 * w,
        t + h + 36.0,
        escape(&c.x.name)
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">{}</text>"#,
        t + 0.5 * h,
        t + 0.5 * h,
        escape(&c.y.name)
    );
    for (k, line) in caption.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<text x="{l}" y="{}">{}</text>"#,
            t + h + 56.0 + 16.0 * k as f64,
            escape(line)
        );
    }
    s.push_str("</svg>\n");
    s
}

fn tick(v: f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t.is_empty() || t == "-" {
        "0".into()
    } else {
        t.to_string()
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `chart --quasi-polynomial FILE --x NAME:LO:HI[:CELLS] --y NAME:LO:HI[:CELLS]`.
fn run_quasi(a: &ChartArgs, path: &Path) -> Result<ExitCode> {
    use drillstab::quasi::chart::quasi_chart;
    use drillstab::spectrum::Verdict;
    let template = crate::config::set_parameters(crate::config::quasi_template(path)?, &a.set)?;
    let x = parse_quasi_axis(&a.x, 200)?;
    let y = parse_quasi_axis(&a.y, 200)?;
    if a.torsional_only || a.abscissa {
        bail!(
            "--torsional-only and --abscissa apply to the drill string, not to --quasi-polynomial"
        );
    }
    let budget = crate::interrupt::cooperative();
    let chart = {
        let label = format!("chart {} x {} cells", x.cells, y.cells);
        let _progress = crate::progress::Progress::start(&label, &budget, !a.quiet);
        quasi_chart(&template, &x, &y, 1e-9, &budget)
            .with_context(|| format!("{}", path.display()))?
    };
    let fixed: Vec<String> = template
        .parameters
        .iter()
        .filter(|(n, _)| *n != x.name && *n != y.name)
        .map(|(n, v)| format!("{n} = {v}"))
        .collect();
    let title = format!(
        "stability of {} in the {}–{} plane{}",
        path.file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
        x.name,
        y.name,
        if fixed.is_empty() {
            String::new()
        } else {
            format!(" ({})", fixed.join(", "))
        }
    );
    let count = |v: Verdict| chart.states.iter().filter(|s| **s == v).count();
    let caption = vec![
        "Green stable, red unstable (argument-principle count right of 0, essential spectrum c_D), grey marginal.".to_string(),
        format!(
            "{} stable, {} unstable, {} marginal of {} cells.",
            count(Verdict::Stable),
            count(Verdict::Unstable),
            count(Verdict::Marginal),
            chart.states.len()
        ),
    ];
    if let Some(out) = &a.out {
        match out.extension().and_then(|e| e.to_str()) {
            Some("svg") => {
                report::write_atomic(out, quasi_chart_svg(&chart, &title, &caption).as_bytes())?
            }
            _ => bail!(
                "out must end in .svg for --quasi-polynomial, got {}",
                out.display()
            ),
        }
    }
    if let Some(csv) = &a.csv {
        let mut text = format!("{},{},verdict,unstable_count\n", x.name, y.name);
        for j in 0..y.cells {
            for i in 0..x.cells {
                let k = j * x.cells + i;
                let n = chart.counts[k].map_or(String::new(), |n| n.to_string());
                text.push_str(&format!(
                    "{},{},{},{n}\n",
                    x.value(i),
                    y.value(j),
                    chart.states[k].as_str()
                ));
            }
        }
        report::write_atomic(csv, text.as_bytes())?;
    }
    if let Some(json) = &a.json {
        let v = serde_json::json!({
            "title": title,
            "caption": caption,
            "parameters": template.parameters.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
            "chart": chart,
        });
        report::write_atomic(json, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    if !a.quiet {
        println!("{title}\n{}", caption[1]);
    }
    Ok(ExitCode::SUCCESS)
}
