//! The top drive as the distributed string's top boundary (issue 12 on the wave model).
//!
//! The distributed model's torsional top is an impedance T(0) = −Z_top(s)·Ω(0), T(0) the
//! torque of the top drive on the pipe and Ω(0) the speed perturbation at the top
//! ([`super::Impedance`]). A top drive ([`crate::top_drive::TopDrive`]) enters there as its
//! boundary impedance Z_td(s) written as a ratio of polynomials, so the closed loop, its
//! quasi-polynomial and the essential spectrum need no other change: a downgoing torsional
//! wave in the top pipe (impedance ζ_t = J√(Gρ)) is reflected with the frequency-dependent
//! r(s) = (Z_td(s) − ζ_t)/(Z_td(s) + ζ_t) (deep_strings.md §2.1; issue 12), which is the
//! constant η of `[distributed] top_reflection` made a function of s.
//!
//! ## Z_td as a ratio of polynomials
//!
//! The top drive obeys I_TD s ω = τ_m − τ_p, τ_p = T(0) the pipe torque (Aarsnes & Shor 2018
//! eqs. 7–10), with perturbations of the set point zero.
//!
//! **PI.** τ_m = −C(s) ω, C = K_p + K_i/s, so T(0) = −(I_TD s + C) ω:
//!
//! ```text
//! Z_td = (K_i + K_p s + I_TD s²) / s          (K_i > 0)
//! Z_td = K_p + I_TD s                          (K_i = 0: the common factor s cancelled)
//! ```
//!
//! **Z-torque** (Simulator4nDOF type 3; deep_strings.md §2.1). The speed reference is
//! corrected by the measured pipe torque over the pipe impedance, high-passed:
//! e = −ω − γ τ̂_p/ζ_p, τ̂_p = H₀(s) τ_p, H₀ = s t_hp/(1 + s t_hp), and τ_m = C(s)·e. Then
//! I_TD s ω = −C ω − C (γ/ζ_p) H₀ τ_p − τ_p, i.e. with H = (γ/ζ_p)H₀
//!
//! ```text
//! τ_p = −(I_TD s + C)/(1 + C H) · ω,   so   Z_td = (I_TD s + C)/(1 + C H)
//!     = ζ_p (K_i + K_p s + I_TD s²)(1 + t_hp s)
//!       / ( s·[(ζ_p + γ t_hp K_i) + t_hp (ζ_p + γ K_p) s] )          (K_i > 0)
//!     = ζ_p (K_p + I_TD s)(1 + t_hp s) / ((ζ_p + t_hp (ζ_p + γ K_p) s))  (K_i = 0)
//! ```
//!
//! It is [`crate::top_drive::TopDrive::impedance`] multiplied out (tested equal at random s).
//! With ideal tracking (C → ∞) Z_td → 1/H = (ζ_p/γ)(1 + s t_hp)/(s t_hp): ≈ 4ζ_p (|r| = 0.6) for
//! γ = 0.25 inside the high-pass band; at high frequency Z_td → ζ_p I_TD s/(ζ_p + γK_p), an
//! inertia (r → 1), so the essential spectrum of the string is that of a rigid top.
//!
//! **Static behaviour.** With K_i > 0 (and always for a rigid top) Z_td(0) = ∞: the top holds
//! the angle, D(0) ≠ 0 and only the closed loop's structural zero is deflated. With K_i = 0
//! Z_td(0) is finite: the whole string may turn by a constant angle (a drift root at 0 of the
//! physical D, the one deflated). Under a hook load the axial top is free as well, which would
//! make 0 a double root: refused (`top_drive.ki must be > 0 ...`).
//!
//! ## Tuning on the wave string
//!
//! The soft tunings (K_i = (2πf_c)² I_TD) default f_c to the *distributed* string's first
//! torsional mode, fixed top and free bit (with the `[distributed]` bit inertia), from
//! [`super::natural_frequencies`]: 0.2261 Hz for synthetic Well A, not the lumped ω_T/2π.

use super::exact::ExactLoop;
use super::linear::DistributedModel;
use super::{DampingForm, Impedance, NaturalTop, Wave, WaveSection, natural_frequencies};
use crate::error::{Error, Result};
use crate::params::rig::{Operating, RigDescription};
use crate::quasi::chart::{CriticalConfig, critical_values_by};
use crate::quasi::roots::quasi_stability;
use crate::spectrum::Verdict;
use crate::top_drive::{Controller, TopDrive, TopDriveSpec, Tuning};
use num_complex::Complex64;

