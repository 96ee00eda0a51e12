//! The nonlinear drill-string model in time: eqs. (18)–(21) with the state-dependent delay,
//! the bit sticking, the bit leaving the rock (bit bounce) and turning backwards off bottom.
//!
//! The pieces, each readable on its own:
//! - `model`: the string between rig and bit (the two oscillators, the rig's axial boundary
//!   [`AxialBoundary`]: imposed feed or hook load);
//! - [`contact`]: the bit–rock law — forces by regime, stick, slip, stall (with its sources);
//! - [`surface`]: the bottom-hole surface over the bit's cumulative angle (ERRATA §6), so the
//!   state-dependent delay never has to be solved for, backward rotation included;
//! - `events`: where in a step the regime changes (located on the dense output);
//! - `stuck`: the stuck phase in closed form;
//! - [`integrator`]: Dormand–Prince 5(4) with error control and Hermite dense output;
//! - [`energy`]: the lab-frame energy balance from the trajectory and the force laws;
//! - [`settle`]: limit cycles (Poincaré returns) and the return to the steady state;
//! - [`measures`]: what engineers read off a run; [`sweep`]: continuation along a line.
//!
//! [`Simulator`] is the stepping loop (one accepted step per [`Simulator::step`]); [`simulate`]
//! runs it to the end. Steps are capped to a quarter blade spacing of rotation so that lookups
//! stay in the stored surface, end at every event and at every breaking point of the delay
//! equation that matters to a fifth-order method (a surface jump or kink reaching the lookup
//! angle, and the node it leaves behind; [`surface::LAST_LEVEL`]), and the step size restarts
//! from Hairer's starting-step estimate after a change of regime or a jump of the surface. A
//! step's error norm holds, beside the embedded estimate, the error its weights make on the
//! stored surface it reads (a piecewise quintic, C² at its joins: known in closed form from
//! the method's Peano kernels, `Simulator::surface_error`), and a step that would pass a join
//! where that error alone exceeds the tolerance ends at the join. A stuck bit under a rigid
//! top moves in closed form (`stuck`).

pub mod contact;
pub mod energy;
mod events;
pub mod integrator;
pub mod measures;
pub(crate) mod model;
pub mod settle;
mod stuck;
pub mod surface;
pub mod sweep;

pub use crate::params::AxialBoundary;
pub use contact::Regime;
pub use energy::EnergyBalance;
pub use settle::{SettleConfig, Settled};

use crate::error::{Error, Result};
use crate::params::DimensionlessParams;
use events::{Found, Hit, StepView};
use integrator::{Dense, PEANO_A0, State, dp5_step, hermite, peano};
use model::Model;
use serde::Serialize;
use std::collections::VecDeque;
use stuck::StuckMotion;
use surface::{Cut, Heights, Pin, Reading, SMOOTH, Surface};

/// The continuous path of an accepted step.
#[derive(Clone, Copy)]
enum Path<'a> {
    /// A Dormand–Prince step's continuous extension, or its first part.
    RungeKutta(Extension<'a>),
    /// A piece of a stuck phase in closed form.
    Stuck(&'a StuckMotion),
}

/// The continuous extension of a Dormand–Prince trial from the step's start ([`Dense`]) and
/// the fraction `upto` of it that the accepted step covers (1: the whole trial; below 1: a
/// step ended on a breaking point read off the extension, [`ENDS_ON_EXTENSION`]).
#[derive(Clone, Copy)]
struct Extension<'a> {
    dense: &'a Dense,
    upto: f64,
}

impl Extension<'_> {
    /// The state at fraction `s` of the accepted step.
    fn at(&self, s: f64) -> State {
        self.dense.at(s * self.upto)
    }
}

/// Tuning of [`simulate`]. Pub fields; [`Default`] is documented per field.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationConfig {
    /// Duration in dimensionless time τ (default 200); with `until_settled`, the longest.
    pub duration: f64,
    /// Initial axial offset u(0) in units of d₀ (default 1e-6).
    pub perturbation: f64,
    /// Initial bit-speed change φ′(0) as a fraction of Ω (default 0): Θ′(0) = Ω(1 + this).
    pub speed_perturbation: f64,
    /// Relative tolerance (default 1e-8: with the surface's own error in the error norm,
    /// `Simulator::surface_error`, the runs of the whole-domain draw hold their energy
    /// balance to 2.1e-7 and the paper's typical point to 6.4e-9, where 1e-9 without it gave
    /// 1.5e-7 and 8.7e-9, in 0.7 of the steps; smooth runs pay the looser tolerance in global
    /// error, up to 5.8e-7 on a near-linear decay).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-12).
    pub atol: f64,
    /// Fixed step instead of error control (for convergence studies); `None` by default.
    pub fixed_step: Option<f64>,
    /// w_f = W_f/W_c0, the wear-flat share of the steady weight (default 0).
    pub friction_weight_ratio: f64,
    /// t_f = T_f0/T_c0, the wear-flat share of the steady torque (default 0).
    pub friction_torque_ratio: f64,
    /// Spacing of the stored samples (default 0.02).
    pub output_interval: f64,
    /// The rig's axial boundary (default: the paper's imposed feed).
    pub axial_boundary: AxialBoundary,
    /// Stop as soon as the run has settled (default `false`).
    pub until_settled: bool,
    /// What "settled" means.
    pub settle: SettleConfig,
    /// Accepted steps after which the run fails with its state (default 50 million).
    pub max_steps: usize,
    /// Continue from the end of an earlier run (a sweep) instead of the perturbed steady
    /// state; `perturbation` and `speed_perturbation` are then ignored (default `None`).
    pub resume: Option<Resume>,
    /// Cancellation (checked every 1000 steps); unlimited by default.
    pub budget: crate::budget::Budget,
    /// The top boundary (default: rigid, the paper's; issue 12: a top drive with a
    /// controller, [`crate::top_drive::linear::TopBoundary`]; its torque limit is not modelled).
    pub top_drive: crate::top_drive::linear::TopBoundary,
    /// The largest relative energy residual a run may end with (default `Some(1e-6)`): a run
    /// whose [`EnergyBalance::integration_residual`] is above it is run again from its start
    /// at a tighter tolerance ([`simulate`]); `None` runs once at `rtol`. Global error, which
    /// the per-step control does not bound, grows with the oscillations a run integrates: an
    /// undamped axial bounce at ν 0.01 over 1000 τ (16,000 axial periods) leaves 1.2e-5 at
    /// rtol 1e-8, 1.2e-6 at 1e-9 and 1.1e-7 at 1e-10.
    pub energy_target: Option<f64>,
}

/// Most samples a run stores (duration / output interval): about 1 GB of samples.
pub const MAX_SAMPLES: f64 = 1e7;

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            duration: 200.0,
            perturbation: 1e-6,
            speed_perturbation: 0.0,
            rtol: 1e-8,
            atol: 1e-12,
            fixed_step: None,
            friction_weight_ratio: 0.0,
            friction_torque_ratio: 0.0,
            output_interval: 0.02,
            axial_boundary: AxialBoundary::ImposedFeed,
            until_settled: false,
            settle: SettleConfig::default(),
            max_steps: 50_000_000,
            resume: None,
            budget: crate::budget::Budget::unlimited(),
            top_drive: crate::top_drive::linear::TopBoundary::Rigid,
            energy_target: Some(DEFAULT_ENERGY_TARGET),
        }
    }
}

impl SimulationConfig {
    fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(name, v, "finite and > 0"))
            }
        };
        pos("duration", self.duration)?;
        pos("rtol", self.rtol)?;
        pos("atol", self.atol)?;
        pos("output_interval", self.output_interval)?;
        pos("settle tolerance", self.settle.tolerance)?;
        pos("steady amplitude", self.settle.steady_amplitude)?;
        if let Some(h) = self.fixed_step {
            pos("fixed_step", h)?;
        }
        if let Some(e) = self.energy_target
            && !(e > 0.0 && e <= MAX_ENERGY_TARGET)
        {
            return Err(Error::invalid("energy_target", e, "in (0, 1e-2]"));
        }
        if !self.perturbation.is_finite() {
            return Err(Error::invalid("perturb", self.perturbation, "finite"));
        }
        if !(self.speed_perturbation.is_finite() && self.speed_perturbation > -1.0) {
            return Err(Error::invalid(
                "speed_perturbation",
                self.speed_perturbation,
                "finite and > -1",
            ));
        }
        for (name, v) in [
            ("friction_weight_ratio", self.friction_weight_ratio),
            ("friction_torque_ratio", self.friction_torque_ratio),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(name, v, "finite and >= 0"));
            }
        }
        let samples = self.duration / self.output_interval;
        if samples > MAX_SAMPLES {
            return Err(Error::TooLarge {
                name: "duration".into(),
                value: self.duration,
                estimate: samples,
                limit: MAX_SAMPLES,
                reason: format!(
                    "{samples:.3e} samples at an output interval of {} exceed {MAX_SAMPLES:e}: use a duration <= {:.3e} or a coarser output interval",
                    self.output_interval,
                    MAX_SAMPLES * self.output_interval
                ),
            });
        }
        if self.settle.cycles == 0 || self.settle.max_multiplicity == 0 {
            return Err(Error::invalid("settle cycles", 0.0, ">= 1"));
        }
        Ok(())
    }
}

/// Where a run ended, in the frame of a new run starting at τ = 0 (Θ(0) = ψφ, Z(0)/d₀ = u).
///
/// A new run with other parameters takes it in its own units: with d₀ and ψ proportional to
/// Ψ, u, φ and the surface heights are rescaled by Ψ_old/Ψ_new; angles are physical and stay.
#[derive(Debug, Clone, PartialEq)]
pub struct Resume {
    /// [u, u′, φ, φ′, φ_t, φ_t′, w] (see [`integrator::DIM`]).
    pub state: State,
    /// Contact regime.
    pub regime: Regime,
    /// The surface, front at the end angle.
    pub surface: Surface,
    /// Ψ of the run that produced it.
    pub psi: f64,
}

