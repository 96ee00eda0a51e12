//! The explorer with a controlled top drive (the rig's `[top_drive]` is not `rigid`): the point
//! answer of [`crate::api`] from the library's [`controlled_point`] (issue 12).
//!
//! - **Map**: [`drillstab::map::rig_map`] keeps the rigid top's shading and curves and adds the
//!   stick-slip onset with the top drive, W_c(RPM) (`top_drive_onset`, the CLI's
//!   `map --controllers` line); the page draws it over the shading.
//! - **Point**: the verdict from the spectrum of the controlled characteristic quasi-polynomial;
//!   stick-slip and bit bounce by the axial fraction χ of the unstable roots (χ < ½
//!   torsional); the margins are to the stick-slip onset with the top drive, in WOB and in RPM.
//! - **Simulation**: the rig's top boundary at its operating point
//!   ([`RigDescription::top_boundary_at_operating`]), the 7-state integrator with the motor.

use crate::api::ApiError;
use drillstab::budget::Budget;
use drillstab::map::{MapSpec, controlled_point};
use drillstab::params::rig::{Operating, RigDescription};
use drillstab::top_drive::TopDrive;
use serde_json::{Value, json};

pub use drillstab::map::{ONSET_LINE_POINTS, controlled_top};

/// The point answer with a controlled top drive (module doc), in the shape of the rigid
/// top's ([`crate::api::point_answer`]) with a `top_drive` entry.
pub fn point_answer(
    rig: &RigDescription,
    td: &TopDrive,
    op: Operating,
    spec: &MapSpec,
    budget: Budget,
) -> Result<Value, ApiError> {
    let c = controlled_point(rig, td, op, spec.rpm, &budget)?;
    let s = &c.spectrum;
    let listed: Vec<Value> = s
        .roots
        .iter()
        .zip(&c.axial_fractions)
        .filter(|(r, _)| r.im >= 0.0)
        .take(crate::api::LISTED_ROOTS)
        .map(|(r, &chi)| {
            let mode = if chi >= 0.5 { "axial" } else { "torsional" };
            json!({ "re": r.re, "im": r.im, "mode": mode, "residual": r.residual, "axial_fraction": chi })
        })
        .collect();
    let hz = rig.torsional_frequency()? / (2.0 * std::f64::consts::PI);
    Ok(json!({
        "verdict": s.verdict,
        "stick_slip": c.stick_slip,
        "bit_bounce": c.bit_bounce,
        "unstable_count": s.unstable_count,
        "spectral_abscissa": s.spectral_abscissa.is_finite().then_some(s.spectral_abscissa),
        "roots": listed,
        "operating": c.operating,
        "friction_weight_kn": rig.friction_weight_n() / 1e3,
        "top_drive": {
            "controller": rig.top_drive.map_or("rigid", |t| t.controller.name()),
            "onset_wob_kn": c.onset_wob_n.map(|w| w / 1e3),
            "onset_frequency_hz": c.onset.map(|o| o.frequency * hz),
            "margins": "to the stick-slip onset with this top drive",
            "notes": s.notes,
        },
    }))
}
