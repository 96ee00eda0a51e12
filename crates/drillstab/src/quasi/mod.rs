//! Any characteristic quasi-polynomial D(λ) = Σₖ pₖ(λ)·e^{−λτₖ}: several delays, retarded
//! or neutral; its roots right of a floor, their count right of a vertical line, the
//! essential spectrum of a neutral one, and the stability verdict.
//!
//! ## Method, and why
//!
//! The lumped drill string's pipeline ([`crate::spectrum`]) locates roots by a Chebyshev
//! discretisation of a state-space system x′ = Ax + Bx(t − τ). A general quasi-polynomial —
//! several delays, or neutral (the highest power of λ carries delayed terms too) — has no
//! such system at hand, and a neutral one has infinitely many roots in every strip
//! c_D − ε < Re λ, so no finite discretisation can hold them. This module works on D itself:
//!
//! 1. **Count** ([`count`]): the argument principle on the vertical line Re λ = σ, with
//!    h(λ) = D(λ)/((λ − σ + 1)ⁿ·A(λ)), where A(λ) = Σₖ aₖe^{−λτₖ} collects the coefficients
//!    aₖ of the top power λⁿ (the difference operator). Right of the essential abscissa,
//!    A has no zeros and |A| is bounded below, so h → 1 as |Im λ| → ∞ on the line and on the
//!    half-plane right of it; the winding of h on [0, Ω*] counts the roots right of the line
//!    (the same continuous Stépán formula as [`crate::spectrum::counting`], extended by the
//!    factor A, the standard treatment of neutral equations; Hale & Verduyn Lunel 1993,
//!    ch. 9).
//! 2. **Locate** ([`roots`]): the argument principle on rectangles of the right half-plane
//!    part Re λ > floor, |λ| ≤ ρ* (a proven bound on the roots there), bisected until each
//!    holds one root, which Newton polishes from the rectangle's centre (the argument-
//!    principle subdivision of Delves & Lyness 1967; QPmR of Vyhlídal & Zítek uses the
//!    zero-level contours of Re D and Im D on a grid instead — the rectangle counts here
//!    give the number of roots to find in each region, so no grid resolution must be guessed).
//! 3. **Essential spectrum** ([`neutral`]): c_D = sup{Re z : A(z) = 0}, exact for one
//!    neutral delay and for commensurate delays (roots of a polynomial in e^{−λh}), else the
//!    Hale bound (exact for rationally independent delays, an upper bound otherwise).
//! 4. **Verdict**: stable or unstable only when the polished roots right of 0 agree with the
//!    count there; a neutral spectrum with c_D ≥ 0 (within tolerance) is never stable.
//!
//! Deflation: when λ = 0 is a root for every parameter value (the drift root of the lumped
//! drill string at κ = 0, or s = 0 of the distributed torsional model [`presets`]),
//! [`QuasiPolynomial::new`] with `deflate_zero` counts and verdicts D(λ)/λ instead, evaluated
//! without cancellation as Σₖ qₖ(λ)e^{−λτₖ} − Σₖ pₖ(0)τₖφ₁(−λτₖ), qₖ = (pₖ − pₖ(0))/λ.
//!
//! Named parameters ([`template`]) let coefficients and delays be expressions (`"K*eta"`,
//! `"1/omega_bar"`), for the charts and critical values ([`chart`]) over two of them.

pub mod chart;
pub mod count;
pub mod neutral;
pub mod presets;
pub mod roots;
pub mod template;

use crate::error::{Error, Result};
use crate::poly::{Poly, phi1};
pub use neutral::{EssentialMethod, EssentialSpectrum};
use num_complex::Complex64;

/// One term pₖ(λ)·e^{−λτₖ} of a quasi-polynomial.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// Coefficients of pₖ in ascending powers of λ.
    pub poly: Vec<f64>,
    /// The delay τₖ ≥ 0.
    pub delay: f64,
}

#[derive(Debug, Clone, PartialEq)]
struct Inner {
    p: Poly,
    /// (pₖ(λ) − pₖ(0))/λ.
    q: Poly,
    p0: f64,
    tau: f64,
}

