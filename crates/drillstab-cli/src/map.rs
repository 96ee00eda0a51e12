//! `drillstab map`: the stability chart of a rig in drilling units (RPM × WOB).
//!
//! The map itself (rescaling, operating point, margins, iso-lines) is `drillstab::map`; this
//! file parses the ranges and writes the picture, the CSV and the JSON.

use crate::args::MapArgs;
use crate::config;
use crate::report::{self, CurveSet, Layer, Picture};
use anyhow::{Context, Result, bail};
use drillstab::chart::ChartConfig;
use drillstab::map::{MapSpec, Vertical, rig_map};
use std::process::ExitCode;

pub fn range(spec: &str, name: &str, units: &[(&str, f64)]) -> Result<(f64, f64)> {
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
    // the library checks the ranges (finite, LO < HI, against the rig)
    Ok((num(parts[0])? * factor, num(parts[1])? * factor))
}

/// The operating point as a labelled marker, in RPM and kN (or m/h on an ROP map).
pub fn operating_marker(
    op: Option<&drillstab::map::OperatingPoint>,
    rop_map: bool,
) -> Vec<(String, (f64, f64))> {
    op.map(|o| {
        let y = if rop_map {
            o.rate_of_penetration_m_per_h
        } else {
            o.weight_on_bit_kn
        };
        ("operating point".to_string(), (o.rpm, y))
    })
    .into_iter()
    .collect()
}

/// A labelled polyline drawn dashed.
type Guide = (String, Vec<(f64, f64)>);

/// The rig and the map's spec from the flags.
pub fn spec(a: &MapArgs) -> Result<(drillstab::params::rig::RigDescription, MapSpec)> {
    let Some(rig) = config::rig(&a.config)? else {
        bail!(
            "{}: map needs a rig description ([pipe], [collars], ...)",
            a.config.display()
        );
    };
    let rpm = range(
        &a.rpm,
        "rpm",
        &[("rad/s", 60.0 / (2.0 * std::f64::consts::PI)), ("rpm", 1.0)],
    )?;
    let wob = range(&a.wob, "wob", &[("kN", 1e3), ("MN", 1e6), ("N", 1.0)])?;
    let cells = a
        .cells
        .split_once('x')
        .and_then(|(x, y)| Some((x.parse::<usize>().ok()?, y.parse::<usize>().ok()?)))
        .with_context(|| format!("cells must be NXxNY, got {}", a.cells))?;
    let rop = match &a.rop {
        Some(spec) => Some(range(spec, "rop", &[("m/s", 3600.0), ("m/h", 1.0)])?),
        None => None,
    };
    let axial_boundary = match &a.axial_boundary {
        Some(name) => drillstab::AxialBoundary::from_name(name)?,
        None => rig
            .operating
            .and_then(|o| o.axial_boundary)
            .unwrap_or_default(),
    };
    let spec = MapSpec {
        rpm,
        wob_n: wob,
        rop_m_per_h: rop,
        cells,
        axial_boundary,
    };
    Ok((rig, spec))
}

