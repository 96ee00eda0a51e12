//! Reading TOML input files: physical parameters and general linear systems.

use anyhow::{Context, Result};
use drillstab::PhysicalParams;
use drillstab::linear_model::LinearDelaySystem;
use drillstab::params::rig::RigDescription;
use serde::Deserialize;
use std::path::Path;

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Physical parameters from a TOML file: either a rig description (tables `[pipe]`,
/// `[collars]`, `[material]`, `[bit]`, `[rock]`, `[damping]`, `[operating]`, lumped by the
/// library) or the lumped parameters themselves (the fields of `PhysicalParams`).
pub fn physical(path: &Path) -> Result<PhysicalParams> {
    match rig(path)? {
        Some(r) => Ok(r.physical(None)?),
        None => {
            let text = read(path)?;
            let p: PhysicalParams = toml::from_str(&text).map_err(|e| toml_error(path, e))?;
            p.validate()?;
            Ok(p)
        }
    }
}

/// The rig description in `path`, or `None` if the file holds lumped parameters (parsed and
/// validated by `drillstab::params::rig::parse_rig_toml`, the web server's parser too).
pub fn rig(path: &Path) -> Result<Option<RigDescription>> {
    let text = read(path)?;
    drillstab::params::rig::parse_rig_toml(&text)
        .map_err(|e| anyhow::anyhow!(e.in_file(&path.display().to_string())))
}

/// One line: the file, the line and column, and toml's message (which names the key).
fn toml_error(path: &Path, e: toml::de::Error) -> anyhow::Error {
    let message = e
        .to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    anyhow::anyhow!("{}: {message}", path.display())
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
    let s: SystemFile = toml::from_str(&text).map_err(|e| toml_error(path, e))?;
    Ok(LinearDelaySystem::new(s.a, s.b, s.tau)?)
}
