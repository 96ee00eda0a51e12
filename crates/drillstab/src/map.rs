//! The stability chart of a rig in drilling units: RPM × weight on bit (or RPM × rate of
//! penetration), the operating point with its margins, and iso-lines of the other drilling
//! variable.
//!
//! The Ω–Ψ chart of [`crate::chart`] *is* the engineer's RPM–WOB map up to two linear changes
//! of scale (ERRATA §7), with the conversions of [`RigDescription`]:
//!
//! ```text
//! Ω = Ω_rot/ω_T,  RPM = 60·Ω·ω_T/(2π),             ω_T = √(k_T/I)           (rad/s)
//! Ψ = N·a·(W₀ − W_f)/(4πζk_T),  W₀ = W_f + 4πζk_TΨ/(N a)                   (W₀, W_f in N)
//! ROP = V₀·3600 = (W₀ − W_f)·Ω_rot/(2πζsa)·3600 = ΨΩ·7200·ω_T·k_T/(N a² s)  (m/h)
//! W_f = σ a N ℓ  (wear flats: no cutting below it)
//! ```
//!
//! Ψ does not depend on the RPM, so a WOB map is the Ω–Ψ chart; the ROP is proportional to ΨΩ,
//! so an ROP map is the Ω–ΨΩ chart ([`Parameter::PsiOmega`] on the vertical axis). No physical
//! unit enters [`compute_chart`]: the chart is computed dimensionless and only its axes and
//! curve points are rescaled ([`RigMap::display`]).
//!
//! ```no_run
//! use drillstab::map::{MapSpec, rig_map};
//! # fn rig() -> drillstab::params::rig::RigDescription { unimplemented!() }
//! let spec = MapSpec { rpm: (20.0, 200.0), wob_n: (0.0, 150e3), rop_m_per_h: None, cells: (40, 30),
//!     axial_boundary: drillstab::AxialBoundary::ImposedFeed };
//! let m = rig_map(&rig(), &spec, &drillstab::chart::ChartConfig::default()).unwrap();
//! println!("operating point: {:?}", m.operating.map(|o| o.verdict));
//! ```

use crate::boundary::{CrossingConfig, crossings_along};
use crate::chart::{Axis, ChartConfig, StabilityChart, compute_chart};
use crate::error::{Error, Result};
use crate::params::rig::{Operating, RigDescription};
use crate::params::{AxialBoundary, DimensionlessParams, Parameter};
use crate::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};
use crate::top_drive::linear::{Onset, TopDriveCharacteristic};
use crate::top_drive::tune::onset_wob_along_rpm;
use crate::top_drive::{Controller, TopDrive};
use serde::Serialize;

/// What to map: ranges in drilling units and the number of cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSpec {
    /// Rotary speed range (RPM), both ends > 0.
    pub rpm: (f64, f64),
    /// Weight-on-bit range (N). The upper end must exceed the wear-flat weight W_f; the lower
    /// end is raised to W_f (the bit does not cut below it).
    pub wob_n: (f64, f64),
    /// Rate-of-penetration range (m/h, lower end ≥ 0): when given, the vertical axis is the ROP
    /// (Ω–ΨΩ chart) instead of the WOB, and the iso-lines are of WOB.
    pub rop_m_per_h: Option<(f64, f64)>,
    /// Cells (horizontal, vertical), each ≥ 2.
    pub cells: (usize, usize),
    /// The rig's axial boundary: the imposed feed of the paper, or a constant hook load
    /// (weight on bit held), whose linearisation is the feed model at κ = 0 with ν/√(1−κ),
    /// c_A/√(1−κ) ([`AxialBoundary::linearised`]); the operating point's verdict and margins
    /// use it too.
    pub axial_boundary: AxialBoundary,
}

/// The vertical drilling variable of a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Vertical {
    /// Weight on bit (kN in [`RigMap::display`]).
    WeightOnBit,
    /// Rate of penetration (m/h in [`RigMap::display`]).
    RateOfPenetration,
}

