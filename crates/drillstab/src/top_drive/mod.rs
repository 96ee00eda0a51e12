//! The top drive as a controller (issue 12): its inertia, the speed controller on it, the
//! named industrial tunings, its boundary impedance and the reflection coefficient it
//! presents to torsional waves.
//!
//! ## Equations
//!
//! The top drive of inertia I_TD turns at ω_TD under the motor torque τ_m and the pipe
//! torque τ_p (Aarsnes & Shor 2018 eqs. 7–10; `../shared/reference/deep_strings.md` §1.1):
//!
//! ```text
//! I_TD dω_TD/dt = τ_m − τ_p,    τ_m = K_p e + K_i ∫e dt,    e = ω_SP − ω_TD        (PI)
//! e = ω_SP − ω_TD − γ·τ̂_p/ζ_p,  τ̂_p = high-pass of τ_p (time constant t_hp)      (Z-torque)
//! ```
//!
//! For perturbations, τ_p = −Z_td(s)·ω_TD with the boundary impedance
//!
//! ```text
//! Z_td(s) = (I_TD s + C(s)) / (1 + C(s)H(s)),  C(s) = K_p + K_i/s,  H(s) = (γ/ζ_p)·s t_hp/(1 + s t_hp)
//! ```
//!
//! (H = 0 for a PI: Z_td = I_TD s + K_p + K_i/s, deep_strings.md §2.1), and a downgoing
//! torsional wave in a pipe of characteristic impedance ζ_p = J√(Gρ) is reflected with
//! r(s) = (Z_td − ζ_p)/(Z_td + ζ_p) (DrillPyze `controllers.reflection_coefficient`, "eq. 10"
//! of Aarsnes, di Meglio & Shor 2018). A rigid top (Z_td = ∞) reflects fully, r = 1.
//!
//! ## Named tunings and their sources
//!
//! | tuning | K_p | K_i | source |
//! |---|---|---|---|
//! | `rigid` | ∞ | ∞ | the paper's boundary: the top turns at exactly Ω_rot |
//! | `stiff` | 100 ζ_p | 5 I_TD | Aarsnes, di Meglio & Shor 2018 eq. 8 (DrillPyze `controllers.py`); Simulator4nDOF uses 50 ζ_p ([`STIFF_KP_FACTOR_S4NDOF`]) |
//! | `soft_torque`, `soft_speed` | 4 ζ_p | (2πf_c)² I_TD | ibid. eqs. 11–12; f_c the string's first torsional mode |
//! | `z_torque` | 50 ζ_p | 5 I_TD, plus γ = 0.25, t_hp = 20 s | Simulator4nDOF `TopdriveController.cs` (type 3) |
//!
//! SoftTorque and SoftSpeed are, in the published benchmark, the same tuned PI (the
//! industrial products differ in how they measure, not in this linear law); both names give
//! the same gains here.
//!
//! With K_i = ω_c² I_TD the reactive part ωI_TD − K_i/ω of Z_td(iω) vanishes at ω_c, so
//! |r(iω_c)| = |K_p − ζ_p|/(K_p + ζ_p) (0.6 for K_p = 4ζ_p); Z-torque with ideal tracking
//! presents Z_td ≈ ζ_p/γ = 4ζ_p over the band of its filters, also |r| ≈ 0.6.
//!
//! The torque limit is a nonlinear clamp of τ_m: it does not enter the linear analysis
//! ([`linear`]), which is valid while the steady torque lies inside it.

pub mod chart;
pub mod linear;
pub mod tune;

use crate::error::{Error, Result};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// K_p/ζ_p of the stiff PI, Aarsnes, di Meglio & Shor 2018 eq. 8 (DrillPyze).
pub const STIFF_KP_FACTOR: f64 = 100.0;
/// K_p/ζ_p of Simulator4nDOF's stiff PI (`KpStiffAndZTorque = 50`), also Z-torque's inner loop.
pub const STIFF_KP_FACTOR_S4NDOF: f64 = 50.0;
/// K_i/I_TD (s⁻²) of the stiff PI (both sources).
pub const STIFF_KI_PER_INERTIA: f64 = 5.0;
/// K_p/ζ_p of SoftTorque/SoftSpeed (Aarsnes, di Meglio & Shor 2018 eq. 11).
pub const SOFT_KP_FACTOR: f64 = 4.0;
/// Z-torque's tuning factor γ on τ̂_p/ζ_p (Simulator4nDOF, type 3).
pub const Z_TORQUE_GAIN: f64 = 0.25;
/// Z-torque's torque high-pass time constant t_hp (s) (Simulator4nDOF: 20 s).
pub const Z_TORQUE_HIGHPASS_S: f64 = 20.0;