impl Resume {
    /// A start on a given smooth past while cutting: the state (u, u′, φ, φ′) as a function
    /// of τ ≤ 0, e.g. a linear eigenfunction (to start a run on the critical mode at a chosen
    /// amplitude, [`crate::criticality::HopfNormalForm::eigen_state`]). The surface is the
    /// path Z(τ) = NΩτ/(2π) + u(τ) at the angles Θ(τ) = Ωτ + ψφ(τ) over two blade spacings
    /// behind Θ(0), sampled at `nodes_per_delay` points per delay 2π/(NΩ).
    ///
    /// Fails if the bit does not turn forward throughout that past, or is not in the rock at
    /// τ = 0.
    pub fn from_history(
        params: &DimensionlessParams,
        history: &dyn Fn(f64) -> [f64; 4],
        nodes_per_delay: usize,
    ) -> Result<Resume> {
        params.validate()?;
        let m = Model::new(params, AxialBoundary::ImposedFeed, 0.0, 0.0);
        let tau0 = params.delay();
        // the string's four states; a rigid top's own states stay at rest
        let full = |t: f64| {
            let h = history(t);
            let mut y: State = [0.0; integrator::DIM];
            y[..4].copy_from_slice(&h);
            y
        };
        let history = full;
        let now = history(0.0);
        let front = m.angle(0.0, &now);
        let dt = tau0 / nodes_per_delay.max(8) as f64;
        // walk back until two spacings are covered (and a little more)
        let mut times = vec![0.0];
        let mut t = 0.0;
        loop {
            t -= dt;
            let y = history(t);
            if m.bit_speed(&y) <= 0.0 || !y.iter().all(|v| v.is_finite()) {
                return Err(Error::invalid(
                    "history",
                    m.bit_speed(&y) / params.omega,
                    "a past in which the bit turns forward (bit speed/Omega > 0)",
                ));
            }
            times.push(t);
            if m.angle(t, &y) < front - 2.0 * m.spacing - dt * params.omega
                || times.len() > 10_000_000
            {
                break;
            }
        }
        times.reverse();
        let node = |t: f64| {
            let y = history(t);
            (m.angle(t, &y), m.position(t, &y), m.path_slope(&y))
        };
        let (t0, z0, s0) = node(times[0]);
        let mut surface = Surface::steady(m.spacing, t0, z0, s0);
        for &t in &times[1..] {
            let (theta, value, slope) = node(t);
            surface.append_cut(Cut {
                theta,
                value,
                slope,
                curvature: f64::NAN,
                level: surface::SMOOTH,
            });
        }
        let depth = m.depth(0.0, &now, &surface).unwrap_or(f64::NAN);
        if depth.is_nan() || depth <= 0.0 {
            return Err(Error::invalid(
                "history",
                depth,
                "a past that leaves the bit in the rock at tau = 0 (depth of cut > 0)",
            ));
        }
        Ok(Resume {
            state: now,
            regime: Regime::Cutting,
            surface,
            psi: params.psi,
        })
    }
}

/// What happened at an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// δ reached 0 from above: the bit leaves the rock.
    LiftOff,
    /// δ reached 0 from below: the bit lands (turning backwards, it stops at once).
    Landing,
    /// The bit came to rest in contact and the contact holds it: the stick phase starts.
    StickStart,
    /// The string torque exceeded what the contact holds: the bit slips again.
    StickEnd,
}

/// An event located on the dense output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Event {
    /// Time τ.
    pub time: f64,
    /// Kind.
    pub kind: EventKind,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Reached the requested duration.
    Finished,
    /// Settled (with [`SimulationConfig::until_settled`]): see [`Trajectory::settled`].
    Settled {
        /// Time τ.
        time: f64,
    },
    /// The bit stalled: it stuck at `onset` and can never turn again — with the feed imposed
    /// and Ψκ ≥ 1 the rig pushes the stuck bit into the rock faster than the string winds up
    /// ([`contact::stall_certain`]; decided at `decided`).
    Stalled {
        /// When the bit stuck for good.
        onset: f64,
        /// When that became certain.
        decided: f64,
        /// Depth of cut δ = d/d₀ then.
        depth: f64,
    },
}

/// One stored sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// τ.
    pub t: f64,
    /// u = z/d₀.
    pub u: f64,
    /// u′.
    pub du: f64,
    /// φ = ϕ/ψ.
    pub phi: f64,
    /// φ′.
    pub dphi: f64,
    /// δ = d/d₀, depth of cut per blade (negative off bottom: the height above the rock).
    pub depth: f64,
    /// Weight on bit W/W_c0.
    pub weight: f64,
    /// Torque on bit T/T_c0.
    pub torque: f64,
    /// Bit speed Θ′/Ω (1 in the steady state; negative turning backwards).
    pub bit_speed: f64,
    /// Top speed Θ_t′/Ω (1 under a rigid top).
    pub top_speed: f64,
    /// Motor torque at the top T_m/T_c0 (the string torque under a rigid top).
    pub motor_torque: f64,
    /// Regime.
    pub regime: Regime,
    /// State-dependent delay τ_n: time since the bit was last at Θ − 2π/N, when it is on new
    /// ground (`None` after a backward turn until it passes its furthest angle again).
    pub delay: Option<f64>,
}

/// A simulated run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// Samples every `output_interval`.
    pub samples: Vec<Sample>,
    /// Events in time order.
    pub events: Vec<Event>,
    /// Why the run ended.
    pub stop: StopReason,
    /// When and how the run settled, if it did.
    pub settled: Option<Settled>,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// The largest number of surface nodes held at once (memory stays bounded).
    pub max_surface_nodes: usize,
    /// Energy balance of the run.
    pub energy: EnergyBalance,
    /// The relative tolerance the run was integrated at: the configuration's, or tighter where
    /// the energy target made [`simulate`] run it again.
    pub rtol: f64,
    /// How many times [`simulate`] ran it again at a tighter tolerance for the energy target.
    pub reruns: usize,
    /// The end of the run, to continue from.
    #[serde(skip)]
    pub final_state: Resume,
}

/// What one [`Simulator::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// An accepted step to this τ.
    Step(f64),
    /// An accepted step ending at an event.
    Event(Event),
    /// The run is over.
    Finished(StopReason),
}

/// The stepping interface: [`Simulator::step`] advances one accepted step.
pub struct Simulator {
    m: Model,
    config: SimulationConfig,
    surface: Surface,
    t: f64,
    y: State,
    f0: State,
    regime: Regime,
    h: f64,
    samples: Vec<Sample>,
    events: Vec<Event>,
    steps: usize,
    rejected: usize,
    max_nodes: usize,
    next_sample: f64,
    energy: EnergyBalance,
    stored_start: (f64, f64),
    /// [`energy::magnitudes`] at the start: the rounding scale of the stored energies.
    magnitudes_start: (f64, f64),
    /// The largest energies of the motion at a step's end so far ([`energy::motion`]).
    motion_peak: (f64, f64),
    angle_log: AngleLog,
    stick_onset: f64,
    /// The path of a blade re-cutting its own track below the front, written to the surface
    /// when the pass ends ([`Surface::recut`]); its last angle is where the blade reads.
    recut_path: Vec<Cut>,
    /// Consecutive events located at the start of their step.
    zero_steps: usize,
    /// The lookup angle of the break the last step ended on (the next step's lookups stay on
    /// its far side); `None` after any other step.
    break_floor: Option<f64>,
    /// How the lookups of a stuck bit are held and the angle it is held at, from the first
    /// step of its stuck phase on.
    stuck: Option<(Pin, f64)>,
    /// The propagators of a whole stuck piece at its quadrature nodes and at its end (the
    /// model's, so the same for every piece of that length: 9 of the 11 closed-form
    /// evaluations a piece takes, each a sine, cosine and exponential).
    piece_nodes: Option<PieceNodes>,
    /// The rotation from the step's start to the next breaking point of the lookup (the
    /// ceiling: the next break ahead, or the wrap at the front of a re-cutting pass), for a
    /// bit in contact ([`aimed_step`]).
    to_ceiling: Option<f64>,
    tracker: settle::Tracker,
    settled: Option<Settled>,
    stop: Option<StopReason>,
}

const RESTART_STEP: f64 = 1e-3;

/// The Gauss rule of a closed-form stuck piece's works (8 points: exact to degree 15).
static STUCK_GAUSS: std::sync::LazyLock<[(f64, f64); 8]> =
    std::sync::LazyLock::new(energy::gauss_legendre::<8>);

/// The propagators of a stuck piece of one length at the nodes of [`STUCK_GAUSS`] and at its
/// end.
#[derive(Debug, Clone, Copy)]
struct PieceNodes {
    nodes: [stuck::Propagator; 8],
    end: stuck::Propagator,
}

impl PieceNodes {
    fn new(motion: &StuckMotion, len: f64) -> Self {
        Self {
            nodes: STUCK_GAUSS.map(|(s, _)| motion.propagator(s * len)),
            end: motion.propagator(len),
        }
    }
}

/// The largest axial excursion |u| (in d₀) a run is carried to: far beyond any physical
/// motion, and below where the energy balance's terms (∝ u²) overflow.
const MAX_AXIAL_EXCURSION: f64 = 1e100;

/// A step shorter than this relative to τ is below its rounding (a run whose step falls below
/// it fails).
const STEP_ROUNDING: f64 = 1e-14;

/// How far past a breaking point found in a rejected trial the next trial ends (a fraction of
/// its length): far enough that the trial's own solution still crosses it, so that it is met
/// as an event and the step cut there; the continuation read beyond it is then too short to
/// matter.
const PAST_BREAK: f64 = 1e-3;

/// Newton corrections of a step cut at a hit ([`events::miss`]): one takes the O(h⁵) miss of
/// the continuous extension to O(h¹⁰), a second to rounding.
const REFINE: usize = 2;

/// The Newton corrections a hit needs: none at a break of level ≥ 1. There G″ jumps, so a step
/// end that misses the break by δ reads O(δ²) of the wrong segment's curvature (the segment
/// before it continued, [`Surface::set_ceiling`]), and an end short of it is put on it by
/// [`Simulator::accept`] at an O(δ) move of φ; δ is the O(h⁵) miss of the continuous
/// extension, within the step's tolerance. Breaks of level 1 are most hits at the typical
/// point (78k of 130k over 1000 periods), and each correction is one more Runge–Kutta step.
fn corrections(hit: Hit) -> usize {
    match hit {
        Hit::Break { level: 1.., .. } => 0,
        _ => REFINE,
    }
}

