//! `roots --config` and `critical --config` for a rig file with `model = "distributed"` (or
//! `--model distributed`): pipe and collars as wave sections (`drillstab::distributed`), the
//! closed loop's quasi-polynomial through the quasi-polynomial root finder.

use crate::args::{CriticalArgs, RootsArgs, TopDriveArgs};
use crate::config;
use crate::roots::{ModelJson, write_quasi};
use anyhow::{Context, Result, bail};
use drillstab::distributed::DampingForm;
use drillstab::distributed::exact::ExactLoop;
use drillstab::distributed::linear::DistributedModel;
use drillstab::params::AxialBoundary;
use drillstab::params::rig::{Operating, RigDescription, StringModel};
use drillstab::quasi::QuasiPolynomial;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// The rig with the top-drive flags (`--controller`, `--td-inertia`, `--kp`, `--ki`,
/// `--kp-factor`, `--fc-hz`) applied over its `[top_drive]` table, exactly as for the lumped
/// model ([`crate::top_drive::spec`]); the distributed model then takes the top drive from the
/// table (`DistributedModel::from_rig`: its impedance Z_td(s) as the torsional top, the soft
/// tunings at the wave string's first torsional mode).
pub fn with_top_drive(rig: &RigDescription, a: &TopDriveArgs) -> Result<RigDescription> {
    let mut r = *rig;
    r.top_drive = crate::top_drive::spec(a, rig)?;
    r.validate()?;
    Ok(r)
}

/// The rig of `path` when the distributed model is to be used: the file's `model`, unless
/// `--model` says otherwise (`lumped` or `distributed`).
pub fn distributed_rig(path: &Path, flag: Option<&str>) -> Result<Option<RigDescription>> {
    let forced = match flag {
        None => None,
        Some("lumped") => Some(StringModel::Lumped),
        Some("distributed") => Some(StringModel::Distributed),
        Some(other) => bail!("model must be lumped or distributed, got {other}"),
    };
    let rig = config::rig(path)?;
    match (rig, forced) {
        (Some(r), f) if f.unwrap_or(r.model) == StringModel::Distributed => Ok(Some(r)),
        (None, Some(StringModel::Distributed)) => bail!(
            "{}: --model distributed needs a rig description (tables [pipe], [collars], ...), not lumped parameters",
            path.display()
        ),
        _ => Ok(None),
    }
}

/// The operating point with the `--axial-boundary` flag's choice, if given.
fn operating(rig: &RigDescription, axial: Option<&str>) -> Result<Option<Operating>> {
    let Some(mut op) = rig.operating else {
        return Ok(None);
    };
    if let Some(name) = axial {
        op.axial_boundary = Some(AxialBoundary::from_name(name)?);
    }
    Ok(Some(op))
}

/// 1/ω_T of the rig's lumped model (s): the time unit of λ, so that the two models' roots
/// compare directly.
fn time_unit(rig: &RigDescription) -> Result<f64> {
    Ok(1.0 / rig.torsional_frequency()?)
}

/// The damping form of `--damping` (default exact) and `--exact-damping` (the same as
/// `--damping exact`).
pub fn damping_form(flag: Option<&str>, exact_flag: bool) -> Result<DampingForm> {
    let form = match flag {
        None | Some("exact") => DampingForm::Exact,
        Some("high-frequency" | "high_frequency") => DampingForm::HighFrequency,
        Some(other) => bail!("damping must be exact or high-frequency, got {other}"),
    };
    if exact_flag && form != DampingForm::Exact {
        bail!("--exact-damping and --damping high-frequency contradict each other: keep one");
    }
    Ok(form)
}

/// The header line naming the damping form.
fn damping_line(form: DampingForm) -> String {
    match form {
        DampingForm::Exact => "damping: exact sqrt(s(s+k)) form (the model as written): roots continued from the high-frequency quasi-polynomial's, counted by the argument principle on the exact closed loop (--damping high-frequency for the quasi-polynomial alone)".into(),
        DampingForm::HighFrequency => "damping: high-frequency form gamma = T(s + k/2) (the quasi-polynomial alone; it overstates the onset near low speed, --damping exact for the model as written)".into(),
    }
}

