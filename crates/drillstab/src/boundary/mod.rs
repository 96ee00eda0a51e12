//! Stability boundaries by D-subdivision: where a characteristic root crosses the imaginary
//! axis as parameters change.
//!
//! A crossing is a pair (p, ω), ω > 0, with D(iω; p) = 0 (two real equations, two unknowns).
//! [`crossings_along`] finds every crossing on a line of one parameter (all others fixed):
//!
//! 1. the rectangle [p_lo, p_hi] × (0, ω_max] is covered by cells fine enough to resolve the
//!    phase of e^{−iωΔτ}; ω_max is the rigorous tail bound beyond which D(iω) ≠ 0;
//! 2. a cell holds a crossing when the winding number of D(iω; p) around it is ±1 (a cell whose
//!    edges turn too fast is split, up to a depth);
//! 3. each crossing is polished by Newton in (p, ω), with ∂D/∂p in closed form
//!    ([`crate::characteristic::DrillStringCharacteristic::parameter_derivative`]), to rounding level;
//! 4. its direction comes from dλ/dp = −(∂D/∂p)/(∂D/∂λ): Re > 0 means a pair enters the right
//!    half-plane as p grows;
//! 5. the argument-principle count at the start and between crossings checks the ±2 steps.
//!
//! Lobe numbering (ERRATA §3): a crossing at frequency ω lies on lobe k = ⌊ωΔτ/2π⌋ + 1, i.e.
//! U = ω/(NΩ) ∈ [k − 1, k); k = 1 is the principal lobe (the one reaching the highest Ω).
//! This is the U-partition of eq. (26) shifted by one half.

pub mod line;

pub use line::{Crossing, CrossingConfig, Direction, LineCrossings, ModeFilter, crossings_along};