impl Impedance {
    /// The boundary impedance Z_td(s) of a top drive as a ratio of polynomials in SI (module
    /// doc): rigid → [`Impedance::rigid`]; PI → (K_i + K_p s + I s²)/s; Z-torque → the
    /// multiplied-out (I s + C)/(1 + CH). The top drive is validated first.
    pub fn top_drive(td: &TopDrive) -> Result<Self> {
        td.validate()?;
        let i = td.inertia_kg_m2;
        Ok(match td.controller {
            Controller::Rigid => Self::rigid(),
            Controller::Pi { kp, ki, .. } => {
                if ki > 0.0 {
                    Self {
                        num: vec![ki, kp, i],
                        den: vec![0.0, 1.0],
                    }
                } else {
                    Self {
                        num: vec![kp, i],
                        den: vec![1.0],
                    }
                }
            }
            Controller::ZTorque {
                kp,
                ki,
                gain,
                pipe_impedance: z,
                highpass_s: t,
                ..
            } => {
                // ζ(1 + t s) times the PI's numerator
                let times = |p: &[f64]| -> Vec<f64> {
                    let mut out = vec![0.0; p.len() + 1];
                    for (k, c) in p.iter().enumerate() {
                        out[k] += z * c;
                        out[k + 1] += z * t * c;
                    }
                    out
                };
                if ki > 0.0 {
                    Self {
                        num: times(&[ki, kp, i]),
                        den: vec![0.0, z + gain * t * ki, t * (z + gain * kp)],
                    }
                } else {
                    Self {
                        num: times(&[kp, i]),
                        den: vec![z, t * (z + gain * kp)],
                    }
                }
            }
        })
    }

    /// Z(s) as a complex number (∞ where the denominator vanishes).
    pub fn value(&self, s: Complex64) -> Complex64 {
        let (n, d) = self.eval(s);
        n / d
    }

    /// The reflection r(s) = (Z − ζ)/(Z + ζ) of a downgoing wave in a section of impedance ζ
    /// at this boundary; 1 for a rigid top (deep_strings.md §2.1).
    pub fn reflection_at(&self, s: Complex64, zeta: f64) -> Complex64 {
        let (n, d) = self.eval(s);
        (n - zeta * d) / (n + zeta * d)
    }
}

/// The distributed string's first torsional natural frequency (Hz) with a fixed top and a
/// free bit end carrying `bit_inertia_kg_m2` (lossless; [`natural_frequencies`]): the soft
/// tunings' default f_c on the wave model.
pub fn first_torsional_mode_hz(sections: &[WaveSection], bit_inertia_kg_m2: f64) -> Result<f64> {
    let w = natural_frequencies(
        sections,
        Wave::Torsional,
        NaturalTop::Fixed,
        bit_inertia_kg_m2,
        1,
    )?;
    Ok(w[0] / (2.0 * std::f64::consts::PI))
}

/// The rig's wave sections (pipe over collars).
pub fn rig_sections(rig: &RigDescription) -> Vec<WaveSection> {
    vec![
        WaveSection::tube(&rig.pipe, &rig.material),
        WaveSection::tube(&rig.collars, &rig.material),
    ]
}

/// The top drive of `spec` (the rig file's `[top_drive]` when `None`) on the rig's
/// *distributed* string: ζ_p of the top pipe section and f_c defaulting to the wave string's
/// first torsional mode ([`first_torsional_mode_hz`], with `[distributed] bit_inertia_kg_m2`).
/// `None` when neither names a controller other than `rigid`.
pub fn rig_top_drive(
    rig: &RigDescription,
    spec: Option<&TopDriveSpec>,
) -> Result<Option<TopDrive>> {
    let Some(spec) = spec.or(rig.top_drive.as_ref()) else {
        return Ok(None);
    };
    if spec.controller == Tuning::Rigid {
        return Ok(None);
    }
    let sections = rig_sections(rig);
    let zeta = sections[0].impedance(Wave::Torsional);
    let bit = rig.distributed.unwrap_or_default().bit_inertia_kg_m2;
    let f1 = first_torsional_mode_hz(&sections, bit)?;
    Ok(Some(spec.top_drive(zeta, f1)?))
}

/// The refusal of a P-only top drive under a hook load (module doc: 0 a double root).
pub(crate) fn check_static(td: &TopDrive, hook_load: bool) -> Result<()> {
    if hook_load && td.gains().is_some_and(|(_, ki)| ki == 0.0) {
        return Err(Error::InvalidTopDrive(
            "top_drive.ki must be > 0 under a hook load (operating.axial_boundary = \"hook_load\"): with K_i = 0 and a free axial top the string drifts in angle and in depth, a double root at 0".into(),
        ));
    }
    Ok(())
}

