//! The nonlinear envelope: where stick-slip *can* exist, not only where the steady state is
//! linearly unstable, and how severe it is there.
//!
//! The Hopf bifurcation of the drill string is subcritical over much of the map
//! ([`crate::criticality`]): a stick-slip
//! cycle coexists with a linearly stable steady state, and a disturbance (a stringer, a
//! connection) throws the rig onto it. Each cell is therefore run twice with
//! [`crate::simulate`], each run until it settles (Poincaré returns, [`crate::simulate::settle`])
//! or for at most [`EnvelopeConfig::duration`]:
//!
//! 1. from the steady state with a small axial disturbance u(0) = `small` (what the linear
//!    analysis describes);
//! 2. from a developed disturbance: the bit slowed to `1 + large_speed` of its steady speed
//!    (Θ′(0) = (1 + large_speed)·Ω) with u(0) = `large_axial` — the bit caught by a stringer.
//!
//! Stick-slip with bounce is the strongest motion but a stall: when run 1 shows it at a point
//! that cannot stall, run 2 could not change the class and is skipped (the column then
//! continues from run 1). On the RGD rig's 80 × 60 map this cut the CPU time from 242 s to
//! 142 s (2075 of 4800 cells). Running the disturbed run first where the steady state is
//! linearly unstable (skipping run 1 instead) was tried: 152 s, no better.
//!
//! A run goes in chunks (100 τ, then 50 τ each, continued from each other) and ends early
//! when two chunks in a row show the same stick-slip or bounce with an SSI within 10 %: a
//! chaotic motion (bit bounce with stick never repeats exactly) has a clear class long before
//! it could settle.
//!
//! Each run's motion over its settled cycle (or the second half of its last chunk) is *steady*
//! (back to the steady state), *smooth* (an oscillation without stick or lift-off),
//! *stick-slip* (the bit stops), *bounce* (it leaves the rock) or both. The cell's class:
//!
//! | class | rule |
//! |---|---|
//! | `stable` | both runs return to the steady state (never where the steady state is linearly unstable: such a cell is `undetermined`) |
//! | `bistable` | the steady state is linearly stable, run 1 returns to it, run 2 settles on stick-slip or bounce |
//! | `stick_slip`, `bit_bounce`, `stick_slip_and_bounce` | the stronger motion of the two runs (run 2's if they differ) |
//! | `limit_cycle` | an oscillation without stick or lift-off |
//! | `stalled` | a run stalled (the feed imposed and Ψκ ≥ 1: the stuck bit never turns again) |
//! | `undetermined` | a run failed, did not settle and neither grew nor decayed clearly (near a boundary), or the runs contradict the linear verdict |
//!
//! **A controlled top drive** ([`EnvelopeConfig::top_drive`], issue 12): the runs carry the top
//! drive's inertia and PI (the 7-state simulation), and each cell's linear verdict is that of
//! the controlled characteristic quasi-polynomial at the cell
//! ([`crate::top_drive::linear::TopDriveCharacteristic`], a count by the argument principle)
//! instead of the rigid chart's state; the chart in [`EnvelopeChart::linear`] stays the rigid
//! top's (its curves are drawn for reference). The motor's torque limit is given in units of
//! the steady cutting torque at Ψ = `friction_psi` and scaled to each cell by `friction_psi`/Ψ
//! (T_c0 ∝ d₀ ∝ Ψ); with a limit the string torque is bounded, so the stall test of the skip
//! below does not hold and both runs are made.
//!
//! Severity is that of the stronger run: SSI (max − min)/(2·mean) of the bit speed, the stick
//! and off-bottom fractions, the stick-slip (or cycle) period and the torque swing on the bit
//! (what a surface torque sub sees).

use crate::chart::{Axis, CellState, ChartConfig, StabilityChart, compute_chart};
use crate::error::{Error, Result};
use crate::params::{AxialBoundary, DimensionlessParams};
use crate::simulate::measures::{Measures, measures};
use crate::simulate::{Resume, SettleConfig, SimulationConfig, StopReason, Trajectory, simulate};
use crate::spectrum::Verdict;
use crate::top_drive::linear::{ControllerGroups, TopBoundary};
use rayon::prelude::*;
use serde::Serialize;