impl Simulator {
    /// Set up a run from the perturbed steady state (or `config.resume`).
    pub fn new(params: &DimensionlessParams, config: &SimulationConfig) -> Result<Self> {
        params.validate()?;
        config.validate()?;
        config.axial_boundary.validate(params)?;
        let m = Model::new(
            params,
            config.axial_boundary,
            config.friction_weight_ratio,
            config.friction_torque_ratio,
        )
        .with_top(config.top_drive)?;
        // steady past: G(θ) = Nθ/(2π) below the front θ = 0
        let mut surface = Surface::steady(m.spacing, 0.0, 0.0, m.advance / params.omega);
        let speed0 = if m.psi_s > 0.0 {
            config.speed_perturbation * params.omega / m.psi_s
        } else {
            0.0
        };
        let mut y: State = [config.perturbation, 0.0, 0.0, speed0, 0.0, 0.0, 0.0];
        let mut regime = if m.depth(0.0, &y, &surface).unwrap_or(1.0) > 0.0 {
            Regime::Cutting
        } else {
            Regime::OffBottom
        };
        if let Some(r) = &config.resume {
            let scale = r.psi / params.psi;
            let scale = if scale.is_finite() { scale } else { 1.0 };
            for i in 0..integrator::DIM {
                y[i] = r.state[i] * scale;
            }
            surface = r.surface.shifted(0.0, 0.0, scale);
            regime = r.regime;
            if regime == Regime::Stuck {
                y[3] = m.rest_dphi();
            }
        } else if regime == Regime::Cutting {
            // the perturbed start may jump in value and slope from the steady past
            surface.set_right_limit(m.position(0.0, &y), m.path_slope(&y), f64::NAN, 0);
        }
        let f0 = m
            .rhs(0.0, &y, regime, &surface)
            .ok_or_else(|| lookup_error(&m, 0.0, &y, regime, &surface))?;
        let theta0 = m.angle(0.0, &y);
        let mut sim = Self {
            stored_start: energy::stored(&m, &y),
            magnitudes_start: energy::magnitudes(&m, &y),
            motion_peak: energy::motion(&m, &y),
            tracker: settle::Tracker::new(
                config.settle,
                params.nu,
                params.psi,
                config.axial_boundary == AxialBoundary::HookLoad,
                &y,
            ),
            m,
            config: config.clone(),
            max_nodes: surface.len(),
            surface,
            t: 0.0,
            y,
            f0,
            regime,
            h: config.fixed_step.unwrap_or(RESTART_STEP),
            samples: Vec::new(),
            events: Vec::new(),
            steps: 0,
            rejected: 0,
            next_sample: 0.0,
            energy: EnergyBalance::default(),
            angle_log: AngleLog::new(0.0, theta0),
            stick_onset: 0.0,
            recut_path: Vec::new(),
            zero_steps: 0,
            break_floor: None,
            stuck: None,
            piece_nodes: None,
            to_ceiling: None,
            settled: None,
            stop: None,
        };
        sim.hold_lookups();
        Ok(sim)
    }

    /// Current τ.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current regime.
    pub fn regime(&self) -> Regime {
        self.regime
    }

    /// The energy balance so far (without the stored energies' change: see
    /// [`Self::energy_residuals`]).
    pub fn energy(&self) -> &EnergyBalance {
        &self.energy
    }

    /// The axial and torsional residuals of the energy balance from the start to now.
    pub fn energy_residuals(&self) -> (f64, f64) {
        let mut e = self.energy;
        let now = energy::stored(&self.m, &self.y);
        e.axial_stored_change = now.0 - self.stored_start.0;
        e.torsional_stored_change = now.1 - self.stored_start.1;
        (e.axial_residual(), e.torsional_residual())
    }

    /// One line on the current state: regime, bit speed over Ω, angle and front, state,
    /// depth, torque excess, step size and surface nodes (for logs).
    pub fn describe(&self) -> String {
        let m = &self.m;
        format!(
            "{:?} speed {:.3e} theta {:.6} front {:.6} u {:.4e} du {:.4e} phi {:.4e} dphi {:.4e} depth {:?} excess {:?} h {:.2e} nodes {}",
            self.regime,
            m.bit_speed(&self.y) / m.p.omega,
            m.angle(self.t, &self.y),
            self.surface.front(),
            self.y[0],
            self.y[1],
            self.y[2],
            self.y[3],
            m.depth(self.t, &self.y, &self.surface),
            m.depth(self.t, &self.y, &self.surface)
                .map(|d| m.excess(&self.y, d)),
            self.h,
            self.surface.len()
        )
    }

    /// Pin and bound the lookups of the next step ([`Pin`], [`Surface::set_ceiling`]) for the
    /// current state and regime; also before the derivative at a step's end is evaluated,
    /// which starts the next step (after a wrap of the lookup the previous step's pin would
    /// read the surface a spacing away).
    fn hold_lookups(&mut self) {
        let m = self.m;
        let theta = m.angle(self.t, &self.y);
        let front = self.surface.front();
        self.surface.set_pin(Pin::None);
        let pin = match self.regime {
            Regime::OffBottom => Pin::None,
            _ if self.surface.on_new_ground(theta) => Pin::NewGround,
            _ => Pin::From(
                self.recut_path
                    .last()
                    .map_or_else(|| self.surface.lookup_angle(theta), |n| n.theta),
            ),
        };
        // a stuck bit does not turn: its lookup is the one it had when it stuck, exactly (its
        // angle, Ωτ + ψφ, wobbles by rounding, which must not move it between the front's new
        // ground and its own track, nor across a jump of G at its stop)
        let pin = match (self.regime, self.stuck) {
            (Regime::Stuck, Some((held, _))) => held,
            (Regime::Stuck, None) => {
                self.surface.set_pin(pin);
                let held = Pin::At(self.surface.lookup_angle(theta));
                self.stuck = Some((held, theta));
                held
            }
            _ => {
                self.stuck = None;
                pin
            }
        };
        self.surface.set_pin(pin);
        // a bit in contact reads up to the next break ahead, the segment before it continued;
        // on its own track up to the front (the next wrap of its lookup) at the latest
        let ceiling = match self.regime {
            Regime::Cutting => {
                let l = self.surface.lookup_angle(theta);
                let next = self.surface.next_break(l, l + m.spacing).map(|b| b.0);
                match pin {
                    Pin::From(_) => Some(next.map_or(front, |b| b.min(front))),
                    _ => next,
                }
                .map(|c| (c, c - l))
            }
            _ => None,
        };
        self.surface.set_ceiling(ceiling.map(|c| c.0));
        self.to_ceiling = ceiling.map(|c| c.1);
    }

