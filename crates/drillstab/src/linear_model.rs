//! Linear delay systems x′(τ) = A x(τ) + B x(τ − Δτ) (eq. 23), of any dimension, and the
//! drill-string instance of Appendix A with the corrections of ERRATA §1.

use crate::characteristic::{CharValue, CharacteristicFunction};
use crate::error::{Error, Result};
use crate::params::DimensionlessParams;
use num_complex::Complex64;

/// x′ = A x + B x(t − τ) with a factorisation B = U Vᵀ (U, V of size n×r).
///
/// The past enters only through the r scalars Vᵀx(t − τ); the spectral discretisation carries
/// those r delayed signals instead of all n states (ERRATA §1: for the drill string r = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDelaySystem {
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    r: usize,
    tau: f64,
}

impl LinearDelaySystem {
    /// Build from row-major `a`, `b` (each n×n) and the delay `tau` (> 0).
    ///
    /// B is factored by its non-zero columns: V selects those states, U holds the columns.
    pub fn new(a: Vec<Vec<f64>>, b: Vec<Vec<f64>>, tau: f64) -> Result<Self> {
        let n = a.len();
        let a = flatten(a, n, "a")?;
        let b = flatten(b, n, "b")?;
        let cols: Vec<usize> = (0..n)
            .filter(|&j| (0..n).any(|i| b[i * n + j] != 0.0))
            .collect();
        let r = cols.len();
        let mut u = vec![0.0; n * r];
        let mut v = vec![0.0; n * r];
        for (k, &j) in cols.iter().enumerate() {
            for i in 0..n {
                u[i * r + k] = b[i * n + j];
            }
            v[j * r + k] = 1.0;
        }
        Self::checked(n, a, b, u, v, r, tau)
    }

    /// Build with a known rank-r factorisation B = U Vᵀ (`u`, `v` given as n rows of r entries).
    pub fn with_factorization(
        a: Vec<Vec<f64>>,
        u: Vec<Vec<f64>>,
        v: Vec<Vec<f64>>,
        tau: f64,
    ) -> Result<Self> {
        let n = a.len();
        let r = u.first().map_or(0, Vec::len);
        let a = flatten(a, n, "a")?;
        if u.len() != n || v.len() != n || u.iter().chain(&v).any(|row| row.len() != r) {
            return Err(Error::InvalidSystem(format!("u and v must be {n}x{r}")));
        }
        let u: Vec<f64> = u.into_iter().flatten().collect();
        let v: Vec<f64> = v.into_iter().flatten().collect();
        let mut b = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                b[i * n + j] = (0..r).map(|k| u[i * r + k] * v[j * r + k]).sum();
            }
        }
        Self::checked(n, a, b, u, v, r, tau)
    }

    fn checked(
        n: usize,
        a: Vec<f64>,
        b: Vec<f64>,
        u: Vec<f64>,
        v: Vec<f64>,
        r: usize,
        tau: f64,
    ) -> Result<Self> {
        if !(tau.is_finite() && tau > 0.0) {
            return Err(Error::invalid("tau", tau, "finite and > 0"));
        }
        if let Some(x) = a.iter().chain(&b).find(|x| !x.is_finite()) {
            return Err(Error::InvalidSystem(format!(
                "matrix entries must be finite, got {x}"
            )));
        }
        Ok(Self {
            n,
            a,
            b,
            u,
            v,
            r,
            tau,
        })
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.n
    }
    /// Number r of delayed scalars (columns of U).
    pub fn delayed_rank(&self) -> usize {
        self.r
    }
    /// The delay τ.
    pub fn tau(&self) -> f64 {
        self.tau
    }
    /// Entry (i, j) of A.
    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.n + j]
    }
    /// Entry (i, j) of B.
    pub fn b(&self, i: usize, j: usize) -> f64 {
        self.b[i * self.n + j]
    }
    /// Entry (i, k) of U.
    pub fn u(&self, i: usize, k: usize) -> f64 {
        self.u[i * self.r + k]
    }
    /// Entry (i, k) of V.
    pub fn v(&self, i: usize, k: usize) -> f64 {
        self.v[i * self.r + k]
    }

    /// The characteristic matrix Δ(λ) = λI − A − e^{−λτ}B (eq. 24), row-major.
    pub fn characteristic_matrix(&self, lambda: Complex64) -> Vec<Complex64> {
        let e = (-lambda * self.tau).exp();
        let n = self.n;
        let mut m = vec![Complex64::new(0.0, 0.0); n * n];
        for i in 0..n {
            for j in 0..n {
                let mut x = -self.a[i * n + j] - e * self.b[i * n + j];
                if i == j {
                    x += lambda;
                }
                m[i * n + j] = x;
            }
        }
        m
    }

    fn frobenius(m: &[f64]) -> f64 {
        m.iter().map(|x| x * x).sum::<f64>().sqrt()
    }
}

