//! Where in a step the regime changes or the lookup passes a breaking point: zero crossings of
//! event functions on the step's dense output, sampled at eight points so that a crossing and
//! its return within one step (a grazing landing, a short slip) are seen, then located by
//! bisection (scipy's `solve_ivp` events do the same with `brentq`). The dense output is the
//! continuous extension of Dormand–Prince, O(h⁵) per step: located on the cubic Hermite of the
//! ends, more step ends missed their hit and left slivers behind, and over 1000 periods at the
//! typical point 2.4 times as many breaks of level 1 were met.

use super::EventKind;
use super::contact::Regime;
use super::integrator::{Dense, State};
use super::model::Model;
use super::surface::{Heights, Surface};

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
    /// The step's continuous extension.
    pub dense: &'a Dense,
}

impl StepView<'_> {
    fn at(&self, s: f64) -> (f64, State) {
        (self.t + s * self.h, self.dense.at(s))
    }
}

const SAMPLES: usize = 8;

/// What an event predicate reads: true from the crossing on.
#[derive(Debug, Clone, Copy)]
enum Cond {
    /// The bit speed has fallen to zero.
    Stopped,
    /// δ ≤ 0 (lift-off).
    Lifted,
    /// δ > 0 (landing).
    Touching,
    /// In contact and the torque excess is positive (slip).
    Slipping,
    /// Θ ≥ the angle.
    ThetaAtLeast(f64),
    /// Θ < the angle.
    ThetaBelow(f64),
    /// The lookup ℓ_a + (Θ − Θ_a) has reached the angle.
    LookupAtLeast { l_a: f64, theta_a: f64, angle: f64 },
}

impl Cond {
    fn needs_depth(self) -> bool {
        matches!(self, Cond::Lifted | Cond::Touching | Cond::Slipping)
    }

    /// Whether the predicate reads the bit's angle alone (Θ = Ωτ + ψφ).
    fn on_angle_alone(self) -> bool {
        matches!(
            self,
            Cond::ThetaAtLeast(_) | Cond::ThetaBelow(_) | Cond::LookupAtLeast { .. }
        )
    }
}

/// The state at one fraction s of the step, with its depth when a predicate needs it.
struct Probe {
    t: f64,
    y: State,
    depth: Option<f64>,
}

/// The step's dense output read for the predicates. A stuck bit does not turn, so its surface
/// height is looked up once.
struct Reader<'a, 'h> {
    m: &'a Model,
    heights: &'a Heights<'h>,
    view: &'a StepView<'a>,
    fixed_height: Option<Option<f64>>,
}

impl Reader<'_, '_> {
    /// The state at s as far as a predicate on the angle alone reads it (φ; the rest is
    /// the step's start), bit for bit [`Self::probe`]'s there.
    fn angle_probe(&self, s: f64) -> Probe {
        let v = self.view;
        let mut y = *v.y0;
        y[2] = v.dense.component(2, s);
        Probe {
            t: v.t + s * v.h,
            y,
            depth: None,
        }
    }

    fn probe(&self, s: f64, depth: bool) -> Probe {
        let (t, y) = self.view.at(s);
        let depth = if !depth {
            None
        } else if let Some(g) = self.fixed_height {
            g.map(|g| self.m.position(t, &y) - g)
        } else {
            self.m.depth(t, &y, self.heights)
        };
        Probe { t, y, depth }
    }

    fn holds(&self, c: Cond, p: &Probe) -> bool {
        let m = self.m;
        match c {
            Cond::Stopped => m.bit_speed(&p.y) <= 0.0,
            Cond::Lifted => p.depth.is_some_and(|d| d <= 0.0),
            Cond::Touching => p.depth.is_some_and(|d| d > 0.0),
            Cond::Slipping => p.depth.is_some_and(|d| d > 0.0 && m.excess(&p.y, d) > 0.0),
            Cond::ThetaAtLeast(w) => m.angle(p.t, &p.y) >= w,
            Cond::ThetaBelow(w) => m.angle(p.t, &p.y) < w,
            Cond::LookupAtLeast {
                l_a,
                theta_a,
                angle,
            } => l_a + (m.angle(p.t, &p.y) - theta_a) >= angle,
        }
    }

