//! Roots right of a vertical line, and inside a rectangle, by the argument principle.
//!
//! **Line.** With m the reduced degree (n, or n − 1 with zero deflated), g the reduced
//! function ([`QuasiPolynomial::eval_reduced`]) and A the difference operator, let
//!
//! ```text
//! h(λ) = g(λ) / ((λ − σ + 1)ᵐ · A(λ)).
//! ```
//!
//! Right of the essential abscissa A has no zeros and |A| ≥ m_A(σ) > 0 on Re λ ≥ σ
//! ([`line_lower_bound`]; by Phragmén–Lindelöf the bound on the line holds on the
//! half-plane), and (λ − σ + 1)ᵐ vanishes only at σ − 1. On the line,
//! |h − 1| ≤ [L(|σ| + ω) + Φ/ω + ((|σ| + ω + |1 − σ|)ᵐ − (|σ| + ω)ᵐ)·Σ|aₖ|e^{−στₖ}] / (ωᵐ m_A)
//! with L(r) = Σₖ e^{−στₖ}Σ_{j<m}|g_kj|rʲ (the lower powers) and Φ the deflation's φ₁ part
//! (`QuasiPolynomial::lower_bound_parts`); beyond the Ω* where this is ≤ 0.8 nothing winds,
//! and h → 1 right of the line, so the number of roots with Re λ > σ is
//! (the level is [`TAIL_LEVEL`] = 0.8; any level below 1 keeps Re h > 0 beyond Ω*)
//!
//! ```text
//! N(σ) = −(1/π)·Δ_{ω∈[0,∞)} arg h(σ + iω)      (real coefficients: h(σ − iω) = conj h)
//! ```
//!
//! tracked on [0, Ω*] with steps limited by |d log h/dω| and by the period 2π/τ_max,
//! each step checked against the trapezoidal prediction of the change of log h, and the tail
//! adding −Arg h(Ω*). **Rectangle.** The winding of g along its boundary, tracked the same
//! way edge by edge.
//!
//! Limits: a count whose long-delay estimate (τ_max/π)·Ω*·max(m, 1) of the roots near the
//! line exceeds [`MAX_COUNTED_ROOTS`] is refused before it starts.

use super::QuasiPolynomial;
use super::neutral::{EssentialMethod, EssentialSpectrum};
use crate::budget::{Budget, MAX_COUNTED_ROOTS};
use crate::error::{Error, Result};
pub use crate::spectrum::RootCount;
use num_complex::Complex64;
use std::f64::consts::PI;

const MAX_ARG_STEP: f64 = 0.35;

/// Beyond the tail frequency |h − 1| ≤ this (< 1: Re h > 0 there, so arg h cannot wind and
/// h → 1 leaves exactly −Arg h(Ω*) to add).
pub const TAIL_LEVEL: f64 = 0.8;

/// A lower bound of |A(σ + iω)| over all ω (and so over Re λ ≥ σ), or `None` when σ is at
/// or left of the essential abscissa c_D (then A has zeros right of the line) or no positive
/// bound is known (too close to it):
/// |a₀| for a retarded equation; else 2·maxⱼbⱼ − Σⱼbⱼ with bⱼ = |aⱼ|e^{−στⱼ} when positive
/// (the reverse triangle inequality); else, for commensurate delays (A periodic in ω with
/// period 2π/h), the minimum over 2¹⁴ samples of one period less the Lipschitz bound
/// Σ|aⱼ|τⱼe^{−στⱼ} times half the sample spacing.
pub fn line_lower_bound(qp: &QuasiPolynomial, sigma: f64) -> Option<f64> {
    // left of c_D, A has zeros right of the line (|A| > 0 on the line itself is not enough)
    let essential = qp.essential_spectrum();
    if sigma.is_nan() || sigma <= essential.abscissa {
        return None;
    }
    match qp.operator_factors() {
        None => part_lower_bound(&qp.neutral_part(), &essential, sigma),
        // |A| = Πⱼ|Aⱼ| ≥ Πⱼ m_j on the line
        Some(factors) => factors.iter().try_fold(1.0, |acc, f| {
            let part = super::neutral::sorted_part(&f.expand());
            let e = super::neutral::essential_spectrum(&part);
            let m = match e.method {
                EssentialMethod::Retarded => part[0].0.abs(),
                EssentialMethod::SingleDelay => part_lower_bound(&part, &e, sigma)?,
                _ if f.usable() => f.lower_bound(sigma)?,
                _ => part_lower_bound(&part, &e, sigma)?,
            };
            Some(acc * m)
        }),
    }
}

