//! Has the run settled? Returns to a Poincaré section, and the decay to the steady state.
//!
//! The section is the upward zero crossing of φ′ (the bit speed passing the rig speed; of u′
//! at Ψ = 0, where the torsion decouples). A run has settled on a periodic orbit of
//! multiplicity m (period-1, period-2, …) when `cycles` consecutive returns each match the
//! return m before it to `tolerance` in the norm max(|u|, ν|u′|, Ψ|φ|, Ψ|φ′|) (depth units),
//! relative to the largest amplitude over those cycles. Under a hook load u drifts (the
//! axial position has no spring to return to) and is left out. It has settled to the steady state when the amplitude
//! max(|u|, ν|u′|, Ψ|φ|, Ψ|φ′|) over the last torsional period 2π is below `steady_amplitude`
//! and below 10⁻³ of where it started.

use super::integrator::State;
use serde::Serialize;
use std::f64::consts::PI;

/// Settledness criteria (pub fields; [`Default`] documented per field).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleConfig {
    /// Relative distance of matching returns (default 1e-5).
    pub tolerance: f64,
    /// Consecutive matching returns (default 3).
    pub cycles: usize,
    /// Amplitude in d₀ below which the steady state is reached (default 1e-8).
    pub steady_amplitude: f64,
    /// Largest multiplicity m tried (default 4).
    pub max_multiplicity: usize,
}

impl Default for SettleConfig {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            cycles: 3,
            steady_amplitude: 1e-8,
            max_multiplicity: 4,
        }
    }
}

/// Where and how a run settled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Settled {
    /// τ at which it was recognised.
    pub time: f64,
    /// Start of the settled window (the first of the matching cycles, or the last period).
    pub window_start: f64,
    /// Period of the orbit (m returns), `None` for the steady state.
    pub period: Option<f64>,
    /// Returns per period (1 for a simple cycle), 0 for the steady state.
    pub multiplicity: usize,
    /// Whether it settled to the steady state rather than on a cycle.
    pub steady: bool,
}

pub(crate) struct Tracker {
    config: SettleConfig,
    index: usize,
    returns: Vec<(f64, State, State)>,
    weights: [f64; 4],
    interval_max: State,
    start_amplitude: f64,
    window_max: f64,
    window_start: f64,
}

impl Tracker {
    /// `u_drifts`: u is a neutral direction (a hook load: no axial spring), compared without it.
    pub fn new(config: SettleConfig, nu: f64, psi: f64, u_drifts: bool, y0: &State) -> Self {
        let mut t = Self {
            weights: [if u_drifts { 0.0 } else { 1.0 }, nu, psi, psi],
            config,
            index: if psi > 0.0 { 3 } else { 1 },
            returns: Vec::new(),
            interval_max: [0.0; super::integrator::DIM],
            start_amplitude: 0.0,
            window_max: 0.0,
            window_start: 0.0,
        };
        t.start_amplitude = t.amplitude(y0);
        t
    }

    fn amplitude(&self, y: &State) -> f64 {
        (0..4)
            .map(|i| self.weights[i] * y[i].abs())
            .fold(0.0, f64::max)
    }

    /// Take one accepted step [t, t + h] from `y0` to `y1`, its path at fractions s ∈ [0, 1]
    /// read from `path`; returns the settledness when it is first reached.
    pub fn observe(
        &mut self,
        (t, h): (f64, f64),
        y0: &State,
        y1: &State,
        path: &dyn Fn(f64) -> State,
    ) -> Option<Settled> {
        for i in 0..4 {
            self.interval_max[i] = self.interval_max[i].max(y1[i].abs());
        }
        self.window_max = self.window_max.max(self.amplitude(y1));
        let t1 = t + h;
        if t1 - self.window_start >= 2.0 * PI {
            let (a, start) = (self.window_max, self.window_start);
            self.window_max = 0.0;
            self.window_start = t1;
            if a < self.config.steady_amplitude && a < 1e-3 * self.start_amplitude {
                return Some(Settled {
                    time: t1,
                    window_start: start,
                    period: None,
                    multiplicity: 0,
                    steady: true,
                });
            }
        }
        let k = self.index;
        if !(y0[k] < 0.0 && y1[k] >= 0.0) {
            return None;
        }
        let stop = super::events::Stop {
            width: f64::EPSILON,
            noise: None,
            iterations: 128,
        };
        let side = |s: f64| {
            let v = path(s)[k];
            (v, v >= 0.0)
        };
        let hi = super::events::falsi(&side, (0.0, y0[k]), (1.0, y1[k]), stop);
        let y = path(hi);
        self.returns.push((t + hi * h, y, self.interval_max));
        self.interval_max = [0.0; super::integrator::DIM];
        self.check()
    }

    fn check(&self) -> Option<Settled> {
        let n = self.returns.len();
        let c = self.config.cycles;
        for m in 1..=self.config.max_multiplicity {
            if n < c * m + 1 {
                break;
            }
            let first = n - 1 - c * m;
            // one norm in depth units (u, νu′, Ψφ, Ψφ′) relative to the largest amplitude
            let mut scale = 0.0f64;
            for r in &self.returns[first + 1..] {
                for i in 0..4 {
                    scale = scale.max(self.weights[i] * r.2[i]);
                }
            }
            let close = (0..c).all(|j| {
                let (a, b) = (&self.returns[n - 1 - j].1, &self.returns[n - 1 - j - m].1);
                (0..4)
                    .all(|i| self.weights[i] * (a[i] - b[i]).abs() <= self.config.tolerance * scale)
            }) && scale > 0.0;
            if close {
                let (t_first, t_last) = (self.returns[first].0, self.returns[n - 1].0);
                return Some(Settled {
                    time: t_last,
                    window_start: t_first,
                    period: Some((t_last - t_first) / c as f64),
                    multiplicity: m,
                    steady: false,
                });
            }
        }
        None
    }
}