/// Distances from the operating point to the nearest boundary crossing in each direction
/// (`None`: no crossing in the searched range).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margin {
    /// Extra weight on bit (kN) to the nearest crossing above.
    pub wob_increase_kn: Option<f64>,
    /// Weight on bit (kN) to take off to the nearest crossing below.
    pub wob_decrease_kn: Option<f64>,
    /// Extra rotary speed (RPM) to the nearest crossing above.
    pub rpm_increase: Option<f64>,
    /// Rotary speed (RPM) to take off to the nearest crossing below.
    pub rpm_decrease: Option<f64>,
}

/// The rig's own operating point on the map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OperatingPoint {
    /// Rotary speed (RPM).
    pub rpm: f64,
    /// Weight on bit W₀ (kN), from the steady state.
    pub weight_on_bit_kn: f64,
    /// Rate of penetration V₀ (m/h).
    pub rate_of_penetration_m_per_h: f64,
    /// Linear stability of the steady state at this point.
    pub verdict: Verdict,
    /// The dimensionless point.
    pub dimensionless: DimensionlessParams,
    /// Margins in WOB and RPM.
    pub margin: Margin,
}

/// An iso-line of the drilling variable not on the axes: ROP (m/h) on a WOB map, WOB (kN) on
/// an ROP map; points in the display units of [`RigMap::display`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IsoLine {
    /// The value held constant (m/h or kN).
    pub value: f64,
    /// Polyline (RPM, kN or m/h), at least two points, inside the map.
    pub points: Vec<(f64, f64)>,
}

/// A computed rig map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigMap {
    /// The chart as computed, dimensionless: Ω horizontally, Ψ or ΨΩ vertically.
    pub chart: StabilityChart,
    /// The same chart rescaled to drilling units: RPM horizontally, WOB (kN) or ROP (m/h)
    /// vertically; cell states and counts unchanged, curve points converted.
    pub display: StabilityChart,
    /// Which drilling variable is vertical.
    pub vertical: Vertical,
    /// The wear-flat weight W_f = σaNℓ (N).
    pub friction_weight_n: f64,
    /// The rig's operating point, when the rig has one.
    pub operating: Option<OperatingPoint>,
    /// ROP iso-lines (WOB map) or WOB iso-lines (ROP map).
    pub iso_lines: Vec<IsoLine>,
    /// With a controlled `[top_drive]` (WOB maps): its stick-slip onset across the map. The
    /// shading and curves stay the rigid top's; the operating point's verdict and margins are
    /// then the controlled system's ([`controlled_point`]: margins to this onset).
    pub top_drive_onset: Option<OnsetLine>,
}

fn check_range(name: &str, (lo, hi): (f64, f64)) -> Result<()> {
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::InvalidRange {
            name: format!("{name} range"),
            lo,
            hi,
            expected: "be finite with LO < HI".into(),
        });
    }
    Ok(())
}

impl MapSpec {
    /// Check the ranges and cells against the rig (the error names the range: `rpm`, `wob`,
    /// `rop`, `cells`).
    pub fn validate(&self, rig: &RigDescription) -> Result<()> {
        check_range("rpm", self.rpm)?;
        if self.rpm.0 <= 0.0 {
            return Err(Error::invalid("rpm", self.rpm.0, "> 0"));
        }
        check_range("wob", self.wob_n)?;
        let w_f = rig.friction_weight_n();
        if self.wob_n.1 <= w_f {
            return Err(Error::InvalidRange {
                name: "wob".into(),
                lo: self.wob_n.0,
                hi: self.wob_n.1,
                expected: format!(
                    "reach above the wear-flat weight W_f = {:.3} kN (no cutting below it; range in N)",
                    w_f / 1e3
                ),
            });
        }
        if let Some(rop) = self.rop_m_per_h {
            check_range("rop", rop)?;
            if rop.0 < 0.0 {
                return Err(Error::invalid("rop", rop.0, ">= 0"));
            }
        }
        for n in [self.cells.0, self.cells.1] {
            if n < 2 {
                return Err(Error::invalid("cells", n as f64, ">= 2 in each direction"));
            }
        }
        Ok(())
    }
}

