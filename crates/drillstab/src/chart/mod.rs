//! Stability charts in any plane of two of the six parameters: a grid of verdicts and counts,
//! the boundary curves, and the check that the two agree.
//!
//! For each column x_i of cell centres, [`crate::boundary::crossings_along`] finds every
//! crossing along y; the count at the column's first cell (argument principle) plus ±2 per
//! crossing gives the count *implied by the curves* in every cell of the column. Each cell is
//! also counted on its own by the argument principle. A disagreement is recomputed with finer
//! crossing settings; if it persists the cell is [`CellState::Undetermined`] and counted in
//! [`StabilityChart::disagreements`]. Curves are traced by continuation from the column
//! crossings ([`curves`]).

pub mod curves;
pub mod figures;

use crate::boundary::{CrossingConfig, crossings_along};
use crate::budget::{BYTES_PER_CELL, Budget, MAX_AXIS_CELLS, MAX_CHART_CELLS, MAX_CHART_WORK};
use crate::characteristic::CharacteristicFunction;
use crate::characteristic::{DrillStringCharacteristic, Mode};
use crate::error::{Error, Result};
use crate::params::{DimensionlessParams, Parameter};
use crate::spectrum::{
    SpectrumConfig, WORK_MARGIN, check_count_work, count_roots_right_of_within,
    drill_string_spectrum,
};
pub use curves::{BoundaryCurve, CurvePoint};
use rayon::prelude::*;
use serde::Serialize;

/// One chart axis: a parameter, its range and the number of cells.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Axis {
    /// The parameter on this axis.
    pub parameter: Parameter,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Number of cells.
    pub cells: usize,
}

impl Axis {
    /// Check the range: finite, lo < hi, 2 ≤ cells ≤ [`MAX_AXIS_CELLS`].
    pub fn validate(&self) -> Result<()> {
        let name = self.parameter.name();
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo < self.hi) {
            return Err(Error::invalid(
                &format!("{name} range"),
                self.hi,
                &format!("finite and above the lower end {}", self.lo),
            ));
        }
        if self.cells < 2 {
            return Err(Error::invalid(
                &format!("{name} cells"),
                self.cells as f64,
                ">= 2",
            ));
        }
        if self.cells > MAX_AXIS_CELLS {
            return Err(Error::invalid(
                &format!("{name} cells"),
                self.cells as f64,
                &format!("<= {MAX_AXIS_CELLS} per axis"),
            ));
        }
        Ok(())
    }
    /// Value at normalised coordinate s ∈ [0, 1].
    pub fn value(&self, s: f64) -> f64 {
        self.lo + s * (self.hi - self.lo)
    }
    /// d value / d s.
    pub fn derivative(&self, _s: f64) -> f64 {
        self.hi - self.lo
    }
    /// Normalised coordinate of a value.
    pub fn coordinate(&self, v: f64) -> f64 {
        (v - self.lo) / (self.hi - self.lo)
    }
    /// Centre of cell i.
    pub fn centre(&self, i: usize) -> f64 {
        self.value((i as f64 + 0.5) / self.cells as f64)
    }
}

/// Tuning of [`compute_chart`].
#[derive(Debug, Clone, PartialEq)]
pub struct ChartConfig {
    /// Settings of the column crossing search.
    pub crossing: CrossingConfig,
    /// Count every cell on its own and compare with the curves (default true).
    pub verify_cells: bool,
    /// Trace continuous boundary curves (default true).
    pub curves: bool,
    /// Largest continuation step, in normalised chart units (default 0.01).
    pub curve_step: f64,
    /// Compute the spectral abscissa of every cell, a colour field (default false: it costs
    /// one full spectrum per cell).
    pub abscissa: bool,
    /// Cancellation and progress (default: unlimited); it replaces `crossing.budget`. One
    /// progress unit per cell count, abscissa cell and curve seed, 200 per column.
    pub budget: Budget,
}

impl Default for ChartConfig {
    fn default() -> Self {
        Self {
            crossing: CrossingConfig {
                check_counts: false,
                ..CrossingConfig::default()
            },
            verify_cells: true,
            curves: true,
            curve_step: 0.01,
            abscissa: false,
            budget: Budget::unlimited(),
        }
    }
}

/// Verdict of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CellState {
    /// No root with Re λ > 0.
    Stable,
    /// At least one.
    Unstable,
    /// The grid count and the curves disagree even with finer settings, or the count failed.
    Undetermined,
}

