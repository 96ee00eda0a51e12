//! The bottom-hole surface as a function of the bit's cumulative angle (ERRATA §6).
//!
//! F(θ) is the axial position (in units of d₀) at which a blade last cut at angle θ. The blade
//! now at angle Θ cuts the surface the previous blade left at Θ − 2π/N, so the depth of cut is
//! δ = Z/d₀ − F(Θ − 2π/N) and the state-dependent delay of eqs. (7)/(13) never has to be
//! solved for: it is the time since the bit was at Θ − 2π/N. While the bit is stuck Θ stands
//! still and the lookup stays defined (t_n → ∞ is harmless).

use std::collections::VecDeque;

/// Samples (θ, F, dF/dθ) with θ non-decreasing; cubic Hermite interpolation between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    nodes: VecDeque<(f64, f64, f64)>,
}

impl Surface {
    /// The steady-state surface F(θ) = Nθ/(2π) + offset on [θ_lo, θ_hi] (exact for a linear
    /// function with two nodes).
    pub fn linear(theta_lo: f64, theta_hi: f64, value_at_hi: f64, slope: f64) -> Self {
        let mut nodes = VecDeque::new();
        nodes.push_back((theta_lo, value_at_hi - slope * (theta_hi - theta_lo), slope));
        nodes.push_back((theta_hi, value_at_hi, slope));
        Self { nodes }
    }

    /// Append a node at θ above the last one. A node at the same θ as the last is kept once,
    /// as the right-hand limit of a jump in F or dF/dθ (a breaking point: the start of the
    /// run, a lift-off, a landing); an angle below the last is ignored.
    pub fn push(&mut self, theta: f64, value: f64, slope: f64) {
        let n = self.nodes.len();
        if let Some(&(t, _, _)) = self.nodes.back() {
            let already_split = n >= 2 && self.nodes[n - 2].0 == t;
            if theta < t || (theta == t && already_split) {
                return;
            }
        }
        self.nodes.push_back((theta, value, slope));
    }

    /// Drop nodes no longer needed for lookups at angles ≥ `keep_from`.
    pub fn forget_before(&mut self, keep_from: f64) {
        while self.nodes.len() > 2 && self.nodes[1].0 <= keep_from {
            self.nodes.pop_front();
        }
    }

    /// The surface in another frame: angles shifted by −`dtheta`, heights by −`dvalue`, then
    /// heights and slopes scaled by `scale` (a new depth-of-cut unit).
    pub fn shifted(&self, dtheta: f64, dvalue: f64, scale: f64) -> Surface {
        Surface {
            nodes: self
                .nodes
                .iter()
                .map(|&(t, f, d)| (t - dtheta, (f - dvalue) * scale, d * scale))
                .collect(),
        }
    }

    /// Number of stored nodes (bounded on long runs).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node is stored.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// F(θ) by cubic Hermite interpolation; `None` outside the stored range.
    pub fn value(&self, theta: f64) -> Option<f64> {
        self.value_and_slope(theta).map(|v| v.0)
    }

    /// Angle of the newest node.
    pub fn last_angle(&self) -> Option<f64> {
        self.nodes.back().map(|n| n.0)
    }

    /// F(θ) and dF/dθ by cubic Hermite interpolation; `None` outside the stored range.
    pub fn value_and_slope(&self, theta: f64) -> Option<(f64, f64)> {
        let n = self.nodes.len();
        if n == 0 || theta < self.nodes[0].0 || theta > self.nodes[n - 1].0 {
            return None;
        }
        // binary search for the interval
        let (mut lo, mut hi) = (0, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if self.nodes[mid].0 <= theta {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (t0, f0, d0) = self.nodes[lo];
        let (t1, f1, d1) = self.nodes[hi.max(lo)];
        let h = t1 - t0;
        if h <= 0.0 {
            return Some((f1, d1));
        }
        // a node whose slope is unknown (NaN: the cusp where a stuck bit starts to turn) takes
        // the secant of the segment
        let secant = (f1 - f0) / h;
        let (d0, d1) = (
            if d0.is_finite() { d0 } else { secant },
            if d1.is_finite() { d1 } else { secant },
        );
        let s = (theta - t0) / h;
        let (s2, s3) = (s * s, s * s * s);
        let value = (2.0 * s3 - 3.0 * s2 + 1.0) * f0
            + (s3 - 2.0 * s2 + s) * h * d0
            + (-2.0 * s3 + 3.0 * s2) * f1
            + (s3 - s2) * h * d1;
        let slope = ((6.0 * s2 - 6.0 * s) * f0 + (-6.0 * s2 + 6.0 * s) * f1) / h
            + (3.0 * s2 - 4.0 * s + 1.0) * d0
            + (3.0 * s2 - 2.0 * s) * d1;
        Some((value, slope))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_is_exact_on_cubics_and_memory_stays_bounded() {
        let f = |t: f64| 0.3 * t * t * t - t + 2.0;
        let df = |t: f64| 0.9 * t * t - 1.0;
        let mut s = Surface::linear(-1.0, 0.0, f(0.0), df(0.0));
        s.nodes.clear();
        for k in 0..=100 {
            let t = k as f64 * 0.1;
            s.push(t, f(t), df(t));
        }
        for t in [0.05, 3.333, 7.77] {
            assert!((s.value(t).unwrap() - f(t)).abs() < 1e-12);
        }
        s.forget_before(9.0);
        assert!(s.len() <= 12 && s.value(9.5).is_some() && s.value(8.0).is_none());
    }
}