/// A lower bound of |A(σ + iω)| over ω for A = Σ aₖe^{−λτₖ} given as `part`, σ right of its
/// essential abscissa: the triangle bound 2 maxₖ|aₖ|e^{−στₖ} − Σₖ|aₖ|e^{−στₖ}, or for
/// commensurate delays the minimum over one period on a fine grid less its Lipschitz margin.
fn part_lower_bound(part: &[(f64, f64)], essential: &EssentialSpectrum, sigma: f64) -> Option<f64> {
    let b: Vec<f64> = part
        .iter()
        .map(|(a, t)| a.abs() * (-sigma * t).exp())
        .collect();
    let sum: f64 = b.iter().sum();
    let max = b.iter().cloned().fold(0.0, f64::max);
    let tri = 2.0 * max - sum;
    if tri > 0.0 && tri.is_finite() {
        return Some(tri);
    }
    if let EssentialMethod::Commensurate { base } = essential.method {
        let period = 2.0 * PI / base;
        let n = 1 << 14;
        let dw = period / n as f64;
        let lip: f64 = part
            .iter()
            .map(|(a, t)| a.abs() * t * (-sigma * t).exp())
            .sum();
        let eval = |w: f64| {
            let l = Complex64::new(sigma, w);
            part.iter()
                .map(|(a, t)| (-l * *t).exp() * *a)
                .sum::<Complex64>()
                .norm()
        };
        let min = (0..n)
            .map(|k| eval(k as f64 * dw))
            .fold(f64::INFINITY, f64::min);
        let bound = min - 0.5 * lip * dw;
        return (bound > 0.0).then_some(bound);
    }
    None
}