    /// Advance by one accepted step (rejected attempts included).
    pub fn step(&mut self) -> Result<StepOutcome> {
        if let Some(stop) = self.stop {
            return Ok(StepOutcome::Finished(stop));
        }
        if self.t >= self.config.duration {
            return Ok(self.finish(StopReason::Finished));
        }
        if self.steps.is_multiple_of(1000) {
            self.config.budget.check()?;
        }
        if self.steps >= self.config.max_steps {
            return Err(self.failure(&format!(
                "{} accepted steps without reaching tau = {}",
                self.steps, self.config.duration
            )));
        }
        let m = self.m;
        let theta = m.angle(self.t, &self.y);
        // the lookups are held for this step already (`new`, or the end of `accept`)
        // a stuck bit under a rigid top moves in closed form
        if self.regime == Regime::Stuck && m.stuck_in_closed_form() {
            let (height, _) = self
                .surface
                .under(theta)
                .ok_or_else(|| self.failure("surface lookup outside the stored blade spacing"))?;
            return self.step_stuck(height);
        }
        // after a rejection the step may not grow (Hairer–Nørsett–Wanner II.4, facmax = 1):
        // a step that just failed at a larger size would fail again
        let mut rejected_here = false;
        // whether a trial was already put just past a breaking point found in a rejected one
        let mut retried_to_break = false;
        // a trial that would cross the next breaking point of the lookup ends just past it,
        // unless the point is so near that the margin past it is within the rounding of the
        // angles or the step within that of τ (the trial then crosses it anyway)
        let theta_abs = m.angle(self.t, &self.y).abs().max(1.0);
        let aim = self
            .to_ceiling
            .filter(|&d| d * AIM_PAST > 64.0 * f64::EPSILON * theta_abs)
            .and_then(|d| aimed_step(d, m.bit_speed(&self.y), m.psi_s * self.f0[3]))
            .filter(|&h| h > 16.0 * STEP_ROUNDING * self.t.abs().max(1.0));
        let unaimed = self.h;
        let width = m.width();
        loop {
            // cap the rotation per step so that lookups stay in the stored surface
            let speed = m.bit_speed(&self.y).abs().max(1e-3 * m.p.omega);
            let cap = 0.25 * m.spacing / speed;
            let h_try = self.h.min(cap).min(self.config.duration - self.t);
            let aimed = aim.is_some_and(|a| a < h_try);
            let h_try = if aimed { aim.unwrap_or(h_try) } else { h_try };
            // the error the trial will make on the surface it reads, which the embedded
            // estimate misses (predicted); one that would pass a heavy join ends at it
            let (h_try, on_surface, at_join) =
                if self.regime == Regime::Cutting && self.config.fixed_step.is_none() {
                    self.surface_trial(h_try)
                } else {
                    (h_try, 0.0, false)
                };
            let aimed = aimed || at_join;
            let (regime, surface) = (self.regime, &self.surface);
            let heights = Heights::new(surface);
            let mut rhs = |tt: f64, yy: &State| m.rhs(tt, yy, regime, &heights);
            let Some((y1, f1, err, r1)) =
                dp5_step(&mut rhs, (self.t, &self.y, &self.f0), h_try, width)
            else {
                rejected_here = true;
                self.reject(0.5 * h_try)?;
                continue;
            };
            let err_norm = self.error_norm(&err, &y1);
            // f64::max drops NaN: a step that produced one is rejected explicitly
            let finite = y1.iter().chain(f1.iter()).all(|v| v.is_finite());
            let trial = Dense::new((&self.y, &self.f0), (&y1, &f1), &r1, h_try, width);
            let view = StepView {
                t: self.t,
                h: h_try,
                y0: &self.y,
                f0: &self.f0,
                y1: &y1,
                f1: &f1,
                dense: &trial,
            };

            // with the error on the surface read
            let err_norm = err_norm.max(on_surface);
            if (self.config.fixed_step.is_none() && err_norm > 1.0) || !finite {
                rejected_here = true;
                let shrunk = h_try * (0.9 * recip_fifth_root(err_norm)).max(0.2);
                // a breaking point inside the trial may be what failed it (the segment before
                // it continued, [`events::breaking_point`]): the next trial ends just past it,
                // once (failed again, the motion before it is what needs the shorter step)
                let past_break = (finite && !retried_to_break)
                    .then(|| events::breaking_point(&m, regime, &heights, &view))
                    .flatten()
                    .map(|f| f.s * h_try * (1.0 + PAST_BREAK))
                    // one the trial starts on (within rounding) is passed by the step ending
                    // on it, which a trial of length 0 cannot be
                    .filter(|&h| h < shrunk && h > 16.0 * STEP_ROUNDING * self.t.abs().max(1.0));
                retried_to_break |= past_break.is_some();
                self.reject(past_break.unwrap_or(shrunk))?;
                continue;
            }
            // a bit at rest that accelerates forward (Θ″ ∝ the torque excess > 0) cannot end
            // the step turning backwards without having turned forward first: the step is
            // too long to show it (the stop after would be found at s ≈ 0, the slip again,
            // without end)
            if regime == Regime::Cutting
                && !m.turning_forward(&self.y)
                && self.f0[3] > 0.0
                && m.bit_speed(&y1) < 0.0
                && h_try > 1e-12 * self.t.abs().max(1.0)
            {
                rejected_here = true;
                self.reject(0.25 * h_try)?;
                continue;
            }
            let found = events::locate(&m, regime, &heights, &view);

            // `part`: the fraction of the trial the step covers when it ends on the trial's
            // extension (whose end and length the path then reads), else a step of its own
            let (h_acc, y_new, f_new, r_new, part) = match found {
                // a breaking point of the lookup near the trial's end (an aimed trial meets
                // it at s ≈ 1/1.01): the step ends there on the trial's continuous extension,
                // which the crossing was located on (so it is on the point, no Newton
                // corrections). The extension takes the trial's end value and derivative, so
                // there it errs as the trial's end does (its interpolation error enters with
                // (1 − s)²): as a trial of its own to the point would, to (1/s)⁶. That trial
                // cost six evaluations of the right-hand side, the end's derivative here one
                // (89.6k of 99.5k hits over 1000 periods at the typical point)
                Some(Found {
                    s,
                    hit: Hit::Break { .. } | Hit::Wrap { .. },
                }) if s >= ENDS_ON_EXTENSION => {
                    let he = s * h_try;
                    let ye = trial.at(s);
                    let Some(fe) = rhs(self.t + he, &ye) else {
                        self.reject(0.5 * h_try)?;
                        continue;
                    };
                    (he, ye, fe, r1, Some(s))
                }
                Some(Found { s, hit }) => {
                    let mut he = s * h_try;
                    let Some((mut ye, mut fe, _, mut re)) =
                        dp5_step(&mut rhs, (self.t, &self.y, &self.f0), he, width)
                    else {
                        self.reject(0.5 * h_try)?;
                        continue;
                    };
                    // put the end on the hit by Newton's method on the step's length (the
                    // bisection ran on the step's continuous extension, not on the solution
                    // cut there)
                    for _ in 0..corrections(hit) {
                        let Some((g, rate)) = events::miss(
                            &m,
                            surface,
                            hit,
                            (self.t, &self.y),
                            (self.t + he, &ye, &fe),
                        ) else {
                            break;
                        };
                        let next = he - g / rate;
                        if !(next.is_finite() && next > 0.0 && next <= h_try)
                            || (next - he).abs() <= 4.0 * f64::EPSILON * (self.t + he).abs()
                        {
                            break;
                        }
                        let Some((y2, f2, _, r2)) =
                            dp5_step(&mut rhs, (self.t, &self.y, &self.f0), next, width)
                        else {
                            break;
                        };
                        (he, ye, fe, re) = (next, y2, f2, r2);
                    }
                    (he, ye, fe, re, None)
                }
                None => (h_try, y1, f1, r1, None),
            };
            self.count_zero_steps(found.is_some(), h_acc)?;
            let own;
            let path = Path::RungeKutta(match (part, found) {
                (Some(upto), _) => Extension {
                    dense: &trial,
                    upto,
                },
                (None, None) => Extension {
                    dense: &trial,
                    upto: 1.0,
                },
                (None, Some(_)) => {
                    own = Dense::new((&self.y, &self.f0), (&y_new, &f_new), &r_new, h_acc, width);
                    Extension {
                        dense: &own,
                        upto: 1.0,
                    }
                }
            });
            let outcome = self.accept(h_acc, (y_new, f_new), path, found.map(|f| f.hit))?;
            if self.config.fixed_step.is_none() {
                let grow = if rejected_here { 1.0 } else { 5.0 };
                self.h = h_try * (0.9 * recip_fifth_root(err_norm.max(1e-10))).clamp(0.2, grow);
                // a step shortened to meet a breaking point says nothing against the step
                // that was proposed (as a solver's stop times: SciPy, DifferentialEquations.jl)
                if aimed && !rejected_here {
                    self.h = self.h.max(unaimed);
                }
                if restarts(outcome, found) {
                    self.h = self.starting_step();
                }
            }
            return Ok(outcome);
        }
    }

    /// The local error a trial of length `h` makes on the surface it reads, against the
    /// tolerance `sk` (the worst of u′ and φ′), its lookups passing from `l_a` through
    /// `travel`: its norm, and the distance ahead of the first heavy join (one whose share
    /// alone is above the tolerance), if any.
    ///
    /// G enters the accelerations linearly (ν²u″ holds −(1 − κ)δ, φ″ holds −δ, δ = Z − G(ℓ)),
    /// so the step's error on it is that of its weights on the forcing G(ℓ(τ)), to leading
    /// order on a lookup moving at the mean speed w = travel/h: by the Peano kernels of the
    /// weights ([`integrator::peano`]) h⁴w³|J₃K₃(σ)| + h⁵w⁴|J₄K₄(σ)| for each join
    /// passed at σ, where d³G/dθ³ and d⁴G/dθ⁴ jump by J₃, J₄ ([`surface::Reading`]: the
    /// surface is C² at its nodes), and h⁶w⁵|G⁽⁵⁾∫K₄| over each quintic's stretch, up to the
    /// ceiling (beyond it a trial aimed at a break reads the continued segment over its last
    /// 1 %, where the kernels are below 2e-4 of their largest values). The
    /// embedded estimate, built on a smooth right-hand side, sees neither: across a join it
    /// misses a term of order 4, and over a quintic with large high-order coefficients its
    /// h⁵ and h⁶ terms cancel. Both are large where the previous blade cut its path while
    /// landing, slowing to a stick or leaving the rock (|J₃| up to 1e8 d₀/rad³ next to a
    /// landing's cusp; a stretch falling 6.7 d₀ in 2.4 mrad before a lift-off): such steps
    /// erred 50 to 130 times past the tolerance with an estimate of 0.3–0.85, and a few
    /// hundred of them carried most of a run's energy residual (1.0e-6 in a run of the
    /// whole-domain draw at rtol 1e-8).
    fn surface_error(&self, l_a: f64, travel: f64, h: f64, sk: &State) -> (f64, Option<f64>) {
        let p = &self.m.p;
        if !(travel > 0.0 && h > 0.0) {
            return (0.0, None);
        }
        let w = travel / h;
        let coupling = ((1.0 - p.kappa) / (p.nu * p.nu) / sk[1]).max(1.0 / sk[3]);
        let to = self
            .to_ceiling
            .map_or(l_a + travel, |c| (l_a + travel).min(l_a + c));
        let (third, step) = (h.powi(4) * w.powi(3) * coupling, h * w);
        let mut total = 0.0;
        let mut heavy = None;
        // the kernels at the last point they were needed (a stretch's end is the next join)
        let mut at: (f64, [f64; 3]) = (0.0, [0.0, 0.0, PEANO_A0]);
        let mut kernels = |sigma: f64| {
            if sigma != at.0 {
                at = (sigma, if sigma >= 1.0 { [0.0; 3] } else { peano(sigma) });
            }
            at.1
        };
        self.surface.read(l_a, to, |reading| match reading {
            Reading::Join {
                theta,
                third: j3,
                fourth: j4,
            } => {
                let k = kernels((theta - l_a) / travel);
                let e = third * ((j3 * k[0]).abs() + step * (j4 * k[1]).abs());
                if e > 1.0 && heavy.is_none() {
                    heavy = Some(theta - l_a);
                }
                total += e;
            }
            Reading::Stretch { from, to, fifth } => {
                let a = kernels((from - l_a) / travel)[2];
                let b = kernels((to - l_a) / travel)[2];
                total += third * step * step * (fifth * (b - a)).abs();
            }
        });
        (total, heavy)
    }

    /// The trial to take in place of one of length `h` from the current state, and the
    /// error it will make on the surface it reads ([`Self::surface_error`], on Θ's
    /// second-order Taylor polynomial): the same trial, or, if it would pass a heavy join,
    /// the trial to that join (`true`). No margin is needed: the kernels vanish at both ends
    /// (a trial that falls short of the join by the polynomial's O(h³) leaves the next one to
    /// pass it at σ ≈ 0, K₃ ≈ −0.015σ³).
    fn surface_trial(&self, h: f64) -> (f64, f64, bool) {
        let (m, y) = (&self.m, &self.y);
        let (speed, accel) = (m.bit_speed(y), m.psi_s * self.f0[3]);
        if speed <= 0.0 {
            return (h, 0.0, false);
        }
        let l_a = self.surface.lookup_angle(m.angle(self.t, y));
        let sk = self.tolerances(y, y);
        let error = |h: f64| self.surface_error(l_a, speed * h + 0.5 * accel * h * h, h, &sk);
        let (e, heavy) = error(h);
        match heavy
            .and_then(|d| reach_step(d, speed, accel))
            .filter(|&a| a < h && a > 16.0 * STEP_ROUNDING * self.t.abs().max(1.0))
        {
            Some(a) => (a, error(a).0, true),
            None => (h, e, false),
        }
    }

    /// The step's error relative to the tolerance (≤ 1: accepted), see [`Self::tolerances`].
    fn error_norm(&self, err: &State, y1: &State) -> f64 {
        // the components beyond the step's width carry no error (`dp5_step`)
        let n = match self.m.width() {
            integrator::Width::String => 4,
            integrator::Width::WithTop => integrator::DIM,
        };
        let sk = self.tolerances(&self.y, y1);
        (0..n).map(|i| err[i].abs() / sk[i]).fold(0.0, f64::max)
    }

