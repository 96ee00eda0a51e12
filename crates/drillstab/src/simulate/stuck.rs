//! The stuck phase in closed form (rigid top).
//!
//! While the bit is at rest in the rock ([`super::contact`]: Θ′ = 0, the torque held by the
//! contact, the depth following the axial balance) nothing in the model is nonlinear: the
//! lookup angle is fixed, so the surface height under the bit is a constant G*, and with
//! δ = NΩτ/2π + u − G* the axial equation of `model` (W_s − (1 − κ)W_b with W_b = δ + w_f) is
//!
//! ```text
//! ν²u″ + 2c_Aν u′ + k u = (1 − κ)(1 − δ₀ + u₀ − (NΩ/2π)s),   k = k_s + 1 − κ,   s = τ − τ₀,
//! φ′ = −Ω/ψ (the bit at rest), φ″ = 0,
//! ```
//!
//! a damped oscillator with a forcing linear in time (the particular solution u_p = α + βs,
//! β = −(1 − κ)(NΩ/2π)/k, α = ((1 − κ)(1 − δ₀ + u₀) − 2c_Aνβ)/k; for k = 0, i.e. κ = 1 under a
//! hook load, the forcing vanishes and u_p = 0). The free part e = u − u_p obeys
//! e″ + d e′ + ω₀²e = 0 (d = 2c_A/ν, ω₀² = k/ν²) and is advanced by the 2 × 2 matrix
//! exponential e^{As} = e^{as}[(C − aS)I + SA], a = −d/2, q = √|a² − ω₀²|, C = cos qs,
//! S = sin(qs)/q when underdamped (cosh, sinh/q when overdamped; 1 and s when critical).
//!
//! The two events of the phase are zero crossings of smooth functions of s: the depth δ(s)
//! (lift-off, δ ≤ 0) and the torque excess T_s − δ − t_f (the slip, > 0). Both have second
//! derivative ±u″ = ±e″, and the energy ½e′² + ½ω₀²e² of the free part never grows, so
//! |e″| ≤ √(2E)(ω₀ + d) over the whole phase: a piece on which both functions stay farther
//! from zero than that bound allows (min of the end values > M L²/8) holds no event, and the
//! others are halved until one holds a single monotone crossing (its end values differ by
//! more than M L²), which regula falsi brackets to rounding. A stuck phase thus costs a
//! handful of closed-form pieces instead of the hundreds of Runge–Kutta steps the axial mode
//! (ω₀ ≈ 1/ν) would need at the default tolerance.

use super::events::{Stop, falsi};
use super::integrator::{DIM, State};
use super::model::Model;
use std::f64::consts::FRAC_PI_2;

/// The exact motion of a stuck bit from (τ₀, y₀), for s = τ − τ₀ ≥ 0.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StuckMotion {
    t0: f64,
    y0: State,
    /// The surface height under the bit, G*.
    height: f64,
    /// u_p = alpha + beta s.
    alpha: f64,
    beta: f64,
    /// The free part at s = 0.
    e0: f64,
    de0: f64,
    /// ω₀² = k/ν² and d = 2c_A/ν.
    w2: f64,
    d: f64,
    /// a = −d/2, q = √|a² − ω₀²|, and the sign of a² − ω₀².
    a: f64,
    q: f64,
    kind: Damping,
    /// A bound on |u″| for all s ≥ 0.
    curvature: f64,
    /// The longest piece: a quarter of the axial time scale 2π/max(ω₀, d) (the energy
    /// quadrature's resolution, see `Simulator::accept`).
    piece: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Damping {
    Under,
    Critical,
    Over,
}

