//! Characteristic roots of a linear delay system: located by a spectral discretisation
//! ([`chebyshev`]), polished by Newton on the scalar characteristic function ([`newton`]),
//! and checked against an independent count by the argument principle ([`counting`]).
//!
//! The pipeline of [`compute_spectrum`]:
//!
//! 1. choose a floor σ (the user's, or an automatic one low enough to hold
//!    [`SpectrumConfig::max_roots`] roots) and bound the frequencies of roots right of it by
//!    [`CharacteristicFunction::tail_frequency`];
//! 2. size the collocation from that bound and the delay (ERRATA §8: M ≳ |λ|τ/2), compute the
//!    eigenvalues (one real eigenproblem, or frequency-shifted complex windows when one
//!    problem would be too large), and Newton-polish every eigenvalue right of the floor;
//! 3. count the roots right of the floor by the argument principle; if the polished roots fall
//!    short, grow the collocation and repeat;
//! 4. the verdict compares the polished roots right of 0 with the argument-principle count on
//!    the imaginary axis; a disagreement, a failed count, or a rightmost real part within
//!    [`SpectrumConfig::marginal_tolerance`] of zero gives [`Verdict::Marginal`].
//!
//! Limits ([`crate::budget`]), checked before any count: the long-delay estimate of the roots
//! near or right of each counting line ([`CharacteristicFunction::long_delay_estimate`]) must
//! not exceed [`MAX_COUNTED_ROOTS`], or the call is refused with [`Error::TooLarge`] naming
//! what makes them many (the floor; the delay `tau`; for the drill string `omega` or `nu`).
//! More than [`MAX_LISTED_ROOTS`] counted roots are counted but not listed. When the count at
//! 0 is out of reach but a floor above 0 is not, the roots right of that floor are answered
//! and the verdict rests on them. [`SpectrumConfig::budget`] cancels the work.

pub mod chebyshev;
pub mod counting;
pub mod newton;

use crate::budget::{Budget, MAX_COUNTED_ROOTS, MAX_LISTED_ROOTS};
use crate::characteristic::{CharacteristicFunction, DrillStringCharacteristic, Mode};
use crate::error::{Error, Result};
use crate::linear_model::{LinearDelaySystem, drill_string_system};
use crate::params::DimensionlessParams;
pub use counting::{RootCount, WORK_MARGIN, count_roots_right_of, count_roots_right_of_within};
use num_complex::Complex64;
use serde::Serialize;

/// Tuning of [`compute_spectrum`]. Pub fields; [`Default`] holds the recommended values.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumConfig {
    /// Report every root with Re λ > this floor. `None`: an automatic floor (at 0 or below),
    /// low enough that at least `max_roots` roots lie right of it, but not below −1.
    pub min_real_part: Option<f64>,
    /// With an automatic floor: the number of rightmost roots wanted (default 12).
    pub max_roots: usize,
    /// Smallest number of collocation nodes (default 16).
    pub min_collocation: usize,
    /// Largest number of nodes in one eigenproblem (default 64); larger problems are split
    /// into frequency windows.
    pub max_collocation: usize,
    /// Nodes per frequency window (default 48).
    pub window_collocation: usize,
    /// Accepted relative residual |D(λ)|/scale of a polished root (default 1e-12).
    pub root_tolerance: f64,
    /// Newton iterations per root (default 60).
    pub max_newton_iterations: usize,
    /// |Re λ| below which the rightmost root counts as on the imaginary axis (default 1e-9):
    /// the numerical uncertainty of a polished root's real part, not a safety margin.
    pub marginal_tolerance: f64,
    /// Most refinement rounds (growing the collocation) before giving up (default 6).
    pub max_rounds: usize,
    /// Cancellation and progress (default: unlimited).
    pub budget: Budget,
}

impl Default for SpectrumConfig {
    fn default() -> Self {
        Self {
            min_real_part: None,
            max_roots: 12,
            min_collocation: 16,
            max_collocation: 64,
            window_collocation: 48,
            root_tolerance: 1e-12,
            max_newton_iterations: 60,
            marginal_tolerance: 1e-9,
            max_rounds: 6,
            budget: Budget::unlimited(),
        }
    }
}

