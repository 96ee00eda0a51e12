//! The closed loop in the exact damping form: roots, count and verdict of the model as
//! written (γ = T√(s(s+k)), ζ(s) = ζ√((s+k)/s)), not of its high-frequency quasi-polynomial.
//!
//! ## The exact reduced function
//!
//! Each section's transfer matrix is entire in s: with γ = T√(s(s+k)) (either branch),
//!
//! ```text
//! cosh γ,   ζ(s) sinh γ = ζ T (s+k) sinhc γ,   sinh γ/ζ(s) = T s sinhc γ / ζ,   sinhc γ = sinh γ/γ
//! ```
//!
//! are even in γ, so the closed loop has **no branch cut**: the branch points 0 and −k of
//! √(s(s+k)) and √((s+k)/s) cancel in every entry. Scaled by e^{−T(s+k/2)} (the scaling of the
//! high-frequency chain, [`super::linear`]) the entries replace (1 ± x)/2, x = e^{−2T(s+k/2)}:
//!
//! ```text
//! C  = (e^{δ} + x e^{−δ})/2               for (1 + x)/2
//! Sᵣ = ρ (e^{δ} − x e^{−δ})/2,  Sₗ = (e^{δ} − x e^{−δ})/(2ρ)   for (1 − x)/2 (ζ side, 1/ζ side)
//! δ = γ − T(s + k/2) = −T k²/(8s) + O(s⁻²),   ρ = √(1 + k/s)
//! ```
//!
//! The chain, f = (m s + β)Dn + N and D̂ are then formed exactly as for the quasi-polynomial
//! (same time unit, same overall factor, same delay shift), so that the exact reduced
//! function g_ex = D̂_ex/λ and the quasi-polynomial's g = D̂/λ ([`QuasiPolynomial::eval_reduced`])
//! are the same function when k = 0 and agree to O(k²T/|s|, k/|s|) for large |s|. g_ex is entire;
//! its structural zero at λ = 0 (λ f at 0 and E(0) = 0) is deflated exactly as the
//! quasi-polynomial's (the factor (1 − e^{−λτ})/λ taken without cancellation). Values and
//! derivatives come from one forward-mode pass (value, d/dλ) through the chain.
//!
//! ## The count (argument principle with a certified tail)
//!
//! On the line Re λ = σ the count tracks arg h_ex, h_ex = g_ex/((λ − σ + 1)ᵐ A(λ)), A the
//! quasi-polynomial's difference operator (the exact form has the same high-frequency limit,
//! so the same essential spectrum c_D and the same bound m_A ≤ |A| on the line). The tail:
//! beyond Ω*, |h_ex − 1| ≤ |h − 1| + |g_ex − g|/(ωᵐ⁺¹ m_A) ≤ ℓ + (0.95 − ℓ) < 1, the first term
//! by the quasi-polynomial's own tail bound at a level ℓ ∈ {0.79, 0.75, 0.7, 0.6, 0.5} (the one
//! giving the smallest Ω*; [`crate::quasi::count::tail_frequency_at`]), the second by a
//! majorant (a Rouché-type bound): with ω_s = ω/t_u ≥ 2k,
//!
//! ```text
//! |δ| ≤ d = T k²/(4ω_s),  |e^{±δ} − 1| ≤ d e^{d},  |ρ − 1|, |1/ρ − 1| ≤ k/ω_s,  |x| ≤ X = e^{−2T(σ/t_u + k/2)}
//! |C − (1+x)/2| ≤ B d e^{d},  |Sᵣ,ₗ − (1−x)/2| ≤ B (k/ω_s · e^{d} + d e^{d}),  B = (1 + X)/2
//! ```
//!
//! propagated through the chain and the closed loop as polynomials in r = |σ| + ω with
//! non-negative coefficients (|v_ex − v| ≤ |M_ex||v_ex − v| + |M_ex − M||v|). Every coefficient
//! grows with the entry bounds, which fall with ω, and rʲ/ωᵐ⁺¹ falls for j ≤ m + 1 (the degree of
//! D̂), so the bound at Ω holds for every ω ≥ Ω. Beyond Ω*, Re h_ex > 0 and h_ex → 1, so the tail
//! adds −Arg h_ex(Ω*) as in [`crate::quasi::count`]; on a large half-circle h_ex → 1 as well
//! (every bound above is O(1/|λ|) on Re λ ≥ σ), which closes the contour.
//!
//! ## The roots (continuation) and the verdict
//!
//! Each root of the quasi-polynomial right of the floor is followed along
//! G(t, λ) = (1 − t)g(λ) + t g_ex(λ), t: 0 → 1 (Euler predictor dλ/dt = −(g_ex − g)/G_λ, Newton
//! corrector, the step halved when Newton fails or the root jumps by more than a quarter of its
//! distance to the next root), then polished by Newton on g_ex. The list is *complete* when
//! its length equals the exact count on the floor's line; if the count is larger, the
//! quasi-polynomial's roots down to halfway between the floor and c_D are followed as well
//! (a root may cross the floor on the way). The verdict follows the project's invariant
//! ([`crate::quasi::roots::quasi_spectrum`]): the exact count right of 0 and the polished
//! exact roots right of 0 agree → stable / unstable, otherwise marginal with a note.