fn describe(path: &Path, rig: &RigDescription, m: &DistributedModel, t_u: f64) -> Vec<String> {
    let d = rig.distributed.unwrap_or_default();
    let axial = match &m.axial_top {
        None => "bit axially rigid (torsion only)".to_string(),
        Some(z) if z.den == [0.0] => "axial top rigid (feed imposed)".to_string(),
        Some(_) => "axial top free (hook load)".to_string(),
    };
    let top = match drillstab::distributed::top_drive::rig_top_drive(rig, None) {
        Ok(Some(td)) => format!(
            "torsional top: top drive ({}; |r(i 2 pi f)| = (Z_td - zeta_p)/(Z_td + zeta_p), zeta_p = {:.4} N m s)",
            crate::top_drive::describe(&td),
            m.sections[0].impedance(drillstab::distributed::Wave::Torsional)
        ),
        _ => format!("torsional top reflection eta = {}", d.top_reflection),
    };
    vec![
        format!(
            "model: distributed ({}): pipe {} m + collars {} m as wave sections; {top}, {axial}; damping k_t = {} 1/s, k_a = {} 1/s; bit lumps I_b = {} kg m^2, m_b = {} kg",
            path.display(),
            rig.pipe.length_m,
            rig.collars.length_m,
            m.torsional_damping_per_s,
            m.axial_damping_per_s,
            m.bit.inertia_kg_m2,
            m.bit.mass_kg
        ),
        format!(
            "lambda in units of omega_T = {:.6} rad/s (the lumped model's, time unit {:.6e} s): f = Im(lambda)*omega_T/(2 pi) Hz; blade delay t_N = {:.6} s",
            1.0 / t_u,
            t_u,
            m.bit_rock.delay_s
        ),
    ]
}

/// `roots --config rig.toml` with the distributed model: the exact damping form by default
/// (`drillstab::distributed::exact`), or the quasi-polynomial alone with
/// `--damping high-frequency`.
pub fn roots(a: &RootsArgs, path: &Path, rig: &RigDescription) -> Result<ExitCode> {
    use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
    let form = damping_form(a.damping.as_deref(), a.exact_damping)?;
    let op = operating(rig, a.axial_boundary_flag())?;
    let model = DistributedModel::from_rig(rig, op)
        .with_context(|| format!("{}: the distributed model", path.display()))?;
    let t_u = time_unit(rig)?;
    let exact = ExactLoop::new(&model, t_u, None)
        .with_context(|| format!("{}: the distributed model", path.display()))?;
    let qp = exact.quasi_polynomial();
    let cfg = QuasiConfig {
        floor: a.floor,
        budget: crate::interrupt::cooperative(),
        ..QuasiConfig::default()
    };
    let mut header = describe(path, rig, &model, t_u);
    header.push(format!(
        "quasi-polynomial: degree {}, {} ({} terms)",
        qp.degree(),
        if qp.is_neutral() {
            "neutral"
        } else {
            "retarded"
        },
        qp.terms().len()
    ));
    header.push(damping_line(form));
    let top_drive = drillstab::distributed::top_drive::rig_top_drive(rig, None)?;
    match form {
        DampingForm::HighFrequency => {
            let s = quasi_spectrum(qp, &cfg)?;
            write_quasi(
                a,
                &header,
                qp,
                &s,
                Default::default(),
                Some(ModelJson {
                    model: "distributed",
                    time_unit_s: t_u,
                    damping: form.as_str(),
                    high_frequency: None,
                    exact_damping_roots: None,
                    top_drive,
                }),
            )
        }
        DampingForm::Exact => {
            let s = exact.spectrum(&cfg)?;
            let hf = &s.high_frequency;
            write_quasi(
                a,
                &header,
                qp,
                &s.exact,
                Default::default(),
                Some(ModelJson {
                    model: "distributed",
                    time_unit_s: t_u,
                    damping: form.as_str(),
                    high_frequency: Some(crate::roots::HighFrequencyJson {
                        verdict: hf.verdict.as_str(),
                        unstable_count: hf.unstable_count,
                        spectral_abscissa: hf
                            .spectral_abscissa
                            .is_finite()
                            .then_some(hf.spectral_abscissa),
                        complete: hf.complete,
                        roots: hf.roots.clone(),
                    }),
                    exact_damping_roots: a.exact_damping.then(|| {
                        s.continued
                            .iter()
                            .map(|z| z.map(|z| crate::roots::ExactRoot { re: z.re, im: z.im }))
                            .collect()
                    }),
                    top_drive,
                }),
            )
        }
    }
}