/// The speed controller of the top drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Controller {
    /// The top turns at exactly the set speed (today's model; Z_td = ∞).
    Rigid,
    /// τ_m = K_p e + K_i ∫e, e = ω_SP − ω_TD.
    Pi {
        /// K_p (N·m·s/rad).
        kp: f64,
        /// K_i (N·m/rad).
        ki: f64,
        /// |τ_m| ≤ this (N·m), nonlinear only.
        torque_limit_n_m: Option<f64>,
    },
    /// A PI on e = ω_SP − ω_TD − γ·τ̂_p/ζ_p with τ̂_p the high-passed pipe torque.
    ZTorque {
        /// K_p (N·m·s/rad) of the inner PI.
        kp: f64,
        /// K_i (N·m/rad) of the inner PI.
        ki: f64,
        /// γ, the tuning factor.
        gain: f64,
        /// ζ_p (N·m·s) the correction divides by.
        pipe_impedance: f64,
        /// t_hp (s) of the torque high-pass.
        highpass_s: f64,
        /// |τ_m| ≤ this (N·m), nonlinear only.
        torque_limit_n_m: Option<f64>,
    },
}

/// A top drive: its inertia and its controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TopDrive {
    /// I_TD (kg·m²).
    pub inertia_kg_m2: f64,
    /// The controller.
    pub controller: Controller,
}

/// The named tunings of issue 12 (see the module doc for the gains and their sources).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tuning {
    /// Today's boundary.
    Rigid,
    /// K_p = 100ζ_p, K_i = 5I_TD.
    Stiff,
    /// K_p = 4ζ_p, K_i = (2πf_c)²I_TD.
    SoftTorque,
    /// The same gains as `soft_torque`.
    SoftSpeed,
    /// Stiff inner PI (50ζ_p, 5I_TD) with the reference corrected by γτ̂_p/ζ_p.
    ZTorque,
}

/// Names of the tunings as the rig file and the CLI spell them.
pub const TUNING_NAMES: [&str; 5] = ["rigid", "stiff", "soft_torque", "soft_speed", "z_torque"];

impl Tuning {
    /// Parse a name of [`TUNING_NAMES`].
    pub fn from_name(name: &str) -> Result<Self> {
        Ok(match name {
            "rigid" => Tuning::Rigid,
            "stiff" => Tuning::Stiff,
            "soft_torque" => Tuning::SoftTorque,
            "soft_speed" => Tuning::SoftSpeed,
            "z_torque" => Tuning::ZTorque,
            _ => {
                return Err(Error::InvalidTopDrive(format!(
                    "top_drive.controller must be one of {}, got `{name}`",
                    TUNING_NAMES.join(", ")
                )));
            }
        })
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            Tuning::Rigid => "rigid",
            Tuning::Stiff => "stiff",
            Tuning::SoftTorque => "soft_torque",
            Tuning::SoftSpeed => "soft_speed",
            Tuning::ZTorque => "z_torque",
        }
    }
}

fn positive(name: &str, v: f64) -> Result<()> {
    crate::params::dimensionless::check(name, v, |x| x > 0.0, "> 0")
}

impl TopDrive {
    /// Today's boundary (the inertia is irrelevant and set to 0).
    pub fn rigid() -> Self {
        Self {
            inertia_kg_m2: 0.0,
            controller: Controller::Rigid,
        }
    }

    /// A PI with the given gains.
    pub fn pi(inertia_kg_m2: f64, kp: f64, ki: f64) -> Result<Self> {
        let t = Self {
            inertia_kg_m2,
            controller: Controller::Pi {
                kp,
                ki,
                torque_limit_n_m: None,
            },
        };
        t.validate()?;
        Ok(t)
    }

    /// `stiff`: K_p = 100ζ_p, K_i = 5I_TD (Aarsnes, di Meglio & Shor 2018 eq. 8).
    pub fn stiff(inertia_kg_m2: f64, pipe_impedance: f64) -> Result<Self> {
        positive("pipe impedance", pipe_impedance)?;
        Self::pi(
            inertia_kg_m2,
            STIFF_KP_FACTOR * pipe_impedance,
            STIFF_KI_PER_INERTIA * inertia_kg_m2,
        )
    }

