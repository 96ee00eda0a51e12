//! A dimensionless stability chart of the lumped string with a top drive (`drillstab chart`
//! with the top-drive groups): any two of the point's parameters on the axes, the top drive
//! fixed by its groups ([`super::linear::ControllerGroups`]: j, g_p, g_i and Z-torque's γ, z, θ).
//!
//! **Method.** Every cell is counted by the argument principle on the top-drive
//! characteristic D(λ) = P₀ + P₁e^{−λΔτ} ([`TopDriveCharacteristic::quasi_polynomial`],
//! [`quasi_stability`]). Along each column the count changes between two adjacent cells are
//! bisected in y ([`critical_values_with`], to 1e-11 relative): a boundary point. Each point is
//! then checked as a root on the imaginary axis: the spectrum there (floor −10⁻⁴) must hold a
//! root with |Re λ| ≤ 10⁻⁶, whose frequency, lobe and axial fraction label the point. A point
//! without one (a count that changed without a crossing, e.g. a failed count) leaves its two
//! cells `Undetermined` and is counted in `disagreements`. Points of neighbouring columns with
//! the same change of count and nearby y are joined into curves.
//!
//! A rigid top ([`TopBoundary::Rigid`]) is not handled here: the caller uses
//! [`crate::chart::compute_chart`], today's chart. Two crossings between the centres of two
//! adjacent cells of a column cancel in the count and are not seen; refine the grid.

use super::linear::{TopBoundary, TopDriveCharacteristic};
use crate::budget::{Budget, MAX_CHART_CELLS};
use crate::characteristic::Mode;
use crate::chart::curves::{BoundaryCurve, CurvePoint};
use crate::chart::{Axis, CellState, StabilityChart};
use crate::error::{Error, Result};
use crate::params::DimensionlessParams;
use crate::quasi::chart::{CriticalConfig, critical_values_with};
use crate::quasi::roots::{QuasiConfig, quasi_spectrum, quasi_stability};
use crate::spectrum::Verdict;
use rayon::prelude::*;

/// The counts right of 0 on the two sides of a boundary point (before, after in y).
type Change = (Option<usize>, Option<usize>);

/// A boundary point is accepted when the spectrum there has a root this close to the axis.
pub const AXIS_ROOT_TOLERANCE: f64 = 1e-6;