pub fn run(a: &MapArgs) -> Result<ExitCode> {
    // a bad picture path is refused before the map is computed (a nonlinear map takes minutes)
    if let Some(path) = &a.out {
        crate::report::check_picture_path(path)?;
    }
    if let Some(rig) = crate::distributed::distributed_rig(&a.config, a.model.as_deref())? {
        return crate::distributed::map(a, &rig);
    }
    if a.damping.is_some() {
        anyhow::bail!(
            "--damping applies to the distributed model (model = \"distributed\" in the rig file, or --model distributed)"
        );
    }
    if a.nonlinear {
        return crate::envelope::run_map(a);
    }
    let (rig, spec) = spec(a)?;
    let cells = spec.cells;
    let m = rig_map(&rig, &spec, &ChartConfig::default())?;
    let (chart, display, op, w_f) = (&m.chart, &m.display, &m.operating, m.friction_weight_n);
    let (nx, ny) = cells;
    let base = chart.base;
    let rop_map = m.vertical == Vertical::RateOfPenetration;
    let guides: Vec<Guide> = m
        .iso_lines
        .iter()
        .map(|l| {
            let label = if rop_map {
                format!("{:.0} kN", l.value)
            } else {
                format!("{} m/h", l.value)
            };
            (label, l.points.clone())
        })
        .collect();
    let (y_label, guide_text) = if rop_map {
        ("rate of penetration (m/h)", "Dashed: weight on bit (kN).")
    } else {
        ("weight on bit (kN)", "Dashed: rate of penetration (m/h).")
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
        let towards = match &m.top_drive_onset {
            Some(l) => format!("with the {} top drive; stick-slip onset", l.controller),
            None => "nearest boundary".into(),
        };
        caption.push(format!(
            "Operating point {:.0} RPM, {:.1} kN, {:.1} m/h: {} {towards} +{} / −{} kN, +{} / −{} RPM.",
            o.rpm, o.weight_on_bit_kn, o.rate_of_penetration_m_per_h, o.verdict.as_str(),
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
    let (lines, controllers) =
        controller_lines(a, &rig, &spec, rop_map, m.top_drive_onset.as_ref())?;
    if !controllers.is_empty() {
        caption.push(
            "Shading and the mode boundaries: rigid top; coloured lines: the stick-slip onset with each top drive."
                .into(),
        );
    }
    for c in &controllers {
        caption.push(c.caption.clone());
    }
    let pic = Picture {
        title,
        caption,
        x_label: Some("rotary speed (RPM)".into()),
        y_label: Some(y_label.into()),
        shade: Some(display),
        guides,
        markers: operating_marker(op.as_ref(), rop_map),
        tiles: Vec::new(),
        lines,
        layers: vec![Layer {
            chart: display,
            curves: CurveSet::All,
            family: None,
        }],
    };
    if let Some(path) = &a.out {
        report::write_picture(&pic, path)?;
    }
    if let Some(path) = &a.csv {
        let header = if rop_map {
            "rpm,rop_m_per_h"
        } else {
            "rpm,wob_kn"
        };
        report::write_atomic(
            path,
            report::chart_csv(display)
                .replacen(&format!("omega,{}", chart.y.parameter.name()), header, 1)
                .as_bytes(),
        )?;
    }
    if let Some(path) = &a.json {
        let mut v = serde_json::json!({ "chart_dimensionless": chart, "operating_point": op, "friction_weight_kn": w_f / 1e3 });
        // the top drives' lines only when drawn (the map object is the Python `RigMap.to_dict`)
        if !controllers.is_empty() {
            v["controllers"] = serde_json::to_value(&controllers)?;
        }
        report::write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    if !a.quiet {
        println!("{}", pic.caption.join("\n"));
    }
    Ok(ExitCode::SUCCESS)
}

/// One controller's stick-slip onset across the map (the library's line) with its caption.
pub(crate) struct ControllerLine {
    pub(crate) line: drillstab::map::OnsetLine,
    caption: String,
}

impl serde::Serialize for ControllerLine {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.line.serialize(s)
    }
}

pub(crate) type Lines = Vec<report::Line>;

/// `--controllers`: the torsional onset of each top drive along the map's RPM axis (and at the
/// operating RPM), drawn as coloured lines over the map (WOB maps only).
pub(crate) fn controller_lines(
    a: &MapArgs,
    rig: &drillstab::params::rig::RigDescription,
    spec: &MapSpec,
    rop_map: bool,
    own: Option<&drillstab::map::OnsetLine>,
) -> Result<(Lines, Vec<ControllerLine>)> {
    use drillstab::map::onset_line;
    use drillstab::top_drive::{TopDriveSpec, Tuning};
    // without --controllers, the rig file's own top drive (if it is not rigid)
    let names: Vec<String> = if a.controllers.is_empty() {
        match rig.top_drive {
            Some(f) if f.controller != Tuning::Rigid && !rop_map => {
                vec![f.controller.name().to_string()]
            }
            _ => return Ok((Vec::new(), Vec::new())),
        }
    } else {
        a.controllers.clone()
    };
    if rop_map {
        bail!("--controllers draws on a weight-on-bit map, not with --rop");
    }
    let op_rpm = rig.operating.map(|o| o.rpm);
    let mut lines = Vec::new();
    let mut out = Vec::new();
    // the rig file's own line as `rig_map` computed it (`RigMap::top_drive_onset`), unless a
    // flag changes that top drive
    let own = own.filter(|_| a.controllers.is_empty() && a.td_inertia.is_none());
    for name in &names {
        let t = Tuning::from_name(name.trim())?;
        let file = rig.top_drive.filter(|f| f.controller == t);
        let inertia = a.td_inertia.or(rig.top_drive.and_then(|f| f.inertia_kg_m2));
        let s = match file {
            Some(f) => TopDriveSpec {
                inertia_kg_m2: inertia,
                ..f
            },
            None => TopDriveSpec::of(t, inertia),
        };
        let line = match own {
            Some(l) => l.clone(),
            None => {
                let td = rig
                    .top_drive(Some(&s))
                    .with_context(|| format!("{}: controller {name}", a.config.display()))?;
                onset_line(rig, &td, t.name(), spec.rpm, spec.axial_boundary)?
            }
        };
        // one colour per tuning on every picture (rigid: the torsional boundary's blue)
        let color = report::PALETTE[match t {
            Tuning::Rigid => 0,
            Tuning::Stiff => 1,
            Tuning::SoftTorque => 2,
            Tuning::ZTorque => 3,
            Tuning::SoftSpeed => 5,
        }];
        let pts: Vec<(f64, f64)> = line
            .rpm
            .iter()
            .zip(&line.wob_kn)
            .map(|(&r, w)| (r, w.unwrap_or(f64::NAN)))
            .collect();
        lines.push((format!("stick-slip onset, {}", t.name()), color, pts));
        let caption = match (op_rpm, line.operating_wob_kn) {
            (Some(r), Some(w)) => {
                format!("{}: stick-slip onset at {r:.0} RPM: {w:.2} kN.", t.name())
            }
            (Some(r), None) => format!("{}: no torsional onset at {r:.0} RPM.", t.name()),
            _ => format!("{}: drawn.", t.name()),
        };
        out.push(ControllerLine { line, caption });
    }
    Ok((lines, out))
}
