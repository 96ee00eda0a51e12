//! `drillstab simulate`: a nonlinear run, its measures, time series and pictures.

use crate::args::SimulateArgs;
use crate::{config, report, roots};
use anyhow::{Result, bail};
use drillstab::AxialBoundary;
use drillstab::simulate::measures::{Measures, measures};
use drillstab::simulate::{Regime, SimulationConfig, StopReason, Trajectory, simulate};
use plotters::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

#[derive(Serialize)]
struct Summary<'a> {
    #[serde(flatten)]
    measures: &'a Measures,
    stop: &'a StopReason,
    axial_boundary: &'static str,
    settled_on: Option<drillstab::simulate::Settled>,
    energy_residual: f64,
    /// The residual beyond the balance's rounding (0 where the relative figure is rounding).
    energy_integration_residual: f64,
    energy_target: Option<f64>,
    /// The tolerance of the run reported, and how often it was run again to meet the target.
    rtol: f64,
    reruns: usize,
    events: usize,
    steps: usize,
    rejected_steps: usize,
    duration: f64,
    parameters: drillstab::DimensionlessParams,
    top_drive: drillstab::top_drive::linear::TopBoundary,
}

pub fn run(a: &SimulateArgs) -> Result<ExitCode> {
    if let Some(path) = &a.config
        && let Some(rig) = crate::distributed::distributed_rig(path, a.model.as_deref())?
    {
        return crate::distributed::simulate(a, path, &rig);
    }
    if a.seconds.is_some() || a.time_step.is_some() {
        bail!(
            "--seconds and --time-step apply to the distributed model only (a rig file with model = \"distributed\" or --model distributed); the lumped run's length is --duration in tau = omega_T t"
        );
    }
    // the wear-flat shares: from the rig's steady state, or as given
    let (p, wf, tf, rig_boundary) = match &a.config {
        Some(path) => {
            let rig = config::physical(path)?;
            let ss = rig.steady_state()?;
            let boundary = config::rig(path)?
                .and_then(|r| r.operating)
                .and_then(|o| o.axial_boundary);
            (
                rig.to_dimensionless()?,
                ss.friction_weight_n / ss.cutting_weight_n,
                ss.friction_torque_n_m / ss.cutting_torque_n_m,
                boundary,
            )
        }
        None => (roots::point(&a.point)?, a.wf, a.tf, None),
    };
    let axial_boundary = match &a.axial_boundary {
        Some(name) => AxialBoundary::from_name(name)?,
        None => rig_boundary.unwrap_or_default(),
    };
    // the top drive of the rig file's [top_drive] or the flags (rigid without either)
    let top_drive = match crate::top_drive::resolve(&a.top_drive, a.config.as_deref())? {
        Some((rig, td)) => rig.top_boundary_at_operating(&td)?,
        None => drillstab::top_drive::linear::TopBoundary::Rigid,
    };
    // --rtol replaces the library's tolerances (atol 1e-3 of it); without it the defaults
    // stand exactly (the Python package's runs are the same numbers)
    let defaults = SimulationConfig::default();
    let (rtol, atol) = match a.rtol {
        None => (defaults.rtol, defaults.atol),
        Some(r) if (1e-12..=1e-3).contains(&r) => (r, r * 1e-3),
        Some(r) => anyhow::bail!("rtol must be in [1e-12, 1e-3], got {r}"),
    };
    // the energy target applies to the default tolerance: a run at a given --rtol is run at
    // exactly that tolerance unless --energy-target is given too
    let energy_target = match a.energy_target.as_deref().map(str::trim) {
        None if a.rtol.is_some() => None,
        None => defaults.energy_target,
        Some("none") => None,
        Some(text) => match text.parse::<f64>() {
            Ok(e) if e > 0.0 && e <= drillstab::simulate::MAX_ENERGY_TARGET => Some(e),
            _ => anyhow::bail!("energy-target must be a number in (0, 1e-2] or none, got {text}"),
        },
    };
    let cfg = SimulationConfig {
        top_drive,
        rtol,
        atol,
        duration: a.duration,
        perturbation: a.perturb,
        friction_weight_ratio: wf,
        friction_torque_ratio: tf,
        axial_boundary,
        until_settled: a.until_settled,
        energy_target,
        budget: crate::interrupt::cooperative(),
        ..SimulationConfig::default()
    };
    let run = simulate(&p, &cfg)?;
    let advance = f64::from(p.n_blades) * p.omega / (2.0 * std::f64::consts::PI);
    let m = measures(&run, p.psi, advance);
    if let Some(path) = &a.out {
        report::write_atomic(path, csv(&run).as_bytes())?;
    }
    if let Some(path) = &a.plot {
        plot(&run, &p, path)?;
    }
    let mut out = std::io::stdout().lock();
    let summary = Summary {
        measures: &m,
        stop: &run.stop,
        axial_boundary: axial_boundary.name(),
        settled_on: run.settled,
        energy_residual: run.energy.relative_residual(),
        energy_integration_residual: run.energy.integration_residual(),
        energy_target,
        rtol: run.rtol,
        reruns: run.reruns,
        events: run.events.len(),
        steps: run.steps,
        rejected_steps: run.rejected,
        duration: run.samples.last().map_or(0.0, |s| s.t),
        parameters: p,
        top_drive,
    };
    if a.json {
        serde_json::to_writer_pretty(&mut out, &summary)?;
        writeln!(out)?;
    } else {
        let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.6}"));
        writeln!(
            out,
            "run to τ = {:.3} ({:?}), {} steps, {} events",
            summary.duration,
            run.stop,
            run.steps,
            run.events.len()
        )?;
        writeln!(
            out,
            "growth rate {}  dominant frequency {}",
            f(m.growth_rate),
            f(m.dominant_frequency)
        )?;
        writeln!(
            out,
            "SSI {}  stick fraction {:.4}  off-bottom fraction {:.4}  stick events {}  lift-offs {}  stick-slip period {}",
            f(m.ssi),
            m.stick_fraction,
            m.off_bottom_fraction,
            m.stick_events,
            m.lift_off_events,
            f(m.stick_slip_period)
        )?;
        // a window with samples but no SSI: the bit's mean speed over it was not positive
        if m.ssi.is_none() && m.min_bit_speed.is_some() {
            writeln!(
                out,
                "no SSI: {}",
                if m.stick_fraction >= 1.0 {
                    "the bit was at rest throughout the window (its mean speed is 0)"
                } else {
                    "the bit turned backwards on average over the window (off bottom)"
                }
            )?;
        }
        match run.settled {
            Some(s) if s.steady => {
                writeln!(out, "settled to the steady state at τ = {:.3}", s.time)?
            }
            Some(s) => writeln!(
                out,
                "settled on a cycle of period {} (multiplicity {}) at τ = {:.3}; measures over τ ≥ {:.3}",
                f(s.period),
                s.multiplicity,
                s.time,
                s.window_start
            )?,
            None => writeln!(
                out,
                "not settled within the run; measures over its second half"
            )?,
        }
        let residual = run.energy.relative_residual();
        writeln!(
            out,
            "energy residual {residual:.2e} at rtol {:.2e}{}",
            run.rtol,
            match run.reruns {
                0 => String::new(),
                n => format!(
                    " (run {} times: the energy target {:.0e})",
                    n + 1,
                    energy_target.unwrap_or(f64::NAN)
                ),
            }
        )?;
        // without a target, the library's default one is what the warning measures against
        let target = energy_target
            .or(defaults.energy_target)
            .unwrap_or(drillstab::simulate::DEFAULT_ENERGY_TARGET);
        if residual.is_nan() || residual > target {
            if run.energy.integration_residual() == 0.0 {
                writeln!(
                    out,
                    "note: the energy residual is the rounding of the stored energies (a near-linear run: O(1) energies against O(u^2) changes), not an integration error"
                )?;
            } else {
                writeln!(
                    out,
                    "warning: the energy balance misses {target:.0e} at rtol {:.2e}: the run is not converged to it (--energy-target runs it again at a tighter tolerance)",
                    run.rtol
                )?;
            }
        }
        if let Some(note) = &m.stick_slip_note {
            writeln!(out, "note: {note}")?;
        }
        if let StopReason::Stalled {
            onset,
            decided,
            depth,
        } = run.stop
        {
            writeln!(
                out,
                "note: the bit stalled: stuck at τ = {onset:.4} for good (certain at τ = {decided:.4}, depth of cut {depth:.2} d₀): with the feed imposed and Ψκ ≥ 1 the rig pushes the stuck bit into the rock faster than the string winds up"
            )?;
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn csv(run: &Trajectory) -> String {
    let mut s = String::from(
        "t,u,du,phi,dphi,depth,weight,torque,bit_speed,top_speed,motor_torque,regime,delay\n",
    );
    for x in &run.samples {
        let regime = match x.regime {
            Regime::Cutting => "cutting",
            Regime::OffBottom => "off_bottom",
            Regime::Stuck => "stuck",
        };
        let num = |v: f64| {
            if v.is_finite() {
                v.to_string()
            } else {
                String::new()
            }
        };
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{regime},{}\n",
            x.t,
            x.u,
            x.du,
            x.phi,
            x.dphi,
            num(x.depth),
            x.weight,
            x.torque,
            x.bit_speed,
            x.top_speed,
            x.motor_torque,
            x.delay.map_or(String::new(), num)
        ));
    }
    s
}