fn flatten(m: Vec<Vec<f64>>, n: usize, name: &str) -> Result<Vec<f64>> {
    if n == 0 {
        return Err(Error::InvalidSystem(format!(
            "{name} must have at least one row"
        )));
    }
    if m.iter().any(|row| row.len() != n) {
        return Err(Error::InvalidSystem(format!(
            "{name} must be square ({n}x{n})"
        )));
    }
    Ok(m.into_iter().flatten().collect())
}

/// LU with partial pivoting of a small complex matrix, in place; returns the determinant and
/// leaves the factors in `m` (unit lower L below the diagonal), `perm` the row order.
fn lu_det(m: &mut [Complex64], n: usize, perm: &mut [usize]) -> Complex64 {
    let mut det = Complex64::new(1.0, 0.0);
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..n {
        let piv = (k..n)
            .max_by(|&x, &y| m[x * n + k].norm().total_cmp(&m[y * n + k].norm()))
            .unwrap_or(k);
        if piv != k {
            for j in 0..n {
                m.swap(k * n + j, piv * n + j);
            }
            perm.swap(k, piv);
            det = -det;
        }
        let d = m[k * n + k];
        det *= d;
        if d.norm() == 0.0 {
            continue;
        }
        for i in k + 1..n {
            let f = m[i * n + k] / d;
            m[i * n + k] = f;
            for j in k + 1..n {
                let x = m[k * n + j];
                m[i * n + j] -= f * x;
            }
        }
    }
    det
}

impl CharacteristicFunction for LinearDelaySystem {
    fn degree(&self) -> usize {
        self.n
    }
    fn leading_coefficient(&self) -> f64 {
        1.0
    }
    fn delay(&self) -> f64 {
        self.tau
    }

    /// det Δ(λ) by LU; d/dλ det Δ = det Δ · tr(Δ⁻¹ Δ′) with Δ′ = I + τ e^{−λτ} B (Jacobi);
    /// scale = Hadamard's bound Π_i ‖T_i‖₂ on the matrix T of the sizes of the terms of Δ.
    fn eval(&self, lambda: Complex64) -> CharValue {
        let n = self.n;
        let mut m = self.characteristic_matrix(lambda);
        let e = (-lambda * self.tau).exp();
        let (ln, en) = (lambda.norm(), e.norm());
        // Hadamard's bound on the matrix of term sizes |λ|δ_ij + |A_ij| + |B_ij||e^{−λτ}|.
        let scale: f64 = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let t = self.a[i * n + j].abs()
                            + en * self.b[i * n + j].abs()
                            + if i == j { ln } else { 0.0 };
                        t * t
                    })
                    .sum::<f64>()
                    .sqrt()
            })
            .product();
        let mut perm = vec![0; n];
        let det = lu_det(&mut m, n, &mut perm);
        // tr(Δ⁻¹ Δ′) = Σ_j (Δ⁻¹ Δ′ e_j)_j: solve for each column of Δ′.
        let mut trace = Complex64::new(0.0, 0.0);
        let singular = (0..n).any(|k| m[k * n + k].norm() == 0.0);
        if !singular {
            for j in 0..n {
                let mut col: Vec<Complex64> = (0..n)
                    .map(|i| {
                        let x = self.tau * e * self.b[perm[i] * n + j];
                        if perm[i] == j { x + 1.0 } else { x }
                    })
                    .collect();
                for i in 0..n {
                    for k in 0..i {
                        let x = col[k];
                        col[i] -= m[i * n + k] * x;
                    }
                }
                for i in (0..n).rev() {
                    for k in i + 1..n {
                        let x = col[k];
                        col[i] -= m[i * n + k] * x;
                    }
                    col[i] /= m[i * n + i];
                }
                trace += col[j];
            }
        }
        // At an exact root (a zero pivot) Jacobi's formula in the form det·tr(Δ⁻¹Δ′) fails; use
        // d det/dλ = Σ_j det(Δ with column j replaced by column j of Δ′) instead.
        let derivative = if singular {
            let base = self.characteristic_matrix(lambda);
            (0..n)
                .map(|j| {
                    let mut mj = base.clone();
                    for i in 0..n {
                        let d = self.tau * e * self.b[i * n + j];
                        mj[i * n + j] = if i == j { d + 1.0 } else { d };
                    }
                    lu_det(&mut mj, n, &mut vec![0; n])
                })
                .sum()
        } else {
            det * trace
        };
        CharValue {
            value: det,
            derivative,
            scale: scale.max(f64::MIN_POSITIVE),
        }
    }

    /// A root with Re λ ≥ 0 is an eigenvalue of A + e^{−λτ}B with |e^{−λτ}| ≤ 1, so
    /// |λ| ≤ ‖A‖_F + ‖B‖_F.
    fn abscissa_bound(&self) -> f64 {
        Self::frobenius(&self.a) + Self::frobenius(&self.b)
    }

    /// For ω ≥ Ω*, |det Δ(s)/(s − σ + 1)ⁿ − 1| ≤ 1/2 on s = σ + iω, from
    /// ‖A + e^{−sτ}B‖ ≤ ‖A‖_F + e^{−στ}‖B‖_F =: m:  |det(I − M/s) − 1| ≤ (1 + m/ω)ⁿ − 1.
    fn tail_frequency(&self, sigma: f64) -> f64 {
        let m = Self::frobenius(&self.a) + (-sigma * self.tau).exp() * Self::frobenius(&self.b);
        let n = self.n as i32;
        let shift = (1.0 - sigma).abs();
        let bound = |w: f64| {
            let e1 = (1.0 + m / w).powi(n) - 1.0;
            let t = shift / w;
            if t >= 1.0 {
                return f64::INFINITY;
            }
            let e2 = (1.0 - t).powi(-n) - 1.0;
            e1 * (1.0 + e2) + e2
        };
        crate::characteristic::first_frequency_below(bound, 0.5)
    }
}