/// A computed chart.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityChart {
    /// The fixed parameters.
    pub base: DimensionlessParams,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Cell states, row-major from the bottom row: index j·x.cells + i.
    pub states: Vec<CellState>,
    /// Unstable roots per cell (the cell's own count when verified, else implied).
    pub counts: Vec<Option<usize>>,
    /// Unstable roots implied by the column crossings.
    pub implied: Vec<Option<usize>>,
    /// Cells where the grid and the curves disagreed after the retry.
    pub disagreements: usize,
    /// Spectral abscissa per cell (when asked for; `None` in a cell where it failed).
    pub abscissa: Option<Vec<Option<f64>>>,
    /// Cells whose spectral verdict (rightmost root) contradicts the cell state.
    pub abscissa_disagreements: usize,
    /// Boundary curves.
    pub curves: Vec<BoundaryCurve>,
    /// Crossing points found on the column lines (x, y, ω).
    pub column_crossings: Vec<(f64, f64, f64)>,
}

/// Progress units of one column's crossing search (about 200 cell counts' work at the
/// paper's points).
const COLUMN_UNITS: usize = 200;

/// One column's implied counts and its crossing points (x, y, ω).
type Column = (Vec<Option<usize>>, Vec<(f64, f64, f64)>);

/// Compute a chart of `x` × `y` with the other parameters of `base`.
///
/// Limits, checked before the work starts ([`crate::budget`]): at most [`MAX_AXIS_CELLS`] per
/// axis and [`MAX_CHART_CELLS`] in all; the count at every corner within
/// [`crate::budget::MAX_COUNTED_ROOTS`] ([`check_count_work`]), and all the cell counts
/// together within [`MAX_CHART_WORK`]. A column whose crossing search
/// is refused for its size leaves its cells undetermined.
pub fn compute_chart(
    base: &DimensionlessParams,
    x: Axis,
    y: Axis,
    config: &ChartConfig,
) -> Result<StabilityChart> {
    x.validate()?;
    y.validate()?;
    let cells = x.cells as f64 * y.cells as f64;
    if cells > MAX_CHART_CELLS as f64 {
        let side = (MAX_CHART_CELLS as f64).sqrt() as usize;
        return Err(Error::TooLarge {
            name: "cells".into(),
            value: cells,
            estimate: cells * BYTES_PER_CELL as f64,
            limit: MAX_CHART_CELLS as f64,
            reason: format!(
                "a chart of {} x {} cells needs about {:.1e} bytes for its cells and outputs, more than the {MAX_CHART_CELLS} cells allowed; use fewer cells (e.g. {side} x {side})",
                x.cells,
                y.cells,
                cells * BYTES_PER_CELL as f64
            ),
        });
    }
    if x.parameter == Parameter::PsiOmega {
        return Err(Error::InvalidSystem(
            "psi_omega (∝ ROP) can only be the vertical axis".into(),
        ));
    }
    if x.parameter == y.parameter {
        return Err(Error::InvalidSystem(format!(
            "both axes vary {}",
            x.parameter.name()
        )));
    }
    // every corner must be a valid point
    for xv in [x.lo, x.hi] {
        for yv in [y.lo, y.hi] {
            y.parameter
                .with(&x.parameter.with(base, xv), yv)
                .validate()?;
        }
    }
    for xv in [x.lo, x.hi] {
        for yv in [y.lo, y.hi] {
            check_count_work(&y.parameter.with(&x.parameter.with(base, xv), yv))?;
        }
    }
    // Every cell is counted: the mean long-delay work estimate over the cells, by the
    // trapezoidal rule on up to 24 × 24 of the cell centres, the first and last included
    // (the estimate varies smoothly, like the delay 1/Ω and the axial frequency 1/ν).
    let picks = |axis: &Axis| -> Vec<(f64, f64)> {
        let n = axis.cells.min(24);
        (0..n)
            .map(|k| {
                let i = (k * (axis.cells - 1)) as f64 / (n - 1) as f64;
                let w = if k == 0 || k == n - 1 { 0.5 } else { 1.0 } / (n - 1) as f64;
                (axis.centre(i.round() as usize), w)
            })
            .collect()
    };
    let mut per_cell = 0.0;
    for (xv, wx) in picks(&x) {
        for &(yv, wy) in &picks(&y) {
            let p = y.parameter.with(&x.parameter.with(base, xv), yv);
            per_cell +=
                wx * wy * DrillStringCharacteristic::new(&p)?.long_delay_estimate(0.0, WORK_MARGIN);
        }
    }
    let work = cells * per_cell.max(1.0);
    if config.verify_cells && work > MAX_CHART_WORK {
        return Err(Error::TooLarge {
            name: "cells".into(),
            value: cells,
            estimate: work,
            limit: MAX_CHART_WORK,
            reason: format!(
                "counting every cell of a {} x {} chart takes about {work:.1e} roots' work ({per_cell:.1e} per cell on average, long-delay estimate), more than the {MAX_CHART_WORK:.0e} allowed; use fewer cells or a range with a shorter delay (higher omega) or higher nu",
                x.cells, y.cells
            ),
        });
    }
    let budget = &config.budget;
    let inner = budget.silent();
    let crossing = CrossingConfig {
        budget: inner.clone(),
        ..config.crossing.clone()
    };
    let at = |i: usize, j: usize| {
        y.parameter
            .with(&x.parameter.with(base, x.centre(i)), y.centre(j))
    };
    // A cell's own count; a failed count is `None`, a cancelled one an error.
    let count = |p: &DimensionlessParams| -> Result<Option<usize>> {
        let cf = DrillStringCharacteristic::new(p)?;
        match count_roots_right_of_within(&cf, 0.0, &inner) {
            Err(Error::Cancelled) => Err(Error::Cancelled),
            r => Ok(r.ok().map(|c| c.count)),
        }
    };
    let column = |i: usize, cfg: &CrossingConfig| -> Result<Column> {
        let bottom = at(i, 0);
        let start = count(&bottom)?;
        let line = crossings_along(
            &bottom,
            y.parameter,
            y.centre(0),
            y.centre(y.cells - 1),
            cfg,
        );
        let line = match line {
            Ok(line) => line,
            Err(Error::Cancelled) => return Err(Error::Cancelled),
            Err(_) => return Ok((vec![None; y.cells], Vec::new())),
        };
        let mut implied = Vec::with_capacity(y.cells);
        let mut k = 0;
        let mut c = start.map(|c| c as i64);
        for j in 0..y.cells {
            let yj = y.centre(j);
            while k < line.transitions.len() && line.transitions[k].value < yj {
                let step =
                    if line.transitions[k].direction == crate::boundary::Direction::Destabilizing {
                        2
                    } else {
                        -2
                    };
                c = c.map(|c| c + step);
                k += 1;
            }
            implied.push(c.and_then(|c| usize::try_from(c).ok()));
        }
        let pts = line
            .transitions
            .iter()
            .map(|t| (x.centre(i), t.value, t.frequency))
            .collect();
        Ok((implied, pts))
    };
    let n_cells = x.cells * y.cells;
    budget.plan(x.cells * COLUMN_UNITS);
    if config.verify_cells {
        budget.plan(n_cells);
    }
    if config.abscissa {
        budget.plan(n_cells);
    }
    let columns: Vec<_> = (0..x.cells)
        .into_par_iter()
        .map(|i| {
            let c = column(i, &crossing)?;
            budget.finish(COLUMN_UNITS)?;
            Ok(c)
        })
        .collect::<Result<_>>()?;
    let mut implied = vec![None; x.cells * y.cells];
    let mut column_crossings = Vec::new();
    for (i, (col, pts)) in columns.into_iter().enumerate() {
        for (j, c) in col.into_iter().enumerate() {
            implied[j * x.cells + i] = c;
        }
        column_crossings.extend(pts);
    }
    let own: Vec<Option<usize>> = if config.verify_cells {
        (0..n_cells)
            .into_par_iter()
            .map(|k| {
                let c = count(&at(k % x.cells, k / x.cells))?;
                budget.finish(1)?;
                Ok(c)
            })
            .collect::<Result<_>>()?
    } else {
        implied.clone()
    };
    // Retry disagreeing columns with finer crossing settings.
    let finer = CrossingConfig {
        parameter_cells: crossing.parameter_cells * 4,
        phase_step: 0.5 * crossing.phase_step,
        ..crossing.clone()
    };
    let bad_columns: Vec<usize> = (0..x.cells)
        .filter(|&i| (0..y.cells).any(|j| own[j * x.cells + i] != implied[j * x.cells + i]))
        .collect();
    for i in bad_columns {
        let (col, _) = column(i, &finer)?;
        for (j, c) in col.into_iter().enumerate() {
            implied[j * x.cells + i] = c;
        }
    }
    let mut disagreements = 0;
    let states: Vec<CellState> = own
        .iter()
        .zip(&implied)
        .map(|(o, m)| match (o, m) {
            (Some(a), Some(b)) if a == b => {
                if *a == 0 {
                    CellState::Stable
                } else {
                    CellState::Unstable
                }
            }
            _ => {
                disagreements += 1;
                CellState::Undetermined
            }
        })
        .collect();
    let spectrum_config = SpectrumConfig {
        budget: inner.clone(),
        ..SpectrumConfig::default()
    };
    let abscissa: Option<Vec<Option<f64>>> = if config.abscissa {
        let cells = (0..n_cells)
            .into_par_iter()
            .map(|k| {
                let s = match drill_string_spectrum(&at(k % x.cells, k / x.cells), &spectrum_config)
                {
                    Err(Error::Cancelled) => return Err(Error::Cancelled),
                    r => r.ok(),
                };
                budget.finish(1)?;
                Ok(s.and_then(|s| {
                    (s.complete && s.spectral_abscissa.is_finite()).then_some(s.spectral_abscissa)
                }))
            })
            .collect::<Result<_>>()?;
        Some(cells)
    } else {
        None
    };
    let abscissa_disagreements = abscissa.as_ref().map_or(0, |a| {
        a.iter()
            .zip(&states)
            .filter(|(a, s)| match (a, s) {
                (Some(v), CellState::Stable) => *v >= 0.0,
                (Some(v), CellState::Unstable) => *v <= 0.0,
                (None, _) => true,
                _ => false,
            })
            .count()
    });
    let curves = if config.curves {
        trace_curves(base, &x, &y, &column_crossings, config.curve_step, budget)?
    } else {
        Vec::new()
    };
    Ok(StabilityChart {
        base: *base,
        x,
        y,
        states,
        counts: own,
        implied,
        disagreements,
        abscissa,
        abscissa_disagreements,
        curves,
        column_crossings,
    })
}

