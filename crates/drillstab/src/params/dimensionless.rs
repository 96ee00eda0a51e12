//! The dimensionless groups of eqs. (16)–(22), as corrected in ERRATA §1 and §3.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The seven dimensionless parameters on which the linear problem depends (eq. 25's list).
///
/// Symbols and the paper's spelling of them:
///
/// | field | symbol | definition (eq. 22, ERRATA §1) |
/// |---|---|---|
/// | `n_blades` | N | number of blades |
/// | `nu` | ν (printed `v`) | ω_T/ω_A, torsional over axial natural frequency |
/// | `kappa` | κ (printed `k`) | k_A/(k_A + ζsaN) |
/// | `c_axial` | c_A | β_A/(2mω_A); the paper's Q_A⁻¹ is 2c_A |
/// | `c_torsional` | c_T | β_T/(2Iω_T); the paper's Q_T⁻¹ is 2c_T |
/// | `psi` | Ψ (also printed ψ in eq. 25) | Nψ/(2π), the dimensionless cutting depth |
/// | `omega` | Ω | Ω_rot/ω_T, the dimensionless rotary speed |
///
/// There is no `Default`: start from a named preset in [`crate::params::presets`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DimensionlessParams {
    /// Number of blades N (≥ 1).
    pub n_blades: u32,
    /// ν = ω_T/ω_A (> 0).
    pub nu: f64,
    /// κ = k_A/(k_A + ζsaN), in [0, 1].
    pub kappa: f64,
    /// Axial damping ratio c_A (≥ 0).
    pub c_axial: f64,
    /// Torsional damping ratio c_T (≥ 0).
    pub c_torsional: f64,
    /// Dimensionless cutting depth Ψ (≥ 0).
    pub psi: f64,
    /// Dimensionless rotary speed Ω (> 0).
    pub omega: f64,
}

/// Smallest ν accepted by [`DimensionlessParams::validate`].
pub const MIN_NU: f64 = 1e-6;
/// Largest ν accepted.
pub const MAX_NU: f64 = 1e6;
/// Largest damping ratio c_A or c_T accepted.
pub const MAX_DAMPING: f64 = 1e3;
/// Largest Ψ accepted.
pub const MAX_PSI: f64 = 1e6;
/// Most blades accepted.
pub const MAX_BLADES: u32 = 1000;
/// Shortest delay 2π/(NΩ) accepted (it bounds Ω from above).
pub const MIN_DELAY: f64 = 1e-9;
/// Longest delay 2π/(NΩ) accepted (it bounds Ω from below; far shorter delays can already
/// have too many roots to count, see [`crate::budget`]).
pub const MAX_DELAY: f64 = 1e9;

/// Names of the dimensionless parameters as the CLI spells them, in a fixed order.
pub const PARAMETER_NAMES: [&str; 7] = ["blades", "nu", "kappa", "ca", "ct", "psi", "omega"];

