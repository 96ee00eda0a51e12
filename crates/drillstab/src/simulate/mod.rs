//! The nonlinear drill-string model in time: eqs. (18)–(21) with the state-dependent delay,
//! the bit sticking, and the bit leaving the rock (bit bounce).
//!
//! Variables (dimensionless, as eqs. 16–22): τ = ω_T t, u = z/d₀, φ = ϕ/ψ, with the bit's
//! cumulative angle Θ = Ωτ + ψφ (ψ = 2πΨ/N) and axial position Z/d₀ = NΩτ/(2π) + u. The depth
//! of cut per blade is δ = d/d₀ = Z/d₀ − F(Θ − 2π/N), F the surface left by the previous blade
//! ([`history::Surface`], ERRATA §6). In contact (δ > 0), with the cutting and wear-flat forces
//! of §2.1 (eqs. 1–5; the wear-flat parts cancel against the steady state):
//!
//! ```text
//! ν²u″ + 2c_Aνu′ + κu = (1 − κ)(1 − δ)          (18)
//! φ″ + 2c_Tφ′ + φ     = 1 − δ                    (19)
//! ```
//!
//! Off bottom (δ ≤ 0: the blades leave the rock, cutting and wear-flat forces vanish):
//! the right-hand sides become (1 − κ)(1 + w_f) and 1 + t_f, with w_f = W_f/W_c0 and
//! t_f = T_f0/T_c0 ([`SimulationConfig`]); the surface is not cut, so F(Θ) = F(Θ − 2π/N).
//!
//! Stick (set-valued contact torque, after Richard, Germay & Detournay 2007): when the bit
//! speed Θ′ reaches 0 and, loaded forward at rest, the bit would not accelerate on
//! (1 − δ − 2c_Tφ′ − φ ≤ 0), it sticks: Θ′ = 0 and Z′ = 0 (it cannot penetrate without turning;
//! the axial velocity is stopped inelastically), u′ = −NΩ/(2π), φ′ = −Ω/ψ, u″ = φ″ = 0. The
//! contact then holds the torque the string applies, T/T_c0 = 1 + t_f − 2c_Tφ′ − φ, while it
//! stays within the capacity δ + t_f (cutting torque at the frozen depth plus wear-flat
//! friction); when it exceeds it, the bit slips again (no backward rotation is modelled).
//! The surface restarts with a cusp there (its node takes the secant slope).
//!
//! Integration: Dormand–Prince 5(4) with error control ([`integrator`]), steps capped below the
//! current delay so the lookup angle is always in the stored surface; events (lift-off,
//! landing, stick start and end) are located by bisection on the cubic Hermite dense output
//! and the step is redone to the event; a kink of the surface reaching the lookup angle (a
//! breaking point of the delay equation) also ends a step. [`StopReason::StickReached`] is
//! kept for a bit that stops while off bottom (not modelled).

pub mod history;
pub mod integrator;
pub mod measures;
pub mod sweep;

use crate::error::{Error, Result};
use crate::params::DimensionlessParams;
use history::Surface;
use integrator::{State, dp5_step, hermite};
use serde::Serialize;
use std::f64::consts::PI;

/// Tuning of [`simulate`]. Pub fields; [`Default`] is documented per field.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationConfig {
    /// Duration in dimensionless time τ (default 200).
    pub duration: f64,
    /// Initial axial offset u(0) in units of d₀ (default 1e-6).
    pub perturbation: f64,
    /// Initial bit-speed change φ′(0) as a fraction of Ω (default 0): Θ′(0) = Ω(1 + this).
    pub speed_perturbation: f64,
    /// Relative tolerance (default 1e-9).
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
    /// Depth of cut per blade, in steady depths d₀, beyond which the run stops as
    /// [`StopReason::Stalled`] (default 50).
    pub stall_depth: f64,
    /// Continue from the end of an earlier run (a sweep) instead of the perturbed steady
    /// state; `perturbation` and `speed_perturbation` are then ignored (default `None`).
    pub resume: Option<Resume>,
}