/// The chart of `x` × `y` around `base` with the controlled top `boundary`.
///
/// Refused: a rigid `boundary` (use `compute_chart`), more than [`MAX_CHART_CELLS`] cells,
/// invalid axes or groups.
pub fn top_drive_chart(
    base: &DimensionlessParams,
    boundary: &TopBoundary,
    x: &Axis,
    y: &Axis,
    budget: &Budget,
) -> Result<StabilityChart> {
    let TopBoundary::Controlled(groups) = boundary else {
        return Err(Error::InvalidTopDrive(
            "top_drive_chart needs a controlled top; a rigid top is today's compute_chart".into(),
        ));
    };
    groups.validate()?;
    x.validate()?;
    y.validate()?;
    if x.parameter == y.parameter {
        return Err(Error::InvalidSystem(format!(
            "the two axes must vary different parameters, both are {}",
            x.parameter.name()
        )));
    }
    let (nx, ny) = (x.cells, y.cells);
    if nx * ny > MAX_CHART_CELLS {
        return Err(Error::TooLarge {
            name: "cells".into(),
            value: (nx * ny) as f64,
            estimate: (nx * ny) as f64,
            limit: MAX_CHART_CELLS as f64,
            reason: format!("{nx}x{ny} cells, more than {MAX_CHART_CELLS}"),
        });
    }
    let point = |xv: f64, yv: f64| -> Result<TopDriveCharacteristic> {
        let p = y.parameter.with(&x.parameter.with(base, xv), yv);
        TopDriveCharacteristic::new(&p, boundary)
    };
    let silent = budget.silent();
    let cells: Vec<(Verdict, Option<usize>)> = (0..nx * ny)
        .into_par_iter()
        .map(|k| {
            budget.check()?;
            let (i, j) = (k % nx, k / nx);
            let qp = point(x.centre(i), y.centre(j))?.quasi_polynomial()?;
            quasi_stability(&qp, 1e-9, &silent)
        })
        .collect::<Result<_>>()?;
    let mut states: Vec<CellState> = cells
        .iter()
        .map(|(v, _)| match v {
            Verdict::Stable => CellState::Stable,
            Verdict::Unstable => CellState::Unstable,
            Verdict::Marginal => CellState::Undetermined,
        })
        .collect();
    let counts: Vec<Option<usize>> = cells.iter().map(|(_, c)| *c).collect();
    // per column, every change between adjacent cells, bisected and checked on the axis
    let config = CriticalConfig {
        scan: 2,
        budget: budget.clone(),
        ..CriticalConfig::default()
    };
    type Found = (
        usize,
        usize,
        CurvePoint,
        (Option<usize>, Option<usize>),
        bool,
    );
    let found: Vec<Found> = (0..nx)
        .into_par_iter()
        .flat_map_iter(|i| (0..ny.saturating_sub(1)).map(move |j| (i, j)))
        .filter(|&(i, j)| cells[j * nx + i] != cells[(j + 1) * nx + i])
        .map(|(i, j)| -> Result<Vec<Found>> {
            let xv = x.centre(i);
            let build = |yv: f64| point(xv, yv)?.quasi_polynomial();
            let changes = critical_values_with(
                build,
                y.parameter.name(),
                y.centre(j),
                y.centre(j + 1),
                &config,
            )?;
            changes
                .into_iter()
                .map(|c| {
                    let cf = point(xv, c.value)?;
                    let spectrum = quasi_spectrum(
                        &cf.quasi_polynomial()?,
                        &QuasiConfig {
                            floor: Some(-1e-4),
                            budget: silent.clone(),
                            ..QuasiConfig::default()
                        },
                    )?;
                    let axis_root = spectrum
                        .roots
                        .iter()
                        .map(|r| r.lambda())
                        .filter(|l| l.re.abs() <= AXIS_ROOT_TOLERANCE)
                        .max_by(|a, b| a.im.total_cmp(&b.im));
                    let p = cf.params();
                    let (w, chi) = match axis_root {
                        Some(l) => (l.im.abs(), cf.axial_fraction(l, p.psi)),
                        None => (f64::NAN, f64::NAN),
                    };
                    let up = match (c.before.1, c.after.1) {
                        (Some(a), Some(b)) if b < a => -1.0,
                        _ => 1.0,
                    };
                    let point = CurvePoint {
                        x: xv,
                        y: c.value,
                        frequency: w,
                        lobe: if w.is_finite() {
                            (w * p.delay() / (2.0 * std::f64::consts::PI)).floor() as u32 + 1
                        } else {
                            0
                        },
                        mode: if !chi.is_finite() {
                            Mode::Coupled
                        } else if chi < 0.5 {
                            Mode::Torsional
                        } else {
                            Mode::Axial
                        },
                        axial_fraction: chi.is_finite().then_some(chi),
                        unstable_side: (0.0, up),
                        l1: None,
                        criticality: None,
                    };
                    Ok((i, j, point, (c.before.1, c.after.1), axis_root.is_some()))
                })
                .collect()
        })
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .collect();
    let mut disagreements = 0;
    let mut column_crossings = Vec::new();
    // each open curve with its change of count and the column of its last point
    let mut curves: Vec<(BoundaryCurve, Change, usize)> = Vec::new();
    let mut found = found;
    found.sort_by(|a, b| a.0.cmp(&b.0).then(a.2.y.total_cmp(&b.2.y)));
    let join = 0.15 * (y.hi - y.lo).abs();
    for (i, j, pt, change, on_axis) in found {
        if !on_axis {
            for k in [j * nx + i, (j + 1) * nx + i] {
                if states[k] != CellState::Undetermined {
                    states[k] = CellState::Undetermined;
                    disagreements += 1;
                }
            }
            continue;
        }
        column_crossings.push((pt.x, pt.y, pt.frequency));
        let best = curves
            .iter_mut()
            .filter(|(c, ch, col)| {
                *ch == change
                    && *col + 1 == i
                    && (c.points.last().expect("a curve has points").y - pt.y).abs() <= join
            })
            .min_by(|a, b| {
                let d = |c: &BoundaryCurve| (c.points.last().expect("points").y - pt.y).abs();
                d(&a.0).total_cmp(&d(&b.0))
            });
        match best {
            Some((c, _, col)) => {
                c.points.push(pt);
                *col = i;
            }
            None => curves.push((
                BoundaryCurve {
                    mode: pt.mode,
                    points: vec![pt],
                },
                change,
                i,
            )),
        }
    }
    let curves: Vec<BoundaryCurve> = curves
        .into_iter()
        .map(|(mut c, _, _)| {
            let torsional = c
                .points
                .iter()
                .filter(|p| p.mode == Mode::Torsional)
                .count();
            c.mode = if 2 * torsional >= c.points.len() {
                Mode::Torsional
            } else {
                Mode::Axial
            };
            c
        })
        .collect();
    Ok(StabilityChart {
        base: *base,
        x: *x,
        y: *y,
        states,
        implied: counts.clone(),
        counts,
        disagreements,
        abscissa: None,
        abscissa_disagreements: 0,
        curves,
        column_crossings,
    })
}