    /// A continuous measure of how far the predicate is from changing, positive where it
    /// holds (NaN where there is none, e.g. no depth), with its rounding: only to place the
    /// next trial point of [`Reader::crossing`] and to stop it, which decides by
    /// [`Reader::holds`] alone.
    fn value(&self, c: Cond, p: &Probe) -> (f64, f64) {
        let m = self.m;
        let depth = p.depth.unwrap_or(f64::NAN);
        let theta = m.angle(p.t, &p.y);
        let rounding = |scale: f64| 16.0 * f64::EPSILON * scale.abs().max(1.0);
        let speed = || rounding(m.p.omega.abs() + (m.psi_s * p.y[3]).abs());
        let height = || rounding(m.position(p.t, &p.y));
        match c {
            Cond::Stopped => (-m.bit_speed(&p.y), speed()),
            Cond::Lifted => (-depth, height()),
            Cond::Touching => (depth, height()),
            Cond::Slipping => (depth.min(m.excess(&p.y, depth)), height()),
            Cond::ThetaAtLeast(w) => (theta - w, rounding(w)),
            Cond::ThetaBelow(w) => (w - theta, rounding(w)),
            Cond::LookupAtLeast {
                l_a,
                theta_a,
                angle,
            } => (
                l_a + (theta - theta_a) - angle,
                rounding(angle.abs() + theta.abs()),
            ),
        }
    }

    /// The crossing of `c` in (`lo`, `hi`], where it does not hold at `lo` (value `g_lo`) and
    /// holds at `hi`, by [`falsi`] on [`Reader::value`] (a jump of δ at a ledge, or no value,
    /// falls back to bisection), until the bracket is [`CROSSING_WIDTH`] wide or both ends
    /// are within the rounding of the event function. 52 bisections took as many probes as
    /// the eight samples of six steps.
    fn crossing(&self, c: Cond, (lo, hi): (f64, f64), g_lo: f64, at_hi: &Probe) -> f64 {
        let depth = c.needs_depth();
        let (g_hi, noise) = self.value(c, at_hi);
        let at = |s: f64| {
            let p = if c.on_angle_alone() {
                self.angle_probe(s)
            } else {
                self.probe(s, depth)
            };
            (self.value(c, &p).0, self.holds(c, &p))
        };
        let stop = Stop {
            width: CROSSING_WIDTH,
            noise: Some(noise),
            iterations: CROSSING_ITERATIONS,
        };
        falsi(&at, (lo, g_lo), (hi, g_hi), stop)
    }
}

/// When [`falsi`] stops: at a bracket `width` wide, once both ends are within `noise` of the
/// function's zero (its rounding), or after `iterations` trial points.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stop {
    pub width: f64,
    pub noise: Option<f64>,
    pub iterations: usize,
}

/// The crossing in (lo, hi] of a predicate that does not hold at `lo` and holds at `hi`, with
/// no other crossing between, `g(s)` giving a continuous measure of it (positive where it
/// holds, g_lo and g_hi at the ends) and whether it holds: the bracket is narrowed by regula
/// falsi with the Illinois modification (Dowell & Jarratt 1971) on g, superlinear where g is
/// smooth, with a bisection wherever two trial points did not halve it (a jump of g, no
/// value), until [`Stop`]. The side is decided by the predicate alone; g only places the next
/// trial point (its values are clipped to their side's sign). Returns the bracket's right end,
/// where the predicate holds. Halved to rounding, an event crossing took 52 probes, a stuck
/// bit's slip about fifty closed-form evaluations, a return to the Poincaré section 52
/// interpolations.
pub(crate) fn falsi(
    g: &dyn Fn(f64) -> (f64, bool),
    (mut lo, mut g_lo): (f64, f64),
    (mut hi, mut g_hi): (f64, f64),
    stop: Stop,
) -> f64 {
    // which end moved last (Illinois halves the other end's value when one end repeats)
    let mut last = 0i8;
    let mut halving = hi - lo;
    let within = |g: f64| stop.noise.is_some_and(|n| g.abs() <= n);
    for k in 0..stop.iterations {
        if hi - lo <= stop.width || (within(g_lo) && within(g_hi)) {
            break;
        }
        if k % 2 == 0 {
            halving = hi - lo;
        }
        let secant = hi - g_hi * (hi - lo) / (g_hi - g_lo);
        let mid = if k % 2 == 1 && hi - lo > 0.5 * halving || !secant.is_finite() {
            0.5 * (lo + hi)
        } else {
            // not within 1e-3 of an end: there the root is likely just beside it, and a trial
            // point on it would move that end by nothing
            let margin = 1e-3 * (hi - lo);
            secant.clamp(lo + margin, hi - margin)
        };
        if mid <= lo || mid >= hi {
            break;
        }
        let (v, holds) = g(mid);
        if holds {
            (hi, g_hi) = (mid, v.max(0.0));
            if last == 1 {
                g_lo *= 0.5;
            }
            last = 1;
        } else {
            (lo, g_lo) = (mid, v.min(0.0));
            if last == -1 {
                g_hi *= 0.5;
            }
            last = -1;
        }
    }
    hi
}