use super::linear::DistributedModel;
use super::{DampingForm, Wave};
use crate::budget::Budget;
use crate::error::{Error, Result};
use crate::poly::phi1;
use crate::quasi::QuasiPolynomial;
use crate::quasi::count::{
    RootCount, check_tail, essential_refusal, frequency_below, line_lower_bound, log_pair,
    tail_frequency_at, wind_on_line,
};
use crate::quasi::roots::{QuasiConfig, QuasiSpectrum, automatic_floor, quasi_spectrum};
use crate::spectrum::{Root, Verdict};
use num_complex::Complex64;
use std::ops::{Add, Mul, Neg, Sub};

/// The bound of |h_ex − 1| beyond the exact count's tail frequency: the quasi-polynomial's own
/// tail bound at one of [`HF_TAIL_LEVELS`] plus the difference bound at the rest (module doc).
const EXACT_TAIL_LEVEL: f64 = 0.95;
/// The quasi-polynomial's tail levels tried (the one giving the smallest Ω* is used).
const HF_TAIL_LEVELS: [f64; 5] = [0.79, 0.75, 0.7, 0.6, 0.5];

/// The phase (rad) of γ in the continuation G = (1 − t)γ g + t g_ex.
const CONTINUATION_TWIST: f64 = 0.3;

/// A value and its derivative in λ (forward mode).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dual {
    v: Complex64,
    d: Complex64,
}