/// The stability map of `rig` over `spec` (module doc for the unit maps).
pub fn rig_map(rig: &RigDescription, spec: &MapSpec, config: &ChartConfig) -> Result<RigMap> {
    rig.validate()?;
    spec.validate(rig)?;
    let (rpm_lo, rpm_hi) = spec.rpm;
    let w_f = rig.friction_weight_n();
    let wob_hi = spec.wob_n.1;
    let wob_lo = spec.wob_n.0.max(w_f);
    let (nx, ny) = spec.cells;
    // the groups that do not depend on the operating point
    let any_op = Operating {
        rpm: rpm_lo,
        weight_on_bit_n: Some(wob_hi),
        rate_of_penetration_m_per_h: None,
        axial_boundary: None,
    };
    let base = spec
        .axial_boundary
        .linearised(&rig.physical(Some(any_op))?.to_dimensionless()?)?;
    let x = Axis {
        parameter: Parameter::Omega,
        lo: rig.omega_of_rpm(rpm_lo)?,
        hi: rig.omega_of_rpm(rpm_hi)?,
        cells: nx,
    };
    let per = rig.rop_per_psi_omega()?;
    let y = match spec.rop_m_per_h {
        Some((lo, hi)) => Axis {
            parameter: Parameter::PsiOmega,
            lo: lo / per,
            hi: hi / per,
            cells: ny,
        },
        None => Axis {
            parameter: Parameter::Psi,
            lo: rig.psi_of_wob(wob_lo)?,
            hi: rig.psi_of_wob(wob_hi)?,
            cells: ny,
        },
    };
    let chart = compute_chart(&base, x, y, config)?;
    let top = controlled_top(rig)?;
    let operating = match (rig.operating, &top) {
        (Some(op), None) => Some(operating_point_within(
            rig,
            Operating {
                axial_boundary: Some(spec.axial_boundary),
                ..op
            },
            &x,
            &y,
            &config.budget,
        )?),
        (Some(op), Some(td)) => Some(
            controlled_point(
                rig,
                td,
                Operating {
                    axial_boundary: Some(spec.axial_boundary),
                    ..op
                },
                spec.rpm,
                &config.budget,
            )?
            .operating,
        ),
        (None, _) => None,
    };
    let top_drive_onset = match (&top, spec.rop_m_per_h) {
        (Some(td), None) => {
            config.budget.check()?;
            let name = rig.top_drive.map_or("rigid", |t| t.controller.name());
            Some(onset_line(rig, td, name, spec.rpm, spec.axial_boundary)?)
        }
        _ => None,
    };
    let (vertical, display, iso_lines) = match spec.rop_m_per_h {
        None => (
            Vertical::WeightOnBit,
            to_drilling_units(&chart, rig, spec.rpm, (wob_lo / 1e3, wob_hi / 1e3), false)?,
            rop_lines(rig, spec.rpm, (wob_lo, wob_hi)),
        ),
        Some(rop) => (
            Vertical::RateOfPenetration,
            to_drilling_units(&chart, rig, spec.rpm, rop, true)?,
            wob_lines(rig, spec.rpm, rop),
        ),
    };
    Ok(RigMap {
        chart,
        display,
        vertical,
        friction_weight_n: w_f,
        operating,
        iso_lines,
        top_drive_onset,
    })
}

/// Distance from `start` to the nearest crossing along `vary` in each direction.
fn margins(
    base: &DimensionlessParams,
    vary: Parameter,
    start: f64,
    (lo, hi): (f64, f64),
    budget: &crate::budget::Budget,
) -> Result<(Option<f64>, Option<f64>)> {
    let config = CrossingConfig {
        budget: budget.clone(),
        ..CrossingConfig::default()
    };
    // no crossing found (or none searchable) is no margin; a cancellation ends the map
    let first = |to: f64| -> Result<Option<f64>> {
        if (to - start).abs() <= 1e-12 * start.abs().max(1.0) {
            return Ok(None);
        }
        match crossings_along(base, vary, start, to, &config) {
            Ok(c) => Ok(c.transitions.first().map(|t| t.value)),
            Err(Error::Cancelled) => Err(Error::Cancelled),
            Err(_) => Ok(None),
        }
    };
    Ok((first(hi)?, first(lo)?))
}