/// The bracket width (a fraction of the step) at which [`Reader::crossing`] stops. Where a hit
/// has an event function the end is then put on it by Newton's method ([`miss`]); a break of
/// level 1 is met within 1e-13 of the step's rotation (its O(δ²) error, see `corrections` in
/// the stepper, is far below rounding). Narrower, the bracket is inside the rounding of the
/// event function (|g| ~ 1e-16) and regula falsi degrades to bisection: 52 halvings took as
/// many probes as the eight samples of six steps.
const CROSSING_WIDTH: f64 = 1e-13;
/// At most this many trial points per crossing (bisection alone needs 52).
const CROSSING_ITERATIONS: usize = 64;

/// The least value over s ∈ [0, 1] of the cubic Hermite with end values `p0`, `p1` and end
/// rates (× the step) `m0`, `m1`: at an end or where its derivative, a quadratic, vanishes.
fn hermite_min(p0: f64, m0: f64, p1: f64, m1: f64) -> f64 {
    // p(s) = p0 + m0·s + c·s² + d·s³
    let c = -3.0 * p0 - 2.0 * m0 + 3.0 * p1 - m1;
    let d = 2.0 * p0 + m0 - 2.0 * p1 + m1;
    let at = |s: f64| p0 + s * (m0 + s * (c + s * d));
    let mut least = p0.min(p1);
    // p′(s) = m0 + 2c·s + 3d·s²
    let (qa, qb, qc) = (3.0 * d, 2.0 * c, m0);
    let mut visit = |s: f64| {
        if s > 0.0 && s < 1.0 {
            least = least.min(at(s));
        }
    };
    if qa == 0.0 {
        if qb != 0.0 {
            visit(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            // the root of the larger magnitude first, the other from the product (no
            // cancellation)
            let q = -0.5 * (qb + qb.signum() * disc.sqrt());
            if q != 0.0 {
                visit(q / qa);
                visit(qc / q);
            } else {
                visit(0.0);
            }
        }
    }
    least
}

/// Whether the cubic Hermite of a quantity from its end values and rates (× the step) stays
/// above half the smaller end value, both ends positive: the certificate of
/// [`depth_stays_positive`] and [`speed_stays_positive`].
fn stays_positive(p0: f64, m0: f64, p1: f64, m1: f64) -> bool {
    let floor = 0.5 * p0.min(p1);
    floor > 0.0 && hermite_min(p0, m0, p1, m1) >= floor
}

/// Whether the bit certainly turns forward throughout the step: Θ′ > 0 at both ends and the
/// cubic Hermite of Θ′(s) from its values and rates Θ″ = ψφ″ there stays above half the
/// smaller end speed (the argument of [`depth_stays_positive`], for φ′). Then Θ rises through
/// the step, the bit cannot stop in it, and a predicate on Θ alone (a wrap, a break of the
/// lookup) holds from its one crossing on.
fn speed_stays_positive(m: &Model, v: &StepView) -> bool {
    let w0 = m.bit_speed(v.y0);
    let w1 = m.bit_speed(v.y1);
    let (r0, r1) = (m.psi_s * v.f0[3] * v.h, m.psi_s * v.f1[3] * v.h);
    (w0.is_finite() && w1.is_finite() && r0.is_finite() && r1.is_finite())
        && stays_positive(w0, r0, w1, r1)
}

/// Whether the depth of a bit in contact certainly stays positive over the step: δ > 0 at
/// both ends and the cubic Hermite of δ(s) from its values and rates there
/// (δ′ = Z′ − G′(ℓ(Θ))·Θ′, the surface's slope under the bit) stays above half the smaller
/// end depth (its least value, [`hermite_min`]). Within a step G is smooth (steps end at its
/// breaks, [`Surface::set_ceiling`]), so δ differs from that cubic by O(h⁴) of its fourth
/// derivative, far below the margin; a step where the cubic comes near zero is probed at
/// the [`SAMPLES`] points as before. Two surface lookups instead of eight.
fn depth_stays_positive(m: &Model, heights: &Heights, v: &StepView) -> bool {
    let end = |t: f64, y: &State| -> Option<(f64, f64)> {
        let (g, slope) = heights.under(m.angle(t, y))?;
        let d = m.position(t, y) - g;
        let rate = m.axial_speed(y) - slope * m.bit_speed(y);
        (d.is_finite() && rate.is_finite()).then_some((d, rate * v.h))
    };
    let (Some((d0, r0)), Some((d1, r1))) = (end(v.t, v.y0), end(v.t + v.h, v.y1)) else {
        return false;
    };
    stays_positive(d0, r0, d1, r1)
}

/// The earliest hit within the step, if any.
pub(crate) fn locate(m: &Model, regime: Regime, heights: &Heights, v: &StepView) -> Option<Found> {
    search(m, regime, heights, v, Sought::All)
}

/// The earliest breaking point of the lookup within a step of a bit in contact (a break of
/// the surface or a wrap of ℓ, both read from Θ alone), if any.
///
/// Beyond its ceiling the step reads the segment before the break continued
/// ([`Surface::set_ceiling`]): where that segment is steep (a wall left by a stick, landed on
/// or reached within a step) the continuation, not the motion before the break, can fail the
/// step's error test, at an error that falls only as h. Halving the step then took six
/// rejections after each such landing at the typical point; the stepper instead retries the
/// step to just past the point found here, where the break is met as an event.
pub(crate) fn breaking_point(
    m: &Model,
    regime: Regime,
    heights: &Heights,
    v: &StepView,
) -> Option<Found> {
    (regime == Regime::Cutting)
        .then(|| search(m, regime, heights, v, Sought::BreakingPoints))
        .flatten()
}

/// Which hits [`search`] looks for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Sought {
    All,
    BreakingPoints,
}

