//! Newton refinement of a root estimate on the scalar characteristic equation D(λ) = 0.

use crate::characteristic::CharacteristicFunction;
use num_complex::Complex64;

/// A refined root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refined {
    /// The root.
    pub lambda: Complex64,
    /// |D(λ)| / scale (see [`crate::characteristic::CharValue::scale`]).
    pub residual: f64,
    /// Newton steps taken.
    pub iterations: usize,
    /// |D′(λ)|·max(1, |λ|)/scale: near zero at a multiple root.
    pub derivative_size: f64,
}

/// Newton's method from `seed`. Converged when the step is at rounding level relative to |λ|,
/// or the residual is at rounding level (ERRATA §8: near a double root the steps stall at
/// ~1e-14 without shrinking, yet the residual is as small as it can be). Returns `None`
/// when the iteration leaves the disc of radius `max_travel` around the seed, or does not
/// reach a relative residual ≤ `tolerance`.
pub fn refine(
    cf: &dyn CharacteristicFunction,
    seed: Complex64,
    tolerance: f64,
    max_iterations: usize,
    max_travel: f64,
) -> Option<Refined> {
    let mut lambda = seed;
    let mut best: Option<Refined> = None;
    for it in 0..=max_iterations {
        let v = cf.eval(lambda);
        let residual = v.value.norm() / v.scale;
        if !residual.is_finite() {
            return None;
        }
        let derivative_size = v.derivative.norm() * lambda.norm().max(1.0) / v.scale;
        let here = Refined {
            lambda,
            residual,
            iterations: it,
            derivative_size,
        };
        if best.is_none_or(|b| residual < b.residual) {
            best = Some(here);
        }
        if residual <= 4.0 * f64::EPSILON {
            break;
        }
        if v.derivative.norm() == 0.0 {
            break;
        }
        let step = v.value / v.derivative;
        lambda -= step;
        if (lambda - seed).norm() > max_travel {
            return None;
        }
        if step.norm() <= 4.0 * f64::EPSILON * lambda.norm().max(1.0) {
            let v = cf.eval(lambda);
            let residual = v.value.norm() / v.scale;
            if best.is_none_or(|b| residual < b.residual) {
                best = Some(Refined {
                    lambda,
                    residual,
                    iterations: it + 1,
                    derivative_size: v.derivative.norm() * lambda.norm().max(1.0) / v.scale,
                });
            }
            break;
        }
    }
    best.filter(|b| b.residual <= tolerance)
}