    /// `soft_torque` / `soft_speed`: K_p = factor·ζ_p (4 published), K_i = (2πf_c)²I_TD
    /// (ibid. eqs. 11–12).
    pub fn soft(
        inertia_kg_m2: f64,
        pipe_impedance: f64,
        kp_factor: f64,
        f_c_hz: f64,
    ) -> Result<Self> {
        positive("pipe impedance", pipe_impedance)?;
        positive("kp factor", kp_factor)?;
        positive("f_c_hz", f_c_hz)?;
        let w = 2.0 * PI * f_c_hz;
        Self::pi(
            inertia_kg_m2,
            kp_factor * pipe_impedance,
            w * w * inertia_kg_m2,
        )
    }

    /// `z_torque`: inner PI 50ζ_p, 5I_TD; reference corrected by γτ̂_p/ζ_p, γ = 0.25,
    /// t_hp = 20 s (Simulator4nDOF type 3).
    pub fn z_torque(inertia_kg_m2: f64, pipe_impedance: f64) -> Result<Self> {
        positive("pipe impedance", pipe_impedance)?;
        let t = Self {
            inertia_kg_m2,
            controller: Controller::ZTorque {
                kp: STIFF_KP_FACTOR_S4NDOF * pipe_impedance,
                ki: STIFF_KI_PER_INERTIA * inertia_kg_m2,
                gain: Z_TORQUE_GAIN,
                pipe_impedance,
                highpass_s: Z_TORQUE_HIGHPASS_S,
                torque_limit_n_m: None,
            },
        };
        t.validate()?;
        Ok(t)
    }

    /// A named tuning with the published gains (soft tunings at `f_c_hz`, K_p = 4ζ_p).
    pub fn tuned(
        tuning: Tuning,
        inertia_kg_m2: f64,
        pipe_impedance: f64,
        f_c_hz: f64,
    ) -> Result<Self> {
        match tuning {
            Tuning::Rigid => Ok(Self::rigid()),
            Tuning::Stiff => Self::stiff(inertia_kg_m2, pipe_impedance),
            Tuning::SoftTorque | Tuning::SoftSpeed => {
                Self::soft(inertia_kg_m2, pipe_impedance, SOFT_KP_FACTOR, f_c_hz)
            }
            Tuning::ZTorque => Self::z_torque(inertia_kg_m2, pipe_impedance),
        }
    }

    /// The same top drive with a torque limit (ignored by `rigid`).
    pub fn with_torque_limit(mut self, limit_n_m: Option<f64>) -> Result<Self> {
        match &mut self.controller {
            Controller::Rigid => {}
            Controller::Pi {
                torque_limit_n_m, ..
            }
            | Controller::ZTorque {
                torque_limit_n_m, ..
            } => *torque_limit_n_m = limit_n_m,
        }
        self.validate()?;
        Ok(self)
    }

    /// Check the values; the error names the rig-file key (`top_drive.kp`, …).
    pub fn validate(&self) -> Result<()> {
        if matches!(self.controller, Controller::Rigid) {
            return Ok(());
        }
        positive("top_drive.inertia_kg_m2", self.inertia_kg_m2)?;
        let nonneg =
            |name: &str, v: f64| crate::params::dimensionless::check(name, v, |x| x >= 0.0, ">= 0");
        match self.controller {
            Controller::Rigid => {}
            Controller::Pi {
                kp,
                ki,
                torque_limit_n_m,
            } => {
                nonneg("top_drive.kp", kp)?;
                nonneg("top_drive.ki", ki)?;
                if let Some(l) = torque_limit_n_m {
                    positive("top_drive.torque_limit_n_m", l)?;
                }
            }
            Controller::ZTorque {
                kp,
                ki,
                gain,
                pipe_impedance,
                highpass_s,
                torque_limit_n_m,
            } => {
                nonneg("top_drive.kp", kp)?;
                nonneg("top_drive.ki", ki)?;
                nonneg("top_drive.z_gain", gain)?;
                positive("pipe impedance", pipe_impedance)?;
                positive("top_drive.highpass_s", highpass_s)?;
                if let Some(l) = torque_limit_n_m {
                    positive("top_drive.torque_limit_n_m", l)?;
                }
            }
        }
        Ok(())
    }

    /// (K_p, K_i), `None` for a rigid top.
    pub fn gains(&self) -> Option<(f64, f64)> {
        match self.controller {
            Controller::Rigid => None,
            Controller::Pi { kp, ki, .. } | Controller::ZTorque { kp, ki, .. } => Some((kp, ki)),
        }
    }

