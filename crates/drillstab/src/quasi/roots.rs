//! Every root right of a floor, the count, the essential spectrum and the verdict.
//!
//! The roots with Re λ > floor lie in |λ| < ρ*, where ρ*ᵐ·m_A > L(ρ*) + Φ/ρ* (a root has
//! |λᵐA(λ)| equal to the lower powers' size; notation of [`super::count`]). The rectangle
//! [floor, ρ*] × [−h₀, ρ*] (h₀ small, so real roots lie inside) is bisected, its longer side
//! first, by argument-principle counts ([`count_in_rect`]; one child is counted, the other
//! gets the rest) until a rectangle with one root lets Newton from its centre converge
//! inside it; conjugates are added. The list is *complete* when its length (with
//! multiplicity) equals the count on the floor's line ([`count_right_of`]), a different
//! contour.

use super::QuasiPolynomial;
use super::count::{
    Rect, count_in_rect, count_right_of, count_work, frequency_below, line_lower_bound,
};
use super::neutral::EssentialSpectrum;
use crate::budget::{Budget, MAX_COUNTED_ROOTS, MAX_LISTED_ROOTS};
use crate::characteristic::Mode;
use crate::error::{Error, Result};
use crate::spectrum::{Root, Verdict};
use num_complex::Complex64;
use serde::Serialize;

/// Tuning of [`quasi_spectrum`]. Pub fields; [`Default`] holds the recommended values.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiConfig {
    /// List every root with Re λ > this floor. `None`: −1 for a retarded equation; halfway
    /// between the essential abscissa c_D and 0 (not below −1) for a neutral one with
    /// c_D < 0; c_D + 0.1·max(1, |c_D|) when c_D ≥ 0; raised towards 0 when long delays put
    /// too many roots right of it ([`automatic_floor`]).
    pub floor: Option<f64>,
    /// Accepted relative residual |D(λ)|/scale of a polished root (default 1e-12).
    pub root_tolerance: f64,
    /// Newton iterations per root (default 60).
    pub max_newton_iterations: usize,
    /// |Re λ| (and |c_D|) below which the rightmost root (the essential spectrum) counts as on
    /// the imaginary axis (default 1e-9).
    pub marginal_tolerance: f64,
    /// Cancellation (default: unlimited).
    pub budget: Budget,
}

impl Default for QuasiConfig {
    fn default() -> Self {
        Self {
            floor: None,
            root_tolerance: 1e-12,
            max_newton_iterations: 60,
            marginal_tolerance: 1e-9,
            budget: Budget::unlimited(),
        }
    }
}

/// The roots right of the floor, the verdict and how they were obtained.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuasiSpectrum {
    /// Roots with Re λ > `floor`, by decreasing real part, conjugates both listed (λ = 0
    /// excluded when deflated). `mode` is `n/a`, `axial_fraction` none.
    pub roots: Vec<Root>,
    /// The floor.
    pub floor: f64,
    /// Whether the roots listed (with multiplicity) match the count on the floor's line.
    pub complete: bool,
    /// Roots right of the floor by the argument principle on its line.
    pub count_right_of_floor: Option<usize>,
    /// The verdict.
    pub verdict: Verdict,
    /// The largest real part of a listed root, or of the essential spectrum if that is larger
    /// (`NaN` if neither is known).
    pub spectral_abscissa: f64,
    /// Roots with Re λ > 0 by the argument principle (`None`: failed, or c_D ≥ 0).
    pub unstable_count: Option<usize>,
    /// Roots with Re λ > 0 among the polished roots (`None` if the floor is at or above 0).
    pub spectral_unstable_count: Option<usize>,
    /// Whether λ = 0 was deflated.
    pub zero_deflated: bool,
    /// The essential spectrum (neutral equations).
    pub essential: EssentialSpectrum,
    /// Why the verdict is marginal or the list incomplete, and what the essential spectrum
    /// implies.
    pub notes: Vec<String>,
}

/// Most roots (long-delay estimate) right of an automatic floor.
pub const AUTOMATIC_FLOOR_ROOTS: f64 = 1000.0;