/// Where a run ended, in the frame of a new run starting at τ = 0 (Θ(0) = ψφ, Z(0)/d₀ = u).
///
/// A new run with other parameters takes it in its own units: with d₀ and ψ proportional to
/// Ψ, u, φ and the surface heights are rescaled by Ψ_old/Ψ_new; angles are physical and stay.
#[derive(Debug, Clone, PartialEq)]
pub struct Resume {
    /// [u, u′, φ, φ′].
    pub state: [f64; 4],
    /// Contact regime.
    pub regime: Regime,
    /// The surface left by the last blade spacing.
    pub surface: Surface,
    /// The frozen depth of cut while stuck.
    pub stuck_depth: f64,
    /// Ψ of the run that produced it.
    pub psi: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            duration: 200.0,
            perturbation: 1e-6,
            speed_perturbation: 0.0,
            rtol: 1e-9,
            atol: 1e-12,
            fixed_step: None,
            friction_weight_ratio: 0.0,
            friction_torque_ratio: 0.0,
            output_interval: 0.02,
            stall_depth: 50.0,
            resume: None,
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
        pos("stall_depth", self.stall_depth)?;
        if let Some(h) = self.fixed_step {
            pos("fixed_step", h)?;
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
        Ok(())
    }
}

/// Contact regime.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// Blades cutting (δ > 0), bit rotating.
    Cutting,
    /// Blades off the rock (δ ≤ 0).
    OffBottom,
    /// Bit stuck: it neither turns nor penetrates (Θ′ = 0, Z′ = 0) while the torque the string
    /// applies stays within what the contact holds.
    Stuck,
}

/// What happened at an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// δ reached 0 from above: the bit leaves the rock.
    LiftOff,
    /// δ reached 0 from below: the bit lands.
    Landing,
    /// The bit speed Θ′ reached 0 and the contact holds it: the stick phase starts.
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
    /// The bit stopped while off bottom: nothing holds it, it would turn backwards (not modelled).
    StickReached {
        /// Time τ.
        time: f64,
    },
    /// The bit stalled: the depth of cut per blade exceeded
    /// [`SimulationConfig::stall_depth`] steady depths. With the feed velocity imposed, a bit
    /// that barely turns while the depth grows at the feed rate gains holding torque faster
    /// than the string winds up when Ψ > 1 (the static limit, §3.2):
    /// (d/dτ)(torque excess) = (NΩ/2π)(1/Ψ − 1) < 0. It turns less and less while cutting
    /// deeper, in ever shorter slips; a real rig stalls.
    Stalled {
        /// Time τ.
        time: f64,
        /// Depth of cut δ = d/d₀ at the stop.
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
    /// δ = d/d₀, depth of cut per blade.
    pub depth: f64,
    /// Weight on bit W/W_c0.
    pub weight: f64,
    /// Torque on bit T/T_c0.
    pub torque: f64,
    /// Bit speed Θ′/Ω (1 in the steady state).
    pub bit_speed: f64,
    /// Regime.
    pub regime: Regime,
    /// State-dependent delay τ_n: time since the bit was at Θ − 2π/N.
    pub delay: f64,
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
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// The largest number of surface nodes held at once (memory stays bounded).
    pub max_surface_nodes: usize,
    /// Energy bookkeeping of the run.
    pub energy: EnergyBalance,
    /// The end of the run, to continue from.
    #[serde(skip)]
    pub final_state: Resume,
}