impl StuckMotion {
    /// The motion of the bit stuck at (t, y) on the surface height `height` under it.
    pub fn new(m: &Model, t: f64, y: &State, height: f64) -> Self {
        let p = &m.p;
        let k = m.spring + 1.0 - p.kappa;
        let nu2 = p.nu * p.nu;
        let (w2, d) = (k / nu2, 2.0 * p.c_axial / p.nu);
        let depth0 = m.position(t, y) - height;
        let (alpha, beta) = if k > 0.0 {
            let beta = -(1.0 - p.kappa) * m.advance / k;
            let alpha =
                ((1.0 - p.kappa) * (1.0 - depth0 + y[0]) - 2.0 * p.c_axial * p.nu * beta) / k;
            (alpha, beta)
        } else {
            (0.0, 0.0)
        };
        let a = -0.5 * d;
        let disc = a * a - w2;
        let kind = if disc < 0.0 {
            Damping::Under
        } else if disc > 0.0 {
            Damping::Over
        } else {
            Damping::Critical
        };
        let (e0, de0) = (y[0] - alpha, y[1] - beta);
        let energy = 0.5 * de0 * de0 + 0.5 * w2 * e0 * e0;
        let w0 = w2.sqrt();
        let scale = w0.max(d);
        Self {
            t0: t,
            y0: *y,
            height,
            alpha,
            beta,
            e0,
            de0,
            w2,
            d,
            a,
            q: disc.abs().sqrt(),
            kind,
            curvature: (2.0 * energy).sqrt() * (w0 + d),
            piece: if scale > 0.0 { FRAC_PI_2 / scale } else { 1.0 },
        }
    }

    /// The longest piece the stepper takes at once (the energy quadrature's resolution).
    pub fn piece(&self) -> f64 {
        self.piece
    }

    /// The state at τ₀ + s.
    pub fn state(&self, s: f64) -> State {
        self.state_by(s, self.propagator(s))
    }

    /// The free part's propagator over s: it depends on the model alone, so the pieces of a
    /// run, of one length, share it at their quadrature nodes ([`Self::state_by`]).
    pub fn propagator(&self, s: f64) -> Propagator {
        let (c, sn) = match self.kind {
            Damping::Under => ((self.q * s).cos(), (self.q * s).sin() / self.q),
            Damping::Over => ((self.q * s).cosh(), (self.q * s).sinh() / self.q),
            Damping::Critical => (1.0, s),
        };
        Propagator {
            s,
            c,
            sn,
            g: (self.a * s).exp(),
            model: (self.a.to_bits(), self.q.to_bits()),
        }
    }

    /// The state at τ₀ + s from the propagator over s (of this model: [`Self::propagator`]).
    pub fn state_by(&self, s: f64, p: Propagator) -> State {
        debug_assert!(
            p.s == s && p.model == (self.a.to_bits(), self.q.to_bits()),
            "a propagator over {} of another model used over {s}",
            p.s
        );
        let Propagator { c, sn, g, .. } = p;
        let e = g * ((c - self.a * sn) * self.e0 + sn * self.de0);
        let de = g * ((c + self.a * sn) * self.de0 - self.w2 * sn * self.e0);
        let mut y = self.y0;
        y[0] = self.alpha + self.beta * s + e;
        y[1] = self.beta + de;
        y[2] = self.y0[2] + self.y0[3] * s;
        y
    }

    /// y′ at τ₀ + s, on the state `y` = [`Self::state`](s) (u″ = e″ = −ω₀²e − d e′).
    pub fn derivative(&self, s: f64, y: &State) -> State {
        let mut f = [0.0; DIM];
        f[0] = y[1];
        f[1] = -self.w2 * (y[0] - self.alpha - self.beta * s) - self.d * (y[1] - self.beta);
        f[2] = y[3];
        f
    }

    /// The depth of cut δ at a state of this motion at τ.
    pub fn depth(&self, m: &Model, t: f64, y: &State) -> f64 {
        m.position(t, y) - self.height
    }