/// The operating point `op` of `rig`: its verdict, and its margins searched over the map's
/// range (widened to half and twice the point's own Ω and Ψ).
pub fn operating_point(
    rig: &RigDescription,
    op: Operating,
    x: &Axis,
    y: &Axis,
) -> Result<OperatingPoint> {
    operating_point_within(rig, op, x, y, &crate::budget::Budget::unlimited())
}

/// [`operating_point`] with a budget (cancellation) for its margin searches.
pub fn operating_point_within(
    rig: &RigDescription,
    op: Operating,
    x: &Axis,
    y: &Axis,
    budget: &crate::budget::Budget,
) -> Result<OperatingPoint> {
    let phys = rig.physical(Some(op))?;
    let point = phys.to_dimensionless()?;
    let ss = phys.steady_state()?;
    // the linear analysis of the rig's axial boundary (Ψ and Ω, the map's axes, unchanged)
    let p = op.axial_boundary.unwrap_or_default().linearised(&point)?;
    let verdict = drill_string_spectrum(&p, &SpectrumConfig::default())?.verdict;
    let (psi_up, psi_down) = margins(
        &p,
        Parameter::Psi,
        p.psi,
        (y.lo.max(0.0), y.hi.max(p.psi * 2.0)),
        budget,
    )?;
    let (om_up, om_down) = margins(
        &p,
        Parameter::Omega,
        p.omega,
        (x.lo.min(p.omega * 0.5), x.hi.max(p.omega * 2.0)),
        budget,
    )?;
    let wob = |psi: f64| rig.wob_of_psi(psi).map(|w| w / 1e3);
    let rpm = |om: f64| rig.rpm_of_omega(om);
    let w0 = ss.weight_on_bit_n / 1e3;
    let r0 = op.rpm;
    Ok(OperatingPoint {
        rpm: r0,
        weight_on_bit_kn: w0,
        rate_of_penetration_m_per_h: phys.feed_velocity_m_per_s * 3600.0,
        verdict,
        dimensionless: point,
        margin: Margin {
            wob_increase_kn: psi_up.map(|v| wob(v).map(|w| w - w0)).transpose()?,
            wob_decrease_kn: psi_down.map(|v| wob(v).map(|w| w0 - w)).transpose()?,
            rpm_increase: om_up.map(|v| rpm(v).map(|r| r - r0)).transpose()?,
            rpm_decrease: om_down.map(|v| rpm(v).map(|r| r0 - r)).transpose()?,
        },
    })
}

/// The chart re-scaled to RPM and kN, or RPM and m/h when `rop` (both maps are linear).
fn to_drilling_units(
    c: &StabilityChart,
    rig: &RigDescription,
    (rpm_lo, rpm_hi): (f64, f64),
    (y_lo, y_hi): (f64, f64),
    rop: bool,
) -> Result<StabilityChart> {
    let mut d = c.clone();
    d.x = Axis {
        lo: rpm_lo,
        hi: rpm_hi,
        ..c.x
    };
    d.y = Axis {
        lo: y_lo,
        hi: y_hi,
        ..c.y
    };
    let per = rig.rop_per_psi_omega()?;
    for curve in &mut d.curves {
        for p in &mut curve.points {
            p.x = rig.rpm_of_omega(p.x)?;
            p.y = if rop {
                p.y * per
            } else {
                rig.wob_of_psi(p.y)? / 1e3
            };
        }
    }
    Ok(d)
}