/// Energy balance of each degree of freedom over a run, in the equations' own units and the
/// frame moving with the rig (axial: ½ν²u′² + ½κu², torsional: ½φ′² + ½φ²):
/// rig work = change of stored energy + damping loss + impact loss (the axial velocity stopped
/// when the bit sticks) + bit–rock work, where the force work ∫F u′ is the rig's steady load
/// minus the bit–rock force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnergyBalance {
    /// Axial stored energy, end minus start.
    pub axial_stored_change: f64,
    /// ∫ F_A u′ dτ.
    pub axial_force_work: f64,
    /// ∫ 2c_Aν u′² dτ.
    pub axial_damping_loss: f64,
    /// Σ ½ν²(u′² before − after) at stick starts.
    pub axial_impact_loss: f64,
    /// Torsional stored energy, end minus start.
    pub torsional_stored_change: f64,
    /// ∫ F_T φ′ dτ.
    pub torsional_force_work: f64,
    /// ∫ 2c_T φ′² dτ.
    pub torsional_damping_loss: f64,
    /// Work of the rig's steady load on the axial motion, (1 − κ)(1 + w_f)·Δu (constant force).
    pub axial_rig_work: f64,
    /// Work the bit–rock contact absorbs axially: rig work − force work.
    pub axial_bit_rock_work: f64,
    /// Work of the rig's steady torque, (1 + t_f)·Δφ.
    pub torsional_rig_work: f64,
    /// Work the bit–rock contact absorbs in torsion: rig work − force work.
    pub torsional_bit_rock_work: f64,
}

impl EnergyBalance {
    /// Largest relative residual of the two balances (relative to the sum of the terms).
    pub fn relative_residual(&self) -> f64 {
        let a = self.axial_stored_change
            - (self.axial_force_work - self.axial_damping_loss - self.axial_impact_loss);
        let sa = self.axial_stored_change.abs()
            + self.axial_force_work.abs()
            + self.axial_damping_loss
            + self.axial_impact_loss;
        let t = self.torsional_stored_change
            - (self.torsional_force_work - self.torsional_damping_loss);
        let st = self.torsional_stored_change.abs()
            + self.torsional_force_work.abs()
            + self.torsional_damping_loss;
        (a.abs() / sa.max(f64::MIN_POSITIVE)).max(t.abs() / st.max(f64::MIN_POSITIVE))
    }
}

struct Model {
    p: DimensionlessParams,
    psi_s: f64,
    advance: f64,
    spacing: f64,
    wf: f64,
    tf: f64,
}

impl Model {
    fn angle(&self, t: f64, y: &State) -> f64 {
        self.p.omega * t + self.psi_s * y[2]
    }
    fn position(&self, t: f64, y: &State) -> f64 {
        self.advance * t + y[0]
    }
    fn depth(&self, t: f64, y: &State, s: &Surface) -> Option<f64> {
        Some(self.position(t, y) - s.value(self.angle(t, y) - self.spacing)?)
    }
    fn rhs(&self, t: f64, y: &State, regime: Regime, s: &Surface) -> Option<State> {
        let p = &self.p;
        let damp_a = 2.0 * p.c_axial * p.nu * y[1];
        let damp_t = 2.0 * p.c_torsional * y[3];
        let (fa, ft) = match regime {
            Regime::Cutting => {
                let d = self.depth(t, y, s)?;
                ((1.0 - p.kappa) * (1.0 - d), 1.0 - d)
            }
            Regime::OffBottom => ((1.0 - p.kappa) * (1.0 + self.wf), 1.0 + self.tf),
            // held: the contact supplies what keeps u″ = φ″ = 0
            Regime::Stuck => (damp_a + p.kappa * y[0], damp_t + y[2]),
        };
        let nu2 = p.nu * p.nu;
        let (udd, pdd) = match regime {
            Regime::Stuck => (0.0, 0.0),
            _ => ((fa - damp_a - p.kappa * y[0]) / nu2, ft - damp_t - y[2]),
        };
        // energy integrals: d/dτ of the force work and the damping loss of each DOF
        Some([
            y[1],
            udd,
            y[3],
            pdd,
            fa * y[1],
            damp_a * y[1],
            ft * y[3],
            damp_t * y[3],
        ])
    }
    fn bit_speed(&self, y: &State) -> f64 {
        self.p.omega + self.psi_s * y[3]
    }
}