/// The stick-slip onset weight on bit (N) of the rig's distributed model at each of `rpms`:
/// the first weight in (W_f, `wob_max_n`] where the closed loop in the damping form `form`
/// turns from stable (no root right of 0) to unstable, by [`critical_values_by`] along the
/// weight (scan of `config.scan` points from W_f + 10⁻³(W_max − W_f), then bisection; the
/// exact form's verdicts by [`super::exact::ExactLoop::stability`]); `None` where the
/// string is already unstable at the bottom of the line or stays stable to `wob_max_n`.
/// The rig's own top (`[top_drive]` or `[distributed] top_reflection`) is used, so one call
/// per controller draws its onset line (`map --controllers`).
pub fn onset_wob_along_rpm(
    rig: &RigDescription,
    rpms: &[f64],
    wob_max_n: f64,
    config: &CriticalConfig,
    form: DampingForm,
) -> Result<Vec<Option<f64>>> {
    let w_f = rig.friction_weight_n();
    if !(wob_max_n.is_finite() && wob_max_n > w_f) {
        return Err(Error::InvalidRange {
            name: "wob".into(),
            lo: w_f,
            hi: wob_max_n,
            expected: format!("end above the wear-flat weight W_f = {w_f:.6e} N"),
        });
    }
    let t_u = 1.0 / rig.torsional_frequency()?;
    let lo = w_f + 1e-3 * (wob_max_n - w_f);
    rpms.iter()
        .map(|&rpm| {
            let model = |w: f64| -> Result<DistributedModel> {
                let op = Operating {
                    rpm,
                    weight_on_bit_n: Some(w),
                    rate_of_penetration_m_per_h: None,
                    axial_boundary: rig.operating.and_then(|o| o.axial_boundary),
                };
                DistributedModel::from_rig(rig, Some(op))
            };
            let state = |w: f64| -> Result<(Verdict, Option<usize>)> {
                let m = model(w)?;
                let budget = config.budget.silent();
                match form {
                    DampingForm::HighFrequency => quasi_stability(
                        &m.quasi_polynomial(t_u)?,
                        config.marginal_tolerance,
                        &budget,
                    ),
                    DampingForm::Exact => {
                        ExactLoop::new(&m, t_u, None)?.stability(config.marginal_tolerance, &budget)
                    }
                }
            };
            let found = critical_values_by(&state, "wob", lo, wob_max_n, config)?;
            Ok(found
                .first()
                .filter(|c| c.before == (Verdict::Stable, Some(0)))
                .map(|c| c.value))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::top_drive::TopDrive;

    #[test]
    fn rational_impedance_equals_the_top_drive_formula() {
        // a second method: TopDrive::impedance evaluates (I s + C)/(1 + C H) directly
        let zeta = 498.3;
        let mut uniform = crate::testing::seeded_uniform(12);
        let tds = [
            TopDrive::stiff(2900.0, zeta).unwrap(),
            TopDrive::soft(2900.0, zeta, 4.0, 0.226).unwrap(),
            TopDrive::pi(1500.0, 3e3, 0.0).unwrap(),
            TopDrive::z_torque(2900.0, zeta).unwrap(),
            TopDrive {
                controller: match TopDrive::z_torque(800.0, zeta).unwrap().controller {
                    Controller::ZTorque {
                        kp,
                        gain,
                        pipe_impedance,
                        highpass_s,
                        ..
                    } => Controller::ZTorque {
                        kp,
                        ki: 0.0,
                        gain,
                        pipe_impedance,
                        highpass_s,
                        torque_limit_n_m: None,
                    },
                    _ => unreachable!(),
                },
                inertia_kg_m2: 800.0,
            },
        ];
        for td in &tds {
            let z = Impedance::top_drive(td).unwrap();
            for _ in 0..20 {
                let s = Complex64::new(uniform(-2.0, 2.0), uniform(-20.0, 20.0));
                let want = td.impedance(s).unwrap();
                let got = z.value(s);
                assert!(
                    (got - want).norm() <= 1e-12 * want.norm(),
                    "{td:?} at {s}: {got} vs {want}"
                );
                let r = td.reflection(s, zeta);
                assert!((z.reflection_at(s, zeta) - r).norm() <= 1e-12 * (1.0 + r.norm()));
            }
        }
        assert_eq!(
            Impedance::top_drive(&TopDrive::rigid()).unwrap(),
            Impedance::rigid()
        );
    }
}