    /// The first s ∈ (0, `len`] at which the bit leaves the rock (δ ≤ 0, `true`) or slips
    /// (δ > 0 and the torque excess > 0, `false`), if any; the depth and the excess are
    /// certified to keep their signs elsewhere (module doc).
    pub fn first_event(&self, m: &Model, len: f64) -> Option<(f64, bool)> {
        let at = |s: f64| {
            let t = self.t0 + s;
            let y = self.state(s);
            let depth = self.depth(m, t, &y);
            (depth, -m.excess(&y, depth))
        };
        // rounding of δ = Z − G* (Z grows with τ) and of the excess
        let z = m.position(self.t0, &self.y0).abs() + self.height.abs() + 1.0;
        let margin = 64.0 * f64::EPSILON * z;
        let tiny = 4.0 * f64::EPSILON * self.t0.abs().max(1.0);
        // an event is a crossing beyond rounding: a bit that stuck (or landed and was caught)
        // at δ = 0 or with the excess at 0 within rounding does not leave or slip at once
        let lift_at = |s: f64| Point {
            s,
            g: at(s).0 + margin,
        };
        let slip_at = |s: f64| Point {
            s,
            g: at(s).1 + margin,
        };
        let rule = Rule {
            motion: self,
            margin,
            tiny,
        };
        let mut work = MAX_EVALUATIONS;
        let lift = first_zero(
            &lift_at,
            lift_at(0.0),
            lift_at(len),
            (rule, true),
            &mut work,
        );
        let slip_end = lift.unwrap_or(len);
        let mut work = MAX_EVALUATIONS;
        let slip = first_zero(
            &slip_at,
            slip_at(0.0),
            slip_at(slip_end),
            (rule, false),
            &mut work,
        );
        match (lift, slip) {
            (_, Some(s)) if lift.is_none_or(|l| s < l) => Some((s, false)),
            (Some(l), _) => Some((l, true)),
            _ => None,
        }
    }
}

/// An event function's value g at s.
#[derive(Debug, Clone, Copy)]
struct Point {
    s: f64,
    g: f64,
}

/// What a search certifies with: the motion's bounds, the rounding margin of the event
/// functions and the shortest interval it bisects.
#[derive(Debug, Clone, Copy)]
struct Rule<'a> {
    motion: &'a StuckMotion,
    margin: f64,
    tiny: f64,
}

/// The free oscillator's e^{as}(C, S) over s (module doc), with what it was computed for.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Propagator {
    s: f64,
    c: f64,
    sn: f64,
    g: f64,
    /// The bits of a and q.
    model: (u64, u64),
}

impl Propagator {
    /// The span s it propagates over.
    pub fn span(&self) -> f64 {
        self.s
    }
}

/// Halvings a search may spend before it falls back to sampling (a certificate that keeps
/// failing, e.g. on a state whose energy overflowed, would otherwise visit every leaf).
const MAX_EVALUATIONS: usize = 4096;

/// The first point of (a, b] where g crosses to its event side (g ≤ 0 if `closed`, else
/// g < 0), given |g″| ≤ the motion's curvature bound M; `None` if certified absent (g stays
/// above min(g(a), g(b)) − ML²/8). An interval whose ends differ by more than ML² holds one
/// monotone crossing (g′ is within ML of the secant's slope throughout), which
/// regula falsi ([`falsi`]) locates in a handful of evaluations: halved to rounding, each slip or lift-off
/// took about fifty, nine in ten of a stuck phase's closed-form evaluations at the typical
/// point (608k searches over 1000 periods, 70k now). Past `work` halvings the rest of the
/// interval is sampled at 64 points and the first sign change bisected (not certified: only
/// reached when the bound is useless).
fn first_zero(
    g: &dyn Fn(f64) -> Point,
    a: Point,
    b: Point,
    (rule, closed): (Rule, bool),
    work: &mut usize,
) -> Option<f64> {
    let Rule {
        motion,
        margin,
        tiny,
    } = rule;
    let hit = |v: f64| if closed { v <= 0.0 } else { v < 0.0 };
    let len = b.s - a.s;
    if a.g.min(b.g) > motion.curvature * len * len / 8.0 + margin {
        return None;
    }
    if len <= tiny {
        return hit(b.g).then_some(b.s);
    }
    // one crossing, g monotone (|g′ − the secant's slope| ≤ ML): located by regula falsi
    if hit(b.g) && !hit(a.g) && (b.g - a.g).abs() > motion.curvature * len * len {
        // on the event side g ≤ 0 (< 0): falsi's measure is −g
        let side = |s: f64| {
            let v = -g(s).g;
            (v, hit(-v))
        };
        let stop = Stop {
            width: tiny,
            noise: None,
            iterations: 128,
        };
        return Some(falsi(&side, (a.s, -a.g), (b.s, -b.g), stop));
    }
    if *work == 0 {
        return sampled_zero(&|s| g(s).g, (a.s, b.s), tiny, &hit);
    }
    *work -= 1;
    let mid = g(a.s + 0.5 * len);
    first_zero(g, a, mid, (rule, closed), work)
        .or_else(|| first_zero(g, mid, b, (rule, closed), work))
}