    /// The boundary impedance Z_td(s) (N·m·s; module doc), `None` for a rigid top (∞).
    pub fn impedance(&self, s: Complex64) -> Option<Complex64> {
        match self.controller {
            Controller::Rigid => None,
            Controller::Pi { kp, ki, .. } => Some(self.inertia_kg_m2 * s + kp + ki / s),
            Controller::ZTorque {
                kp,
                ki,
                gain,
                pipe_impedance,
                highpass_s,
                ..
            } => {
                let c = kp + ki / s;
                let h = gain / pipe_impedance * s * highpass_s / (1.0 + s * highpass_s);
                Some((self.inertia_kg_m2 * s + c) / (1.0 + c * h))
            }
        }
    }

    /// The reflection coefficient r(s) = (Z_td − ζ_p)/(Z_td + ζ_p) of a downgoing torsional
    /// wave in a pipe of impedance ζ_p = J√(Gρ); 1 for a rigid top.
    pub fn reflection(&self, s: Complex64, pipe_impedance: f64) -> Complex64 {
        match self.impedance(s) {
            None => Complex64::new(1.0, 0.0),
            Some(z) => (z - pipe_impedance) / (z + pipe_impedance),
        }
    }
}

/// ζ = J√(Gρ) (N·m·s), the characteristic torsional impedance of a pipe of polar moment J
/// (m⁴), shear modulus G (Pa) and density ρ (kg/m³) (deep_strings.md §1.1: JG/c, c = √(G/ρ)).
pub fn pipe_impedance(polar_moment_m4: f64, shear_modulus_pa: f64, density_kg_per_m3: f64) -> f64 {
    polar_moment_m4 * (shear_modulus_pa * density_kg_per_m3).sqrt()
}

/// The `[top_drive]` table of a rig file.
///
/// ```toml
/// [top_drive]
/// controller = "soft_torque"   # rigid, stiff, soft_torque, soft_speed, z_torque
/// inertia_kg_m2 = 2900.0
/// # optional: kp (N·m·s/rad), ki (N·m/rad) replace the tuning's gains; f_c_hz the soft
/// # tunings' frequency (default: the string's first torsional mode); torque_limit_n_m;
/// # kp_factor (K_p/ζ_p of the soft tunings, default 4); z_gain, highpass_s (z_torque)
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopDriveSpec {
    /// The tuning.
    pub controller: Tuning,
    /// I_TD (kg·m²); required unless `rigid`.
    pub inertia_kg_m2: Option<f64>,
    /// K_p (N·m·s/rad), replacing the tuning's.
    pub kp: Option<f64>,
    /// K_i (N·m/rad), replacing the tuning's.
    pub ki: Option<f64>,
    /// K_p/ζ_p of the soft tunings (default 4).
    pub kp_factor: Option<f64>,
    /// f_c (Hz) of the soft tunings (default: the string's first torsional mode).
    pub f_c_hz: Option<f64>,
    /// Motor torque limit (N·m).
    pub torque_limit_n_m: Option<f64>,
    /// Z-torque's γ (default 0.25).
    pub z_gain: Option<f64>,
    /// Z-torque's high-pass time constant (s, default 20).
    pub highpass_s: Option<f64>,
}

/// Largest accepted I_TD (kg·m²) and gains: far beyond any rig, where the coefficients of the
/// characteristic function stop being resolved in double precision.
pub const MAX_TOP_DRIVE_VALUE: f64 = 1e12;

impl TopDriveSpec {
    /// A spec of a tuning with every option at its default.
    pub fn of(controller: Tuning, inertia_kg_m2: Option<f64>) -> Self {
        Self {
            controller,
            inertia_kg_m2,
            kp: None,
            ki: None,
            kp_factor: None,
            f_c_hz: None,
            torque_limit_n_m: None,
            z_gain: None,
            highpass_s: None,
        }
    }

