//! Linear stability of the distributed string on the bit: the closed loop as a
//! quasi-polynomial (physical units in, a time unit chosen by the caller out).
//!
//! ## The closed loop
//!
//! The bit (inertia I_b, mass m_b, dashpots β_T, β_A to the hole, all optional) is driven by
//! the string through its dynamic impedance at the bit end, T(L) = −Z_t(s)Ω_b,
//! F(L) = −Z_a(s)V_b ([`super::bit_impedance`]), and cut by the same linearised bit–rock law
//! and regenerative delay as the lumped model (ERRATA §1, §6):
//!
//! ```text
//! δd = (δU − δU(t − t_N)) − g(δφ − δφ(t − t_N)),   g = V₀/Ω₀,  t_N = 2π/(NΩ₀)
//! δW = K_c δd,  K_c = ζ s a N;     δT = K_t δd,  K_t = s a² N/2
//! A_a(s) δU = −K_c E δd·,  A_t(s) δφ = −K_t E δd·     (E = 1 − e^{−s t_N})
//! A_a = m_b s² + β_A s + s Z_a(s),   A_t = I_b s² + β_T s + s Z_t(s)
//! D(s) = A_a A_t + E (K_c A_t − g K_t A_a)                      (coupled)
//! D(s) = A_t − g K_t E                                          (axially rigid bit)
//! ```
//!
//! With Z = N/Dn from the chained transfer matrices (N = M₁₁P − M₁₂Q, Dn = M₂₂Q − M₂₁P for a
//! top impedance P/Q, every matrix scaled by e^{−T_i(s + k/2)} so that, in the high-frequency
//! form, its entries are (1 ± e^{−kT_i}e^{−2sT_i})/2 times ζ^{±1}), A·Dn = s·f with
//! f = (m s + β)Dn + N, an exponential polynomial. Multiplying D by the denominators gives the
//! quasi-polynomial
//!
//! ```text
//! D̂(s) = D·Dn_t       = s f_t − g K_t E Dn_t                          (axially rigid bit)
//! D̂(s) = D·Dn_a·Dn_t/s = s f_a f_t + E (K_c f_t Dn_a − g K_t f_a Dn_t)   (coupled)
//! ```
//!
//! (in λ = s·t_u the code forms t_u·D̂, then scales it so that its largest coefficient is 1).
//! D̂(0) = 0 for every parameter (s f vanishes at 0 and E(0) = 0), and that zero is deflated:
//! the function counted is D̂/λ, i.e. D·Dn_t/s (axially rigid bit) or D·Dn_a·Dn_t/s²
//! (coupled). In the exact damping form ([`super::exact`]) it stands for the drift root when
//! the torsional top is not rigid (D(0) = 0: the string may turn by a constant angle), while
//! with a rigid top D(0) is the static stiffness k_T (k_A k_T coupled) and the zero is Dn's
//! (Dn ∝ s·sinhc γ at s → 0). The high-frequency form has no static stiffness (a rigid top's
//! Z(0) = ζ coth(kT/2)·… is finite), so its D(0) = 0 for every top. Its delays are the sums of
//! round trips 2T_i of the sections (both waves) and t_N; its difference operator is the
//! product of the top coefficients of f_a and f_t, handed to
//! [`QuasiPolynomial::with_factored_operator`] so the essential abscissa is exact (e.g.
//! ln(η)/(2T) − k/2 for one damped section under a reflection η).
//!
//! For one section under a reflection η, no bit lump and an axially rigid bit, D̂/ζ in the
//! time unit T = L/c_t is the preset [`crate::quasi::presets::torsional_wave`] with
//! K = g K_t T/ζ_t = T_c0 N L/(2π c_t ζ_t) and t_N/T = 1/Ω̄₀.

use super::expo::ExpPoly;
use super::{DampingForm, Impedance, Wave, WaveSection, bit_impedance};
use crate::error::{Error, Result};
use crate::params::PhysicalParams;
use crate::quasi::QuasiPolynomial;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Most terms (distinct delays) of the closed loop; above it the model is refused (merge
/// BHA sections of similar impedance, or lump them into the bit's inertia and mass).
pub const MAX_DISTRIBUTED_TERMS: usize = 512;

/// Most sections of a string in the closed loop (2ⁿ delay combinations per wave).
pub const MAX_SECTIONS: usize = 12;

/// Lumps at the bit (SI; all may be 0).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BitLump {
    /// I_b (kg·m²).
    pub inertia_kg_m2: f64,
    /// m_b (kg).
    pub mass_kg: f64,
    /// β_T (N·m·s/rad), to the hole.
    pub torsional_damping_n_m_s_per_rad: f64,
    /// β_A (N·s/m), to the hole.
    pub axial_damping_n_s_per_m: f64,
}

