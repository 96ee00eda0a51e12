//! Stability charts and critical values of a [`QuasiTemplate`] over its named parameters.
//!
//! Each cell is classified by [`quasi_stability`]: the essential abscissa, then the
//! argument-principle count right of 0 (the count, not a root list, as the lumped charts
//! do). A critical value along one parameter is a change of that classification between
//! neighbours of a scan, bisected to [`CriticalConfig::tolerance`].
//!
//! Limits, checked before work: at most [`MAX_CHART_CELLS`] cells and
//! [`MAX_QUASI_CHART_EVALUATIONS`] estimated evaluations of D (the worst corner's count work
//! times the cells); the cells run in parallel (rayon).

use super::QuasiPolynomial;
use super::count::count_work;
use super::roots::quasi_stability;
use super::template::QuasiTemplate;
use crate::budget::{Budget, MAX_AXIS_CELLS, MAX_CHART_CELLS};
use crate::error::{Error, Result};
use crate::spectrum::Verdict;
use rayon::prelude::*;
use serde::Serialize;

/// Most estimated evaluations of D in one chart (about 0.1 µs each in a release build:
/// a minute on 2 cores at the limit).
pub const MAX_QUASI_CHART_EVALUATIONS: f64 = 1e9;

/// One axis: a named parameter from `lo` to `hi` in `cells` cells (values at cell centres).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuasiAxis {
    /// The parameter.
    pub name: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Number of cells.
    pub cells: usize,
}

impl QuasiAxis {
    /// The value at the centre of cell `i`.
    pub fn value(&self, i: usize) -> f64 {
        self.lo + (i as f64 + 0.5) * (self.hi - self.lo) / self.cells as f64
    }
    fn check(&self, t: &QuasiTemplate) -> Result<()> {
        if t.parameter(&self.name).is_none() {
            t.with(&self.name, 0.0)?;
        }
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo < self.hi) {
            return Err(Error::InvalidRange {
                name: self.name.clone(),
                lo: self.lo,
                hi: self.hi,
                expected: "be finite with LO < HI".into(),
            });
        }
        if self.cells == 0 || self.cells > MAX_AXIS_CELLS {
            return Err(Error::invalid(
                &format!("{} cells", self.name),
                self.cells as f64,
                &format!("in 1..={MAX_AXIS_CELLS}"),
            ));
        }
        Ok(())
    }
}

/// A chart: `states[j * x.cells + i]` is cell (i, j).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuasiChart {
    /// Horizontal axis.
    pub x: QuasiAxis,
    /// Vertical axis.
    pub y: QuasiAxis,
    /// Verdict per cell, row by row (y outer).
    pub states: Vec<Verdict>,
    /// Roots right of 0 per cell (`None`: not counted, c_D ≥ 0 or a root on the axis).
    pub counts: Vec<Option<usize>>,
}

/// Estimated evaluations of one cell count at the template's current values.
fn cell_work(t: &QuasiTemplate) -> Result<f64> {
    let qp = t.instantiate()?;
    Ok(count_work(&qp, 0.0).map_or(0.0, |(evals, _)| evals))
}

/// The chart of `template` over `x` × `y`, the other parameters at their values.
pub fn quasi_chart(
    template: &QuasiTemplate,
    x: &QuasiAxis,
    y: &QuasiAxis,
    tolerance: f64,
    budget: &Budget,
) -> Result<QuasiChart> {
    x.check(template)?;
    y.check(template)?;
    if x.name == y.name {
        return Err(Error::InvalidQuasiPolynomial(format!(
            "the two axes name the same parameter `{}`",
            x.name
        )));
    }
    let cells = x.cells * y.cells;
    if cells > MAX_CHART_CELLS {
        return Err(Error::TooLarge {
            name: "cells".into(),
            value: cells as f64,
            estimate: cells as f64,
            limit: MAX_CHART_CELLS as f64,
            reason: format!("{cells} cells, more than {MAX_CHART_CELLS}; use fewer"),
        });
    }
    let mut worst: f64 = 0.0;
    // the corner cells' centres (the values computed)
    let (x0, x1) = (x.value(0), x.value(x.cells - 1));
    let (y0, y1) = (y.value(0), y.value(y.cells - 1));
    for (xv, yv) in [(x0, y0), (x0, y1), (x1, y0), (x1, y1)] {
        let t = template.with(&x.name, xv)?.with(&y.name, yv)?;
        // a corner outside the family's range is named by the library's message
        worst = worst.max(cell_work(&t)?);
    }
    let estimate = worst * cells as f64;
    if estimate > MAX_QUASI_CHART_EVALUATIONS {
        return Err(Error::TooLarge {
            name: "cells".into(),
            value: cells as f64,
            estimate,
            limit: MAX_QUASI_CHART_EVALUATIONS,
            reason: format!(
                "about {estimate:.2e} evaluations (worst corner {worst:.2e} per cell), more than \
                 {MAX_QUASI_CHART_EVALUATIONS:e}; use fewer cells or a smaller range"
            ),
        });
    }
    budget.plan(cells);
    let silent = budget.silent();
    let results: Vec<(Verdict, Option<usize>)> = (0..cells)
        .into_par_iter()
        .map(|c| {
            let (i, j) = (c % x.cells, c / x.cells);
            let t = template
                .with(&x.name, x.value(i))?
                .with(&y.name, y.value(j))?;
            let r = quasi_stability(&t.instantiate()?, tolerance, &silent)?;
            budget.finish(1)?;
            Ok(r)
        })
        .collect::<Result<_>>()?;
    let (states, counts) = results.into_iter().unzip();
    Ok(QuasiChart {
        x: x.clone(),
        y: y.clone(),
        states,
        counts,
    })
}