/// ROP iso-lines W = W_f + ROP·2πζsa/Ω_rot (W in kN on the display), for round values
/// spanning the map.
fn rop_lines(
    rig: &RigDescription,
    (rpm_lo, rpm_hi): (f64, f64),
    (wob_lo, wob_hi): (f64, f64),
) -> Vec<IsoLine> {
    let top = rig.rop_m_per_h(rpm_hi, wob_hi);
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0]
        .into_iter()
        .find(|s| top / s <= 8.0)
        .unwrap_or(500.0);
    let per = rig.rop_m_per_h(1.0, rig.friction_weight_n() + 1.0); // m/h per RPM per N
    (1..=8)
        .map(|k| k as f64 * step)
        .filter(|r| *r < top)
        .map(|rop| {
            let points: Vec<(f64, f64)> = (0..=100)
                .map(|i| rpm_lo + (rpm_hi - rpm_lo) * i as f64 / 100.0)
                .map(|rpm| (rpm, (rig.friction_weight_n() + rop / (per * rpm)) / 1e3))
                .filter(|&(_, w)| w * 1e3 <= wob_hi && w * 1e3 >= wob_lo)
                .collect();
            IsoLine { value: rop, points }
        })
        .filter(|l| l.points.len() >= 2)
        .collect()
}

/// Weight-on-bit iso-lines in the RPM–ROP plane: ROP = (W − W_f)Ω_rot/(2πζsa), straight lines
/// through the origin (value in kN).
fn wob_lines(
    rig: &RigDescription,
    (rpm_lo, rpm_hi): (f64, f64),
    (rop_lo, rop_hi): (f64, f64),
) -> Vec<IsoLine> {
    let w_f = rig.friction_weight_n();
    // the heaviest weight whose line still enters the box (at the lowest speed)
    let per_newton = rig.rop_m_per_h(rpm_lo, w_f + 1.0);
    let w_top = w_f + rop_hi / per_newton.max(f64::MIN_POSITIVE);
    let span = w_top / 1e3;
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0]
        .into_iter()
        .find(|s| span / s <= 8.0)
        .unwrap_or(1000.0);
    (1..=8)
        .map(|k| k as f64 * step)
        .filter(|w_kn| w_kn * 1e3 > w_f)
        .map(|w_kn| {
            let points: Vec<(f64, f64)> = (0..=100)
                .map(|i| rpm_lo + (rpm_hi - rpm_lo) * i as f64 / 100.0)
                .map(|rpm| (rpm, rig.rop_m_per_h(rpm, w_kn * 1e3)))
                .filter(|&(_, r)| r >= rop_lo && r <= rop_hi)
                .collect();
            IsoLine {
                value: w_kn,
                points,
            }
        })
        .filter(|l| l.points.len() >= 2)
        .collect()
}

/// The nonlinear envelope of a rig over the map's cells ([`crate::envelope`]): the runs use
/// the rig's point (not its linearisation), with its wear-flat forces W_f, T_f, and the linear
/// chart of the rig's axial boundary for the verdicts. `cfg.axial_boundary`, `cfg.friction_*`
/// and `cfg.top_drive` are taken from the rig and `spec` (the rig's `[top_drive]`: its
/// groups on the lumped string, the torque limit in units of the cutting torque at the
/// reference point); the cells are in the order of [`RigMap::chart`].
pub fn rig_envelope(
    rig: &RigDescription,
    spec: &MapSpec,
    chart: &ChartConfig,
    cfg: &crate::envelope::EnvelopeConfig,
) -> Result<(RigMap, crate::envelope::EnvelopeChart)> {
    crate::envelope::check_cells(spec.cells.0 * spec.cells.1)?;
    let m = rig_map(rig, spec, chart)?;
    let any_op = Operating {
        rpm: spec.rpm.0,
        weight_on_bit_n: Some(spec.wob_n.1),
        rate_of_penetration_m_per_h: None,
        axial_boundary: None,
    };
    let phys = rig.physical(Some(any_op))?;
    let base = phys.to_dimensionless()?;
    let ss = phys.steady_state()?;
    let cfg = crate::envelope::EnvelopeConfig {
        axial_boundary: spec.axial_boundary,
        friction_ratios: (
            ss.friction_weight_n / ss.cutting_weight_n,
            ss.friction_torque_n_m / ss.cutting_torque_n_m,
        ),
        friction_psi: base.psi,
        top_drive: {
            let l = rig.lumped()?;
            rig.top_drive(None)?.groups_at(
                l.torsional_stiffness_n_m_per_rad,
                l.inertia_kg_m2,
                ss.cutting_torque_n_m,
            )?
        },
        ..cfg.clone()
    };
    // the map's own chart is the linear chart of the envelope's cells (same axes, the
    // linearisation of the rig's axial boundary)
    let e = crate::envelope::envelope_over(&base, m.chart.clone(), &cfg)?;
    Ok((m, e))
}