/// How each cell is run.
#[derive(Debug, Clone)]
pub struct EnvelopeConfig {
    /// Longest run (τ); a run stops earlier when it has settled.
    pub duration: f64,
    /// u(0) of the run from the steady state (units of d₀).
    pub small: f64,
    /// Relative change of the bit speed at the start of the disturbed run, in (−1, ∞):
    /// −0.9 starts the bit at a tenth of its speed.
    pub large_speed: f64,
    /// u(0) of the disturbed run.
    pub large_axial: f64,
    /// Relative tolerance of the integration.
    pub rtol: f64,
    /// w_f, t_f: the wear-flat shares of weight and torque at Ψ = `friction_psi`. The
    /// wear-flat forces W_f, T_f belong to the rig while the cutting forces grow with Ψ
    /// (W_c0 ∝ Ψ, ERRATA §7), so a cell at Ψ runs with the shares × `friction_psi`/Ψ.
    pub friction_ratios: (f64, f64),
    /// Ψ at which `friction_ratios` hold.
    pub friction_psi: f64,
    /// The rig's axial boundary (the linear verdict is that of its linearisation).
    pub axial_boundary: AxialBoundary,
    /// What "settled" means.
    pub settle: SettleConfig,
    /// Cancellation and progress (cells done of cells planned).
    pub budget: crate::budget::Budget,
    /// The top boundary (module doc): rigid, or a top drive whose torque limit (if any) is in
    /// units of the steady cutting torque at Ψ = `friction_psi`.
    pub top_drive: TopBoundary,
}

impl Default for EnvelopeConfig {
    fn default() -> Self {
        Self {
            duration: 400.0,
            small: 1e-3,
            large_speed: -0.9,
            large_axial: 0.0,
            rtol: 1e-7,
            friction_ratios: (0.0, 0.0),
            friction_psi: 1.0,
            axial_boundary: AxialBoundary::ImposedFeed,
            settle: SettleConfig::default(),
            budget: crate::budget::Budget::unlimited(),
            top_drive: TopBoundary::Rigid,
        }
    }
}

/// The top boundary of a cell at Ψ: the torque limit (units of T_c0 at `friction_psi`) scaled
/// by `friction_psi`/Ψ (module doc).
fn top_at(p: &DimensionlessParams, cfg: &EnvelopeConfig) -> TopBoundary {
    match cfg.top_drive {
        TopBoundary::Controlled(g) => TopBoundary::Controlled(ControllerGroups {
            torque_limit: g
                .torque_limit
                .map(|l| l * cfg.friction_psi / p.psi.max(f64::MIN_POSITIVE)),
            ..g
        }),
        TopBoundary::Rigid => TopBoundary::Rigid,
    }
}

/// The linear verdict of a cell with a controlled top drive: the count of the controlled
/// characteristic quasi-polynomial at the cell's linearisation (`None`: marginal or failed).
pub fn controlled_verdict(p: &DimensionlessParams, cfg: &EnvelopeConfig) -> Result<Option<bool>> {
    let top = top_at(p, cfg);
    let lin = cfg.axial_boundary.linearised(p)?;
    let cf = crate::top_drive::linear::TopDriveCharacteristic::new(&lin, &top)?;
    let qp = cf.quasi_polynomial()?;
    match crate::quasi::roots::quasi_stability(&qp, 1e-9, &cfg.budget) {
        Ok((Verdict::Stable, _)) => Ok(Some(true)),
        Ok((Verdict::Unstable, _)) => Ok(Some(false)),
        Ok(_) => Ok(None),
        Err(Error::Cancelled) => Err(Error::Cancelled),
        Err(_) => Ok(None),
    }
}

/// The class of a cell (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    /// Both runs return to the steady state.
    Stable,
    /// Linearly stable, but a stick-slip or bounce cycle exists beside the steady state.
    Bistable,
    /// An oscillation without stick or lift-off.
    LimitCycle,
    /// The bit stops and slips.
    StickSlip,
    /// The bit leaves the rock.
    BitBounce,
    /// Both.
    StickSlipAndBounce,
    /// The stuck bit never turns again (feed imposed, Ψκ ≥ 1).
    Stalled,
    /// A run failed, or the runs contradict the linear verdict.
    Undetermined,
}