/// Tuning of [`critical_values`].
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalConfig {
    /// Scan points along the line before bisection (default 65).
    pub scan: usize,
    /// Bisection stops at this width relative to max(1, |value|) (default 1e-11).
    pub tolerance: f64,
    /// Marginal tolerance of the classification (default 1e-9).
    pub marginal_tolerance: f64,
    /// Cancellation (default: unlimited).
    pub budget: Budget,
}

impl Default for CriticalConfig {
    fn default() -> Self {
        Self {
            scan: 65,
            tolerance: 1e-11,
            marginal_tolerance: 1e-9,
            budget: Budget::unlimited(),
        }
    }
}

/// A change of stability along a line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Critical {
    /// The parameter value (midpoint of the final bracket).
    pub value: f64,
    /// Width of the final bracket.
    pub bracket: f64,
    /// Verdict and count right of 0 on the side nearer `from`.
    pub before: (Verdict, Option<usize>),
    /// … and on the far side.
    pub after: (Verdict, Option<usize>),
}

fn check_line(name: &str, from: f64, to: f64) -> Result<()> {
    if !(from.is_finite() && to.is_finite() && from != to) {
        return Err(Error::InvalidRange {
            name: name.into(),
            lo: from,
            hi: to,
            expected: "be finite with FROM != TO".into(),
        });
    }
    Ok(())
}

/// Every change of the count right of 0 (or of the verdict) along `name` from `from` to
/// `to`, found on a scan of [`CriticalConfig::scan`] points and bisected, the first change
/// after each scan point first (then the next from there). Changes between two scan points
/// that cancel (a pair of crossings) are not seen: refine the scan.
pub fn critical_values(
    template: &QuasiTemplate,
    name: &str,
    from: f64,
    to: f64,
    config: &CriticalConfig,
) -> Result<Vec<Critical>> {
    check_line(name, from, to)?;
    template.with(name, from)?;
    critical_values_with(
        |v| template.with(name, v)?.instantiate(),
        name,
        from,
        to,
        config,
    )
}

/// [`critical_values`] along any one-parameter family of quasi-polynomials given as a trait
/// object (the distributed string's, [`crate::distributed`], built from physical values);
/// `name` names the parameter in messages.
pub fn critical_values_of(
    family: &(dyn Fn(f64) -> Result<QuasiPolynomial> + Sync),
    name: &str,
    from: f64,
    to: f64,
    config: &CriticalConfig,
) -> Result<Vec<Critical>> {
    critical_values_with(family, name, from, to, config)
}

/// [`critical_values`] for any family of quasi-polynomials `build(value)` along a line (e.g.
/// the lumped string with a top drive, [`crate::top_drive::linear`]); `name` is used in the
/// range error only.
pub fn critical_values_with(
    build: impl Fn(f64) -> Result<QuasiPolynomial> + Sync,
    name: &str,
    from: f64,
    to: f64,
    config: &CriticalConfig,
) -> Result<Vec<Critical>> {
    let state = |v: f64| -> Result<(Verdict, Option<usize>)> {
        let qp = build(v)?;
        quasi_stability(&qp, config.marginal_tolerance, &config.budget.silent())
    };
    critical_values_by(&state, name, from, to, config)
}

/// [`critical_values`] for any verdict-and-count function `state(value)` along a line (the
/// distributed string's exact damping form, [`crate::distributed::exact::ExactLoop::stability`],
/// whose closed loop is not a quasi-polynomial); `config.marginal_tolerance` is the caller's
/// to apply inside `state`.
pub fn critical_values_by(
    state: &(dyn Fn(f64) -> Result<(Verdict, Option<usize>)> + Sync),
    name: &str,
    from: f64,
    to: f64,
    config: &CriticalConfig,
) -> Result<Vec<Critical>> {
    check_line(name, from, to)?;
    if config.scan < 2 {
        return Err(Error::invalid("scan", config.scan as f64, ">= 2"));
    }
    let n = config.scan;
    let values: Vec<f64> = (0..n)
        .map(|k| from + (to - from) * k as f64 / (n - 1) as f64)
        .collect();
    let states: Vec<(Verdict, Option<usize>)> = values
        .par_iter()
        .map(|&v| state(v))
        .collect::<Result<_>>()?;
    let mut out = Vec::new();
    for k in 1..n {
        if states[k] == states[k - 1] {
            continue;
        }
        // every change between the two scan points, the first one first
        let (mut a, mut sa) = (values[k - 1], states[k - 1]);
        let end = (values[k], states[k]);
        for _ in 0..64 {
            if sa == end.1 {
                break;
            }
            let (mut b, mut sb) = end;
            while (b - a).abs() > config.tolerance * a.abs().max(1.0) {
                config.budget.check()?;
                let m = 0.5 * (a + b);
                let sm = state(m)?;
                if sm == sa {
                    a = m;
                } else {
                    (b, sb) = (m, sm);
                }
            }
            out.push(Critical {
                value: 0.5 * (a + b),
                bracket: (b - a).abs(),
                before: sa,
                after: sb,
            });
            (a, sa) = (b, sb);
        }
    }
    // a root on the axis makes the crossing itself marginal: X → marginal → Y within a
    // bracket or two is one crossing X → Y
    let mut merged: Vec<Critical> = Vec::with_capacity(out.len());
    for c in out {
        if let Some(last) = merged.last_mut()
            && last.after.0 == Verdict::Marginal
            && c.before.0 == Verdict::Marginal
            && (c.value - last.value).abs() <= 1e-6 * c.value.abs().max(1.0)
        {
            last.bracket = (c.value - last.value).abs() + 0.5 * (c.bracket + last.bracket);
            last.value = 0.5 * (c.value + last.value);
            last.after = c.after;
            continue;
        }
        merged.push(c);
    }
    Ok(merged)
}