/// The automatic floor (see [`QuasiConfig::floor`]), raised towards 0 (through −0.5, −0.25,
/// −0.1, … −0.001, 0) while the long-delay estimate of the roots right of it exceeds
/// [`AUTOMATIC_FLOOR_ROOTS`] (long delays put many roots near the axis).
pub fn automatic_floor(qp: &QuasiPolynomial) -> f64 {
    let e = qp.essential_spectrum();
    let c = e.abscissa;
    if c >= 0.0 {
        return c + 0.1 * c.abs().max(1.0);
    }
    let lowest = if c == f64::NEG_INFINITY {
        -1.0
    } else {
        (0.5 * c).max(-1.0)
    };
    let steps = [
        -1.0, -0.5, -0.25, -0.1, -0.05, -0.025, -0.01, -0.005, -0.0025, -0.001,
    ];
    for f in std::iter::once(lowest).chain(steps.into_iter().filter(|&f| f > lowest)) {
        if count_work(qp, f).is_some_and(|(_, roots)| roots <= AUTOMATIC_FLOOR_ROOTS) {
            return f;
        }
    }
    if lowest < 0.0 {
        lowest.max(-1e-4)
    } else {
        lowest
    }
}

/// Roots, count and verdict of `qp`.
///
/// Refused before work: a floor not right of the essential spectrum
/// ([`Error::InvalidParameter`] `floor`), or more than [`MAX_COUNTED_ROOTS`] roots near
/// the floor's line or more than [`MAX_LISTED_ROOTS`] right of it ([`Error::TooLarge`]
/// `floor`).
pub fn quasi_spectrum(qp: &QuasiPolynomial, config: &QuasiConfig) -> Result<QuasiSpectrum> {
    let budget = &config.budget;
    let essential = qp.essential_spectrum();
    let c_d = essential.abscissa;
    let floor = config.floor.unwrap_or_else(|| automatic_floor(qp));
    if !floor.is_finite() {
        return Err(Error::invalid("floor", floor, "finite"));
    }
    let m_a = line_lower_bound(qp, floor).ok_or_else(|| {
        Error::invalid(
            "floor",
            floor,
            &format!(
                "right of the essential spectrum Re = c_D = {c_d:.6e} (infinitely many roots \
                 lie right of any line at or left of it)"
            ),
        )
    })?;
    let mut notes = Vec::new();
    let rename = |e: Error| match e {
        Error::TooLarge {
            value,
            estimate,
            limit,
            reason,
            ..
        } => Error::TooLarge {
            name: "floor".into(),
            value,
            estimate,
            limit,
            reason,
        },
        other => other,
    };
    let line = count_right_of(qp, floor, &budget.silent()).map_err(rename);
    let line = match line {
        Ok(c) => Some(c.count),
        Err(e @ (Error::TooLarge { .. } | Error::Cancelled)) => return Err(e),
        Err(e) => {
            notes.push(format!("count on the floor's line failed: {e}"));
            None
        }
    };
    if let Some(n) = line
        && n > MAX_LISTED_ROOTS
    {
        return Err(Error::TooLarge {
            name: "floor".into(),
            value: floor,
            estimate: n as f64,
            limit: MAX_LISTED_ROOTS as f64,
            reason: format!(
                "{n} roots right of the floor, more than {MAX_LISTED_ROOTS} can be listed; \
                 raise the floor"
            ),
        });
    }
    let mut roots = if line == Some(0) {
        Vec::new()
    } else {
        locate(qp, floor, m_a, config)?
    };
    roots.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    let listed: usize = roots.iter().map(|r| r.multiplicity).sum();
    let complete = line == Some(listed);
    if !complete {
        notes.push(format!(
            "{listed} roots polished right of the floor, the argument principle counts {}",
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
    let spectral_unstable_count = (floor < 0.0 && complete).then(|| {
        roots
            .iter()
            .filter(|r| r.re > 0.0)
            .map(|r| r.multiplicity)
            .sum::<usize>()
    });
    let (verdict, unstable_count) = verdict_of(
        VerdictInputs {
            c_d,
            tol,
            floor,
            rightmost,
            spectral_unstable_count,
            which: "",
        },
        &mut notes,
        |notes| {
            if floor == 0.0 {
                line.ok_or(())
            } else {
                count_right_of(qp, 0.0, &budget.silent())
                    .map(|c| c.count)
                    .map_err(|e| notes.push(format!("count on the imaginary axis failed: {e}")))
            }
        },
    );
    if verdict == Verdict::Stable && essential.strong_abscissa >= 0.0 {
        notes.push(format!(
            "stable, but not strongly stable: the Hale bound c_H = {:.6e} >= 0 (small changes \
             of the delays can destabilise)",
            essential.strong_abscissa
        ));
    }
    Ok(QuasiSpectrum {
        roots,
        floor,
        complete,
        count_right_of_floor: line,
        verdict,
        spectral_abscissa,
        unstable_count,
        spectral_unstable_count,
        zero_deflated: qp.deflates_zero(),
        essential,
        notes,
    })
}

/// The radius ρ* bounding the roots with Re λ ≥ floor (see the module doc).
pub fn root_radius(qp: &QuasiPolynomial, floor: f64, m_a: f64) -> f64 {
    let m = qp.reduced_degree() as i32;
    let (lower, phi) = qp.lower_bound_parts(floor);
    if lower.0.iter().all(|&c| c == 0.0) && phi == 0.0 {
        return 0.0;
    }
    frequency_below(|r| (lower.abs_sum(r) + phi / r) / (r.powi(m) * m_a), 0.9)
}

fn locate(qp: &QuasiPolynomial, floor: f64, m_a: f64, config: &QuasiConfig) -> Result<Vec<Root>> {
    let rho = root_radius(qp, floor, m_a);
    let mut found: Vec<Root> = Vec::new();
    if rho <= floor {
        return Ok(found);
    }
    let h0 = 1e-3 * rho.min(1.0) * std::f64::consts::FRAC_1_SQRT_2;
    let region = Rect {
        x0: floor,
        x1: rho * (1.0 + 1e-3),
        y0: -h0,
        y1: rho * (1.0 + 1e-3),
    };
    let n = count_in_rect(qp, &region, &config.budget)?;
    let mut stack = vec![(region, n, 0usize)];
    while let Some((r, n, depth)) = stack.pop() {
        config.budget.check()?;
        if n == 0 {
            continue;
        }
        let (w, h) = (r.x1 - r.x0, r.y1 - r.y0);
        let size = w.max(h);
        let centre = Complex64::new(0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1));
        let tiny = size <= 1e-9 * centre.norm().max(1.0);
        if n == 1 || tiny {
            if let Some(root) = polish(qp, centre, size, config)
                && inside(&r, root.lambda(), size)
            {
                let mut root = root;
                root.multiplicity = n;
                if root.im.abs() <= 1e-10 * root.lambda().norm().max(1.0) {
                    root.im = 0.0;
                }
                found.push(root);
                continue;
            }
            if tiny || depth > 80 {
                return Err(Error::CountFailed {
                    sigma: floor,
                    reason: format!("{n} root(s) near {centre} could not be polished"),
                });
            }
        }
        // bisect the longer side, off-centre; move the cut if a root lies on it
        let mut split = None;
        for frac in [0.5 + 0.0123, 0.4371, 0.5813, 0.3719] {
            let (a, b) = if w >= h {
                let x = r.x0 + frac * w;
                (Rect { x1: x, ..r }, Rect { x0: x, ..r })
            } else {
                let y = r.y0 + frac * h;
                (Rect { y1: y, ..r }, Rect { y0: y, ..r })
            };
            match count_in_rect(qp, &a, &config.budget) {
                Ok(na) if na <= n => {
                    split = Some((a, na, b, n - na));
                    break;
                }
                Ok(_) | Err(Error::CountFailed { .. }) => continue,
                Err(e) => return Err(e),
            }
        }
        let (a, na, b, nb) = split.ok_or_else(|| Error::CountFailed {
            sigma: floor,
            reason: format!("no cut of the rectangle around {centre} avoids the roots"),
        })?;
        stack.push((a, na, depth + 1));
        stack.push((b, nb, depth + 1));
    }
    // mirror: keep the upper half (real roots once), add conjugates
    let mut out: Vec<Root> = Vec::new();
    for r in found.into_iter().filter(|r| r.im >= 0.0) {
        if r.im > 0.0 {
            out.push(Root { im: -r.im, ..r });
        }
        out.push(r);
    }
    if out.len() > MAX_LISTED_ROOTS || (out.len() as f64) > MAX_COUNTED_ROOTS {
        return Err(Error::TooLarge {
            name: "floor".into(),
            value: floor,
            estimate: out.len() as f64,
            limit: MAX_LISTED_ROOTS as f64,
            reason: "too many roots to list; raise the floor".into(),
        });
    }
    Ok(out)
}

fn inside(r: &Rect, z: Complex64, size: f64) -> bool {
    let m = 1e-9 * size.max(z.norm() * 1e-6);
    z.re >= r.x0 - m && z.re <= r.x1 + m && z.im >= r.y0 - m && z.im <= r.y1 + m
}

/// Newton on D from `seed`, within `travel` of it; the root with its residual, or `None`.
fn polish(qp: &QuasiPolynomial, seed: Complex64, travel: f64, c: &QuasiConfig) -> Option<Root> {
    let mut z = seed;
    let mut best: Option<(Complex64, f64, usize, f64)> = None;
    for it in 0..=c.max_newton_iterations {
        let v = qp.eval_reduced(z);
        let res = v.value.norm() / v.scale;
        if !res.is_finite() {
            return None;
        }
        let dsize = v.derivative.norm() * z.norm().max(1.0) / v.scale;
        if best.is_none_or(|b| res < b.1) {
            best = Some((z, res, it, dsize));
        }
        if res <= 4.0 * f64::EPSILON || v.derivative.norm() == 0.0 {
            break;
        }
        let step = v.value / v.derivative;
        z -= step;
        if (z - seed).norm() > 2.0 * travel.max(1e-12) {
            return None;
        }
        if step.norm() <= 4.0 * f64::EPSILON * z.norm().max(1.0) {
            let v = qp.eval_reduced(z);
            let res = v.value.norm() / v.scale;
            if best.is_none_or(|b| res < b.1) {
                best = Some((z, res, it + 1, dsize));
            }
            break;
        }
    }
    let (z, res, it, _) = best?;
    // report the larger of the residuals of the reduced function and of D itself
    let v = qp.eval(z);
    let residual = res.max(v.value.norm() / v.scale);
    (res <= c.root_tolerance).then_some(Root {
        re: z.re,
        im: z.im,
        residual,
        newton_iterations: it,
        multiplicity: 1,
        mode: Mode::Unclassified,
        axial_fraction: None,
    })
}

/// Count-only stability of `qp` (for charts and critical values): [`Verdict::Unstable`] when
/// c_D > tolerance or the count right of 0 is positive, [`Verdict::Stable`] when c_D < −tolerance
/// and the count is 0, [`Verdict::Marginal`] when c_D is within the tolerance of 0 or a root
/// lies on the axis (the count fails there). Returns the count when made.
pub fn quasi_stability(
    qp: &QuasiPolynomial,
    tolerance: f64,
    budget: &Budget,
) -> Result<(Verdict, Option<usize>)> {
    let c_d = qp.essential_spectrum().abscissa;
    if c_d > tolerance {
        return Ok((Verdict::Unstable, None));
    }
    if c_d >= -tolerance {
        return Ok((Verdict::Marginal, None));
    }
    match count_right_of(qp, 0.0, budget) {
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

/// What a verdict is decided from (see [`verdict_of`]).
pub(crate) struct VerdictInputs<'a> {
    /// The essential abscissa c_D of the difference operator.
    pub c_d: f64,
    /// How close to the axis a root or c_D counts as on it.
    pub tol: f64,
    /// The floor of the listed roots.
    pub floor: f64,
    /// Re of the rightmost listed root.
    pub rightmost: Option<f64>,
    /// Unstable roots among the listed ones, when the list is complete down to a floor < 0.
    pub spectral_unstable_count: Option<usize>,
    /// A word for the notes ("" or "exact ").
    pub which: &'a str,
}

/// The verdict of a spectrum and its unstable count: unstable if the essential spectrum lies
/// right of the axis, marginal on it; otherwise the count right of 0 (`count_at_zero`, run only
/// then) must agree with the polished roots (when they reach below 0), else marginal with a
/// note (the project's invariant). Shared by [`quasi_spectrum`] and the exact distributed
/// loop.
pub(crate) fn verdict_of(
    v: VerdictInputs,
    notes: &mut Vec<String>,
    count_at_zero: impl FnOnce(&mut Vec<String>) -> std::result::Result<usize, ()>,
) -> (Verdict, Option<usize>) {
    let VerdictInputs {
        c_d,
        tol,
        floor,
        rightmost,
        spectral_unstable_count,
        which,
    } = v;
    if c_d > tol {
        notes.push(format!(
            "essential spectrum at Re = c_D = {c_d:.6e} > 0: infinitely many roots right of 0"
        ));
        return (Verdict::Unstable, None);
    }
    if c_d >= -tol {
        notes.push(format!(
            "essential spectrum on the imaginary axis (c_D = {c_d:.3e}): roots accumulate at \
             Re = 0, never exponentially stable"
        ));
        return (Verdict::Marginal, None);
    }
    let Ok(n) = count_at_zero(notes) else {
        return (Verdict::Marginal, None);
    };
    let verdict = if rightmost.is_some_and(|r| r.abs() <= tol) {
        notes.push("a root lies on the imaginary axis within the tolerance".into());
        Verdict::Marginal
    } else if floor < 0.0 {
        match spectral_unstable_count {
            Some(s) if s == n => {
                if n == 0 {
                    Verdict::Stable
                } else {
                    Verdict::Unstable
                }
            }
            _ => {
                notes.push(format!(
                    "the polished {which}roots and the {which}count right of 0 ({n}) disagree"
                ));
                Verdict::Marginal
            }
        }
    } else if n > 0 && rightmost.is_some_and(|r| r > 0.0) {
        Verdict::Unstable
    } else {
        notes.push("the floor is not below 0: the roots cannot confirm the count".into());
        Verdict::Marginal
    };
    (verdict, Some(n))
}