/// `critical --config rig.toml --vary NAME` with the distributed model: every change of the
/// count right of 0 along one physical parameter.
pub fn critical(a: &CriticalArgs, path: &Path, rig: &RigDescription) -> Result<ExitCode> {
    use drillstab::quasi::chart::{CriticalConfig, critical_values_by, critical_values_of};
    if !drillstab::distributed::VARY.contains(&a.vary.as_str()) {
        bail!(
            "vary must be one of {} for the distributed model, got {}",
            drillstab::distributed::VARY.join(", "),
            a.vary
        );
    }
    if a.mode != crate::args::ModeArg::All {
        bail!("--mode applies to the lumped model, not to the distributed one");
    }
    let form = damping_form(a.damping.as_deref(), false)?;
    let t_u = time_unit(rig)?;
    let name = a.vary.clone();
    let family = |v: f64| -> drillstab::Result<QuasiPolynomial> {
        let r = drillstab::distributed::varied(rig, &name, v)?;
        DistributedModel::from_rig(&r, None)?.quasi_polynomial(t_u)
    };
    family(a.from).with_context(|| format!("{}: {} = {}", path.display(), a.vary, a.from))?;
    let config = CriticalConfig {
        scan: a.scan,
        budget: crate::interrupt::cooperative(),
        ..CriticalConfig::default()
    };
    let found = match form {
        DampingForm::HighFrequency => critical_values_of(&family, &a.vary, a.from, a.to, &config),
        DampingForm::Exact => {
            let state = |v: f64| {
                let r = drillstab::distributed::varied(rig, &name, v)?;
                let m = DistributedModel::from_rig(&r, None)?;
                ExactLoop::new(&m, t_u, None)?
                    .stability(config.marginal_tolerance, &config.budget.silent())
            };
            critical_values_by(&state, &a.vary, a.from, a.to, &config)
        }
    }
    .with_context(|| format!("{}", path.display()))?;
    let model = DistributedModel::from_rig(rig, None)?;
    let mut out = std::io::stdout().lock();
    if a.json {
        let j = serde_json::json!({
            "model": "distributed",
            "time_unit_s": t_u,
            "damping": form.as_str(),
            "parameter": a.vary,
            "from": a.from,
            "to": a.to,
            "scan": a.scan,
            "critical": found,
            "first_instability": crate::critical::first_instability(&found),
        });
        serde_json::to_writer_pretty(&mut out, &j)?;
        writeln!(out)?;
    } else {
        for h in describe(path, rig, &model, t_u) {
            writeln!(out, "{h}")?;
        }
        writeln!(out, "{}", damping_line(form))?;
        writeln!(
            out,
            "{} from {} to {} ({} scan points, then bisection)",
            a.vary, a.from, a.to, a.scan
        )?;
        crate::critical::write_changes(&mut out, &a.vary, &found)?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// `map --config rig.toml` with the distributed model: the cells' verdicts as CSV and JSON.
pub fn map(a: &crate::args::MapArgs, rig: &RigDescription) -> Result<ExitCode> {
    use drillstab::distributed::map::{DistributedMapSpec, distributed_map};
    if a.nonlinear {
        bail!("--nonlinear is not available for the distributed model (linear map only)");
    }
    if a.rop.is_some() {
        bail!("--rop is not available for the distributed model (map over --wob)");
    }
    if a.axial_boundary.is_some() {
        bail!(
            "--axial-boundary: the distributed map takes the rig file's operating.axial_boundary"
        );
    }
    let rpm = crate::map::range(
        &a.rpm,
        "rpm",
        &[("rad/s", 60.0 / (2.0 * std::f64::consts::PI)), ("rpm", 1.0)],
    )?;
    let wob = crate::map::range(&a.wob, "wob", &[("kN", 1e3), ("MN", 1e6), ("N", 1.0)])?;
    let cells = a
        .cells
        .split_once('x')
        .and_then(|(x, y)| Some((x.parse::<usize>().ok()?, y.parse::<usize>().ok()?)))
        .with_context(|| format!("cells must be NXxNY, got {}", a.cells))?;
    let form = damping_form(a.damping.as_deref(), false)?;
    let spec = DistributedMapSpec {
        rpm,
        wob_n: wob,
        cells,
        marginal_tolerance: 1e-9,
        damping: form,
        budget: crate::interrupt::cooperative(),
    };
    // --td-inertia replaces the inertia of the file's own top drive (the cells' top)
    let mut rig = *rig;
    if let Some(i) = a.td_inertia {
        match rig.top_drive.as_mut() {
            Some(t) => t.inertia_kg_m2 = Some(i),
            None if a.controllers.is_empty() => {
                bail!("--td-inertia needs --controllers or a [top_drive] table in the rig file")
            }
            None => {}
        }
        rig.validate()?;
    }
    let rig = &rig;
    let m = distributed_map(rig, &spec)
        .with_context(|| format!("{}: the distributed map", a.config.display()))?;
    let controllers = controller_onsets(a, rig, rpm, wob.1, form)?;
    let nx = m.rpm.len();
    if let Some(path) = &a.out {
        crate::report::write_picture(&picture(a, rig, &m, &controllers)?.as_picture(), path)?;
    }
    if let Some(path) = &a.csv {
        let mut csv = String::from("rpm,wob_kn,state,count\n");
        for (k, s) in m.states.iter().enumerate() {
            let (i, j) = (k % nx, k / nx);
            csv.push_str(&format!(
                "{},{},{},{}\n",
                m.rpm[i],
                m.wob_n[j] / 1e3,
                s.as_str(),
                m.counts[k].map_or(String::new(), |c| c.to_string())
            ));
        }
        crate::report::write_atomic(path, csv.as_bytes())?;
    }
    if let Some(path) = &a.json {
        let mut v = serde_json::json!({ "model": "distributed", "map": m });
        if let Some(td) = drillstab::distributed::top_drive::rig_top_drive(rig, None)? {
            v["top_drive"] = serde_json::to_value(td)?;
        }
        if !controllers.is_empty() {
            v["controllers"] = serde_json::to_value(&controllers)?;
        }
        crate::report::write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    if !a.quiet {
        let count = |v: drillstab::spectrum::Verdict| m.states.iter().filter(|s| **s == v).count();
        use drillstab::spectrum::Verdict;
        let model = DistributedModel::from_rig(rig, None)?;
        for h in describe(&a.config, rig, &model, m.time_unit_s) {
            println!("{h}");
        }
        println!("{}", damping_line(form));
        println!(
            "map {}x{} over {}..{} RPM, {}..{} kN: {} stable, {} unstable, {} marginal cells; essential abscissa c_D = {:.6e}",
            cells.0,
            cells.1,
            rpm.0,
            rpm.1,
            wob.0 / 1e3,
            wob.1 / 1e3,
            count(Verdict::Stable),
            count(Verdict::Unstable),
            count(Verdict::Marginal),
            m.essential_abscissa
        );
        if let Some(n) = m.high_frequency_disagreements {
            println!(
                "the high-frequency damping form gives another verdict or count in {n} of {} cells",
                m.states.len()
            );
        }
        for c in &controllers {
            println!("{}", c.caption);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `simulate --config rig.toml` with the distributed model: the wave string in time
/// (`drillstab::distributed::simulate`), its measures, CSV time series and pictures.
pub fn simulate(
    a: &crate::args::SimulateArgs,
    path: &Path,
    rig: &RigDescription,
) -> Result<ExitCode> {
    use drillstab::distributed::simulate::{
        WaveProblem, WaveSimConfig, WaveStop, simulate_waves, wave_measures,
    };
    // a PI top drive (stiff, soft_torque, soft_speed) enters as its impedance
    // (K_i + K_p s + I s²)/s at the top (`TopLaw::Pi`); Z-torque and a torque limit are
    // refused (the wave run has no seam for them yet)
    let rig = &with_top_drive(rig, &a.top_drive)?;
    if let Some(td) = rig.top_drive {
        if td.controller == drillstab::top_drive::Tuning::ZTorque {
            bail!(
                "top_drive.controller: the distributed simulation takes a PI top drive (stiff, soft_torque, soft_speed), not z_torque yet (use --model lumped)"
            );
        }
        if td.torque_limit_n_m.is_some() {
            bail!(
                "top_drive.torque_limit_n_m: the distributed simulation has no motor torque limit yet (remove it, or use --model lumped)"
            );
        }
    }
    if a.until_settled {
        bail!(
            "--until-settled applies to the lumped model only (the distributed run has no settle detection yet; give --seconds)"
        );
    }
    if a.energy_target.is_some() {
        bail!(
            "--energy-target applies to the lumped model only (the distributed run steps on its characteristic grid; give --time-step)"
        );
    }
    if a.rtol.is_some() {
        bail!(
            "--rtol applies to the lumped model only (the distributed run steps on its characteristic grid; give --time-step)"
        );
    }
    let op = operating(rig, a.axial_boundary.as_deref())?;
    let problem = WaveProblem::from_rig(rig, op)
        .with_context(|| format!("{}: the distributed model", path.display()))?;
    let t_u = time_unit(rig)?;
    let seconds = match a.seconds {
        Some(s) => s,
        None => a.duration * t_u,
    };
    if !(seconds.is_finite() && seconds > 0.0) {
        bail!(
            "the distributed run's duration must be finite and > 0 s, got {seconds} s (--seconds, or --duration {} tau at omega_T = {:.6} rad/s)",
            a.duration,
            1.0 / t_u
        );
    }
    let cfg = WaveSimConfig {
        duration_s: seconds,
        time_step_s: a.time_step,
        depth_perturbation: a.perturb,
        budget: crate::interrupt::cooperative(),
        ..WaveSimConfig::default()
    };
    let run = simulate_waves(&problem, &cfg)?;
    let m = wave_measures(&run);
    if let Some(out) = &a.out {
        crate::report::write_atomic(out, wave_csv(&run).as_bytes())?;
    }
    if let Some(plot) = &a.plot {
        wave_plot(&run, plot, &path.display().to_string())?;
    }
    #[derive(serde::Serialize)]
    struct Summary<'a> {
        model: &'static str,
        #[serde(flatten)]
        measures: &'a drillstab::distributed::simulate::WaveMeasures,
        stop: &'a WaveStop,
        duration_s: f64,
        time_step_s: f64,
        steps: usize,
        events: usize,
        torsional_cells: Vec<usize>,
        axial_cells: Option<Vec<usize>>,
        travel_time_error: f64,
        rotary_speed_rad_per_s: f64,
        steady_depth_m: f64,
        torsional_period_s: f64,
        energy: drillstab::distributed::simulate::WaveEnergy,
        energy_residual: f64,
    }
    let g = &run.grid;
    let summary = Summary {
        model: "distributed",
        measures: &m,
        stop: &run.stop,
        duration_s: run.samples.last().map_or(0.0, |s| s.t),
        time_step_s: g.time_step_s,
        steps: run.steps,
        events: run.events.len(),
        torsional_cells: g.torsional.cells.clone(),
        axial_cells: g.axial.as_ref().map(|x| x.cells.clone()),
        travel_time_error: g
            .torsional
            .travel_time_error
            .max(g.axial.as_ref().map_or(0.0, |x| x.travel_time_error)),
        rotary_speed_rad_per_s: run.rotary_speed_rad_per_s,
        steady_depth_m: run.steady_depth_m,
        torsional_period_s: run.torsional_period_s,
        energy: run.energy,
        energy_residual: run.energy.relative_residual(),
    };
    let mut out = std::io::stdout().lock();
    if a.json {
        serde_json::to_writer_pretty(&mut out, &summary)?;
        writeln!(out)?;
        out.flush()?;
        return Ok(ExitCode::SUCCESS);
    }
    let model = &problem.model;
    for line in describe(path, rig, model, t_u).iter().take(1) {
        writeln!(out, "{line}")?;
    }
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.6}"));
    writeln!(
        out,
        "run to t = {:.3} s ({:?}), time step {:.4e} s ({} steps; cells torsional {:?}, axial {:?}; travel times quantised within {:.2e}), {} events",
        summary.duration_s,
        run.stop,
        g.time_step_s,
        run.steps,
        g.torsional.cells,
        g.axial.as_ref().map(|x| &x.cells),
        summary.travel_time_error,
        run.events.len()
    )?;
    writeln!(
        out,
        "SSI {}  speed drop (1 - min/Omega0) {}  stick fraction {:.4}  off-bottom fraction {:.4}  stick events {}  lift-offs {}  stick-slip period {} s (torsional period {:.4} s)",
        f(m.ssi),
        f(m.speed_drop),
        m.stick_fraction,
        m.off_bottom_fraction,
        m.stick_events,
        m.lift_off_events,
        f(m.stick_slip_period_s),
        run.torsional_period_s
    )?;
    writeln!(
        out,
        "bit speed/Omega0 in [{}, {}]; means over t >= {:.3} s: torque on bit {} N m, surface torque {} N m, weight on bit {} N",
        f(m.min_bit_speed),
        f(m.max_bit_speed),
        m.window_start_s,
        f(m.mean_torque_on_bit_n_m),
        f(m.mean_surface_torque_n_m),
        f(m.mean_weight_on_bit_n)
    )?;
    writeln!(
        out,
        "energy balance residual {:.2e} (relative; the damping loss by an independent quadrature)",
        summary.energy_residual
    )?;
    if let Some(note) = &m.stick_slip_note {
        writeln!(out, "note: {note}")?;
    }
    if let WaveStop::Stalled { onset, decided } = run.stop {
        writeln!(
            out,
            "note: the bit stalled: stuck at t = {onset:.4} s and still at {decided:.4} s, with the contact's capacity growing at least as fast as the string winds up"
        )?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn wave_csv(run: &drillstab::distributed::simulate::WaveTrajectory) -> String {
    use drillstab::simulate::Regime;
    let mut s = String::from(
        "t_s,bit_speed_rad_per_s,bit_speed,bit_axial_speed_m_per_s,depth_of_cut_m,depth,weight_on_bit_n,torque_on_bit_n_m,surface_torque_n_m,top_speed_rad_per_s,regime\n",
    );
    let num = |v: f64| {
        if v.is_finite() {
            v.to_string()
        } else {
            String::new()
        }
    };
    for x in &run.samples {
        let regime = match x.regime {
            Regime::Cutting => "cutting",
            Regime::OffBottom => "off_bottom",
            Regime::Stuck => "stuck",
        };
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{regime}\n",
            num(x.t),
            num(x.bit_speed_rad_per_s),
            num(x.bit_speed),
            num(x.bit_axial_speed_m_per_s),
            num(x.depth_of_cut_m),
            num(x.depth),
            num(x.weight_on_bit_n),
            num(x.torque_on_bit_n_m),
            num(x.surface_torque_n_m),
            num(x.top_speed_rad_per_s),
        ));
    }
    s
}

fn wave_plot(
    run: &drillstab::distributed::simulate::WaveTrajectory,
    path: &Path,
    title: &str,
) -> Result<()> {
    use plotters::prelude::*;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext != "svg" && ext != "png" {
        bail!("plot must end in .svg or .png, got {}", path.display());
    }
    crate::report::register_font()?;
    let size = (960, 900);
    let title = format!("distributed model: {title}");
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, plotters::coord::Shift>,
        run: &drillstab::distributed::simulate::WaveTrajectory,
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
        if s.len() < 2 {
            return Ok(());
        }
        type Field = dyn Fn(&drillstab::distributed::simulate::WaveSample) -> f64;
        let series: [(&str, &Field); 3] = [
            ("bit speed Ω_b/Ω₀", &|x| x.bit_speed),
            ("depth of cut d/d₀", &|x| x.depth),
            ("surface torque (kN·m)", &|x| x.surface_torque_n_m / 1e3),
        ];
        let (t0, t1) = (s[0].t, s[s.len() - 1].t);
        for (k, (label, f)) in series.iter().enumerate() {
            let (lo, hi) = s
                .iter()
                .map(f)
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            let pad = 0.05 * (hi - lo).max(1e-9);
            let mut chart = ChartBuilder::on(&panels[k])
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(60)
                .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc(*label)
                .draw()
                .map_err(e)?;
            chart
                .draw_series(LineSeries::new(
                    s.iter().map(|x| (x.t, f(x))).filter(|p| p.1.is_finite()),
                    BLUE.stroke_width(1),
                ))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    }
    if ext == "svg" {
        let mut buf = String::new();
        draw(
            SVGBackend::with_string(&mut buf, size).into_drawing_area(),
            run,
            &title,
        )?;
        crate::report::write_atomic(path, buf.as_bytes())
    } else {
        crate::report::with_temp(path, |tmp| {
            draw(
                BitMapBackend::new(tmp, size).into_drawing_area(),
                run,
                &title,
            )
        })
    }
}

/// One controller's stick-slip onset along the map's RPM axis (distributed model).
#[derive(serde::Serialize)]
struct ControllerOnset {
    controller: String,
    /// `null` for `rigid` (the `[distributed] top_reflection` top).
    top_drive: Option<drillstab::top_drive::TopDrive>,
    rpm: Vec<f64>,
    /// The onset WOB (kN) at each RPM, `null` where the string is unstable from the bottom of
    /// the line or stable to its top.
    wob_kn: Vec<Option<f64>>,
    operating_rpm: Option<f64>,
    operating_wob_kn: Option<f64>,
    #[serde(skip)]
    caption: String,
}

/// RPM samples of a `--controllers` line on the distributed map.
const ONSET_RPM_SAMPLES: usize = 24;

/// `map --controllers` on the distributed model: each named top drive (the file's own options
/// when it names the same tuning, `--td-inertia` over the inertia) in the closed loop, its
/// onset WOB along the RPM axis (`drillstab::distributed::top_drive::onset_wob_along_rpm`).
fn controller_onsets(
    a: &crate::args::MapArgs,
    rig: &RigDescription,
    (lo, hi): (f64, f64),
    wob_max: f64,
    form: DampingForm,
) -> Result<Vec<ControllerOnset>> {
    use drillstab::distributed::top_drive::{onset_wob_along_rpm, rig_top_drive};
    use drillstab::quasi::chart::CriticalConfig;
    use drillstab::top_drive::{TopDriveSpec, Tuning};
    let n = ONSET_RPM_SAMPLES;
    let rpms: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    let op_rpm = rig.operating.map(|o| o.rpm);
    let config = CriticalConfig {
        scan: 17,
        tolerance: 1e-6,
        budget: crate::interrupt::cooperative(),
        ..CriticalConfig::default()
    };
    let mut out = Vec::new();
    for name in &a.controllers {
        let t = Tuning::from_name(name.trim())?;
        let inertia = a.td_inertia.or(rig.top_drive.and_then(|f| f.inertia_kg_m2));
        let spec = match rig.top_drive.filter(|f| f.controller == t) {
            Some(f) => TopDriveSpec {
                inertia_kg_m2: inertia,
                ..f
            },
            None => TopDriveSpec::of(t, inertia),
        };
        let r = RigDescription {
            top_drive: Some(spec),
            ..*rig
        };
        r.validate()
            .with_context(|| format!("{}: controller {name}", a.config.display()))?;
        let td = rig_top_drive(&r, None)?;
        let wob = onset_wob_along_rpm(&r, &rpms, wob_max, &config, form)
            .with_context(|| format!("{}: controller {name}", a.config.display()))?;
        let at_op = match op_rpm {
            Some(x) => onset_wob_along_rpm(&r, &[x], wob_max, &config, form)?[0],
            None => None,
        };
        let caption = match (op_rpm, at_op) {
            (Some(x), Some(w)) => format!(
                "{}: stick-slip onset at {x:.0} RPM: {:.2} kN (distributed, {} damping form).",
                t.name(),
                w / 1e3,
                match form {
                    DampingForm::Exact => "exact",
                    DampingForm::HighFrequency => "high-frequency",
                }
            ),
            (Some(x), None) => format!(
                "{}: no onset below {:.0} kN at {x:.0} RPM.",
                t.name(),
                wob_max / 1e3
            ),
            _ => format!("{}: onset line computed.", t.name()),
        };
        out.push(ControllerOnset {
            controller: t.name().to_string(),
            top_drive: td,
            rpm: rpms.clone(),
            wob_kn: wob.iter().map(|w| w.map(|w| w / 1e3)).collect(),
            operating_rpm: op_rpm,
            operating_wob_kn: at_op.map(|w| w / 1e3),
            caption,
        });
    }
    Ok(out)
}

/// What the distributed map's picture draws: the cells as a chart in display units (RPM, kN),
/// the controllers' onset lines and the operating point.
struct MapPicture {
    display: drillstab::chart::StabilityChart,
    title: String,
    caption: Vec<String>,
    lines: Vec<crate::report::Line>,
    markers: Vec<(String, (f64, f64))>,
}

impl MapPicture {
    fn as_picture(&self) -> crate::report::Picture<'_> {
        crate::report::Picture {
            title: self.title.clone(),
            caption: self.caption.clone(),
            x_label: Some("rotary speed (RPM)".into()),
            y_label: Some("weight on bit (kN)".into()),
            shade: Some(&self.display),
            guides: Vec::new(),
            markers: self.markers.clone(),
            tiles: Vec::new(),
            lines: self.lines.clone(),
            layers: vec![crate::report::Layer {
                chart: &self.display,
                curves: crate::report::CurveSet::All,
                family: None,
            }],
        }
    }
}

/// The distributed map's verdicts as a `StabilityChart` whose axes carry RPM and kN (the
/// lumped map's display convention), so `report` shades it like the lumped map; no curves
/// (the cells are the closed loop's counts; marginal cells shown undetermined).
fn picture(
    a: &crate::args::MapArgs,
    rig: &RigDescription,
    m: &drillstab::distributed::map::DistributedMap,
    controllers: &[ControllerOnset],
) -> Result<MapPicture> {
    use drillstab::Parameter;
    use drillstab::chart::{Axis, CellState, StabilityChart};
    use drillstab::spectrum::Verdict;
    let (nx, ny) = (m.rpm.len(), m.wob_n.len());
    let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 1.0 };
    let (dx, dy) = (step(&m.rpm), step(&m.wob_n) / 1e3);
    let axis = |parameter, first: f64, d: f64, cells| Axis {
        parameter,
        lo: first - 0.5 * d,
        hi: first + (cells as f64 - 0.5) * d,
        cells,
    };
    let base = rig
        .physical(Some(Operating {
            rpm: m.rpm[0],
            weight_on_bit_n: Some(m.wob_n[0]),
            rate_of_penetration_m_per_h: None,
            axial_boundary: rig.operating.and_then(|o| o.axial_boundary),
        }))?
        .to_dimensionless()?;
    let states: Vec<CellState> = m
        .states
        .iter()
        .map(|v| match v {
            Verdict::Stable => CellState::Stable,
            Verdict::Unstable => CellState::Unstable,
            Verdict::Marginal => CellState::Undetermined,
        })
        .collect();
    let marginal = states
        .iter()
        .filter(|s| **s == CellState::Undetermined)
        .count();
    let display = StabilityChart {
        base,
        x: axis(Parameter::Omega, m.rpm[0], dx, nx),
        y: axis(Parameter::Psi, m.wob_n[0] / 1e3, dy, ny),
        states,
        counts: m.counts.clone(),
        implied: m.counts.clone(),
        disagreements: marginal,
        abscissa: None,
        abscissa_disagreements: 0,
        curves: Vec::new(),
        column_crossings: Vec::new(),
    };
    let top = match drillstab::distributed::top_drive::rig_top_drive(rig, None)? {
        Some(td) => format!("top drive {}", crate::top_drive::describe(&td)),
        None => format!(
            "top reflection eta = {}",
            rig.distributed.unwrap_or_default().top_reflection
        ),
    };
    let mut caption = vec![
        format!(
            "Shading: the distributed closed loop's verdict per cell (argument-principle count right of 0, {}); {marginal} of {} cells marginal (grey).",
            match m.high_frequency_disagreements {
                Some(n) =>
                    format!("exact damping form; the high-frequency form differs in {n} cells"),
                None => "high-frequency damping form".to_string(),
            },
            nx * ny
        ),
        format!(
            "Wave string: pipe {} m + collars {} m; {top}; essential spectrum c_D = {:.4e} (units of 1/omega_T).",
            rig.pipe.length_m, rig.collars.length_m, m.essential_abscissa
        ),
    ];
    let mut lines = Vec::new();
    for (k, c) in controllers.iter().enumerate() {
        let color = crate::report::PALETTE[k % crate::report::PALETTE.len()];
        let pts = c
            .rpm
            .iter()
            .zip(&c.wob_kn)
            .map(|(&r, w)| (r, w.unwrap_or(f64::NAN)))
            .collect();
        lines.push((format!("stick-slip onset, {}", c.controller), color, pts));
        caption.push(c.caption.clone());
    }
    let markers = rig
        .operating
        .and_then(|o| o.weight_on_bit_n.map(|w| (o.rpm, w / 1e3)))
        .map(|p| ("operating point".to_string(), p))
        .into_iter()
        .collect();
    Ok(MapPicture {
        display,
        title: format!(
            "Distributed (wave) stick-slip map of {}",
            a.config
                .file_name()
                .map_or("rig".into(), |n| n.to_string_lossy().to_string())
        ),
        caption,
        lines,
        markers,
    })
}
