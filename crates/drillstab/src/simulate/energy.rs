//! Energy balance of a run in the lab frame, computed from the trajectory and the force laws,
//! not from the integrated right-hand side.
//!
//! Per unit of the equations (axial in the units of eq. 18, torsional in angle units, i.e.
//! eq. 19 multiplied by ψ = 2πΨ/N so that Θ′ is the bit's angular speed):
//!
//! ```text
//! axial:      d/dτ[½ν²Z′² + ½k_s u² − (1 − κ)(1 + w_f)u] = (NΩ/2π)·W_s − 2c_Aν u′² − Z′·(1 − κ)W_b
//! torsional:  d/dτ[½Θ′² + ½(ψ(1 + t_f) − ψφ)²]         = Ω·ψT_s − 2c_T(ψφ′)² − Θ′·ψT_b
//! ```
//!
//! With a top drive (issue 12) the torsional store adds its kinetic energy ½jΘ_t′², the twist is
//! φ − φ_t, the damping loss 2c_T(ψ(φ′ − φ_t′))², and the rig's work is the motor's, Θ_t′·ψT_m
//! (for a rigid top Θ_t′ = Ω and T_m = T_s, the line above).
//!
//! (kinetic energy of the bit plus the string's potential energy = rig work − damping loss −
//! bit–rock work), with the string's force W_s, torque T_s and the contact's W_b, T_b of
//! `model`. The works are integrated by 4-point Gauss–Legendre quadrature over each
//! step's continuous extension (the 4th-order dense output of Dormand–Prince, not the cubic
//! Hermite of the ends, whose error dominated the residual of smooth runs) with the contact forces evaluated from the state and the surface; the
//! stored energies come from the end states. An inelastic stop of a bit landing while turning
//! backwards loses ½Θ′² (booked as impact loss). The residual therefore checks the
//! trajectory itself: an error of the integrator, of an event location or of the surface
//! shows in it.

use super::contact::Regime;
use super::integrator::State;
use super::model::Model;
use super::surface::{Heights, Surface};
use crate::top_drive::linear::TopBoundary;
use serde::Serialize;

/// The balance of each degree of freedom over a run (see the module doc for the units).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct EnergyBalance {
    /// Axial kinetic + potential energy, end minus start.
    pub axial_stored_change: f64,
    /// ∫ (NΩ/2π) W_s dτ: the rig's work on the axial motion.
    pub axial_rig_work: f64,
    /// ∫ 2c_Aν u′² dτ.
    pub axial_damping_loss: f64,
    /// ∫ Z′(1 − κ)W_b dτ: work done on the rock axially.
    pub axial_bit_rock_work: f64,
    /// Torsional kinetic + potential energy, end minus start.
    pub torsional_stored_change: f64,
    /// ∫ Θ_t′ ψT_m dτ: the rig's (top drive motor's) work; Ω ψT_s for a rigid top.
    pub torsional_rig_work: f64,
    /// ∫ 2c_T (ψ(φ′ − φ_t′))² dτ.
    pub torsional_damping_loss: f64,
    /// ∫ Θ′ ψT_b dτ: work done on the rock in rotation.
    pub torsional_bit_rock_work: f64,
    /// Kinetic energy lost in inelastic rotational stops (landing while turning backwards).
    pub torsional_impact_loss: f64,
    /// What rounding alone can leave in the axial residual: ε·(16·Σ|the stored energies'
    /// parts at start and end| + √steps·Σ|the works|), the parts each rounded at ε and their
    /// difference taken, the works summed over the steps (a random walk of ε of the partial
    /// sums). Below it a residual says nothing of the integration.
    pub axial_rounding: f64,
    /// The same for the torsional residual.
    pub torsional_rounding: f64,
    /// The largest axial energy of the motion about the steady state at a step's end,
    /// ½ν²u′² + ½k_s u² (k_s = κ with the feed imposed, 0 under a hook load): the scale of
    /// the balance of a motion that moves little energy (see [`Self::relative_residual`]).
    pub axial_motion_peak: f64,
    /// The same for the torsion, ½(ψφ′)² + ½(ψ(φ − φ_t))² (+ ½j(ψφ_t′)² with a top drive).
    pub torsional_motion_peak: f64,
}