impl Class {
    /// The name used in CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Class::Stable => "stable",
            Class::Bistable => "bistable",
            Class::LimitCycle => "limit_cycle",
            Class::StickSlip => "stick_slip",
            Class::BitBounce => "bit_bounce",
            Class::StickSlipAndBounce => "stick_slip_and_bounce",
            Class::Stalled => "stalled",
            Class::Undetermined => "undetermined",
        }
    }

    /// Every class, in the order of the table in the module doc.
    pub const ALL: [Class; 8] = [
        Class::Stable,
        Class::Bistable,
        Class::LimitCycle,
        Class::StickSlip,
        Class::BitBounce,
        Class::StickSlipAndBounce,
        Class::Stalled,
        Class::Undetermined,
    ];
}

/// What one run settled into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Back to the steady state.
    Steady,
    /// Oscillating without stick or lift-off.
    Smooth,
    /// Stick-slip.
    StickSlip,
    /// Bit bounce.
    Bounce,
    /// Stick-slip and bounce.
    Both,
    /// Stalled.
    Stalled,
    /// An oscillation without stick or lift-off that neither settled nor clearly grew or
    /// decayed within the duration (near a boundary, where the rates vanish).
    Unsettled,
}

/// Where a run of a cell starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStart {
    /// The steady state with the small disturbance.
    Steady,
    /// The developed disturbance (or the cell above's stick-slip state).
    Disturbed,
}

/// One run of a cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Where it started.
    pub start: RunStart,
    /// What it settled into (`None`: the run failed; `failure` says why).
    pub motion: Option<Motion>,
    /// Whether it settled within the duration.
    pub settled: bool,
    /// Its measures (absent if it failed).
    pub measures: Option<Measures>,
    /// The failure, if any.
    pub failure: Option<String>,
}

/// A classified cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellOutcome {
    /// The class (module doc).
    pub class: Class,
    /// Whether the steady state is linearly stable here (`None`: the linear chart's cell is
    /// undetermined).
    pub linearly_stable: Option<bool>,
    /// SSI of the stronger run.
    pub ssi: Option<f64>,
    /// Stick fraction of the stronger run.
    pub stick_fraction: f64,
    /// Off-bottom fraction of the stronger run.
    pub off_bottom_fraction: f64,
    /// Stick-slip period (or the settled cycle's period) of the stronger run.
    pub period: Option<f64>,
    /// Peak-to-peak torque on bit T/T_c0 of the stronger run.
    pub torque_peak_to_peak: Option<f64>,
    /// Whether the runs settled within the duration.
    pub settled: bool,
    /// The run from the steady state, then the disturbed run (see [`RunSummary::start`]),
    /// which is skipped where the first shows stick-slip with bounce at a point that cannot
    /// stall (module doc).
    pub runs: Vec<RunSummary>,
}

/// The motion of a finished run: over its settled window (or second half).
pub fn motion(m: &Measures, stop: &StopReason, steady: bool) -> Motion {
    if matches!(stop, StopReason::Stalled { .. }) {
        return Motion::Stalled;
    }
    let stick = m.stick_fraction > 0.0;
    let bounce = m.off_bottom_fraction > 0.0;
    match (stick, bounce) {
        (true, true) => Motion::Both,
        (true, false) => Motion::StickSlip,
        (false, true) => Motion::Bounce,
        (false, false) if steady || m.ssi.is_some_and(|s| s < 1e-6) => Motion::Steady,
        _ => Motion::Smooth,
    }
}

enum Trend {
    Decaying,
    Sustained,
    Unclear,
}

/// Where an unsettled oscillation is going, from the bit-speed swing of the last chunk
/// against that of two chunks (100 τ) earlier, or of the chunk before if there are only two:
/// below 0.9 of it, dying out; within 1 %, sustained.
fn trend(swings: &[f64]) -> Trend {
    let n = swings.len();
    if n < 2 {
        return Trend::Unclear;
    }
    let ratio = swings[n - 1] / swings[n.saturating_sub(3)];
    if ratio < 0.9 {
        Trend::Decaying
    } else if (ratio - 1.0).abs() <= 0.01 {
        Trend::Sustained
    } else {
        Trend::Unclear
    }
}