    /// Check the ranges; the error names the key (`top_drive.inertia_kg_m2`, …).
    pub fn validate(&self) -> Result<()> {
        let range = |name: &str, v: Option<f64>, lo_open: f64| -> Result<()> {
            match v {
                None => Ok(()),
                Some(x) => crate::params::dimensionless::check(
                    &format!("top_drive.{name}"),
                    x,
                    |x| x > lo_open && x <= MAX_TOP_DRIVE_VALUE,
                    &format!("in ({lo_open}, {MAX_TOP_DRIVE_VALUE:e}]"),
                ),
            }
        };
        if self.controller != Tuning::Rigid && self.inertia_kg_m2.is_none() {
            return Err(Error::InvalidTopDrive(format!(
                "top_drive.inertia_kg_m2 is required for controller = \"{}\"",
                self.controller.name()
            )));
        }
        range("inertia_kg_m2", self.inertia_kg_m2, 0.0)?;
        for (name, v) in [("kp", self.kp), ("ki", self.ki)] {
            if let Some(x) = v {
                crate::params::dimensionless::check(
                    &format!("top_drive.{name}"),
                    x,
                    |x| (0.0..=MAX_TOP_DRIVE_VALUE).contains(&x),
                    &format!("in [0, {MAX_TOP_DRIVE_VALUE:e}]"),
                )?;
            }
        }
        range("kp_factor", self.kp_factor, 0.0)?;
        range("f_c_hz", self.f_c_hz, 0.0)?;
        range("torque_limit_n_m", self.torque_limit_n_m, 0.0)?;
        range("highpass_s", self.highpass_s, 0.0)?;
        if let Some(g) = self.z_gain {
            crate::params::dimensionless::check(
                "top_drive.z_gain",
                g,
                |x| (0.0..=10.0).contains(&x),
                "in [0, 10]",
            )?;
        }
        Ok(())
    }