/// The first of 64 samples of (a, b] on the event side, bisected back to the last sample off it.
fn sampled_zero(
    g: &dyn Fn(f64) -> f64,
    (a, b): (f64, f64),
    tiny: f64,
    hit: &dyn Fn(f64) -> bool,
) -> Option<f64> {
    const SAMPLES: usize = 64;
    let mut lo = a;
    for k in 1..=SAMPLES {
        let s = a + (b - a) * k as f64 / SAMPLES as f64;
        if hit(g(s)) {
            let mut hi = s;
            while hi - lo > tiny {
                let mid = 0.5 * (lo + hi);
                if hit(g(mid)) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(hi);
        }
        lo = s;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{AxialBoundary, DimensionlessParams};
    use crate::simulate::contact::Regime;
    use crate::simulate::integrator::dp5_step;

    fn model(kappa: f64, nu: f64, c_axial: f64, boundary: AxialBoundary) -> Model {
        let p = DimensionlessParams {
            kappa,
            nu,
            c_axial,
            ..crate::presets::paper_typical()
        };
        Model::new(&p, boundary, 0.1, 0.05)
    }

    /// A stuck state at τ = 3 with depth `depth`, twist φ and the given axial motion.
    fn stuck_at(m: &Model, depth: f64, phi: f64, (u, du): (f64, f64)) -> (f64, State, f64) {
        let t = 3.0;
        let mut y = [0.0; DIM];
        (y[0], y[1], y[2], y[3]) = (u, du, phi, m.rest_dphi());
        (t, y, m.position(t, &y) - depth)
    }

    #[test]
    fn the_closed_form_is_the_stuck_equations_integrated() {
        // second method: Dormand–Prince with small fixed steps on the model's own stuck
        // right-hand side; underdamped, overdamped, nearly critical, and κ = 1 under a hook
        // load (no axial stiffness at all)
        let cases = [
            (0.01, 0.1, 0.05, AxialBoundary::ImposedFeed),
            (0.5, 0.05, 0.9, AxialBoundary::ImposedFeed),
            (
                0.3,
                0.2,
                (1.0f64 - 0.3 + 0.3).sqrt() * 1.000_001,
                AxialBoundary::ImposedFeed,
            ),
            (0.4, 0.1, 0.2, AxialBoundary::HookLoad),
            (1.0, 0.1, 0.3, AxialBoundary::HookLoad),
        ];
        for (kappa, nu, c_axial, boundary) in cases {
            let m = model(kappa, nu, c_axial, boundary);
            let (t0, y0, height) = stuck_at(&m, 0.8, 0.4, (0.3, -1.7));
            let motion = StuckMotion::new(&m, t0, &y0, height);
            let mut rhs = |t: f64, y: &State| {
                Some(m.derivatives(Regime::Stuck, y, m.position(t, y) - height))
            };
            let (mut t, mut y) = (t0, y0);
            let mut f = rhs(t, &y).unwrap();
            let h = 1e-4;
            let mut worst = 0.0f64;
            for k in 1..=20_000 {
                let (y1, f1, _, _) = dp5_step(&mut rhs, (t, &y, &f), h, m.width()).unwrap();
                (t, y, f) = (t0 + k as f64 * h, y1, f1);
                if k % 1000 == 0 {
                    let exact = motion.state(t - t0);
                    let d = motion.derivative(t - t0, &exact);
                    for i in 0..4 {
                        worst = worst
                            .max((exact[i] - y[i]).abs() / (1.0 + y[i].abs()))
                            .max((d[i] - f[i]).abs() / (1.0 + f[i].abs()));
                    }
                }
            }
            assert!(
                worst < 1e-10,
                "{kappa} {nu} {c_axial} {boundary:?}: {worst:e}"
            );
        }
    }

    #[test]
    fn an_overflowed_state_is_searched_in_bounded_work() {
        // u = -1e300 (the fuzz battery's perturbation): the energy bound is infinite, so no
        // piece is ever certified; the search must still end (it visited every leaf of the
        // halving tree before: a hang), by the sampled fallback
        let m = model(0.01, 0.1, 0.05, AxialBoundary::ImposedFeed);
        let (t0, y0, height) = stuck_at(&m, 1.0, 0.4, (-1e300, 0.0));
        let motion = StuckMotion::new(&m, t0, &y0, height);
        assert!(!motion.curvature.is_finite() || motion.curvature > 1e290);
        if let Some((s, _)) = motion.first_event(&m, motion.piece()) {
            assert!(s > 0.0 && s <= motion.piece());
        }
    }

    #[test]
    fn events_are_the_first_crossings_of_a_fine_scan() {
        // second method: the depth and the torque excess sampled at 20 000 points of the
        // piece; the closed form's event is the first sign change (to the scan's resolution)
        // and none is missed
        let mut uniform = crate::testing::seeded_uniform(0x2026_1216);
        let (mut lifts, mut slips, mut none) = (0, 0, 0);
        for _ in 0..300 {
            let m = model(
                uniform(0.0, 1.0),
                uniform(0.02, 0.5),
                uniform(0.0, 0.3),
                AxialBoundary::ImposedFeed,
            );
            // a twist beyond the steady one lowers the string torque, so that the bit can also
            // rise out of the rock before it slips
            let (t0, y0, height) = stuck_at(
                &m,
                uniform(0.01, 2.0),
                uniform(0.0, 2.0),
                (uniform(-2.0, 2.0), uniform(-20.0, 20.0)),
            );
            let motion = StuckMotion::new(&m, t0, &y0, height);
            if m.excess(&y0, m.position(t0, &y0) - height) > 0.0 {
                continue;
            }
            let len = motion.piece();
            let found = motion.first_event(&m, len);
            let n = 20_000;
            let scan = (1..=n).map(|k| len * k as f64 / n as f64).find_map(|s| {
                let y = motion.state(s);
                let depth = m.position(t0 + s, &y) - height;
                if depth <= 0.0 {
                    Some((s, true))
                } else if m.excess(&y, depth) > 0.0 {
                    Some((s, false))
                } else {
                    None
                }
            });
            match (found, scan) {
                (None, None) => none += 1,
                (Some((s, lifted)), Some((s_scan, lifted_scan))) => {
                    assert_eq!(lifted, lifted_scan, "kind at {s} vs {s_scan}");
                    assert!(
                        s <= s_scan + 1e-12 && s >= s_scan - len / n as f64 - 1e-12,
                        "{s} vs scan {s_scan}"
                    );
                    // and located to rounding: its function (of size 1) is zero there to 1e-11
                    let y = motion.state(s);
                    let depth = m.position(t0 + s, &y) - height;
                    let value = if lifted { depth } else { m.excess(&y, depth) };
                    assert!(value.abs() < 1e-11, "{s}: {value:e} off the crossing");
                    if lifted { lifts += 1 } else { slips += 1 }
                }
                // a crossing and return between two scan points: the closed form may see it
                (Some((s, _)), None) => {
                    let y = motion.state(s);
                    let depth = m.position(t0 + s, &y) - height;
                    assert!(depth.abs() < 1e-6 || m.excess(&y, depth).abs() < 1e-6);
                }
                (None, Some(s)) => panic!("missed the event the scan sees at {s:?}"),
            }
        }
        assert!(
            lifts > 10 && slips > 10 && none > 10,
            "{lifts} {slips} {none}"
        );
    }
}
