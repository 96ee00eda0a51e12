//! The string between rig and bit: the two oscillators of eqs. (18)–(19) driven by the rig
//! and loaded by the contact law ([`super::contact`]).
//!
//! Variables (dimensionless, eqs. 16–22): τ = ω_T t, u = z/d₀, φ = ϕ/ψ. The bit's cumulative
//! angle is Θ = Ωτ + ψφ (ψ = 2πΨ/N) and its axial position Z/d₀ = NΩτ/(2π) + u. The string
//! applies to the bit
//!
//! ```text
//! W_s = (1 − κ)(1 + w_f) − k_s u − 2c_Aν u′      (axial; k_s = κ with the feed imposed, 0 under a hook load)
//! T_s = 1 + t_f − φ − 2c_T φ′                    (torsional)
//! ```
//!
//! and the bit obeys ν²u″ = W_s − (1 − κ)W_b, φ″ = T_s − T_b with the contact's weight W_b and
//! torque T_b. In the steady state (δ = 1, u = φ = 0) W_s = (1 − κ)W_b and T_s = T_b.
//!
//! The top boundary ([`TopBoundary`], issue 12): a rigid top turns at exactly Ω (the paper's
//! model; the top states stay 0). A top drive (`docs/top_drive.md`) turns at Θ_t′ = Ω + ψφ_t′;
//! the spring and damper act on the twist, T_s = 1 + t_f − (φ − φ_t) − 2c_T(φ′ − φ_t′), and
//!
//! ```text
//! j φ_t″ = T_m − T_s,   T_m = 1 + t_f − g_p(φ_t′ + h) − g_i(φ_t + (γ/z)θw),   θw′ = ΔT − w
//! h = (γ/z)(ΔT − w)  (Z-torque; h = 0 and w unused for a PI),   ΔT = T_s − (1 + t_f)
//! ```
//!
//! (the integral of the speed error is −ψ(φ_t + (γ/z)θw), holding the steady torque 1 + t_f);
//! with a torque limit L, T_m is clamped to [0, L] (the integral keeps accumulating, as in
//! Simulator4nDOF).

use super::contact::{self, Regime};
use super::integrator::{State, Width};
use super::surface::Ground;
use crate::error::Result;
use crate::params::{AxialBoundary, DimensionlessParams};
use crate::top_drive::linear::TopBoundary;
use std::f64::consts::PI;

/// The lumped string with its rig boundary and the contact parameters.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Model {
    pub p: DimensionlessParams,
    /// ψ = 2πΨ/N: angle per unit of φ.
    pub psi_s: f64,
    /// NΩ/(2π): the steady feed rate in d₀ per unit τ.
    pub advance: f64,
    /// 2π/N.
    pub spacing: f64,
    pub wf: f64,
    pub tf: f64,
    /// k_s of the axial equation.
    pub spring: f64,
    /// The top boundary.
    pub top: TopBoundary,
    /// 1/ν² (the axial acceleration's factor: a multiplication on each stage's chain).
    inv_nu2: f64,
}