/// The drill string's A and B (Appendix A) with Q_A⁻¹ = 2c_A, Q_T⁻¹ = 2c_T (ERRATA §1),
/// x = [u̇, u, φ̇, φ], and B factored as b cᵀ with cᵀx = u − Ψφ, b = [(1−κ)/ν², 0, 1, 0]ᵀ.
pub fn drill_string_system(p: &DimensionlessParams) -> Result<LinearDelaySystem> {
    p.validate()?;
    let (nu2, k1, psi) = (p.nu * p.nu, 1.0 - p.kappa, p.psi);
    let a = vec![
        vec![-2.0 * p.c_axial / p.nu, -1.0 / nu2, 0.0, k1 * psi / nu2],
        vec![1.0, 0.0, 0.0, 0.0],
        vec![0.0, -1.0, -2.0 * p.c_torsional, psi - 1.0],
        vec![0.0, 0.0, 1.0, 0.0],
    ];
    let u = vec![vec![k1 / nu2], vec![0.0], vec![1.0], vec![0.0]];
    let v = vec![vec![0.0], vec![1.0], vec![0.0], vec![-psi]];
    LinearDelaySystem::with_factorization(a, u, v, p.delay())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_at_an_exact_root_is_not_zero() {
        // x' = -x + x(t - 2): D(λ) = λ + 1 − e^{−2λ}, D(0) = 0 exactly, D'(0) = 1 + 2 = 3.
        let sys = LinearDelaySystem::new(vec![vec![-1.0]], vec![vec![1.0]], 2.0).unwrap();
        let v = sys.eval(Complex64::new(0.0, 0.0));
        assert_eq!(v.value, Complex64::new(0.0, 0.0));
        assert!((v.derivative - 3.0).norm() < 1e-15, "{}", v.derivative);
        // 2×2 with a zero pivot: Δ(0) = [[0, 1], [1, 0]] − 0, det = −1, derivative from columns.
        let sys = LinearDelaySystem::new(
            vec![vec![0.0, -1.0], vec![-1.0, 0.0]],
            vec![vec![0.0; 2]; 2],
            1.0,
        )
        .unwrap();
        let v = sys.eval(Complex64::new(0.0, 0.0));
        assert!((v.value + 1.0).norm() < 1e-15 && v.derivative.norm() < 1e-15);
    }
}
