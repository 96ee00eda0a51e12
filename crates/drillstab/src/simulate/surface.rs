//! The bottom-hole surface as a function of the bit's cumulative angle (ERRATA §6).
//!
//! G(θ) is the axial position (in units of d₀, positive downwards) of the rock surface last cut
//! at cumulative angle θ. The blades are identical and 2π/N apart, so one blade spacing of the
//! newest cut describes the whole bottom: with the *front* Θ_max (the furthest angle the bit
//! has reached) the surface under a blade at angle Θ is G at the lookup angle
//!
//! ```text
//! ℓ(Θ) = Θ + k·2π/N ∈ [Θ_max − 2π/N, Θ_max),   k = ⌈(Θ_max − Θ)/(2π/N)⌉ − 1,
//! ```
//!
//! which is Θ − 2π/N on new ground (Θ ≥ Θ_max: the surface the previous blade left, so the
//! state-dependent delay of eqs. 7/13 never has to be solved for) and the bit's own track
//! after it has turned backwards (Θ < Θ_max, k ≥ 0). The depth of cut is δ = Z/d₀ − G(ℓ(Θ)).
//! A stuck bit (Θ′ = 0, t_n → ∞) keeps a well-defined lookup.
//!
//! Cutting replaces the surface by the blade's path (the deeper of the two, since δ > 0):
//! appended beyond the front, written over the own track below it ([`Surface::recut`]). Off
//! bottom on new ground the surface ahead is the previous blade's, copied node by node
//! ([`Surface::copy_ahead`]): a quintic restricted to a sub-interval is the quintic Hermite of
//! its end values, slopes and curvatures, so the copy is exact (no re-interpolation, no
//! overshoot), and the seams between the copies of successive steps are no breaks (unless
//! the piece at a seam fails the slope limit or curvature trust of `Quintic::new`).
//!
//! Each node holds G, dG/dθ and d²G/dθ² of the blade's path, the last from the accelerations
//! at the step's end, d²Z/dΘ² = (Z″Θ′ − Z′Θ″)/Θ′³, and G between nodes is their quintic
//! Hermite: C² across a smooth node and O(h⁶) accurate. With the cubic Hermite of values and
//! slopes alone G″ jumped at every node, by O(h²); since the lookup Θ − 2π/N of a cutting
//! step passes about one node a step, nearly every step straddled a jump of u⁗, at a local
//! error of O(h⁵) that the error estimate of Dormand–Prince 5(4) does not see in its
//! leading term: it showed as an energy residual of up to 3e-6 on violent runs (1.8e-8 with
//! every step ended at every node). Where the curvature cannot be trusted (a bit near rest,
//! d²Z/dΘ² ∝ 1/Θ′³) a segment falls back to the cubic (`CURVATURE_TRUST`).
//!
//! Nodes carry a *break level*: 0 for a jump in G or G′ (a lift-off, a landing, a stick, the
//! start of the run), L + 1 for the node cut when the lookup passed a break of level L (the
//! breaking points of a delay equation), [`SMOOTH`] otherwise. The stepper ends steps at
//! breaks up to [`LAST_LEVEL`] = 1. G enters the accelerations (δ = Z − G) and each new cut is
//! the blade's position, two integrations of them, so every pass smooths by two orders: a jump
//! of G (level 0) is a jump of u″, the node cut across it (level 1) a jump of G″ and so of
//! u⁗, the next (level 2) a jump of u⁽⁶⁾ (of u⁽⁵⁾ after a kink), which a step of a
//! fifth-order method straddles at no loss of order (its local error is O(h⁶) either way).

use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Break level of a node where G is smooth.
pub const SMOOTH: u8 = u8::MAX;

/// The highest break level a step ends at (module doc: from level 2 on a straddled break is
/// below the order of Dormand–Prince 5(4)).
pub const LAST_LEVEL: u8 = 1;

/// Relative rounding of a lookup angle: a lookup this close outside the stored nodes reads
/// the nearest one.
const ANGLE_ROUNDING: f64 = 64.0 * f64::EPSILON;

/// Relative distance within which breaks are one break (a lookup angle's rounding).
const BREAK_ROUNDING: f64 = 4.0 * f64::EPSILON;
/// Relative distance below the front still taken as on the front (rounding of Θ).
const FRONT_TOLERANCE: f64 = 1e-13;

/// Relative angle within which a new cut is a jump at the last node ([`Surface::append_cut`]).
const WALL: f64 = 1e-11;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    theta: f64,
    value: f64,
    /// dG/dθ; NaN: take the secant of the adjacent segment (the cusp where a bit at rest
    /// starts to turn).
    slope: f64,
    /// d²G/dθ²; NaN: unknown (a jump's right limit, a bit near rest), read as the curvature
    /// of the cubic Hermite of the adjacent segment (module doc).
    curvature: f64,
    level: u8,
}

/// One node of the blade's path to be written to the surface: the lookup angle θ, the depth
/// Z/d₀ there, dZ/dΘ and d²Z/dΘ² (NaN: unknown) and the break level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut {
    /// Lookup angle θ.
    pub theta: f64,
    /// Z/d₀.
    pub value: f64,
    /// dZ/dΘ (NaN: the secant).
    pub slope: f64,
    /// d²Z/dΘ² (NaN: unknown).
    pub curvature: f64,
    /// Break level ([`SMOOTH`] if none).
    pub level: u8,
}

/// A piece of what a step's lookups read (`Surface::read`), for the local error a step
/// makes on the surface (`Simulator::surface_error`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Reading {
    /// The stretch [from, to] of one quintic, on which d⁵G/dθ⁵ = `fifth`.
    Stretch { from: f64, to: f64, fifth: f64 },
    /// A smooth join at `theta`, across which d³G/dθ³ and d⁴G/dθ⁴ jump by `third` and
    /// `fourth` (right limit − left; G, G′, G″ are continuous there).
    Join { theta: f64, third: f64, fourth: f64 },
}

/// Samples (θ, G, dG/dθ, d²G/dθ²) with θ non-decreasing, two at one θ for a jump (left, then
/// right limit); quintic Hermite interpolation between them. Memory: about one blade spacing.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    nodes: Window<Node>,
    spacing: f64,
    /// How lookups are held during a step of a bit in contact (it only moves forward).
    pin: Pin,
    /// Lookups of a step are not behind this angle: the break the blade was just put on (a
    /// step ends on the far side of a break; rounding must not read it from the near side).
    floor: f64,
    /// Lookups of a step beyond this angle read the segment before it, extended: the next
    /// break ahead (a jump or kink of G), or the front for a blade re-cutting its own track
    /// (the next wrap of ℓ), so that the right-hand side is smooth within every trial step and
    /// the break is met as an event, never inside the error estimate.
    ceiling: f64,
    /// The tangent continued beyond the ceiling, found when the ceiling is set.
    tangent: Option<(f64, f64, f64)>,
    /// Where the last lookup landed: the next one is usually in the same or a neighbouring
    /// segment (stages and samples of one step), so it starts there.
    hint: Hint,
    /// The node [`Self::next_break`] last found: the ceiling set next is usually on it, and
    /// [`Self::tangent_before`] starts there.
    break_hint: Hint,
    /// The quintic of each segment, kept with the nodes (`Self::resegment`).
    segments: Segments,
}

/// The quintic of segment i (nodes i and i + 1; `None` at a jump, two nodes at one angle),
/// built when the nodes are written rather than at each read: 2.8 million quintics were built
/// over 1000 periods at the typical point, eight per accepted step, for the stages, probes
/// and quadrature points that read them. Derived from the nodes, so not part of the
/// surface's value.
#[derive(Clone, Default)]
struct Segments {
    quintics: Window<Option<Quintic>>,
    /// The wrap point W₀ of the front (`Surface::wrap_point`), read at every lookup.
    w0: f64,
}

impl PartialEq for Segments {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Segments {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} segments", self.quintics.len())
    }
}

/// Index of the segment of the last lookup: only a starting point (checked before use, so a
/// stale one costs a search, never a wrong answer); not part of the surface's value.
#[derive(Debug, Default)]
struct Hint(AtomicUsize);

impl Clone for Hint {
    fn clone(&self) -> Self {
        Self(AtomicUsize::new(self.0.load(Ordering::Relaxed)))
    }
}

impl PartialEq for Hint {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// How the lookups of one step are held ([`Surface::set_pin`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pin {
    /// By angle only.
    None,
    /// On new ground: a bit in contact starting at the front must not wobble (by rounding, or
    /// a Runge–Kutta stage that overshoots backwards) onto its own track.
    NewGround,
    /// Below the front, not behind this lookup angle (the step's start): the blade re-cuts its
    /// own track and reads the old surface ahead of it, never the path it is writing.
    From(f64),
    /// At this lookup angle, whatever the angle: a stuck bit, whose Θ = Ωτ + ψφ wobbles by an
    /// ulp or two within a piece of its stuck phase. On a jump of G at its stop (its own earlier
    /// stop there) an ulp above read the far side, 1.07 d₀ off the height its closed-form
    /// motion moves on, and the works of the energy balance, read along the piece, missed up
    /// to 0.46 per piece: 4e-4 of the balance (hook load, ν 0.95, Ψ 8.6, Ω 5.5, u(0) = 0.3).
    At(f64),
}

/// What the right-hand side reads of the surface: G(ℓ(Θ)) under a blade at Θ, as
/// [`Surface::under`] gives it.
pub(crate) trait Ground {
    /// G(ℓ(Θ)), `None` outside the stored range.
    fn height_under(&self, theta: f64) -> Option<f64>;
}

impl Ground for Surface {
    fn height_under(&self, theta: f64) -> Option<f64> {
        self.under(theta).map(|(v, _)| v)
    }
}

/// The surface read over one step (its stages, event probes and quadrature points): the same
/// values as [`Surface::under`], bit for bit, with the segment last read kept ready, since
/// nearly every read of a step falls in it (six million reads over 1000 periods at the typical
/// point, four in five in the segment of the read before). The surface cannot change while
/// this borrows it.
pub(crate) struct Heights<'a> {
    surface: &'a Surface,
    last: Cell<Option<Span<'a>>>,
}

/// A segment's lookup angles [from, to) and its quintic.
#[derive(Debug, Clone, Copy)]
struct Span<'a> {
    from: f64,
    to: f64,
    quintic: &'a Quintic,
    /// The segment's index.
    index: usize,
}

impl<'a> Heights<'a> {
    /// A reader of `surface`.
    pub(crate) fn new(surface: &'a Surface) -> Self {
        Self {
            surface,
            last: Cell::new(None),
        }
    }

    /// The surface read.
    pub(crate) fn surface(&self) -> &'a Surface {
        self.surface
    }

    /// G(ℓ(Θ)) and dG/dθ there: [`Surface::under`], bit for bit.
    pub(crate) fn under(&self, theta: f64) -> Option<(f64, f64)> {
        let s = self.surface;
        let l = s.lookup_angle(theta);
        if l >= s.ceiling {
            return s.continued_before(s.ceiling, l);
        }
        match self.span(l) {
            Some(span) => {
                let (v, d, _) = span.quintic.jet(l);
                Some((v, d))
            }
            None => s.value_and_slope(l),
        }
    }

    /// The segment at lookup angle `l` below the ceiling: the one last read if it holds `l`.
    fn span(&self, l: f64) -> Option<Span<'a>> {
        if let Some(span) = self.last.get()
            && span.from <= l
            && l < span.to
        {
            return Some(span);
        }
        // the lookups of a step move on: the next segment first (the one of `span_at`, the
        // last node at or below `l` being the next one's start)
        let next = self.last.get().and_then(|span| {
            let s = self.surface;
            let j = span.index + 1;
            let (a, b) = (s.nodes.get(j)?, s.nodes.get(j + 1)?);
            (a.theta <= l && l < b.theta)
                .then(|| s.quintic(j))
                .flatten()
                .map(|quintic| Span {
                    from: a.theta,
                    to: b.theta,
                    quintic,
                    index: j,
                })
        });
        let span = match next {
            Some(span) => span,
            None => self.surface.span_at(l)?,
        };
        self.last.set(Some(span));
        Some(span)
    }
}