fn search(
    m: &Model,
    regime: Regime,
    heights: &Heights,
    v: &StepView,
    sought: Sought,
) -> Option<Found> {
    let surface = heights.surface();
    let theta_a = m.angle(v.t, v.y0);
    let all = sought == Sought::All;
    // Each candidate: a predicate true from the crossing on, and the hit it means.
    let mut candidates: [Option<(Cond, Hit)>; 4] = [None; 4];
    let mut n = 0;
    let mut push = |c: Cond, h: Hit| {
        candidates[n] = Some((c, h));
        n += 1;
    };
    match regime {
        Regime::Cutting => {
            if all && m.psi_s > 0.0 {
                push(Cond::Stopped, Hit::Event(EventKind::StickStart));
            }
            if all {
                push(Cond::Lifted, Hit::Event(EventKind::LiftOff));
            }
            let theta_b = m.angle(v.t + v.h, v.y1);
            if !surface.on_new_ground(theta_a) {
                let w = surface.next_wrap_above(theta_a);
                if w <= theta_b {
                    push(
                        Cond::ThetaAtLeast(w),
                        Hit::Wrap {
                            angle: w,
                            forward: true,
                        },
                    );
                }
            }
            let l_a = surface.lookup_angle(theta_a);
            if let Some((angle, level)) = surface.next_break(l_a, l_a + (theta_b - theta_a)) {
                push(
                    Cond::LookupAtLeast {
                        l_a,
                        theta_a,
                        angle,
                    },
                    Hit::Break { angle, level },
                );
            }
        }
        Regime::Stuck => {
            push(Cond::Slipping, Hit::Event(EventKind::StickEnd));
            push(Cond::Lifted, Hit::Event(EventKind::LiftOff));
        }
        Regime::OffBottom => {
            // the wraps first: a landing found at the same point is the depth jumping where ℓ
            // does (off bottom no ceiling continues the surface across a wrap), and the step
            // must end past the wrap, where the lookup that sees the rock is read
            if m.psi_s > 0.0 {
                if !surface.on_new_ground(theta_a) {
                    let w = surface.next_wrap_above(theta_a);
                    push(
                        Cond::ThetaAtLeast(w),
                        Hit::Wrap {
                            angle: w,
                            forward: true,
                        },
                    );
                }
                let w = surface.next_wrap_below(theta_a);
                push(
                    Cond::ThetaBelow(w),
                    Hit::Wrap {
                        angle: w,
                        forward: false,
                    },
                );
            }
            push(Cond::Touching, Hit::Event(EventKind::Landing));
        }
    }
    let candidates = &candidates[..n];
    let reader = Reader {
        m,
        heights,
        view: v,
        fixed_height: (regime == Regime::Stuck).then(|| surface.under(theta_a).map(|(g, _)| g)),
    };
    // in contact, a depth that certainly stays positive lets no depth predicate hold: the
    // probes then read the state only (no surface lookups)
    let depth_needed = candidates.iter().flatten().any(|(c, _)| c.needs_depth())
        && !(regime == Regime::Cutting && depth_stays_positive(m, heights, v));
    // and a bit that certainly turns forward throughout neither stops nor meets a breaking
    // point of the lookup other than where Θ crosses it once: no samples are needed, each
    // such point the step's end reaches is located on the whole step (most steps in contact
    // end on none: eight probes saved)
    if regime == Regime::Cutting && !depth_needed && speed_stays_positive(m, v) {
        let mut best: Option<Found> = None;
        let at_end = |y: &State, t: f64| Probe {
            t,
            y: *y,
            depth: None,
        };
        let (start, end) = (at_end(v.y0, v.t), at_end(v.y1, v.t + v.h));
        for &(c, hit) in candidates.iter().flatten() {
            if matches!(c, Cond::Stopped | Cond::Lifted) || !reader.holds(c, &end) {
                continue;
            }
            let hi = reader.crossing(c, (0.0, 1.0), reader.value(c, &start).0, &end);
            if best.is_none_or(|b| earlier(hi, hit, b)) {
                best = Some(Found { s: hi, hit });
            }
        }
        return best;
    }
    // A bit that starts the step at rest (it has just slipped) stops again only after it has
    // turned: until a sample shows it moving, "stopped" is where it started, not an event (a
    // cubic of φ′ from a near-zero start slope can dip below zero there by interpolation alone,
    // and the stop would be found at s ≈ 0 again and again). Unless it ends the step turning
    // backwards: then it never got going (a bit put at rest by landing while turning
    // backwards, whose depth then grows faster than the string torque: the stepper rejects
    // such a step where the bit accelerates forward at its start), and the stop is an event
    // from the start; missed, it cut backwards from then on. At rest means within the rounding
    // of Θ′ ([`Model::turning_forward`]): a bit put at rest with Θ′ = +5.6e-17 counted as
    // moving, the continuous extension's φ′ dipped by that much just after the start, and each
    // step stopped it there again: 41 million steps of 4e-8 τ, the bit slipping slowly all
    // the while.
    let mut moving = m.turning_forward(v.y0) || m.bit_speed(v.y1) < 0.0;
    // the first sample at which some predicate holds
    let mut prev = 0.0;
    let mut last: Option<Probe> = None;
    for k in 1..=SAMPLES {
        let s = k as f64 / SAMPLES as f64;
        let p = reader.probe(s, depth_needed);
        let mut best: Option<Found> = None;
        let was_moving = moving;
        moving = moving || m.bit_speed(&p.y) > 0.0;
        for &(c, hit) in candidates.iter().flatten() {
            if !reader.holds(c, &p) || (matches!(c, Cond::Stopped) && !was_moving) {
                continue;
            }
            // locate it on (prev, s] and keep the earliest
            let g_prev = match &last {
                Some(q) => reader.value(c, q).0,
                None => reader.value(c, &reader.probe(0.0, c.needs_depth())).0,
            };
            let hi = reader.crossing(c, (prev, s), g_prev, &p);
            if best.is_none_or(|b| earlier(hi, hit, b)) {
                best = Some(Found { s: hi, hit });
            }
        }
        if best.is_some() {
            return best;
        }
        prev = s;
        last = Some(p);
    }
    None
}

