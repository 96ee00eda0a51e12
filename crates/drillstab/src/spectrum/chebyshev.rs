//! Spectral (Chebyshev collocation) discretisation of the infinitesimal generator
//! (Breda, Maset & Vermiglio 2005), reduced to the delayed signals Vᵀx (ERRATA §1).
//!
//! State: x(t) ∈ ℂⁿ and z(θ) = Vᵀx(t + θ) on θ ∈ [−τ, 0). On the Chebyshev nodes
//! θ_j = τ(cos(jπ/M) − 1)/2, j = 0..M (θ₀ = 0, θ_M = −τ), with z(θ₀) = Vᵀx:
//!
//! ```text
//! λ x   = A x + U z_M
//! λ z_j = Σ_k D_jk z_k        (j = 1..M, D the Chebyshev differentiation matrix on [−τ, 0])
//! ```
//!
//! a matrix of size n + rM whose eigenvalues approximate the characteristic roots.
//! A frequency shift ω₀ (y = e^{−iω₀t}x: A → A − iω₀I, U → e^{−iω₀τ}U) centres the
//! well-resolved disc on λ ≈ iω₀, so that a window of high frequencies needs few nodes.

use crate::error::{Error, Result};
use crate::linear_model::LinearDelaySystem;
use faer::Mat;
use num_complex::Complex64;

/// Chebyshev differentiation matrix on the nodes cos(jπ/M), j = 0..M (Trefethen, *Spectral
/// Methods in MATLAB*, `cheb`), row-major (M+1)², diagonal by the negative-sum trick.
pub fn chebyshev_differentiation(m: usize) -> (Vec<f64>, Vec<f64>) {
    let n = m + 1;
    let x: Vec<f64> = (0..n)
        .map(|j| (std::f64::consts::PI * j as f64 / m as f64).cos())
        .collect();
    let c = |j: usize| if j == 0 || j == m { 2.0 } else { 1.0 };
    let mut d = vec![0.0; n * n];
    for i in 0..n {
        let mut row_sum = 0.0;
        for j in 0..n {
            if i != j {
                let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
                let v = c(i) / c(j) * sign / (x[i] - x[j]);
                d[i * n + j] = v;
                row_sum += v;
            }
        }
        d[i * n + i] = -row_sum;
    }
    (x, d)
}

/// Eigenvalues of the collocation matrix with `m` nodes and frequency shift `shift`
/// (the shift is added back: the returned values approximate roots λ).
pub fn collocation_eigenvalues(
    sys: &LinearDelaySystem,
    m: usize,
    shift: f64,
) -> Result<Vec<Complex64>> {
    let (n, r, tau) = (sys.dim(), sys.delayed_rank(), sys.tau());
    let size = n + r * m;
    let (_, d) = chebyshev_differentiation(m);
    let scale = 2.0 / tau; // d/dθ = (2/τ) d/dx
    let np1 = m + 1;
    // Entry builder shared by the real and the complex case.
    let entry = |i: usize, j: usize| -> Complex64 {
        if i < n {
            if j < n {
                let mut x = Complex64::new(sys.a(i, j), 0.0);
                if i == j {
                    x -= Complex64::new(0.0, shift);
                }
                x
            } else {
                let (node, k) = ((j - n) / r + 1, (j - n) % r);
                if node == m {
                    sys.u(i, k) * Complex64::from_polar(1.0, -shift * tau)
                } else {
                    Complex64::new(0.0, 0.0)
                }
            }
        } else {
            let (node_i, k) = ((i - n) / r + 1, (i - n) % r);
            if j < n {
                Complex64::new(scale * d[node_i * np1] * sys.v(j, k), 0.0)
            } else {
                let (node_j, k2) = ((j - n) / r + 1, (j - n) % r);
                if k == k2 {
                    Complex64::new(scale * d[node_i * np1 + node_j], 0.0)
                } else {
                    Complex64::new(0.0, 0.0)
                }
            }
        }
    };
    let eig = if shift == 0.0 {
        Mat::<f64>::from_fn(size, size, |i, j| entry(i, j).re).eigenvalues()
    } else {
        Mat::<Complex64>::from_fn(size, size, entry).eigenvalues()
    };
    let values = eig.map_err(|_| Error::EigenNoConvergence { size })?;
    Ok(values
        .into_iter()
        .map(|l| l + Complex64::new(0.0, shift))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differentiation_is_exact_on_cubics() {
        let m = 6;
        let (x, d) = chebyshev_differentiation(m);
        for i in 0..=m {
            let df: f64 = (0..=m).map(|j| d[i * (m + 1) + j] * x[j].powi(3)).sum();
            assert!((df - 3.0 * x[i] * x[i]).abs() < 1e-12);
        }
    }
}