impl EnergyBalance {
    /// Axial residual: stored change − (rig − damping − bit–rock).
    pub fn axial_residual(&self) -> f64 {
        self.axial_stored_change
            - (self.axial_rig_work - self.axial_damping_loss - self.axial_bit_rock_work)
    }
    /// Torsional residual.
    pub fn torsional_residual(&self) -> f64 {
        self.torsional_stored_change
            - (self.torsional_rig_work
                - self.torsional_damping_loss
                - self.torsional_bit_rock_work
                - self.torsional_impact_loss)
    }
    /// Largest residual of the two balances relative to its scale: the sum of the magnitudes
    /// of its terms (the energy that flowed through it), or the largest energy of the motion
    /// ([`Self::axial_motion_peak`], [`Self::torsional_motion_peak`]) where that is larger (0
    /// where a balance has no terms, as the torsion at Ψ = 0; NaN where a term is not finite).
    ///
    /// The second scale is for a motion that moves little energy: an undamped axial
    /// oscillation at κ = 1, where the bit–rock force drops out of eq. (18), exchanges with the
    /// rig about 1e-6 of the 0.045 it holds over 100 τ, and the integrator's error, a fraction
    /// of the energy it holds, would read 1.0 relative to the flow alone at rtol 1e-8. Where
    /// energy flows through the balance (damping, cutting, stick-slip), the sum is the larger
    /// and the figure is the flow's.
    ///
    /// Near the linear regime this figure is ill-conditioned: the lab-frame kinetic energy
    /// holds ν²·(NΩ/2π)·u′, first order in the perturbation, beside terms of second order, so
    /// it grows as the perturbation shrinks while the motion is integrated as well as ever
    /// (κ 1, Ω 10, Ψ 0.5, 300 τ at the default tolerance: 3.9e-9 from u(0) = 1e-2, 9.1e-8
    /// from 1e-3, 7.1e-7 from 1e-4, 9.5e-5 from 1e-5). It measures the integrator on runs
    /// with finite motion: stick-slip, off-bottom rotation, long sticks.
    pub fn relative_residual(&self) -> f64 {
        self.relative(false)
    }

    /// [`Self::relative_residual`] without the balances whose residual is within their
    /// rounding ([`Self::axial_rounding`], [`Self::torsional_rounding`]): the part a tighter
    /// integration can reduce. 0 on a near-linear run whose relative figure only shows the
    /// rounding of its O(1) stored energies.
    pub fn integration_residual(&self) -> f64 {
        self.relative(true)
    }

    fn relative(&self, above_rounding: bool) -> f64 {
        // non-finite terms have no balance: NaN, never 0
        let rel = |r: f64, scale: f64, rounding: f64| {
            if !(r.is_finite() && scale.is_finite()) {
                f64::NAN
            } else if scale > 0.0 && !(above_rounding && r.abs() <= rounding) {
                r.abs() / scale
            } else {
                0.0
            }
        };
        let (wa, wt) = self.works();
        let sa = (self.axial_stored_change.abs() + wa).max(self.axial_motion_peak);
        let st = (self.torsional_stored_change.abs() + wt).max(self.torsional_motion_peak);
        let (a, t) = (
            rel(self.axial_residual(), sa, self.axial_rounding),
            rel(self.torsional_residual(), st, self.torsional_rounding),
        );
        // f64::max would drop a NaN
        if a.is_nan() || t.is_nan() {
            f64::NAN
        } else {
            a.max(t)
        }
    }

    /// Set [`Self::axial_rounding`] and [`Self::torsional_rounding`] from the magnitudes of
    /// the stored energies' parts at the start and end (`stored`, [`magnitudes`]) and the
    /// number of steps the works were summed over.
    pub(crate) fn set_rounding(&mut self, stored: (f64, f64), steps: usize) {
        let walk = (steps.max(1) as f64).sqrt();
        let (wa, wt) = self.works();
        self.axial_rounding = f64::EPSILON * (16.0 * stored.0 + walk * wa);
        self.torsional_rounding = f64::EPSILON * (16.0 * stored.1 + walk * wt);
    }