/// The linearised bit–rock law (ERRATA §1, §6) in SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BitRock {
    /// K_c = ζ s a N (N/m): weight per depth of cut.
    pub cutting_stiffness_n_per_m: f64,
    /// K_t = s a² N/2 (N·m/m): torque per depth of cut.
    pub torque_per_depth_n: f64,
    /// g = V₀/Ω₀ (m/rad).
    pub feed_per_radian_m: f64,
    /// t_N = 2π/(NΩ₀) (s).
    pub delay_s: f64,
}

impl BitRock {
    /// The bit–rock law at the operating point of `p` (its string parameters unused).
    pub fn from_physical(p: &PhysicalParams) -> Result<Self> {
        p.validate()?;
        let n = f64::from(p.n_blades);
        Ok(Self {
            cutting_stiffness_n_per_m: p.cutting_stiffness_n_per_m(),
            torque_per_depth_n: 0.5 * p.intrinsic_specific_energy_pa * p.bit_radius_m.powi(2) * n,
            feed_per_radian_m: p.feed_velocity_m_per_s / p.rotary_speed_rad_per_s,
            delay_s: 2.0 * PI / (n * p.rotary_speed_rad_per_s),
        })
    }
}

/// The string, its boundaries and the bit: everything the closed loop needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DistributedModel {
    /// Sections, top to bottom.
    pub sections: Vec<WaveSection>,
    /// Torsional top impedance.
    pub torsional_top: Impedance,
    /// Axial top impedance; `None`: the bit is axially rigid (torsion only).
    pub axial_top: Option<Impedance>,
    /// Distributed torsional damping rate k_t (1/s).
    pub torsional_damping_per_s: f64,
    /// Distributed axial damping rate k_a (1/s).
    pub axial_damping_per_s: f64,
    /// Lumps at the bit.
    pub bit: BitLump,
    /// The bit–rock law.
    pub bit_rock: BitRock,
}

/// The chain's N and Dn for one wave in the variable λ = s·t_u (module doc); section i's
/// round trip is base `first + i` of `bases`.
fn chain(
    sections: &[WaveSection],
    wave: Wave,
    top: &Impedance,
    k: f64,
    t_u: f64,
    bases: usize,
    first: usize,
) -> (ExpPoly, ExpPoly) {
    let scaled = |p: &[f64]| {
        let v: Vec<f64> = p
            .iter()
            .enumerate()
            .map(|(j, c)| c / t_u.powi(j as i32))
            .collect();
        ExpPoly::poly(bases, &v)
    };
    let mut v0 = scaled(&top.num).scale(-1.0);
    let mut v1 = scaled(&top.den);
    for (i, s) in sections.iter().enumerate() {
        let t = s.travel_time(wave);
        let z = s.impedance(wave);
        let x = ExpPoly::base(bases, first + i, (-k * t).exp());
        let plus = ExpPoly::constant(bases, 0.5).add_scaled(&x, 0.5);
        let minus = ExpPoly::constant(bases, 0.5).add_scaled(&x, -0.5);
        let n0 = plus.mul(&v0).add_scaled(&minus.mul(&v1), -z);
        let n1 = minus
            .mul(&v0)
            .scale(-1.0 / z)
            .add_scaled(&plus.mul(&v1), 1.0);
        (v0, v1) = (n0, n1);
    }
    (v0.scale(-1.0), v1)
}

