//! Runs along a parameter line, each continuing from the end of the previous one, walked up
//! and down (in parallel): the stable branch, the stick-slip branch and any overlap
//! (hysteresis) show as a difference between the two passes.

use super::measures::{Measures, measures};
use super::{SimulationConfig, simulate};
use crate::error::{Error, Result};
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

/// Most values on one sweep line (checked before any simulation runs): about 60 ms per
/// step at the default duration on the project's machine, so about 2 minutes at the limit.
pub const MAX_STEPS: usize = 2000;

/// Most simulated time in one sweep, 2·steps·duration (dimensionless time units).
pub const MAX_SWEEP_TIME: f64 = 1e7;

/// Sweep `vary` over `values` (increasing). The first run of each pass starts from the
/// perturbed steady state of `config`; every next run continues from the previous one's end.
pub fn sweep(
    base: &DimensionlessParams,
    vary: Parameter,
    values: &[f64],
    config: &SimulationConfig,
) -> Result<Vec<SweepPoint>> {
    // limits before any simulation: each value runs two simulations (up and down)
    let total = 2.0 * values.len() as f64 * config.duration;
    if values.len() > MAX_STEPS {
        return Err(Error::TooLarge {
            name: "steps".into(),
            value: values.len() as f64,
            estimate: total,
            limit: MAX_STEPS as f64,
            reason: "values on one sweep line (two simulations each)".into(),
        });
    }
    if total > MAX_SWEEP_TIME {
        return Err(Error::TooLarge {
            name: "duration".into(),
            value: config.duration,
            estimate: total,
            limit: MAX_SWEEP_TIME,
            reason: "time units simulated by the sweep (2 x steps x duration)".into(),
        });
    }
    for &v in values {
        vary.with(base, v).validate()?;
    }
    // a failed run leaves its value empty and the next starts afresh; a cancelled one ends
    // the pass
    let pass = |order: Vec<f64>| -> Result<Vec<Option<Measures>>> {
        let mut resume = None;
        order
            .into_iter()
            .map(|v| {
                let p = vary.with(base, v);
                let cfg = SimulationConfig {
                    resume: resume.take(),
                    ..config.clone()
                };
                let run = match simulate(&p, &cfg) {
                    Ok(run) => run,
                    Err(Error::Cancelled) => return Err(Error::Cancelled),
                    Err(_) => return Ok(None),
                };
                let advance = f64::from(p.n_blades) * p.omega / (2.0 * std::f64::consts::PI);
                let m = measures(&run, p.psi, advance);
                resume = Some(run.final_state);
                Ok(Some(m))
            })
            .collect()
    };
    let up_order = values.to_vec();
    let down_order: Vec<f64> = values.iter().rev().copied().collect();
    let (up, down) = rayon::join(|| pass(up_order), || pass(down_order));
    let (up, mut down) = (up?, down?);
    down.reverse();
    Ok(values
        .iter()
        .zip(up)
        .zip(down)
        .map(|((&value, up), down)| SweepPoint { value, up, down })
        .collect())
}