/// Swing (max − min) of the bit speed over a run's samples.
fn swing(tr: &Trajectory) -> f64 {
    let s = &tr.samples;
    s.iter()
        .map(|x| x.bit_speed)
        .fold(f64::NEG_INFINITY, f64::max)
        - s.iter().map(|x| x.bit_speed).fold(f64::INFINITY, f64::min)
}

/// friction_psi/Ψ (1 where there is no wear flat).
fn friction_scale(p: &DimensionlessParams, cfg: &EnvelopeConfig) -> f64 {
    if cfg.friction_ratios == (0.0, 0.0) {
        1.0
    } else {
        cfg.friction_psi / p.psi
    }
}

/// Length of a run's first chunk and of the chunks after it (τ).
const FIRST_CHUNK: f64 = 100.0;
const CHUNK: f64 = 50.0;

/// One run, in chunks continued from each other: it ends when it has settled (Poincaré
/// returns or the steady state) or stalled; when two chunks in a row show the same stick-slip
/// or bounce with an SSI within 10 % (a chaotic motion whose class is clear although its
/// orbit never repeats: the settledness of the class); or at `cfg.duration`. Measures are of
/// the last chunk.
fn run(
    p: &DimensionlessParams,
    cfg: &EnvelopeConfig,
    start: RunStart,
    resume: Option<Resume>,
) -> Result<(RunSummary, Option<Resume>)> {
    let (u0, speed) = match start {
        RunStart::Steady => (cfg.small, 0.0),
        RunStart::Disturbed => (cfg.large_axial, cfg.large_speed),
    };
    let mut resume = resume;
    let mut elapsed = 0.0;
    let mut previous: Option<(Motion, Option<f64>)> = None;
    let mut swings = Vec::new();
    loop {
        let chunk = if elapsed == 0.0 { FIRST_CHUNK } else { CHUNK }.min(cfg.duration - elapsed);
        let sim = SimulationConfig {
            duration: chunk,
            perturbation: u0,
            speed_perturbation: speed,
            rtol: cfg.rtol,
            atol: cfg.rtol * 1e-3,
            friction_weight_ratio: cfg.friction_ratios.0 * friction_scale(p, cfg),
            friction_torque_ratio: cfg.friction_ratios.1 * friction_scale(p, cfg),
            output_interval: 0.05,
            axial_boundary: cfg.axial_boundary,
            until_settled: true,
            settle: cfg.settle,
            budget: cfg.budget.clone(),
            resume: resume.take(),
            top_drive: top_at(p, cfg),
            ..SimulationConfig::default()
        };
        let tr = match simulate(p, &sim) {
            Ok(tr) => tr,
            Err(Error::Cancelled) => return Err(Error::Cancelled),
            Err(e) => {
                let failed = RunSummary {
                    start,
                    motion: None,
                    settled: false,
                    measures: None,
                    failure: Some(e.to_string()),
                };
                return Ok((failed, None));
            }
        };
        elapsed += chunk;
        swings.push(swing(&tr));
        let advance = f64::from(p.n_blades) * p.omega / (2.0 * std::f64::consts::PI);
        let m = measures(&tr, p.psi, advance);
        let steady = tr.settled.is_some_and(|s| s.steady);
        let mut motion = motion(&m, &tr.stop, steady);
        let ended = tr.settled.is_some() || matches!(tr.stop, StopReason::Stalled { .. });
        let last = elapsed >= cfg.duration * (1.0 - 1e-12);
        let alike = matches!(motion, Motion::StickSlip | Motion::Bounce | Motion::Both)
            && previous.is_some_and(|(pm, ps)| {
                pm == motion
                    && match (ps, m.ssi) {
                        (Some(a), Some(b)) => (a - b).abs() <= 0.1 * a.max(b),
                        _ => false,
                    }
            });
        if ended || last || alike {
            if motion == Motion::Smooth && tr.settled.is_none() {
                motion = match trend(&swings) {
                    Trend::Decaying => Motion::Steady,
                    Trend::Sustained => Motion::Smooth,
                    Trend::Unclear => Motion::Unsettled,
                };
            }
            let summary = RunSummary {
                start,
                motion: Some(motion),
                settled: tr.settled.is_some(),
                measures: Some(m),
                failure: None,
            };
            return Ok((summary, Some(tr.final_state)));
        }
        previous = Some((motion, m.ssi));
        resume = Some(tr.final_state);
    }
}

