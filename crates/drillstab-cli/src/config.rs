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

/// A quasi-polynomial file (docs/quasi_polynomials.md):
///
/// ```toml
/// deflate_zero = true            # optional: lambda = 0 is a root for every parameter value
/// preset = "torsional_wave"      # optional, instead of [[term]]
/// [parameters]                   # optional: names usable in poly and delay
/// K = 0.5
/// [[term]]
/// poly = [0, 1, "K"]             # ascending powers of lambda; numbers or expressions
/// delay = "1/K"                  # >= 0 (number or expression); default 0
/// ```
pub fn quasi_template(path: &Path) -> Result<drillstab::quasi::template::QuasiTemplate> {
    use drillstab::quasi::presets::preset_template;
    use drillstab::quasi::template::{Expr, QuasiTemplate, TermTemplate};
    let text = read(path)?;
    let table: toml::Table = text.parse().map_err(|e| toml_error(path, e))?;
    let fail = |m: String| anyhow::anyhow!("{}: {m}", path.display());
    for key in table.keys() {
        if !["deflate_zero", "preset", "parameters", "term"].contains(&key.as_str()) {
            return Err(fail(format!(
                "unknown key `{key}` (expected deflate_zero, preset, parameters, term)"
            )));
        }
    }
    let deflate_zero = match table.get("deflate_zero") {
        None => None,
        Some(toml::Value::Boolean(b)) => Some(*b),
        Some(v) => return Err(fail(format!("deflate_zero must be true or false, got {v}"))),
    };
    let mut parameters = Vec::new();
    if let Some(p) = table.get("parameters") {
        let toml::Value::Table(p) = p else {
            return Err(fail("parameters must be a table of name = number".into()));
        };
        for (name, v) in p {
            let x = match v {
                toml::Value::Integer(i) => *i as f64,
                toml::Value::Float(f) => *f,
                other => {
                    return Err(fail(format!(
                        "parameters.{name} must be a number, got {other}"
                    )));
                }
            };
            let ok = name
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && name != "pi";
            if !ok {
                return Err(fail(format!(
                    "parameters.{name}: a name must be letters, digits and _ (not pi), starting with a letter"
                )));
            }
            parameters.push((name.clone(), x));
        }
    }
    let expr = |v: &toml::Value, what: &str| -> Result<Expr> {
        match v {
            toml::Value::Integer(i) => Ok(Expr::Num(*i as f64)),
            toml::Value::Float(f) => Ok(Expr::Num(*f)),
            toml::Value::String(s) => Expr::parse(s, what).map_err(|e| fail(e.to_string())),
            other => Err(fail(format!(
                "{what} must be a number or an expression in quotes, got {other}"
            ))),
        }
    };
    let template = match (table.get("preset"), table.get("term")) {
        (Some(_), Some(_)) => {
            return Err(fail(
                "give either preset or [[term]] tables, not both".into(),
            ));
        }
        (Some(toml::Value::String(name)), None) => {
            let t = preset_template(name, &parameters).map_err(|e| fail(e.to_string()))?;
            if deflate_zero == Some(false) {
                return Err(fail(format!(
                    "deflate_zero = false: the preset {name} has a root at 0 for every parameter value"
                )));
            }
            t
        }
        (Some(v), None) => return Err(fail(format!("preset must be a name in quotes, got {v}"))),
        (None, Some(toml::Value::Array(terms))) => {
            let mut out = Vec::new();
            for (k, t) in terms.iter().enumerate() {
                let n = k + 1;
                let toml::Value::Table(t) = t else {
                    return Err(fail(format!("term {n} must be a table ([[term]])")));
                };
                if let Some(key) = t.keys().find(|k| *k != "poly" && *k != "delay") {
                    return Err(fail(format!(
                        "term {n}: unknown key `{key}` (expected poly, delay)"
                    )));
                }
                let poly = match t.get("poly") {
                    Some(toml::Value::Array(c)) if !c.is_empty() => c
                        .iter()
                        .enumerate()
                        .map(|(j, v)| expr(v, &format!("term {n}: poly[{j}]")))
                        .collect::<Result<Vec<_>>>()?,
                    Some(_) => {
                        return Err(fail(format!(
                            "term {n}: poly must be a non-empty list [c0, c1, ...]"
                        )));
                    }
                    None => return Err(fail(format!("term {n}: missing poly = [c0, c1, ...]"))),
                };
                let delay = match t.get("delay") {
                    Some(v) => expr(v, &format!("term {n}: delay"))?,
                    None => Expr::Num(0.0),
                };
                out.push(TermTemplate { poly, delay });
            }
            QuasiTemplate::new(out, parameters, deflate_zero.unwrap_or(false))
                .map_err(|e| fail(e.to_string()))?
        }
        (None, Some(_)) => return Err(fail("term must be a list of [[term]] tables".into())),
        (None, None) => {
            return Err(fail(
                "no terms: give [[term]] tables (poly = [...], delay = ...) or preset = \"torsional_wave\"".into(),
            ));
        }
    };
    // the file's own point must be valid
    template
        .instantiate()
        .map_err(|e| fail(format!("at the file's parameter values: {e}")))?;
    Ok(template)
}

/// Apply `--set NAME=VALUE` overrides to a quasi-polynomial template.
pub fn set_parameters(
    mut t: drillstab::quasi::template::QuasiTemplate,
    set: &[String],
) -> Result<drillstab::quasi::template::QuasiTemplate> {
    for s in set {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| anyhow::anyhow!("set must be NAME=VALUE, got {s}"))?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("set {name}: value must be a number, got {value}"))?;
        if !v.is_finite() {
            anyhow::bail!("set {name}: value must be finite, got {v}");
        }
        t = t.with(name.trim(), v)?;
    }
    Ok(t)
}