impl Dual {
    fn new(v: Complex64, d: Complex64) -> Self {
        Self { v, d }
    }
    fn scale(self, c: f64) -> Self {
        Self::new(self.v * c, self.d * c)
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}

/// p(λ) and p′(λ) for ascending coefficients.
fn poly_dual(p: &[f64], lambda: Complex64) -> Dual {
    let mut v = Complex64::new(0.0, 0.0);
    let mut d = Complex64::new(0.0, 0.0);
    for c in p.iter().rev() {
        d = d * lambda + v;
        v = v * lambda + c;
    }
    Dual::new(v, d)
}

/// sinhc γ = sinh γ/γ = Σ γ^{2n}/(2n+1)! by its series (|γ| < 1/2).
fn small_gamma_sinhc(g2: Complex64) -> Complex64 {
    let mut sinhc = Complex64::new(0.0, 0.0);
    let mut power = Complex64::new(1.0, 0.0); // γ^{2n}
    let mut fact = 1.0; // (2n+1)!
    for n in 0..14 {
        sinhc += power / fact;
        power *= g2;
        fact *= ((2 * n + 2) * (2 * n + 3)) as f64;
    }
    sinhc
}

/// (cosh γ − sinhc γ)/γ² = Σ_{n≥1} γ^{2n−2}(1/(2n)! − 1/(2n+1)!) by its series (|γ| < 1/2).
fn small_gamma_diff(g2: Complex64) -> Complex64 {
    let mut diff = Complex64::new(0.0, 0.0);
    let mut power = Complex64::new(1.0, 0.0); // γ^{2n−2}
    let mut fact_even = 2.0; // (2n)! for n = 1
    for n in 1..15 {
        let fact_odd = fact_even * (2 * n + 1) as f64;
        diff += power * (1.0 / fact_even - 1.0 / fact_odd);
        power *= g2;
        fact_even = fact_odd * (2 * n + 2) as f64;
    }
    diff
}

/// The scaled entries (C, Sᵣ, Sₗ) of one section (travel time `t` s, damping `k` 1/s) at
/// λ = s·t_u, with their λ-derivatives, in `form` (module doc; the high-frequency form gives
/// (1 + x)/2, (1 − x)/2, (1 − x)/2).
fn entries(t: f64, k: f64, s: Complex64, t_u: f64, form: DampingForm) -> [Dual; 3] {
    let u = s + 0.5 * k;
    match form {
        DampingForm::HighFrequency => {
            let x = (-2.0 * t * u).exp();
            let dx = x * (-2.0 * t / t_u);
            [
                Dual::new(0.5 * (1.0 + x), 0.5 * dx),
                Dual::new(0.5 * (1.0 - x), -0.5 * dx),
                Dual::new(0.5 * (1.0 - x), -0.5 * dx),
            ]
        }
        DampingForm::Exact => {
            // γ/T on the branch nearest u (u√(1 − k²/4u²)); any branch gives the same entries
            let q = if k == 0.0 {
                Complex64::new(0.0, 0.0)
            } else {
                Complex64::new(0.25 * k * k, 0.0) / (u * u)
            };
            let root = if k == 0.0 {
                s
            } else if q.norm() < 1.0 {
                u * (1.0 - q).sqrt()
            } else {
                (s * (s + k)).sqrt()
            };
            let gamma = root * t;
            let delta = gamma - u * t;
            let e1 = delta.exp();
            let e2 = (-gamma - u * t).exp();
            let ch = 0.5 * (e1 + e2);
            let g2 = gamma * gamma;
            let (shc, dd) = if gamma.norm() < 0.5 {
                let scale = (-u * t).exp();
                (small_gamma_sinhc(g2) * scale, small_gamma_diff(g2) * scale)
            } else {
                let shc = (e1 - e2) / (2.0 * gamma);
                (shc, (ch - shc) / g2)
            };
            // d/ds: cosh γ → T²(2s+k)/2 sinhc γ; sinhc γ → T²(2s+k)/2 (cosh − sinhc)/γ²;
            // the scaling e^{−Tu} → −T
            let w = 0.5 * t * t * (2.0 * s + k);
            let dch = (w * shc - t * ch) / t_u;
            let dshc = (w * dd - t * shc) / t_u;
            let sr = t * (s + k);
            let sl = t * s;
            [
                Dual::new(ch, dch),
                Dual::new(sr * shc, (t / t_u) * shc + sr * dshc),
                Dual::new(sl * shc, (t / t_u) * shc + sl * dshc),
            ]
        }
    }
}

/// A polynomial in r with non-negative coefficients (ascending): a majorant.
#[derive(Debug, Clone, PartialEq)]
struct Majorant(Vec<f64>);

impl Majorant {
    fn poly(p: &[f64]) -> Self {
        Self(p.iter().map(|c| c.abs()).collect())
    }
    fn zero() -> Self {
        Self(Vec::new())
    }
    fn add(&self, o: &Majorant) -> Majorant {
        let n = self.0.len().max(o.0.len());
        Majorant(
            (0..n)
                .map(|j| self.0.get(j).unwrap_or(&0.0) + o.0.get(j).unwrap_or(&0.0))
                .collect(),
        )
    }
    fn scale(&self, c: f64) -> Majorant {
        Majorant(self.0.iter().map(|a| a * c).collect())
    }
    fn mul(&self, o: &Majorant) -> Majorant {
        if self.0.is_empty() || o.0.is_empty() {
            return Majorant::zero();
        }
        let mut out = vec![0.0; self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Majorant(out)
    }
    /// Times r.
    fn shift(&self) -> Majorant {
        if self.0.is_empty() {
            return Majorant::zero();
        }
        let mut v = vec![0.0];
        v.extend_from_slice(&self.0);
        Majorant(v)
    }
    fn degree(&self) -> Option<usize> {
        self.0.iter().rposition(|c| *c != 0.0)
    }
    fn eval(&self, r: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, c| acc * r + c)
    }
}

/// The closed loop of a [`DistributedModel`] in the exact damping form, beside its
/// quasi-polynomial (high-frequency form) in the same time unit (module doc).
#[derive(Debug, Clone)]
pub struct ExactLoop {
    model: DistributedModel,
    qp: QuasiPolynomial,
    size: f64,
    t_u: f64,
    neutral: Vec<(f64, f64)>,
}

/// The exact-form spectrum and the quasi-polynomial's it was continued from.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSpectrum {
    /// The exact damping form's roots right of the floor, count, verdict and notes (the
    /// essential spectrum is the quasi-polynomial's: the two forms share their high-frequency
    /// limit).
    pub exact: QuasiSpectrum,
    /// The high-frequency quasi-polynomial's own spectrum to the same floor.
    pub high_frequency: QuasiSpectrum,
    /// For each root of `high_frequency.roots`, the exact-form root it was continued to
    /// (`None`: the continuation failed).
    pub continued: Vec<Option<Complex64>>,
}

impl ExactLoop {
    /// The exact closed loop of `model` in λ = s·`time_unit_s`, the quasi-polynomial built as
    /// [`DistributedModel::quasi_polynomial_like`] (reusing `reference`'s operator factors).
    pub fn new(
        model: &DistributedModel,
        time_unit_s: f64,
        reference: Option<&QuasiPolynomial>,
    ) -> Result<Self> {
        let (qp, size) = model.quasi_polynomial_sized(time_unit_s, reference)?;
        let neutral = qp.neutral_part();
        Ok(Self {
            model: model.clone(),
            qp,
            size,
            t_u: time_unit_s,
            neutral,
        })
    }

    /// The quasi-polynomial (high-frequency form) of the same closed loop.
    pub fn quasi_polynomial(&self) -> &QuasiPolynomial {
        &self.qp
    }

    /// The model.
    pub fn model(&self) -> &DistributedModel {
        &self.model
    }

