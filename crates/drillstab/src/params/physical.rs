//! Physical parameters in SI units, the steady state of §2.1, and the conversion to the
//! dimensionless groups (eqs. 16–22 with the corrections of ERRATA §1, §3 and §7).

use super::dimensionless::{DimensionlessParams, check};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Bit, rock, lumped drill string and rig, in SI units (names carry the unit).
///
/// The bit-rock law is Detournay & Defourny's (eqs. 1–5): cutting forces proportional to the
/// depth of cut per blade `d` (intensity `s`, inclination `ζ`), frictional contact on wear
/// flats of length `ℓ` (contact stress `σ`, friction `μ`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalParams {
    /// Bit radius a (m).
    pub bit_radius_m: f64,
    /// Number of blades N.
    pub n_blades: u32,
    /// Intrinsic specific energy s (Pa) (the paper's ε in eq. 22).
    pub intrinsic_specific_energy_pa: f64,
    /// ζ, ratio of normal to tangential cutting force (eq. 1).
    pub cutting_force_ratio: f64,
    /// Maximum contact stress σ at the wear flat (Pa) (eq. 2).
    pub contact_strength_pa: f64,
    /// Friction coefficient μ at the wear flat (eq. 2).
    pub friction_coefficient: f64,
    /// Wear-flat length ℓ (m) (eq. 2).
    pub wear_flat_length_m: f64,
    /// Axial stiffness of the string k_A (N/m).
    pub axial_stiffness_n_per_m: f64,
    /// Torsional stiffness of the string k_T (N·m/rad).
    pub torsional_stiffness_n_m_per_rad: f64,
    /// Bit-side mass m (kg).
    pub mass_kg: f64,
    /// Bit-side moment of inertia I (kg·m²).
    pub inertia_kg_m2: f64,
    /// Axial damping β_A (N·s/m).
    pub axial_damping_n_s_per_m: f64,
    /// Torsional damping β_T (N·m·s/rad).
    pub torsional_damping_n_m_s_per_rad: f64,
    /// Rotary speed imposed by the rig Ω_rot (rad/s).
    pub rotary_speed_rad_per_s: f64,
    /// Feed velocity imposed by the rig V₀ (m/s).
    pub feed_velocity_m_per_s: f64,
}

/// The steady state of eqs. (3)–(5), (8)–(9): constant rotation and feed, no vibration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// Depth of cut per blade d₀ = 2πV₀/(NΩ_rot) (m) (eq. 9).
    pub depth_of_cut_m: f64,
    /// Cutting weight W_c = ζsaNd₀ (N) (eq. 4).
    pub cutting_weight_n: f64,
    /// Friction weight W_f = σaNℓ (N) (eq. 5).
    pub friction_weight_n: f64,
    /// Weight on bit W₀ = W_c + W_f (N) (eq. 3).
    pub weight_on_bit_n: f64,
    /// Cutting torque T_c = aW_c/(2ζ) (N·m) (eq. 4).
    pub cutting_torque_n_m: f64,
    /// Friction torque T_f = μaW_f/2 (N·m) (eq. 5).
    pub friction_torque_n_m: f64,
    /// Torque on bit T₀ = T_c + T_f (N·m) (eq. 3).
    pub torque_on_bit_n_m: f64,
    /// Torsional natural frequency ω_T = √(k_T/I) (rad/s) (eq. 17).
    pub torsional_frequency_rad_per_s: f64,
    /// Axial natural frequency ω_A = √((k_A + ζsaN)/m) (rad/s) (eq. 22).
    pub axial_frequency_rad_per_s: f64,
}