/// Hits this close (a fraction of the step) are one point, where a breaking point of the
/// lookup (a wrap, a break) comes first: off bottom the depth jumps where ℓ does, and the
/// landing there, located on the jump to 1e-13 while the wrap stops at its angle's rounding,
/// came an ulp of Θ before it: the bit landed short of the wrap, read the rock it had left
/// (δ < 0), lifted off at once and landed again, without end. A change of regime put this
/// much after its true point misses it by 1e-10 of the step's motion.
const SAME_POINT: f64 = 1e-10;

/// Whether a hit at `s` comes before the hit found so far.
///
/// Of a wrap and a break at one point the wrap comes first: the lookup then falls back a
/// spacing, and the break (the end of the own track at the front, W₀, met by a bit at W₁)
/// is no longer ahead of it. Taken first, the break ended the step and the wrap counted as
/// passed without its re-pinning: the bit read the front's height for 0.4 rad on, came to
/// rest 18 d₀ deeper than its stuck phase read, and stick and slip alternated without end
/// (κ 0.5, Ψ 1.5, Ω 1 at `--rtol 1e-9`).
fn earlier(s: f64, hit: Hit, best: Found) -> bool {
    // 2: a wrap, 1: a break, 0: an event
    let rank = |h: Hit| match h {
        Hit::Wrap { .. } => 2,
        Hit::Break { .. } => 1,
        Hit::Event(_) => 0,
    };
    match rank(hit).cmp(&rank(best.hit)) {
        std::cmp::Ordering::Greater => s < best.s + SAME_POINT,
        std::cmp::Ordering::Less => s < best.s - SAME_POINT,
        std::cmp::Ordering::Equal => s < best.s,
    }
}