    /// N and Dn of one wave's chain (module doc of [`super::linear`]) in `form`.
    fn chain(
        &self,
        wave: Wave,
        top: &super::Impedance,
        k: f64,
        lambda: Complex64,
        form: DampingForm,
    ) -> (Dual, Dual) {
        let t_u = self.t_u;
        let s = lambda / t_u;
        let scaled = |p: &[f64]| -> Vec<f64> {
            p.iter()
                .enumerate()
                .map(|(j, c)| c / t_u.powi(j as i32))
                .collect()
        };
        let mut v0 = -poly_dual(&scaled(&top.num), lambda);
        let mut v1 = poly_dual(&scaled(&top.den), lambda);
        for sec in &self.model.sections {
            let t = sec.travel_time(wave);
            let z = sec.impedance(wave);
            let [c, sr, sl] = entries(t, k, s, t_u, form);
            let n0 = c * v0 - (sr * v1).scale(z);
            let n1 = (sl * v0).scale(-1.0 / z) + c * v1;
            (v0, v1) = (n0, n1);
        }
        (-v0, v1)
    }

    /// The reduced function g = D̂/λ (zero deflated) and g′ in `form`: the exact damping
    /// form's, or (a check) the high-frequency form's, which is the quasi-polynomial's
    /// [`QuasiPolynomial::eval_reduced`].
    pub fn reduced(&self, lambda: Complex64, form: DampingForm) -> (Complex64, Complex64) {
        let m = &self.model;
        let t_u = self.t_u;
        let f_of = |n: Dual, dn: Dual, mass: f64, damping: f64| {
            let w = Dual::new(
                Complex64::new(damping, 0.0) + lambda * (mass / t_u),
                Complex64::new(mass / t_u, 0.0),
            );
            w * dn + n
        };
        let (n_t, dn_t) = self.chain(
            Wave::Torsional,
            &m.torsional_top,
            m.torsional_damping_per_s,
            lambda,
            form,
        );
        let f_t = f_of(
            n_t,
            dn_t,
            m.bit.inertia_kg_m2,
            m.bit.torsional_damping_n_m_s_per_rad,
        );
        // φ = (1 − e^{−λτ})/λ = τ φ₁(−λτ)
        let tau = m.bit_rock.delay_s / t_u;
        let (f1, df1) = phi1(-lambda * tau);
        let phi = Dual::new(f1 * tau, -df1 * tau * tau);
        let b = &m.bit_rock;
        let gk = b.feed_per_radian_m * b.torque_per_depth_n;
        let g = match &m.axial_top {
            None => f_t - (phi * dn_t).scale(t_u * gk),
            Some(top) => {
                let (n_a, dn_a) = self.chain(Wave::Axial, top, m.axial_damping_per_s, lambda, form);
                let f_a = f_of(n_a, dn_a, m.bit.mass_kg, m.bit.axial_damping_n_s_per_m);
                let cross =
                    (f_t * dn_a).scale(b.cutting_stiffness_n_per_m) - (f_a * dn_t).scale(gk);
                f_a * f_t + (phi * cross).scale(t_u)
            }
        };
        // the quasi-polynomial's delay shift and overall factor
        let sh = self.qp.shift();
        let e = if sh == 0.0 {
            Complex64::new(1.0, 0.0)
        } else {
            (lambda * sh).exp()
        };
        let v = g.v * e / self.size;
        let d = (g.d + g.v * sh) * e / self.size;
        (v, d)
    }

    /// The exact form's reduced function, derivative and a rounding scale (the
    /// quasi-polynomial's Σ|terms| at λ, the same normalisation).
    pub fn eval_reduced(&self, lambda: Complex64) -> crate::quasi::CharValue {
        let (value, derivative) = self.reduced(lambda, DampingForm::Exact);
        crate::quasi::CharValue {
            value,
            derivative,
            scale: self.qp.eval_reduced(lambda).scale,
        }
    }

    fn operator(&self, lambda: Complex64) -> (Complex64, Complex64) {
        let mut a = Complex64::new(0.0, 0.0);
        let mut da = a;
        for &(c, tau) in &self.neutral {
            let e = if tau == 0.0 {
                Complex64::new(c, 0.0)
            } else {
                (-lambda * tau).exp() * c
            };
            a += e;
            da -= tau * e;
        }
        (a, da)
    }

    /// The largest damping rate of the loop (1/s).
    fn max_damping(&self) -> f64 {
        let m = &self.model;
        let a = if m.axial_top.is_some() {
            m.axial_damping_per_s
        } else {
            0.0
        };
        m.torsional_damping_per_s.max(a)
    }