impl Ground for Heights<'_> {
    fn height_under(&self, theta: f64) -> Option<f64> {
        let s = self.surface;
        let l = s.lookup_angle(theta);
        if l >= s.ceiling {
            return s.continued_before(s.ceiling, l).map(|(v, _)| v);
        }
        match self.span(l) {
            Some(span) => Some(span.quintic.value(l)),
            None => s.value_and_slope(l).map(|(v, _)| v),
        }
    }
}

fn differs(a: f64, b: f64) -> bool {
    (a - b).abs() > 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// Whether two stored jets' entries are one: both unknown (NaN), or not [`differs`].
fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || !differs(a, b)
}

impl Surface {
    /// The steady-state past G(θ) = slope·θ + value_at_front − slope·front on two blade
    /// spacings below `front` (exact for a linear function with two nodes).
    pub fn steady(spacing: f64, front: f64, value_at_front: f64, slope: f64) -> Self {
        let lo = front - 2.0 * spacing;
        let mut nodes = Window::default();
        for (theta, value) in [
            (lo, value_at_front - slope * (front - lo)),
            (front, value_at_front),
        ] {
            nodes.push_back(Node {
                theta,
                value,
                slope,
                curvature: 0.0,
                level: SMOOTH,
            });
        }
        let mut s = Self {
            nodes,
            spacing,
            pin: Pin::None,
            floor: f64::NEG_INFINITY,
            ceiling: f64::INFINITY,
            tangent: None,
            hint: Hint::default(),
            break_hint: Hint::default(),
            segments: Segments::default(),
        };
        s.resegment(0);
        s
    }

    /// Rebuild the quintics of the segments from node `from` on (the nodes before it are
    /// unchanged).
    fn resegment(&mut self, from: usize) {
        let n = self.nodes.len();
        let from = from.min(self.segments.quintics.len());
        self.segments.quintics.truncate(from);
        let steep = self.steep();
        for i in from..n.saturating_sub(1) {
            let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
            let q = (b.theta > a.theta).then(|| Quintic::new(a, b, steep));
            self.segments.quintics.push_back(q);
        }
        self.segments.w0 = self.front_wrap_point();
    }

    /// W₀ = Θ_max − ε from the nodes (kept in `Segments::w0` by [`Self::resegment`]).
    fn front_wrap_point(&self) -> f64 {
        let front = self.front();
        front - FRONT_TOLERANCE * front.abs().max(1.0)
    }

    /// The quintic of segment `i` (between nodes i and i + 1), if they are apart.
    fn quintic(&self, i: usize) -> Option<&Quintic> {
        let q = self.segments.quintics.get(i).and_then(Option::as_ref);
        debug_assert!(
            self.segments.quintics.len() + 1 == self.nodes.len().max(1)
                && q.is_none_or(|q| {
                    let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
                    q.theta_a == a.theta
                        && q.h == b.theta - a.theta
                        && q.v0 == a.value
                        && q.v1 == b.value
                }),
            "segment {i} was not rebuilt with its nodes"
        );
        q
    }

    /// Hold the lookups of the next step (see [`Pin`]).
    pub fn set_pin(&mut self, pin: Pin) {
        self.pin = pin;
    }

    /// Read the surface beyond the lookup angle `ceiling` (the next break ahead) as the
    /// segment before it continued (`None`: no ceiling). Only for a bit in contact on its way
    /// to the break; cleared when the step is booked.
    pub fn set_ceiling(&mut self, ceiling: Option<f64>) {
        self.ceiling = ceiling.unwrap_or(f64::INFINITY);
        self.tangent = ceiling.and_then(|c| self.tangent_before(c));
    }

    /// Keep the lookups of the next step at or above the lookup angle `floor` (the break the
    /// step starts on; `None`: no floor). Only for a bit in contact, which moves forward.
    /// Breaks within rounding above the floor are one break ([`Self::next_break`] counts them
    /// passed): the floor moves onto the last of them, so that lookups read the surface beyond
    /// all of them (two jumps an ulp apart, written by a landing and the next event, read
    /// from the first one's right limit gave a depth 16 d₀ off, corrected by the next step).
    /// It moves on until no node is within rounding above it, since that is what
    /// [`Self::next_break`] counts as passed from the floor: moved once, onto the third of four
    /// joins that passes over the own track had left at the window's start within 3e-13 rad,
    /// the floor left the fourth 1.7e-13 above it, passed for `next_break` but read from its
    /// near side, and the step after the wrap straddled a jump of 0.002 d₀ (7e-4 of the
    /// torsional energy lost in one step, six times in a run of the whole-domain draw).
    pub fn set_floor(&mut self, floor: Option<f64>) {
        self.floor = floor.map_or(f64::NEG_INFINITY, |mut f| {
            loop {
                let within = f + BREAK_ROUNDING * f.abs().max(1.0);
                let i = self.nodes.partition_point(|n| n.theta <= within);
                match i.checked_sub(1).map(|j| self.nodes[j].theta) {
                    Some(last) if last > f => f = last,
                    _ => return f,
                }
            }
        });
    }

    /// Whether `theta` is at (within rounding of) or beyond the front: at or above the wrap
    /// point W₀ (`wrap_point`).
    pub fn on_new_ground(&self, theta: f64) -> bool {
        theta >= self.wrap_point(0.0)
    }

    /// The j-th wrap point W_j = Θ_max − ε − j·2π/N, where ε is the rounding of the front
    /// ([`FRONT_TOLERANCE`]): ℓ(Θ) = Θ + k·2π/N for W_{k+1} ≤ Θ < W_k, and Θ ≥ W₀ is new
    /// ground (k = −1). One formula serves the lookup and the events that end steps on a
    /// wrap, so that a bit put on W_j by the stepper reads the lookup beyond it: computed
    /// apart (ℓ by a division, the event's angle by a subtraction) the two disagreed by an ulp,
    /// and a bit put on a wrap read the pass it had left, beyond the front.
    fn wrap_point(&self, j: f64) -> f64 {
        debug_assert_eq!(
            self.segments.w0.to_bits(),
            self.front_wrap_point().to_bits(),
            "W0 was not updated with the front"
        );
        self.segments.w0 - j * self.spacing
    }

    /// The k of ℓ(Θ) = Θ + k·2π/N: −1 on new ground, else the j with W_{j+1} ≤ Θ < W_j.
    fn wraps(&self, theta: f64) -> f64 {
        let w0 = self.wrap_point(0.0);
        if theta >= w0 {
            return -1.0;
        }
        let mut k = ((w0 - theta) / self.spacing).floor().max(0.0);
        // the division rounds: settle k on the wrap points themselves (a step or two; bounded,
        // since beyond 2⁵³ spacings k + 1 = k and nothing would settle)
        for _ in 0..4 {
            if theta < self.wrap_point(k + 1.0) {
                k += 1.0;
            } else if k > 0.0 && theta >= self.wrap_point(k) {
                k -= 1.0;
            } else {
                break;
            }
        }
        k
    }

    /// How many spacings ℓ(Θ) lies ahead of Θ (−1 on new ground; the k of `wrap_point`): it
    /// falls by one where a bit turning forward passes a wrap.
    pub fn wrap_count(&self, theta: f64) -> f64 {
        self.wraps(theta)
    }

    /// The slope dG/dθ beyond which a tangent is near-vertical: 100 d₀ per blade spacing.
    fn steep(&self) -> f64 {
        100.0 / self.spacing
    }

    /// Blade spacing 2π/N.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The front Θ_max: the furthest angle the bit has reached.
    pub fn front(&self) -> f64 {
        self.nodes.last().map_or(0.0, |n| n.theta)
    }

    /// Number of stored nodes (bounded on long runs).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node is stored.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The lookup angle ℓ(Θ) of the surface under a blade at `theta` (module doc).
    pub fn lookup_angle(&self, theta: f64) -> f64 {
        match self.pin {
            Pin::At(l) => return l,
            Pin::NewGround => return (theta - self.spacing).max(self.floor),
            _ => {}
        }
        // within rounding of the front the bit is on new ground (a stuck bit's angle, exact in
        // exact arithmetic, wobbles by ulps)
        let k = self.wraps(theta);
        // a trial stage of a re-cutting pass past its last wrap, W₀ at the front, reads on
        // beyond the front, where the ceiling continues the pass's surface, as past any other
        // wrap (below); read on new ground (Θ − 2π/N), the last stages of a step ending on W₀
        // met a jump of G there inside the step (0.12 d₀: 3e-4 of the axial balance in one
        // step, κ 0.5, Ψ 1.5, Ω 0.3 at τ 284)
        if let Pin::From(_) = self.pin
            && k < 0.0
            && self.ceiling.is_finite()
        {
            return theta;
        }
        if k < 0.0 {
            return (theta - self.spacing).max(self.floor);
        }
        let l = theta + k * self.spacing;
        match self.pin {
            // a trial stage past the next wrap (ℓ fell back by a spacing) reads on beyond the
            // front, where the ceiling continues the surface (`Simulator::step` puts one there
            // for a cutting step; a stuck bit has none and keeps its held lookup):
            // the right-hand side stays smooth within the step, and the wrap is met as an event
            Pin::From(from) if from - l > 0.5 * self.spacing && self.ceiling.is_finite() => {
                l + self.spacing
            }
            Pin::From(from) => l.max(from).max(self.floor),
            _ => l.max(self.floor),
        }
    }

    /// The next wrap point above `theta` (where ℓ falls back by a spacing, `wrap_point`;
    /// the front's own W₀ the last): a breaking point of the lookup. A bit at a wrap point is
    /// past it.
    pub fn next_wrap_above(&self, theta: f64) -> f64 {
        self.wrap_point(self.wraps(theta))
    }

    /// The wrap point below `theta` that a bit turning backwards passes next (ℓ grows by a
    /// spacing below it).
    pub fn next_wrap_below(&self, theta: f64) -> f64 {
        self.wrap_point(self.wraps(theta) + 1.0)
    }

    /// G(ℓ(Θ)) and dG/dθ there: the surface under a blade at `theta`. At the ceiling itself
    /// the left limit: the last stage of a step that ends on a jump of G is on its near side
    /// (read from the far side, a 30 % jump of the force in one stage cost 10 % of that
    /// step's work in the energy balance).
    pub fn under(&self, theta: f64) -> Option<(f64, f64)> {
        let l = self.lookup_angle(theta);
        if l >= self.ceiling {
            return self.continued_before(self.ceiling, l);
        }
        self.value_and_slope(l)
    }

    /// G continued beyond `at` along its tangent there (the left limit, if G jumps at `at`):
    /// smooth and bounded however far a trial stage reaches (a cubic continued from a short
    /// segment would explode). Only trial stages see it: a step that reaches the break is
    /// cut there, and the stages of the cut step stay below it.
    fn continued_before(&self, at: f64, theta: f64) -> Option<(f64, f64)> {
        debug_assert!(self.tangent.is_none_or(|(b, _, _)| b >= at));
        match self.tangent {
            Some((b, value, slope)) => Some((value + slope * (theta - b), slope)),
            None => self.value_and_slope(theta),
        }
    }