    /// The sums of the magnitudes of the works and losses of each balance (axial,
    /// torsional): the energy that flowed through it besides the stored change.
    fn works(&self) -> (f64, f64) {
        (
            self.axial_rig_work.abs() + self.axial_damping_loss + self.axial_bit_rock_work.abs(),
            self.torsional_rig_work.abs()
                + self.torsional_damping_loss
                + self.torsional_bit_rock_work.abs()
                + self.torsional_impact_loss,
        )
    }
}

/// The parts of the stored energies (axial: kinetic, spring, weight; torsional: kinetic,
/// twist, top drive), each signed.
fn parts(m: &Model, y: &State) -> ([f64; 3], [f64; 3]) {
    let p = &m.p;
    let z1 = m.axial_speed(y);
    let axial = [
        0.5 * p.nu * p.nu * z1 * z1,
        0.5 * m.spring * y[0] * y[0],
        -(1.0 - p.kappa) * (1.0 + m.wf) * y[0],
    ];
    let w = m.bit_speed(y);
    let twist = m.psi_s * (1.0 + m.tf - (y[2] - y[4]));
    let top = match m.top {
        TopBoundary::Rigid => 0.0,
        TopBoundary::Controlled(g) => 0.5 * g.inertia_ratio * m.top_speed(y).powi(2),
    };
    (axial, [0.5 * w * w, 0.5 * twist * twist, top])
}

/// The sums of the magnitudes of the parts of [`stored`] (axial, torsional): the scale of its
/// rounding.
pub(crate) fn magnitudes(m: &Model, y: &State) -> (f64, f64) {
    let (a, t) = parts(m, y);
    let sum = |v: [f64; 3]| v.iter().map(|x| x.abs()).sum::<f64>();
    (sum(a), sum(t))
}

/// The energies of the motion about the steady state (axial, torsional) in the moving frame:
/// ½ν²u′² + ½k_s u² (k_s = 0 under a hook load) and ½(ψφ′)² + ½(ψ(φ − φ_t))² + ½j(ψφ_t′)²
/// (the top drive's part with one only).
pub(crate) fn motion(m: &Model, y: &State) -> (f64, f64) {
    let p = &m.p;
    let axial = 0.5 * (p.nu * p.nu * y[1] * y[1] + m.spring * y[0] * y[0]);
    let (speed, twist) = (m.psi_s * y[3], m.psi_s * (y[2] - y[4]));
    let top = match m.top {
        TopBoundary::Rigid => 0.0,
        TopBoundary::Controlled(g) => 0.5 * g.inertia_ratio * (m.psi_s * y[5]).powi(2),
    };
    (axial, 0.5 * (speed * speed + twist * twist) + top)
}

/// Stored energies (axial, torsional) of a state.
pub(crate) fn stored(m: &Model, y: &State) -> (f64, f64) {
    let (a, t) = parts(m, y);
    (a[0] + a[1] + a[2], t[0] + t[1] + t[2])
}

