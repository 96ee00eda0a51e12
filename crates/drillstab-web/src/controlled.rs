//! The explorer with a controlled top drive (the rig's `[top_drive]` is not `rigid`): the
//! answers of [`crate::api`] computed through the top drive's characteristic function
//! ([`TopDriveCharacteristic`], issue 12) instead of the rigid top's.
//!
//! - **Map**: the shading and mode boundaries stay the rigid top's (the chart machinery is the
//!   rigid string's D = P₀ + P₁e^{−λτ}); over them the stick-slip onset with the top drive,
//!   W_c(RPM), is drawn as a line from [`onset_wob_along_rpm`] (the CLI's `map --controllers`
//!   line). The answer says so (`shading: "rigid_top"`).
//! - **Point**: the verdict from the spectrum of the controlled characteristic quasi-polynomial
//!   (roots and the argument-principle count, [`quasi_spectrum`]); stick-slip and bit bounce
//!   by the axial fraction χ of the unstable roots (χ < ½ torsional, as
//!   [`ModeFilter::accepts`]); the margins are to the stick-slip onset with the top drive: in
//!   WOB the onset at the operating RPM ([`TopDriveCharacteristic::torsional_onset`]), in RPM
//!   the nearest RPM at which the onset line W_c(RPM) passes through the operating weight.
//! - **Simulation**: the rig's top boundary at its operating point
//!   ([`RigDescription::top_boundary_at_operating`]), the 7-state integrator with the motor.

use crate::api::ApiError;
use drillstab::boundary::ModeFilter;
use drillstab::budget::Budget;
use drillstab::map::{MapSpec, Margin, OperatingPoint};
use drillstab::params::rig::{Operating, RigDescription};
use drillstab::quasi::roots::{QuasiConfig, quasi_spectrum};
use drillstab::spectrum::Verdict;
use drillstab::top_drive::linear::TopDriveCharacteristic;
use drillstab::top_drive::tune::onset_wob_along_rpm;
use drillstab::top_drive::{Controller, TopDrive};
use serde_json::{Value, json};

/// Points of the onset line across the map's RPM range.
pub const ONSET_LINE_POINTS: usize = 121;

/// Grid of the RPM-margin search (before bisection) over the searched range.
const MARGIN_GRID: usize = 48;

/// The rig's top drive when it is controlled (`None`: rigid or absent); an invalid
/// `[top_drive]` is refused with the library's message naming the key.
pub fn controlled(rig: &RigDescription) -> Result<Option<TopDrive>, ApiError> {
    if rig.top_drive.is_none() {
        return Ok(None);
    }
    let td = rig.top_drive(None)?;
    Ok((!matches!(td.controller, Controller::Rigid)).then_some(td))
}

/// The stick-slip onset W_c (kN, `null` where no torsional crossing exists) with the top drive
/// at [`ONSET_LINE_POINTS`] RPMs across the map.
pub fn onset_line(
    rig: &RigDescription,
    td: &TopDrive,
    spec: &MapSpec,
    budget: &Budget,
) -> Result<Value, ApiError> {
    let (lo, hi) = spec.rpm;
    let n = ONSET_LINE_POINTS - 1;
    let rpm: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    budget.check()?;
    let wob = onset_wob_along_rpm(rig, td, &rpm, spec.axial_boundary)?;
    budget.check()?;
    let wob_kn: Vec<Option<f64>> = wob.iter().map(|w| w.map(|w| w / 1e3)).collect();
    Ok(json!({
        "controller": td_name(rig),
        "rpm": rpm,
        "wob_kn": wob_kn,
    }))
}

fn td_name(rig: &RigDescription) -> &'static str {
    rig.top_drive.map_or("rigid", |s| s.controller.name())
}

/// The onset W_c(rpm) (N) at one RPM, `+∞` without a torsional crossing (stable in torsion
/// at every weight).
fn onset_at(
    rig: &RigDescription,
    td: &TopDrive,
    rpm: f64,
    spec: &MapSpec,
) -> Result<f64, ApiError> {
    Ok(onset_wob_along_rpm(rig, td, &[rpm], spec.axial_boundary)?[0].unwrap_or(f64::INFINITY))
}

