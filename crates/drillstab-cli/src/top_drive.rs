//! The top drive on the CLI (issue 12): the rig file's `[top_drive]` table or the flags,
//! resolved into a `drillstab::top_drive::TopDrive`, and `roots` / `critical` through the
//! top-drive characteristic function.

use crate::args::{CriticalArgs, RootsArgs, TopDriveArgs};
use crate::config;
use anyhow::{Context, Result};
use drillstab::params::rig::RigDescription;
use drillstab::spectrum::Root;
use drillstab::top_drive::linear::{Onset, TopBoundary, TopDriveCharacteristic};
use drillstab::top_drive::{Controller, TopDrive, TopDriveSpec, Tuning};
use drillstab::{DimensionlessParams, Parameter};
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// The file's `[top_drive]` with the flags applied over it (`None`: neither).
pub fn spec(a: &TopDriveArgs, rig: &RigDescription) -> Result<Option<TopDriveSpec>> {
    let mut spec = match (&a.controller, rig.top_drive) {
        (Some(name), file) => {
            let t = Tuning::from_name(name)?;
            match file {
                Some(f) if f.controller == t => f,
                // another tuning: keep the file's inertia and limit, not its gains
                Some(f) => TopDriveSpec {
                    torque_limit_n_m: f.torque_limit_n_m,
                    ..TopDriveSpec::of(t, f.inertia_kg_m2)
                },
                None => TopDriveSpec::of(t, None),
            }
        }
        (None, Some(f)) => f,
        (None, None) => {
            if a.any() {
                anyhow::bail!(
                    "--td-inertia, --kp, --ki, --kp-factor and --fc-hz need --controller or a [top_drive] table in the rig file"
                );
            }
            return Ok(None);
        }
    };
    spec.inertia_kg_m2 = a.td_inertia.or(spec.inertia_kg_m2);
    spec.kp = a.kp.or(spec.kp);
    spec.ki = a.ki.or(spec.ki);
    spec.kp_factor = a.kp_factor.or(spec.kp_factor);
    spec.f_c_hz = a.fc_hz.or(spec.f_c_hz);
    Ok(Some(spec))
}

/// The rig and its (non-rigid) top drive when `--config` names a rig description with a
/// `[top_drive]` table or top-drive flags are given; `None` for today's rigid top.
pub fn resolve(
    a: &TopDriveArgs,
    path: Option<&Path>,
) -> Result<Option<(RigDescription, TopDrive)>> {
    let Some(path) = path else {
        if a.any() {
            anyhow::bail!("--controller and the top-drive flags need --config with a rig file");
        }
        return Ok(None);
    };
    let Some(rig) = config::rig(path)? else {
        if a.any() {
            anyhow::bail!(
                "{}: the top-drive flags need a rig description ([pipe], [collars], ...), not lumped parameters",
                path.display()
            );
        }
        return Ok(None);
    };
    let Some(spec) = spec(a, &rig)? else {
        return Ok(None);
    };
    let td = rig
        .top_drive(Some(&spec))
        .with_context(|| format!("{}: the top drive", path.display()))?;
    Ok((!matches!(td.controller, Controller::Rigid)).then_some((rig, td)))
}

/// A torsional onset in drilling units.
#[derive(Serialize)]
pub struct OnsetOut {
    pub psi: f64,
    pub weight_on_bit_n: f64,
    pub frequency: f64,
    pub frequency_hz: f64,
    pub axial_fraction: f64,
}

pub fn onset_out(rig: &RigDescription, o: &Onset) -> Result<OnsetOut> {
    Ok(OnsetOut {
        psi: o.psi,
        weight_on_bit_n: rig.wob_of_psi(o.psi)?,
        frequency: o.frequency,
        frequency_hz: o.frequency * rig.torsional_frequency()? / (2.0 * std::f64::consts::PI),
        axial_fraction: o.axial_fraction,
    })
}

#[derive(Serialize)]
struct RootsJson<'a> {
    verdict: &'static str,
    spectral_abscissa: Option<f64>,
    unstable_count: Option<usize>,
    zero_deflated: bool,
    degree: usize,
    roots: Vec<Root>,
    floor: f64,
    complete: bool,
    count_right_of_floor: Option<usize>,
    notes: &'a [String],
    parameters: DimensionlessParams,
    top_drive: TopDrive,
    pipe_impedance_n_m_s: f64,
    groups: TopBoundary,
    torsional_onset: Option<OnsetOut>,
}