    /// The tangent (θ_b, G, dG/dθ) at the left limit of the node at `at`, which
    /// [`Self::continued_before`] continues (`None` if `at` is not inside the stored range).
    fn tangent_before(&self, at: f64) -> Option<(f64, f64, f64)> {
        let i = self.first_at_or_above(at, self.break_hint.0.load(Ordering::Relaxed));
        if i == 0 || i >= self.nodes.len() {
            return None;
        }
        let b = &self.nodes[i];
        // the slope the segment has at its end, as its quintic reads it (a NaN slope the
        // secant, a near-vertical one limited): the stored slope of a node where the bit was
        // nearly at rest (4.5e14 d₀/rad seen) continued a trial stage an ulp past the break
        // by half a d₀, and the step size fell below rounding in front of it
        let slope = if let Some(q) = self.quintic(i - 1) {
            q.jet(b.theta).1
        } else if b.slope.is_finite() {
            b.slope
        } else {
            0.0
        };
        Some((b.theta, b.value, slope))
    }

    /// Index of the first node with θ ≥ `at` (the nodes' length if none): a short walk from
    /// `guess`, a binary search if that is not near.
    fn first_at_or_above(&self, at: f64, guess: usize) -> usize {
        let n = self.nodes.len();
        let mut i = guess.min(n);
        for _ in 0..8 {
            if i < n && self.nodes[i].theta < at {
                i += 1;
            } else if i > 0 && self.nodes[i - 1].theta >= at {
                i -= 1;
            } else {
                return i;
            }
        }
        self.nodes.partition_point(|n| n.theta < at)
    }

    /// G(θ) and dG/dθ at a lookup angle (right limit at a jump); `None` outside the stored
    /// range.
    pub fn value_and_slope(&self, theta: f64) -> Option<(f64, f64)> {
        self.jet(theta).map(|(v, s, _)| (v, s))
    }

    /// G(θ), dG/dθ and d²G/dθ² at a lookup angle (right limit at a jump); `None` outside the
    /// stored range.
    fn jet(&self, theta: f64) -> Option<(f64, f64, f64)> {
        let n = self.nodes.len();
        if n == 0 {
            return None;
        }
        // a lookup angle θ + k·2π/N (k up to the turns the bit went back) carries the rounding
        // of that sum: within it of the stored range it reads the end node
        let (first, last) = (self.nodes[0].theta, self.nodes[n - 1].theta);
        let tol = ANGLE_ROUNDING * theta.abs().max(1.0);
        let theta = if theta < first && theta >= first - tol {
            first
        } else if theta > last && theta <= last + tol {
            last
        } else {
            theta
        };
        if !(theta >= first && theta <= last) {
            return None;
        }
        let lo = self.last_at_or_below(theta);
        let a = self.nodes[lo];
        let Some(&b) = self.nodes.get(lo + 1) else {
            return Some((a.value, a.slope, a.curvature));
        };
        match self.quintic(lo) {
            Some(q) => Some(q.jet(theta)),
            None => Some((b.value, b.slope, b.curvature)),
        }
    }