fn plot(run: &Trajectory, p: &drillstab::DimensionlessParams, path: &Path) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext != "svg" && ext != "png" {
        bail!("plot must end in .svg or .png, got {}", path.display());
    }
    report::register_font()?;
    let size = (960, 900);
    let title = format!(
        "N = {}, ν = {}, κ = {}, c_A = {}, c_T = {}, Ψ = {}, Ω = {}",
        p.n_blades, p.nu, p.kappa, p.c_axial, p.c_torsional, p.psi, p.omega
    );
    let draw = |root: DrawingArea<_, plotters::coord::Shift>| -> Result<()> {
        draw_run(root, run, &title)
    };
    if ext == "svg" {
        let mut buf = String::new();
        draw(SVGBackend::with_string(&mut buf, size).into_drawing_area())?;
        report::write_atomic(path, buf.as_bytes())
    } else {
        report::with_temp(path, |tmp| draw_png(tmp, size, run, &title))
    }
}

fn draw_png(tmp: &Path, size: (u32, u32), run: &Trajectory, title: &str) -> Result<()> {
    draw_run(
        BitMapBackend::new(tmp, size).into_drawing_area(),
        run,
        title,
    )
}

/// A quantity read off a sample.
type Field = dyn Fn(&drillstab::simulate::Sample) -> f64;