/// Trace a curve from every column crossing not already on a traced curve.
fn trace_curves(
    base: &DimensionlessParams,
    x: &Axis,
    y: &Axis,
    seeds: &[(f64, f64, f64)],
    step: f64,
    budget: &Budget,
) -> Result<Vec<BoundaryCurve>> {
    budget.plan(seeds.len());
    let tracer = curves::Tracer { base, x, y };
    let mut out: Vec<BoundaryCurve> = Vec::new();
    let near = |c: &BoundaryCurve, sx: f64, sy: f64, sw: f64| {
        c.points.windows(2).any(|w| {
            let (ax, ay) = (x.coordinate(w[0].x), y.coordinate(w[0].y));
            let (bx, by) = (x.coordinate(w[1].x), y.coordinate(w[1].y));
            let (px, py) = (x.coordinate(sx), y.coordinate(sy));
            let (dx, dy) = (bx - ax, by - ay);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((px - ax) * dx + (py - ay) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (qx, qy) = (ax + t * dx, ay + t * dy);
            let wq = w[0].frequency + t * (w[1].frequency - w[0].frequency);
            ((px - qx).powi(2) + (py - qy).powi(2)).sqrt() < 0.25 / x.cells.max(y.cells) as f64
                && (wq - sw).abs() <= 0.02 * sw.max(1e-3)
        })
    };
    for &(sx, sy, sw) in seeds {
        budget.finish(1)?;
        if out.iter().any(|c| near(c, sx, sy, sw)) {
            continue;
        }
        let start = [x.coordinate(sx), y.coordinate(sy), sw.ln()];
        let points = tracer.trace(start, step);
        if points.len() < 2 {
            continue;
        }
        let axial = points
            .iter()
            .filter(|p| crate::boundary::ModeFilter::Axial.accepts(p.mode, p.axial_fraction))
            .count();
        let mode = if 2 * axial >= points.len() {
            Mode::Axial
        } else {
            Mode::Torsional
        };
        out.push(BoundaryCurve { points, mode });
    }
    Ok(out)
}