/// The smallest ω (doubling, then at most 200 bisections to 1e-3 relative) with
/// `bound(ω) ≤ level`, for a `bound` that decreases with ω; 0 when it holds at every ω > 0
/// (a bound identically 0), infinite when nowhere below 1e300.
pub(crate) fn frequency_below(bound: impl Fn(f64) -> f64, level: f64) -> f64 {
    let mut hi = 1.0;
    while bound(hi) > level {
        hi *= 2.0;
        if hi > 1e300 {
            return f64::INFINITY;
        }
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        if hi - lo <= 1e-3 * hi {
            return hi;
        }
        let mid = 0.5 * (lo + hi);
        if bound(mid) <= level {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    if lo == 0.0 { 0.0 } else { hi }
}

/// The tail frequency Ω*(σ) of the line count (module doc), given m_A(σ).
pub fn tail_frequency(qp: &QuasiPolynomial, sigma: f64, m_a: f64) -> f64 {
    tail_frequency_at(qp, sigma, m_a, TAIL_LEVEL)
}

/// The smallest Ω beyond which the module doc's bound of |h − 1| on the line Re λ = σ is at
/// most `level` (< 1); [`tail_frequency`] is `level` = [`TAIL_LEVEL`]. A caller counting a
/// function that differs from this one by a bounded amount in the tail (the exact damping
/// form of [`crate::distributed`]) takes a lower level and adds its own bound.
pub fn tail_frequency_at(qp: &QuasiPolynomial, sigma: f64, m_a: f64, level: f64) -> f64 {
    let m = qp.reduced_degree() as i32;
    let (lower, phi) = qp.lower_bound_parts(sigma);
    let a_sum: f64 = qp
        .neutral_part()
        .iter()
        .map(|(a, t)| a.abs() * (-sigma * t).exp())
        .sum();
    let shift = (1.0 - sigma).abs();
    let bound = |w: f64| {
        let r = sigma.abs() + w;
        let binom = (r + shift).powi(m) - r.powi(m);
        (lower.abs_sum(r) + phi / w + binom * a_sum) / (w.powi(m) * m_a)
    };
    frequency_below(bound, level)
}

/// Evaluations a line count at σ needs (about 4τ_max per unit of frequency, at least a few
/// hundred), and the long-delay estimate of the roots near the line; `None` when σ is at or
/// left of the essential spectrum.
pub fn count_work(qp: &QuasiPolynomial, sigma: f64) -> Option<(f64, f64)> {
    let m_a = line_lower_bound(qp, sigma)?;
    let top = tail_frequency(qp, sigma, m_a);
    let tau = qp.max_delay();
    let roots = tau / PI * top * qp.degree().max(1) as f64;
    Some((top * (4.0 * tau + 20.0) + 200.0, roots))
}

pub(crate) fn essential_refusal(qp: &QuasiPolynomial, name: &str, sigma: f64) -> Error {
    let e = qp.essential_spectrum();
    Error::invalid(
        name,
        sigma,
        &format!(
            "right of the essential spectrum Re = c_D = {:.6e} ({:?}; infinitely many roots lie \
             right of any line at or left of it)",
            e.abscissa, e.method
        ),
    )
}

/// ln z with ln|z| = ½ ln(x² + y²) when x² + y² is a normal number (no `hypot`, the count's
/// hottest call; the two forms differ by an ulp), else the library's overflow-safe form.
#[inline]
fn fast_ln(z: Complex64) -> Complex64 {
    let n2 = z.norm_sqr();
    if n2 > 1e-300 && n2 < 1e300 {
        Complex64::new(0.5 * n2.ln(), z.im.atan2(z.re))
    } else {
        z.ln()
    }
}

/// |z| by √(x² + y²) when x² + y² is normal, else `hypot`.
#[inline]
fn fast_norm(z: Complex64) -> f64 {
    let n2 = z.norm_sqr();
    if n2 > 1e-300 && n2 < 1e300 {
        n2.sqrt()
    } else {
        z.norm()
    }
}

/// Count the roots with Re λ > σ (λ = 0 excluded when deflated).
///
/// Refused: σ not right of the essential spectrum ([`Error::InvalidParameter`] `sigma`);
/// too many roots near the line ([`Error::TooLarge`]). [`Error::CountFailed`] when a root lies
/// on the line (within rounding).
pub fn count_right_of(qp: &QuasiPolynomial, sigma: f64, budget: &Budget) -> Result<RootCount> {
    budget.check()?;
    if !sigma.is_finite() {
        return Err(Error::invalid("sigma", sigma, "finite"));
    }
    let m_a = line_lower_bound(qp, sigma).ok_or_else(|| essential_refusal(qp, "sigma", sigma))?;
    let omega_max = tail_frequency(qp, sigma, m_a);
    let tau = qp.max_delay();
    check_tail(qp, sigma, omega_max, m_a)?;
    // The pieces of log h tracked apart: g (roots right of the line wind it) and A (zeros
    // left of the line, as close as the essential abscissa): near the essential line a root
    // of g and a zero of A can sit within 1e-5 of each other, their swings of arg cancel in
    // h and a step over both would lose one of them. (1 + iω)ᵐ turns by less than π/2.
    let eval = |w: f64| -> [(Complex64, Complex64); 2] {
        let [g, dg, a, da] = qp.eval_with_operator(Complex64::new(sigma, w));
        log_pair(g, dg, a, da)
    };
    wind_on_line(sigma, qp.reduced_degree(), omega_max, tau, &eval, budget)
}

/// The refusal of a line count whose long-delay estimate (τ_max/π)·Ω*·max(n, 1) of the
/// roots near the line exceeds [`MAX_COUNTED_ROOTS`] or whose tail Ω* is infinite.
pub(crate) fn check_tail(qp: &QuasiPolynomial, sigma: f64, omega_max: f64, m_a: f64) -> Result<()> {
    let tau = qp.max_delay();
    let estimate = tau / PI * omega_max * qp.degree().max(1) as f64;
    // an infinite tail (e^{−στ} overflows far left of the axis) is too large, not a failure
    if estimate > MAX_COUNTED_ROOTS || !omega_max.is_finite() {
        return Err(Error::TooLarge {
            name: "sigma".into(),
            value: sigma,
            limit: MAX_COUNTED_ROOTS,
            estimate: if estimate.is_nan() {
                f64::INFINITY
            } else {
                estimate
            },
            reason: format!(
                "about {estimate:.3e} roots near the line (largest delay {tau}, tail frequency \
                 {omega_max:.3e}; |A| >= {m_a:.3e} there), more than the limit {MAX_COUNTED_ROOTS:e}; \
                 count further right of the essential spectrum or with shorter delays"
            ),
        });
    }
    Ok(())
}

/// (log g, i g′/g) and (log A, i A′/A): the two pieces of log h that
/// [`wind_on_line`] tracks apart, from g, g′, A, A′ at a point of the line.
#[inline]
pub(crate) fn log_pair(
    g: Complex64,
    dg: Complex64,
    a: Complex64,
    da: Complex64,
) -> [(Complex64, Complex64); 2] {
    [
        (fast_ln(g), Complex64::i() * dg / g),
        (fast_ln(a), Complex64::i() * da / a),
    ]
}

/// The count of the module doc from arg h = arg g − m·arg(1 + iω) − arg A tracked on
/// [0, `omega_max`] (`eval(ω)` gives [`log_pair`] at σ + iω), the tail beyond `omega_max`
/// adding −Arg h(Ω*): the caller guarantees |h − 1| < 1 on the line beyond it. `tau` (the
/// largest delay) limits the step. Used by [`count_right_of`] and by the exact damping
/// form's count ([`crate::distributed::exact`]).
pub(crate) fn wind_on_line(
    sigma: f64,
    reduced_degree: usize,
    omega_max: f64,
    tau: f64,
    eval: &dyn Fn(f64) -> [(Complex64, Complex64); 2],
    budget: &Budget,
) -> Result<RootCount> {
    let fail = |reason: String| Error::CountFailed { sigma, reason };
    let m = reduced_degree as f64;
    let mut here = eval(0.0);
    if !here[0].0.re.is_finite() {
        return Err(fail("a root lies on the line at omega = 0".into()));
    }
    let mut args = [here[0].0.im, here[1].0.im];
    let start = args;
    let mut w = 0.0;
    let mut evaluations = 1;
    let mut closest = f64::INFINITY;
    let min_step = 1e-13 * omega_max.max(1.0);
    let max_step = (0.25 / tau.max(1e-12)).min(0.05 * omega_max.max(1.0));
    while w < omega_max {
        let rate_g = fast_norm(here[0].1);
        let rate = rate_g + fast_norm(here[1].1);
        closest = closest.min(1.0 / rate_g.max(1e-300));
        let remaining = omega_max - w;
        let mut step = (MAX_ARG_STEP / rate).min(max_step).min(remaining);
        loop {
            if evaluations % 4096 == 0 {
                budget.check()?;
            }
            if step < min_step && step < remaining {
                return Err(fail(format!(
                    "a root lies within {:.1e} of the line near omega = {w:.6}",
                    1.0 / rate
                )));
            }
            let next = eval(w + step);
            evaluations += 1;
            let mut dargs = [0.0; 2];
            let mut ok = true;
            for k in 0..2 {
                let change = next[k].0 - here[k].0;
                let darg = (change.im + PI).rem_euclid(2.0 * PI) - PI;
                let predicted = 0.5 * (here[k].1 + next[k].1) * step;
                ok &= next[k].0.re.is_finite()
                    && darg.abs() <= 2.0 * MAX_ARG_STEP
                    && (change.re - predicted.re).abs() <= 0.3
                    && (darg - predicted.im).abs() <= 0.3;
                dargs[k] = darg;
            }
            if ok {
                args[0] += dargs[0];
                args[1] += dargs[1];
                w = if step == remaining {
                    omega_max
                } else {
                    w + step
                };
                here = next;
                break;
            }
            step *= 0.5;
        }
    }
    // arg h = arg g − m·arg(1 + iω) − arg A; arg(1 + iω) = atan ω exactly
    let arg_h = |a: [f64; 2], w: f64| a[0] - m * w.atan() - a[1];
    let arg = arg_h(args, omega_max);
    let start_arg = arg_h(start, 0.0);
    let principal = (arg + PI).rem_euclid(2.0 * PI) - PI;
    let total_change = (arg - start_arg) - principal;
    let raw = -total_change / PI;
    let count = raw.round();
    if (raw - count).abs() > 0.05 || count < 0.0 {
        return Err(fail(format!("winding number {raw:.3} is not an integer")));
    }
    Ok(RootCount {
        count: count as usize,
        sigma,
        closest_approach: closest,
        evaluations,
    })
}

/// A closed rectangle [x₀, x₁] × [y₀, y₁] of the complex plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y0: f64,
    /// Top edge.
    pub y1: f64,
}

/// The number of roots of the reduced function inside `r` (its winding along the boundary,
/// counter-clockwise). `Err(CountFailed)` when a root lies on the boundary.
pub fn count_in_rect(qp: &QuasiPolynomial, r: &Rect, budget: &Budget) -> Result<usize> {
    let corners = [
        Complex64::new(r.x0, r.y0),
        Complex64::new(r.x1, r.y0),
        Complex64::new(r.x1, r.y1),
        Complex64::new(r.x0, r.y1),
    ];
    let max_len = 0.25 / qp.max_delay().max(1e-12);
    let mut total = 0.0;
    let mut evaluations = 0usize;
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        total += winding_along(qp, a, b, max_len, budget, &mut evaluations)?;
    }
    let raw = total / (2.0 * PI);
    let n = raw.round();
    if (raw - n).abs() > 0.05 || n < 0.0 {
        return Err(Error::CountFailed {
            sigma: r.x0,
            reason: format!("rectangle winding number {raw:.3} is not an integer"),
        });
    }
    Ok(n as usize)
}