impl DistributedModel {
    /// The distributed model of a rig file at an operating point (the file's own when `op`
    /// is `None`): pipe and collars as wave sections of the rig's material, the torsional top
    /// of `[distributed] top_reflection` (η relative to the pipe's ζ_t) or, when the file has a
    /// `[top_drive]` table with a controller other than `rigid`, that top drive's impedance
    /// Z_td(s) ([`super::top_drive`]; soft tunings at the wave string's first torsional mode;
    /// refused together with a top_reflection other than 1), the axial top
    /// rigid under an imposed feed and free under a hook load (`operating.axial_boundary`),
    /// the bit lumps and damping rates of `[distributed]` (the lumped damping ratios are not
    /// used: the string's damping is distributed), and the same bit–rock law as the lumped
    /// model at the same point ([`BitRock::from_physical`]).
    pub fn from_rig(
        rig: &crate::params::rig::RigDescription,
        op: Option<crate::params::rig::Operating>,
    ) -> Result<Self> {
        rig.validate()?;
        let opts = rig.distributed.unwrap_or_default();
        let physical = rig.physical(op)?;
        let sections = vec![
            WaveSection::tube(&rig.pipe, &rig.material),
            WaveSection::tube(&rig.collars, &rig.material),
        ];
        let zeta = sections[0].impedance(Wave::Torsional);
        let boundary = op
            .or(rig.operating)
            .and_then(|o| o.axial_boundary)
            .unwrap_or_default();
        let axial_top = opts.axial.then(|| match boundary {
            crate::params::AxialBoundary::ImposedFeed => Impedance::rigid(),
            crate::params::AxialBoundary::HookLoad => Impedance::free(),
        });
        let torsional_top = match super::top_drive::rig_top_drive(rig, None)? {
            None => Impedance::reflection(opts.top_reflection, zeta)?,
            Some(td) => {
                if opts.top_reflection != 1.0 {
                    return Err(Error::InvalidTopDrive(format!(
                        "[top_drive] controller = \"{}\" and distributed.top_reflection = {} both set the torsional top: keep one (top_reflection = 1 with a controller)",
                        rig.top_drive.map_or("", |t| t.controller.name()),
                        opts.top_reflection
                    )));
                }
                super::top_drive::check_static(
                    &td,
                    opts.axial && boundary == crate::params::AxialBoundary::HookLoad,
                )?;
                Impedance::top_drive(&td)?
            }
        };
        let model = Self {
            sections,
            torsional_top,
            axial_top,
            torsional_damping_per_s: opts.torsional_damping_per_s,
            axial_damping_per_s: opts.axial_damping_per_s,
            bit: BitLump {
                inertia_kg_m2: opts.bit_inertia_kg_m2,
                mass_kg: opts.bit_mass_kg,
                torsional_damping_n_m_s_per_rad: 0.0,
                axial_damping_n_s_per_m: 0.0,
            },
            bit_rock: BitRock::from_physical(&physical)?,
        };
        model.validate()?;
        Ok(model)
    }