    /// The segment [θ_a, θ_b) of two distinct nodes that [`Self::jet`] reads at the lookup
    /// angle `theta` inside the stored range (`None` elsewhere: the end node, a jump, outside).
    fn span_at(&self, theta: f64) -> Option<Span<'_>> {
        let n = self.nodes.len();
        if n < 2 || !(theta >= self.nodes[0].theta && theta < self.nodes[n - 1].theta) {
            return None;
        }
        let lo = self.last_at_or_below(theta);
        let (a, b) = (self.nodes[lo], *self.nodes.get(lo + 1)?);
        self.quintic(lo).map(|quintic| Span {
            index: lo,
            from: a.theta,
            to: b.theta,
            quintic,
        })
    }

    /// Index of the last node with θ ≤ `theta` (0 if none): a short walk from the last
    /// lookup's segment, a binary search if that is not near.
    fn last_at_or_below(&self, theta: f64) -> usize {
        const WALK: usize = 6;
        let n = self.nodes.len();
        if n == 0 {
            return 0;
        }
        let mut i = self.hint.0.load(Ordering::Relaxed).min(n - 1);
        let found = if self.nodes[i].theta <= theta {
            let mut steps = 0;
            while i + 1 < n && self.nodes[i + 1].theta <= theta && steps < WALK {
                i += 1;
                steps += 1;
            }
            i + 1 == n || self.nodes[i + 1].theta > theta
        } else {
            let mut steps = 0;
            while i > 0 && self.nodes[i].theta > theta && steps < WALK {
                i -= 1;
                steps += 1;
            }
            self.nodes[i].theta <= theta || i == 0
        };
        if !found {
            i = self
                .nodes
                .partition_point(|n| n.theta <= theta)
                .saturating_sub(1);
        }
        self.hint.0.store(i, Ordering::Relaxed);
        i
    }

    /// What lookups passing from `from` to `to` read of the surface ([`Reading`]), in order,
    /// handed to `each`: the stretch of each quintic, and each smooth join between two (a
    /// node that no step ends at: level above [`LAST_LEVEL`]). Nothing where the surface
    /// jumps (a break, which a step ends at) or outside the stored range.
    pub(crate) fn read(&self, from: f64, to: f64, mut each: impl FnMut(Reading)) {
        let n = self.nodes.len();
        let mut j = self.last_at_or_below(from);
        while j + 1 < n && self.nodes[j].theta < to {
            let (a, b) = (&self.nodes[j], &self.nodes[j + 1]);
            if let Some(q) = self.quintic(j) {
                let (lo, hi) = (a.theta.max(from), b.theta.min(to));
                if hi > lo {
                    each(Reading::Stretch {
                        from: lo,
                        to: hi,
                        fifth: q.fifth(),
                    });
                }
                if b.theta < to
                    && b.level > LAST_LEVEL
                    && let Some(r) = self.quintic(j + 1)
                {
                    let ((l3, l4), (r3, r4)) = (q.third_and_fourth()[1], r.third_and_fourth()[0]);
                    each(Reading::Join {
                        theta: b.theta,
                        third: r3 - l3,
                        fourth: r4 - l4,
                    });
                }
            }
            j += 1;
        }
    }

    /// The first break (level < [`SMOOTH`]) at a lookup angle in (`from`, `to`], with its
    /// level.
    pub fn next_break(&self, from: f64, to: f64) -> Option<(f64, u8)> {
        // a break at `from` has been passed (the one a step was put on is held by the floor,
        // which lookups never read below, `Self::set_floor`); one above it, however near, has
        // not: the lookups at `from` read the segment before it. Counted as passed within a
        // rounding of `from` (4 ulps), a node 8.8e-14 rad ahead of a step's start, the far end
        // of a wall face stored as a segment 1.6e-13 rad long, was read across from its near
        // side at a slope of 1e11 d₀/rad, and the step over it failed its error test ten
        // times and lost 1.3e-3 of torsional energy (N 3, ν 0.79, κ 0.6, Ψ 84, Ω 0.3 from
        // u(0) = 1, a run of the whole-domain draw)
        // the first node above `from`, found from the last lookup's segment (`from` is a
        // step's lookup: a binary search here was 5 % of a run)
        let i = self.last_at_or_below(from);
        let start = i + usize::from(self.nodes.get(i).is_some_and(|n| n.theta <= from));
        let found = self.nodes[start..]
            .iter()
            .take_while(|n| n.theta <= to)
            .position(|n| n.level != SMOOTH)?;
        self.break_hint.0.store(start + found, Ordering::Relaxed);
        let n = &self.nodes[start + found];
        Some((n.theta, n.level))
    }

    /// The last break of level 0 (a jump or kink of G) at a lookup angle in (`from`, `to`], if
    /// any (the far side of a pile of them within rounding).
    pub fn last_jump_within(&self, from: f64, to: f64) -> Option<f64> {
        let mut last = None;
        let mut at = from;
        while let Some((angle, level)) = self.next_break(at, to) {
            if level == 0 {
                last = Some(angle);
            }
            at = angle;
        }
        last
    }

    /// The break of level 0 (a jump or kink of G) nearest to lookup angle `theta` within
    /// `window` of it, if any.
    pub fn nearest_jump(&self, theta: f64, window: f64) -> Option<f64> {
        let start = self.nodes.partition_point(|n| n.theta < theta - window);
        self.nodes[start..]
            .iter()
            .take_while(|n| n.theta <= theta + window)
            .filter(|n| n.level == 0)
            .map(|n| n.theta)
            .min_by(|a, b| (a - theta).abs().total_cmp(&(b - theta).abs()))
    }

    /// Cut beyond the front: the blade at `cut.theta` > front is at depth `cut.value`;
    /// `cut.slope` is dZ/dΘ of its path, limited to three times the secant of the new segment
    /// (the Fritsch–Carlson bound: no overshoot where the bit nearly stops and the slope is
    /// near-vertical; smooth paths are not touched), and `cut.curvature` d²Z/dΘ² (dropped
    /// with a limited slope).
    pub fn append_cut(&mut self, cut: Cut) {
        let (appended, changed) = self.append_cut_nodes(cut);
        self.resegment(changed.saturating_sub(1));
        if appended {
            self.mark_if_broken(self.nodes.len() - 2);
        }
    }

    /// The nodes of [`Self::append_cut`]: whether a segment was appended (to be marked once
    /// its quintic is built), and the first node written.
    fn append_cut_nodes(&mut self, cut: Cut) -> (bool, usize) {
        let Cut {
            theta,
            value,
            slope,
            curvature,
            level,
        } = cut;
        let n = self.nodes.len();
        let Some(&last) = self.nodes.last() else {
            return (false, n);
        };
        if theta <= last.theta {
            return (false, n);
        }
        let paired = n >= 2 && self.nodes[n - 2].theta == last.theta;
        // a wall: a cut within rounding-scale of the last node (a blade nearly at rest moving
        // axially, its nodes 1e-11 rad apart at tight tolerances, 10⁴ of them) is stored as a
        // jump at its angle, the last node moved forward to it (by less than WALL) as the left
        // limit; the next pass meets it as one break, not as 10⁴ breaks a rounding apart
        if theta - last.theta <= WALL * theta.abs().max(1.0) {
            let right = Node {
                theta,
                value,
                slope: f64::NAN,
                curvature: f64::NAN,
                level: 0,
            };
            if paired {
                self.nodes[n - 2].theta = theta;
                self.nodes[n - 1] = right;
                return (false, n - 2);
            }
            self.nodes[n - 1].theta = theta;
            self.nodes[n - 1].level = 0;
            self.nodes.push_back(right);
            return (false, n - 1);
        }
        let secant = (value - last.value) / (theta - last.theta);
        let bound = 3.0 * secant.abs();
        // a near-vertical tangent at the last node (the bit nearly at rest there) would bend
        // the new segment far out: the new segment leaves it with a limited slope (a kink)
        let steep = self.steep();
        let mut changed = n;
        if last.slope.is_finite() && last.slope.abs() > bound.max(steep) {
            changed = n - 1;
            let right = Node {
                slope: last.slope.clamp(-bound, bound),
                curvature: f64::NAN,
                level: 0,
                ..last
            };
            if paired {
                self.nodes[n - 1] = right;
            } else {
                self.nodes[n - 1].level = 0;
                self.nodes.push_back(right);
            }
        }
        let (slope, curvature) = limited(slope, curvature, secant, bound);
        self.nodes.push_back(Node {
            theta,
            value,
            slope,
            curvature,
            level,
        });
        (true, changed)
    }

    /// Lower the level of node `i` to what the interpolant does there: 0 if G′ differs on its
    /// two sides (a slope read limited on one side only), 1 if G″ does (a curvature read as
    /// the cubic's on a side). Such nodes are where the blade was near rest, d²Z/dΘ² ∝ 1/Θ′³
    /// and G of the next pass nearly vertical (a square-root cusp at each stop and restart);
    /// a step straddling them sees a right-hand side that its error estimate does not
    /// describe, and on violent runs each such step cost up to 7e-7 of the energy balance.
    /// Ended there like any other break, each step reads one polynomial piece.
    fn mark_if_broken(&mut self, i: usize) {
        let n = self.nodes.len();
        if i == 0 || i + 1 >= n || self.nodes[i].level == 0 {
            return;
        }
        let (p, a, b) = (self.nodes[i - 1], self.nodes[i], self.nodes[i + 1]);
        if a.theta <= p.theta || b.theta <= a.theta {
            return;
        }
        let (Some(left), Some(right)) = (self.quintic(i - 1), self.quintic(i)) else {
            return;
        };
        // both sides take the node's own slope and curvature: no break by construction
        if left.kept[1] && right.kept[0] {
            return;
        }
        let (_, sl, cl) = left.jet(a.theta);
        let (_, sr, cr) = right.jet(a.theta);
        // a difference within the rounding of the two interpolants is none: a slope read as
        // the secant carries the values' rounding over the segment, 2εG/h, a curvature read
        // as the cubic's six times that over h (both × 4). Taken for breaks, the rounding of
        // short segments (1e-3 rad at G = 10: 1e-8 in the curvature) made breaks of a smooth
        // surface, the steps cut there short segments of their own, and in a linear-limit run
        // (u ~ 1e-160, atol 1e-16) each pass bred more: 393 000 nodes and 50 million steps by
        // τ = 722, where 37 nodes describe the surface
        let g = p.value.abs().max(a.value.abs()).max(b.value.abs()).max(1.0);
        let h = (a.theta - p.theta).min(b.theta - a.theta);
        let slope_noise = 8.0 * f64::EPSILON * g / h;
        let curvature_noise = 48.0 * f64::EPSILON * g / (h * h);
        let level = if differs(sl, sr) && (sl - sr).abs() > slope_noise {
            0
        } else if differs(cl, cr) && (cl - cr).abs() > curvature_noise {
            1
        } else {
            return;
        };
        self.nodes[i].level = a.level.min(level);
    }

    /// At the front: make the surface continue from `value` with `slope` and `curvature` (a
    /// jump if it differs from the stored right limit, e.g. where a stuck bit indented or a
    /// run starts perturbed).
    pub fn set_right_limit(&mut self, value: f64, slope: f64, curvature: f64, level: u8) {
        let n0 = self.nodes.len();
        self.set_right_limit_nodes(value, slope, curvature, level);
        self.resegment(n0.saturating_sub(2));
    }

    fn set_right_limit_nodes(&mut self, value: f64, slope: f64, curvature: f64, level: u8) {
        let n = self.nodes.len();
        let Some(&last) = self.nodes.last() else {
            return;
        };
        let paired = n >= 2 && self.nodes[n - 2].theta == last.theta;
        let same_slope =
            !(slope.is_finite() && last.slope.is_finite() && differs(last.slope, slope));
        if !differs(last.value, value) && same_slope {
            self.nodes[n - 1].level = self.nodes[n - 1].level.min(level);
            return;
        }
        let node = Node {
            theta: last.theta,
            value,
            slope,
            curvature,
            level,
        };
        if paired {
            self.nodes[n - 1] = node;
        } else {
            self.nodes[n - 1].level = 0;
            self.nodes.push_back(node);
        }
    }

    /// Mark the newest node a break of `level` (a kink where the regime changed).
    pub fn mark_front(&mut self, level: u8) {
        if let Some(last) = self.nodes.last_mut() {
            last.level = last.level.min(level);
        }
    }

    /// Off bottom on new ground, from the front to `theta`: the surface ahead is the previous
    /// blade's, G(θ) = G(θ − 2π/N), copied exactly.
    pub fn copy_ahead(&mut self, theta: f64) {
        let n0 = self.nodes.len();
        self.copy_ahead_nodes(theta);
        self.resegment(n0.saturating_sub(2));
        // the seam and the nodes beside the copy's new end pieces: a piece of a segment is
        // read as the quintic of its end jets only where those pass its slope limit and
        // curvature trust ([`Quintic::new`]), so its ends may differ from the neighbours'
        for i in n0.saturating_sub(1)..self.nodes.len().saturating_sub(1) {
            self.mark_if_broken(i);
        }
    }

    fn copy_ahead_nodes(&mut self, theta: f64) {
        let front = self.front();
        if theta <= front {
            return;
        }
        let (from, to) = (front - self.spacing, theta - self.spacing);
        let (Some((v_from, s_from, c_from)), Some((v_end, s_end, c_end))) =
            (self.jet(from), self.jet(to))
        else {
            return;
        };
        // the previous blade's surface continues from the front: at a break (the bit left its
        // own cut there, e.g. lifting off after indenting while stuck), unless the front is
        // the end of the last step's copy, the same point of the same quintic (the copies of
        // one segment are that segment, exactly), which keeps the level the source has there.
        // Marked a break at every seam, each step off bottom left one (92 000 copies of them
        // over 1000 periods at the typical point), and every bit landing on the copies ended a
        // step at each and restarted its step size: 41 000 level-0 breaks met for 12 000 events
        let continues = self.nodes.last().is_some_and(|f| {
            same(f.value, v_from) && same(f.slope, s_from) && same(f.curvature, c_from)
        });
        // the nodes on `from` (their least level is the source's there) and the first after
        // them, where the copy starts; the front, a spacing on, is after them all
        let on = self.nodes.partition_point(|n| n.theta < from);
        let start = on
            + self.nodes[on..]
                .iter()
                .take_while(|n| n.theta == from)
                .count();
        let level = match self.nodes[on..start].iter().map(|n| n.level).min() {
            Some(l) if continues => l,
            None if continues => SMOOTH,
            _ => 0,
        };
        self.set_right_limit_nodes(v_from, s_from, c_from, level);
        // the copies go behind the nodes they are read from (indices before them stay)
        let end = self.nodes.len();
        for i in start..end {
            let n = self.nodes[i];
            if n.theta >= to {
                break;
            }
            self.nodes.push_back(Node {
                theta: n.theta + self.spacing,
                ..n
            });
        }
        self.nodes.push_back(Node {
            theta,
            value: v_end,
            slope: s_end,
            curvature: c_end,
            level: SMOOTH,
        });
    }

    /// Cut below the front (the bit turning forward again over its own track): the blade's
    /// path `path` (the cuts at lookup angles increasing within the window) replaces the surface between its ends; it leaves the old surface at the start
    /// and joins it at the end with jumps (the blade is below it: δ > 0). The stepper keeps the
    /// path aside while the blade moves on (it reads the old surface ahead of it, never the
    /// path it is writing) and writes it here when the pass ends.
    pub fn recut(&mut self, path: &[Cut]) {
        let Some(first) = path.first() else {
            return;
        };
        let i0 = self.nodes.partition_point(|n| n.theta < first.theta);
        let count = self.recut_nodes(path);
        self.resegment(i0.saturating_sub(1));
        for i in i0..i0 + count {
            self.mark_if_broken(i);
        }
    }

    /// The nodes of [`Self::recut`]; how many it wrote from the pass's start on (to be marked
    /// once their quintics are built).
    fn recut_nodes(&mut self, path: &[Cut]) -> usize {
        let (Some(first), Some(last)) = (path.first(), path.last()) else {
            return 0;
        };
        let (a, za, sa, ca) = (first.theta, first.value, first.slope, first.curvature);
        let (b, zb) = (last.theta, last.value);
        if b <= a {
            return 0;
        }
        let front = self.front();
        let old_a = self.jet(a);
        let old_b = if b < front { self.jet(b) } else { None };
        let i0 = self.nodes.partition_point(|n| n.theta < a);
        let i1 = self.nodes.partition_point(|n| n.theta <= b);
        let left_a = self
            .nodes
            .get(i0)
            .filter(|n| n.theta == a)
            .copied()
            .or_else(|| {
                old_a.map(|(v, s, c)| Node {
                    theta: a,
                    value: v,
                    slope: s,
                    curvature: c,
                    level: 0,
                })
            });
        self.nodes.drain(i0..i1);
        let mut new = Vec::with_capacity(path.len() + 3);
        if let Some(l) = left_a {
            new.push(Node { level: 0, ..l });
            // the path leaves the old surface with a jump, or level with it at a kink (a
            // blade landing on its own track: δ = 0 but its path's slope is its own): its
            // first node is the right limit either way. Kept only at a jump, a pass that
            // began at a landing read the old surface's slope at its start (38 where its path
            // had 100, over 1.5e-3 rad): the quintic bulged between, and the step over it,
            // copied off bottom four revolutions later, lost 4e-4 of the axial balance at an
            // error norm of 0.36 (hook load, κ 0.5, Ψ 0.5, Ω 0.3)
            if differs(l.value, za) || !same(l.slope, sa) || !same(l.curvature, ca) {
                new.push(Node {
                    theta: a,
                    value: za,
                    slope: sa,
                    curvature: ca,
                    level: 0,
                });
            }
        }
        let mut last = (a, za);
        for c in &path[1..] {
            // a cut within rounding of the last one at its height (a step of no length after
            // a wrap, 1e-13 rad on) is that node again: the secant over the ulps between is
            // rounding, and the slope limited by it (to 0) bent the next segment from the
            // path's slope to none (the step over it lost 2.3e-3 of the torsional energy, 1.4e-7
            // of the run: N 3, ν 0.28, κ 0.89, Ψ 25, Ω 0.33 under a hook load, u(0) = 0.3)
            let rounding = WALL * c.theta.abs().max(1.0);
            if c.theta <= last.0 || (c.theta - last.0 <= rounding && !differs(c.value, last.1)) {
                continue;
            }
            let secant = (c.value - last.1) / (c.theta - last.0);
            let (slope, curvature) = limited(c.slope, c.curvature, secant, 3.0 * secant.abs());
            new.push(Node {
                theta: c.theta,
                value: c.value,
                slope,
                curvature,
                level: c.level,
            });
            last = (c.theta, c.value);
        }
        if let Some(n) = new.last_mut() {
            n.level = 0;
        }
        // the old surface's right limit where the pass joins it, at a jump or level with it
        // at a kink (a lift-off on the own track), as at its start
        let (sb, cb) = new
            .last()
            .map_or((f64::NAN, f64::NAN), |n| (n.slope, n.curvature));
        if let Some((v, s, c)) = old_b
            && (differs(v, zb) || !same(s, sb) || !same(c, cb))
        {
            new.push(Node {
                theta: b,
                value: v,
                slope: s,
                curvature: c,
                level: 0,
            });
        }
        let count = new.len();
        for (k, node) in new.into_iter().enumerate() {
            self.nodes.insert(i0 + k, node);
        }
        count
    }

    /// Drop nodes no lookup can reach any more (more than a blade spacing behind the front).
    pub fn forget(&mut self) {
        // the lowest lookup is the first wrap point W₁, a rounding below Θ_max − 2π/N
        let front = self.front();
        let keep_from = self.wrap_point(1.0) - FRONT_TOLERANCE * front.abs().max(1.0);
        while self.nodes.len() > 2 && self.nodes[1].theta <= keep_from {
            self.nodes.pop_front();
            self.segments.quintics.pop_front();
        }
    }

    /// The surface in another frame: angles shifted by −`dtheta`, heights by −`dvalue`, then
    /// heights and slopes scaled by `scale` (a new depth-of-cut unit).
    pub fn shifted(&self, dtheta: f64, dvalue: f64, scale: f64) -> Surface {
        let mut s = Surface {
            nodes: self
                .nodes
                .iter()
                .map(|n| Node {
                    theta: n.theta - dtheta,
                    value: (n.value - dvalue) * scale,
                    slope: n.slope * scale,
                    curvature: n.curvature * scale,
                    level: n.level,
                })
                .collect(),
            spacing: self.spacing,
            pin: Pin::None,
            floor: f64::NEG_INFINITY,
            ceiling: f64::INFINITY,
            tangent: None,
            hint: Hint::default(),
            break_hint: Hint::default(),
            segments: Segments::default(),
        };
        s.resegment(0);
        s
    }
}