fn winding_along(
    qp: &QuasiPolynomial,
    a: Complex64,
    b: Complex64,
    max_len: f64,
    budget: &Budget,
    evaluations: &mut usize,
) -> Result<f64> {
    let dir = b - a;
    let len = dir.norm();
    let eval = |t: f64| {
        let v = qp.eval_reduced(a + dir * t);
        (v.value.ln(), v.derivative / v.value * dir)
    };
    let (mut lg, mut dl) = eval(0.0);
    let fail = |z: Complex64| Error::CountFailed {
        sigma: z.re,
        reason: format!("a root lies on a rectangle edge near {z}"),
    };
    if !lg.re.is_finite() {
        return Err(fail(a));
    }
    let (mut t, mut arg) = (0.0, 0.0);
    let max_dt = (max_len / len).min(0.05);
    while t < 1.0 {
        let remaining = 1.0 - t;
        let mut dt = (MAX_ARG_STEP / dl.norm()).min(max_dt).min(remaining);
        loop {
            *evaluations += 1;
            if (*evaluations).is_multiple_of(4096) {
                budget.check()?;
            }
            if dt < 1e-14 && dt < remaining {
                return Err(fail(a + dir * t));
            }
            let (l2, d2) = eval(t + dt);
            let change = l2 - lg;
            let darg = (change.im + PI).rem_euclid(2.0 * PI) - PI;
            let predicted = 0.5 * (dl + d2) * dt;
            if l2.re.is_finite()
                && darg.abs() <= 2.0 * MAX_ARG_STEP
                && (change.re - predicted.re).abs() <= 0.3
                && (darg - predicted.im).abs() <= 0.3
            {
                arg += darg;
                t = if dt == remaining { 1.0 } else { t + dt };
                lg = l2;
                dl = d2;
                break;
            }
            dt *= 0.5;
        }
    }
    Ok(arg)
}