    /// Check sections, impedances, damping, lumps and the bit–rock law.
    pub fn validate(&self) -> Result<()> {
        if self.sections.is_empty() {
            return Err(Error::InvalidSystem(
                "a distributed string needs at least one section".into(),
            ));
        }
        if self.sections.len() > MAX_SECTIONS {
            return Err(Error::TooLarge {
                name: "sections".into(),
                value: self.sections.len() as f64,
                estimate: 2f64.powi(self.sections.len() as i32),
                limit: MAX_SECTIONS as f64,
                reason: format!(
                    "{} sections give up to 2^{} delay combinations per wave (at most {MAX_SECTIONS} sections): merge BHA sections (distributed::merge_sections) or lump them into the bit",
                    self.sections.len(),
                    self.sections.len()
                ),
            });
        }
        for (i, s) in self.sections.iter().enumerate() {
            s.validate(&format!("section {}", i + 1))?;
        }
        self.torsional_top.validate("torsional top")?;
        if let Some(a) = &self.axial_top {
            a.validate("axial top")?;
        }
        let nonneg = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(name, v, "finite and >= 0"))
            }
        };
        nonneg("torsional_damping_per_s", self.torsional_damping_per_s)?;
        nonneg("axial_damping_per_s", self.axial_damping_per_s)?;
        nonneg("bit_inertia_kg_m2", self.bit.inertia_kg_m2)?;
        nonneg("bit_mass_kg", self.bit.mass_kg)?;
        nonneg(
            "bit torsional damping",
            self.bit.torsional_damping_n_m_s_per_rad,
        )?;
        nonneg("bit axial damping", self.bit.axial_damping_n_s_per_m)?;
        let b = &self.bit_rock;
        nonneg("cutting stiffness", b.cutting_stiffness_n_per_m)?;
        nonneg("torque per depth", b.torque_per_depth_n)?;
        nonneg("feed per radian", b.feed_per_radian_m)?;
        if !(b.delay_s.is_finite() && b.delay_s > 0.0) {
            return Err(Error::invalid("t_N", b.delay_s, "finite and > 0"));
        }
        Ok(())
    }

    /// t_u·D̂ of the module doc (D·Dn_t axially rigid, D·Dn_a·Dn_t/s coupled) in λ = s·t_u
    /// (time unit `time_unit_s`), scaled to a largest coefficient 1, zero deflated, with the
    /// difference operator given as its two (one) factors; the high-frequency damping form.
    ///
    /// Refused: more than [`MAX_SECTIONS`] sections or [`MAX_DISTRIBUTED_TERMS`] terms
    /// ([`Error::TooLarge`] `sections`).
    pub fn quasi_polynomial(&self, time_unit_s: f64) -> Result<QuasiPolynomial> {
        self.quasi_polynomial_like(time_unit_s, None)
    }

    /// [`Self::quasi_polynomial`], reusing the difference operator's factors and essential
    /// spectrum of `reference` (the same string, tops and damping at another operating
    /// point: the factors do not depend on the bit–rock law) — the torus search is the
    /// expensive part of building. The factors are checked against this operator.
    pub fn quasi_polynomial_like(
        &self,
        time_unit_s: f64,
        reference: Option<&QuasiPolynomial>,
    ) -> Result<QuasiPolynomial> {
        Ok(self.quasi_polynomial_sized(time_unit_s, reference)?.0)
    }

    /// [`Self::quasi_polynomial_like`] and the overall factor 1/`size` it was scaled by (its
    /// largest coefficient made 1), which the exact damping form ([`super::exact`]) repeats.
    pub(crate) fn quasi_polynomial_sized(
        &self,
        time_unit_s: f64,
        reference: Option<&QuasiPolynomial>,
    ) -> Result<(QuasiPolynomial, f64)> {
        self.validate()?;
        if !(time_unit_s.is_finite() && time_unit_s > 0.0) {
            return Err(Error::invalid("time unit", time_unit_s, "finite and > 0"));
        }
        let t_u = time_unit_s;
        let n = self.sections.len();
        // bases: torsional round trips, axial round trips, the blade delay
        let mut h: Vec<f64> = self
            .sections
            .iter()
            .map(|s| 2.0 * s.travel_time(Wave::Torsional) / t_u)
            .collect();
        h.extend(
            self.sections
                .iter()
                .map(|s| 2.0 * s.travel_time(Wave::Axial) / t_u),
        );
        h.push(self.bit_rock.delay_s / t_u);
        let nb = h.len();
        let e = ExpPoly::constant(nb, 1.0).add_scaled(&ExpPoly::base(nb, 2 * n, 1.0), -1.0);
        let lam = ExpPoly::poly(nb, &[0.0, 1.0]);
        let f_of = |n: &ExpPoly, dn: &ExpPoly, mass: f64, damping: f64| {
            ExpPoly::poly(nb, &[damping, mass / t_u])
                .mul(dn)
                .add_scaled(n, 1.0)
        };
        let (n_t, dn_t) = chain(
            &self.sections,
            Wave::Torsional,
            &self.torsional_top,
            self.torsional_damping_per_s,
            t_u,
            nb,
            0,
        );
        let f_t = f_of(
            &n_t,
            &dn_t,
            self.bit.inertia_kg_m2,
            self.bit.torsional_damping_n_m_s_per_rad,
        );
        let torsional: Vec<usize> = (0..n).collect();
        let axial: Vec<usize> = (n..2 * n).collect();
        let b = &self.bit_rock;
        let gk = b.feed_per_radian_m * b.torque_per_depth_n;
        let too_many = |estimate: usize| Error::TooLarge {
            name: "sections".into(),
            value: self.sections.len() as f64,
            estimate: estimate as f64,
            limit: MAX_DISTRIBUTED_TERMS as f64,
            reason: format!(
                "the closed loop of {} sections has up to {estimate} delay terms (limit {MAX_DISTRIBUTED_TERMS}): merge BHA sections (distributed::merge_sections) or lump them into the bit",
                self.sections.len()
            ),
        };
        let (d, factors) = match &self.axial_top {
            None => {
                let d = lam.mul(&f_t).add_scaled(&e.mul(&dn_t), -t_u * gk);
                let top = f_t.coefficient(f_t.degree(), &torsional, &h);
                (d, vec![top])
            }
            Some(axial_top) => {
                let (n_a, dn_a) = chain(
                    &self.sections,
                    Wave::Axial,
                    axial_top,
                    self.axial_damping_per_s,
                    t_u,
                    nb,
                    n,
                );
                let f_a = f_of(
                    &n_a,
                    &dn_a,
                    self.bit.mass_kg,
                    self.bit.axial_damping_n_s_per_m,
                );
                let estimate = f_a.len() * f_t.len() * 3;
                if estimate > MAX_DISTRIBUTED_TERMS {
                    return Err(too_many(estimate));
                }
                let cross = f_t
                    .mul(&dn_a)
                    .scale(b.cutting_stiffness_n_per_m)
                    .add_scaled(&f_a.mul(&dn_t), -gk);
                let d = lam.mul(&f_a).mul(&f_t).add_scaled(&e.mul(&cross), t_u);
                let factors = vec![
                    f_a.coefficient(f_a.degree(), &axial, &h),
                    f_t.coefficient(f_t.degree(), &torsional, &h),
                ];
                (d, factors)
            }
        };
        if d.len() > MAX_DISTRIBUTED_TERMS {
            return Err(too_many(d.len()));
        }
        // one overall scale: the largest coefficient 1
        let size = d
            .terms
            .iter()
            .flat_map(|(_, p)| p.iter())
            .fold(0.0f64, |m, c| m.max(c.abs()));
        let d = d.scale(1.0 / size);
        let qp = d.to_quasi(&h, true)?;
        let qp = match reference {
            Some(r) => qp.with_factored_operator_of(r),
            None => qp.with_factored_operator(&factors),
        }?;
        Ok((qp, size))
    }

    /// The root of the exact damped D(s) ([`DampingForm::Exact`]) nearest a root `lambda` of
    /// the quasi-polynomial (time unit `time_unit_s`), by Newton with a central-difference
    /// derivative (relative step ≤ 1e-11), in the same unit; `None` when Newton does not
    /// converge in 50 steps (near s = 0 the exact impedance is singular, and on
    /// −k < s < 0 its square roots have their cut). Without damping the two forms agree.
    pub fn exact_root(&self, lambda: Complex64, time_unit_s: f64) -> Option<Complex64> {
        let mut s = lambda / time_unit_s;
        let floor = 1e-6 / time_unit_s;
        for _ in 0..50 {
            let h = 1e-6 * s.norm().max(floor);
            let v = self.characteristic(s, DampingForm::Exact);
            let dv = (self.characteristic(s + h, DampingForm::Exact)
                - self.characteristic(s - h, DampingForm::Exact))
                / (2.0 * h);
            let step = v / dv;
            if !(step.re.is_finite() && step.im.is_finite()) {
                return None;
            }
            s -= step;
            if step.norm() <= 1e-11 * s.norm().max(floor) {
                return Some(s * time_unit_s);
            }
        }
        None
    }

    /// D(s) of the module doc in SI at complex s (1/s), the string's impedance from the
    /// complex transfer matrices in `form` (the exact damped form is the check of the
    /// quasi-polynomial's high-frequency one).
    pub fn characteristic(&self, s: Complex64, form: DampingForm) -> Complex64 {
        let b = &self.bit_rock;
        let e = 1.0 - (-s * b.delay_s).exp();
        let z_t = bit_impedance(
            &self.sections,
            Wave::Torsional,
            &self.torsional_top,
            self.torsional_damping_per_s,
            form,
            s,
        );
        let a_t =
            s * s * self.bit.inertia_kg_m2 + s * self.bit.torsional_damping_n_m_s_per_rad + s * z_t;
        let gk = b.feed_per_radian_m * b.torque_per_depth_n;
        match &self.axial_top {
            None => a_t - gk * e,
            Some(top) => {
                let z_a = bit_impedance(
                    &self.sections,
                    Wave::Axial,
                    top,
                    self.axial_damping_per_s,
                    form,
                    s,
                );
                let a_a = s * s * self.bit.mass_kg + s * self.bit.axial_damping_n_s_per_m + s * z_a;
                a_a * a_t + e * (b.cutting_stiffness_n_per_m * a_t - gk * a_a)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributed::WaveSection;

    fn model(axial: bool, top: Impedance) -> DistributedModel {
        let sec = |l: f64, j: f64, a: f64| WaveSection {
            length_m: l,
            polar_moment_m4: j,
            area_m2: a,
            shear_modulus_pa: 61e9,
            youngs_modulus_pa: 200e9,
            density_kg_per_m3: 7850.0,
        };
        DistributedModel {
            sections: vec![sec(2270.0, 2.3e-5, 5e-3), sec(230.0, 8.5e-5, 1.6e-2)],
            torsional_top: top,
            axial_top: axial.then(Impedance::rigid),
            torsional_damping_per_s: 0.398,
            axial_damping_per_s: 0.2,
            bit: BitLump {
                inertia_kg_m2: 3.0,
                mass_kg: 200.0,
                torsional_damping_n_m_s_per_rad: 0.0,
                axial_damping_n_s_per_m: 0.0,
            },
            bit_rock: BitRock {
                cutting_stiffness_n_per_m: 2e8,
                torque_per_depth_n: 5e5,
                feed_per_radian_m: 1.3e-3,
                delay_s: 0.2,
            },
        }
    }

    /// Dn of one wave's chain at s (the high-frequency chain of [`chain`], one base per
    /// section round trip).
    fn dn(m: &DistributedModel, wave: Wave, top: &Impedance, k: f64, s: Complex64) -> Complex64 {
        let n = m.sections.len();
        let h: Vec<f64> = m
            .sections
            .iter()
            .map(|x| 2.0 * x.travel_time(wave))
            .collect();
        chain(&m.sections, wave, top, k, 1.0, n, 0).1.eval(&h, s)
    }

    #[test]
    fn the_quasi_polynomial_is_d_times_the_denominators_as_the_module_doc_states() {
        // D from the complex transfer matrices (bit impedances), Dn from the chain: with
        // t_u = 1 s, size·qp(s) = D·Dn_t (axially rigid bit) and D·Dn_a·Dn_t/s (coupled)
        for top in [
            Impedance::rigid(),
            Impedance::reflection(0.6, 500.0).unwrap(),
        ] {
            for axial in [false, true] {
                let m = model(axial, top.clone());
                let (qp, size) = m.quasi_polynomial_sized(1.0, None).unwrap();
                assert_eq!(qp.shift(), 0.0);
                for s in [Complex64::new(0.3, 1.7), Complex64::new(-0.05, 6.0)] {
                    let d = m.characteristic(s, crate::distributed::DampingForm::HighFrequency);
                    let dn_t = dn(&m, Wave::Torsional, &m.torsional_top, 0.398, s);
                    let want = match &m.axial_top {
                        None => d * dn_t,
                        Some(a) => d * dn(&m, Wave::Axial, a, 0.2, s) * dn_t / s,
                    };
                    let got = qp.eval(s).value * size;
                    assert!(
                        (got - want).norm() <= 1e-9 * want.norm(),
                        "{s}: {got} vs {want}"
                    );
                }
                // at s → 0: the exact D is the static stiffness under a rigid top (drift, 0,
                // under a finite top impedance); the high-frequency D vanishes for every top
                let stiffness = |wave: Wave| {
                    1.0 / m
                        .sections
                        .iter()
                        .map(|x| 1.0 / x.stiffness(wave))
                        .sum::<f64>()
                };
                let k_t = stiffness(Wave::Torsional);
                let want = match (axial, top.den == [0.0]) {
                    (_, false) => 0.0,
                    (false, true) => k_t,
                    (true, true) => k_t * stiffness(Wave::Axial),
                };
                let s0 = Complex64::new(1e-9, 0.0);
                let exact = m.characteristic(s0, crate::distributed::DampingForm::Exact);
                let hf = m.characteristic(s0, crate::distributed::DampingForm::HighFrequency);
                let unit = if axial {
                    k_t * stiffness(Wave::Axial)
                } else {
                    k_t
                };
                assert!((exact.re - want).abs() <= 1e-6 * unit, "{exact} vs {want}");
                assert!(hf.norm() <= 1e-6 * unit, "{hf}");
            }
        }
    }
}