impl Model {
    pub fn new(p: &DimensionlessParams, boundary: AxialBoundary, wf: f64, tf: f64) -> Self {
        let n = f64::from(p.n_blades);
        Self {
            p: *p,
            psi_s: 2.0 * PI * p.psi / n,
            advance: n * p.omega / (2.0 * PI),
            spacing: 2.0 * PI / n,
            wf,
            tf,
            spring: boundary.spring(p.kappa),
            top: TopBoundary::Rigid,
            inv_nu2: 1.0 / (p.nu * p.nu),
        }
    }
    /// The same string under another top boundary (validated).
    pub fn with_top(mut self, top: TopBoundary) -> Result<Self> {
        if let TopBoundary::Controlled(g) = &top {
            g.validate()?;
        }
        self.top = top;
        Ok(self)
    }
    /// Whether [`contact::stall_certain`] applies: it bounds the wind-up of a stuck bit by a
    /// top turning at exactly Ω, which a controlled top drive need not do.
    pub fn stall_certificate_applies(&self) -> bool {
        matches!(self.top, TopBoundary::Rigid)
    }
    /// Whether a stuck bit moves in closed form (`simulate::stuck`): under a rigid top the
    /// stuck phase is linear with constant coefficients; a top drive adds its own dynamics
    /// (and a torque limit makes it nonlinear), so it is integrated like the other regimes.
    pub fn stuck_in_closed_form(&self) -> bool {
        matches!(self.top, TopBoundary::Rigid)
    }
    /// The components of the state that move ([`Width`]): under a rigid top the top drive's
    /// states have derivative 0 ([`Self::derivatives`]).
    pub fn width(&self) -> Width {
        match self.top {
            TopBoundary::Rigid => Width::String,
            TopBoundary::Controlled(_) => Width::WithTop,
        }
    }
    /// Θ_t′, the top's angular speed.
    pub fn top_speed(&self, y: &State) -> f64 {
        match self.top {
            TopBoundary::Rigid => self.p.omega,
            TopBoundary::Controlled(_) => self.p.omega + self.psi_s * y[5],
        }
    }
    /// T_m, the torque the rig applies at the top (for a rigid top: whatever holds Ω, T_s).
    pub fn motor_torque(&self, y: &State) -> f64 {
        match self.top {
            TopBoundary::Rigid => self.string_torque(y),
            TopBoundary::Controlled(g) => {
                let (h, ih) = match &g.z_torque {
                    None => (0.0, 0.0),
                    Some(z) => {
                        let c = z.gain / z.impedance;
                        let dt = self.string_torque(y) - (1.0 + self.tf);
                        (c * (dt - y[6]), c * z.highpass * y[6])
                    }
                };
                let t = 1.0 + self.tf - g.kp * (y[5] + h) - g.ki * (y[4] + ih);
                match g.torque_limit {
                    Some(l) => t.clamp(0.0, l),
                    None => t,
                }
            }
        }
    }
    /// Θ.
    pub fn angle(&self, t: f64, y: &State) -> f64 {
        self.p.omega * t + self.psi_s * y[2]
    }
    /// Z/d₀.
    pub fn position(&self, t: f64, y: &State) -> f64 {
        self.advance * t + y[0]
    }
    /// Θ′.
    pub fn bit_speed(&self, y: &State) -> f64 {
        self.p.omega + self.psi_s * y[3]
    }
    /// Z′ (d₀ per unit τ).
    pub fn axial_speed(&self, y: &State) -> f64 {
        self.advance + y[1]
    }
    /// dZ/dΘ of the blade's path.
    pub fn path_slope(&self, y: &State) -> f64 {
        self.axial_speed(y) / self.bit_speed(y)
    }
    /// d²Z/dΘ² of the blade's path, (Z″Θ′ − Z′Θ″)/Θ′³, from the state and its derivative
    /// `f`; NaN for a bit near rest (below 10⁻³Ω), where it grows as 1/Θ′³.
    pub fn path_curvature(&self, y: &State, f: &State) -> f64 {
        let w = self.bit_speed(y);
        if w.abs() <= 1e-3 * self.p.omega {
            return f64::NAN;
        }
        (f[1] * w - self.axial_speed(y) * self.psi_s * f[3]) / (w * w * w)
    }
    /// W_s.
    pub fn string_force(&self, y: &State) -> f64 {
        let p = &self.p;
        (1.0 - p.kappa) * (1.0 + self.wf) - self.spring * y[0] - 2.0 * p.c_axial * p.nu * y[1]
    }
    /// T_s.
    pub fn string_torque(&self, y: &State) -> f64 {
        match self.top {
            TopBoundary::Rigid => 1.0 + self.tf - y[2] - 2.0 * self.p.c_torsional * y[3],
            TopBoundary::Controlled(_) => {
                1.0 + self.tf - (y[2] - y[4]) - 2.0 * self.p.c_torsional * (y[3] - y[5])
            }
        }
    }
    /// δ = Z/d₀ − G(ℓ(Θ)).
    pub fn depth(&self, t: f64, y: &State, s: &impl Ground) -> Option<f64> {
        Some(self.position(t, y) - s.height_under(self.angle(t, y))?)
    }
    /// The contact's torque excess [`contact::slip_excess`] at depth δ.
    pub fn excess(&self, y: &State, depth: f64) -> f64 {
        contact::slip_excess(self.string_torque(y), depth, self.tf)
    }
    /// Weight W/W_c0 and torque T/T_c0 on the bit.
    pub fn contact_forces(&self, regime: Regime, y: &State, depth: f64) -> (f64, f64) {
        (
            contact::weight_on_bit(regime, depth, self.wf),
            contact::torque_on_bit(regime, depth, self.tf, self.string_torque(y)),
        )
    }
    /// y′ in a regime at depth δ.
    pub fn derivatives(&self, regime: Regime, y: &State, depth: f64) -> State {
        let (w, tq) = self.contact_forces(regime, y, depth);
        let udd = (self.string_force(y) - (1.0 - self.p.kappa) * w) * self.inv_nu2;
        let ts = self.string_torque(y);
        let pdd = match regime {
            Regime::Stuck => 0.0,
            _ => ts - tq,
        };
        let (tdd, wd) = match self.top {
            TopBoundary::Rigid => (0.0, 0.0),
            TopBoundary::Controlled(g) => (
                (self.motor_torque(y) - ts) / g.inertia_ratio,
                g.z_torque
                    .map_or(0.0, |z| (ts - (1.0 + self.tf) - y[6]) / z.highpass),
            ),
        };
        [y[1], udd, y[3], pdd, y[5], tdd, wd]
    }
    /// y′ with the depth looked up on the surface.
    pub fn rhs(&self, t: f64, y: &State, regime: Regime, s: &impl Ground) -> Option<State> {
        let depth = match regime {
            Regime::OffBottom => 0.0,
            _ => self.depth(t, y, s)?,
        };
        Some(self.derivatives(regime, y, depth))
    }
    /// φ′ of a bit at rest.
    pub fn rest_dphi(&self) -> f64 {
        -self.p.omega / self.psi_s
    }
    /// Whether the bit turns forward by more than the rounding of Θ′ = Ω + ψφ′ (a bit put at
    /// rest, φ′ = −Ω/ψ, has Θ′ of an ulp of Ω either way, 5.6e-17 seen).
    pub fn turning_forward(&self, y: &State) -> bool {
        self.bit_speed(y) > 16.0 * f64::EPSILON * (self.p.omega.abs() + (self.psi_s * y[3]).abs())
    }
}