/// Simulate from the steady state with u(0) = `config.perturbation`.
pub fn simulate(params: &DimensionlessParams, config: &SimulationConfig) -> Result<Trajectory> {
    params.validate()?;
    config.validate()?;
    if params.psi <= 0.0 {
        return Err(Error::invalid(
            "psi",
            params.psi,
            "> 0 for a simulation (Ψ = 0 means no cutting)",
        ));
    }
    let n = f64::from(params.n_blades);
    let m = Model {
        p: *params,
        psi_s: 2.0 * PI * params.psi / n,
        advance: n * params.omega / (2.0 * PI),
        spacing: 2.0 * PI / n,
        wf: config.friction_weight_ratio,
        tf: config.friction_torque_ratio,
    };
    // Steady past: F(θ) = Nθ/(2π) for θ ≤ 0.
    let mut surface = Surface::linear(-2.0 * m.spacing, 0.0, 0.0, n / (2.0 * PI));
    let mut t = 0.0;
    let mut y: State = [
        config.perturbation,
        0.0,
        0.0,
        config.speed_perturbation * params.omega / m.psi_s,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    let mut impact_loss = 0.0;
    let mut regime = if m.depth(t, &y, &surface).unwrap_or(1.0) > 0.0 {
        Regime::Cutting
    } else {
        Regime::OffBottom
    };
    let mut stuck_depth = 0.0;
    if let Some(r) = &config.resume {
        let scale = r.psi / params.psi;
        for i in 0..4 {
            y[i] = r.state[i] * scale;
        }
        surface = r.surface.shifted(0.0, 0.0, scale);
        regime = r.regime;
        stuck_depth = r.stuck_depth * scale;
        if regime == Regime::Stuck {
            // still held: both bit velocities zero in the new units
            y[1] = -m.advance;
            y[3] = -params.omega / m.psi_s;
        }
    }
    let start = y;
    // the right-hand limit of F at the start angle (the perturbed state may jump in value and
    // slope from the steady past)
    if config.resume.is_none() && regime == Regime::Cutting {
        surface.push(
            0.0,
            m.position(0.0, &y),
            (m.advance + y[1]) / m.bit_speed(&y),
        );
    }
    let mut f0 = m
        .rhs(t, &y, regime, &surface)
        .ok_or_else(|| lookup_error(t))?;
    let mut samples = Vec::new();
    let mut events = Vec::new();
    let (mut steps, mut rejected, mut max_nodes) = (0, 0, surface.len());
    let mut next_sample = 0.0;
    let period = 2.0 * PI;
    let mut h = config.fixed_step.unwrap_or(1e-3 * period);
    // angles at which the bit was, for the delay output: (t, Θ) pairs of accepted steps
    let mut angle_log: std::collections::VecDeque<(f64, f64)> = std::collections::VecDeque::new();
    let theta0 = m.angle(0.0, &y);
    angle_log.push_back((0.0, theta0));
    // Angles where F has a kink: the start of the run, and every lift-off and landing.
    // Each kink is (angle, level): level 0 is a jump in F or F′; looking it up makes a jump one
    // derivative higher in the trajectory, hence a new kink of the next level at the current
    // angle. Levels up to 4 are followed (the method's order).
    let mut kinks: std::collections::VecDeque<(f64, u32)> =
        std::collections::VecDeque::from([(theta0, 0)]);
    let stop;
    loop {
        if t >= config.duration {
            stop = StopReason::Finished;
            break;
        }
        // Cap the step below the current delay so lookups stay in the stored surface.
        let speed = m.bit_speed(&y).max(1e-3 * params.omega);
        let cap = 0.25 * m.spacing / speed;
        let h_try = h.min(cap).min(config.duration - t);
        let mut rhs = |tt: f64, yy: &State| m.rhs(tt, yy, regime, &surface);
        let Some((y1, f1, err)) = dp5_step(&mut rhs, t, &y, &f0, h_try) else {
            h = 0.5 * h_try;
            rejected += 1;
            if h < 1e-14 {
                return Err(lookup_error(t));
            }
            continue;
        };
        let err_norm = (0..integrator::DIM)
            .map(|i| err[i].abs() / (config.atol + config.rtol * y[i].abs().max(y1[i].abs())))
            .fold(0.0, f64::max);
        if config.fixed_step.is_none() && err_norm > 1.0 {
            h = h_try * (0.9 * err_norm.powf(-0.2)).max(0.2);
            rejected += 1;
            continue;
        }
        // Events on the dense output.
        let g = |s: f64, surf: &Surface| -> Option<(f64, f64)> {
            let ys = hermite(&y, &f0, &y1, &f1, h_try, s);
            let ts = t + s * h_try;
            Some((m.depth(ts, &ys, surf)?, m.bit_speed(&ys)))
        };
        let (d0, w0) = g(0.0, &surface).ok_or_else(|| lookup_error(t))?;
        let (d1, w1) = g(1.0, &surface).ok_or_else(|| lookup_error(t))?;
        let depth_event = match regime {
            Regime::Cutting => d1 <= 0.0 && d0 > 0.0,
            Regime::OffBottom => d1 > 0.0 && d0 <= 0.0,
            Regime::Stuck => false,
        };
        // the bit speed reaching zero: stick in contact; off bottom nothing holds the bit (the run
        // stops there, see StopReason::StickReached)
        let stick_event = regime != Regime::Stuck && w1 <= 0.0 && w0 > 0.0;
        // Stuck: slip when the torque the contact must hold, 1 + t_f − 2c_Tφ′ − φ, exceeds its
        // capacity δ + t_f (cutting torque at the frozen depth plus wear-flat friction).
        let excess = |s: f64| {
            let ys = hermite(&y, &f0, &y1, &f1, h_try, s);
            1.0 - 2.0 * params.c_torsional * ys[3] - ys[2] - stuck_depth
        };
        let slip_event = regime == Regime::Stuck && excess(0.0) <= 0.0 && excess(1.0) > 0.0;
        // A kink of the surface reaching the lookup angle is a breaking point of the delay
        // equation: end the step there to keep the order.
        let lookup =
            |s: f64| m.angle(t + s * h_try, &hermite(&y, &f0, &y1, &f1, h_try, s)) - m.spacing;
        let kink = kinks
            .front()
            .map(|k| k.0)
            .filter(|&k| lookup(0.0) < k && lookup(1.0) >= k);
        let (t_new, y_new, f_new, event) =
            if depth_event || stick_event || slip_event || kink.is_some() {
                // bisection on s for the earliest sign change
                let which = |s: f64| -> bool {
                    let (d, w) = g(s, &surface).unwrap_or((d1, w1));
                    let de = match regime {
                        Regime::Cutting => d <= 0.0,
                        Regime::OffBottom => d > 0.0,
                        Regime::Stuck => false,
                    };
                    (slip_event && excess(s) > 0.0)
                        || (depth_event && de)
                        || (stick_event && w <= 0.0)
                        || kink.is_some_and(|k| lookup(s) >= k)
                };
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if which(mid) { hi = mid } else { lo = mid }
                }
                let he = hi * h_try;
                let mut rhs = |tt: f64, yy: &State| m.rhs(tt, yy, regime, &surface);
                let (ye, fe, _) =
                    dp5_step(&mut rhs, t, &y, &f0, he).ok_or_else(|| lookup_error(t))?;
                // which condition holds at the end of the bisection: that is the event
                let (dh, wh) = g(hi, &surface).unwrap_or((d1, w1));
                let depth_hit = depth_event
                    && match regime {
                        Regime::Cutting => dh <= 0.0,
                        Regime::OffBottom => dh > 0.0,
                        Regime::Stuck => false,
                    };
                let kind = if slip_event && excess(hi) > 0.0 {
                    Some(EventKind::StickEnd)
                } else if stick_event && wh <= 0.0 {
                    Some(EventKind::StickStart)
                } else if depth_hit {
                    Some(if regime == Regime::Cutting {
                        EventKind::LiftOff
                    } else {
                        EventKind::Landing
                    })
                } else {
                    None // a surface kink reached the lookup angle
                };
                let (mut ye, mut fe) = (ye, fe);
                if kind.is_none()
                    && let Some((k, level)) = kinks.pop_front()
                {
                    if level < 4 {
                        kinks.push_back((m.angle(t + he, &ye), level + 1));
                    }
                    // land on the far side of the kink (a rounding-level nudge of φ) and restart
                    // the derivative there: the next step sees F's right-hand limit only
                    let need = (k + m.spacing - params.omega * (t + he)) / m.psi_s;
                    if ye[2] < need {
                        ye[2] = need;
                    }
                    fe = m
                        .rhs(t + he, &ye, regime, &surface)
                        .ok_or_else(|| lookup_error(t))?;
                }
                (t + he, ye, fe, kind)
            } else {
                (t + h_try, y1, f1, None)
            };
        // Dense samples over the accepted interval.
        while next_sample <= t_new + 1e-15 && next_sample <= config.duration {
            let s = ((next_sample - t) / (t_new - t)).clamp(0.0, 1.0);
            let ys = hermite(&y, &f0, &y_new, &f_new, t_new - t, s);
            let d = m.depth(next_sample, &ys, &surface).unwrap_or(f64::NAN);
            let theta = m.angle(next_sample, &ys);
            samples.push(sample(
                &m,
                next_sample,
                &ys,
                d,
                regime,
                delay_at(&angle_log, next_sample, theta - m.spacing),
            ));
            next_sample += config.output_interval;
        }
        // Advance, cut the surface.
        let theta = m.angle(t_new, &y_new);
        let speed = m.bit_speed(&y_new);
        match regime {
            // at rest the cut's slope is undefined: the node is set when the bit slips again
            Regime::Cutting if event == Some(EventKind::StickStart) => {}
            Regime::Cutting => {
                let slope = (m.advance + y_new[1]) / speed.max(1e-12);
                surface.push(theta, m.position(t_new, &y_new), slope);
            }
            Regime::Stuck => {}
            Regime::OffBottom => {
                if let Some((v, sl)) = surface.value_and_slope(theta - m.spacing) {
                    surface.push(theta, v, sl);
                }
            }
        }
        surface.forget_before(theta - 1.5 * m.spacing);
        max_nodes = max_nodes.max(surface.len());
        angle_log.push_back((t_new, theta));
        while angle_log.len() > 2 && angle_log[1].1 < theta - 1.5 * m.spacing {
            angle_log.pop_front();
        }
        t = t_new;
        y = y_new;
        f0 = f_new;
        steps += 1;
        if regime != Regime::OffBottom
            && let Some(d) = m.depth(t, &y, &surface)
            && d > config.stall_depth
        {
            stop = StopReason::Stalled { time: t, depth: d };
            break;
        }
        if let Some(kind) = event {
            events.push(Event { time: t, kind });
            kinks.push_back((theta, 0));
            // the surface's slope jumps here: store the right-hand limit of the new regime
            let right = match kind {
                EventKind::LiftOff => surface.value_and_slope(theta - m.spacing),
                EventKind::Landing => Some((
                    m.position(t, &y),
                    (m.advance + y[1]) / m.bit_speed(&y).max(1e-12),
                )),
                EventKind::StickStart | EventKind::StickEnd => None,
            };
            if let Some((v, sl)) = right {
                surface.push(theta, v, sl);
            }
            match kind {
                EventKind::StickStart if regime == Regime::OffBottom => {
                    stop = StopReason::StickReached { time: t };
                    break;
                }
                EventKind::StickStart => {
                    // the contact holds the bit only if, loaded forward at rest, it would not
                    // accelerate on (1 − δ − 2c_Tφ′ − φ ≤ 0); otherwise the speed only touches 0
                    let d = m.depth(t, &y, &surface).unwrap_or(0.0);
                    if 1.0 - d - 2.0 * params.c_torsional * y[3] - y[2] <= 0.0 {
                        regime = Regime::Stuck;
                        stuck_depth = d;
                        // neither turning nor penetrating: both bit velocities vanish (an
                        // inelastic stop of the axial motion)
                        impact_loss +=
                            0.5 * params.nu * params.nu * (y[1] * y[1] - m.advance * m.advance);
                        y[1] = -m.advance;
                        y[3] = -params.omega / m.psi_s;
                    } else {
                        events.pop();
                        let slope = (m.advance + y[1]) / m.bit_speed(&y).max(1e-12);
                        surface.push(theta, m.position(t, &y), slope);
                    }
                }
                EventKind::StickEnd => {
                    regime = Regime::Cutting;
                    // the cut restarts from rest with a cusp: slope unknown, take the secant
                    surface.push(theta, m.position(t, &y), f64::NAN);
                }
                EventKind::LiftOff => regime = Regime::OffBottom,
                EventKind::Landing => regime = Regime::Cutting,
            }
            f0 = m
                .rhs(t, &y, regime, &surface)
                .ok_or_else(|| lookup_error(t))?;
        }
        if config.fixed_step.is_none() {
            h = h_try * (0.9 * err_norm.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
        }
    }
    let stored_a =
        |y: &State| 0.5 * params.nu * params.nu * y[1] * y[1] + 0.5 * params.kappa * y[0] * y[0];
    let stored_t = |y: &State| 0.5 * y[3] * y[3] + 0.5 * y[2] * y[2];
    let energy = EnergyBalance {
        axial_stored_change: stored_a(&y) - stored_a(&start),
        axial_force_work: y[4],
        axial_damping_loss: y[5],
        axial_impact_loss: impact_loss,
        torsional_stored_change: stored_t(&y) - stored_t(&start),
        torsional_force_work: y[6],
        torsional_damping_loss: y[7],
        axial_rig_work: (1.0 - params.kappa) * (1.0 + m.wf) * (y[0] - start[0]),
        axial_bit_rock_work: (1.0 - params.kappa) * (1.0 + m.wf) * (y[0] - start[0]) - y[4],
        torsional_rig_work: (1.0 + m.tf) * (y[2] - start[2]),
        torsional_bit_rock_work: (1.0 + m.tf) * (y[2] - start[2]) - y[6],
    };
    let (theta_end, z_end) = (m.angle(t, &y), m.position(t, &y));
    let final_state = Resume {
        state: [y[0], y[1], y[2], y[3]],
        regime,
        surface: surface.shifted(theta_end - m.psi_s * y[2], z_end - y[0], 1.0),
        stuck_depth,
        psi: params.psi,
    };
    Ok(Trajectory {
        final_state,
        energy,
        samples,
        events,
        stop,
        steps,
        rejected,
        max_surface_nodes: max_nodes,
    })
}

fn lookup_error(t: f64) -> Error {
    Error::SimulationFailed {
        time: t,
        reason: "surface lookup outside the stored blade spacing".into(),
    }
}

/// Time since the bit was at angle `past` (linear interpolation of the angle log).
fn delay_at(log: &std::collections::VecDeque<(f64, f64)>, t: f64, past: f64) -> f64 {
    for (&(t0, a0), &(t1, a1)) in log.iter().zip(log.iter().skip(1)) {
        if past >= a0 && past <= a1 && a1 > a0 {
            return t - (t0 + (past - a0) / (a1 - a0) * (t1 - t0));
        }
    }
    f64::NAN
}

fn sample(m: &Model, t: f64, y: &State, depth: f64, regime: Regime, delay: f64) -> Sample {
    let (weight, torque) = match regime {
        Regime::Cutting => (depth + m.wf, depth + m.tf),
        Regime::OffBottom => (0.0, 0.0),
        Regime::Stuck => {
            // what the contact must hold (eqs. 18–19 with u″ = φ″ = 0), in units of W_c0, T_c0
            let p = &m.p;
            let w =
                ((1.0 - p.kappa) * (1.0 + m.wf) - 2.0 * p.c_axial * p.nu * y[1] - p.kappa * y[0])
                    / (1.0 - p.kappa).max(f64::MIN_POSITIVE);
            (w, 1.0 + m.tf - 2.0 * p.c_torsional * y[3] - y[2])
        }
    };
    Sample {
        t,
        u: y[0],
        du: y[1],
        phi: y[2],
        dphi: y[3],
        depth,
        weight,
        torque,
        bit_speed: m.bit_speed(y) / m.p.omega,
        regime,
        delay,
    }
}