    /// The tolerance of each component over a step from `a` to `b`: atol + rtol·(the
    /// amplitude of its oscillator in phase space at either end), the axial max(|u|, ν|u′|)
    /// (u′ scaled back by 1/ν), the torsional max(|φ|, |φ′|) and the top drive's
    /// max(|φ_t|, |φ_t′|), |w|. A velocity passing zero while its position is at an extreme is
    /// held to the oscillation's size, not to its own vanishing value (which would force
    /// steps far below what the motion needs at every turning point).
    fn tolerances(&self, a: &State, b: &State) -> State {
        let nu = self.m.p.nu;
        let amp = |y: &State| {
            [
                y[0].abs().max(nu * y[1].abs()),
                y[2].abs().max(y[3].abs()),
                y[4].abs().max(y[5].abs()),
                y[6].abs(),
            ]
        };
        let (a, b) = (amp(a), amp(b));
        let scale = |k: usize| a[k].max(b[k]);
        let (atol, rtol) = (self.config.atol, self.config.rtol);
        [
            atol + rtol * scale(0),
            atol + rtol * scale(0) / nu,
            atol + rtol * scale(1),
            atol + rtol * scale(1),
            atol + rtol * scale(2),
            atol + rtol * scale(2),
            atol + rtol * scale(3),
        ]
    }

