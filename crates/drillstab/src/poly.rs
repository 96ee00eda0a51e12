//! Small real polynomials with complex evaluation (coefficients in ascending order).

use num_complex::Complex64;

/// A real polynomial Σ c_k λ^k, coefficients in ascending powers.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Poly(pub Vec<f64>);

impl Poly {
    /// Value and derivative at `z` (Horner).
    pub fn eval2(&self, z: Complex64) -> (Complex64, Complex64) {
        let mut p = Complex64::new(0.0, 0.0);
        let mut dp = Complex64::new(0.0, 0.0);
        for &c in self.0.iter().rev() {
            dp = dp * z + p;
            p = p * z + c;
        }
        (p, dp)
    }

    /// Σ |c_k| r^k: the size of the terms, the natural scale of rounding errors.
    pub fn abs_sum(&self, r: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, &c| acc * r + c.abs())
    }

    pub fn add(&self, other: &Poly) -> Poly {
        let n = self.0.len().max(other.0.len());
        Poly(
            (0..n)
                .map(|k| {
                    self.0.get(k).copied().unwrap_or(0.0) + other.0.get(k).copied().unwrap_or(0.0)
                })
                .collect(),
        )
    }

    pub fn scale(&self, s: f64) -> Poly {
        Poly(self.0.iter().map(|c| c * s).collect())
    }

    pub fn mul(&self, other: &Poly) -> Poly {
        let mut out = vec![0.0; self.0.len() + other.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in other.0.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Poly(out)
    }

    /// (λ + a)^n.
    pub fn binomial_power(a: f64, n: usize) -> Poly {
        (0..n).fold(Poly(vec![1.0]), |acc, _| acc.mul(&Poly(vec![a, 1.0])))
    }
}

/// φ₁(z) = (e^z − 1)/z, accurate near z = 0, and its derivative φ₁'(z) = (e^z − φ₁(z))/z.
pub(crate) fn phi1(z: Complex64) -> (Complex64, Complex64) {
    if z.norm() < 0.5 {
        // Taylor series: φ₁ = Σ z^k/(k+1)!, φ₁' = Σ k z^(k-1)/(k+1)!
        let mut term = Complex64::new(1.0, 0.0); // z^k / (k+1)!
        let mut value = Complex64::new(0.0, 0.0);
        let mut deriv = Complex64::new(0.0, 0.0);
        let mut zpow_prev = Complex64::new(0.0, 0.0); // z^(k-1)/(k+1)! * k accumulates
        for k in 0..30 {
            value += term;
            if k >= 1 {
                deriv += zpow_prev * k as f64;
            }
            // next: z^(k+1)/(k+2)!, and z^k/(k+2)! for the derivative
            zpow_prev = term / ((k + 2) as f64);
            term = term * z / ((k + 2) as f64);
        }
        (value, deriv)
    } else {
        let ez = z.exp();
        let value = (ez - 1.0) / z;
        (value, (ez - value) / z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi1_series_matches_direct_formula_at_the_switch() {
        for z in [
            Complex64::new(0.49, 0.0),
            Complex64::new(0.1, 0.48),
            Complex64::new(-0.3, -0.39),
        ] {
            let (v, d) = phi1(z);
            let ez = z.exp();
            let v2 = (ez - 1.0) / z;
            let d2 = (ez - v2) / z;
            assert!((v - v2).norm() < 1e-14 * v2.norm(), "{v} vs {v2}");
            assert!((d - d2).norm() < 1e-12 * d2.norm(), "{d} vs {d2}");
        }
    }

    #[test]
    fn horner_value_and_derivative() {
        let p = Poly(vec![1.0, -2.0, 0.5, 3.0]);
        let z = Complex64::new(0.7, -1.3);
        let (v, d) = p.eval2(z);
        let v2 = 1.0 - 2.0 * z + 0.5 * z * z + 3.0 * z * z * z;
        let d2 = -2.0 + z + 9.0 * z * z;
        assert!((v - v2).norm() < 1e-14 && (d - d2).norm() < 1e-14);
    }
}