/// A slope limited to `bound` (NaN: the secant) and the curvature with it: dropped (NaN) where
/// the slope was limited, since it belongs to the unlimited tangent.
fn limited(slope: f64, curvature: f64, secant: f64, bound: f64) -> (f64, f64) {
    if !slope.is_finite() {
        (secant, f64::NAN)
    } else if slope.abs() > bound {
        (slope.clamp(-bound, bound), f64::NAN)
    } else {
        (slope, curvature)
    }
}

/// An end curvature is used while it departs from the cubic Hermite's curvature at that end
/// by at most this many times the slopes' departures from the secant, per segment length:
/// |c − c_cubic|·h ≤ K(|d₀ − s| + |d₁ − s|). On data from a smooth path the left side is
/// O(h³) and the right O(h²) (any quartic passes at K = ½, any quintic at K = 1.2), and the
/// quintic terms then bend the segment from the cubic by at most 0.07(|d₀ − s| + |d₁ − s|)h,
/// the scale of the cubic's own departure from the chord (no overshoot beyond it); a curvature
/// taken near a stop (d²Z/dΘ² ∝ 1/Θ′³) fails it and the end reads as the cubic's.
const CURVATURE_TRUST: f64 = 2.0;

/// The quintic Hermite of the segment (a, b) (beyond b: the quintic continued): the values,
/// slopes and curvatures of both ends matched, so G is C² across a node and a step that
/// straddles one sees a jump only in G‴ (module doc).
///
/// A NaN slope at an end is the secant (the cusp where a bit at rest starts to turn). An end
/// slope beyond both three times the secant and the near-vertical limit `steep` (a tangent
/// taken where the bit was nearly at rest, left at the end of a short segment by a jump, a copy
/// or a re-cut) is read at that bound, as [`Surface::append_cut`] writes it: a cubic with such
/// an end tangent would bend out by slope × length, 10⁶ d₀ and more. An end curvature that is
/// unknown (NaN), belongs to a limited slope or fails [`CURVATURE_TRUST`] is read as that of
/// the cubic Hermite of the end values and slopes, so that a segment with neither curvature is
/// exactly that cubic.
///
/// Held as its left end, length, end values and the end slopes and curvatures as read
/// (× h and × h²).
#[derive(Debug, Clone, Copy)]
struct Quintic {
    theta_a: f64,
    h: f64,
    /// 1/h: a read multiplies.
    inv_h: f64,
    v0: f64,
    v1: f64,
    /// The coefficients of G in powers of s = (θ − θ_a)/h.
    c: [f64; 6],
    /// Whether each end's stored slope and curvature are the quintic's there (neither
    /// replaced: a secant, a limited slope, a cubic's curvature).
    kept: [bool; 2],
}

impl Quintic {
    fn new(a: &Node, b: &Node, steep: f64) -> Self {
        let h = b.theta - a.theta;
        let secant = (b.value - a.value) / h;
        let bound = (3.0 * secant.abs()).max(steep);
        let end_slope = |n: &Node| {
            if !n.slope.is_finite() {
                (secant, false)
            } else if n.slope.abs() > bound {
                (n.slope.clamp(-bound, bound), false)
            } else {
                (n.slope, true)
            }
        };
        let ((d0, keep0), (d1, keep1)) = (end_slope(a), end_slope(b));
        let trust = CURVATURE_TRUST * ((d0 - secant).abs() + (d1 - secant).abs());
        let end_curvature = |n: &Node, keep: bool, cubic: f64| {
            if keep && n.curvature.is_finite() && (n.curvature - cubic).abs() * h <= trust {
                (n.curvature, true)
            } else {
                (cubic, false)
            }
        };
        let (c0, kept0) = end_curvature(a, keep0, (6.0 * secant - 4.0 * d0 - 2.0 * d1) / h);
        let (c1, kept1) = end_curvature(b, keep1, (-6.0 * secant + 2.0 * d0 + 4.0 * d1) / h);
        // the Hermite basis (values p, slopes × h q, curvatures × h² r) in powers of s:
        // p₁ = 10s³ − 15s⁴ + 6s⁵ (p₀ = 1 − p₁), q₀ = s − 6s³ + 8s⁴ − 3s⁵,
        // q₁ = −4s³ + 7s⁴ − 3s⁵, r₀ = (s² − 3s³ + 3s⁴ − s⁵)/2, r₁ = (s³ − 2s⁴ + s⁵)/2
        let (dv, hd0, hd1) = (b.value - a.value, h * d0, h * d1);
        let (hc0, hc1) = (h * h * c0, h * h * c1);
        let c = [
            a.value,
            hd0,
            0.5 * hc0,
            10.0 * dv - 6.0 * hd0 - 4.0 * hd1 - 1.5 * hc0 + 0.5 * hc1,
            -15.0 * dv + 8.0 * hd0 + 7.0 * hd1 + 1.5 * hc0 - hc1,
            6.0 * dv - 3.0 * hd0 - 3.0 * hd1 - 0.5 * hc0 + 0.5 * hc1,
        ];
        Self {
            theta_a: a.theta,
            h,
            inv_h: 1.0 / h,
            v0: a.value,
            v1: b.value,
            c,
            kept: [kept0, kept1],
        }
    }

    /// d³G/dθ³ and d⁴G/dθ⁴ at the start and at the end of the segment ([`Surface::read`]).
    fn third_and_fourth(&self) -> [(f64, f64); 2] {
        let (c, r) = (&self.c, self.inv_h);
        let (r3, r4) = (r * r * r, r * r * r * r);
        [
            (6.0 * c[3] * r3, 24.0 * c[4] * r4),
            (
                (6.0 * c[3] + 24.0 * c[4] + 60.0 * c[5]) * r3,
                (24.0 * c[4] + 120.0 * c[5]) * r4,
            ),
        ]
    }

    /// d⁵G/dθ⁵, constant on the segment ([`Surface::read`]).
    fn fifth(&self) -> f64 {
        let r = self.inv_h;
        120.0 * self.c[5] * (r * r * r * r * r)
    }

    /// G at `theta` (beyond the segment: the quintic continued).
    fn value(&self, theta: f64) -> f64 {
        let s = (theta - self.theta_a) * self.inv_h;
        let c = &self.c;
        // Estrin's scheme: three independent pairs, then s²: the read sits on each stage's
        // chain, and Horner's rule is five dependent multiply-adds
        let s2 = s * s;
        (c[0] + s * c[1]) + s2 * ((c[2] + s * c[3]) + s2 * (c[4] + s * c[5]))
    }

    /// G, dG/dθ and d²G/dθ² at `theta`.
    fn jet(&self, theta: f64) -> (f64, f64, f64) {
        let r = self.inv_h;
        let s = (theta - self.theta_a) * r;
        let c = &self.c;
        let slope =
            (c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])))) * r;
        let curvature =
            (2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))) * (r * r);
        (self.value(theta), slope, curvature)
    }
}

/// A double-ended window on a growing sequence: appended at the back, dropped from the front,
/// read as one contiguous slice (the surface's nodes and their quintics, read millions of
/// times per run by index and binary search; a `VecDeque` wraps every index). The dropped
/// front is reclaimed once it is four times as long as what is kept, so an element is moved
/// a quarter of a time on average.
#[derive(Debug, Clone)]
struct Window<T> {
    buf: Vec<T>,
    start: usize,
}

impl<T> Default for Window<T> {
    fn default() -> Self {
        Self {
            buf: Vec::new(),
            start: 0,
        }
    }
}

impl<T> FromIterator<T> for Window<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        Self {
            buf: iter.into_iter().collect(),
            start: 0,
        }
    }
}

impl<T: PartialEq> PartialEq for Window<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T> std::ops::Deref for Window<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.buf[self.start..]
    }
}

impl<T> std::ops::DerefMut for Window<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.buf[self.start..]
    }
}

impl<T> Window<T> {
    fn push_back(&mut self, value: T) {
        self.buf.push(value);
    }

    fn pop_front(&mut self) {
        if self.start < self.buf.len() {
            self.start += 1;
        }
        if self.start >= 1024 && self.start >= 4 * (self.buf.len() - self.start) {
            self.buf.drain(..self.start);
            self.start = 0;
        }
    }

    fn truncate(&mut self, len: usize) {
        self.buf.truncate(self.start + len);
    }

    #[cfg(test)]
    fn clear(&mut self) {
        self.buf.clear();
        self.start = 0;
    }

    fn insert(&mut self, index: usize, value: T) {
        self.buf.insert(self.start + index, value);
    }