/// How near (a fraction of the step's rotation) a jump of G must be to the end of a step cut
/// at a landing or lift-off where δ jumps for [`miss`] to put the end on it: the end is off
/// by the continuous extension's error, far below this.
const LEDGE_WINDOW: f64 = 1e-6;

/// How far the end of a step cut at a hit is from it, with the rate at which that distance
/// closes: (g, dg/dτ) of the hit's event function at (`t`, `y`, y′ = `f`), for a Newton
/// correction of the step's length (`None` where the hit has no smooth event function there:
/// the slip of a stuck bit; at a jump of δ, a ledge, the lookup reaching the jump is the
/// function). The bisection locates a hit on the
/// step's continuous extension, which differs from the Runge–Kutta solution cut at that point
/// by O(h⁵) (on the cubic Hermite, O(h⁴)); the end was then put on the hit by moving the state
/// there, which on a violent run cost up to 3e-7 of the energy balance at each landing.
pub(crate) fn miss(
    m: &Model,
    surface: &Surface,
    hit: Hit,
    (t0, y0): (f64, &State),
    (t, y, f): (f64, &State, &State),
) -> Option<(f64, f64)> {
    let theta = m.angle(t, y);
    // the lookup carried along the step from its start (recomputed at the end it would fall
    // back at a wrap, or read the far side of a break by rounding)
    let lookup = || {
        let theta_a = m.angle(t0, y0);
        surface.lookup_angle(theta_a) + (theta - theta_a)
    };
    match hit {
        Hit::Event(EventKind::Landing | EventKind::LiftOff) => {
            let (g, slope) = surface.under(theta)?;
            let depth = m.position(t, y) - g;
            if depth.abs() <= 1e-6 {
                return Some((depth, m.axial_speed(y) - slope * m.bit_speed(y)));
            }
            // δ jumps here: the blade meets a ledge (a wall a stick left) or passes a drop, at
            // the jump of G, whose lookup angle is the event function (located on the
            // continuous extension, the cut step ended up to 4e-11 rad short of a wall, read
            // the rock above it as 2.5 d₀ of air, and failed its next trials on the wall's
            // steep face continued, six times per such landing at the typical point)
            let l = lookup();
            let window = LEDGE_WINDOW * (theta - m.angle(t0, y0)).abs();
            let angle = surface.nearest_jump(l, window)?;
            Some((l - angle, m.bit_speed(y)))
        }
        Hit::Event(EventKind::StickStart) => Some((m.bit_speed(y), m.psi_s * f[3])),
        Hit::Event(EventKind::StickEnd) => None,
        Hit::Wrap { angle, .. } => Some((theta - angle, m.bit_speed(y))),
        Hit::Break { angle, .. } => Some((lookup() - angle, m.bit_speed(y))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::AxialBoundary;
    use crate::presets;

    #[test]
    fn at_one_point_a_wrap_comes_before_a_break_and_both_before_an_event() {
        let wrap = Hit::Wrap {
            angle: 1.0,
            forward: true,
        };
        let brk = Hit::Break {
            angle: 2.0,
            level: 0,
        };
        let event = Hit::Event(EventKind::Landing);
        let at = |s: f64, hit: Hit| Found { s, hit };
        let d = 0.1 * SAME_POINT;
        // within SAME_POINT the higher rank wins, whichever was located first
        assert!(earlier(0.5 + d, wrap, at(0.5, brk)));
        assert!(!earlier(0.5 - d, brk, at(0.5, wrap)));
        assert!(earlier(0.5 + d, brk, at(0.5, event)));
        assert!(!earlier(0.5 - d, event, at(0.5, wrap)));
        // beyond it the earlier point wins
        let far = 10.0 * SAME_POINT;
        assert!(!earlier(0.5 + far, wrap, at(0.5, brk)));
        assert!(earlier(0.5 - far, brk, at(0.5, wrap)));
        // the same kind: strictly earlier
        assert!(earlier(0.4, brk, at(0.5, brk)) && !earlier(0.5, brk, at(0.5, brk)));
    }

    #[test]
    fn a_crossing_is_located_to_its_closed_form_by_regula_falsi() {
        // φ(τ) = b τ + a τ²/2 over one step, exact in the dense output of its ends (a
        // quadratic; r = 0 leaves the cubic Hermite): the bit's angle Θ = Ωτ + ψφ reaches w
        // and its speed Ω + ψφ′ reaches 0 at the roots of a quadratic and a line
        let p = presets::paper_typical();
        let m = Model::new(&p, AxialBoundary::ImposedFeed, 0.0, 0.0);
        let surface = Surface::steady(m.spacing, 100.0, 0.0, 1.0);
        let (h, a, b) = (0.3, -5.0 * p.omega / m.psi_s, 0.2 * p.omega / m.psi_s);
        let state = |t: f64| {
            let mut y = [0.0; crate::simulate::integrator::DIM];
            (y[2], y[3]) = (b * t + 0.5 * a * t * t, b + a * t);
            y
        };
        let rate = |t: f64| {
            let mut f = [0.0; crate::simulate::integrator::DIM];
            (f[2], f[3]) = (b + a * t, a);
            f
        };
        let (y0, y1, f0, f1) = (state(0.0), state(h), rate(0.0), rate(h));
        let r = [0.0; crate::simulate::integrator::DIM];
        let dense = Dense::new((&y0, &f0), (&y1, &f1), &r, h, m.width());
        let view = StepView {
            t: 0.0,
            h,
            y0: &y0,
            f0: &f0,
            y1: &y1,
            f1: &f1,
            dense: &dense,
        };
        let reader = Reader {
            m: &m,
            heights: &Heights::new(&surface),
            view: &view,
            fixed_height: None,
        };
        let theta = |t: f64| m.angle(t, &state(t));
        // the speed Ω + ψ(b + aτ) is 0 at τ = −(Ω/ψ + b)/a
        let t_stop = -(p.omega / m.psi_s + b) / a;
        // Θ half way to the stop (Θ is symmetric about the stop: the step's end is beyond it)
        let w = theta(0.5 * t_stop);
        // Θ(τ) = w: (ψa/2)τ² + (Ω + ψb)τ − w = 0, the smaller root
        let (qa, qb) = (0.5 * m.psi_s * a, p.omega + m.psi_s * b);
        let t_w = (-qb + (qb * qb + 4.0 * qa * w).sqrt()) / (2.0 * qa);
        for (c, want) in [
            (Cond::Stopped, t_stop / h),
            (Cond::ThetaAtLeast(w), t_w / h),
        ] {
            let (lo, hi) = (0.0, 1.0);
            let at_hi = reader.probe(hi, false);
            assert!(reader.holds(c, &at_hi) && !reader.holds(c, &reader.probe(lo, false)));
            let g_lo = reader.value(c, &reader.probe(lo, false)).0;
            let s = reader.crossing(c, (lo, hi), g_lo, &at_hi);
            assert!(
                reader.holds(c, &reader.probe(s, false)),
                "{c:?}: holds at the returned end"
            );
            // to the bracket width, or to the event function's rounding over its slope
            let slope = (reader.value(c, &reader.probe(s, false)).0
                - reader.value(c, &reader.probe(s - 1e-6, false)).0)
                / 1e-6;
            let noise = reader.value(c, &at_hi).1 / slope.abs();
            assert!(
                (s - want).abs() <= CROSSING_WIDTH + 2.0 * noise,
                "{c:?}: {s} vs {want} (noise {noise:e})"
            );
        }
    }

    #[test]
    fn the_least_value_of_a_cubic_hermite_is_that_of_a_fine_sampling() {
        // random cubics, with interior minima, monotone ones and flat ones: the closed form
        // equals the least of 20 001 samples within the sampling's resolution and is never
        // above it
        let mut uniform = crate::testing::seeded_uniform(0x2545_f491_4f6c_dd1d);
        let mut next = move || uniform(-2.0, 2.0);
        let cubic = |p0: f64, m0: f64, p1: f64, m1: f64, s: f64| {
            let (s2, s3) = (s * s, s * s * s);
            (2.0 * s3 - 3.0 * s2 + 1.0) * p0
                + (s3 - 2.0 * s2 + s) * m0
                + (-2.0 * s3 + 3.0 * s2) * p1
                + (s3 - s2) * m1
        };
        let mut cases: Vec<[f64; 4]> = (0..500).map(|_| [next(), next(), next(), next()]).collect();
        cases.extend([
            [1.0, 0.0, 1.0, 0.0],
            [1.0, -3.0, 1.0, 3.0],
            [0.0, 1.0, 1.0, 1.0],
        ]);
        for [p0, m0, p1, m1] in cases {
            let sampled = (0..=20_000)
                .map(|k| cubic(p0, m0, p1, m1, f64::from(k) / 20_000.0))
                .fold(f64::INFINITY, f64::min);
            let least = hermite_min(p0, m0, p1, m1);
            // with |p0|, |m0|, |p1|, |m1| ≤ 2, |p″| ≤ 108, so the samples miss the least value
            // by at most ½·|p″|·(Δs/2)² < 4e-8
            assert!(
                least <= sampled + 1e-12 && least >= sampled - 4e-8,
                "{p0} {m0} {p1} {m1}: {least} vs {sampled}"
            );
        }
        // a dip between positive ends is found (δ from 1 to 1 with rates −3 and 3: 0.25 at ½)
        assert!((hermite_min(1.0, -3.0, 1.0, 3.0) - 0.25).abs() < 1e-15);
        assert!(!stays_positive(1.0, -3.0, 1.0, 3.0) && stays_positive(1.0, 0.0, 1.0, 0.0));
    }
}