    /// The chain's majorants (|v|, |v_ex − v|) for one wave at line σ, frequency ω (module
    /// doc): the bounds of (N, Dn) and of their exact-minus-high-frequency differences.
    fn chain_majorant(
        &self,
        wave: Wave,
        top: &super::Impedance,
        k: f64,
        sigma: f64,
        omega: f64,
    ) -> [Majorant; 4] {
        let t_u = self.t_u;
        let scaled = |p: &[f64]| -> Vec<f64> {
            p.iter()
                .enumerate()
                .map(|(j, c)| c / t_u.powi(j as i32))
                .collect()
        };
        let mut a0 = Majorant::poly(&scaled(&top.num));
        let mut a1 = Majorant::poly(&scaled(&top.den));
        let mut e0 = Majorant::zero();
        let mut e1 = Majorant::zero();
        let w_s = omega / t_u;
        for sec in &self.model.sections {
            let t = sec.travel_time(wave);
            let z = sec.impedance(wave);
            let x = (-2.0 * t * (sigma / t_u + 0.5 * k)).exp();
            let b = 0.5 * (1.0 + x);
            let d = t * k * k / (4.0 * w_s);
            let ed = d * d.exp();
            let er = k / w_s;
            let ec = b * ed;
            let es = b * (er * d.exp() + ed);
            let na0 = a0.scale(b).add(&a1.scale(z * b));
            let na1 = a0.scale(b / z).add(&a1.scale(b));
            let ne0 = e0
                .scale(b + ec)
                .add(&e1.scale(z * (b + es)))
                .add(&a0.scale(ec))
                .add(&a1.scale(z * es));
            let ne1 = e0
                .scale((b + es) / z)
                .add(&e1.scale(b + ec))
                .add(&a0.scale(es / z))
                .add(&a1.scale(ec));
            (a0, a1, e0, e1) = (na0, na1, ne0, ne1);
        }
        [a0, a1, e0, e1]
    }

    /// A bound of |g_ex − g|·/ωᵐ⁺¹ valid on the line Re λ = σ for every ω′ ≥ ω (module doc),
    /// or `None` when the majorant's degree exceeds the quasi-polynomial's (no such bound).
    fn difference_bound(&self, sigma: f64, omega: f64) -> Option<f64> {
        let m = &self.model;
        let t_u = self.t_u;
        let f_of = |n: &Majorant, dn: &Majorant, mass: f64, damping: f64| {
            Majorant::poly(&[damping, mass / t_u]).mul(dn).add(n)
        };
        let [an_t, adn_t, en_t, edn_t] = self.chain_majorant(
            Wave::Torsional,
            &m.torsional_top,
            m.torsional_damping_per_s,
            sigma,
            omega,
        );
        let mass_t = m.bit.inertia_kg_m2;
        let beta_t = m.bit.torsional_damping_n_m_s_per_rad;
        let af_t = f_of(&an_t, &adn_t, mass_t, beta_t);
        let ef_t = f_of(&en_t, &edn_t, mass_t, beta_t);
        let tau = m.bit_rock.delay_s / t_u;
        let e_bound = 1.0 + (-sigma * tau).exp();
        let b = &m.bit_rock;
        let gk = b.feed_per_radian_m * b.torque_per_depth_n;
        // |D̂_ex − D̂| with |λ| ≤ r, |E| ≤ 1 + e^{−στ}
        let diff = match &m.axial_top {
            None => ef_t.shift().add(&edn_t.scale(t_u * gk * e_bound)),
            Some(top) => {
                let [an_a, adn_a, en_a, edn_a] =
                    self.chain_majorant(Wave::Axial, top, m.axial_damping_per_s, sigma, omega);
                let mass_a = m.bit.mass_kg;
                let beta_a = m.bit.axial_damping_n_s_per_m;
                let af_a = f_of(&an_a, &adn_a, mass_a, beta_a);
                let ef_a = f_of(&en_a, &edn_a, mass_a, beta_a);
                // |xy − x′y′| ≤ |x − x′||y| + |x′||y − y′| with |x′| ≤ |x| + |x − x′|
                let prod = |ex: &Majorant, ax: &Majorant, ey: &Majorant, ay: &Majorant| {
                    ex.mul(ay).add(&ax.add(ex).mul(ey))
                };
                let cross = prod(&ef_t, &af_t, &edn_a, &adn_a)
                    .scale(b.cutting_stiffness_n_per_m)
                    .add(&prod(&ef_a, &af_a, &edn_t, &adn_t).scale(gk));
                prod(&ef_a, &af_a, &ef_t, &af_t)
                    .shift()
                    .add(&cross.scale(t_u * e_bound))
            }
        };
        let diff = diff.scale((sigma * self.qp.shift()).exp() / self.size);
        let top = self.qp.degree();
        if diff.degree().is_some_and(|d| d > top) {
            return None;
        }
        let r = sigma.abs() + omega;
        Some(diff.eval(r) / omega.powi(top as i32))
    }