impl PhysicalParams {
    /// Check every field: the error names the field and the allowed range.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| check(name, v, |x| x > 0.0, "> 0");
        let nonneg = |name: &str, v: f64| check(name, v, |x| x >= 0.0, ">= 0");
        pos("bit_radius_m", self.bit_radius_m)?;
        if self.n_blades == 0 {
            return Err(Error::invalid("n_blades", 0.0, "an integer >= 1"));
        }
        pos(
            "intrinsic_specific_energy_pa",
            self.intrinsic_specific_energy_pa,
        )?;
        pos("cutting_force_ratio", self.cutting_force_ratio)?;
        nonneg("contact_strength_pa", self.contact_strength_pa)?;
        nonneg("friction_coefficient", self.friction_coefficient)?;
        nonneg("wear_flat_length_m", self.wear_flat_length_m)?;
        nonneg("axial_stiffness_n_per_m", self.axial_stiffness_n_per_m)?;
        pos(
            "torsional_stiffness_n_m_per_rad",
            self.torsional_stiffness_n_m_per_rad,
        )?;
        pos("mass_kg", self.mass_kg)?;
        pos("inertia_kg_m2", self.inertia_kg_m2)?;
        nonneg("axial_damping_n_s_per_m", self.axial_damping_n_s_per_m)?;
        nonneg(
            "torsional_damping_n_m_s_per_rad",
            self.torsional_damping_n_m_s_per_rad,
        )?;
        pos("rotary_speed_rad_per_s", self.rotary_speed_rad_per_s)?;
        nonneg("feed_velocity_m_per_s", self.feed_velocity_m_per_s)?;
        Ok(())
    }

    /// ζsaN: the axial stiffness of the cutting process (N/m) (§3.1).
    pub fn cutting_stiffness_n_per_m(&self) -> f64 {
        self.cutting_force_ratio
            * self.intrinsic_specific_energy_pa
            * self.bit_radius_m
            * f64::from(self.n_blades)
    }

    /// The steady state (eqs. 3–5, 8–9) and the natural frequencies (eqs. 17, 22).
    pub fn steady_state(&self) -> Result<SteadyState> {
        self.validate()?;
        let n = f64::from(self.n_blades);
        let (a, s, zeta) = (
            self.bit_radius_m,
            self.intrinsic_specific_energy_pa,
            self.cutting_force_ratio,
        );
        let d0 = 2.0 * PI * self.feed_velocity_m_per_s / (n * self.rotary_speed_rad_per_s);
        let w_c = zeta * s * a * n * d0;
        let w_f = self.contact_strength_pa * a * n * self.wear_flat_length_m;
        let t_c = a * w_c / (2.0 * zeta);
        let t_f = 0.5 * self.friction_coefficient * a * w_f;
        Ok(SteadyState {
            depth_of_cut_m: d0,
            cutting_weight_n: w_c,
            friction_weight_n: w_f,
            weight_on_bit_n: w_c + w_f,
            cutting_torque_n_m: t_c,
            friction_torque_n_m: t_f,
            torque_on_bit_n_m: t_c + t_f,
            torsional_frequency_rad_per_s: (self.torsional_stiffness_n_m_per_rad
                / self.inertia_kg_m2)
                .sqrt(),
            axial_frequency_rad_per_s: ((self.axial_stiffness_n_per_m
                + self.cutting_stiffness_n_per_m())
                / self.mass_kg)
                .sqrt(),
        })
    }

    /// The dimensionless groups (eqs. 16–22, ERRATA §1, §3, §7):
    /// ν = ω_T/ω_A, κ = k_A/(k_A + ζsaN), c_A = β_A/(2mω_A), c_T = β_T/(2Iω_T),
    /// Ψ = Nψ/(2π) with ψ = s a² N d₀/(2k_T) (the dimensionally consistent eq. 17), Ω = Ω_rot/ω_T.
    pub fn to_dimensionless(&self) -> Result<DimensionlessParams> {
        let ss = self.steady_state()?;
        let n = f64::from(self.n_blades);
        let k_cut = self.cutting_stiffness_n_per_m();
        let psi_small =
            self.intrinsic_specific_energy_pa * self.bit_radius_m.powi(2) * n * ss.depth_of_cut_m
                / (2.0 * self.torsional_stiffness_n_m_per_rad);
        let p = DimensionlessParams {
            n_blades: self.n_blades,
            nu: ss.torsional_frequency_rad_per_s / ss.axial_frequency_rad_per_s,
            kappa: self.axial_stiffness_n_per_m / (self.axial_stiffness_n_per_m + k_cut),
            c_axial: self.axial_damping_n_s_per_m
                / (2.0 * self.mass_kg * ss.axial_frequency_rad_per_s),
            c_torsional: self.torsional_damping_n_m_s_per_rad
                / (2.0 * self.inertia_kg_m2 * ss.torsional_frequency_rad_per_s),
            psi: n * psi_small / (2.0 * PI),
            omega: self.rotary_speed_rad_per_s / ss.torsional_frequency_rad_per_s,
        };
        p.validate()?;
        Ok(p)
    }

    /// The inverse of [`Self::to_dimensionless`]: keep the bit, the rock, k_T and I of
    /// `reference`, and set k_A, m, β_A, β_T, Ω_rot and V₀ so that the groups equal `p`.
    ///
    /// κ = 1 needs an infinitely stiff string and is rejected.
    pub fn from_dimensionless(p: &DimensionlessParams, reference: &PhysicalParams) -> Result<Self> {
        p.validate()?;
        reference.validate()?;
        if p.n_blades != reference.n_blades {
            return Err(Error::invalid(
                "blades",
                f64::from(p.n_blades),
                &format!("equal to the reference bit's {}", reference.n_blades),
            ));
        }
        if p.kappa >= 1.0 {
            return Err(Error::invalid(
                "kappa",
                p.kappa,
                "< 1 for a physical string",
            ));
        }
        let mut out = *reference;
        let n = f64::from(p.n_blades);
        let k_cut = reference.cutting_stiffness_n_per_m();
        let k_total = k_cut / (1.0 - p.kappa);
        let omega_t = (reference.torsional_stiffness_n_m_per_rad / reference.inertia_kg_m2).sqrt();
        let omega_a = omega_t / p.nu;
        out.axial_stiffness_n_per_m = p.kappa * k_total;
        out.mass_kg = k_total / (omega_a * omega_a);
        out.axial_damping_n_s_per_m = 2.0 * out.mass_kg * omega_a * p.c_axial;
        out.torsional_damping_n_m_s_per_rad =
            2.0 * reference.inertia_kg_m2 * omega_t * p.c_torsional;
        out.rotary_speed_rad_per_s = p.omega * omega_t;
        let psi_small = 2.0 * PI * p.psi / n;
        let d0 = 2.0 * reference.torsional_stiffness_n_m_per_rad * psi_small
            / (reference.intrinsic_specific_energy_pa * reference.bit_radius_m.powi(2) * n);
        out.feed_velocity_m_per_s = d0 * n * out.rotary_speed_rad_per_s / (2.0 * PI);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::presets;
    use approx::assert_relative_eq;

    #[test]
    fn steady_state_matches_eqs_3_to_9_by_hand() {
        let p = presets::rgd_physical();
        let ss = p.steady_state().unwrap();
        // d0 = 2*pi*V0/(N*Omega_rot), computed by hand for V0 = 0.01 m/s... see preset.
        let d0 = 2.0 * PI * p.feed_velocity_m_per_s / (4.0 * p.rotary_speed_rad_per_s);
        assert_relative_eq!(ss.depth_of_cut_m, d0, max_relative = 1e-15);
        // T_c / W_c = a / (2 zeta) (eq. 4), T_f / W_f = mu a / 2 (eq. 5)
        assert_relative_eq!(
            ss.cutting_torque_n_m / ss.cutting_weight_n,
            p.bit_radius_m / (2.0 * p.cutting_force_ratio),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            ss.friction_torque_n_m / ss.friction_weight_n,
            p.friction_coefficient * p.bit_radius_m / 2.0,
            max_relative = 1e-14
        );
    }

    #[test]
    fn psi_equals_errata_7_weight_form() {
        // ERRATA §7: Psi = N a (W0 - Wf) / (4 pi zeta k_T)
        let p = presets::rgd_physical();
        let ss = p.steady_state().unwrap();
        let d = p.to_dimensionless().unwrap();
        let psi = 4.0 * p.bit_radius_m * (ss.weight_on_bit_n - ss.friction_weight_n)
            / (4.0 * PI * p.cutting_force_ratio * p.torsional_stiffness_n_m_per_rad);
        assert_relative_eq!(d.psi, psi, max_relative = 1e-13);
    }

    #[test]
    fn physical_dimensionless_physical_round_trip() {
        let p = presets::rgd_physical();
        let d = p.to_dimensionless().unwrap();
        let back = PhysicalParams::from_dimensionless(&d, &p).unwrap();
        for (a, b) in [
            (back.axial_stiffness_n_per_m, p.axial_stiffness_n_per_m),
            (back.mass_kg, p.mass_kg),
            (back.axial_damping_n_s_per_m, p.axial_damping_n_s_per_m),
            (
                back.torsional_damping_n_m_s_per_rad,
                p.torsional_damping_n_m_s_per_rad,
            ),
            (back.rotary_speed_rad_per_s, p.rotary_speed_rad_per_s),
            (back.feed_velocity_m_per_s, p.feed_velocity_m_per_s),
        ] {
            assert_relative_eq!(a, b, max_relative = 1e-12);
        }
    }

    #[test]
    fn bad_physical_values_are_named() {
        let mut p = presets::rgd_physical();
        p.mass_kg = -3.0;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "mass_kg must be > 0, got -3"
        );
    }
}
