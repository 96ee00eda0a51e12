//! The distributed string's stability map over rotary speed × weight on bit (drilling units,
//! like [`crate::map`]): each cell's verdict and count right of 0 from the closed loop
//! ([`super::linear`]), not a rescaled dimensionless chart — the wave model has no
//! two-parameter dimensionless form. In the exact damping form (the default,
//! [`super::exact::ExactLoop::stability`]) every cell is also judged on the high-frequency
//! quasi-polynomial, and the cells where the two forms disagree are counted
//! ([`DistributedMap::high_frequency_disagreements`]).

use super::DampingForm;
use super::exact::ExactLoop;
use super::linear::DistributedModel;
use crate::budget::{Budget, MAX_AXIS_CELLS, MAX_CHART_CELLS};
use crate::error::{Error, Result};
use crate::params::rig::{Operating, RigDescription};
use crate::quasi::roots::quasi_stability;
use crate::spectrum::Verdict;
use rayon::prelude::*;
use serde::Serialize;

/// What to map.
#[derive(Debug, Clone, PartialEq)]
pub struct DistributedMapSpec {
    /// Rotary speed range (RPM), lo < hi, lo > 0.
    pub rpm: (f64, f64),
    /// Weight-on-bit range (N), lo above the wear-flat weight W_f.
    pub wob_n: (f64, f64),
    /// Cells (rpm, wob).
    pub cells: (usize, usize),
    /// Classification tolerance (as [`quasi_stability`]; default 1e-9).
    pub marginal_tolerance: f64,
    /// The damping form the cells are judged in ([`DampingForm::Exact`]: the model as written).
    pub damping: DampingForm,
    /// Cancellation.
    pub budget: Budget,
}

/// The map: cell centres and their verdicts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DistributedMap {
    /// Cell centres in RPM.
    pub rpm: Vec<f64>,
    /// Cell centres in N.
    pub wob_n: Vec<f64>,
    /// Verdicts, row-major by weight on bit: `states[j * rpm.len() + i]`.
    pub states: Vec<Verdict>,
    /// Roots right of 0 per cell (`None`: not counted, e.g. the essential spectrum at 0).
    pub counts: Vec<Option<usize>>,
    /// c_D of the string (the same in every cell: it does not depend on the bit), in the
    /// time unit below.
    pub essential_abscissa: f64,
    /// The time unit of λ (s): 1/ω_T of the rig's lumped model.
    pub time_unit_s: f64,
    /// The damping form of `states` and `counts`.
    pub damping: DampingForm,
    /// In the exact form: the cells whose verdict or count in the high-frequency form differs
    /// (`None` when the map is the high-frequency form's).
    pub high_frequency_disagreements: Option<usize>,
}

fn centres(name: &str, (lo, hi): (f64, f64), n: usize) -> Result<Vec<f64>> {
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::InvalidRange {
            name: name.into(),
            lo,
            hi,
            expected: "be finite with LO < HI".into(),
        });
    }
    Ok((0..n)
        .map(|i| lo + (hi - lo) * (i as f64 + 0.5) / n as f64)
        .collect())
}

/// The map of `rig`'s distributed model (its file's `[distributed]` table) over `spec`.
///
/// Refused: ranges not finite or empty, RPM ≤ 0, weights at or below W_f (no cutting),
/// more than [`MAX_AXIS_CELLS`] per axis or [`MAX_CHART_CELLS`] in all.
pub fn distributed_map(rig: &RigDescription, spec: &DistributedMapSpec) -> Result<DistributedMap> {
    let (nx, ny) = spec.cells;
    for (name, n) in [("cells (rpm)", nx), ("cells (wob)", ny)] {
        if n == 0 || n > MAX_AXIS_CELLS {
            return Err(Error::invalid(
                name,
                n as f64,
                &format!("in [1, {MAX_AXIS_CELLS}]"),
            ));
        }
    }
    if nx * ny > MAX_CHART_CELLS {
        return Err(Error::TooLarge {
            name: "cells".into(),
            value: (nx * ny) as f64,
            estimate: (nx * ny) as f64,
            limit: MAX_CHART_CELLS as f64,
            reason: format!("{nx}x{ny} cells, more than {MAX_CHART_CELLS}"),
        });
    }
    if spec.rpm.0 <= 0.0 {
        return Err(Error::InvalidRange {
            name: "rpm range".into(),
            lo: spec.rpm.0,
            hi: spec.rpm.1,
            expected: "have LO > 0".into(),
        });
    }
    let w_f = rig.friction_weight_n();
    if spec.wob_n.0 <= w_f {
        return Err(Error::InvalidRange {
            name: "wob".into(),
            lo: spec.wob_n.0,
            hi: spec.wob_n.1,
            expected: format!(
                "start above the wear-flat weight W_f = {w_f:.6e} N (no cutting below it)"
            ),
        });
    }
    let rpm = centres("rpm range", spec.rpm, nx)?;
    let wob = centres("wob", spec.wob_n, ny)?;
    let t_u = 1.0 / rig.torsional_frequency()?;
    let at = |r: f64, w: f64| -> Result<DistributedModel> {
        let op = Operating {
            rpm: r,
            weight_on_bit_n: Some(w),
            rate_of_penetration_m_per_h: None,
            axial_boundary: rig.operating.and_then(|o| o.axial_boundary),
        };
        DistributedModel::from_rig(rig, Some(op))
    };
    // the string's factors (and c_D) are computed once
    let reference = at(rpm[0], wob[0])?.quasi_polynomial(t_u)?;
    let essential_abscissa = reference.essential_spectrum().abscissa;
    type Cell = ((Verdict, Option<usize>), bool);
    let cells: Vec<Cell> = (0..nx * ny)
        .into_par_iter()
        .map(|k| -> Result<Cell> {
            spec.budget.check()?;
            let (i, j) = (k % nx, k / nx);
            let model = at(rpm[i], wob[j])?;
            let budget = spec.budget.silent();
            match spec.damping {
                DampingForm::HighFrequency => {
                    let qp = model.quasi_polynomial_like(t_u, Some(&reference))?;
                    Ok((
                        quasi_stability(&qp, spec.marginal_tolerance, &budget)?,
                        false,
                    ))
                }
                DampingForm::Exact => {
                    let exact = ExactLoop::new(&model, t_u, Some(&reference))?;
                    let state = exact.stability(spec.marginal_tolerance, &budget)?;
                    let hf = quasi_stability(
                        exact.quasi_polynomial(),
                        spec.marginal_tolerance,
                        &budget,
                    )?;
                    Ok((state, hf != state))
                }
            }
        })
        .collect::<Result<_>>()?;
    let disagreements = cells.iter().filter(|c| c.1).count();
    let (states, counts) = cells.into_iter().map(|c| c.0).unzip();
    Ok(DistributedMap {
        rpm,
        wob_n: wob,
        states,
        counts,
        essential_abscissa,
        time_unit_s: t_u,
        damping: spec.damping,
        high_frequency_disagreements: (spec.damping == DampingForm::Exact).then_some(disagreements),
    })
}