/// D(λ) = Σₖ pₖ(λ)e^{−λτₖ}, validated and normalised: terms of equal delay merged, the
/// smallest delay shifted to 0 (D·e^{λτ_min}, the same roots), zero terms dropped.
///
/// It must not be of advanced type: the term of the smallest delay carries the top power
/// λⁿ (otherwise roots with Re λ → +∞ exist and no verdict is possible).
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiPolynomial {
    terms: Vec<Inner>,
    degree: usize,
    shift: f64,
    deflate_zero: bool,
    /// A(λ) = Π_j A_j(λ) when the caller knows the difference operator as a product
    /// ([`QuasiPolynomial::with_factored_operator`]).
    operator_factors: Option<Vec<neutral::TorusFactor>>,
    /// Their essential spectrum, computed once.
    factored_essential: Option<EssentialSpectrum>,
}

/// The value, derivative and rounding scale of D at one point (as for the lumped model).
pub use crate::characteristic::CharValue;

impl QuasiPolynomial {
    /// Validate and normalise `terms`. With `deflate_zero`, λ = 0 must be a root
    /// (|D(0)| ≤ 1e-12·Σₖ|pₖ(0)|) and is set aside by counting D(λ)/λ.
    ///
    /// Errors name the term (1-based, in the order given) and the field.
    pub fn new(terms: &[Term], deflate_zero: bool) -> Result<Self> {
        if terms.is_empty() {
            return Err(Error::InvalidQuasiPolynomial(
                "a quasi-polynomial needs at least one term".into(),
            ));
        }
        let mut merged: Vec<(f64, Vec<f64>)> = Vec::new();
        for (k, t) in terms.iter().enumerate() {
            if !t.delay.is_finite() || t.delay < 0.0 {
                return Err(Error::invalid(
                    &format!("term {}: delay", k + 1),
                    t.delay,
                    "finite and >= 0",
                ));
            }
            if t.poly.is_empty() {
                return Err(Error::InvalidQuasiPolynomial(format!(
                    "term {}: poly must list at least one coefficient",
                    k + 1
                )));
            }
            for (j, c) in t.poly.iter().enumerate() {
                if !c.is_finite() {
                    return Err(Error::invalid(
                        &format!("term {}: poly[{j}]", k + 1),
                        *c,
                        "finite",
                    ));
                }
            }
            match merged.iter_mut().find(|(d, _)| *d == t.delay) {
                Some((_, p)) => {
                    if p.len() < t.poly.len() {
                        p.resize(t.poly.len(), 0.0);
                    }
                    for (a, b) in p.iter_mut().zip(&t.poly) {
                        *a += b;
                    }
                }
                None => merged.push((t.delay, t.poly.clone())),
            }
        }
        for (_, p) in &mut merged {
            while p.last() == Some(&0.0) {
                p.pop();
            }
        }
        merged.retain(|(_, p)| !p.is_empty());
        if merged.is_empty() {
            return Err(Error::InvalidQuasiPolynomial(
                "every coefficient of the quasi-polynomial is zero".into(),
            ));
        }
        merged.sort_by(|a, b| a.0.total_cmp(&b.0));
        let degree = merged.iter().map(|(_, p)| p.len() - 1).max().unwrap_or(0);
        let shift = merged[0].0;
        if merged[0].1.len() - 1 != degree {
            let top = merged
                .iter()
                .find(|(_, p)| p.len() - 1 == degree)
                .map_or(0.0, |(d, _)| *d);
            return Err(Error::InvalidQuasiPolynomial(format!(
                "advanced type: the top power lambda^{degree} first appears at delay {top}, \
                 but the smallest delay is {shift}; the term of the smallest delay must carry \
                 the highest power of lambda (retarded or neutral equations only)"
            )));
        }
        let inner: Vec<Inner> = merged
            .into_iter()
            .map(|(d, p)| Inner {
                q: Poly(p[1..].to_vec()),
                p0: p[0],
                p: Poly(p),
                tau: d - shift,
            })
            .collect();
        if deflate_zero {
            let d0: f64 = inner.iter().map(|t| t.p0).sum();
            let size: f64 = inner.iter().map(|t| t.p0.abs()).sum();
            if d0.abs() > 1e-12 * size {
                return Err(Error::invalid(
                    "deflate_zero: D(0)",
                    d0,
                    "0 (lambda = 0 must be a root to be deflated)",
                ));
            }
            if degree == 0 {
                return Err(Error::InvalidQuasiPolynomial(
                    "deflate_zero needs a polynomial part of degree >= 1".into(),
                ));
            }
        }
        Ok(Self {
            terms: inner,
            degree,
            shift,
            deflate_zero,
            operator_factors: None,
            factored_essential: None,
        })
    }