    /// The first step after a change of regime or a jump of the surface under the bit
    /// (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4, "starting step size"): from the
    /// sizes of y and y′ and an explicit Euler probe of y″, the step whose local error
    /// would be about the tolerance for a method of order 5; never above the step in use.
    fn starting_step(&self) -> f64 {
        let (t, y, f0) = (self.t, &self.y, &self.f0);
        let sk = self.tolerances(y, y);
        let (d0, d1) = (weighted_max(y, &sk), weighted_max(f0, &sk));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(self.h);
        let mut probe = *y;
        for i in 0..integrator::DIM {
            probe[i] += h0 * f0[i];
        }
        let Some(f1) = self.m.rhs(t + h0, &probe, self.regime, &self.surface) else {
            return RESTART_STEP.min(self.h);
        };
        let mut df = [0.0; integrator::DIM];
        for i in 0..integrator::DIM {
            df[i] = (f1[i] - f0[i]) / h0;
        }
        let d2 = weighted_max(&df, &sk);
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            // the sixth root, as a cube root's square root (a fraction of powf's cost)
            (0.01 / d1.max(d2)).cbrt().sqrt()
        };
        (100.0 * h0).min(h1).min(self.h)
    }

    /// Events that keep coming back without time passing (a blade on a jump of the rock
    /// surface, landing and lifting off in turn): a stated failure, not a hang.
    fn count_zero_steps(&mut self, event: bool, h: f64) -> Result<()> {
        if event && h <= 1e-13 * self.t.abs().max(1.0) {
            self.zero_steps += 1;
            if self.zero_steps > 1000 {
                return Err(self.failure(
                    "events alternate without time passing (the blade sits on a jump of the rock surface)",
                ));
            }
        } else {
            self.zero_steps = 0;
        }
        Ok(())
    }

    /// One closed-form piece of a stuck phase ([`stuck`]): to the slip or lift-off if it comes
    /// within the piece, else a piece further.
    fn step_stuck(&mut self, height: f64) -> Result<StepOutcome> {
        let m = self.m;
        let motion = StuckMotion::new(&m, self.t, &self.y, height);
        let len = motion.piece().min(self.config.duration - self.t);
        let found = motion.first_event(&m, len);
        let h = found.map_or(len, |(s, _)| s);
        self.count_zero_steps(found.is_some(), h)?;
        if self.piece_nodes.is_none_or(|p| p.end.span() != h) && h == motion.piece() {
            self.piece_nodes = Some(PieceNodes::new(&motion, h));
        }
        let y1 = match self.piece_nodes {
            Some(p) if p.end.span() == h => motion.state_by(h, p.end),
            _ => motion.state(h),
        };
        let f1 = motion.derivative(h, &y1);
        let hit = found.map(|(_, lifted)| {
            Hit::Event(if lifted {
                EventKind::LiftOff
            } else {
                EventKind::StickEnd
            })
        });
        let outcome = self.accept(h, (y1, f1), Path::Stuck(&motion), hit)?;
        if matches!(outcome, StepOutcome::Event(_)) && self.config.fixed_step.is_none() {
            self.h = self.starting_step();
        }
        Ok(outcome)
    }

    /// Put the end `y` (derivative `f`) of a landing or lift-off that misses δ = 0 by `d`
    /// (≤ 1e-6) on δ = 0: first along its motion (the state by `f`, Z and Θ also by the
    /// frame's advance) by the Δτ = −d/δ′ that closes the miss, where that is within the
    /// rounding of τ, then u by what is left.
    ///
    /// On a steep face of the surface (a wall a stick left, G′ 1e4–1e8, read at Θ′ up to 840
    /// rad/τ) δ′ is so large that the Newton corrections on the step's length stop one
    /// rounding of τ from δ = 0, d up to 1e-6; moved onto it by u alone, each such landing
    /// changed the axial energy by (∂E/∂u)·d, up to 4e-7, unbooked (a draw whose bit spins off
    /// bottom and lands 112 times summed them to 8e-7). Moved along the motion, the energy
    /// changes by its power times Δτ ~ 1e-16 (booked nowhere, 1e-13); what is left to u is the
    /// rounding of Θ = Ωτ + ψφ on the face (1e-6 of depth at G′ = 1e8).
    fn onto_contact(&self, t: f64, y: &mut State, f: &State, d: f64) {
        let m = &self.m;
        // the rate of δ along the motion; Δτ within the rounding of τ, or no move
        let dt = self
            .surface
            .under(m.angle(t, y))
            .map(|(_, slope)| -d / (m.axial_speed(y) - slope * m.bit_speed(y)))
            .filter(|dt| dt.is_finite() && dt.abs() <= 16.0 * f64::EPSILON * t.abs().max(1.0));
        let mut left = d;
        if let Some(dt) = dt {
            // the state along its derivative, and u and φ also by the frame's advance (Z =
            // NΩτ/2π + u and Θ = Ωτ + ψφ move on with τ, which is held: Δτ is below its
            // rounding); kept if it brings the end nearer δ = 0
            let mut moved = *y;
            for i in 0..integrator::DIM {
                moved[i] += f[i] * dt;
            }
            moved[0] += m.advance * dt;
            if m.psi_s > 0.0 {
                moved[2] += m.p.omega / m.psi_s * dt;
            }
            if let Some(l) = m.depth(t, &moved, &self.surface)
                && l.abs() < d.abs()
            {
                (*y, left) = (moved, l);
            }
        }
        y[0] -= left;
    }

    fn reject(&mut self, h: f64) -> Result<()> {
        self.rejected += 1;
        self.h = h;
        if h < STEP_ROUNDING * self.t.abs().max(1.0) {
            return Err(self.failure("the step size fell below rounding"));
        }
        Ok(())
    }

    /// Book an accepted step of length `h` ending at `y1` (at an event or breaking point if
    /// `hit`), write the surface, switch the regime.
    fn accept(
        &mut self,
        h: f64,
        (y1, f1): (State, State),
        path: Path,
        hit: Option<Hit>,
    ) -> Result<StepOutcome> {
        let m = self.m;
        let (t0, y0, f0) = (self.t, self.y, self.f0);
        let t1 = t0 + h;
        let regime = self.regime;
        // a motion that has grown without bound is stated as such before its energies
        // overflow (they go as u², beyond 1e308 from |u| ~ 1e154 on, and the balance of
        // non-finite terms would read as none): an axial-only bit bouncing at Ψ = 0, κ 0.5,
        // ν 0.01, Ω 1 grew as e^{0.4τ} through 12,000 lift-offs to u ~ 1e184 by τ 1000
        if y1[0].abs() > MAX_AXIAL_EXCURSION {
            return Err(self.failure(&format!(
                "the axial motion grew without bound: u = {:.3e} at tau = {t1} exceeds \
                 {MAX_AXIAL_EXCURSION:e} d0 (nothing in the model limits its growth here)",
                y1[0]
            )));
        }
        // the step's path at fractions of it: for the works the continuous extension, for
        // the samples and the section crossings the cubic Hermite of the ends; a closed-form
        // stuck phase is read exactly by all three
        let nodes = self.piece_nodes.filter(|p| p.end.span() == h);
        let continuous = |i: usize, s: f64| match (path, nodes) {
            (Path::RungeKutta(e), _) => e.at(s),
            (Path::Stuck(motion), Some(p)) => motion.state_by(s * h, p.nodes[i]),
            (Path::Stuck(motion), None) => motion.state(s * h),
        };
        let interpolated = |s: f64| match path {
            Path::RungeKutta(_) => hermite(&y0, &f0, &y1, &f1, h, s),
            Path::Stuck(motion) => motion.state(s * h),
        };
        // works and samples over the step, on the surface as it was during the step; a stuck
        // piece spans up to a quarter period of its fastest oscillation, over which the
        // 8-point Gauss rule errs by ~1e-15 of the piece's work (`stuck`; the 4-point rule
        // erred by ~1e-7 over an eighth, which on a fast axial bounce, ν = 0.01, summed over
        // hundreds of sticks showed as 7e-7 of the balance)
        let rule: &[(f64, f64)] = match path {
            Path::RungeKutta(_) => &energy::GAUSS[..],
            Path::Stuck(_) => &STUCK_GAUSS[..],
        };
        self.energy
            .add_step(&m, regime, &self.surface, (t0, h), rule, &continuous);
        self.record_samples(t0, h, &interpolated);
        let observed = self.tracker.observe((t0, h), &y0, &y1, &interpolated);
        self.surface.set_ceiling(None);
        let mut y1 = y1;
        // a stuck bit is where it stuck: Θ = Ωτ + ψφ held exactly, not drifting by the
        // rounding of τ and φ summed over the steps of a long stick (which would carry it off
        // the front, onto its own track)
        if let (Regime::Stuck, Some((_, angle))) = (regime, self.stuck)
            && m.psi_s > 0.0
        {
            y1[2] = (angle - m.p.omega * t1) / m.psi_s;
        }
        let mut jump_floor = None;
        // land exactly on the event or on the far side of the breaking point
        match hit {
            Some(Hit::Event(EventKind::LiftOff | EventKind::Landing)) => {
                // a continuous crossing lands on δ = 0 exactly; a jump of δ (the blade meeting a
                // ledge of the surface, or passing a drop) is left as it is
                if let Some(d) = m.depth(t1, &y1, &self.surface)
                    && d.abs() <= 1e-6
                {
                    self.onto_contact(t1, &mut y1, &f1, d);
                }
                // an event on a jump of the previous blade's track (a drop that lifts the bit
                // off, a ledge it lands on): the blade is past the jump, so later lookups read
                // its far side — off bottom by a nudge of a few ulps (no floor there, the bit
                // may turn back), in contact by the floor below (as after a breaking point);
                // read from the near side the depth flips back and the events alternate. Past
                // the last jump within rounding of the lookup: where passes over the own track
                // piled their joins at the window's start (six nodes within 2e-12 rad, jumps
                // of G from 8.46 to 4.88 to 6.66 d0 between), the first of them was below the
                // lookup and the landing, read from below the next, lifted off again at once
                // (N 1, nu 0.012, kappa 0.70, Psi 48, Omega 0.093, hook load, u(0) 0.3: a
                // run of the whole-domain draw failed at tau 207.7)
                // At Ψ = 0 the angle is Ωτ and cannot be nudged: the floor alone holds the
                // lookups past the jump, off bottom too (the bit never turns back there).
                if m.bit_speed(&y1) > 0.0 {
                    let theta = m.angle(t1, &y1);
                    let l = self.surface.lookup_angle(theta);
                    let tol = 64.0 * f64::EPSILON * l.abs().max(1.0);
                    if let Some(angle) = self.surface.last_jump_within(l - 2.0 * tol, l + tol) {
                        let target = match hit {
                            Some(Hit::Event(EventKind::LiftOff)) if m.psi_s > 0.0 => {
                                angle + 4.0 * f64::EPSILON * angle.abs().max(1.0)
                            }
                            _ => {
                                jump_floor = Some(angle);
                                angle
                            }
                        };
                        if l < target && m.psi_s > 0.0 {
                            y1[2] += (target - l) / m.psi_s;
                        }
                    }
                }
            }
            Some(Hit::Event(EventKind::StickStart)) => y1[3] = m.rest_dphi(),
            Some(Hit::Wrap { angle, forward }) if m.psi_s > 0.0 => {
                // on the far side in floating point (Θ = Ωτ + ψφ rounds): the lookup counts
                // the wrap as passed exactly from its angle on
                let ulp = 4.0 * f64::EPSILON * angle.abs().max(1.0);
                for _ in 0..8 {
                    let theta = m.angle(t1, &y1);
                    if forward && theta < angle {
                        y1[2] += (angle - theta + ulp) / m.psi_s;
                    } else if !forward && theta >= angle {
                        y1[2] -= (theta - angle + ulp) / m.psi_s;
                    } else {
                        break;
                    }
                }
            }
            Some(Hit::Break { angle, .. }) if m.psi_s > 0.0 => {
                let theta_a = m.angle(t0, &y0);
                let l_a = self.surface.lookup_angle(theta_a);
                let l_end = l_a + (m.angle(t1, &y1) - theta_a);
                if l_end < angle {
                    y1[2] += (angle - l_end) / m.psi_s;
                }
            }
            _ => {}
        }
        // a blade re-cutting its own track whose step ended on another hit at a wrap of the
        // lookup and on its far side (a break put on the track's end, nudged forward): it has
        // passed the wrap all the same, and what a wrap ends ends here (its pass, the floor of
        // the lookup before it); else the pass's lookup stayed pinned a spacing ahead of what
        // its angle reads
        let (theta_a, theta_b) = (m.angle(t0, &y0), m.angle(t1, &y1));
        let passed_wrap = regime == Regime::Cutting
            && m.psi_s > 0.0
            && !matches!(hit, Some(Hit::Wrap { .. }))
            && !self.surface.on_new_ground(theta_a)
            && self.surface.wrap_count(theta_b) < self.surface.wrap_count(theta_a);
        // past a forward wrap the lookup starts a new pass at the window's start, where each
        // pass over the own track leaves the jump of its join (`Surface::recut`): two passes'
        // joins an ulp or two apart (2e-13 rad seen) read from between them put a step on a
        // jump of G of a whole cut's depth that no break marks (it is within rounding of the
        // start), 7 rejections and 7e-4 of torsional energy lost at every wrap of a bit
        // re-cutting its track at 60 rad/τ. Held on a floor there, lookups read beyond all of
        // them ([`Surface::set_floor`]). The same past the last wrap, W₀, onto new ground
        // (k = −1, ℓ = Θ − 2π/N): three joins within 6 ulps there, passed as one break, left
        // the lookup on the first, and the next step straddled a jump of 0.12 d₀ at an error
        // linear in its length, 11 rejections and 3e-4 of the axial energy (κ 0.5, Ψ 1.5,
        // Ω 0.3 at τ 284).
        let wrap_floor = if regime == Regime::Cutting
            && m.psi_s > 0.0
            && (passed_wrap || matches!(hit, Some(Hit::Wrap { forward: true, .. })))
        {
            Some(theta_b + self.surface.wrap_count(theta_b) * m.spacing)
        } else {
            None
        };
        self.break_floor = match hit {
            _ if wrap_floor.is_some() => wrap_floor,
            _ if passed_wrap => None,
            Some(Hit::Break { angle, .. }) => Some(angle),
            _ => jump_floor,
        };
        // write the surface
        let level = match hit {
            Some(Hit::Event(_)) => 0,
            Some(Hit::Wrap { .. }) => 1,
            _ if passed_wrap => 1,
            Some(Hit::Break { level, .. }) if level < surface::LAST_LEVEL => level + 1,
            _ => SMOOTH,
        };
        let front = self.surface.front();
        match regime {
            Regime::Cutting => {
                let end = Cut {
                    theta: theta_b,
                    value: m.position(t1, &y1),
                    slope: m.path_slope(&y1),
                    curvature: m.path_curvature(&y1, &f1),
                    level,
                };
                if self.surface.on_new_ground(theta_a) {
                    self.surface.append_cut(end);
                } else {
                    // the lookup angle carried from the previous step, not recomputed (rounding
                    // would put it on the wrong side of the jump the blade leaves behind it)
                    let l_a = self
                        .recut_path
                        .last()
                        .map_or_else(|| self.surface.lookup_angle(theta_a), |n| n.theta);
                    if self.recut_path.is_empty() {
                        let (slope, curvature) = if m.bit_speed(&y0) > 0.0 {
                            (m.path_slope(&y0), m.path_curvature(&y0, &f0))
                        } else {
                            (f64::NAN, f64::NAN)
                        };
                        self.recut_path.push(Cut {
                            theta: l_a,
                            value: m.position(t0, &y0),
                            slope,
                            curvature,
                            level: 0,
                        });
                    }
                    let l_b = (l_a + (theta_b - theta_a)).min(front);
                    self.recut_path.push(Cut { theta: l_b, ..end });
                }
            }
            Regime::OffBottom => self.surface.copy_ahead(theta_b),
            Regime::Stuck => {}
        }
        // a re-cutting pass ends where the blade leaves the rock, passes a wrap of the lookup
        // (its track continues at the other end of the window) or reaches the front
        if matches!(hit, Some(Hit::Event(EventKind::LiftOff) | Hit::Wrap { .. }))
            || passed_wrap
            || self.surface.on_new_ground(theta_b)
        {
            self.end_recut();
        }
        self.surface.forget();
        self.max_nodes = self.max_nodes.max(self.surface.len());
        self.angle_log.push(t1, theta_b, 1.5 * m.spacing);
        self.t = t1;
        self.y = y1;
        self.steps += 1;
        let (ma, mt) = energy::motion(&m, &y1);
        self.motion_peak = (self.motion_peak.0.max(ma), self.motion_peak.1.max(mt));
        if let Some(s) = observed
            && self.settled.is_none()
        {
            self.settled = Some(s);
        }
        let mut outcome = StepOutcome::Step(t1);
        if let Some(Hit::Event(kind)) = hit {
            outcome = self.switch(kind);
        }
        // the next step's lookups (and f0 below) stay on a passed break's far side; off
        // bottom the bit may turn back, so no floor
        self.surface.set_floor(match self.regime {
            Regime::OffBottom if m.psi_s > 0.0 => None,
            _ => self.break_floor,
        });
        // a Runge–Kutta step that ended on no hit ends where its last stage was evaluated, on
        // the surface as it is now (the cut is written at the front or kept aside, and the
        // regime is the same): that stage is y′ there (first same as last)
        self.hold_lookups();
        self.f0 = match (hit, path) {
            (None, Path::RungeKutta(_)) => f1,
            _ => m
                .rhs(self.t, &self.y, self.regime, &self.surface)
                .ok_or_else(|| self.failure("surface lookup outside the stored blade spacing"))?,
        };
        if self.regime == Regime::Stuck
            && m.stall_certificate_applies()
            && let Some(depth) = m.depth(self.t, &self.y, &self.surface)
        {
            let stuck = contact::StuckAxial {
                nu: m.p.nu,
                c_axial: m.p.c_axial,
                kappa: m.p.kappa,
                spring: m.spring,
                psi: m.p.psi,
                advance: m.advance,
                u: self.y[0],
                du: self.y[1],
                depth,
                excess: m.excess(&self.y, depth),
            };
            if contact::stall_certain(&stuck) {
                return Ok(self.finish(StopReason::Stalled {
                    onset: self.stick_onset,
                    decided: self.t,
                    depth,
                }));
            }
        }
        if self.config.until_settled
            && let Some(s) = self.settled
        {
            return Ok(self.finish(StopReason::Settled { time: s.time }));
        }
        Ok(outcome)
    }

    /// The regime change at an event located at the current state.
    fn switch(&mut self, kind: EventKind) -> StepOutcome {
        let m = self.m;
        let (t, theta) = (self.t, m.angle(self.t, &self.y));
        let push = |events: &mut Vec<Event>, kind| {
            let e = Event { time: t, kind };
            events.push(e);
            e
        };
        let depth = m.depth(t, &self.y, &self.surface).unwrap_or(0.0);
        match kind {
            EventKind::StickStart => {
                // at rest in contact: held if the string torque is within the capacity
                if m.excess(&self.y, depth) <= 0.0 {
                    self.regime = Regime::Stuck;
                    self.stick_onset = t;
                    return StepOutcome::Event(push(&mut self.events, kind));
                }
                // it only touched zero speed: it accelerates on
                StepOutcome::Step(t)
            }
            EventKind::StickEnd => {
                self.regime = Regime::Cutting;
                if self.surface.on_new_ground(theta) {
                    // the cut restarts from rest, deeper if the bit indented while stuck
                    self.surface
                        .set_right_limit(m.position(t, &self.y), f64::NAN, f64::NAN, 0);
                }
                StepOutcome::Event(push(&mut self.events, kind))
            }
            EventKind::LiftOff => {
                self.regime = Regime::OffBottom;
                self.surface.mark_front(0);
                StepOutcome::Event(push(&mut self.events, kind))
            }
            EventKind::Landing => {
                let e = push(&mut self.events, kind);
                if m.bit_speed(&self.y) > 0.0 {
                    self.regime = Regime::Cutting;
                    if self.surface.on_new_ground(theta) {
                        // near rest the path is near-vertical: take the secant instead
                        let slope = if m.bit_speed(&self.y) > 1e-3 * m.p.omega {
                            m.path_slope(&self.y)
                        } else {
                            f64::NAN
                        };
                        self.surface
                            .set_right_limit(m.position(t, &self.y), slope, f64::NAN, 0);
                    }
                    return StepOutcome::Event(e);
                }
                // landing while turning backwards: the blades catch, the rotation stops
                let w = m.bit_speed(&self.y);
                self.energy.torsional_impact_loss += 0.5 * w * w;
                self.y[3] = m.rest_dphi();
                if m.excess(&self.y, depth) > 0.0 {
                    self.regime = Regime::Cutting;
                } else {
                    self.regime = Regime::Stuck;
                    self.stick_onset = t;
                    push(&mut self.events, EventKind::StickStart);
                }
                StepOutcome::Event(e)
            }
        }
    }

    fn record_samples(&mut self, t0: f64, h: f64, path: &dyn Fn(f64) -> State) {
        let m = self.m;
        let t1 = t0 + h;
        let heights = Heights::new(&self.surface);
        while self.next_sample <= t1 + 1e-15 && self.next_sample <= self.config.duration {
            let ts = self.next_sample;
            let s = ((ts - t0) / h).clamp(0.0, 1.0);
            let y = path(s);
            let depth = m.depth(ts, &y, &heights).unwrap_or(0.0);
            let contact_depth = if self.regime == Regime::OffBottom {
                0.0
            } else {
                depth
            };
            let (weight, torque) = m.contact_forces(self.regime, &y, contact_depth);
            let theta = m.angle(ts, &y);
            let delay = self
                .surface
                .on_new_ground(theta)
                .then(|| self.angle_log.delay_at(ts, theta - m.spacing))
                .flatten();
            self.samples.push(Sample {
                t: ts,
                u: y[0],
                du: y[1],
                phi: y[2],
                dphi: y[3],
                depth,
                weight,
                torque,
                bit_speed: m.bit_speed(&y) / m.p.omega,
                top_speed: m.top_speed(&y) / m.p.omega,
                motor_torque: m.motor_torque(&y),
                regime: self.regime,
                delay,
            });
            self.next_sample += self.config.output_interval;
        }
    }

    /// Write a finished re-cutting pass into the surface.
    fn end_recut(&mut self) {
        if !self.recut_path.is_empty() {
            self.surface.recut(&self.recut_path);
            self.recut_path.clear();
        }
    }

    fn finish(&mut self, stop: StopReason) -> StepOutcome {
        self.stop = Some(stop);
        StepOutcome::Finished(stop)
    }

    fn failure(&self, what: &str) -> Error {
        lookup_error_with(&self.m, self.t, &self.y, self.regime, &self.surface, what)
    }

    /// The run so far as a [`Trajectory`].
    pub fn into_trajectory(mut self) -> Trajectory {
        self.end_recut();
        let m = self.m;
        let (a, t) = energy::stored(&m, &self.y);
        let mut energy = self.energy;
        energy.axial_stored_change = a - self.stored_start.0;
        energy.torsional_stored_change = t - self.stored_start.1;
        let (ma, mt) = energy::magnitudes(&m, &self.y);
        energy.set_rounding(
            (ma + self.magnitudes_start.0, mt + self.magnitudes_start.1),
            self.steps,
        );
        (energy.axial_motion_peak, energy.torsional_motion_peak) = self.motion_peak;
        let (theta_end, z_end) = (m.angle(self.t, &self.y), m.position(self.t, &self.y));
        let y = self.y;
        let final_state = Resume {
            state: y,
            regime: self.regime,
            surface: self
                .surface
                .shifted(theta_end - m.psi_s * y[2], z_end - y[0], 1.0),
            psi: m.p.psi,
        };
        Trajectory {
            samples: self.samples,
            events: self.events,
            stop: self.stop.unwrap_or(StopReason::Finished),
            settled: self.settled,
            steps: self.steps,
            rejected: self.rejected,
            max_surface_nodes: self.max_nodes,
            energy,
            rtol: self.config.rtol,
            reruns: 0,
            final_state,
        }
    }
}