/// One characteristic root.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Root {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Relative residual |D(λ)|/scale after Newton.
    pub residual: f64,
    /// Newton iterations used.
    pub newton_iterations: usize,
    /// 1, or 2 when D′(λ) also nearly vanishes (a hint, not a proof).
    pub multiplicity: usize,
    /// Mode label (drill string only).
    pub mode: Mode,
    /// Share of the root's motion in the axial factor (drill string only), see
    /// [`CharacteristicFunction::mode`].
    pub axial_fraction: Option<f64>,
}

impl Root {
    /// λ as a complex number.
    pub fn lambda(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
}

/// Stability of the steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// All roots have Re λ < 0 (the drift root aside).
    Stable,
    /// At least one root has Re λ > 0.
    Unstable,
    /// On the boundary within the numerical uncertainty, or the two methods disagree.
    Marginal,
}

impl Verdict {
    /// The label used in tables and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Unstable => "unstable",
            Verdict::Marginal => "marginal",
        }
    }
}

/// The rightmost characteristic roots, the verdict and how they were obtained.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrum {
    /// Roots with Re λ > `floor`, by decreasing real part, conjugates both listed.
    pub roots: Vec<Root>,
    /// The floor: the list holds every root right of it (when `complete`).
    pub floor: f64,
    /// Whether the roots right of the floor match the argument-principle count there.
    pub complete: bool,
    /// Roots right of the floor according to the argument principle.
    pub count_right_of_floor: Option<usize>,
    /// The verdict.
    pub verdict: Verdict,
    /// The largest real part of a root (drift root excluded); `NaN` if no root was found.
    pub spectral_abscissa: f64,
    /// Roots with Re λ > 0 by the argument principle (`None` if the count failed).
    pub unstable_count: Option<usize>,
    /// Roots with Re λ > 0 among the polished roots (`None` if the floor was above 0).
    pub spectral_unstable_count: Option<usize>,
    /// Whether the drift root λ = 0 (κ = 0, ERRATA §5) was found and set aside.
    pub drift_root_removed: bool,
    /// Collocation nodes in the last (largest) eigenproblem.
    pub collocation_nodes: usize,
    /// Frequency windows used (1: a single real eigenproblem).
    pub windows: usize,
    /// Why the verdict is marginal or the list incomplete.
    pub notes: Vec<String>,
}

/// Rightmost roots and verdict of the drill string at `params` (ERRATA §1 model).
///
/// A point whose roots are too many to count is refused with [`Error::TooLarge`] naming
/// `omega` (a long delay 2π/(NΩ)) or `nu` (axial roots near 1/ν), with the value to use.
pub fn drill_string_spectrum(
    params: &DimensionlessParams,
    config: &SpectrumConfig,
) -> Result<Spectrum> {
    let sys = drill_string_system(params)?;
    let cf = DrillStringCharacteristic::new(params)?;
    match compute_spectrum(&sys, &cf, config) {
        Err(Error::TooLarge {
            name,
            estimate,
            limit,
            ..
        }) if name == "tau" => Err(too_many_at_point(params, estimate, limit)),
        other => other,
    }
}

/// Whether the count right of 0 at the drill-string point `params` is within
/// [`MAX_COUNTED_ROOTS`] (the refusal of [`drill_string_spectrum`] otherwise), without
/// counting. Charts and lines check their corners and ends with it before they start.
pub fn check_count_work(params: &DimensionlessParams) -> Result<()> {
    let cf = DrillStringCharacteristic::new(params)?;
    match count_within_limit(&cf, 0.0) {
        Ok(_) => Ok(()),
        Err(work) => Err(too_many_at_point(params, work, MAX_COUNTED_ROOTS)),
    }
}