// ---- a controlled top drive on the map (issue 12) ----------------------------------------

/// Points of a top drive's onset line across the map's RPM range.
pub const ONSET_LINE_POINTS: usize = 121;

/// Grid of the RPM-margin search (before bisection) over the searched range.
const MARGIN_GRID: usize = 48;

/// A top drive's stick-slip onset across the map (the CLI's `map --controllers` line, the JSON
/// `controllers` entries): the torsional crossing's weight on bit at each RPM with the
/// controlled characteristic ([`crate::top_drive::tune::onset_wob_along_rpm`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OnsetLine {
    /// The tuning's name.
    pub controller: String,
    /// The top drive (gains resolved).
    pub top_drive: TopDrive,
    /// RPMs of the line.
    pub rpm: Vec<f64>,
    /// Critical WOB (kN) at each RPM, `None` without a torsional crossing.
    pub wob_kn: Vec<Option<f64>>,
    /// The rig's operating RPM, if it has one.
    pub operating_rpm: Option<f64>,
    /// The onset at the operating RPM (kN).
    pub operating_wob_kn: Option<f64>,
}

/// The rig's top drive when it is controlled (`None`: rigid or no `[top_drive]`).
pub fn controlled_top(rig: &RigDescription) -> Result<Option<TopDrive>> {
    if rig.top_drive.is_none() {
        return Ok(None);
    }
    let td = rig.top_drive(None)?;
    Ok((!matches!(td.controller, Controller::Rigid)).then_some(td))
}

/// The onset line of `td` (named `controller`) on `rig` at [`ONSET_LINE_POINTS`] RPMs of
/// `rpm`, and at the operating RPM.
pub fn onset_line(
    rig: &RigDescription,
    td: &TopDrive,
    controller: &str,
    rpm: (f64, f64),
    boundary: AxialBoundary,
) -> Result<OnsetLine> {
    let (lo, hi) = rpm;
    let n = ONSET_LINE_POINTS - 1;
    let rpms: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    let wob = onset_wob_along_rpm(rig, td, &rpms, boundary)?;
    let operating_rpm = rig.operating.map(|o| o.rpm);
    let operating_wob_kn = match operating_rpm {
        Some(r) => onset_wob_along_rpm(rig, td, &[r], boundary)?[0].map(|w| w / 1e3),
        None => None,
    };
    Ok(OnsetLine {
        controller: controller.to_string(),
        top_drive: *td,
        rpm: rpms,
        wob_kn: wob.iter().map(|w| w.map(|w| w / 1e3)).collect(),
        operating_rpm,
        operating_wob_kn,
    })
}

/// The operating point with a controlled top drive: the verdict from the spectrum of the
/// controlled characteristic quasi-polynomial (roots and the argument-principle count), and
/// the margins **to the stick-slip onset with the top drive**: in WOB the torsional onset at
/// the operating RPM ([`TopDriveCharacteristic::torsional_onset`]), in RPM the nearest RPM at
/// which the onset W_c(RPM) passes through the operating weight (a grid of 48 steps over the
/// map's range widened to half and twice the RPM, then bisection to 1e-9 of it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlledPoint {
    /// The point, its verdict and the margins to the onset.
    pub operating: OperatingPoint,
    /// The spectrum of the controlled characteristic at the point.
    #[serde(skip)]
    pub spectrum: crate::quasi::roots::QuasiSpectrum,
    /// The axial fraction χ of each root of `spectrum.roots` (χ < ½ torsional-type).
    pub axial_fractions: Vec<f64>,
    /// The torsional (stick-slip) family's verdict.
    pub stick_slip: Verdict,
    /// The axial (bit-bounce) family's verdict.
    pub bit_bounce: Verdict,
    /// The stick-slip onset at the operating RPM.
    pub onset: Option<Onset>,
    /// Its weight on bit (N).
    pub onset_wob_n: Option<f64>,
}