/// The RPM nearest `r0` in `(r0, to]` (or `[to, r0)`) where W_c(RPM) − W₀ changes sign: a grid
/// of [`MARGIN_GRID`] steps, then bisection to 1e-9 of the range.
fn rpm_crossing(
    rig: &RigDescription,
    td: &TopDrive,
    spec: &MapSpec,
    (r0, f0): (f64, f64),
    to: f64,
    w0: f64,
    budget: &Budget,
) -> Result<Option<f64>, ApiError> {
    if to <= 0.0 || (to - r0).abs() <= 1e-12 * r0 {
        return Ok(None);
    }
    let above = |f: f64| f > w0;
    let (mut a, mut fa) = (r0, f0);
    for k in 1..=MARGIN_GRID {
        budget.check()?;
        let b = r0 + (to - r0) * k as f64 / MARGIN_GRID as f64;
        let fb = onset_at(rig, td, b, spec)?;
        if above(fa) != above(fb) {
            let (mut lo, mut hi) = (a, b);
            let flo = above(fa);
            while (hi - lo).abs() > 1e-9 * (to - r0).abs() {
                let m = 0.5 * (lo + hi);
                if above(onset_at(rig, td, m, spec)?) == flo {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            return Ok(Some((0.5 * (lo + hi) - r0).abs()));
        }
        (a, fa) = (b, fb);
    }
    Ok(None)
}

/// The point answer with a controlled top drive (module doc), in the shape of the rigid
/// top's ([`crate::api::point_answer`]).
pub fn point_answer(
    rig: &RigDescription,
    td: &TopDrive,
    op: Operating,
    spec: &MapSpec,
    budget: Budget,
) -> Result<Value, ApiError> {
    let phys = rig.physical(Some(op))?;
    let point = phys.to_dimensionless()?;
    let ss = phys.steady_state()?;
    let p = spec.axial_boundary.linearised(&point)?;
    let groups = rig.top_boundary(td)?;
    let cf = TopDriveCharacteristic::new(&p, &groups)?;
    let qp = cf.quasi_polynomial()?;
    let s = quasi_spectrum(
        &qp,
        &QuasiConfig {
            budget: budget.clone(),
            ..QuasiConfig::default()
        },
    )?;
    budget.check()?;
    let roots: Vec<(f64, f64, f64, f64)> = s
        .roots
        .iter()
        .map(|r| (r.re, r.im, r.residual, cf.axial_fraction(r.lambda(), p.psi)))
        .collect();
    let family = |filter: ModeFilter| {
        if roots.iter().any(|&(re, _, _, chi)| {
            re > 0.0 && filter.accepts(drillstab::characteristic::Mode::Coupled, Some(chi))
        }) {
            Verdict::Unstable
        } else if s.verdict == Verdict::Marginal {
            Verdict::Marginal
        } else if !s.complete {
            // the listed roots do not match the count: a family without a listed unstable
            // root is not known to be stable
            Verdict::Marginal
        } else {
            Verdict::Stable
        }
    };
    // margins to the stick-slip onset with the top drive
    let w0 = ss.weight_on_bit_n;
    let onset = cf.torsional_onset();
    let wc = onset.map(|o| rig.wob_of_psi(o.psi)).transpose()?;
    let (wob_increase_kn, wob_decrease_kn) = match wc {
        Some(w) if w > w0 => (Some((w - w0) / 1e3), None),
        Some(w) => (None, Some((w0 - w) / 1e3)),
        None => (None, None),
    };
    let r0 = op.rpm;
    let f0 = wc.unwrap_or(f64::INFINITY);
    let up = rpm_crossing(
        rig,
        td,
        spec,
        (r0, f0),
        spec.rpm.1.max(2.0 * r0),
        w0,
        &budget,
    )?;
    let down = rpm_crossing(
        rig,
        td,
        spec,
        (r0, f0),
        spec.rpm.0.min(0.5 * r0),
        w0,
        &budget,
    )?;
    let operating = OperatingPoint {
        rpm: r0,
        weight_on_bit_kn: w0 / 1e3,
        rate_of_penetration_m_per_h: phys.feed_velocity_m_per_s * 3600.0,
        verdict: s.verdict,
        dimensionless: point,
        margin: Margin {
            wob_increase_kn,
            wob_decrease_kn,
            rpm_increase: up,
            rpm_decrease: down,
        },
    };
    let listed: Vec<Value> = roots
        .iter()
        .filter(|r| r.1 >= 0.0)
        .take(crate::api::LISTED_ROOTS)
        .map(|&(re, im, residual, chi)| {
            let mode = if chi >= 0.5 { "axial" } else { "torsional" };
            json!({ "re": re, "im": im, "mode": mode, "residual": residual, "axial_fraction": chi })
        })
        .collect();
    Ok(json!({
        "verdict": s.verdict,
        "stick_slip": family(ModeFilter::Torsional),
        "bit_bounce": family(ModeFilter::Axial),
        "unstable_count": s.unstable_count,
        "spectral_abscissa": s.spectral_abscissa.is_finite().then_some(s.spectral_abscissa),
        "roots": listed,
        "operating": operating,
        "friction_weight_kn": rig.friction_weight_n() / 1e3,
        "top_drive": {
            "controller": td_name(rig),
            "onset_wob_kn": wc.map(|w| w / 1e3),
            "onset_frequency_hz": onset
                .map(|o| rig.torsional_frequency().map(|w| o.frequency * w / (2.0 * std::f64::consts::PI)))
                .transpose()?,
            "margins": "to the stick-slip onset with this top drive",
            "notes": s.notes,
        },
    }))
}