/// The refusal of a point with too many roots near the imaginary axis, naming the parameter
/// that makes them many: ν when the axial band near 1/ν is to blame (the point with ν = 0.1
/// would be countable), else Ω (the delay). The estimate grows like 1/ν, resp. 1/Ω.
fn too_many_at_point(p: &DimensionlessParams, estimate: f64, limit: f64) -> Error {
    let with_nu = DimensionlessParams { nu: 0.1, ..*p };
    let nu_to_blame = p.nu < 0.1
        && DrillStringCharacteristic::new(&with_nu)
            .is_ok_and(|cf| cf.long_delay_estimate(0.0, WORK_MARGIN) <= limit);
    let amount = format!(
        "an estimated {} roots lie near or right of Re λ = 0 (long-delay estimate), more than the {limit:.0} one count can handle",
        format_count(estimate)
    );
    let factor = (2.0 * estimate / limit).min(1e300);
    if nu_to_blame {
        Error::TooLarge {
            name: "nu".into(),
            value: p.nu,
            estimate,
            limit,
            reason: format!(
                "the axial roots near 1/nu = {:.3e} are too many to count: {amount}; use nu >= about {:.1e}",
                1.0 / p.nu,
                (p.nu * factor).min(0.1)
            ),
        }
    } else {
        Error::TooLarge {
            name: "omega".into(),
            value: p.omega,
            estimate,
            limit,
            reason: format!(
                "the delay 2π/(N·omega) = {:.3e} makes the roots too many to count: {amount}; use omega >= about {:.1e}",
                p.delay(),
                p.omega * factor
            ),
        }
    }
}

/// A count for a message: `1.234e5`, or words when it is not finite.
pub(crate) fn format_count(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3e}")
    } else {
        "more than 1e308".into()
    }
}

/// Rightmost roots and verdict of a general linear delay system.
pub fn system_spectrum(sys: &LinearDelaySystem, config: &SpectrumConfig) -> Result<Spectrum> {
    compute_spectrum(sys, sys, config)
}

