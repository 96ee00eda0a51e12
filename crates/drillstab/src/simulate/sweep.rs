//! Runs along a parameter line, each continuing from the end of the previous one, walked up
//! and down (in parallel): the stable branch, the stick-slip branch and any overlap
//! (hysteresis) show as a difference between the two passes.

use super::measures::{Measures, measures};
use super::{SimulationConfig, simulate};
use crate::error::Result;
use crate::params::{DimensionlessParams, Parameter};
use serde::Serialize;

/// One value of the line with the measures of the upward and the downward pass.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Parameter value.
    pub value: f64,
    /// Measures when reached from below (`None` if the run failed).
    pub up: Option<Measures>,
    /// Measures when reached from above.
    pub down: Option<Measures>,
}

/// Sweep `vary` over `values` (increasing). The first run of each pass starts from the
/// perturbed steady state of `config`; every next run continues from the previous one's end.
pub fn sweep(
    base: &DimensionlessParams,
    vary: Parameter,
    values: &[f64],
    config: &SimulationConfig,
) -> Result<Vec<SweepPoint>> {
    for &v in values {
        vary.with(base, v).validate()?;
    }
    let pass = |order: Vec<f64>| -> Vec<Option<Measures>> {
        let mut resume = None;
        order
            .into_iter()
            .map(|v| {
                let p = vary.with(base, v);
                let cfg = SimulationConfig {
                    resume: resume.take(),
                    ..config.clone()
                };
                let run = simulate(&p, &cfg).ok()?;
                let advance = f64::from(p.n_blades) * p.omega / (2.0 * std::f64::consts::PI);
                let m = measures(&run, p.psi, advance);
                resume = Some(run.final_state);
                Some(m)
            })
            .collect()
    };
    let up_order = values.to_vec();
    let down_order: Vec<f64> = values.iter().rev().copied().collect();
    let (up, mut down) = rayon::join(|| pass(up_order), || pass(down_order));
    down.reverse();
    Ok(values
        .iter()
        .zip(up)
        .zip(down)
        .map(|((&value, up), down)| SweepPoint { value, up, down })
        .collect())
}