impl DimensionlessParams {
    /// Check every range; the error names the parameter, its value and the allowed range.
    ///
    /// The upper ends ([`MAX_NU`], [`MAX_DAMPING`], [`MAX_PSI`], [`MAX_BLADES`]) and the delay
    /// range [[`MIN_DELAY`], [`MAX_DELAY`]] keep the coefficients of D(λ) and its roots within
    /// what double precision resolves; beyond them the answers lose their meaning, not only
    /// their speed. Work limits are separate ([`crate::budget`]).
    pub fn validate(&self) -> Result<()> {
        if self.n_blades == 0 {
            return Err(Error::invalid("blades", 0.0, "an integer >= 1"));
        }
        if self.n_blades > MAX_BLADES {
            return Err(Error::invalid(
                "blades",
                f64::from(self.n_blades),
                &format!("an integer <= {MAX_BLADES}"),
            ));
        }
        check("nu", self.nu, |v| v > 0.0, "> 0")?;
        check_lazy(
            "nu",
            self.nu,
            |v| (MIN_NU..=MAX_NU).contains(&v),
            || format!("in [{MIN_NU:e}, {MAX_NU:e}] (the axial roots sit near 1/nu)"),
        )?;
        check(
            "kappa",
            self.kappa,
            |v| (0.0..=1.0).contains(&v),
            "in [0, 1]",
        )?;
        check("ca", self.c_axial, |v| v >= 0.0, ">= 0")?;
        check_lazy(
            "ca",
            self.c_axial,
            |v| v <= MAX_DAMPING,
            || format!("<= {MAX_DAMPING}"),
        )?;
        check("ct", self.c_torsional, |v| v >= 0.0, ">= 0")?;
        check_lazy(
            "ct",
            self.c_torsional,
            |v| v <= MAX_DAMPING,
            || format!("<= {MAX_DAMPING}"),
        )?;
        check("psi", self.psi, |v| v >= 0.0, ">= 0")?;
        check_lazy(
            "psi",
            self.psi,
            |v| v <= MAX_PSI,
            || format!("<= {MAX_PSI:e}"),
        )?;
        check("omega", self.omega, |v| v > 0.0, "> 0")?;
        // The delay 2π/(NΩ) is derived: the message names omega, which the user typed.
        let n = f64::from(self.n_blades);
        let (lo, hi) = (2.0 * PI / (n * MAX_DELAY), 2.0 * PI / (n * MIN_DELAY));
        check_lazy(
            "omega",
            self.omega,
            |v| (lo..=hi).contains(&v),
            || {
                format!(
                    "in [{lo:.4e}, {hi:.4e}] with {} blades (the delay 2π/(N·omega) must lie in [{MIN_DELAY:e}, {MAX_DELAY:e}])",
                    self.n_blades
                )
            },
        )?;
        Ok(())
    }

    /// Dimensionless delay Δτ = 2π/(NΩ) (eq. 22): the time for the bit to turn one blade spacing.
    pub fn delay(&self) -> f64 {
        2.0 * PI / (f64::from(self.n_blades) * self.omega)
    }

    /// The value of a real parameter by its CLI name (`nu`, `kappa`, `ca`, `ct`, `psi`, `omega`).
    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "nu" => self.nu,
            "kappa" => self.kappa,
            "ca" => self.c_axial,
            "ct" => self.c_torsional,
            "psi" => self.psi,
            "psi_omega" => self.psi * self.omega,
            "omega" => self.omega,
            "blades" => f64::from(self.n_blades),
            _ => return None,
        })
    }

    /// Set a real parameter by its CLI name; returns `false` for an unknown name.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        match name {
            "nu" => self.nu = value,
            "kappa" => self.kappa = value,
            "ca" => self.c_axial = value,
            "ct" => self.c_torsional = value,
            "psi" => self.psi = value,
            "psi_omega" => self.psi = value / self.omega,
            "omega" => self.omega = value,
            _ => return false,
        }
        true
    }
}

/// Check a finite value against a range predicate.
/// [`check`] with the message built only when the check fails (validation runs in the
/// inner loops of charts and crossing searches).
pub(crate) fn check_lazy(
    name: &str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: impl FnOnce() -> String,
) -> Result<()> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        check(name, value, ok, &expected())
    }
}

pub(crate) fn check(
    name: &str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &str,
) -> Result<()> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else if !value.is_finite() {
        Err(Error::invalid(
            name,
            value,
            &format!("finite and {expected}"),
        ))
    } else {
        Err(Error::invalid(name, value, expected))
    }
}

#[cfg(test)]
mod tests {
    use crate::params::presets;