    /// The tail frequency Ω* of the exact count on Re λ = σ (module doc), given m_A(σ): the
    /// smallest over the levels ℓ ∈ {0.79, 0.75, 0.7, 0.6, 0.5} of the larger of the quasi-polynomial's
    /// tail at ℓ and the difference bound's at 0.95 − ℓ, and at least 2k·t_u.
    pub fn tail_frequency(&self, sigma: f64, m_a: f64) -> Result<f64> {
        let k = self.max_damping();
        if k == 0.0 {
            return Ok(tail_frequency_at(
                &self.qp,
                sigma,
                m_a,
                crate::quasi::count::TAIL_LEVEL,
            ));
        }
        let low = 2.0 * k * self.t_u;
        if self.difference_bound(sigma, low.max(1.0)).is_none() {
            return Err(Error::CountFailed {
                sigma,
                reason: "the exact damping form's tail bound has a higher degree than the \
                         quasi-polynomial (a leading coefficient cancels)"
                    .into(),
            });
        }
        let bound = |w: f64| {
            if w < low {
                f64::INFINITY
            } else {
                self.difference_bound(sigma, w).unwrap_or(f64::INFINITY) / m_a
            }
        };
        let best = HF_TAIL_LEVELS
            .iter()
            .map(|&level| {
                let hf = tail_frequency_at(&self.qp, sigma, m_a, level);
                let diff = frequency_below(bound, EXACT_TAIL_LEVEL - level);
                hf.max(diff)
            })
            .fold(f64::INFINITY, f64::min);
        Ok(best.max(low))
    }

    /// The number of exact-form roots with Re λ > σ (λ = 0 deflated, as the
    /// quasi-polynomial's), by the argument principle with the tail of the module doc.
    ///
    /// Refused as [`crate::quasi::count::count_right_of`]: σ at or left of c_D
    /// ([`Error::InvalidParameter`] `sigma`), too many roots near the line
    /// ([`Error::TooLarge`]); [`Error::CountFailed`] when a root lies on the line.
    pub fn count_right_of(&self, sigma: f64, budget: &Budget) -> Result<RootCount> {
        budget.check()?;
        if !sigma.is_finite() {
            return Err(Error::invalid("sigma", sigma, "finite"));
        }
        let m_a = line_lower_bound(&self.qp, sigma)
            .ok_or_else(|| essential_refusal(&self.qp, "sigma", sigma))?;
        let omega_max = self.tail_frequency(sigma, m_a)?;
        check_tail(&self.qp, sigma, omega_max, m_a)?;
        let eval = |w: f64| {
            let l = Complex64::new(sigma, w);
            let (g, dg) = self.reduced(l, DampingForm::Exact);
            let (a, da) = self.operator(l);
            log_pair(g, dg, a, da)
        };
        wind_on_line(
            sigma,
            self.qp.reduced_degree(),
            omega_max,
            self.qp.max_delay(),
            &eval,
            budget,
        )
    }

    /// Count-only stability in the exact form (as [`crate::quasi::roots::quasi_stability`]):
    /// unstable when c_D > `tolerance` or the exact count right of 0 is positive, stable when
    /// c_D < −`tolerance` and the count is 0, marginal when c_D is within the tolerance of 0 or
    /// a root lies on the axis (the count fails there).
    pub fn stability(&self, tolerance: f64, budget: &Budget) -> Result<(Verdict, Option<usize>)> {
        let c_d = self.qp.essential_spectrum().abscissa;
        if c_d > tolerance {
            return Ok((Verdict::Unstable, None));
        }
        if c_d >= -tolerance {
            return Ok((Verdict::Marginal, None));
        }
        match self.count_right_of(0.0, budget) {
            Ok(c) => Ok((
                if c.count == 0 {
                    Verdict::Stable
                } else {
                    Verdict::Unstable
                },
                Some(c.count),
            )),
            Err(Error::CountFailed { .. }) => Ok((Verdict::Marginal, None)),
            Err(e) => Err(e),
        }
    }