    /// The top drive for a string with top-pipe impedance ζ_p (N·m·s) and first torsional
    /// mode `first_mode_hz` (the default f_c).
    pub fn top_drive(&self, pipe_impedance: f64, first_mode_hz: f64) -> Result<TopDrive> {
        self.validate()?;
        let inertia = self.inertia_kg_m2.unwrap_or(0.0);
        let f_c = self.f_c_hz.unwrap_or(first_mode_hz);
        let mut td = match self.controller {
            Tuning::SoftTorque | Tuning::SoftSpeed => TopDrive::soft(
                inertia,
                pipe_impedance,
                self.kp_factor.unwrap_or(SOFT_KP_FACTOR),
                f_c,
            )?,
            t => TopDrive::tuned(t, inertia, pipe_impedance, f_c)?,
        };
        match &mut td.controller {
            Controller::Rigid => {}
            Controller::Pi { kp, ki, .. } => {
                *kp = self.kp.unwrap_or(*kp);
                *ki = self.ki.unwrap_or(*ki);
            }
            Controller::ZTorque {
                kp,
                ki,
                gain,
                highpass_s,
                ..
            } => {
                *kp = self.kp.unwrap_or(*kp);
                *ki = self.ki.unwrap_or(*ki);
                *gain = self.z_gain.unwrap_or(*gain);
                *highpass_s = self.highpass_s.unwrap_or(*highpass_s);
            }
        }
        td.with_torque_limit(self.torque_limit_n_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ZETA: f64 = 498.2;
    const I_TD: f64 = 2900.0;

    fn r_at(td: &TopDrive, f_hz: f64) -> Complex64 {
        td.reflection(Complex64::new(0.0, 2.0 * PI * f_hz), ZETA)
    }

    /// Golden-section minimum of a unimodal f on [a, b].
    fn golden_min(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        while (b - a).abs() > 1e-12 * b.abs() {
            if f(c) < f(d) {
                b = d;
            } else {
                a = c;
            }
            c = b - g * (b - a);
            d = a + g * (b - a);
        }
        0.5 * (a + b)
    }

    #[test]
    fn soft_torque_reflection_is_smallest_at_f_c_with_the_closed_form_depth() {
        for f_c in [0.1, 0.2, 0.226, 0.45] {
            let td = TopDrive::tuned(Tuning::SoftTorque, I_TD, ZETA, f_c).unwrap();
            // a fine bracket: scan, then golden section around the smallest sample
            let fs: Vec<f64> = (1..2000).map(|k| k as f64 * 1e-3).collect();
            let k = (0..fs.len())
                .min_by(|&i, &j| r_at(&td, fs[i]).norm().total_cmp(&r_at(&td, fs[j]).norm()))
                .unwrap();
            let f_min = golden_min(|f| r_at(&td, f).norm(), fs[k - 1], fs[k + 1]);
            assert!((f_min / f_c - 1.0).abs() < 0.02, "{f_min} vs {f_c}");
            let (kp, _) = td.gains().unwrap();
            let closed = (kp - ZETA).abs() / (kp + ZETA);
            assert!((r_at(&td, f_c).norm() - closed).abs() < 1e-12);
            assert!((closed - 0.6).abs() < 1e-12);
        }
    }

    #[test]
    fn reflection_table_of_deep_strings_2_2() {
        let f = [0.05, 0.1, 0.2, 0.3, 0.5];
        let rows: [(TopDrive, [&str; 5]); 4] = [
            (
                TopDrive::pi(I_TD, 38e3, 100e3).unwrap(),
                ["1.000", "0.999", "0.995", "0.990", "0.981"],
            ),
            (
                TopDrive::pi(I_TD, 50.0 * ZETA, 5.0 * I_TD).unwrap(),
                ["0.991", "0.977", "0.964", "0.961", "0.962"],
            ),
            (
                TopDrive::tuned(Tuning::SoftTorque, I_TD, ZETA, 0.2).unwrap(),
                ["0.990", "0.943", "0.600", "0.862", "0.969"],
            ),
            (
                TopDrive::soft(I_TD, ZETA, 1.0, 0.2).unwrap(),
                ["0.997", "0.984", "0.000", "0.950", "0.992"],
            ),
        ];
        for (td, want) in &rows {
            for (fk, w) in f.iter().zip(want) {
                assert_eq!(
                    format!("{:.3}", r_at(td, *fk).norm()),
                    *w,
                    "{td:?} at {fk} Hz"
                );
            }
        }
        // the printed phases (degrees, rounded)
        let deg = |td: &TopDrive, fk: f64| r_at(td, fk).arg().to_degrees().round() as i64;
        let soft = &rows[2].0;
        assert_eq!(
            [deg(soft, 0.05), deg(soft, 0.1), deg(soft, 0.3)],
            [-4, -9, 13]
        );
        assert_eq!(deg(&rows[3].0, 0.3), 18);
    }

    #[test]
    fn z_torque_tends_to_the_impedance_of_its_correction() {
        // ideal tracking (inner gains → ∞): Z_td → 1/H(s) = (ζ_p/γ)·(1 + s t_hp)/(s t_hp), i.e.
        // ≈ ζ_p/γ = 4ζ_p inside the high-pass band
        let mut td = TopDrive::z_torque(I_TD, ZETA).unwrap();
        let s = Complex64::new(0.0, 2.0 * PI * 0.2);
        let ideal =
            ZETA / Z_TORQUE_GAIN * (1.0 + s * Z_TORQUE_HIGHPASS_S) / (s * Z_TORQUE_HIGHPASS_S);
        let mut errors = Vec::new();
        for scale in [1.0, 1e2, 1e4, 1e6] {
            if let Controller::ZTorque { kp, ki, .. } = &mut td.controller {
                *kp = STIFF_KP_FACTOR_S4NDOF * ZETA * scale;
                *ki = STIFF_KI_PER_INERTIA * I_TD * scale;
            }
            errors.push((td.impedance(s).unwrap() / ideal - 1.0).norm());
        }
        for w in errors.windows(2) {
            assert!(w[1] < w[0] / 50.0, "{errors:?}");
        }
        assert!(errors[3] < 1e-5, "{errors:?}");
        // with the published inner gains it absorbs at 0.2 Hz, unlike the stiff PI
        let published = TopDrive::z_torque(I_TD, ZETA).unwrap();
        let stiff = TopDrive::stiff(I_TD, ZETA).unwrap();
        assert!(r_at(&published, 0.2).norm() < 0.8 && r_at(&stiff, 0.2).norm() > 0.95);
        // a rigid top reflects fully
        assert_eq!(
            TopDrive::rigid().reflection(Complex64::new(0.0, 1.0), ZETA),
            1.0.into()
        );
    }

    #[test]
    fn specs_are_validated_with_the_key() {
        let mut s = TopDriveSpec::of(Tuning::SoftTorque, Some(-1.0));
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "top_drive.inertia_kg_m2 must be in (0, 1e12], got -1"
        );
        s.inertia_kg_m2 = None;
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "top_drive.inertia_kg_m2 is required for controller = \"soft_torque\""
        );
        s.inertia_kg_m2 = Some(I_TD);
        s.f_c_hz = Some(0.0);
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "top_drive.f_c_hz must be in (0, 1e12], got 0"
        );
        s.f_c_hz = None;
        let td = s.top_drive(ZETA, 0.2).unwrap();
        let w = 2.0 * PI * 0.2;
        assert_eq!(td.gains(), Some((4.0 * ZETA, w * w * I_TD)));
        assert!(
            Tuning::from_name("soft")
                .unwrap_err()
                .to_string()
                .contains("soft_torque")
        );
    }
}