/// Simulate from the steady state with u(0) = `config.perturbation` (or from
/// `config.resume`) to `config.duration`, or until settled.
///
/// With an energy target (`config.energy_target`, by default 1e-6) a run whose energy
/// balance misses it by more than rounding ([`EnergyBalance::integration_residual`]) is run
/// again from its start, at most [`MAX_RERUNS`] times, at the tolerance that brings the
/// residual to [`RERUN_AIM`] of the target if it is proportional to the tolerance (global
/// error is: the run's per-step errors, ∝ rtol^(6/5) for the 5th-order solution, over steps
/// ∝ rtol^(−1/5)), and no tighter than [`MIN_RTOL`]. The tighter run is returned; it stops
/// where a rerun did not halve the residual (it is not the integration's). `Trajectory::rtol`
/// and `Trajectory::reruns` say what was done, and a residual still above the target is
/// reported as it is.
pub fn simulate(params: &DimensionlessParams, config: &SimulationConfig) -> Result<Trajectory> {
    let mut run = simulate_once(params, config)?;
    let Some(target) = config.energy_target else {
        return Ok(run);
    };
    if config.fixed_step.is_some() {
        return Ok(run);
    }
    let mut tightened = config.clone();
    while run.reruns < MAX_RERUNS {
        let residual = run.energy.integration_residual();
        // NaN (an overflowed balance) is never retried
        if residual.is_nan() || residual <= target || run.rtol <= MIN_RTOL {
            break;
        }
        let factor = (RERUN_AIM * target / residual).max(MIN_RTOL / run.rtol);
        tightened.rtol = run.rtol * factor;
        tightened.atol *= factor;
        let reruns = run.reruns + 1;
        run = simulate_once(params, &tightened)?;
        run.reruns = reruns;
        let now = run.energy.integration_residual();
        if now.is_nan() || now >= 0.5 * residual {
            break;
        }
    }
    Ok(run)
}

/// The default energy target ([`SimulationConfig::energy_target`]): the residual the
/// simulation's tests hold every run to.
pub const DEFAULT_ENERGY_TARGET: f64 = 1e-6;
/// The loosest energy target accepted: above it the balance no longer checks the
/// integration.
pub const MAX_ENERGY_TARGET: f64 = 1e-2;
/// Most reruns [`simulate`] makes for the energy target.
pub const MAX_RERUNS: usize = 2;
/// The fraction of the energy target a rerun aims at.
pub const RERUN_AIM: f64 = 0.3;
/// The tightest relative tolerance of a rerun (the CLI's `--rtol` range ends there too).
pub const MIN_RTOL: f64 = 1e-12;

/// One run at `config`'s tolerance.
fn simulate_once(params: &DimensionlessParams, config: &SimulationConfig) -> Result<Trajectory> {
    let mut sim = Simulator::new(params, config)?;
    while !matches!(sim.step()?, StepOutcome::Finished(_)) {}
    Ok(sim.into_trajectory())
}

fn lookup_error(m: &Model, t: f64, y: &State, regime: Regime, s: &Surface) -> Error {
    lookup_error_with(
        m,
        t,
        y,
        regime,
        s,
        "surface lookup outside the stored blade spacing",
    )
}

fn lookup_error_with(
    m: &Model,
    t: f64,
    y: &State,
    regime: Regime,
    s: &Surface,
    what: &str,
) -> Error {
    let theta = m.angle(t, y);
    Error::SimulationFailed {
        time: t,
        reason: format!(
            "{what} ({regime:?}, bit speed {:.6}·Omega, angle {theta:.6} vs front {:.6}, u = {:.6e}, phi = {:.6e}, depth {})",
            m.bit_speed(y) / m.p.omega,
            s.front(),
            y[0],
            y[2],
            m.depth(t, y, s)
                .map_or("undefined".into(), |d| format!("{d:.6e}")),
        ),
    }
}

/// x^(−1/5) for the step-size factor (Hairer–Nørsett–Wanner I, II.4), to 2e-11: for the
/// error norms a step meets (1e-30 to 1e30) four Newton iterations y ← y(6 − xy⁵)/5 from the
/// estimate that divides the exponent's bits by −5 (a quarter of `powf`'s cost, which was
/// 1.7 % of a run at the typical point), else `powf`.
fn recip_fifth_root(x: f64) -> f64 {
    // the bits of 1.0, times 1 + 1/5: the estimate is exact at x = 1 and within 6 % over the
    // range
    const K: u64 = 0x3FF0_0000_0000_0000 / 5 * 6;
    if !(1e-30..=1e30).contains(&x) {
        return x.powf(-0.2);
    }
    let mut y = f64::from_bits(K - x.to_bits() / 5);
    for _ in 0..4 {
        let y2 = y * y;
        y *= (6.0 - x * y2 * y2 * y) * 0.2;
    }
    y
}

/// max |v_i|/sk_i.
fn weighted_max(v: &State, sk: &State) -> f64 {
    (0..integrator::DIM)
        .map(|i| v[i].abs() / sk[i])
        .fold(0.0, f64::max)
}

/// How far past the breaking point a trial aimed at it ends (a fraction of its length): the
/// prediction below errs by O(h³) of Θ‴, far less than this, so the trial crosses it and the
/// crossing is located ([`events::locate`]); the stages past it read the segment before it
/// continued over one part in a hundred of the step.
const AIM_PAST: f64 = 1e-2;

/// The least fraction of a trial at which a breaking point it meets ends the step on the
/// trial's continuous extension (below it, a trial of its own to the point): the extension
/// takes the trial's end value and derivative, so there it errs as the trial's end, plus
/// (1 − s)² of its mid-step interpolation error (4e-4 at this bound, 1e-4 at an aimed trial's
/// 1/1.01): as a trial of its own to the point, to (1/s)⁶ ≤ 1.13.
const ENDS_ON_EXTENSION: f64 = 0.98;