/// Classify one point (module doc); `linearly_stable` is the linear verdict at the point of
/// the rig's axial boundary, `None` if unknown.
pub fn classify(
    p: &DimensionlessParams,
    linearly_stable: Option<bool>,
    cfg: &EnvelopeConfig,
) -> Result<CellOutcome> {
    Ok(classify_from(p, linearly_stable, cfg, None)?.0)
}

/// [`classify`] with the disturbed run started from `developed` (the end of a neighbouring
/// cell's stick-slip run, as a sweep continues a branch) instead of the large disturbance;
/// also returns the disturbed run's end, to continue from.
pub fn classify_from(
    p: &DimensionlessParams,
    linearly_stable: Option<bool>,
    cfg: &EnvelopeConfig,
    developed: Option<Resume>,
) -> Result<(CellOutcome, Option<Resume>)> {
    // The class is the stronger definite motion of the two runs. Stick-slip with bounce is
    // the strongest one but a stall, so at a point that cannot stall a first run that shows
    // it decides the class alone and the disturbed run is skipped (it could not change it).
    let limited = matches!(cfg.top_drive, TopBoundary::Controlled(g) if g.torque_limit.is_some());
    let may_stall = limited
        || crate::simulate::contact::stall_possible(
            p.psi,
            cfg.axial_boundary.spring(p.kappa),
            p.kappa,
        );
    let (a, end_a) = run(p, cfg, RunStart::Steady, None)?;
    if a.motion == Some(Motion::Both) && !may_stall {
        let cell = outcome(Class::StickSlipAndBounce, linearly_stable, 0, vec![a]);
        return Ok((cell, end_a));
    }
    let (b, end) = run(p, cfg, RunStart::Disturbed, developed)?;
    let (ma, mb) = (a.motion, b.motion);
    // the stronger definite motion decides; an unsettled run only leaves it open
    let definite = |m: Option<Motion>| m.filter(|&m| m != Motion::Unsettled);
    let strong = match (definite(ma), definite(mb)) {
        (Some(x), Some(y)) if x > y => 0,
        (Some(_), None) => 0,
        _ => 1,
    };
    let top = definite(ma).max(definite(mb));
    let unsettled = ma == Some(Motion::Unsettled) || mb == Some(Motion::Unsettled);
    let class = match top {
        _ if ma.is_none() || mb.is_none() => Class::Undetermined,
        Some(Motion::Stalled) => Class::Stalled,
        Some(top @ (Motion::StickSlip | Motion::Bounce | Motion::Both)) => {
            if ma == Some(Motion::Steady) && linearly_stable == Some(true) {
                Class::Bistable
            } else {
                match top {
                    Motion::StickSlip => Class::StickSlip,
                    Motion::Bounce => Class::BitBounce,
                    _ => Class::StickSlipAndBounce,
                }
            }
        }
        _ if unsettled => Class::Undetermined,
        Some(Motion::Smooth) => Class::LimitCycle,
        Some(Motion::Steady) if linearly_stable == Some(false) => Class::Undetermined,
        Some(Motion::Steady) => Class::Stable,
        _ => Class::Undetermined,
    };
    // continue from the disturbed run only while it is on a stick-slip or bounce branch
    let end = end.filter(|_| {
        matches!(
            b.motion,
            Some(Motion::StickSlip | Motion::Bounce | Motion::Both)
        )
    });
    let cell = outcome(class, linearly_stable, strong, vec![a, b]);
    Ok((cell, end))
}

/// A cell's outcome with the measures of run `strong`.
fn outcome(
    class: Class,
    linearly_stable: Option<bool>,
    strong: usize,
    runs: Vec<RunSummary>,
) -> CellOutcome {
    let m = runs[strong].measures.as_ref();
    CellOutcome {
        class,
        linearly_stable,
        ssi: m.and_then(|m| m.ssi),
        stick_fraction: m.map_or(0.0, |m| m.stick_fraction),
        off_bottom_fraction: m.map_or(0.0, |m| m.off_bottom_fraction),
        period: m.and_then(|m| m.stick_slip_period.or(m.cycle_period)),
        torque_peak_to_peak: m.and_then(|m| m.torque_peak_to_peak),
        settled: runs.iter().all(|r| r.settled),
        runs,
    }
}