    fn drain(&mut self, range: std::ops::Range<usize>) {
        self.buf
            .drain(self.start + range.start..self.start + range.end);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SP: f64 = std::f64::consts::FRAC_PI_2;

    #[test]
    fn hermite_is_exact_on_cubics_and_memory_stays_bounded() {
        let f = |t: f64| 0.3 * t * t * t - t + 2.0;
        let df = |t: f64| 0.9 * t * t - 1.0;
        let mut s = Surface::steady(SP, 0.0, f(0.0), df(0.0));
        s.nodes.clear();
        s.nodes.push_back(Node {
            theta: 0.0,
            value: f(0.0),
            slope: df(0.0),
            curvature: f64::NAN,
            level: SMOOTH,
        });
        for k in 1..=100 {
            let t = k as f64 * 0.1;
            s.append_cut(cut(t, f(t), df(t), f64::NAN));
        }
        for t in [0.05, 3.333, 7.77] {
            assert!((s.value_and_slope(t).unwrap().0 - f(t)).abs() < 1e-12);
        }
        s.forget();
        assert!(s.len() <= 20 && s.value_and_slope(9.5).is_some());
        assert!(s.value_and_slope(8.0).is_none());
    }

    #[test]
    fn a_lookup_within_rounding_outside_the_stored_range_reads_the_end_node() {
        // a lookup angle θ + k·2π/N after the bit went back k spacings carries k roundings
        let s = Surface::steady(SP, 500.0, 3.0, 0.5);
        let lo = 500.0 - 2.0 * SP;
        let below = lo - 1e-12;
        assert_eq!(s.value_and_slope(below), s.value_and_slope(lo));
        assert_eq!(s.value_and_slope(500.0 + 1e-12), s.value_and_slope(500.0));
        assert!(s.value_and_slope(lo - 1e-9).is_none());
        assert!(s.value_and_slope(500.0 + 1e-9).is_none());
    }

    #[test]
    fn lookups_from_the_last_segment_equal_a_binary_search() {
        // uneven nodes with jumps (two at one θ), queried in an order that jumps about
        let mut s = Surface::steady(SP, 0.0, 0.0, 1.0);
        let mut t = 0.0;
        for k in 1..=400u32 {
            t += 1e-3 * (1 + (k * 7919) % 13) as f64;
            let level = if k % 37 == 0 { 0 } else { SMOOTH };
            s.append_cut(Cut {
                theta: t,
                value: (t * 3.0).sin(),
                slope: 3.0 * (t * 3.0).cos(),
                curvature: f64::NAN,
                level,
            });
        }
        let (lo, hi) = (s.nodes[0].theta, s.front());
        let mut x = 0.123_f64;
        for _ in 0..5000 {
            x = (x * 997.0 + 0.377).fract();
            let q = lo + (hi - lo) * x;
            let want = s.nodes.partition_point(|n| n.theta <= q).saturating_sub(1);
            assert_eq!(s.last_at_or_below(q), want, "at {q}");
            // and a neighbour, the usual next query
            let q2 = (q + 1e-4).min(hi);
            let want2 = s.nodes.partition_point(|n| n.theta <= q2).saturating_sub(1);
            assert_eq!(s.last_at_or_below(q2), want2);
        }
    }

    #[test]
    fn a_step_reads_the_segment_before_the_next_break_continued() {
        // a kink at θ = 1 (slope 1 → −2): with the ceiling there, lookups beyond it follow the
        // tangent of the left piece; the floor holds lookups on the break's far side
        let mut s = Surface::steady(SP, 0.0, 0.0, 1.0);
        s.append_cut(Cut {
            theta: 1.0,
            value: 1.0,
            slope: 1.0,
            curvature: f64::NAN,
            level: 0,
        });
        s.append_cut(Cut {
            theta: 1.5,
            value: 0.0,
            slope: -2.0,
            curvature: f64::NAN,
            level: SMOOTH,
        });
        s.set_pin(Pin::NewGround);
        let under = |s: &Surface, l: f64| s.under(l + SP).unwrap();
        assert!((under(&s, 1.2).0 - s.value_and_slope(1.2).unwrap().0).abs() < 1e-12);
        assert!((under(&s, 1.2).0 - 1.2).abs() > 0.1);
        s.set_ceiling(Some(1.0));
        let (v, d) = under(&s, 1.2);
        assert!((v - 1.2).abs() < 1e-12 && (d - 1.0).abs() < 1e-12);
        assert!((under(&s, 0.5).0 - 0.5).abs() < 1e-12);
        s.set_ceiling(None);
        s.set_floor(Some(1.0));
        assert!((under(&s, 1.0 - 1e-13).0 - under(&s, 1.0).0).abs() < 1e-15);
        assert_eq!(s.next_break(1.0, 1.5), None);
        assert_eq!(s.next_break(0.9, 1.5), Some((1.0, 0)));
    }

    #[test]
    fn a_pass_that_leaves_the_old_surface_level_with_it_keeps_its_own_slope() {
        // G = θ − 10 below the front at 10; a pass re-cuts [9.5, 9.6] starting level with it
        // (a landing on the own track, δ = 0) along a path of slope 3: just after 9.5 the
        // surface is the path's (slope 3), not the old surface's slope 1 bent over to it
        let mut s = Surface::steady(SP, 10.0, 0.0, 1.0);
        let path = [
            cut(9.5, -0.5, 3.0, 0.0),
            cut(9.55, -0.35, 3.0, 0.0),
            cut(9.6, -0.2, 3.0, 0.0),
        ];
        s.recut(&path);
        let (v, d) = s.value_and_slope(9.5 + 1e-9).unwrap();
        assert!(
            (v - (-0.5 + 3e-9)).abs() < 1e-12 && (d - 3.0).abs() < 1e-9,
            "{v} {d}"
        );
        assert!((s.value_and_slope(9.525).unwrap().0 - (-0.425)).abs() < 1e-12);
        // the old surface up to the start, and a break there
        assert!((s.value_and_slope(9.4).unwrap().1 - 1.0).abs() < 1e-12);
        assert_eq!(s.next_break(9.4, 9.51).map(|b| b.1), Some(0));
        // and a pass that joins it level at its end (a lift-off on the own track) with a
        // slope of its own leaves the old surface's beyond: slope 1 after 9.8, not the
        // path's 2 bent over to it
        let mut s = Surface::steady(SP, 10.0, 0.0, 1.0);
        s.recut(&[cut(9.7, -0.3, 1.0, 0.0), cut(9.8, -0.2, 2.0, 0.0)]);
        let (v, d) = s.value_and_slope(9.8 + 1e-9).unwrap();
        assert!(
            (v - (-0.2 + 1e-9)).abs() < 1e-12 && (d - 1.0).abs() < 1e-9,
            "{v} {d}"
        );
    }

    #[test]
    fn the_rounding_of_short_segments_is_no_break() {
        // G = 10 + θ cut in segments of 1e-6 rad with the curvature unknown (read as the
        // cubic's): the secants carry the values' rounding, εG/h ≈ 2e-9, and the cubic's
        // curvature six times that over h, up to 1e-2 apart on the two sides of a node; a
        // straight line has no break for all that
        let mut s = Surface::steady(SP, 1.0, 11.0, 1.0);
        let h = 1e-6;
        for k in 1..=2000 {
            let theta = 1.0 + f64::from(k) * h;
            s.append_cut(Cut {
                theta,
                value: 10.0 + theta,
                slope: 1.0,
                curvature: f64::NAN,
                level: SMOOTH,
            });
        }
        assert_eq!(s.next_break(1.0 + 1.5 * h, s.front()), None);
        // a kink of 1e-6 in the slope is far above that rounding, and is one
        let theta = s.front() + h;
        s.append_cut(Cut {
            theta,
            value: 10.0 + theta,
            slope: 1.0 + 1e-6,
            curvature: f64::NAN,
            level: SMOOTH,
        });
        s.append_cut(Cut {
            theta: theta + h,
            value: 10.0 + theta + (1.0 + 1e-6) * h,
            slope: 1.0 + 1e-6,
            curvature: f64::NAN,
            level: SMOOTH,
        });
        assert!(s.next_break(1.0 + 1.5 * h, s.front()).is_some());
    }

    #[test]
    fn a_re_cutting_pass_reads_past_the_front_on_its_own_surface_continued() {
        // G = θ − 10 up to the front at 10: a trial stage of a pass re-cutting the own track
        // (pinned From, its ceiling at the front) that overshoots W₀ reads the pass's surface
        // continued, not the new ground a spacing back, which is 1·SP lower
        let mut s = Surface::steady(SP, 10.0, 0.0, 1.0);
        let past = 10.0 + 1e-6;
        s.set_pin(Pin::From(9.8));
        s.set_ceiling(Some(s.front()));
        let (v, d) = s.under(past).unwrap();
        assert!(
            (v - (past - 10.0)).abs() < 1e-12 && (d - 1.0).abs() < 1e-12,
            "{v} {d}"
        );
        s.set_ceiling(None);
        s.set_pin(Pin::NewGround);
        let (v, _) = s.under(past).unwrap();
        assert!((v - (past - SP - 10.0)).abs() < 1e-12, "{v}");
    }

    #[test]
    fn a_step_reader_reads_the_surface_bit_for_bit() {
        // a wavy path with a jump, a kink and a near-vertical tangent, read in a scattered
        // order (the kept segment hit and missed) under each pin and with a ceiling: the same
        // bits as `under`, the height alone and with its slope (the two reads sharing the
        // kept segment)
        let mut s = Surface::steady(SP, 0.0, 0.0, 0.3);
        let mut theta = 0.0;
        for k in 1..=60 {
            theta += 0.02 + 0.01 * ((k * 7) % 5) as f64;
            let value = 0.3 * theta + 0.2 * (3.0 * theta).sin();
            let slope = 0.3 + 0.6 * (3.0 * theta).cos();
            let curvature = -1.8 * (3.0 * theta).sin();
            match k {
                20 => s.set_right_limit(value + 0.5, slope, curvature, 0),
                35 => s.append_cut(Cut {
                    level: 0,
                    ..cut(theta, value, f64::NAN, f64::NAN)
                }),
                50 => s.append_cut(cut(theta, value, 1e9, curvature)),
                _ => s.append_cut(cut(theta, value, slope, curvature)),
            }
        }
        let front = s.front();
        let mut reads = 0;
        for (pin, ceiling) in [
            (Pin::NewGround, None),
            (Pin::None, None),
            (Pin::From(front - 0.7 * SP), Some(front - 0.2)),
            (Pin::None, Some(front - 0.5)),
        ] {
            s.set_pin(pin);
            s.set_ceiling(ceiling);
            let heights = Heights::new(&s);
            for k in 0..400 {
                // a stride that revisits neighbouring segments out of order
                let theta = front - 1.2 * SP + (k * 37 % 400) as f64 / 400.0 * 1.4 * SP;
                let want = s.under(theta).map(|(v, d)| (v.to_bits(), d.to_bits()));
                let got = if k % 3 == 0 {
                    heights
                        .under(theta)
                        .map(|(v, d)| (v.to_bits(), d.to_bits()))
                } else {
                    heights
                        .height_under(theta)
                        .map(|v| (v.to_bits(), want.map_or(0, |w| w.1)))
                };
                assert_eq!(got, want, "{theta}");
                reads += usize::from(want.is_some());
            }
        }
        assert!(reads > 1000, "{reads}");
    }

    #[test]
    fn lookup_maps_new_ground_and_the_own_track() {
        let s = Surface::steady(SP, 10.0, 0.0, 1.0);
        // new ground: one spacing back
        assert!((s.lookup_angle(10.0) - (10.0 - SP)).abs() < 1e-15);
        assert!((s.lookup_angle(10.3) - (10.3 - SP)).abs() < 1e-15);
        // turned backwards: its own track, mapped into [front − sp, front)
        assert!((s.lookup_angle(9.9) - 9.9).abs() < 1e-15);
        let back = 10.0 - 1.5 * SP;
        assert!((s.lookup_angle(back) - (back + SP)).abs() < 1e-12);
        // the wrap points W_j = front − ε − j·sp, ε the front's rounding
        let w = |j: f64| (10.0 - FRONT_TOLERANCE * 10.0) - j * SP;
        assert_eq!(s.next_wrap_above(9.9), w(0.0));
        assert_eq!(s.next_wrap_above(back), w(1.0));
        assert_eq!(s.next_wrap_below(9.9), w(1.0));
        // on a wrap point: past it forward, so the next one above; turning back it passes
        // this one at once
        assert_eq!(s.next_wrap_above(w(1.0)), w(0.0));
        assert_eq!(s.next_wrap_below(w(1.0)), w(1.0));
        assert_eq!(s.next_wrap_below(w(1.0).next_down()), w(2.0));
    }

    #[test]
    fn the_lookup_falls_back_exactly_at_the_wrap_points_the_events_use() {
        // fronts and spacings of long runs (Θ up to 10⁴ rad, N 1..8): at W_j the lookup has
        // fallen back, an ulp below it it has not, and either way it reads the stored spacing
        // (down to a rounding below W₁, as `forget` keeps it, up to the front); from W_j the
        // next wrap above is W_{j−1}, and turning back the bit passes W_j at once. A bit put
        // on a wrap by the stepper once read a spacing beyond the front (ℓ by a division, the
        // wrap by a subtraction, an ulp apart).
        let mut checked = 0;
        for &front in &[3.7, 98.55296952274452, 511.6204499516275, 9876.54321] {
            for n in 1..=8 {
                let sp = 2.0 * std::f64::consts::PI / f64::from(n);
                let s = Surface::steady(sp, front, 0.0, 1.0);
                // what `forget` keeps: down to a rounding below W₁ (θ + k·sp rounds)
                let rounding = FRONT_TOLERANCE * front.abs().max(1.0);
                let (lo, hi) = (s.wrap_point(1.0) - rounding, front);
                for j in 1..=6 {
                    let wj = s.wrap_point(f64::from(j));
                    let below = wj.next_down();
                    for (theta, k) in [(wj, j - 1), (below, j)] {
                        let l = s.lookup_angle(theta);
                        assert!(l >= lo && l <= hi, "front {front} N {n} j {j}: l {l}");
                        assert_eq!(s.wraps(theta), f64::from(k), "front {front} N {n} j {j}");
                    }
                    assert_eq!(s.next_wrap_above(wj), s.wrap_point(f64::from(j - 1)));
                    assert_eq!(s.next_wrap_below(wj), wj);
                    assert_eq!(s.next_wrap_below(below), s.wrap_point(f64::from(j + 1)));
                    assert_eq!(s.next_wrap_above(below), wj);
                    checked += 1;
                }
                // on new ground from W₀ on, not an ulp below it
                let w0 = s.wrap_point(0.0);
                assert!(s.on_new_ground(w0) && !s.on_new_ground(w0.next_down()));
            }
        }
        assert_eq!(checked, 4 * 8 * 6);
        // beyond 2⁵³ spacings behind the front k + 1 = k: the lookup still returns (the
        // settling loop once ran forever there, on a run perturbed by 1e300)
        let s = Surface::steady(SP, 10.0, 0.0, 1.0);
        for theta in [-1e300, -1e20, f64::NAN] {
            let _ = s.lookup_angle(theta);
            let _ = s.next_wrap_above(theta);
            let _ = s.next_wrap_below(theta);
        }
    }

    #[test]
    fn copying_ahead_is_exact_and_recutting_joins_with_a_jump() {
        // a cubic cut over one spacing, then off bottom: the copy reproduces it a spacing on
        let f = |t: f64| 0.2 * t * t * t - 0.5 * t * t + t;
        let df = |t: f64| 0.6 * t * t - t + 1.0;
        let mut s = Surface::steady(SP, 0.0, 0.0, 1.0);
        for k in 1..=10 {
            let t = k as f64 * SP / 10.0;
            s.append_cut(cut(t, f(t), df(t), f64::NAN));
        }
        s.copy_ahead(SP + 0.77);
        for t in [SP + 0.1, SP + 0.5, SP + 0.77] {
            // the copy is the stored surface a spacing back, to rounding
            let (v, d) = s.value_and_slope(t).unwrap();
            let (v0, d0) = s.value_and_slope(t - SP).unwrap();
            assert!((v - v0).abs() < 1e-14 && (d - d0).abs() < 1e-12, "at {t}");
            // which is the cubic past the first segment (that one leaves the steady past's
            // node with its curvature 0, not the cubic's −1)
            if t - SP > SP / 10.0 {
                assert!((v - f(t - SP)).abs() < 1e-14 && (d - df(t - SP)).abs() < 1e-12);
            }
        }
        // re-cut a piece of the own track 0.3 deeper: a jump back to the old surface at b
        let (a, b) = (SP + 0.2, SP + 0.4);
        let zb = f(b - SP) + 0.3;
        let path: Vec<Cut> = (0..=4)
            .map(|k| {
                let t = a + (b - a) * k as f64 / 4.0;
                Cut {
                    theta: t,
                    value: f(t - SP) + 0.3,
                    slope: df(t - SP),
                    curvature: f64::NAN,
                    level: SMOOTH,
                }
            })
            .collect();
        s.recut(&path);
        let mid = SP + 0.3;
        assert!((s.value_and_slope(mid).unwrap().0 - (f(mid - SP) + 0.3)).abs() < 1e-12);
        // right limit at b is the old surface; just before b the new path
        assert!((s.value_and_slope(b).unwrap().0 - f(b - SP)).abs() < 1e-14);
        assert!((s.value_and_slope(b - 1e-9).unwrap().0 - zb).abs() < 1e-6);
        assert!(s.next_break(a - 1e-9, b).is_some());
    }

    #[test]
    fn a_copy_in_many_steps_has_the_breaks_of_its_source_and_no_others() {
        // a smooth cut over one spacing (its curvatures given: quintic segments), one node of
        // it a break of level 1, then off bottom: copied ahead in uneven steps, one of which
        // ends exactly on the copy of that node
        let f = |t: f64| 0.3 * t.sin() + 0.1 * t * t;
        let df = |t: f64| 0.3 * t.cos() + 0.2 * t;
        let ddf = |t: f64| -0.3 * t.sin() + 0.2;
        let mut s = Surface::steady(SP, 0.0, f(0.0), df(0.0));
        let marked = 7;
        for k in 1..=12 {
            let t = k as f64 * SP / 12.0;
            let level = if k == marked { 1 } else { SMOOTH };
            s.append_cut(Cut {
                level,
                ..cut(t, f(t), df(t), ddf(t))
            });
        }
        // the lift-off: the bit's path and the surface it leaves meet at a kink
        s.mark_front(0);
        let at_marked = marked as f64 * SP / 12.0 + SP;
        for end in [
            SP + 0.05,
            SP + 0.11,
            SP + 0.4,
            at_marked,
            SP + 1.2,
            SP + 1.5,
        ] {
            s.copy_ahead(end);
        }
        for k in 1..40 {
            let t = SP + 0.0125 + k as f64 * 0.037;
            let (v, d) = s.value_and_slope(t).unwrap();
            let (v0, d0) = s.value_and_slope(t - SP).unwrap();
            assert!((v - v0).abs() < 1e-14 && (d - d0).abs() < 1e-12, "at {t}");
        }
        // the one break within the copy is the source's level-1 node, kept by the seam on it
        // (the level the source has there); the other seams are none (each was a break of
        // level 0 before)
        let (angle, level) = s.next_break(SP, SP + 1.5).expect("the copied break");
        assert!(
            (angle - at_marked).abs() < 1e-14 && level == 1,
            "{angle} {level}"
        );
        assert_eq!(s.next_break(angle, SP + 1.5), None);
        // the lift-off's own break stays where the copy starts
        assert_eq!(s.next_break(SP - 1e-9, SP).map(|b| b.1), Some(0));
    }

    #[test]
    fn a_recut_cut_within_rounding_of_the_last_at_its_height_is_that_node() {
        // a pass over the own track along G + 0.3 whose second cut is 1e-13 rad after its
        // first at the same height (a step of no length): the surface just past the start
        // has the path's slope, not the 0 the secant over the ulps between limited it to
        let g = |t: f64| 0.2 * t + 0.05 * (2.0 * t).sin();
        let dg = |t: f64| 0.2 + 0.1 * (2.0 * t).cos();
        let mut s = Surface::steady(SP, 0.0, g(0.0), dg(0.0));
        for k in 1..=40 {
            let t = k as f64 * SP / 20.0;
            s.append_cut(cut(t, g(t), dg(t), -0.2 * (2.0 * t).sin()));
        }
        let path_cut = |t: f64| Cut {
            theta: t,
            value: g(t) + 0.3,
            slope: dg(t),
            curvature: f64::NAN,
            level: SMOOTH,
        };
        let a = SP + 0.2;
        let mut path = vec![path_cut(a)];
        path.push(Cut {
            theta: a + 1e-13,
            ..path[0]
        });
        path.extend((1..=4).map(|k| path_cut(a + 0.05 * k as f64)));
        s.recut(&path);
        for x in [1e-6, 1e-3, 0.02] {
            let (v, d) = s.value_and_slope(a + x).unwrap();
            assert!((v - (g(a + x) + 0.3)).abs() < 1e-6, "value at a + {x}: {v}");
            assert!(
                (d - dg(a + x)).abs() < 2e-3,
                "slope at a + {x}: {d} vs {}",
                dg(a + x)
            );
        }
    }

    /// G, G′ and G″ of the segment (a, b) at `theta`, built afresh.
    fn segment(a: &Node, b: &Node, theta: f64, steep: f64) -> (f64, f64, f64) {
        Quintic::new(a, b, steep).jet(theta)
    }

    fn cut(theta: f64, value: f64, slope: f64, curvature: f64) -> Cut {
        Cut {
            theta,
            value,
            slope,
            curvature,
            level: SMOOTH,
        }
    }

    #[test]
    fn a_reading_gives_each_quintics_fifth_derivative_and_the_jumps_at_its_joins() {
        // nodes from the jets of a quintic f that turns at θ = 1 into f + a(θ − 1)³ + b(θ − 1)⁴
        // (C² there): the segments are the two polynomials, so d⁵G/dθ⁵ = 1.2 on every stretch,
        // d³G/dθ³ jumps by 6a and d⁴G/dθ⁴ by 24b at θ = 1, and by nothing at the other joins
        let (a, b) = (3.0, -5.0);
        let f = |t: f64| 0.01 * t.powi(5) - 0.1 * t.powi(4) + 0.2 * t.powi(3) - t + 2.0;
        let df = |t: f64| 0.05 * t.powi(4) - 0.4 * t.powi(3) + 0.6 * t * t - 1.0;
        let ddf = |t: f64| 0.2 * t.powi(3) - 1.2 * t * t + 1.2 * t;
        let jet = |t: f64| {
            let x = (t - 1.0).max(0.0);
            (
                f(t) + a * x.powi(3) + b * x.powi(4),
                df(t) + 3.0 * a * x * x + 4.0 * b * x.powi(3),
                ddf(t) + 6.0 * a * x + 12.0 * b * x * x,
            )
        };
        let mut s = Surface::steady(SP, 0.0, f(0.0), df(0.0));
        s.nodes.clear();
        let (v, d, c) = jet(0.0);
        s.nodes.push_back(Node {
            theta: 0.0,
            value: v,
            slope: d,
            curvature: c,
            level: SMOOTH,
        });
        for t in [0.15, 0.4, 0.62, 0.8, 1.0, 1.17, 1.3, 1.55, 1.8, 2.0] {
            let (v, d, c) = jet(t);
            s.append_cut(cut(t, v, d, c));
        }
        assert_eq!(s.next_break(0.0, 2.0), None);
        let mut readings = vec![];
        s.read(0.5, 1.6, |r| readings.push(r));
        let mut at = 0.5;
        let mut joins = 0;
        for r in &readings {
            match *r {
                Reading::Stretch { from, to, fifth } => {
                    assert_eq!(from, at, "stretches follow each other");
                    assert!(
                        (fifth - 1.2).abs() < 1e-6,
                        "fifth {fifth} on [{from}, {to}]"
                    );
                    at = to;
                }
                Reading::Join {
                    theta,
                    third,
                    fourth,
                } => {
                    assert_eq!(theta, at, "a join ends the stretch before it");
                    joins += 1;
                    let (j3, j4) = if theta == 1.0 {
                        (6.0 * a, 24.0 * b)
                    } else {
                        (0.0, 0.0)
                    };
                    assert!((third - j3).abs() < 1e-7, "third {third} at {theta}");
                    assert!((fourth - j4).abs() < 1e-6, "fourth {fourth} at {theta}");
                }
            }
        }
        assert_eq!(at, 1.6, "the stretches reach the end of the reading");
        assert_eq!(
            joins, 6,
            "the joins at 0.62, 0.8, 1, 1.17, 1.3 and 1.55: {readings:?}"
        );
    }

    #[test]
    fn quintic_hermite_is_exact_on_quintics_and_twice_differentiable_at_nodes() {
        // a quintic from its values, slopes and curvatures at uneven nodes: exact between
        // them, and G″ the same on both sides of each node (no break marked)
        let f = |t: f64| 0.01 * t.powi(5) - 0.1 * t.powi(4) + 0.2 * t.powi(3) - t + 2.0;
        let df = |t: f64| 0.05 * t.powi(4) - 0.4 * t.powi(3) + 0.6 * t * t - 1.0;
        let ddf = |t: f64| 0.2 * t.powi(3) - 1.2 * t * t + 1.2 * t;
        let mut s = Surface::steady(SP, 0.0, f(0.0), df(0.0));
        s.nodes.clear();
        s.nodes.push_back(Node {
            theta: 0.0,
            value: f(0.0),
            slope: df(0.0),
            curvature: ddf(0.0),
            level: SMOOTH,
        });
        let mut t = 0.0;
        for k in 1..=40 {
            t += 0.05 + 0.03 * f64::from(k % 3);
            s.append_cut(cut(t, f(t), df(t), ddf(t)));
        }
        for x in [0.013, 0.77, 1.91, 2.5, 3.0] {
            let (v, d, c) = s.jet(x).unwrap();
            assert!((v - f(x)).abs() < 1e-12, "value at {x}");
            assert!((d - df(x)).abs() < 1e-10, "slope at {x}");
            assert!((c - ddf(x)).abs() < 1e-8, "curvature at {x}");
        }
        assert_eq!(s.next_break(0.0, t), None);
        // the cubic Hermite of the same values and slopes is only O(h⁴)
        let mut cubic = s.clone();
        for n in cubic.nodes.iter_mut() {
            n.curvature = f64::NAN;
        }
        cubic.resegment(0);
        let quintic = (s.jet(1.91).unwrap().0 - f(1.91)).abs();
        let err = (cubic.jet(1.91).unwrap().0 - f(1.91)).abs();
        assert!(
            err > 100.0 * quintic && err < 1e-8,
            "cubic {err:e}, quintic {quintic:e}"
        );
    }

    #[test]
    fn an_untrusted_curvature_falls_back_to_the_cubic_and_is_a_break() {
        // a node cut near a stop (curvature far off the cubic's) reads as the cubic on that
        // side; G″ then differs across the node and it becomes a level-1 break
        let mut s = Surface::steady(SP, 0.0, 0.0, 1.0);
        s.append_cut(cut(0.1, 0.1, 1.0, 0.0));
        s.append_cut(cut(0.2, 0.2, 1.0, 1e9));
        s.append_cut(cut(0.3, 0.3, 1.0, 0.0));
        let (v, _, c) = s.jet(0.25).unwrap();
        assert!((v - 0.25).abs() < 1e-15 && c.abs() < 1e-9);
        // data G = eˣ with exact curvatures up to θ = 1.1 and none after: at 1.2 both sides
        // read a cubic's curvature, of different segments, so G″ jumps there (level 1); at
        // 1.1 it does not
        let mut s = Surface::steady(SP, 0.0, 0.0, 1.0);
        s.nodes.clear();
        let e = 1f64.exp();
        s.nodes.push_back(Node {
            theta: 1.0,
            value: e,
            slope: e,
            curvature: e,
            level: SMOOTH,
        });
        for (t, known) in [(1.1, true), (1.2, false), (1.3, false)] {
            let g = f64::exp(t);
            s.append_cut(cut(t, g, g, if known { g } else { f64::NAN }));
        }
        assert_eq!(s.next_break(1.05, 1.3), Some((1.2, 1)));
    }

    #[test]
    fn a_wall_is_stored_as_one_jump() {
        // a blade nearly at rest moving axially: cuts 1e-13 rad apart climbing 0.1 each are
        // one jump at the last angle, met as one break
        let mut s = Surface::steady(SP, 1.0, 0.0, 1.0);
        let mut theta = 1.0;
        for k in 1..=100 {
            theta += 1e-13;
            s.append_cut(cut(theta, 0.1 * f64::from(k), 1e12, f64::NAN));
        }
        assert_eq!(
            s.len(),
            3,
            "the past's first node and the jump's two limits"
        );
        assert_eq!(s.front(), theta);
        let (right, _) = s.value_and_slope(theta).unwrap();
        assert!((right - 10.0).abs() < 1e-12);
        let (left, _) = s.value_and_slope(theta - 1e-9).unwrap();
        assert!(left.abs() < 1e-8);
        assert_eq!(s.next_break(0.5, theta), Some((theta, 0)));
    }

    #[test]
    fn the_stored_quintics_are_those_of_the_nodes_after_every_kind_of_write() {
        // walls, steep tangents, jumps, copies off bottom, re-cuts below the front and
        // forgetting, in a seeded random order: every read equals the quintic built from the
        // two nodes at that moment, and the step reader's reads those of `under`
        let mut s = Surface::steady(SP, 0.0, 0.0, 1.0);
        let mut uniform = crate::testing::seeded_uniform(0x2545_f491_4f6c_dd1d);
        let mut next = move || uniform(0.0, 1.0);
        for _ in 0..3000 {
            let front = s.front();
            let g = s.jet(front).unwrap().0;
            match (next() * 6.0) as u32 {
                0 => s.append_cut(cut(front * (1.0 + 1e-12), g + 0.1, f64::NAN, f64::NAN)),
                1 => s.append_cut(cut(front + 1e-4, g + 0.3, 1e7, 1.0)),
                2 => s.set_right_limit(g + next() - 0.5, next(), f64::NAN, 0),
                3 => s.copy_ahead(front + 0.3 * next()),
                4 => {
                    let (a, b) = (front - 0.9 * SP * next(), front - 0.05 * SP * next());
                    let path = [
                        cut(a, s.jet(a).unwrap().0 + 0.2, 1.0, 0.0),
                        cut(0.5 * (a + b), s.jet(b).unwrap().0 + 0.2, 1.0, 0.0),
                        cut(b, s.jet(b).unwrap().0 + 0.1, 1.0, 0.0),
                    ];
                    s.recut(&path);
                }
                _ => {
                    let t = front + 0.05 + 0.1 * next();
                    s.append_cut(cut(t, g + (t - front) * 2.0, 2.0, 0.5));
                }
            }
            s.forget();
            let (lo, hi) = (s.nodes[0].theta, s.front());
            for _ in 0..8 {
                let q = lo + (hi - lo) * next();
                let i = s.nodes.partition_point(|n| n.theta <= q).saturating_sub(1);
                let (a, b) = (s.nodes[i], s.nodes[(i + 1).min(s.len() - 1)]);
                if b.theta > a.theta {
                    let want = segment(&a, &b, q, s.steep());
                    assert_eq!(s.jet(q), Some(want), "at {q}");
                }
            }
            // and the step reader reads what `under` reads, height and slope, bit for bit, at
            // angles over the window and a spacing beyond the front (new ground)
            let heights = Heights::new(&s);
            for _ in 0..8 {
                let theta = lo + (hi + SP - lo) * next();
                let bits = |r: Option<(f64, f64)>| r.map(|(v, d)| (v.to_bits(), d.to_bits()));
                assert_eq!(
                    bits(heights.under(theta)),
                    bits(s.under(theta)),
                    "at {theta}"
                );
            }
        }
    }

    /// A surface of slope `slope` through (`f`, `value`) with the jumps `joins` (angles
    /// relative to `f`, two nodes per jump: left then right limit) and a node a spacing on.
    fn with_joins(f: f64, value: f64, slope: f64, joins: &[(f64, f64)]) -> Surface {
        let mut s = Surface::steady(SP, f + 1.0, value, slope);
        let (lo, hi) = (s.nodes[0], s.nodes[1]);
        s.nodes.clear();
        s.nodes.push_back(lo);
        for &(d, value) in joins {
            s.nodes.push_back(Node {
                theta: f + d,
                value,
                slope,
                curvature: f64::NAN,
                level: 0,
            });
        }
        let last = joins.last().map_or(value, |j| j.1);
        s.nodes.push_back(Node {
            value: last + slope * (hi.theta - f),
            ..hi
        });
        s.resegment(0);
        s
    }

    #[test]
    fn a_break_an_ulp_ahead_of_the_lookup_is_not_passed() {
        // a wall face stored as a segment 1.6e-13 rad long, the lookup 8.8e-14 rad before its
        // far end: that end is the next break, and the lookup reads the segment before it
        let f = 113.097_591_947_601_03_f64;
        let d = 1.56e-13;
        let joins = [
            (0.0, 1.000_242_6),
            (0.0, 0.022_008),
            (d, 0.036_091),
            (d, 0.050_354),
        ];
        let s = with_joins(f, 0.05, 6.8e-3, &joins);
        let (l, end) = (f + 7e-14, f + d);
        assert!(l > f && l < end);
        assert_eq!(s.next_break(l, l + 0.5), Some((end, 0)));
        assert_eq!(s.next_break(end, end + 0.5), None);
    }

    #[test]
    fn the_floor_passes_every_join_that_next_break_counts_as_passed() {
        // four joins that passes over the own track left at the window's start within 3e-13
        // rad (the run of the whole-domain draw that lost 7e-4 of torsional energy per wrap):
        // put on the first, the floor must read beyond all of them, and no break is ahead
        let f = 227.509_815_931_059_28_f64;
        let pile = [
            (0.0, 5.536_709_9),
            (0.0, 5.536_944_4),
            (5.7e-14, 5.536_944_4),
            (5.7e-14, 5.547_124_8),
            (8.5e-14, 5.547_124_8),
            (8.5e-14, 5.574_807_0),
            (2.56e-13, 5.574_807_0),
            (2.56e-13, 5.576_755_1),
        ];
        let mut s = with_joins(f, 5.577_5, 7.7e-4, &pile);
        s.set_floor(Some(f));
        let at_floor = s.value_and_slope(s.floor).unwrap().0;
        assert!((at_floor - 5.576_755_1).abs() < 1e-9, "{at_floor}");
        assert_eq!(s.next_break(s.floor, f + 0.5), None);
    }

    #[test]
    fn at_its_ceiling_a_step_reads_the_left_limit_of_a_jump() {
        // the last stage of a step that ends on a jump of G is on its near side; the next
        // step (ceiling moved on, floor at the jump) reads the far side
        let mut s = Surface::steady(SP, 0.0, 0.0, 1.0);
        s.append_cut(cut(0.5, 0.5, 1.0, 0.0));
        s.set_right_limit(2.5, 1.0, 0.0, 0);
        s.append_cut(cut(1.0, 3.0, 1.0, 0.0));
        s.set_pin(Pin::NewGround);
        s.set_ceiling(Some(0.5));
        assert!((s.under(0.5 + SP).unwrap().0 - 0.5).abs() < 1e-15);
        s.set_ceiling(None);
        s.set_floor(Some(0.5));
        assert!((s.under(0.5 + SP).unwrap().0 - 2.5).abs() < 1e-15);
    }

    #[test]
    fn the_last_jump_of_a_pile_is_its_far_side() {
        // a smooth stretch, then four nodes within 2e-12 rad, G jumping 8.46 -> 4.88 -> 6.66
        // between them (the pile passes over the own track leave at the window's start), then
        // smooth again: the last jump within a window, not the first
        let node = |theta: f64, value: f64, level: u8| Node {
            theta,
            value,
            slope: 0.5,
            curvature: 0.0,
            level,
        };
        let (a, b) = (74.398_678_805_472_7, 74.398_678_805_474_2);
        let mut s = Surface::steady(SP, 74.0, 8.0, 0.5);
        s.nodes = [
            node(a - SP, 8.2, SMOOTH),
            node(a, 8.46, 0),
            node(b, 8.46, 0),
            node(b, 4.88, 0),
            node(b, 6.66, 0),
            node(b + 0.1, 6.71, SMOOTH),
        ]
        .into_iter()
        .collect();
        s.resegment(0);
        let l = b - 3e-15;
        let tol = 64.0 * f64::EPSILON * l;
        assert!(b - l < tol, "the pile is within rounding of the lookup");
        // the first break of the window is below the lookup, the last beyond it
        assert_eq!(s.next_break(l - 2.0 * tol, l + tol), Some((a, 0)));
        assert_eq!(s.last_jump_within(l - 2.0 * tol, l + tol), Some(b));
        assert_eq!(s.last_jump_within(b, b + 0.05), None);
        // read past it, G is the pile's far side
        assert!((s.jet(b).unwrap().0 - 6.66).abs() < 1e-12);
    }
}
