//! Named parameter sets. There is no `Default`: pick the set that says what it is.

use super::{DimensionlessParams, PhysicalParams};

/// The paper's "gas extraction" values (§2.3: ν ∼ 0.1, κ ∼ 0.01, c_A ∼ c_T ∼ 0.05, Ψ ∼ 10),
/// with N = 4 and Ω = 1 (rotary speed equal to the torsional natural frequency).
pub fn paper_typical() -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa: 0.01,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 10.0,
        omega: 1.0,
    }
}

/// The point of the core issue's CLI example (`drillstab roots --kappa 0.5 --psi 2 --omega 1`).
pub fn cli_example() -> DimensionlessParams {
    DimensionlessParams {
        kappa: 0.5,
        psi: 2.0,
        ..paper_typical()
    }
}

/// A lumped oil-well rig with the Richard–Germay–Detournay geometry (ERRATA §7):
/// k_T ≈ 938 N·m/rad, I ≈ 116 kg·m², m ≈ 3.4×10⁴ kg, k_A ≈ 7×10⁵ N/m, a = 0.108 m, N = 4,
/// s = 60 MPa, ζ = 0.6, σ = 60 MPa, μ = 0.6. Damping is set to c_A = c_T = 0.05 and the
/// operating point to 60 RPM and 10 m/h; the wear-flat length 1 mm is an assumption.
pub fn rgd_physical() -> PhysicalParams {
    let (k_t, inertia, mass, k_a): (f64, f64, f64, f64) = (938.0, 116.0, 3.4e4, 7.0e5);
    let k_cut = 0.6 * 60.0e6 * 0.108 * 4.0;
    let omega_t: f64 = (k_t / inertia).sqrt();
    let omega_a: f64 = ((k_a + k_cut) / mass).sqrt();
    PhysicalParams {
        bit_radius_m: 0.108,
        n_blades: 4,
        intrinsic_specific_energy_pa: 60.0e6,
        cutting_force_ratio: 0.6,
        contact_strength_pa: 60.0e6,
        friction_coefficient: 0.6,
        wear_flat_length_m: 1.0e-3,
        axial_stiffness_n_per_m: k_a,
        torsional_stiffness_n_m_per_rad: k_t,
        mass_kg: mass,
        inertia_kg_m2: inertia,
        axial_damping_n_s_per_m: 2.0 * mass * omega_a * 0.05,
        torsional_damping_n_m_s_per_rad: 2.0 * inertia * omega_t * 0.05,
        rotary_speed_rad_per_s: 60.0 * 2.0 * std::f64::consts::PI / 60.0,
        feed_velocity_m_per_s: 10.0 / 3600.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgd_groups_are_the_errata_values() {
        // ERRATA §7 quotes nu ≈ 0.13 and kappa ≈ 0.04 for this rig.
        let d = rgd_physical().to_dimensionless().unwrap();
        assert!((d.nu - 0.13).abs() < 0.005, "nu = {}", d.nu);
        assert!((d.kappa - 0.043).abs() < 0.002, "kappa = {}", d.kappa);
        assert!((d.c_axial - 0.05).abs() < 1e-12 && (d.c_torsional - 0.05).abs() < 1e-12);
    }
}