    #[test]
    fn messages_name_the_parameter_and_range() {
        let mut p = presets::paper_typical();
        p.omega = -1.0;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "omega must be > 0, got -1"
        );
        let mut p = presets::paper_typical();
        p.kappa = 1.5;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "kappa must be in [0, 1], got 1.5"
        );
        let mut p = presets::paper_typical();
        p.nu = f64::NAN;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "nu must be finite and > 0, got NaN"
        );
        let mut p = presets::paper_typical();
        p.n_blades = 0;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "blades must be an integer >= 1, got 0"
        );
    }

    #[test]
    fn extreme_values_name_what_the_user_typed() {
        // Ω = 1e308 with N = 4 makes NΩ overflow and the delay 0: the message names omega
        // and gives its range, 2π/(4·1e9) = 1.5708e-9 to 2π/(4·1e-9) = 1.5708e9.
        let mut p = presets::paper_typical();
        p.n_blades = 4;
        p.omega = 1e308;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "omega must be in [1.5708e-9, 1.5708e9] with 4 blades (the delay 2π/(N·omega) must lie in [1e-9, 1e9]), got 1e308"
        );
        p.omega = 1e-300;
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .starts_with("omega must be in [1.5708e-9")
        );
        // The ends themselves are accepted.
        p.omega = 2.0 * std::f64::consts::PI / (4.0 * 1e-9);
        assert!(p.validate().is_ok());
        let mut p = presets::paper_typical();
        p.nu = 1e-300;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "nu must be in [1e-6, 1e6] (the axial roots sit near 1/nu), got 1e-300"
        );
        let mut p = presets::paper_typical();
        p.c_axial = 1e300;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "ca must be <= 1000, got 1e300"
        );
        let mut p = presets::paper_typical();
        p.n_blades = 4_000_000_000;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "blades must be an integer <= 1000, got 4e9"
        );
    }
}

/// One of the six real parameters a chart axis or a line can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Parameter {
    /// Ω, dimensionless rotary speed.
    Omega,
    /// Ψ, dimensionless cutting depth.
    Psi,
    /// κ, relative axial stiffness.
    Kappa,
    /// ν, frequency ratio.
    Nu,
    /// c_A, axial damping ratio.
    #[serde(rename = "ca")]
    CAxial,
    /// c_T, torsional damping ratio.
    #[serde(rename = "ct")]
    CTorsional,
    /// ΨΩ, proportional to the rate of penetration (ERRATA §7): a derived axis, set by
    /// changing Ψ at the current Ω (so set Ω first).
    #[serde(rename = "psi_omega")]
    PsiOmega,
}

impl Parameter {
    /// All six, in a fixed order.
    pub const ALL: [Parameter; 6] = [
        Parameter::Omega,
        Parameter::Psi,
        Parameter::Kappa,
        Parameter::Nu,
        Parameter::CAxial,
        Parameter::CTorsional,
    ];

    /// The CLI name (`omega`, `psi`, `kappa`, `nu`, `ca`, `ct`).
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Omega => "omega",
            Parameter::Psi => "psi",
            Parameter::Kappa => "kappa",
            Parameter::Nu => "nu",
            Parameter::CAxial => "ca",
            Parameter::CTorsional => "ct",
            Parameter::PsiOmega => "psi_omega",
        }
    }

    /// The symbol for axis labels.
    pub fn symbol(self) -> &'static str {
        match self {
            Parameter::Omega => "Ω",
            Parameter::Psi => "Ψ",
            Parameter::Kappa => "κ",
            Parameter::Nu => "ν",
            Parameter::CAxial => "c_A",
            Parameter::CTorsional => "c_T",
            Parameter::PsiOmega => "ΨΩ",
        }
    }

    /// Parse a CLI name (the six, and `psi_omega`).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .chain([Parameter::PsiOmega])
            .find(|p| p.name() == name)
    }

    /// Its value in `p`.
    pub fn get(self, p: &DimensionlessParams) -> f64 {
        p.get(self.name()).expect("known name")
    }

    /// `p` with this parameter set to `value` (not validated).
    pub fn with(self, p: &DimensionlessParams, value: f64) -> DimensionlessParams {
        let mut q = *p;
        q.set(self.name(), value);
        q
    }
}