/// The lowest floor σ ≥ `from` whose long-delay work estimate is at most `target` roots
/// (bisection; the estimate decreases with σ). `None` when none up to 1e12 is.
fn floor_for(cf: &dyn CharacteristicFunction, from: f64, target: f64, margin: f64) -> Option<f64> {
    let work = |s: f64| cf.long_delay_estimate(s, margin);
    if work(from) <= target {
        return Some(from);
    }
    let (mut lo, mut hi) = (from, from.max(0.0) + 1.0 / cf.delay().max(1e-300));
    while work(hi) > target {
        lo = hi;
        hi = 2.0 * hi.abs().max(1e-300) + 1.0;
        if hi > 1e12 {
            return None;
        }
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if work(mid) <= target {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-4 * hi.abs().max(1.0 / cf.delay()) {
            break;
        }
    }
    Some(hi)
}

/// Whether a count on Re λ = σ is within [`MAX_COUNTED_ROOTS`]: the estimate, or the refusal.
fn count_within_limit(
    cf: &dyn CharacteristicFunction,
    sigma: f64,
) -> std::result::Result<f64, f64> {
    let work = cf.long_delay_estimate(sigma, WORK_MARGIN);
    if work <= MAX_COUNTED_ROOTS {
        Ok(work)
    } else {
        Err(work)
    }
}

/// The cancellation of a count is passed on; any other failure is kept for the notes.
fn keep_unless_cancelled(r: Result<RootCount>) -> Result<Result<RootCount>> {
    match r {
        Err(Error::Cancelled) => Err(Error::Cancelled),
        other => Ok(other),
    }
}

/// The expert entry point: collocation of `sys`, polishing and counting on `cf`, which must
/// be the characteristic function of `sys` (up to a constant factor).
pub fn compute_spectrum(
    sys: &LinearDelaySystem,
    cf: &dyn CharacteristicFunction,
    config: &SpectrumConfig,
) -> Result<Spectrum> {
    validate_config(config)?;
    let budget = &config.budget;
    let mut notes = Vec::new();
    // Limits first, before any count (crate::budget).
    if let Some(f) = config.min_real_part
        && let Err(work) = count_within_limit(cf, f)
    {
        let hint = floor_for(cf, f, MAX_LISTED_ROOTS as f64, WORK_MARGIN).map_or(String::new(), |s| {
            format!(
                "; use a floor >= {s:.3e} (about {MAX_LISTED_ROOTS} roots near or right of it) or the automatic floor"
            )
        });
        return Err(Error::TooLarge {
            name: "floor".into(),
            value: f,
            estimate: work,
            limit: MAX_COUNTED_ROOTS,
            reason: format!(
                "an estimated {} roots lie near or right of Re λ = {} (long-delay estimate), more than the {MAX_COUNTED_ROOTS:.0} one count can handle{hint}",
                format_count(work),
                crate::error::show(&f)
            ),
        });
    }
    let zero = match count_within_limit(cf, 0.0) {
        Ok(_) => keep_unless_cancelled(counting::count_roots_right_of_within(cf, 0.0, budget))?,
        // A floor above 0 can still be answered: the verdict then rests on its roots.
        Err(work) if config.min_real_part.is_some_and(|f| f > 0.0) => Err(Error::TooLarge {
            name: "tau".into(),
            value: cf.delay(),
            estimate: work,
            limit: MAX_COUNTED_ROOTS,
            reason: format!(
                "the count right of 0 was not attempted: an estimated {} roots lie near or right of Re λ = 0",
                format_count(work)
            ),
        }),
        Err(work) => {
            return Err(Error::TooLarge {
                name: "tau".into(),
                value: cf.delay(),
                estimate: work,
                limit: MAX_COUNTED_ROOTS,
                reason: format!(
                    "the delay makes the roots too many to count: an estimated {} roots lie near or right of Re λ = 0 (long-delay estimate), more than the {MAX_COUNTED_ROOTS:.0} one count can handle; use a shorter delay or a floor above 0",
                    format_count(work)
                ),
            });
        }
    };
    let (floor, known) = match config.min_real_part {
        Some(f) => (f, None),
        None => automatic_floor(
            cf,
            zero.as_ref().ok().map(|c| c.count),
            config.max_roots,
            budget,
        )?,
    };
    let bound = cf.abscissa_bound();
    let (c, floor) = match &zero {
        Ok(z) if floor == 0.0 => (Ok(*z), 0.0),
        // the search counted this line already
        _ if known.is_some() => (Ok(known.expect("known")), floor),
        // Far right: no root there, by a bound on |λ| (no count needed).
        _ if floor >= bound => {
            notes.push(format!(
                "no root lies right of Re = {floor:.3e}: every root right of 0 has |λ| < {bound:.3e} (a bound from the coefficients)"
            ));
            (
                Ok(RootCount {
                    count: 0,
                    sigma: floor,
                    closest_approach: f64::INFINITY,
                    evaluations: 0,
                }),
                floor,
            )
        }
        _ => count_with_nudge(cf, floor, budget)?,
    };
    let count_floor = c.ok().map(|c| c.count);
    let reach = cf.tail_frequency(floor);
    let found = match count_floor {
        Some(n) if n > MAX_LISTED_ROOTS => {
            notes.push(format!(
                "{n} roots lie right of Re = {floor:.3e}, more than the {MAX_LISTED_ROOTS} that are listed: raise the floor to list them"
            ));
            Located::empty()
        }
        // Nothing right of the floor (a proof by the argument principle): nothing to locate.
        Some(0) => Located {
            complete: true,
            ..Located::empty()
        },
        _ => locate(sys, cf, config, floor, reach, count_floor)?,
    };
    let (roots, complete, last_nodes, windows) =
        (found.roots, found.complete, found.nodes, found.windows);
    notes.extend(found.notes);
    if !complete {
        notes.push(format!(
            "only {} roots located right of Re = {floor:.3e}, the argument principle counts {}",
            roots.len(),
            count_floor.map_or("?".to_string(), |c| c.to_string())
        ));
    }
    let drift_root_removed = cf.has_drift_root();
    let spectral_abscissa = roots.first().map_or(f64::NAN, |r| r.re);
    let unstable_count = zero.as_ref().ok().map(|c| c.count);
    if let Err(e) = &zero {
        notes.push(match e {
            Error::TooLarge { reason, .. } => reason.clone(),
            e => e.to_string(),
        });
    }
    let spectral_unstable_count = (floor <= 0.0 && complete).then(|| {
        roots
            .iter()
            .filter(|r| r.re > 0.0)
            .map(|r| r.multiplicity)
            .sum()
    });
    let listed: usize = roots.iter().map(|r| r.multiplicity).sum();
    let verdict = if spectral_abscissa.abs() <= config.marginal_tolerance {
        notes.push(format!(
            "rightmost root has |Re| = {:.2e} <= {:.0e}: on the stability boundary",
            spectral_abscissa.abs(),
            config.marginal_tolerance
        ));
        Verdict::Marginal
    } else if let Some(n0) = unstable_count {
        match spectral_unstable_count {
            Some(ns) if ns != n0 => {
                notes.push(format!(
                    "methods disagree: {ns} polished roots right of 0, argument principle counts {n0}"
                ));
                Verdict::Marginal
            }
            _ if n0 > 0 && spectral_abscissa > 0.0 => Verdict::Unstable,
            _ if n0 == 0 && spectral_abscissa < 0.0 => Verdict::Stable,
            _ if n0 == 0 && spectral_abscissa.is_nan() => Verdict::Stable,
            // A floor above 0 with no root right of it: both methods agree that none lies
            // there, and the count right of 0 decides.
            _ if n0 > 0 && floor > 0.0 && complete && listed <= n0 => {
                notes.push(format!(
                    "no root lies right of the floor {floor:.3e} (argument principle); the verdict rests on the {n0} roots counted right of 0"
                ));
                Verdict::Unstable
            }
            _ => {
                notes.push(if spectral_abscissa.is_nan() {
                    format!("methods disagree: no root located, count right of 0 = {n0}")
                } else {
                    format!(
                        "methods disagree: rightmost root Re = {spectral_abscissa:.3e}, count right of 0 = {n0}"
                    )
                });
                Verdict::Marginal
            }
        }
    } else if floor > 0.0 && complete && spectral_abscissa > 0.0 {
        // Polished roots right of a floor above 0, matching the count there.
        Verdict::Unstable
    } else {
        Verdict::Marginal
    };
    Ok(Spectrum {
        roots,
        floor,
        complete,
        count_right_of_floor: count_floor,
        verdict,
        spectral_abscissa,
        unstable_count,
        spectral_unstable_count,
        drift_root_removed,
        collocation_nodes: last_nodes,
        windows,
        notes,
    })
}

fn validate_config(c: &SpectrumConfig) -> Result<()> {
    if let Some(f) = c.min_real_part
        && !f.is_finite()
    {
        return Err(Error::invalid("min_real_part", f, "finite"));
    }
    if c.min_collocation < 4 || c.max_collocation < c.min_collocation || c.window_collocation < 8 {
        return Err(Error::invalid(
            "collocation",
            c.min_collocation as f64,
            "4 <= min_collocation <= max_collocation and window_collocation >= 8",
        ));
    }
    if !(c.root_tolerance > 0.0 && c.root_tolerance < 1.0) {
        return Err(Error::invalid(
            "root_tolerance",
            c.root_tolerance,
            "in (0, 1)",
        ));
    }
    Ok(())
}

/// A floor σ with between `want` and 3·`want` roots right of it where possible: above 0 when
/// there are many unstable roots, down to −1 when there are few. Monotone search on the
/// argument-principle count.
fn automatic_floor(
    cf: &dyn CharacteristicFunction,
    n0: Option<usize>,
    want: usize,
    budget: &Budget,
) -> Result<(f64, Option<RootCount>)> {
    let found = automatic_floor_search(cf, n0, want, budget);
    budget.check()?;
    Ok(found)
}

/// [`automatic_floor`]'s search; a cancelled count reads as a failed one (the caller checks).
fn automatic_floor_search(
    cf: &dyn CharacteristicFunction,
    n0: Option<usize>,
    want: usize,
    budget: &Budget,
) -> (f64, Option<RootCount>) {
    let counted = std::cell::RefCell::new(Vec::new());
    let floor = floor_search(cf, n0, want, budget, &counted);
    let known = counted
        .into_inner()
        .into_iter()
        .find(|c: &RootCount| c.sigma == floor);
    (floor, known)
}

/// [`automatic_floor_search`]'s search; every successful count is kept in `counted`.
fn floor_search(
    cf: &dyn CharacteristicFunction,
    n0: Option<usize>,
    want: usize,
    budget: &Budget,
    counted: &std::cell::RefCell<Vec<RootCount>>,
) -> f64 {
    let tau = cf.delay();
    let Some(n0) = n0 else {
        return -(0.5f64).min(2.0 / tau);
    };
    // Lines are counted only where the estimates allow: far more roots than wanted reads as
    // "many" (the search moves right); a count over the limit, or once the search has spent
    // its work allowance, as "dear" (the search stops at the best line counted so far).
    let most = (AUTO_FLOOR_WORK * want as f64).max(1000.0);
    let spent = std::cell::Cell::new(0.0);
    let best = std::cell::Cell::new(None::<f64>);
    let count = |s: f64| {
        if cf.long_delay_estimate(s, 1.0) > most {
            return Trial::Many;
        }
        let work = cf.long_delay_estimate(s, WORK_MARGIN);
        if work > MAX_COUNTED_ROOTS || spent.get() > AUTO_FLOOR_COUNT_WORK {
            return Trial::Dear;
        }
        spent.set(spent.get() + work);
        match counting::count_roots_right_of_within(cf, s, budget) {
            Ok(c) => {
                if c.count >= want {
                    best.set(Some(s));
                }
                counted.borrow_mut().push(c);
                Trial::Count(c.count)
            }
            Err(_) => Trial::Failed,
        }
    };
    // Stopped early: the rightmost line counted with at least `want` roots right of it.
    let stop = |fallback: f64| best.get().unwrap_or(fallback);
    let good = |c: usize| c >= want && c <= 3 * want;
    // Bracket: lo has at least `want` roots right of it (or many), hi fewer (counted).
    let (mut lo, mut hi);
    if n0 >= want {
        if good(n0) {
            return 0.0;
        }
        lo = 0.0;
        let mut s = 0.5 / tau;
        loop {
            match count(s) {
                Trial::Count(c) if c >= want => {
                    if good(c) {
                        return s;
                    }
                    lo = s;
                    s *= 2.0;
                }
                Trial::Many => {
                    lo = s;
                    s *= 2.0;
                }
                Trial::Dear => return stop(0.0),
                Trial::Count(_) => {
                    hi = s;
                    break;
                }
                Trial::Failed => s *= 1.01,
            }
            if s > 1e6 {
                return lo;
            }
        }
    } else {
        hi = 0.0;
        let mut s = -(0.5 / tau).min(0.05);
        loop {
            match count(s) {
                Trial::Count(c) if c >= want => {
                    if good(c) {
                        return s;
                    }
                    lo = s;
                    break;
                }
                Trial::Many => {
                    lo = s;
                    break;
                }
                Trial::Dear => return stop(hi),
                Trial::Count(_) => hi = s,
                Trial::Failed => {}
            }
            if s <= -1.0 {
                return -1.0;
            }
            s = (2.0 * s).max(-1.0);
        }
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        match count(mid) {
            Trial::Count(c) if c >= want => {
                lo = mid;
                if good(c) {
                    break;
                }
            }
            Trial::Many => lo = mid,
            Trial::Dear => return stop(lo),
            Trial::Count(_) => hi = mid,
            Trial::Failed => lo = mid - 1e-6 * (hi - lo),
        }
    }
    lo
}

/// One trial line of the automatic floor search.
enum Trial {
    Count(usize),
    Many,
    Dear,
    Failed,
}

/// Count right of `sigma`; if a root sits on that line, move the line left a little.
fn count_with_nudge(
    cf: &dyn CharacteristicFunction,
    sigma: f64,
    budget: &Budget,
) -> Result<(Result<RootCount>, f64)> {
    let mut s = sigma;
    let mut k = 1.0;
    loop {
        match keep_unless_cancelled(counting::count_roots_right_of_within(cf, s, budget))? {
            // a small step left, on the scale of the roots' spacing in real part (1/τ at
            // long delays) so that the line stays near the floor asked for
            Err(_) if k < 4.0 => s -= k * (1e-3 * s.abs().max(1e-3)).min(0.01 / cf.delay()),
            result => return Ok((result, s)),
        }
        k += 1.0;
    }
}

struct Located {
    roots: Vec<Root>,
    complete: bool,
    nodes: usize,
    windows: usize,
    notes: Vec<String>,
}

impl Located {
    fn empty() -> Self {
        Self {
            roots: Vec::new(),
            complete: false,
            nodes: 0,
            windows: 0,
            notes: Vec::new(),
        }
    }
}

/// Most frequency windows (eigenproblems of 48 nodes, about 2 ms each) that one call of
/// [`compute_spectrum`] may use to locate roots, over all its rounds.
pub const MAX_WINDOWS: usize = 2000;

/// The automatic floor counts only on lines whose long-delay estimate of the roots right of
/// them is at most this many times the number wanted (at least 1000)...
const AUTO_FLOOR_WORK: f64 = 50.0;

/// ... and it stops once its counts' work estimates add up to this.
const AUTO_FLOOR_COUNT_WORK: f64 = 10.0 * MAX_COUNTED_ROOTS;

/// Locate all roots with Re λ > floor and |Im λ| ≤ reach, growing the collocation until they
/// match `expected` (the argument-principle count), or rounds run out.
fn locate(
    sys: &LinearDelaySystem,
    cf: &dyn CharacteristicFunction,
    config: &SpectrumConfig,
    floor: f64,
    reach: f64,
    expected: Option<usize>,
) -> Result<Located> {
    let tau = sys.tau();
    let mut resolution = 1.0;
    let mut screened = true;
    let mut best: Option<Located> = None;
    let mut used = 0usize;
    for _ in 0..config.max_rounds {
        let intervals = if screened {
            cf.candidate_frequencies(floor, reach)
        } else {
            vec![(0.0, reach)]
        };
        let top = intervals.last().map_or(0.0, |i| i.1.min(reach));
        // Nodes to resolve |λ| up to `top` (ERRATA §8: M ≳ |λ|τ/2), plus the real extent.
        let extent = 0.5 * floor.abs() * tau;
        let single = (resolution * (0.5 * top * tau + extent) + 12.0).ceil() as usize;
        let (seeds, nodes, windows) = if intervals.is_empty() {
            (Vec::new(), 0, 0)
        } else if single <= config.max_collocation {
            let m = single.max(config.min_collocation);
            (chebyshev::collocation_eigenvalues(sys, m, 0.0)?, m, 1)
        } else {
            let m = config.window_collocation;
            // Half-width of the frequency window that m nodes resolve, by the same rule.
            let half = (((m as f64 - 12.0) / resolution - extent) / (0.5 * tau)).max(2.0 / tau);
            let planned: f64 = intervals
                .iter()
                .map(|&(a, b)| ((b - a) / (2.0 * half)).ceil().max(1.0))
                .sum();
            if planned.is_nan() || used as f64 + planned > MAX_WINDOWS as f64 {
                let mut out = best.unwrap_or_else(Located::empty);
                out.notes.push(format!(
                    "locating the roots right of Re = {floor:.3e} would take {} more collocation windows (frequencies up to {top:.3e}, |floor|·delay = {:.3e}), more than the {MAX_WINDOWS} allowed in all; the count stands",
                    format_count(used as f64 + planned),
                    floor.abs() * tau
                ));
                return Ok(out);
            }
            let mut seeds = Vec::new();
            let mut windows = 0;
            for &(a, b) in &intervals {
                let mut centre = a + half;
                loop {
                    config.budget.check()?;
                    let eig = chebyshev::collocation_eigenvalues(sys, m, centre)?;
                    seeds.extend(
                        eig.into_iter()
                            .filter(|l| (l.im - centre).abs() <= 1.2 * half),
                    );
                    windows += 1;
                    if centre + half >= b {
                        break;
                    }
                    centre += 2.0 * half;
                }
            }
            used += windows;
            (seeds, m, windows)
        };
        let roots = polish(cf, config, &seeds, floor, reach);
        let total: usize = roots.iter().map(|r| r.multiplicity).sum();
        let complete = expected == Some(total);
        let done = Located {
            roots,
            complete,
            nodes,
            windows,
            notes: Vec::new(),
        };
        if complete || expected.is_none() {
            return Ok(done);
        }
        if best
            .as_ref()
            .is_none_or(|b| b.roots.len() < done.roots.len())
        {
            best = Some(done);
        }
        if screened {
            screened = false;
        } else {
            resolution *= 1.5;
        }
    }
    Ok(best.expect("at least one round"))
}

/// Newton-polish the seeds right of the floor, merge duplicates, drop the drift root, mirror
/// conjugates and sort by decreasing real part.
fn polish(
    cf: &dyn CharacteristicFunction,
    config: &SpectrumConfig,
    seeds: &[Complex64],
    floor: f64,
    reach: f64,
) -> Vec<Root> {
    // Seeds a little left of the floor may polish to roots right of it. At long delays the
    // roots near the axis are 2π/τ apart and their real parts vary on the scale 1/τ: a
    // slack of a few 1/τ, not thousands of seeds polished in vain.
    let slack = (0.05 * (1.0 + floor.abs())).min(8.0 / cf.delay());
    let mut found: Vec<newton::Refined> = Vec::new();
    for &s in seeds {
        if s.im < -1e-9 * s.norm().max(1.0)
            || s.re < floor - slack
            || s.im.abs() > 1.2 * reach + 1.0
        {
            continue;
        }
        let travel = 0.5 + 0.1 * s.norm();
        let Some(mut r) = newton::refine(
            cf,
            s,
            config.root_tolerance,
            config.max_newton_iterations,
            travel,
        ) else {
            continue;
        };
        if r.lambda.im.abs() <= 1e-12 * r.lambda.norm().max(1.0) {
            if let Some(real) = newton::refine(
                cf,
                Complex64::new(r.lambda.re, 0.0),
                config.root_tolerance,
                config.max_newton_iterations,
                travel,
            ) {
                r = real;
            }
            r.lambda.im = 0.0;
        }
        if r.lambda.im < 0.0 {
            continue;
        }
        if cf.has_drift_root() && r.lambda.norm() <= 1e-7 {
            continue;
        }
        found.push(r);
    }
    // Merge duplicates (seeds that converged to the same root), keeping the smaller
    // residual: sorted by frequency, a duplicate lies within `tol` below in the kept list.
    found.sort_by(|a, b| a.lambda.im.total_cmp(&b.lambda.im));
    let mut kept: Vec<newton::Refined> = Vec::with_capacity(found.len());
    for r in found {
        let tol = 1e-8 * r.lambda.norm().max(1.0);
        let twin = kept
            .iter_mut()
            .rev()
            .take_while(|p| p.lambda.im >= r.lambda.im - tol)
            .find(|p| (p.lambda - r.lambda).norm() <= tol);
        match twin {
            Some(prev) if r.residual < prev.residual => *prev = r,
            Some(_) => {}
            None => kept.push(r),
        }
    }
    let found = kept;
    let mut roots = Vec::new();
    for r in found.into_iter().filter(|r| r.lambda.re > floor) {
        let (mode, axial_fraction) = cf.mode(r.lambda);
        let multiplicity = if r.derivative_size < 1e-6 { 2 } else { 1 };
        let root = Root {
            re: r.lambda.re,
            im: r.lambda.im,
            residual: r.residual,
            newton_iterations: r.iterations,
            multiplicity,
            mode,
            axial_fraction,
        };
        roots.push(root);
        if r.lambda.im > 0.0 {
            roots.push(Root {
                im: -root.im,
                ..root
            });
        }
    }
    roots.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    roots
}