/// The 4-point Gauss–Legendre rule on [0, 1] (nodes, weights): a Runge–Kutta step's works.
pub(crate) const GAUSS: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// The n-point Gauss–Legendre rule on [0, 1]: the roots of the Legendre polynomial Pₙ by
/// Newton's method from Chebyshev's approximations cos(π(i − ¼)/(n + ½)), weights
/// 2/((1 − x²)Pₙ′(x)²), both mapped from [−1, 1] (Davis & Rabinowitz, *Methods of Numerical
/// Integration*, §2.7).
pub(crate) fn gauss_legendre<const N: usize>() -> [(f64, f64); N] {
    let n = N as f64;
    let mut rule = [(0.0, 0.0); N];
    for (i, node) in rule.iter_mut().enumerate() {
        // P_n(x) and P_n′(x) by the three-term recurrence
        let legendre = |x: f64| {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=N {
                let k = k as f64;
                (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
            }
            (p1, n * (x * p1 - p0) / (x * x - 1.0))
        };
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        let dp = legendre(x).1;
        *node = (0.5 * (1.0 - x), 1.0 / ((1.0 - x * x) * dp * dp));
    }
    rule
}

impl EnergyBalance {
    /// Add the works of one step [t, t + h] in `regime` (before the step's cut is written),
    /// its path read at fractions s ∈ [0, 1] from `path` (a Runge–Kutta step's continuous
    /// extension [`super::integrator::dense`], or a closed-form stuck phase), by the Gauss
    /// rule `rule` (nodes and weights on [0, 1]; `path` is given the node's index and s).
    pub(crate) fn add_step(
        &mut self,
        m: &Model,
        regime: Regime,
        surface: &Surface,
        (t, h): (f64, f64),
        rule: &[(f64, f64)],
        path: &dyn Fn(usize, f64) -> State,
    ) {
        let p = &m.p;
        let heights = Heights::new(surface);
        for (i, &(s, w)) in rule.iter().enumerate() {
            let ts = t + s * h;
            let y = path(i, s);
            let depth = match regime {
                Regime::OffBottom => 0.0,
                _ => m.depth(ts, &y, &heights).unwrap_or(0.0),
            };
            let (wb, tb) = m.contact_forces(regime, &y, depth);
            let wh = w * h;
            self.axial_rig_work += wh * m.advance * m.string_force(&y);
            self.axial_damping_loss += wh * 2.0 * p.c_axial * p.nu * y[1] * y[1];
            self.axial_bit_rock_work += wh * m.axial_speed(&y) * (1.0 - p.kappa) * wb;
            let (tm_psi, dphi_psi) = (m.psi_s * m.motor_torque(&y), m.psi_s * (y[3] - y[5]));
            self.torsional_rig_work += wh * m.top_speed(&y) * tm_psi;
            self.torsional_damping_loss += wh * 2.0 * p.c_torsional * dphi_psi * dphi_psi;
            let speed = match regime {
                Regime::Stuck => 0.0,
                _ => m.bit_speed(&y),
            };
            self.torsional_bit_rock_work += wh * speed * m.psi_s * tb;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_balance_of_non_finite_terms_is_nan_not_zero() {
        let finite = EnergyBalance {
            axial_stored_change: 1.0,
            axial_rig_work: 1.5,
            axial_damping_loss: 0.5,
            ..EnergyBalance::default()
        };
        assert_eq!(finite.relative_residual(), 0.0);
        let over = EnergyBalance {
            axial_stored_change: f64::INFINITY,
            axial_rig_work: f64::INFINITY,
            ..finite
        };
        assert!(over.relative_residual().is_nan());
        let torsion = EnergyBalance {
            torsional_rig_work: f64::NAN,
            ..finite
        };
        assert!(torsion.relative_residual().is_nan());
    }

    #[test]
    fn the_gauss_legendre_rules_integrate_polynomials_to_their_degree_exactly() {
        // ∫₀¹ sᵏ ds = 1/(k + 1) for k < 2n, and the 4-point rule is the tabulated one
        fn check<const N: usize>() {
            let rule = gauss_legendre::<N>();
            for k in 0..2 * N as i32 {
                let sum: f64 = rule.iter().map(|&(s, w)| w * s.powi(k)).sum();
                let want = 1.0 / f64::from(k + 1);
                // the rounding of a sum of N terms of size up to 1
                let rounding = N as f64 * f64::EPSILON;
                assert!(
                    (sum - want).abs() <= rounding,
                    "n {N}, degree {k}: {sum} vs {want}"
                );
            }
            // and degree 2n is missed by the rule's error term, (n!)⁴/((2n + 1)((2n)!)²) on
            // [0, 1] (Davis & Rabinowitz §2.7), where it is above rounding
            let k = 2 * N as i32;
            let sum: f64 = rule.iter().map(|&(s, w)| w * s.powi(k)).sum();
            let fact = |m: usize| (1..=m).map(|j| j as f64).product::<f64>();
            let term = fact(N).powi(4) / ((2.0 * N as f64 + 1.0) * fact(2 * N).powi(2));
            let miss = 1.0 / f64::from(k + 1) - sum;
            if term > 1e-12 {
                assert!(
                    (miss - term).abs() <= 1e-4 * term,
                    "n {N}: {miss:e} vs {term:e}"
                );
            }
        }
        check::<4>();
        check::<8>();
        check::<12>();
        for (a, b) in gauss_legendre::<4>().iter().zip(GAUSS.iter()) {
            assert!((a.0 - b.0).abs() < 1e-15 && (a.1 - b.1).abs() < 1e-15);
        }
    }
}