/// The step that takes a bit at speed Θ′ = `speed` and acceleration Θ″ = `accel` through the
/// rotation `to_ceiling` to its next breaking point, by Θ's Taylor polynomial of second order,
/// and [`AIM_PAST`] beyond (`None` if the bit does not get there on that polynomial).
///
/// A trial that crosses the point reads the segment before it continued past it
/// ([`Surface::set_ceiling`]), whose curvature differs from the surface's: a jump of G″ inside
/// the trial, which the error estimate sees at O(h⁵). At the typical point half of all trials
/// that crossed a break were rejected for it (47 000 of 74 000 rejections over 1000 periods,
/// at a median error norm of 13), then met the break as a hit at the next trial. Aimed just
/// past it, the trial reads the continuation over 1 % of its length only and is accepted.
fn aimed_step(to_ceiling: f64, speed: f64, accel: f64) -> Option<f64> {
    reach_step(to_ceiling, speed, accel).map(|h| h * (1.0 + AIM_PAST))
}

/// The step in which a bit at speed Θ′ = `speed` and acceleration Θ″ = `accel` turns through
/// `angle`, by Θ's Taylor polynomial of second order (`None` if it does not get there on it).
fn reach_step(angle: f64, speed: f64, accel: f64) -> Option<f64> {
    if !(angle > 0.0 && speed.is_finite() && accel.is_finite()) {
        return None;
    }
    // speed·h + accel·h²/2 = angle, the root where the speed first gets it there
    let disc = speed * speed + 2.0 * accel * angle;
    if disc < 0.0 {
        return None;
    }
    let root = speed + disc.sqrt();
    if root <= 0.0 {
        return None;
    }
    let h = 2.0 * angle / root;
    (h.is_finite() && h > 0.0).then_some(h)
}

/// Whether the step after this one starts afresh ([`Simulator::starting_step`]): after a
/// change of regime, and after a jump or kink of the surface under the bit (a break of
/// level 0), where the motion's time scale may have changed at once.
fn restarts(outcome: StepOutcome, found: Option<Found>) -> bool {
    matches!(outcome, StepOutcome::Event(_))
        || matches!(
            found,
            Some(Found {
                hit: Hit::Break { level: 0, .. },
                ..
            })
        )
}

/// The bit's angle over the last one and a half blade spacings of rotation, for the delay of
/// the samples: (τ, Θ) at each step's end.
struct AngleLog {
    log: VecDeque<(f64, f64)>,
    /// Adjacent pairs in the log where Θ falls (the bit turned back).
    descents: usize,
}

impl AngleLog {
    fn new(t: f64, theta: f64) -> Self {
        Self {
            log: VecDeque::from([(t, theta)]),
            descents: 0,
        }
    }

    /// Log (τ, Θ) and drop what lies more than `keep` below Θ.
    fn push(&mut self, t: f64, theta: f64, keep: f64) {
        if self.log.back().is_some_and(|&(_, a)| theta < a) {
            self.descents += 1;
        }
        self.log.push_back((t, theta));
        while self.log.len() > 2 && self.log[1].1 < theta - keep {
            let (_, a0) = self.log[0];
            let (_, a1) = self.log[1];
            if a1 < a0 {
                self.descents -= 1;
            }
            self.log.pop_front();
        }
    }

    /// Time since the bit was at angle `past`: the first logged step over it (linear in
    /// between), found by bisection where Θ never fell in the log, else by a scan.
    fn delay_at(&self, t: f64, past: f64) -> Option<f64> {
        let log = &self.log;
        let at = |i: usize| {
            let ((t0, a0), (t1, a1)) = (log[i], log[i + 1]);
            (past >= a0 && past <= a1 && a1 > a0)
                .then(|| t - (t0 + (past - a0) / (a1 - a0) * (t1 - t0)))
        };
        if log.len() < 2 {
            return None;
        }
        if self.descents == 0 {
            // the first entry at or above `past` ends the first step over it
            let j = log.partition_point(|&(_, a)| a < past);
            return at(j.saturating_sub(1).min(log.len() - 2));
        }
        (0..log.len() - 1).find_map(at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_factors_root_is_powf_s_to_its_stated_accuracy() {
        // second method: powf, over the error norms a step meets and far beyond (the fallback),
        // normal and subnormal
        let mut uniform = crate::testing::seeded_uniform(0x2026_1217);
        let mut worst: f64 = 0.0;
        for _ in 0..100_000 {
            let x = 10f64.powf(uniform(-300.0, 300.0));
            worst = worst.max((recip_fifth_root(x) / x.powf(-0.2) - 1.0).abs());
        }
        for x in [f64::MIN_POSITIVE, 1e-310, 1.0, f64::MAX] {
            worst = worst.max((recip_fifth_root(x) / x.powf(-0.2) - 1.0).abs());
        }
        assert!(worst < 2e-11, "{worst:e}");
        assert_eq!(recip_fifth_root(32.0), 0.5);
        assert!(recip_fifth_root(0.0).is_infinite() && recip_fifth_root(f64::NAN).is_nan());
    }

    #[test]
    fn a_landing_on_a_steep_face_is_moved_along_the_motion_not_by_u() {
        // a blade in the air at τ = 1000 over a face of the rock falling at G′ = −1e5 (a wall
        // a stick left), its end 3e-7 above δ = 0: the Newton corrections on the step's length
        // stop there, one rounding of τ (2e-13) short, since δ′ ≈ 1e5. Moved by u alone onto
        // δ = 0, the axial energy changes by (∂E/∂u)·d = (1 − κ)·3e-7, unbooked; moved along
        // the motion by Δτ = −d/δ′ (3e-12, within the rounding of τ), by its power times Δτ,
        // and the rounding of Θ on the face that is left (1e-13 × 1e5) goes to u
        let p = crate::presets::paper_typical();
        let mut sim = Simulator::new(&p, &SimulationConfig::default()).unwrap();
        let m = sim.m;
        let (t, y) = (1000.0, [0.0; integrator::DIM]);
        let theta = m.angle(t, &y);
        let (l, d, face) = (theta - m.spacing, 3e-7, -1e5);
        // G(ℓ) = Z + d on a line of slope `face` through two blade spacings below the front
        let front = l + 1e-3;
        let at_front = m.position(t, &y) + d + face * (front - l);
        sim.surface = Surface::steady(m.spacing, front, at_front, face);
        let depth = |y: &State| m.depth(t, y, &sim.surface).unwrap();
        // the rounding of Θ on the face and of Z
        let rounding =
            face.abs() * 4.0 * f64::EPSILON * theta + 4.0 * f64::EPSILON * m.position(t, &y);
        assert!(
            (depth(&y) + d).abs() <= rounding,
            "the blade starts {:e} off",
            depth(&y)
        );
        let f = m.rhs(t, &y, Regime::OffBottom, &sim.surface).unwrap();
        let mut moved = y;
        sim.onto_contact(t, &mut moved, &f, depth(&y));
        // on the rock, to that rounding
        assert!(depth(&moved).abs() <= rounding, "left {:e}", depth(&moved));
        let mut by_u = y;
        by_u[0] += d;
        let energy = |y: &State| energy::stored(&m, y).0;
        let (by_motion, by_u) = (energy(&moved) - energy(&y), energy(&by_u) - energy(&y));
        assert!(
            (by_u.abs() - (1.0 - p.kappa) * d).abs() < 1e-3 * d,
            "by u {by_u:e}"
        );
        assert!(
            by_motion.abs() <= 0.1 * by_u.abs(),
            "{by_motion:e} against {by_u:e} by u"
        );
    }

    #[test]
    fn the_delay_by_bisection_is_the_first_step_over_the_angle() {
        // non-decreasing logs (a stuck bit stands: plateaus) by bisection, and logs where the
        // bit turned back by the scan, both against the first logged step over the angle
        let first_over = |log: &VecDeque<(f64, f64)>, t: f64, past: f64| {
            log.iter()
                .zip(log.iter().skip(1))
                .find_map(|(&(t0, a0), &(t1, a1))| {
                    (past >= a0 && past <= a1 && a1 > a0)
                        .then(|| t - (t0 + (past - a0) / (a1 - a0) * (t1 - t0)))
                })
        };
        let mut uniform = crate::testing::seeded_uniform(0x9e37_79b9_7f4a_7c15);
        let mut next = move || uniform(0.0, 1.0);
        for back in [false, true] {
            let mut log = AngleLog::new(0.0, 0.0);
            let (mut t, mut theta) = (0.0, 0.0);
            for _ in 0..2000 {
                t += 0.01;
                let r = next();
                theta += if r < 0.2 {
                    0.0
                } else if back && r < 0.3 {
                    -0.05
                } else {
                    0.1 * r
                };
                log.push(t, theta, 3.0);
                for _ in 0..4 {
                    let past = theta - 3.5 * next();
                    assert_eq!(log.delay_at(t, past), first_over(&log.log, t, past));
                }
                // an angle the log holds exactly
                let (_, a) = log.log[log.log.len() / 2];
                assert_eq!(log.delay_at(t, a), first_over(&log.log, t, a));
            }
            assert_eq!(log.descents > 0, back);
        }
    }

    #[test]
    fn a_trial_aimed_at_a_breaking_point_ends_just_past_it() {
        // Θ(h) = Θ′h + Θ″h²/2 reaches the point at the smaller positive root
        let past = 1.0 + AIM_PAST;
        let close = |a: Option<f64>, want: f64| {
            let a = a.unwrap();
            assert!((a - want * past).abs() <= 1e-14 * want, "{a} vs {want}");
        };
        close(aimed_step(0.3, 2.0, 0.0), 0.15);
        close(aimed_step(0.5, 0.0, 4.0), 0.5);
        // accelerating: 1·h + 1·h² = 2 at h = 1; decelerating: 2h − h² = 0.75 at h = 0.5
        close(aimed_step(2.0, 1.0, 2.0), 1.0);
        close(aimed_step(0.75, 2.0, -2.0), 0.5);
        // from rest backwards but accelerating forward: −h + h² = 2 at h = 2
        close(aimed_step(2.0, -1.0, 2.0), 2.0);
        // a bit that stops first never gets there; nor one turning backwards and braking
        assert_eq!(aimed_step(2.0, 1.0, -1.0), None);
        assert_eq!(aimed_step(1.0, -1.0, -1.0), None);
        assert_eq!(aimed_step(0.0, 1.0, 0.0), None);
        assert_eq!(aimed_step(1.0, f64::NAN, 0.0), None);
    }
}