fn draw_run<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    run: &Trajectory,
    title: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |x| anyhow::anyhow!("drawing failed: {x:?}");
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, ("sans-serif", 16)).map_err(e)?;
    let panels = root.split_evenly((3, 1));
    let s = &run.samples;
    if s.is_empty() {
        return Ok(());
    }
    let (t0, t1) = (s[0].t, s.last().unwrap().t.max(s[0].t + 1e-9));
    let range = |f: &dyn Fn(&drillstab::simulate::Sample) -> f64| {
        let (lo, hi) = s
            .iter()
            .map(f)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let pad = 0.05 * (hi - lo).max(1e-9);
        (lo - pad, hi + pad)
    };
    let series: [(&str, &Field); 2] = [
        ("bit speed Θ′/Ω", &|x| x.bit_speed),
        ("depth of cut δ = d/d₀", &|x| x.depth),
    ];
    for (k, (label, f)) in series.iter().enumerate() {
        let (lo, hi) = range(*f);
        let mut chart = ChartBuilder::on(&panels[k])
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("τ = ω_T t")
            .y_desc(*label)
            .draw()
            .map_err(e)?;
        // off-bottom intervals shaded
        chart
            .draw_series(
                s.windows(2)
                    .filter(|w| w[0].regime != Regime::Cutting)
                    .map(|w| {
                        let color = if w[0].regime == Regime::Stuck {
                            RGBColor(200, 215, 250)
                        } else {
                            RGBColor(250, 225, 200)
                        };
                        Rectangle::new([(w[0].t, lo), (w[1].t, hi)], color.filled())
                    }),
            )
            .map_err(e)?;
        chart
            .draw_series(LineSeries::new(
                s.iter().filter(|x| f(x).is_finite()).map(|x| (x.t, f(x))),
                BLUE.stroke_width(1),
            ))
            .map_err(e)?;
    }
    // phase portrait: φ′ against φ
    let (plo, phi_hi) = range(&|x| x.phi);
    let (dlo, dhi) = range(&|x| x.dphi);
    let mut chart = ChartBuilder::on(&panels[2])
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(plo..phi_hi, dlo..dhi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("φ")
        .y_desc("φ′ (phase portrait)")
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            s.iter().map(|x| (x.phi, x.dphi)),
            RED.stroke_width(1),
        ))
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}
