//! Where in a step the regime changes or the lookup passes a breaking point: zero crossings of
//! event functions on the step's dense output (cubic Hermite), sampled at eight points so
//! that a crossing and its return within one step (a grazing landing, a short slip) are seen,
//! then located by bisection (scipy's `solve_ivp` events do the same with `brentq`).

use super::EventKind;
use super::contact::Regime;
use super::integrator::{State, hermite};
use super::model::Model;
use super::surface::Surface;

/// What ends a step early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Hit {
    /// A change of regime.
    Event(EventKind),
    /// The bit passes an angle where the lookup ℓ(Θ) jumps (going forward if `true`); the
    /// angle is the target.
    Wrap { angle: f64, forward: bool },
    /// The lookup reaches a break of the surface at lookup angle `angle` with `level`.
    Break { angle: f64, level: u8 },
}

/// The earliest hit in the step and its fraction s ∈ (0, 1] of the step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Found {
    pub s: f64,
    pub hit: Hit,
}

/// The step's dense output.
pub(crate) struct StepView<'a> {
    pub t: f64,
    pub h: f64,
    pub y0: &'a State,
    pub f0: &'a State,
    pub y1: &'a State,
    pub f1: &'a State,
}

impl StepView<'_> {
    fn at(&self, s: f64) -> (f64, State) {
        (
            self.t + s * self.h,
            hermite(self.y0, self.f0, self.y1, self.f1, self.h, s),
        )
    }
}

const SAMPLES: usize = 8;

/// An event predicate on the step fraction s: true from the crossing on.
type Predicate<'a> = Box<dyn Fn(f64) -> bool + 'a>;

/// The earliest hit within the step, if any.
pub(crate) fn locate(m: &Model, regime: Regime, surface: &Surface, v: &StepView) -> Option<Found> {
    let theta_a = m.angle(v.t, v.y0);
    let depth = |s: f64| -> Option<f64> {
        let (ts, ys) = v.at(s);
        m.depth(ts, &ys, surface)
    };
    let theta = |s: f64| {
        let (ts, ys) = v.at(s);
        m.angle(ts, &ys)
    };
    // Each candidate: a predicate true from the crossing on, and the hit it means.
    let mut candidates: Vec<(Predicate, Hit)> = Vec::with_capacity(4);
    match regime {
        Regime::Cutting => {
            if m.psi_s > 0.0 {
                candidates.push((
                    Box::new(move |s| m.bit_speed(&v.at(s).1) <= 0.0),
                    Hit::Event(EventKind::StickStart),
                ));
            }
            candidates.push((
                Box::new(move |s| depth(s).is_some_and(|d| d <= 0.0)),
                Hit::Event(EventKind::LiftOff),
            ));
            let theta_b = m.angle(v.t + v.h, v.y1);
            if !surface.on_new_ground(theta_a) {
                let w = surface.next_wrap_above(theta_a);
                if w <= theta_b {
                    candidates.push((
                        Box::new(move |s| theta(s) >= w),
                        Hit::Wrap {
                            angle: w,
                            forward: true,
                        },
                    ));
                }
            }
            let l_a = surface.lookup_angle(theta_a);
            if let Some((angle, level)) = surface.next_break(l_a, l_a + (theta_b - theta_a)) {
                candidates.push((
                    Box::new(move |s| l_a + (theta(s) - theta_a) >= angle),
                    Hit::Break { angle, level },
                ));
            }
        }
        Regime::Stuck => {
            candidates.push((
                Box::new(move |s| {
                    let (ts, ys) = v.at(s);
                    m.depth(ts, &ys, surface)
                        .is_some_and(|d| d > 0.0 && m.excess(&ys, d) > 0.0)
                }),
                Hit::Event(EventKind::StickEnd),
            ));
            candidates.push((
                Box::new(move |s| depth(s).is_some_and(|d| d <= 0.0)),
                Hit::Event(EventKind::LiftOff),
            ));
        }
        Regime::OffBottom => {
            candidates.push((
                Box::new(move |s| depth(s).is_some_and(|d| d > 0.0)),
                Hit::Event(EventKind::Landing),
            ));
            if m.psi_s > 0.0 {
                if !surface.on_new_ground(theta_a) {
                    let w = surface.next_wrap_above(theta_a);
                    candidates.push((
                        Box::new(move |s| theta(s) >= w),
                        Hit::Wrap {
                            angle: w,
                            forward: true,
                        },
                    ));
                }
                let w = surface.next_wrap_below(theta_a);
                candidates.push((
                    Box::new(move |s| theta(s) < w),
                    Hit::Wrap {
                        angle: w,
                        forward: false,
                    },
                ));
            }
        }
    }
    // the first sample at which some predicate holds
    let mut prev = 0.0;
    for k in 1..=SAMPLES {
        let s = k as f64 / SAMPLES as f64;
        let fired: Vec<usize> = (0..candidates.len())
            .filter(|&i| (candidates[i].0)(s))
            .collect();
        if fired.is_empty() {
            prev = s;
            continue;
        }
        // locate each on (prev, s] and keep the earliest
        let mut best: Option<Found> = None;
        for i in fired {
            let (mut lo, mut hi) = (prev, s);
            for _ in 0..52 {
                let mid = 0.5 * (lo + hi);
                if (candidates[i].0)(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            if best.is_none_or(|b| hi < b.s) {
                best = Some(Found {
                    s: hi,
                    hit: candidates[i].1,
                });
            }
        }
        return best;
    }
    None
}