    /// The exact-form root continued from a root `start` of the quasi-polynomial (module doc),
    /// steps limited by `spacing` (the distance to the nearest other root); `None` when the
    /// continuation or the final Newton fails.
    pub fn continue_root(
        &self,
        start: Complex64,
        spacing: f64,
        config: &QuasiConfig,
    ) -> Option<Root> {
        let guard = 0.25 * spacing.max(1e-9 * start.norm().max(1.0));
        // G = (1 − t)·γ·g + t·g_ex with |γ| = 1 off the real axis ("γ trick"): two real roots
        // that meet on the way (and leave as a complex pair) would make the real path singular
        let twist = Complex64::from_polar(1.0, CONTINUATION_TWIST);
        let blend = |t: f64, l: Complex64| {
            let h = self.qp.eval_reduced(l);
            let (ge, dge) = self.reduced(l, DampingForm::Exact);
            let g = twist * h.value * (1.0 - t) + ge * t;
            let dg = twist * h.derivative * (1.0 - t) + dge * t;
            (g, dg, ge - twist * h.value)
        };
        let (mut l, mut t, mut dt) = (start, 0.0f64, 0.25f64);
        while t < 1.0 {
            let t1 = (t + dt).min(1.0);
            let (_, dg, dt_g) = blend(t, l);
            let predicted = l - dt_g / dg * (t1 - t);
            let mut z = predicted;
            let mut ok = false;
            for _ in 0..12 {
                let (g, dg, _) = blend(t1, z);
                let step = g / dg;
                if !(step.re.is_finite() && step.im.is_finite()) {
                    break;
                }
                z -= step;
                if (z - l).norm() > guard {
                    break;
                }
                if step.norm() <= 1e-10 * z.norm().max(1.0) {
                    ok = true;
                    break;
                }
            }
            if ok && (z - l).norm() <= guard {
                l = z;
                t = t1;
                dt = (dt * 1.5).min(0.5);
            } else {
                dt *= 0.5;
                if dt < 1e-4 {
                    return None;
                }
            }
        }
        // polish on g_ex: the best residual within the guard
        let mut best: Option<(Complex64, f64, usize)> = None;
        let mut z = l;
        for it in 0..=config.max_newton_iterations {
            let v = self.eval_reduced(z);
            let res = v.value.norm() / v.scale;
            if !res.is_finite() {
                break;
            }
            if best.is_none_or(|b| res < b.1) {
                best = Some((z, res, it));
            }
            if res <= 4.0 * f64::EPSILON || v.derivative.norm() == 0.0 {
                break;
            }
            let step = v.value / v.derivative;
            z -= step;
            if (z - l).norm() > guard || step.norm() <= 4.0 * f64::EPSILON * z.norm().max(1.0) {
                if (z - l).norm() <= guard {
                    let v = self.eval_reduced(z);
                    let res = v.value.norm() / v.scale;
                    if best.is_none_or(|b| res < b.1) {
                        best = Some((z, res, it + 1));
                    }
                }
                break;
            }
        }
        let (z, res, it) = best?;
        (res <= config.root_tolerance).then_some(Root {
            re: z.re,
            im: if z.im.abs() <= 1e-10 * z.norm().max(1.0) {
                0.0
            } else {
                z.im
            },
            residual: res,
            newton_iterations: it,
            multiplicity: 1,
            mode: crate::characteristic::Mode::Unclassified,
            axial_fraction: None,
        })
    }