/// The envelope over a plane: the linear chart and every cell classified.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeChart {
    /// The linear stability chart over the same cells (of the linearised point under a hook
    /// load), with its boundary curves.
    pub linear: StabilityChart,
    /// Cells, row by row from the bottom (as [`StabilityChart::states`]).
    pub cells: Vec<CellOutcome>,
    /// How many cells of each class.
    pub counts: Vec<(Class, usize)>,
}

/// Most cells of a nonlinear chart (each is two simulations).
pub const MAX_ENVELOPE_CELLS: usize = 40_000;

/// Refuse a nonlinear chart of more than [`MAX_ENVELOPE_CELLS`] cells before any work.
pub fn check_cells(cells: usize) -> Result<()> {
    if cells > MAX_ENVELOPE_CELLS {
        return Err(Error::TooLarge {
            name: "cells".into(),
            value: cells as f64,
            estimate: 2.0 * cells as f64,
            limit: MAX_ENVELOPE_CELLS as f64,
            reason: "simulations (two per cell) for a nonlinear chart".into(),
        });
    }
    Ok(())
}

/// Classify every cell of the (x, y) plane around `base`; cells in parallel (rayon).
pub fn compute_envelope(
    base: &DimensionlessParams,
    x: Axis,
    y: Axis,
    chart: &ChartConfig,
    cfg: &EnvelopeConfig,
) -> Result<EnvelopeChart> {
    x.validate()?;
    y.validate()?;
    check_cells(x.cells * y.cells)?;
    let linear_base = cfg.axial_boundary.linearised(base)?;
    let linear = compute_chart(&linear_base, x, y, chart)?;
    envelope_over(base, linear, cfg)
}

/// [`compute_envelope`] over the cells of a linear chart already computed: `linear` must be
/// the chart of `cfg.axial_boundary`'s linearisation of `base` (its axes are the envelope's).
pub fn envelope_over(
    base: &DimensionlessParams,
    linear: StabilityChart,
    cfg: &EnvelopeConfig,
) -> Result<EnvelopeChart> {
    let (x, y) = (linear.x, linear.y);
    let n = x.cells * y.cells;
    check_cells(n)?;
    cfg.budget.plan(n);
    // columns in parallel; down each column from the top, the disturbed run continues the
    // stick-slip branch of the cell above (where a sweep from above finds hysteresis)
    let columns: Vec<Vec<CellOutcome>> = (0..x.cells)
        .into_par_iter()
        .map(|i| {
            let mut column = Vec::with_capacity(y.cells);
            let mut developed = None;
            for j in (0..y.cells).rev() {
                cfg.budget.check()?;
                let p = y
                    .parameter
                    .with(&x.parameter.with(base, x.centre(i)), y.centre(j));
                let linearly_stable = match cfg.top_drive {
                    TopBoundary::Rigid => match linear.states[j * x.cells + i] {
                        CellState::Stable => Some(true),
                        CellState::Unstable => Some(false),
                        CellState::Undetermined => None,
                    },
                    TopBoundary::Controlled(_) => controlled_verdict(&p, cfg)?,
                };
                let (cell, end) = classify_from(&p, linearly_stable, cfg, developed.take())?;
                developed = end;
                column.push(cell);
                cfg.budget.finish(1)?;
            }
            column.reverse();
            Ok(column)
        })
        .collect::<Result<_>>()?;
    // columns (bottom to top) to rows from the bottom, moving the cells
    let mut columns: Vec<std::vec::IntoIter<CellOutcome>> =
        columns.into_iter().map(Vec::into_iter).collect();
    let cells: Vec<CellOutcome> = (0..n).filter_map(|k| columns[k % x.cells].next()).collect();
    let counts = Class::ALL
        .iter()
        .map(|&c| (c, cells.iter().filter(|o| o.class == c).count()))
        .collect();
    Ok(EnvelopeChart {
        linear,
        cells,
        counts,
    })
}