    /// The same quasi-polynomial with its difference operator A(λ) known as a product of
    /// factors Πⱼ Aⱼ(λ), each a polynomial in base exponentials ([`neutral::TorusFactor`]).
    /// The essential abscissa is then the largest of the factors' (torus) abscissae and the
    /// lower bound of |A| on a line the product of the factors' bounds: exact where the Hale
    /// bound of the expanded product is not (the coupled axial–torsional wave string of
    /// [`crate::distributed`] multiplies two operators with incommensurate delays, and a
    /// pipe-and-BHA chain has round trips 2T₁, 2T₂ and their sum; the expanded Hale bound
    /// can lie right of 0 although every factor is strongly stable).
    ///
    /// Refused ([`Error::InvalidQuasiPolynomial`]) when a factor lacks a term without delay
    /// or the expanded product differs from the operator of the terms by more than 1e-9
    /// relative (after scaling by a constant).
    pub fn with_factored_operator(self, factors: &[neutral::TorusFactor]) -> Result<Self> {
        self.factored(factors, None)
    }

    /// [`Self::with_factored_operator`] with the factors (and their essential spectrum,
    /// computed once) of `reference`, e.g. the same string at another operating point: the
    /// product is checked against this operator as there, the torus search is not repeated.
    pub fn with_factored_operator_of(self, reference: &QuasiPolynomial) -> Result<Self> {
        match (&reference.operator_factors, reference.factored_essential) {
            (Some(f), Some(e)) => {
                let f = f.clone();
                self.factored(&f, Some(e))
            }
            _ => Err(Error::InvalidQuasiPolynomial(
                "the reference quasi-polynomial has no factored operator".into(),
            )),
        }
    }

    fn factored(
        mut self,
        factors: &[neutral::TorusFactor],
        known: Option<EssentialSpectrum>,
    ) -> Result<Self> {
        let mut factors = factors.to_vec();
        let mut prod: Vec<(f64, f64)> = vec![(1.0, 0.0)];
        for (j, f) in factors.iter().enumerate() {
            let part = neutral::sorted_part(&f.expand());
            let has_constant = f
                .terms
                .iter()
                .any(|(a, m)| *a != 0.0 && m.iter().all(|k| *k == 0));
            if part.is_empty() || !has_constant || part.iter().any(|(a, _)| !a.is_finite()) {
                return Err(Error::InvalidQuasiPolynomial(format!(
                    "operator factor {}: needs finite coefficients and a term without delay",
                    j + 1
                )));
            }
            let mut next: Vec<(f64, f64)> = Vec::with_capacity(prod.len() * part.len());
            for &(a, t) in &prod {
                for &(b, u) in &part {
                    next.push((a * b, t + u));
                }
            }
            prod = neutral::sorted_part(&next);
        }
        let own = self.neutral_part();
        let scale = own[0].0 / prod[0].0;
        let size = own.iter().map(|(a, _)| a.abs()).fold(0.0, f64::max);
        let at = |list: &[(f64, f64)], d: f64| {
            list.iter()
                .filter(|(_, e)| (e - d).abs() <= 1e-9 * d.abs().max(1.0))
                .map(|(a, _)| *a)
                .sum::<f64>()
        };
        for &(_, d) in own.iter().chain(prod.iter()) {
            let diff = (at(&own, d) - scale * at(&prod, d)).abs();
            if diff > 1e-9 * size {
                return Err(Error::InvalidQuasiPolynomial(format!(
                    "the factors' product differs from the difference operator at delay {d} \
                     by {diff:e} (relative to {size:e})"
                )));
            }
        }
        if let Some(first) = factors.first_mut() {
            for x in first.terms.iter_mut() {
                x.0 *= scale;
            }
        }
        // a constant scale changes neither c_D nor the strong abscissa
        self.factored_essential =
            Some(known.unwrap_or_else(|| neutral::torus_essential_spectrum(&factors)));
        self.operator_factors = Some(factors);
        Ok(self)
    }

    /// The factors of the difference operator, when given ([`Self::with_factored_operator`]).
    pub fn operator_factors(&self) -> Option<&[neutral::TorusFactor]> {
        self.operator_factors.as_deref()
    }

    /// D = P₀(λ) + P₁(λ)e^{−λτ} (one delay), e.g. the lumped drill string's split.
    pub fn single_delay(p0: &[f64], p1: &[f64], tau: f64, deflate_zero: bool) -> Result<Self> {
        Self::new(
            &[
                Term {
                    poly: p0.to_vec(),
                    delay: 0.0,
                },
                Term {
                    poly: p1.to_vec(),
                    delay: tau,
                },
            ],
            deflate_zero,
        )
    }

