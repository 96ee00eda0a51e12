//! Reading TOML input files: physical parameters and general linear systems.

use anyhow::{Context, Result};
use drillstab::PhysicalParams;
use drillstab::linear_model::LinearDelaySystem;
use serde::Deserialize;
use std::path::Path;

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Physical parameters: the keys are the fields of `PhysicalParams` (units in the names).
pub fn physical(path: &Path) -> Result<PhysicalParams> {
    let text = read(path)?;
    let p: PhysicalParams = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim()))?;
    p.validate()?;
    Ok(p)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SystemFile {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    tau: f64,
}

/// A linear system x' = A x + B x(t − τ): `a = [[...], ...]`, `b = [[...], ...]`, `tau = ...`.
pub fn system(path: &Path) -> Result<LinearDelaySystem> {
    let text = read(path)?;
    let s: SystemFile = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim()))?;
    Ok(LinearDelaySystem::new(s.a, s.b, s.tau)?)
}