/// The onset W_c(rpm) (N) at one RPM, `+∞` without a torsional crossing.
fn onset_at(rig: &RigDescription, td: &TopDrive, rpm: f64, b: AxialBoundary) -> Result<f64> {
    Ok(onset_wob_along_rpm(rig, td, &[rpm], b)?[0].unwrap_or(f64::INFINITY))
}

/// |RPM − r0| of the nearest sign change of W_c(RPM) − W₀ between `r0` and `to`.
fn rpm_crossing(
    rig: &RigDescription,
    td: &TopDrive,
    b: AxialBoundary,
    (r0, f0): (f64, f64),
    to: f64,
    w0: f64,
    budget: &crate::budget::Budget,
) -> Result<Option<f64>> {
    if to <= 0.0 || (to - r0).abs() <= 1e-12 * r0 {
        return Ok(None);
    }
    let above = |f: f64| f > w0;
    let (mut a, mut fa) = (r0, f0);
    for k in 1..=MARGIN_GRID {
        budget.check()?;
        let x = r0 + (to - r0) * k as f64 / MARGIN_GRID as f64;
        let fx = onset_at(rig, td, x, b)?;
        if above(fa) != above(fx) {
            let (mut lo, mut hi) = (a, x);
            let side = above(fa);
            while (hi - lo).abs() > 1e-9 * (to - r0).abs() {
                let m = 0.5 * (lo + hi);
                if above(onset_at(rig, td, m, b)?) == side {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            return Ok(Some((0.5 * (lo + hi) - r0).abs()));
        }
        (a, fa) = (x, fx);
    }
    Ok(None)
}

/// [`ControlledPoint`] of `op` on `rig` with the top drive `td`, margins searched over `rpm`
/// (widened to half and twice the point's RPM).
pub fn controlled_point(
    rig: &RigDescription,
    td: &TopDrive,
    op: Operating,
    rpm: (f64, f64),
    budget: &crate::budget::Budget,
) -> Result<ControlledPoint> {
    use crate::boundary::ModeFilter;
    use crate::characteristic::Mode;
    let boundary = op.axial_boundary.unwrap_or_default();
    let phys = rig.physical(Some(op))?;
    let point = phys.to_dimensionless()?;
    let ss = phys.steady_state()?;
    let p = boundary.linearised(&point)?;
    let cf = TopDriveCharacteristic::new(&p, &rig.top_boundary(td)?)?;
    let qp = cf.quasi_polynomial()?;
    let s = crate::quasi::roots::quasi_spectrum(
        &qp,
        &crate::quasi::roots::QuasiConfig {
            budget: budget.clone(),
            ..crate::quasi::roots::QuasiConfig::default()
        },
    )?;
    budget.check()?;
    let chi: Vec<f64> = s
        .roots
        .iter()
        .map(|r| cf.axial_fraction(r.lambda(), p.psi))
        .collect();
    let family = |filter: ModeFilter| {
        if s.roots
            .iter()
            .zip(&chi)
            .any(|(r, &x)| r.re > 0.0 && filter.accepts(Mode::Coupled, Some(x)))
        {
            Verdict::Unstable
        } else if s.verdict == Verdict::Marginal || !s.complete {
            // on the axis, or the listed roots do not match the count: not known stable
            Verdict::Marginal
        } else {
            Verdict::Stable
        }
    };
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
    let up = rpm_crossing(rig, td, boundary, (r0, f0), rpm.1.max(2.0 * r0), w0, budget)?;
    let down = rpm_crossing(rig, td, boundary, (r0, f0), rpm.0.min(0.5 * r0), w0, budget)?;
    Ok(ControlledPoint {
        operating: OperatingPoint {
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
        },
        stick_slip: family(ModeFilter::Torsional),
        bit_bounce: family(ModeFilter::Axial),
        axial_fractions: chi,
        spectrum: s,
        onset,
        onset_wob_n: wc,
    })
}