    /// The lumped drill string's D(λ) (ERRATA §1) as a quasi-polynomial, its drift root
    /// λ = 0 (κ = 0) deflated.
    pub fn drill_string(p: &crate::DimensionlessParams) -> Result<Self> {
        let cf = crate::characteristic::DrillStringCharacteristic::new(p)?;
        let (p0, p1) = cf.polynomials();
        Self::single_delay(p0, p1, p.delay(), p.kappa == 0.0)
    }

    /// The normalised terms (delays after the shift).
    pub fn terms(&self) -> Vec<Term> {
        self.terms
            .iter()
            .map(|t| Term {
                poly: t.p.0.clone(),
                delay: t.tau,
            })
            .collect()
    }

    /// n, the highest power of λ.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The smallest delay given, removed from every term (D·e^{λ·shift} has the same roots).
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// The largest delay (after the shift).
    pub fn max_delay(&self) -> f64 {
        self.terms.last().map_or(0.0, |t| t.tau)
    }

    /// Whether λ = 0 is set aside (counted and verdicted as D(λ)/λ).
    pub fn deflates_zero(&self) -> bool {
        self.deflate_zero
    }

    /// The difference operator A(λ) = Σₖ aₖe^{−λτₖ}: (aₖ, τₖ) for every term that carries
    /// λⁿ, the first at τ = 0.
    pub fn neutral_part(&self) -> Vec<(f64, f64)> {
        self.terms
            .iter()
            .filter(|t| t.p.0.len() == self.degree + 1)
            .map(|t| (t.p.0[self.degree], t.tau))
            .collect()
    }

    /// Whether a delayed term carries λⁿ (a neutral equation).
    pub fn is_neutral(&self) -> bool {
        self.neutral_part().len() > 1
    }

    /// D, dD/dλ and the rounding scale Σₖ|e^{−λτₖ}|·Σⱼ|p_kj||λ|ʲ at λ.
    pub fn eval(&self, lambda: Complex64) -> CharValue {
        let r = lambda.norm();
        let mut value = Complex64::new(0.0, 0.0);
        let mut derivative = Complex64::new(0.0, 0.0);
        let mut scale = 0.0;
        for t in &self.terms {
            let e = if t.tau == 0.0 {
                Complex64::new(1.0, 0.0)
            } else {
                (-lambda * t.tau).exp()
            };
            let (p, dp) = t.p.eval2(lambda);
            value += p * e;
            derivative += (dp - t.tau * p) * e;
            scale += e.norm() * t.p.abs_sum(r);
        }
        CharValue {
            value,
            derivative,
            scale: scale.max(f64::MIN_POSITIVE),
        }
    }

    /// The function whose roots are counted: D(λ)/λ when zero is deflated (without
    /// cancellation near 0, see the module doc), else D; with its derivative and the
    /// rounding scale (divided by |λ| when deflated, away from 0).
    pub fn eval_reduced(&self, lambda: Complex64) -> CharValue {
        if !self.deflate_zero {
            return self.eval(lambda);
        }
        let r = lambda.norm();
        let mut value = Complex64::new(0.0, 0.0);
        let mut derivative = Complex64::new(0.0, 0.0);
        let mut scale = 0.0;
        for t in &self.terms {
            let e = if t.tau == 0.0 {
                Complex64::new(1.0, 0.0)
            } else {
                (-lambda * t.tau).exp()
            };
            let (q, dq) = t.q.eval2(lambda);
            value += q * e;
            derivative += (dq - t.tau * q) * e;
            scale += e.norm() * t.q.abs_sum(r);
            if t.p0 != 0.0 && t.tau != 0.0 {
                // φ₁ from e away from 0 (one exponential per term)
                let z = -lambda * t.tau;
                let (f, df) = if z.norm_sqr() < 0.25 {
                    phi1(z)
                } else {
                    let f = (e - 1.0) / z;
                    (f, (e - f) / z)
                };
                value -= t.p0 * t.tau * f;
                derivative += t.p0 * t.tau * t.tau * df;
                scale += (t.p0 * t.tau).abs() * f.norm();
            }
        }
        CharValue {
            value,
            derivative,
            scale: scale.max(f64::MIN_POSITIVE),
        }
    }