    /// The exact-form roots right of the floor, the count and the verdict (module doc); the
    /// floor as [`QuasiConfig::floor`] (automatic: the quasi-polynomial's).
    ///
    /// Refused as [`quasi_spectrum`] (a floor not right of c_D, too many roots).
    pub fn spectrum(&self, config: &QuasiConfig) -> Result<ExactSpectrum> {
        let qp = &self.qp;
        let floor = config.floor.unwrap_or_else(|| automatic_floor(qp));
        let hf = quasi_spectrum(
            qp,
            &QuasiConfig {
                floor: Some(floor),
                ..config.clone()
            },
        )?;
        let essential = hf.essential;
        let c_d = essential.abscissa;
        let mut notes = vec![
            "exact damping form: roots continued from the high-frequency quasi-polynomial's, \
             counted by the argument principle on the exact closed loop"
                .to_string(),
        ];
        let budget = &config.budget;
        let follow = |roots: &[Root]| -> Vec<Option<Complex64>> {
            let all: Vec<Complex64> = roots.iter().map(|r| r.lambda()).collect();
            roots
                .iter()
                .map(|r| {
                    let l = r.lambda();
                    let spacing = all
                        .iter()
                        .filter(|o| (**o - l).norm() > 0.0)
                        .map(|o| (o - l).norm())
                        .chain(std::iter::once((l - l.conj()).norm()).filter(|d| *d > 0.0))
                        .fold(l.norm().max(1.0), f64::min);
                    self.continue_root(l, spacing, config).map(|x| x.lambda())
                })
                .collect()
        };
        let continued = follow(&hf.roots);
        let line = match self.count_right_of(floor, &budget.silent()) {
            Ok(c) => Some(c.count),
            Err(e @ (Error::TooLarge { .. } | Error::Cancelled)) => return Err(e),
            Err(e) => {
                notes.push(format!("exact count on the floor's line failed: {e}"));
                None
            }
        };
        let mut candidates: Vec<Complex64> = continued.iter().flatten().copied().collect();
        let failed = continued.iter().filter(|c| c.is_none()).count();
        if failed > 0 {
            notes.push(format!(
                "{failed} root(s) of the high-frequency form could not be continued to the exact form"
            ));
        }
        let right = |c: &[Complex64]| c.iter().filter(|z| z.re > floor).count();
        // a root may have crossed the floor on the way: follow the quasi-polynomial's roots
        // down to halfway between the floor and c_D
        if line.is_some_and(|n| n > right(&candidates)) {
            let lower = if c_d.is_finite() {
                floor - 0.5 * (floor - c_d)
            } else {
                floor - 0.5 * floor.abs().max(1.0)
            };
            match quasi_spectrum(
                qp,
                &QuasiConfig {
                    floor: Some(lower),
                    ..config.clone()
                },
            ) {
                Ok(deeper) => {
                    let extra: Vec<Root> = deeper
                        .roots
                        .iter()
                        .filter(|r| r.re <= floor)
                        .cloned()
                        .collect();
                    candidates.extend(follow(&extra).into_iter().flatten());
                }
                Err(e @ Error::Cancelled) => return Err(e),
                Err(e) => notes.push(format!(
                    "the high-frequency roots below the floor (to {lower:.4e}) were not listed: {e}"
                )),
            }
        }
        // g_ex has real coefficients: roots come in conjugate pairs (a twisted path may end on
        // either member), so the upper half is kept and mirrored exactly
        let mut roots: Vec<Root> = Vec::new();
        let upper = candidates
            .into_iter()
            .filter(|z| z.re > floor)
            .map(|z| if z.im < 0.0 { z.conj() } else { z });
        for z in upper {
            if roots
                .iter()
                .any(|r| (r.lambda() - z).norm() <= 1e-7 * z.norm().max(1.0))
            {
                continue;
            }
            let v = self.eval_reduced(z);
            roots.push(Root {
                re: z.re,
                im: z.im,
                residual: v.value.norm() / v.scale,
                newton_iterations: 0,
                multiplicity: 1,
                mode: crate::characteristic::Mode::Unclassified,
                axial_fraction: None,
            });
        }
        let mirrored: Vec<Root> = roots
            .iter()
            .filter(|r| r.im > 0.0)
            .map(|r| Root { im: -r.im, ..*r })
            .collect();
        roots.extend(mirrored);
        roots.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        let listed = roots.len();
        let complete = line == Some(listed);
        if !complete {
            notes.push(format!(
                "{listed} exact roots polished right of the floor, the exact argument principle counts {}",
                line.map_or("(failed)".to_string(), |n| n.to_string())
            ));
        }
        let rightmost = roots.first().map(|r| r.re);
        let spectral_abscissa = match (rightmost, c_d.is_finite()) {
            (Some(r), true) => r.max(c_d),
            (Some(r), false) => r,
            (None, true) => c_d,
            (None, false) => f64::NAN,
        };
        let tol = config.marginal_tolerance;
        let spectral_unstable_count =
            (floor < 0.0 && complete).then(|| roots.iter().filter(|r| r.re > 0.0).count());
        let (verdict, unstable_count) = crate::quasi::roots::verdict_of(
            crate::quasi::roots::VerdictInputs {
                c_d,
                tol,
                floor,
                rightmost,
                spectral_unstable_count,
                which: "exact ",
            },
            &mut notes,
            |notes| {
                if floor == 0.0 {
                    line.ok_or(())
                } else {
                    self.count_right_of(0.0, &budget.silent())
                        .map(|c| c.count)
                        .map_err(|e| {
                            notes.push(format!("exact count on the imaginary axis failed: {e}"))
                        })
                }
            },
        );
        if verdict != hf.verdict || unstable_count != hf.unstable_count {
            notes.push(format!(
                "the high-frequency form says {} ({} roots right of 0)",
                hf.verdict.as_str(),
                hf.unstable_count
                    .map_or("not counted".to_string(), |n| n.to_string())
            ));
        }
        Ok(ExactSpectrum {
            exact: QuasiSpectrum {
                roots,
                floor,
                complete,
                count_right_of_floor: line,
                verdict,
                spectral_abscissa,
                unstable_count,
                spectral_unstable_count,
                zero_deflated: true,
                essential,
                notes,
            },
            high_frequency: hf,
            continued,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_gamma_series_match_the_closed_forms() {
        for g in [
            Complex64::new(0.49, 0.0),
            Complex64::new(0.3, 0.35),
            Complex64::new(-0.1, 0.45),
        ] {
            let g2 = g * g;
            let sinhc = small_gamma_sinhc(g2);
            let want = g.sinh() / g;
            assert!((sinhc - want).norm() < 1e-15, "{sinhc} vs {want}");
            let d = small_gamma_diff(g2);
            let want = (g.cosh() - want) / g2;
            // the closed form loses digits to cancellation here; the series does not
            assert!((d - want).norm() < 1e-13, "{d} vs {want}");
        }
    }

    #[test]
    fn majorant_arithmetic() {
        let a = Majorant::poly(&[1.0, -2.0]);
        let b = Majorant::poly(&[0.5, 0.0, 3.0]);
        assert_eq!(a.mul(&b).0, vec![0.5, 1.0, 3.0, 6.0]);
        assert_eq!(a.shift().eval(2.0), 2.0 * (1.0 + 4.0));
        assert_eq!(a.add(&b).degree(), Some(2));
    }
}