pub fn describe(td: &TopDrive) -> String {
    match td.controller {
        Controller::Rigid => "rigid".into(),
        Controller::Pi { kp, ki, .. } => format!(
            "PI, I_TD = {} kg m^2, K_p = {kp:.6e} N m s/rad, K_i = {ki:.6e} N m/rad",
            td.inertia_kg_m2
        ),
        Controller::ZTorque {
            kp,
            ki,
            gain,
            highpass_s,
            ..
        } => format!(
            "Z-torque, I_TD = {} kg m^2, K_p = {kp:.6e}, K_i = {ki:.6e}, gamma = {gain}, t_hp = {highpass_s} s",
            td.inertia_kg_m2
        ),
    }
}

/// The rig's dimensionless point under the chosen axial boundary.
fn rig_params(path: &Path, axial_boundary: &str) -> Result<DimensionlessParams> {
    let p = crate::roots::rig_point(path)?;
    Ok(drillstab::AxialBoundary::from_name(axial_boundary)?.linearised(&p)?)
}

/// `roots --config RIG` with a top drive.
pub fn run_roots(
    a: &RootsArgs,
    path: &Path,
    rig: &RigDescription,
    td: &TopDrive,
) -> Result<ExitCode> {
    use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
    let p = rig_params(path, &a.axial_boundary)?;
    let groups = rig.top_boundary(td)?;
    let cf = TopDriveCharacteristic::new(&p, &groups)
        .with_context(|| format!("{}: at the rig's dimensionless point", path.display()))?;
    let qp = cf.quasi_polynomial()?;
    let cfg = QuasiConfig {
        floor: a.floor,
        budget: crate::interrupt::cooperative(),
        ..QuasiConfig::default()
    };
    let s = quasi_spectrum(&qp, &cfg)?;
    let shown = a.count.unwrap_or(usize::MAX).min(s.roots.len());
    let roots: Vec<Root> = s.roots[..shown]
        .iter()
        .map(|r| Root {
            axial_fraction: Some(cf.axial_fraction(r.lambda(), p.psi)),
            ..*r
        })
        .collect();
    let onset = cf
        .torsional_onset()
        .map(|o| onset_out(rig, &o))
        .transpose()?;
    let mut notes = s.notes.clone();
    if let Some(note) = limit_note(rig, td)? {
        notes.push(note);
    }
    let mut out = std::io::stdout().lock();
    if a.json {
        let j = RootsJson {
            verdict: s.verdict.as_str(),
            spectral_abscissa: s
                .spectral_abscissa
                .is_finite()
                .then_some(s.spectral_abscissa),
            unstable_count: s.unstable_count,
            zero_deflated: s.zero_deflated,
            degree: qp.degree(),
            roots,
            floor: s.floor,
            complete: s.complete,
            count_right_of_floor: s.count_right_of_floor,
            notes: &notes,
            parameters: p,
            top_drive: *td,
            pipe_impedance_n_m_s: rig.pipe_impedance_n_m_s(),
            groups,
            torsional_onset: onset,
        };
        serde_json::to_writer_pretty(&mut out, &j)?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "drill string with top drive ({}): N = {}, nu = {}, kappa = {}, c_A = {}, c_T = {}, Psi = {}, Omega = {} (delay {:.6}), degree {}",
            describe(td),
            p.n_blades,
            p.nu,
            p.kappa,
            p.c_axial,
            p.c_torsional,
            p.psi,
            p.omega,
            p.delay(),
            qp.degree()
        )?;
        let count = s.unstable_count.map_or("not counted".to_string(), |c| {
            format!("{c} roots with Re > 0")
        });
        writeln!(out, "verdict: {} ({count})", s.verdict.as_str())?;
        if s.spectral_abscissa.is_finite() {
            writeln!(out, "spectral abscissa: {:+.12e}", s.spectral_abscissa)?;
        }
        if s.zero_deflated {
            writeln!(out, "lambda = 0 (kappa = 0 or K_i = 0: a drift) set aside")?;
        }
        match &onset {
            Some(o) => writeln!(
                out,
                "torsional onset at this RPM: Psi = {:.9e} (WOB {:.6e} N), {:.4} Hz",
                o.psi, o.weight_on_bit_n, o.frequency_hz
            )?,
            None => writeln!(out, "no torsional crossing at this RPM")?,
        }
        writeln!(
            out,
            "{:>4}  {:>20}  {:>20}  {:>9}  {:>6}",
            "#", "Re lambda", "Im lambda", "residual", "axial"
        )?;
        for (k, r) in roots.iter().enumerate() {
            writeln!(
                out,
                "{:>4}  {:>+20.12e}  {:>+20.12e}  {:>9.1e}  {:>6.3}",
                k + 1,
                r.re,
                r.im,
                r.residual,
                r.axial_fraction.unwrap_or(f64::NAN)
            )?;
        }
        if shown < s.roots.len() {
            writeln!(out, "  ... {} more (use --count)", s.roots.len() - shown)?;
        }
        writeln!(
            out,
            "{} roots right of Re = {:.4e} ({})",
            s.roots.len(),
            s.floor,
            if s.complete {
                "all, confirmed by the argument principle on the floor's line"
            } else {
                "INCOMPLETE"
            }
        )?;
        for n in &notes {
            writeln!(out, "note: {n}")?;
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// A note when the steady torque at the rig's operating point exceeds the motor's limit: the
/// linearisation then describes no reachable steady state.
fn limit_note(rig: &RigDescription, td: &TopDrive) -> Result<Option<String>> {
    let limit = match td.controller {
        Controller::Rigid => None,
        Controller::Pi {
            torque_limit_n_m, ..
        }
        | Controller::ZTorque {
            torque_limit_n_m, ..
        } => torque_limit_n_m,
    };
    let Some(limit) = limit else {
        return Ok(None);
    };
    let ss = rig.physical(None)?.steady_state()?;
    let steady = ss.cutting_torque_n_m + ss.friction_torque_n_m;
    Ok((steady > limit).then(|| {
        format!(
            "the steady torque {steady:.6e} N m exceeds the top drive's limit {limit:.6e} N m: no steady state with this limit, the linear analysis does not apply"
        )
    }))
}

/// `critical --config RIG --vary psi|omega` with a top drive: every change of the count right
/// of 0 along the line (scan and bisection), and the torsional onset at the rig's Ω.
pub fn run_critical(
    a: &CriticalArgs,
    path: &Path,
    rig: &RigDescription,
    td: &TopDrive,
) -> Result<ExitCode> {
    use drillstab::quasi::chart::{CriticalConfig, critical_values_with};
    let vary = match Parameter::from_name(&a.vary) {
        Some(v @ (Parameter::Psi | Parameter::Omega)) => v,
        _ => anyhow::bail!(
            "with a top drive, vary must be psi or omega, got {}",
            a.vary
        ),
    };
    if a.mode == crate::args::ModeArg::Axial {
        anyhow::bail!("with a top drive, mode must be all or torsional, got axial");
    }
    let base = rig_params(path, "feed")?;
    let groups = rig.top_boundary(td)?;
    let config = CriticalConfig {
        scan: a.scan,
        budget: crate::interrupt::cooperative(),
        ..CriticalConfig::default()
    };
    let build =
        |v: f64| TopDriveCharacteristic::new(&vary.with(&base, v), &groups)?.quasi_polynomial();
    let found = critical_values_with(build, &a.vary, a.from, a.to, &config)?;
    let onset = TopDriveCharacteristic::new(&vary.with(&base, a.from), &groups)?
        .torsional_onset()
        .filter(|_| vary == Parameter::Psi)
        .map(|o| onset_out(rig, &o))
        .transpose()?;
    let mut out = std::io::stdout().lock();
    if a.json {
        let j = serde_json::json!({
            "parameter": a.vary,
            "from": a.from,
            "to": a.to,
            "scan": a.scan,
            "top_drive": td,
            "groups": groups,
            "critical": found,
            "torsional_onset": onset,
        });
        serde_json::to_writer_pretty(&mut out, &j)?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "{} with top drive ({}): {} from {} to {} ({} scan points, then bisection)",
            path.display(),
            describe(td),
            a.vary,
            a.from,
            a.to,
            a.scan
        )?;
        crate::critical::write_changes(&mut out, &a.vary, &found)?;
        if let Some(o) = &onset {
            writeln!(
                out,
                "torsional (stick-slip) onset: Psi = {:.9e} (WOB {:.6e} N), {:.4} Hz",
                o.psi, o.weight_on_bit_n, o.frequency_hz
            )?;
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