    /// Σₖ e^{−στₖ}·(coefficients below the top power of the reduced function), as a
    /// polynomial bound in r = |λ| (used by the tail and radius bounds), and the bound
    /// Σₖ |pₖ(0)|(1 + e^{−στₖ}) of the deflation's φ₁ part times |λ| (0 without deflation).
    pub(crate) fn lower_bound_parts(&self, sigma: f64) -> (Poly, f64) {
        let m = self.reduced_degree();
        let mut lower = vec![0.0; m.max(1)];
        let mut phi = 0.0;
        for t in &self.terms {
            let g = (-sigma * t.tau).exp();
            let coeffs = if self.deflate_zero { &t.q.0 } else { &t.p.0 };
            for (j, c) in coeffs.iter().enumerate().take(m) {
                lower[j] += g * c.abs();
            }
            if self.deflate_zero && t.tau > 0.0 {
                phi += t.p0.abs() * (1.0 + g);
            }
        }
        (Poly(lower), phi)
    }

    /// Degree of the reduced function's top power (n, or n − 1 when zero is deflated).
    pub fn reduced_degree(&self) -> usize {
        self.degree - usize::from(self.deflate_zero)
    }

    /// The reduced function g and g′ ([`Self::eval_reduced`]) with A and A′
    /// ([`Self::difference_operator`]) in one pass: each e^{−λτₖ} computed once, and φ₁ of the
    /// deflation taken from it away from 0 (the count's inner loop).
    pub fn eval_with_operator(&self, lambda: Complex64) -> [Complex64; 4] {
        let mut g = Complex64::new(0.0, 0.0);
        let mut dg = g;
        let mut a = g;
        let mut da = g;
        // e^{−λτ} of a delay that is exactly the sum of two earlier ones (e.g. 2 + t_N of the
        // wave models) as the product of theirs: one sin/cos and exp fewer, the same value to
        // rounding (few-term equations only, where the search is cheap)
        const SHARED: usize = 8;
        let share = self.terms.len() <= SHARED;
        let mut seen = [(0.0f64, Complex64::new(0.0, 0.0)); SHARED];
        let mut n_seen = 0;
        for t in &self.terms {
            let e = if t.tau == 0.0 {
                Complex64::new(1.0, 0.0)
            } else {
                let mut product = None;
                'pairs: for i in 0..n_seen {
                    for j in i..n_seen {
                        if seen[i].0 != 0.0 && seen[j].0 != 0.0 && seen[i].0 + seen[j].0 == t.tau {
                            product = Some(seen[i].1 * seen[j].1);
                            break 'pairs;
                        }
                    }
                }
                product.unwrap_or_else(|| (-lambda * t.tau).exp())
            };
            if share {
                seen[n_seen] = (t.tau, e);
                n_seen += 1;
            }
            if self.deflate_zero {
                let (q, dq) = t.q.eval2(lambda);
                g += q * e;
                dg += (dq - t.tau * q) * e;
                if t.tau != 0.0 && t.p0 != 0.0 {
                    let z = -lambda * t.tau;
                    let (f, df) = if z.norm_sqr() < 0.25 {
                        phi1(z)
                    } else {
                        let f = (e - 1.0) / z;
                        (f, (e - f) / z)
                    };
                    g -= t.p0 * t.tau * f;
                    dg += t.p0 * t.tau * t.tau * df;
                }
            } else {
                let (p, dp) = t.p.eval2(lambda);
                g += p * e;
                dg += (dp - t.tau * p) * e;
            }
            if t.p.0.len() == self.degree + 1 {
                let c = t.p.0[self.degree] * e;
                a += c;
                da -= t.tau * c;
            }
        }
        [g, dg, a, da]
    }

    /// A(λ) = Σₖ aₖe^{−λτₖ} and its derivative.
    pub fn difference_operator(&self, lambda: Complex64) -> (Complex64, Complex64) {
        let mut a = Complex64::new(0.0, 0.0);
        let mut da = Complex64::new(0.0, 0.0);
        for (c, tau) in self.neutral_part() {
            let e = (-lambda * tau).exp() * c;
            a += e;
            da -= tau * e;
        }
        (a, da)
    }

    /// The essential spectrum of a neutral quasi-polynomial (see [`neutral`]).
    pub fn essential_spectrum(&self) -> EssentialSpectrum {
        match self.factored_essential {
            None => neutral::essential_spectrum(&self.neutral_part()),
            Some(e) => e,
        }
    }
}
