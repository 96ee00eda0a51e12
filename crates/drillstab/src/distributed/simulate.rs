//! The nonlinear simulation of the distributed (wave) string (issue 11 part 2, "Nonlinear"):
//! torsional and axial waves in every section, the top as a boundary seam ([`TopSeam`]),
//! and at the bit the same bit–rock law, regenerative state-dependent delay, stick and
//! lift-off as the lumped simulator ([`crate::simulate::contact`]), the delay carried by a
//! bottom-hole surface indexed by the bit's angle (ERRATA §6).
//!
//! ## Equations (physical units; [`super`] module doc, deep_strings.md §1.1)
//!
//! ```text
//! ∂T/∂t + GJ ∂Ω/∂x = 0,   ρJ ∂Ω/∂t + ∂T/∂x = −k_t ρJ Ω        (torsion, x down the hole)
//! ∂F/∂t + EA ∂V/∂x = 0,   ρA ∂V/∂t + ∂F/∂x = −k_a ρA V        (axial)
//! ```
//!
//! T (F) is the torque (force) of the upper part on the lower, Ω (V) the angular (axial)
//! speed, absolute (the steady state carries the damping gradient T(x) = T_b0 + k_tρJΩ₀(L−x)).
//! Gravity is left out, as in the linear model (it only shifts the static force).
//! The Riemann invariants w_d = Ω + T/ζ (travels down at c) and w_u = Ω − T/ζ (up at c),
//! ζ = J√(Gρ), obey dw/dt = −kΩ along their characteristics: the damping is the *exact*
//! form of the linear model ([`super::DampingForm::Exact`], γ = T_i√(s(s+k))), so the
//! linear check is against [`super::linear::DistributedModel::exact_root`].
//!
//! ## Scheme: method of characteristics on one time grid
//!
//! One time step Δt for both waves and all sections; section i of wave w gets
//! n = round(T_i/Δt) ≥ 1 cells of length Δx = c′Δt, its wave speed quantised to
//! c′ = L_i/(nΔt) with its impedance ζ and length kept ([`GridString`]: the string actually
//! simulated; its travel times differ from the physical ones by at most Δt/2 per section,
//! an O(Δt) change of the model that [`GridString::exact_root`] accounts for exactly).
//! On that grid the characteristics run from node to node, so the undamped wave is
//! transported exactly (no numerical dispersion or diffusion). The damping source is
//! integrated by the trapezoidal rule along each characteristic,
//!
//! ```text
//! w_d(j, n+1) = w_d(j−1, n) − (kΔt/2)(Ω(j−1, n) + Ω(j, n+1))      (and w_u from j+1)
//! ```
//!
//! which is linear in the new node's Ω and solved in closed form (second order, O(Δt²)).
//! A joint between sections (impedances ζ⁻ above, ζ⁺ below) has T and Ω continuous:
//! T = (A − B)/(1/ζ⁻ + 1/ζ⁺), Ω = (A − T/ζ⁻)/(1 + kΔt/2), with A, B the arriving
//! (damped) invariants. The top node is closed by the [`TopSeam`], the bottom node by the
//! bit.
//!
//! ## The bit
//!
//! At the bottom node the arriving invariant gives T(L) = ζ(A − (1 + kΔt/2)Ω_b). The bit
//! lumps (inertia I_b, mass m_b, dashpots β; all may be 0, [`super::linear::BitLump`]) are
//! integrated by the trapezoidal rule. The bit–rock law (Detournay & Defourny 1992; the
//! paper's eqs. 1–5; the lumped [`crate::simulate::contact`] table), with d the depth of cut
//! per blade:
//!
//! | regime | weight on bit | torque on bit |
//! |---|---|---|
//! | cutting (d > 0, Ω_b > 0) | K_c d + W_f | K_t d + T_f |
//! | stuck (d > 0, Ω_b = 0) | K_c d + W_f | whatever holds the bit, ≤ K_t d + T_f |
//! | on the surface (d = 0) | g W_f, g ∈ [0, 1] | g T_f (or holding) |
//! | off bottom (d < 0) | 0 | 0 |
//!
//! K_c = ζ_r s a N, K_t = s a² N/2 ([`super::linear::BitRock`]). In contact the bit does not
//! turn backwards (the lumped model's rule): Ω_b = max(0, ·). The wear-flat contact at d = 0
//! is set-valued (Aarsnes & van de Wouw 2019's inclusion g ∈ [0, 1]), so lift-off and
//! landing are consistent, never chattering. Each step solves for the bit's new speeds:
//! off bottom if the free motion leaves d < 0, else on the surface if the wear flat alone
//! (g = 1) brings d ≤ 0 (g found by bisection), else cutting (d > 0 found by bracketed
//! regula falsi on a residual monotone in d). A stuck bit follows the axial balance
//! (indentation), as in the lumped model.
//!
//! **Surface.** The bottom-hole surface S over one blade spacing 2π/N, on a uniform grid of
//! the bit's angle (a ring); S at an angle is the deepest position any blade reached there.
//! The depth of cut is d = Z_b − S(Θ_b) (linear interpolation); when the bit passes a grid
//! node the node becomes max(S, Z_b) there (Z_b interpolated in angle along the step): on
//! new ground that writes the new cut; after a backward turn it re-cuts its own track; off
//! bottom it leaves the surface as it was. A lookup at the bit reads the node just passed
//! as it was before that pass. The regenerative delay is thereby the time since the
//! previous blade was at the same place, for any motion, and never solved for.
//!
//! **Order.** Smooth phases: second order in Δt (transport exact, trapezoidal damping and
//! bit lumps, linear surface interpolation with the angle grid refined with Δt, 32 nodes
//! per step of rotation by default; [`WaveSimConfig::surface_nodes_per_step`]) for the
//! grid string; the quantisation of the travel times adds an O(Δt) change of the model
//! (second order when the section travel times are commensurate with Δt). Regime switches
//! are resolved at step ends (first order in the switch time).
//!
//! **A grid mode.** A torque (force) checkerboard T ∝ (−1)^{j+n} with Ω = 0 at every node
//! is a solution of the undamped scheme, and the damping, which acts on the nodal Ω, does
//! not see it (in the continuum its speed sits between the nodes and it decays at k/2).
//! It is neutral (it does not grow) and is excited only by discontinuities, at ~1e-4 of
//! their size; it sets the floor below which a decaying linear mode cannot be measured
//! (tests/distributed_simulation.rs).
//!
//! **Energy** ([`WaveEnergy`]): with trapezoidal weights over the cells and the trapezoidal
//! rule in time for the boundary powers, the undamped scheme conserves
//! Σ ¼Δt(ζΩ² + T²/ζ) exactly (the transport is an exact shift); the damping loss is
//! computed independently as ∫∫ kρJΩ² dx dt (trapezoidal in x and t), which differs from
//! the scheme's own dissipation by O(Δt²).

use super::linear::{BitLump, DistributedModel};
use super::{DampingForm, Impedance, Wave, WaveSection, bit_impedance};
use crate::error::{Error, Result};
use crate::simulate::{EventKind, Regime};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

/// Most grid nodes (both waves) a run may use.
pub const MAX_GRID_NODES: usize = 2_000_000;

/// Most time steps of a run.
pub const MAX_STEPS: f64 = 2e9;

/// Most stored samples of a run.
pub const MAX_WAVE_SAMPLES: f64 = 1e7;

/// The rig's boundary at the top of one wave, as the simulation sees it: given the
/// characteristic relation arriving from below, (1 + kΔt/2)·Ω − T/ζ = b (Ω, T: speed and
/// torque, or axial speed and force, at the top node at the new time), return (Ω, T).
///
/// This is the seam a controller plugs into (a top drive with its own states integrates
/// them here, once per step, in time order).
pub trait TopSeam: Send {
    /// (Ω, T) at the new time `t` (s) after a step `dt`, for the relation
    /// `damp·Ω − T/zeta = b`.
    fn resolve(&mut self, t: f64, dt: f64, b: f64, zeta: f64, damp: f64) -> (f64, f64);

    /// The string's top torque (force) of the initial profile on the grid, before the first
    /// step: a top holding a steady torque takes it (the grid string's damping line differs
    /// from the physical one by the travel-time quantisation, so the physical steady torque
    /// would start it off equilibrium).
    fn start(&mut self, _torque: f64) {}
}

/// The built-in tops.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TopLaw {
    /// The speed imposed: Ω(0) = `speed` (rigid rotary table; the imposed feed axially).
    Speed {
        /// Ω₀ (rad/s) or V₀ (m/s).
        speed: f64,
    },
    /// A perturbation impedance about the steady state: T(0) = T_ss − Z(Ω(0) − Ω₀), i.e. the
    /// reflection η with Z = ζ_top(1 + η)/(1 − η) ([`Impedance::reflection`]); Z = 0 is a
    /// constant torque (force): free top, hook load.
    Impedance {
        /// Z (N·m·s/rad or N·s/m), finite ≥ 0.
        z: f64,
        /// T_ss (N·m or N).
        steady: f64,
        /// Ω₀.
        speed: f64,
    },
    /// A free inertia I driven by a constant motor torque T_ss (trapezoidal rule):
    /// I dΩ/dt = T_ss − T(0).
    Inertia {
        /// I (kg·m² or kg), > 0.
        inertia: f64,
        /// T_ss.
        steady: f64,
        /// Its speed now.
        speed: f64,
        /// Its net torque now.
        net: f64,
    },
    /// A top drive: inertia I driven by a PI speed controller about the steady state,
    /// T(0) = T_ss − (I s + K_p + K_i/s)(Ω(0) − Ω₀) (the impedance I s + K_p + K_i/s of
    /// [`crate::top_drive::TopDrive::impedance`]: I dΩ/dt = τ_m − T(0),
    /// τ_m = T_ss − K_p e − K_i ∫e dt, e = Ω − Ω₀), by the trapezoidal rule on Ω and ∫e.
    Pi {
        /// I (kg·m²), ≥ 0.
        inertia: f64,
        /// K_p (N·m·s/rad), ≥ 0.
        kp: f64,
        /// K_i (N·m/rad), ≥ 0.
        ki: f64,
        /// T_ss.
        steady: f64,
        /// Ω₀, the set speed.
        set: f64,
        /// Its speed now.
        speed: f64,
        /// ∫(Ω − Ω₀) dt now.
        integral: f64,
        /// τ_m − T(0) now.
        net: f64,
    },
}

impl TopSeam for TopLaw {
    fn start(&mut self, torque: f64) {
        match self {
            TopLaw::Speed { .. } => {}
            TopLaw::Impedance { steady, .. }
            | TopLaw::Inertia { steady, .. }
            | TopLaw::Pi { steady, .. } => *steady = torque,
        }
    }

    fn resolve(&mut self, _t: f64, dt: f64, b: f64, zeta: f64, damp: f64) -> (f64, f64) {
        match self {
            TopLaw::Speed { speed } => (*speed, zeta * (damp * *speed - b)),
            TopLaw::Impedance { z, steady, speed } => {
                let w = (*steady + *z * *speed + zeta * b) / (zeta * damp + *z);
                (w, zeta * (damp * w - b))
            }
            TopLaw::Inertia {
                inertia,
                steady,
                speed,
                net,
            } => {
                let a = 2.0 * *inertia / dt;
                let w = (a * *speed + *net + *steady + zeta * b) / (a + zeta * damp);
                let t = zeta * (damp * w - b);
                *net = *steady - t;
                *speed = w;
                (w, t)
            }
            TopLaw::Pi {
                inertia,
                kp,
                ki,
                steady,
                set,
                speed,
                integral,
                net,
            } => {
                // (2I/Δt)(Ω_n − Ω) = net + τ_m,n − T_n, linear in e_n = Ω_n − Ω₀ with
                // ∫e_n = ∫e + Δt/2 (e + e_n), τ_m,n = T_ss − K_p e_n − K_i ∫e_n,
                // T_n = ζ(damp Ω_n − b)
                let a = 2.0 * *inertia / dt;
                let e = *speed - *set;
                let h = 0.5 * dt;
                let en = (*net + *steady - *ki * (*integral + h * e) - zeta * damp * *set
                    + zeta * b
                    - a * (*set - *speed))
                    / (a + *kp + *ki * h + zeta * damp);
                let w = *set + en;
                *integral += h * (e + en);
                let t = zeta * (damp * w - b);
                let motor = *steady - *kp * en - *ki * *integral;
                *net = motor - t;
                *speed = w;
                (w, t)
            }
        }
    }
}

/// Tuning of [`simulate_waves`]. Pub fields; [`Default`] documented per field.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveSimConfig {
    /// Duration (s) (default 100).
    pub duration_s: f64,
    /// Time step Δt (s); `None` (default): the shortest section travel time (either wave)
    /// over `min_cells`.
    pub time_step_s: Option<f64>,
    /// Cells in the shortest section travel when `time_step_s` is `None` (default 64).
    pub min_cells: usize,
    /// Angle-grid nodes of the surface per step of rotation at the rotary speed
    /// (default 32: the grid spacing is Ω₀Δt/32). The surface's interpolation error is
    /// O(δθ²), but writing at the nodes from the step's path and reading between them
    /// aliases the two grids: with 2 nodes per step the observed order in Δt wanders
    /// (1.3–2), with 32 it is 2.0 (tests/distributed_simulation.rs).
    pub surface_nodes_per_step: f64,
    /// Spacing of the stored samples (s) (default 0.01; rounded to whole steps).
    pub output_interval_s: f64,
    /// Initial axial offset of the bit as a fraction of the steady depth of cut d₀: the
    /// bit starts at Z_b = this·d₀ over the steady surface (default 1e-6).
    pub depth_perturbation: f64,
    /// Initial speed change ε as a fraction of Ω₀, as the smooth profile
    /// Ω(x) = Ω₀(1 + ε sin²(πx/L)) along the string (zero at both ends; default 0).
    pub speed_perturbation: f64,
    /// Compute the energy balance each step (default `true`; about a third of the cost).
    pub energy: bool,
    /// Cancellation (checked every 1000 steps).
    pub budget: crate::budget::Budget,
}

impl Default for WaveSimConfig {
    fn default() -> Self {
        Self {
            duration_s: 100.0,
            time_step_s: None,
            min_cells: 64,
            surface_nodes_per_step: 32.0,
            output_interval_s: 0.01,
            depth_perturbation: 1e-6,
            speed_perturbation: 0.0,
            energy: true,
            budget: crate::budget::Budget::unlimited(),
        }
    }
}

/// The nonlinear problem: the linear model's string, tops, damping, lumps and bit–rock law,
/// plus what the linearisation drops — the blade count and the wear-flat forces.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveProblem {
    /// The string and bit (its `bit_rock.delay_s` and `feed_per_radian_m` fix Ω₀ and V₀).
    pub model: DistributedModel,
    /// N.
    pub n_blades: u32,
    /// W_f = σaNℓ (N).
    pub friction_weight_n: f64,
    /// T_f = μaW_f/2 (N·m).
    pub friction_torque_n_m: f64,
}

impl WaveProblem {
    /// The problem of a rig file at an operating point (the file's own when `op` is `None`):
    /// [`DistributedModel::from_rig`] and the rig's steady wear-flat forces.
    pub fn from_rig(
        rig: &crate::params::rig::RigDescription,
        op: Option<crate::params::rig::Operating>,
    ) -> Result<Self> {
        let model = DistributedModel::from_rig(rig, op)?;
        let p = rig.physical(op)?;
        let ss = p.steady_state()?;
        Ok(Self {
            model,
            n_blades: p.n_blades,
            friction_weight_n: ss.friction_weight_n,
            friction_torque_n_m: ss.friction_torque_n_m,
        })
    }

    /// Ω₀ = 2π/(N t_N) (rad/s).
    pub fn rotary_speed(&self) -> f64 {
        2.0 * PI / (f64::from(self.n_blades) * self.model.bit_rock.delay_s)
    }

    /// V₀ = gΩ₀ (m/s).
    pub fn feed_velocity(&self) -> f64 {
        self.model.bit_rock.feed_per_radian_m * self.rotary_speed()
    }

    /// d₀ = V₀ t_N (m).
    pub fn steady_depth(&self) -> f64 {
        self.model.bit_rock.feed_per_radian_m * 2.0 * PI / f64::from(self.n_blades)
    }

    /// Steady torque and weight on bit (N·m, N).
    pub fn steady_bit(&self) -> (f64, f64) {
        let b = &self.model.bit_rock;
        let d0 = self.steady_depth();
        (
            b.torque_per_depth_n * d0 + self.friction_torque_n_m,
            b.cutting_stiffness_n_per_m * d0 + self.friction_weight_n,
        )
    }

    fn validate(&self) -> Result<()> {
        self.model.validate()?;
        if self.n_blades == 0 || self.n_blades > 1000 {
            return Err(Error::invalid(
                "blades",
                f64::from(self.n_blades),
                "an integer in [1, 1000]",
            ));
        }
        for (name, v) in [
            ("friction_weight_n", self.friction_weight_n),
            ("friction_torque_n_m", self.friction_torque_n_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(name, v, "finite and >= 0"));
            }
        }
        if self.model.bit_rock.feed_per_radian_m.is_nan()
            || self.model.bit_rock.feed_per_radian_m <= 0.0
        {
            return Err(Error::invalid(
                "feed per radian",
                self.model.bit_rock.feed_per_radian_m,
                "> 0 (the bit must be drilling)",
            ));
        }
        Ok(())
    }
}

/// One wave's sections on the time grid: the string actually simulated.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridWave {
    /// Cells per section.
    pub cells: Vec<usize>,
    /// The sections with the wave speed quantised (impedance and length kept).
    pub sections: Vec<WaveSection>,
    /// Largest |n Δt − T_i|/T_i over the sections.
    pub travel_time_error: f64,
}

/// Both waves' grids and the time step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridString {
    /// Δt (s).
    pub time_step_s: f64,
    /// Torsion.
    pub torsional: GridWave,
    /// Axial (`None`: the bit is axially rigid).
    pub axial: Option<GridWave>,
}

/// A section with the travel time of `wave` set to `t` and its impedance kept (the other
/// wave's properties are not meaningful for the copy).
fn with_travel_time(s: &WaveSection, wave: Wave, t: f64) -> WaveSection {
    let z = s.impedance(wave);
    let c = s.length_m / t;
    let prop = match wave {
        Wave::Torsional => s.polar_moment_m4,
        Wave::Axial => s.area_m2,
    };
    // ζ = P√(Mρ), c = √(M/ρ): M = ζc/P, ρ = ζ/(Pc)
    let modulus = z * c / prop;
    let rho = z / (prop * c);
    let mut out = *s;
    out.density_kg_per_m3 = rho;
    match wave {
        Wave::Torsional => out.shear_modulus_pa = modulus,
        Wave::Axial => out.youngs_modulus_pa = modulus,
    }
    out
}

impl GridString {
    /// The grid of `model` for a time step `dt` (s).
    pub fn new(model: &DistributedModel, dt: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::invalid("time_step_s", dt, "finite and > 0"));
        }
        let grid = |wave: Wave| -> Result<GridWave> {
            let mut cells = Vec::new();
            let mut sections = Vec::new();
            let mut err = 0.0f64;
            for s in &model.sections {
                let t = s.travel_time(wave);
                let n = (t / dt).round().max(1.0);
                if n > MAX_GRID_NODES as f64 {
                    return Err(Error::TooLarge {
                        name: "time_step_s".into(),
                        value: dt,
                        estimate: n,
                        limit: MAX_GRID_NODES as f64,
                        reason: format!(
                            "a section of travel time {t:.4e} s needs {n:.3e} cells at this step: use a larger time step"
                        ),
                    });
                }
                err = err.max((n * dt - t).abs() / t);
                cells.push(n as usize);
                sections.push(with_travel_time(s, wave, n * dt));
            }
            Ok(GridWave {
                cells,
                sections,
                travel_time_error: err,
            })
        };
        let torsional = grid(Wave::Torsional)?;
        let axial = match model.axial_top {
            Some(_) => Some(grid(Wave::Axial)?),
            None => None,
        };
        let nodes = torsional.cells.iter().sum::<usize>()
            + axial.as_ref().map_or(0, |a| a.cells.iter().sum::<usize>());
        if nodes > MAX_GRID_NODES {
            return Err(Error::TooLarge {
                name: "time_step_s".into(),
                value: dt,
                estimate: nodes as f64,
                limit: MAX_GRID_NODES as f64,
                reason: format!(
                    "{nodes} grid nodes exceed {MAX_GRID_NODES}: use a larger time step"
                ),
            });
        }
        Ok(Self {
            time_step_s: dt,
            torsional,
            axial,
        })
    }

    /// The default time step of a model: the shortest travel time over `min_cells`.
    pub fn default_step(model: &DistributedModel, min_cells: usize) -> f64 {
        let mut t = f64::INFINITY;
        for s in &model.sections {
            t = t.min(s.travel_time(Wave::Torsional));
            if model.axial_top.is_some() {
                t = t.min(s.travel_time(Wave::Axial));
            }
        }
        t / min_cells.max(1) as f64
    }

    /// D(s) of the linear closed loop ([`DistributedModel::characteristic`]) of the grid
    /// string, exact damping form (s in 1/s).
    pub fn characteristic(&self, model: &DistributedModel, s: Complex64) -> Complex64 {
        let b = &model.bit_rock;
        let e = 1.0 - (-s * b.delay_s).exp();
        let z_t = bit_impedance(
            &self.torsional.sections,
            Wave::Torsional,
            &model.torsional_top,
            model.torsional_damping_per_s,
            DampingForm::Exact,
            s,
        );
        let lump = &model.bit;
        let a_t = s * s * lump.inertia_kg_m2 + s * lump.torsional_damping_n_m_s_per_rad + s * z_t;
        let gk = b.feed_per_radian_m * b.torque_per_depth_n;
        match (&model.axial_top, &self.axial) {
            (Some(top), Some(ax)) => {
                let z_a = bit_impedance(
                    &ax.sections,
                    Wave::Axial,
                    top,
                    model.axial_damping_per_s,
                    DampingForm::Exact,
                    s,
                );
                let a_a = s * s * lump.mass_kg + s * lump.axial_damping_n_s_per_m + s * z_a;
                a_a * a_t + e * (b.cutting_stiffness_n_per_m * a_t - gk * a_a)
            }
            _ => a_t - gk * e,
        }
    }

    /// The root of [`Self::characteristic`] nearest `s0` (1/s) by Newton with a central
    /// difference (as [`DistributedModel::exact_root`]); `None` without convergence in 50
    /// steps.
    pub fn exact_root(&self, model: &DistributedModel, s0: Complex64) -> Option<Complex64> {
        let mut s = s0;
        for _ in 0..50 {
            let h = 1e-6 * s.norm().max(1e-6);
            let v = self.characteristic(model, s);
            let dv =
                (self.characteristic(model, s + h) - self.characteristic(model, s - h)) / (2.0 * h);
            let step = v / dv;
            if !(step.re.is_finite() && step.im.is_finite()) {
                return None;
            }
            s -= step;
            if step.norm() <= 1e-11 * s.norm().max(1e-6) {
                return Some(s);
            }
        }
        None
    }
}

/// One wave on its grid: nodes 0..=n (top to bit), (Ω, T) per node, ζ and ρJ (ρA) per cell.
#[derive(Debug, Clone)]
struct Line {
    speed: Vec<f64>,
    force: Vec<f64>,
    next_speed: Vec<f64>,
    next_force: Vec<f64>,
    /// ζ of cell j (between nodes j and j+1).
    zeta: Vec<f64>,
    /// 1/ζ of cell j.
    inv_zeta: Vec<f64>,
    /// Per node j (1 ≤ j < n): 1/(1/ζ⁻ + 1/ζ⁺).
    joint: Vec<f64>,
    /// Per node: the trapezoidal weight ½(ζ_{j−1} + ζ_j) of the damping loss (one cell at
    /// the ends).
    loss_weight: Vec<f64>,
    /// kΔt/2.
    half_damp: f64,
    /// Damping rate k.
    k: f64,
}

impl Line {
    /// Speed v₀ everywhere; forces and impedances set by [`Self::set_cells`].
    fn new(g: &GridWave, v0: f64, k: f64, dt: f64) -> Self {
        let n: usize = g.cells.iter().sum();
        Self {
            speed: vec![v0; n + 1],
            force: vec![0.0; n + 1],
            next_speed: vec![0.0; n + 1],
            next_force: vec![0.0; n + 1],
            zeta: vec![0.0; n],
            inv_zeta: vec![0.0; n],
            joint: vec![0.0; n + 1],
            loss_weight: vec![0.0; n + 1],
            half_damp: 0.5 * k * dt,
            k,
        }
    }

    /// Cell impedances from the grid sections of `wave`, and the steady force profile.
    fn set_cells(&mut self, g: &GridWave, wave: Wave, v0: f64, f_bit: f64, dt: f64) {
        let mut j = 0;
        for (s, &c) in g.sections.iter().zip(&g.cells) {
            for _ in 0..c {
                self.zeta[j] = s.impedance(wave);
                j += 1;
            }
        }
        let n = self.zeta.len();
        for j in 0..n {
            self.inv_zeta[j] = 1.0 / self.zeta[j];
        }
        for j in 1..n {
            self.joint[j] = 1.0 / (self.inv_zeta[j - 1] + self.inv_zeta[j]);
        }
        for j in 0..n {
            self.loss_weight[j] += 0.5 * self.zeta[j];
            self.loss_weight[j + 1] += 0.5 * self.zeta[j];
        }
        // ρJΔx = ζΔt per cell: the damping force over a cell is kζΔt·v₀
        self.force[n] = f_bit;
        for j in (0..n).rev() {
            self.force[j] = self.force[j + 1] + self.k * self.zeta[j] * dt * v0;
        }
    }

    fn n(&self) -> usize {
        self.zeta.len()
    }

    /// Arriving downgoing relation at node j ≥ 1: A = w_d(j−1) − (kΔt/2)Ω(j−1), in cell j−1.
    fn arriving_down(&self, j: usize) -> f64 {
        let w = self.speed[j - 1];
        w + self.force[j - 1] * self.inv_zeta[j - 1] - self.half_damp * w
    }

    /// Arriving upgoing relation at node j < n: B = w_u(j+1) − (kΔt/2)Ω(j+1), in cell j.
    fn arriving_up(&self, j: usize) -> f64 {
        let w = self.speed[j + 1];
        w - self.force[j + 1] * self.inv_zeta[j] - self.half_damp * w
    }

    /// Interior and joint nodes at the new time (into `next_*`).
    fn interior(&mut self) {
        let n = self.n();
        let inv_damp = 1.0 / (1.0 + self.half_damp);
        for j in 1..n {
            let a = self.arriving_down(j);
            let b = self.arriving_up(j);
            let t = (a - b) * self.joint[j];
            self.next_force[j] = t;
            self.next_speed[j] = (a - t * self.inv_zeta[j - 1]) * inv_damp;
        }
    }

    fn swap(&mut self) {
        std::mem::swap(&mut self.speed, &mut self.next_speed);
        std::mem::swap(&mut self.force, &mut self.next_force);
    }

    /// Σ_cells ¼Δt [ζ(Ω_j² + Ω_{j+1}²) + (T_j² + T_{j+1}²)/ζ].
    fn energy(&self, dt: f64) -> f64 {
        let mut e = 0.0;
        for j in 0..self.n() {
            let z = self.zeta[j];
            let w2 = self.speed[j].powi(2) + self.speed[j + 1].powi(2);
            let t2 = self.force[j].powi(2) + self.force[j + 1].powi(2);
            e += 0.25 * dt * (z * w2 + t2 * self.inv_zeta[j]);
        }
        e
    }

    /// The damping loss rate Σ_cells kζΔt·½(Ω_j² + Ω_{j+1}²) (ρJΔx = ζΔt).
    fn loss_rate(&self, dt: f64) -> f64 {
        if self.k == 0.0 {
            return 0.0;
        }
        let sum: f64 = self
            .speed
            .iter()
            .zip(&self.loss_weight)
            .map(|(w, c)| w * w * c)
            .sum();
        self.k * dt * sum
    }
}

/// The bottom-hole surface over one blade spacing on a uniform angle grid (module doc).
#[derive(Debug, Clone)]
struct Surface {
    ring: Vec<f64>,
    step: f64,
    /// The node written last (cumulative index) and its value before.
    last: Option<(i64, f64)>,
}

impl Surface {
    /// Steady: S(θ) = gθ for θ ∈ (−2π/N, 0) (the steady bit path, at Θ = 0 at Z = 0),
    /// reading g(θ − 2π/N) at the bit; the node at 0 holds the cut of the bit starting at
    /// `z0`, max(−g·2π/N, z0).
    fn steady(spacing: f64, nodes: usize, g: f64, z0: f64) -> Self {
        let m = nodes.max(8);
        let step = spacing / m as f64;
        let mut ring = vec![0.0; m];
        for i in 0..m as i64 {
            // cumulative index j ∈ (−m, 0]
            let j = -i;
            ring[j.rem_euclid(m as i64) as usize] = g * j as f64 * step;
        }
        ring[0] = (-g * spacing).max(z0);
        Self {
            ring,
            step,
            last: Some((0, -g * spacing)),
        }
    }

    fn value(&self, j: i64) -> f64 {
        match self.last {
            Some((i, prev)) if i == j => prev,
            _ => self.ring[j.rem_euclid(self.ring.len() as i64) as usize],
        }
    }

    /// S at the bit's angle θ, as before the bit's current pass.
    fn at(&self, theta: f64) -> f64 {
        let x = theta / self.step;
        let j = x.floor();
        let f = x - j;
        let j = j as i64;
        (1.0 - f) * self.value(j) + f * self.value(j + 1)
    }

    /// The bit moved from (θ₀, z₀) to (θ₁, z₁): write max(S, Z) at every node passed.
    fn pass(&mut self, theta0: f64, z0: f64, theta1: f64, z1: f64) {
        let m = self.ring.len() as i64;
        let (a, b) = (theta0 / self.step, theta1 / self.step);
        let write = |j: i64, ring: &mut Vec<f64>, last: &mut Option<(i64, f64)>| {
            let x = j as f64;
            let f = if b != a { (x - a) / (b - a) } else { 1.0 };
            let z = z0 + f * (z1 - z0);
            let k = j.rem_euclid(m) as usize;
            let prev = ring[k];
            ring[k] = prev.max(z);
            *last = Some((j, prev));
        };
        if b > a {
            // nodes in (a, b]
            let mut j = a.floor() as i64 + 1;
            while (j as f64) <= b {
                write(j, &mut self.ring, &mut self.last);
                j += 1;
            }
        } else if b < a {
            // nodes in [b, a)
            let mut j = a.ceil() as i64 - 1;
            while (j as f64) >= b {
                write(j, &mut self.ring, &mut self.last);
                j -= 1;
            }
        }
    }
}

/// One stored sample (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WaveSample {
    /// Time (s).
    pub t: f64,
    /// Bit angular speed Ω_b (rad/s).
    pub bit_speed_rad_per_s: f64,
    /// Ω_b/Ω₀ (1 in the steady state).
    pub bit_speed: f64,
    /// Bit axial speed V_b (m/s).
    pub bit_axial_speed_m_per_s: f64,
    /// Depth of cut per blade d (m); negative: the height above the rock.
    pub depth_of_cut_m: f64,
    /// d/d₀.
    pub depth: f64,
    /// Weight on bit (N).
    pub weight_on_bit_n: f64,
    /// Torque on bit (N·m): the string's torque at the bit, T(L).
    pub torque_on_bit_n_m: f64,
    /// Surface (top) torque T(0) (N·m).
    pub surface_torque_n_m: f64,
    /// Top speed Ω(0) (rad/s).
    pub top_speed_rad_per_s: f64,
    /// Regime.
    pub regime: Regime,
}

/// An event, at the end of the step in which it happened.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WaveEvent {
    /// Time (s).
    pub time: f64,
    /// Kind (the lumped simulator's kinds).
    pub kind: EventKind,
}

/// The energy balance of a run (J): stored(end) − stored(start) = top work − bit work −
/// damping loss, up to `residual`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct WaveEnergy {
    /// Kinetic + strain energy of the string at the start, Σ_cells ¼Δt[ζ(Ω_j² + Ω_{j+1}²)
    /// + (T_j² + T_{j+1}²)/ζ] (trapezoidal in x; both waves).
    pub stored_start: f64,
    /// ... at the end.
    pub stored_end: f64,
    /// Work of the top on the string (both waves).
    pub top_work: f64,
    /// Work of the string on the bit, ∫T(L)Ω_b + F(L)V_b dt (both waves): into the bit's
    /// lumps (kinetic energy, dashpots) and the rock.
    pub bit_work: f64,
    /// ∫∫ kρJΩ² + kρAV² dx dt (trapezoidal in x and t).
    pub damping_loss: f64,
}

impl WaveEnergy {
    /// stored_end − stored_start − top_work + bit_work + damping_loss.
    pub fn residual(&self) -> f64 {
        self.stored_end - self.stored_start - self.top_work + self.bit_work + self.damping_loss
    }

    /// |residual| over the largest of the terms.
    pub fn relative_residual(&self) -> f64 {
        let scale = [
            self.stored_start,
            self.stored_end,
            self.top_work,
            self.bit_work,
            self.damping_loss,
        ]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
        if scale > 0.0 {
            self.residual().abs() / scale
        } else {
            0.0
        }
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WaveStop {
    /// Reached the duration.
    Finished,
    /// The bit stuck at `onset` and, by `decided`, had stayed stuck for three torsional
    /// periods while a stall is possible: under a rigid torsional top the string winds the
    /// bit up at k_T Ω₀ (k_T = 1/Σ Lᵢ/(GᵢJᵢ), the static stiffness) while the held depth,
    /// and with it the contact's capacity, grows at K_t κ_s V₀, κ_s = 1 for an axially
    /// rigid bit and k_A/(k_A + K_c) under an imposed feed at the top (0 under a hook load,
    /// where no stall happens): with K_t κ_s V₀ ≥ k_T Ω₀ the excess of torque over capacity
    /// drifts down (the lumped model's Ψκ ≥ 1, [`crate::simulate::contact::stall_possible`]).
    /// Deciding after three periods is a rule, not a certificate (the string's oscillation
    /// about the drift is not bounded here as the lumped simulator bounds its axial one).
    Stalled {
        /// When the bit stuck for good (s).
        onset: f64,
        /// When the run stopped (s).
        decided: f64,
    },
}

/// A simulated run of the wave string.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveTrajectory {
    /// Samples every output interval.
    pub samples: Vec<WaveSample>,
    /// Events in time order.
    pub events: Vec<WaveEvent>,
    /// Why it ended.
    pub stop: WaveStop,
    /// Steps taken.
    pub steps: usize,
    /// The grid string simulated.
    pub grid: GridString,
    /// Energy balance (all zero when `energy` was off).
    pub energy: WaveEnergy,
    /// Ω₀ (rad/s).
    pub rotary_speed_rad_per_s: f64,
    /// d₀ (m).
    pub steady_depth_m: f64,
    /// Fixed-top torsional fundamental period of the string (s), free bit: the scale below
    /// which switching is not called a stick-slip cycle.
    pub torsional_period_s: f64,
}

/// The bit's lumps and its trapezoidal state for one wave.
#[derive(Debug, Clone, Copy)]
struct Lump {
    /// 2I/Δt.
    a: f64,
    /// β.
    beta: f64,
    /// Net torque on the lump now.
    net: f64,
}

/// What the bit law decided in one step.
#[derive(Debug, Clone, Copy)]
struct BitStep {
    speed: f64,
    axial: f64,
    depth: f64,
    torque: f64,
    weight: f64,
    regime: Regime,
}

struct Bit<'a> {
    p: &'a WaveProblem,
    surface: &'a Surface,
    dt: f64,
    theta: f64,
    z: f64,
    speed: f64,
    axial: f64,
    lt: Lump,
    la: Lump,
    /// ζ at the bit and (1 + kΔt/2)ζ, torsion.
    zt: f64,
    zt_d: f64,
    /// The same axially (None: axially rigid).
    za: Option<(f64, f64)>,
    /// Arriving relations.
    at: f64,
    aa: f64,
    feed: f64,
}

impl Bit<'_> {
    /// Ω_new for a bit torque `tb`, free (may be negative).
    fn omega(&self, tb: f64) -> f64 {
        (self.lt.a * self.speed + self.lt.net + self.zt * self.at - tb)
            / (self.lt.a + self.zt_d + self.lt.beta)
    }

    /// V_new for a weight `w`.
    fn vel(&self, w: f64) -> f64 {
        match self.za {
            Some((za, za_d)) => {
                (self.la.a * self.axial + self.la.net + za * self.aa - w)
                    / (self.la.a + za_d + self.la.beta)
            }
            None => self.feed,
        }
    }

    fn depth_of(&self, omega: f64, vel: f64) -> f64 {
        let theta = self.theta + 0.5 * self.dt * (self.speed + omega);
        let z = self.z + 0.5 * self.dt * (self.axial + vel);
        z - self.surface.at(theta)
    }

    /// In contact with weight w and torque capacity c: (Ω, V), the bit held at Ω ≥ 0.
    fn contact(&self, w: f64, cap: f64) -> (f64, f64) {
        (self.omega(cap).max(0.0), self.vel(w))
    }

    fn solve(&self) -> BitStep {
        let b = &self.p.model.bit_rock;
        let (kc, kt) = (b.cutting_stiffness_n_per_m, b.torque_per_depth_n);
        let (wf, tf) = (self.p.friction_weight_n, self.p.friction_torque_n_m);
        let held = |omega: f64, tb: f64| -> f64 {
            // the torque the contact applies: tb while turning, what holds the bit at rest
            if omega > 0.0 {
                tb
            } else {
                self.lt.a * self.speed + self.lt.net + self.zt * self.at
            }
        };
        // off bottom
        let (w_free, v_free) = (self.omega(0.0), self.vel(0.0));
        let d_free = self.depth_of(w_free, v_free);
        if d_free < 0.0 {
            return BitStep {
                speed: w_free,
                axial: v_free,
                depth: d_free,
                torque: 0.0,
                weight: 0.0,
                regime: Regime::OffBottom,
            };
        }
        // on the surface with the whole wear flat
        let (w1, v1) = self.contact(wf, tf);
        let d1 = self.depth_of(w1, v1);
        if d1 <= 0.0 {
            // g ∈ [0, 1] with d(g) = 0 (d(0) = d_free ≥ 0 ≥ d(1))
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let g = 0.5 * (lo + hi);
                let (w, v) = self.contact(g * wf, g * tf);
                if self.depth_of(w, v) > 0.0 {
                    lo = g;
                } else {
                    hi = g;
                }
            }
            let g = 0.5 * (lo + hi);
            let (w, v) = self.contact(g * wf, g * tf);
            return BitStep {
                speed: w,
                axial: v,
                depth: 0.0,
                torque: held(w, g * tf),
                weight: g * wf,
                regime: if w > 0.0 {
                    Regime::Cutting
                } else {
                    Regime::Stuck
                },
            };
        }
        // cutting: R(d) = d − depth_of(state at d) = 0 on d > 0, R(0) = −d1 < 0
        let r = |d: f64| {
            let (w, v) = self.contact(kc * d + wf, kt * d + tf);
            d - self.depth_of(w, v)
        };
        let (mut lo, mut rlo) = (0.0, -d1);
        let mut hi = d1.max(f64::MIN_POSITIVE);
        let mut rhi = r(hi);
        let mut grow = 0;
        while rhi < 0.0 && grow < 200 {
            lo = hi;
            rlo = rhi;
            hi *= 2.0;
            rhi = r(hi);
            grow += 1;
        }
        // Illinois regula falsi
        let mut d = hi;
        let mut side = 0i32;
        for _ in 0..100 {
            d = (lo * rhi - hi * rlo) / (rhi - rlo);
            if !(d > lo && d < hi) {
                d = 0.5 * (lo + hi);
            }
            let rd = r(d);
            if rd == 0.0 || (hi - lo) <= 1e-15 * hi {
                break;
            }
            if rd < 0.0 {
                lo = d;
                rlo = rd;
                if side == -1 {
                    rhi *= 0.5;
                }
                side = -1;
            } else {
                hi = d;
                rhi = rd;
                if side == 1 {
                    rlo *= 0.5;
                }
                side = 1;
            }
        }
        let (w, v) = self.contact(kc * d + wf, kt * d + tf);
        BitStep {
            speed: w,
            axial: v,
            depth: d,
            torque: held(w, kt * d + tf),
            weight: kc * d + wf,
            regime: if w > 0.0 {
                Regime::Cutting
            } else {
                Regime::Stuck
            },
        }
    }
}

/// Run the wave string from its steady state (perturbed by `config`) for the duration.
///
/// The tops are the model's: torsional [`DistributedModel::torsional_top`] and axial
/// [`DistributedModel::axial_top`] read as [`TopLaw`]s (rigid → the speed imposed; a constant
/// impedance Z → [`TopLaw::Impedance`] about the steady torque; Z = I s → [`TopLaw::Inertia`]);
/// other rational impedances are refused — give a [`TopSeam`] to [`simulate_waves_with`].
pub fn simulate_waves(problem: &WaveProblem, config: &WaveSimConfig) -> Result<WaveTrajectory> {
    problem.validate()?;
    let (tb0, wb0) = problem.steady_bit();
    let m = &problem.model;
    let omega0 = problem.rotary_speed();
    let v0 = problem.feed_velocity();
    let j_line: f64 = m
        .sections
        .iter()
        .map(|s| s.impedance(Wave::Torsional) * s.travel_time(Wave::Torsional))
        .sum();
    let a_line: f64 = m
        .sections
        .iter()
        .map(|s| s.impedance(Wave::Axial) * s.travel_time(Wave::Axial))
        .sum();
    // steady top torque and force: the bit's plus the damping over the string (ρJL = ζT)
    let t_top = tb0 + m.torsional_damping_per_s * j_line * omega0;
    let f_top = wb0 + m.axial_damping_per_s * a_line * v0;
    let torsional = top_law(&m.torsional_top, omega0, t_top, "torsional top")?;
    let axial = match &m.axial_top {
        Some(z) => Some(top_law(z, v0, f_top, "axial top")?),
        None => None,
    };
    // stall possible? (WaveStop::Stalled)
    let stall = if matches!(torsional, TopLaw::Speed { .. }) {
        let compliance = |w: Wave| m.sections.iter().map(|s| 1.0 / s.stiffness(w)).sum::<f64>();
        let k_t = 1.0 / compliance(Wave::Torsional);
        let kc = m.bit_rock.cutting_stiffness_n_per_m;
        let kappa = match &axial {
            None => 1.0,
            Some(TopLaw::Speed { .. }) => {
                let k_a = 1.0 / compliance(Wave::Axial);
                k_a / (k_a + kc)
            }
            Some(_) => 0.0,
        };
        m.bit_rock.torque_per_depth_n * kappa * v0 >= k_t * omega0
    } else {
        false
    };
    run(
        problem,
        config,
        Box::new(torsional),
        axial.map(|a| Box::new(a) as Box<dyn TopSeam>),
        stall,
    )
}

/// A built-in top from a rational impedance.
fn top_law(z: &Impedance, speed: f64, steady: f64, name: &str) -> Result<TopLaw> {
    let trim = |p: &[f64]| {
        let mut v = p.to_vec();
        while v.len() > 1 && *v.last().unwrap() == 0.0 {
            v.pop();
        }
        v
    };
    let (num, den) = (trim(&z.num), trim(&z.den));
    match (num.as_slice(), den.as_slice()) {
        (_, [d]) if *d == 0.0 => Ok(TopLaw::Speed { speed }),
        ([n], [d]) => Ok(TopLaw::Impedance {
            z: n / d,
            steady,
            speed,
        }),
        ([n0, i], [d]) if *n0 == 0.0 && *i > 0.0 => Ok(TopLaw::Inertia {
            inertia: i / d,
            steady,
            speed,
            net: 0.0,
        }),
        // a PI top drive: (K_i + K_p s + I s²)/s
        ([ki, kp, rest @ ..], [d0, d1])
            if *d0 == 0.0
                && *d1 > 0.0
                && rest.len() <= 1
                && [*ki, *kp].iter().chain(rest).all(|c| *c >= 0.0) =>
        {
            Ok(TopLaw::Pi {
                inertia: rest.first().copied().unwrap_or(0.0) / d1,
                kp: kp / d1,
                ki: ki / d1,
                steady,
                set: speed,
                speed,
                integral: 0.0,
                net: 0.0,
            })
        }
        _ => Err(Error::InvalidSystem(format!(
            "{name}: the wave simulation takes a rigid, constant (reflection), inertial or PI top impedance ((K_i + K_p s + I s²)/s), got num {:?} / den {:?}; give a TopSeam for another controller",
            z.num, z.den
        ))),
    }
}

/// [`simulate_waves`] with the tops given as seams (a top-drive controller, say). The
/// seams start from the steady state: torsional Ω₀, axial V₀.
///
/// No stall is decided ([`WaveStop::Stalled`] needs to know the top).
pub fn simulate_waves_with(
    problem: &WaveProblem,
    config: &WaveSimConfig,
    torsional_top: Box<dyn TopSeam>,
    axial_top: Option<Box<dyn TopSeam>>,
) -> Result<WaveTrajectory> {
    run(problem, config, torsional_top, axial_top, false)
}

fn run(
    problem: &WaveProblem,
    config: &WaveSimConfig,
    mut torsional_top: Box<dyn TopSeam>,
    mut axial_top: Option<Box<dyn TopSeam>>,
    stall_possible: bool,
) -> Result<WaveTrajectory> {
    problem.validate()?;
    validate_config(config)?;
    let m = &problem.model;
    if m.axial_top.is_some() != axial_top.is_some() {
        return Err(Error::InvalidSystem(
            "an axial top seam is needed exactly when the model has an axial top".into(),
        ));
    }
    let dt = config
        .time_step_s
        .unwrap_or_else(|| GridString::default_step(m, config.min_cells));
    let grid = GridString::new(m, dt)?;
    let steps = (config.duration_s / dt).round();
    if steps > MAX_STEPS {
        return Err(Error::TooLarge {
            name: "duration".into(),
            value: config.duration_s,
            estimate: steps,
            limit: MAX_STEPS,
            reason: format!(
                "{steps:.3e} steps of {dt:.3e} s exceed {MAX_STEPS:e}: use a shorter run or a larger time step"
            ),
        });
    }
    let steps = steps as usize;
    let every = ((config.output_interval_s / dt).round() as usize).max(1);
    if (steps / every) as f64 > MAX_WAVE_SAMPLES {
        return Err(Error::TooLarge {
            name: "duration".into(),
            value: config.duration_s,
            estimate: (steps / every) as f64,
            limit: MAX_WAVE_SAMPLES,
            reason: "too many samples: use a coarser output interval or a shorter run".into(),
        });
    }
    let omega0 = problem.rotary_speed();
    let v0 = problem.feed_velocity();
    let d0 = problem.steady_depth();
    let (tb0, wb0) = problem.steady_bit();
    let spacing = 2.0 * PI / f64::from(problem.n_blades);
    let surface_nodes = (spacing / (omega0 * dt / config.surface_nodes_per_step)).ceil();
    if surface_nodes > 5e7 {
        return Err(Error::TooLarge {
            name: "surface_nodes_per_step".into(),
            value: config.surface_nodes_per_step,
            estimate: surface_nodes,
            limit: 5e7,
            reason: "the surface grid over one blade spacing is too fine".into(),
        });
    }
    let mut surface = Surface::steady(
        spacing,
        surface_nodes as usize,
        m.bit_rock.feed_per_radian_m,
        config.depth_perturbation * d0,
    );
    let mut tline = Line::new(&grid.torsional, omega0, m.torsional_damping_per_s, dt);
    tline.set_cells(&grid.torsional, Wave::Torsional, omega0, tb0, dt);
    let mut aline = grid.axial.as_ref().map(|g| {
        let mut l = Line::new(g, v0, m.axial_damping_per_s, dt);
        l.set_cells(g, Wave::Axial, v0, wb0, dt);
        l
    });
    torsional_top.start(tline.force[0]);
    if let (Some(l), Some(top)) = (aline.as_ref(), axial_top.as_mut()) {
        top.start(l.force[0]);
    }
    // perturbations
    let dw = config.speed_perturbation * omega0;
    let nodes = tline.speed.len() - 1;
    for (j, w) in tline.speed.iter_mut().enumerate() {
        *w += dw * (PI * j as f64 / nodes as f64).sin().powi(2);
    }
    let nt = tline.n();
    let lump = |i: f64, beta: f64| Lump {
        a: 2.0 * i / dt,
        beta,
        net: 0.0,
    };
    let BitLump {
        inertia_kg_m2,
        mass_kg,
        torsional_damping_n_m_s_per_rad,
        axial_damping_n_s_per_m,
    } = m.bit;
    let mut lt = lump(inertia_kg_m2, torsional_damping_n_m_s_per_rad);
    let mut la = lump(mass_kg, axial_damping_n_s_per_m);
    // the lumps' dashpots carry part of the steady force; start them balanced
    lt.net = 0.0;
    la.net = 0.0;
    let mut theta = 0.0;
    let mut z = config.depth_perturbation * d0;
    let mut bit_speed = tline.speed[nt];
    let mut bit_axial = aline.as_ref().map_or(v0, |l| l.speed[l.n()]);
    let depth0 = z - surface.at(theta);
    let mut regime = if depth0 > 0.0 {
        if bit_speed > 0.0 {
            Regime::Cutting
        } else {
            Regime::Stuck
        }
    } else {
        Regime::OffBottom
    };
    let t_period = super::natural_frequencies(
        &m.sections,
        Wave::Torsional,
        super::NaturalTop::Fixed,
        m.bit.inertia_kg_m2,
        1,
    )
    .map(|f| 2.0 * PI / f[0])
    .unwrap_or(f64::NAN);

    // the string's energy; the bit's lumps are on the far side of the bit work
    let stored = |tl: &Line, al: &Option<Line>| -> (f64, f64) {
        let e = tl.energy(dt) + al.as_ref().map_or(0.0, |a| a.energy(dt));
        let loss = tl.loss_rate(dt) + al.as_ref().map_or(0.0, |a| a.loss_rate(dt));
        (e, loss)
    };
    let loss_of = |tl: &Line, al: &Option<Line>| -> f64 {
        tl.loss_rate(dt) + al.as_ref().map_or(0.0, |a| a.loss_rate(dt))
    };
    let mut energy = WaveEnergy::default();
    let (mut loss_rate, mut top_power, mut bit_power) = (0.0, 0.0, 0.0);
    if config.energy {
        let (e, l) = stored(&tline, &aline);
        energy.stored_start = e;
        loss_rate = l;
        top_power = tline.force[0] * tline.speed[0]
            + aline.as_ref().map_or(0.0, |a| a.force[0] * a.speed[0]);
        bit_power = tline.force[nt] * bit_speed
            + aline.as_ref().map_or(0.0, |a| a.force[a.n()] * bit_axial);
    }
    let mut samples = Vec::with_capacity(steps / every + 2);
    let mut events = Vec::new();
    let sample = |t: f64, tl: &Line, bs: &BitStep| WaveSample {
        t,
        bit_speed_rad_per_s: bs.speed,
        bit_speed: bs.speed / omega0,
        bit_axial_speed_m_per_s: bs.axial,
        depth_of_cut_m: bs.depth,
        depth: bs.depth / d0,
        weight_on_bit_n: bs.weight,
        torque_on_bit_n_m: bs.torque,
        surface_torque_n_m: tl.force[0],
        top_speed_rad_per_s: tl.speed[0],
        regime: bs.regime,
    };
    let start = BitStep {
        speed: bit_speed,
        axial: bit_axial,
        depth: depth0,
        torque: tline.force[nt],
        weight: aline.as_ref().map_or(wb0, |a| a.force[a.n()]),
        regime,
    };
    samples.push(sample(0.0, &tline, &start));
    let mut stop = WaveStop::Finished;
    let mut stuck_since = (regime == Regime::Stuck).then_some(0.0);
    let mut steps_taken = 0;
    for step in 1..=steps {
        steps_taken = step;
        if step % 1000 == 0 {
            config.budget.check()?;
        }
        let t = step as f64 * dt;
        // interior nodes
        tline.interior();
        if let Some(a) = aline.as_mut() {
            a.interior();
        }
        // tops
        {
            let b = tline.arriving_up(0);
            let (w, f) = torsional_top.resolve(t, dt, b, tline.zeta[0], 1.0 + tline.half_damp);
            tline.next_speed[0] = w;
            tline.next_force[0] = f;
        }
        if let (Some(a), Some(top)) = (aline.as_mut(), axial_top.as_mut()) {
            let b = a.arriving_up(0);
            let (w, f) = top.resolve(t, dt, b, a.zeta[0], 1.0 + a.half_damp);
            a.next_speed[0] = w;
            a.next_force[0] = f;
        }
        // the bit
        let zt = tline.zeta[nt - 1];
        let bit = Bit {
            p: problem,
            surface: &surface,
            dt,
            theta,
            z,
            speed: bit_speed,
            axial: bit_axial,
            lt,
            la,
            zt,
            zt_d: zt * (1.0 + tline.half_damp),
            za: aline.as_ref().map(|a| {
                let z = a.zeta[a.n() - 1];
                (z, z * (1.0 + a.half_damp))
            }),
            at: tline.arriving_down(nt),
            aa: aline.as_ref().map_or(0.0, |a| a.arriving_down(a.n())),
            feed: v0,
        };
        let bs = bit.solve();
        if !(bs.speed.is_finite() && bs.axial.is_finite() && bs.depth.is_finite()) {
            return Err(Error::SimulationFailed {
                time: t,
                reason: format!(
                    "the bit's state is not finite (speed {:e} rad/s, axial speed {:e} m/s, depth {:e} m) in regime {:?}",
                    bs.speed, bs.axial, bs.depth, regime
                ),
            });
        }
        let at = bit.at;
        let aa = bit.aa;
        // string's force at the bit at the new time
        tline.next_speed[nt] = bs.speed;
        tline.next_force[nt] = zt * (at - (1.0 + tline.half_damp) * bs.speed);
        if let Some(a) = aline.as_mut() {
            let n = a.n();
            let za = a.zeta[n - 1];
            a.next_speed[n] = bs.axial;
            a.next_force[n] = za * (aa - (1.0 + a.half_damp) * bs.axial);
        }
        // lump states: net torque (force) on each lump after the step
        let upd = |l: &mut Lump, new: f64, old: f64, stuck: bool| {
            l.net = if stuck || l.a == 0.0 {
                0.0
            } else {
                l.a * (new - old) - l.net
            };
        };
        upd(&mut lt, bs.speed, bit_speed, bs.regime == Regime::Stuck);
        upd(&mut la, bs.axial, bit_axial, false);
        // move the bit, write the surface
        let theta1 = theta + 0.5 * dt * (bit_speed + bs.speed);
        let z1 = z + 0.5 * dt * (bit_axial + bs.axial);
        if (theta1 - theta).abs() > 0.25 * spacing {
            return Err(Error::SimulationFailed {
                time: t,
                reason: format!(
                    "the bit turned {:.3e} rad in one step ({:.3e} s), more than a quarter blade spacing: bit speed {:.4e} rad/s in regime {:?}; use a smaller time step",
                    theta1 - theta,
                    dt,
                    bs.speed,
                    bs.regime
                ),
            });
        }
        surface.pass(theta, z, theta1, z1);
        theta = theta1;
        z = z1;
        // events
        let kind = match (regime, bs.regime) {
            (Regime::OffBottom, Regime::Cutting | Regime::Stuck) => Some(EventKind::Landing),
            (Regime::Cutting | Regime::Stuck, Regime::OffBottom) => Some(EventKind::LiftOff),
            (Regime::Cutting, Regime::Stuck) => Some(EventKind::StickStart),
            (Regime::Stuck, Regime::Cutting) => Some(EventKind::StickEnd),
            _ => None,
        };
        if let Some(kind) = kind {
            events.push(WaveEvent { time: t, kind });
        }
        regime = bs.regime;
        bit_speed = bs.speed;
        bit_axial = bs.axial;
        tline.swap();
        if let Some(a) = aline.as_mut() {
            a.swap();
        }
        if config.energy {
            let l = loss_of(&tline, &aline);
            let tp = tline.force[0] * tline.speed[0]
                + aline.as_ref().map_or(0.0, |a| a.force[0] * a.speed[0]);
            let bp = tline.force[nt] * bit_speed
                + aline.as_ref().map_or(0.0, |a| a.force[a.n()] * bit_axial);
            energy.damping_loss += 0.5 * dt * (loss_rate + l);
            energy.top_work += 0.5 * dt * (top_power + tp);
            energy.bit_work += 0.5 * dt * (bit_power + bp);
            (loss_rate, top_power, bit_power) = (l, tp, bp);
        }
        if step % every == 0 {
            samples.push(sample(t, &tline, &bs));
        }
        match (regime, stuck_since) {
            (Regime::Stuck, None) => stuck_since = Some(t),
            (Regime::Stuck, Some(t0)) if stall_possible && t - t0 > 3.0 * t_period => {
                if step % every != 0 {
                    samples.push(sample(t, &tline, &bs));
                }
                stop = WaveStop::Stalled {
                    onset: t0,
                    decided: t,
                };
                break;
            }
            (Regime::Stuck, _) => {}
            _ => stuck_since = None,
        }
    }
    if config.energy {
        energy.stored_end = stored(&tline, &aline).0;
    }
    Ok(WaveTrajectory {
        samples,
        events,
        stop,
        steps: steps_taken,
        grid,
        energy,
        rotary_speed_rad_per_s: omega0,
        steady_depth_m: d0,
        torsional_period_s: t_period,
    })
}

fn validate_config(c: &WaveSimConfig) -> Result<()> {
    let pos = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(name, v, "finite and > 0"))
        }
    };
    pos("duration_s", c.duration_s)?;
    pos("output_interval_s", c.output_interval_s)?;
    pos("surface_nodes_per_step", c.surface_nodes_per_step)?;
    if let Some(h) = c.time_step_s {
        pos("time_step_s", h)?;
    }
    if c.min_cells == 0 {
        return Err(Error::invalid("min_cells", 0.0, ">= 1"));
    }
    if !c.depth_perturbation.is_finite() {
        return Err(Error::invalid(
            "depth_perturbation",
            c.depth_perturbation,
            "finite",
        ));
    }
    if !(c.speed_perturbation.is_finite() && c.speed_perturbation.abs() < 10.0) {
        return Err(Error::invalid(
            "speed_perturbation",
            c.speed_perturbation,
            "finite, in (-10, 10)",
        ));
    }
    let steps = c.duration_s / c.time_step_s.unwrap_or(1e-6);
    if c.time_step_s.is_some() && steps > 1e10 {
        return Err(Error::invalid(
            "time_step_s",
            c.time_step_s.unwrap_or(0.0),
            "at least duration/1e10",
        ));
    }
    Ok(())
}

/// What engineers read off a wave run (over the second half of the run).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveMeasures {
    /// Stick-slip severity (max − min)/(2·mean) of the bit speed.
    pub ssi: Option<f64>,
    /// (Ω₀ − min Ω_b)/Ω₀ (Aarsnes & van de Wouw's M_T; > 0.95 full stick-slip).
    pub speed_drop: Option<f64>,
    /// Fraction of samples with the bit stuck.
    pub stick_fraction: f64,
    /// Fraction of samples off bottom.
    pub off_bottom_fraction: f64,
    /// Mean spacing of stick starts (s), when there are two or more at least a tenth of the
    /// torsional period apart on average.
    pub stick_slip_period_s: Option<f64>,
    /// Why the period is absent although the bit stuck.
    pub stick_slip_note: Option<String>,
    /// Stick events (whole run).
    pub stick_events: usize,
    /// Lift-offs (whole run).
    pub lift_off_events: usize,
    /// Lowest and highest bit speed over Ω₀.
    pub min_bit_speed: Option<f64>,
    /// Highest.
    pub max_bit_speed: Option<f64>,
    /// Mean torque on bit (N·m) and surface torque (N·m).
    pub mean_torque_on_bit_n_m: Option<f64>,
    /// Mean surface torque.
    pub mean_surface_torque_n_m: Option<f64>,
    /// Mean weight on bit (N).
    pub mean_weight_on_bit_n: Option<f64>,
    /// Start of the window (s).
    pub window_start_s: f64,
}

/// [`WaveMeasures`] of a run.
pub fn wave_measures(run: &WaveTrajectory) -> WaveMeasures {
    let s = &run.samples;
    let t_end = s.last().map_or(0.0, |x| x.t);
    let start = 0.5 * t_end;
    let w: Vec<&WaveSample> = s.iter().filter(|x| x.t >= start).collect();
    let n = w.len().max(1) as f64;
    let mean = |f: &dyn Fn(&WaveSample) -> f64| {
        if w.is_empty() {
            None
        } else {
            Some(w.iter().map(|x| f(x)).sum::<f64>() / n)
        }
    };
    let min = w.iter().map(|x| x.bit_speed).fold(f64::INFINITY, f64::min);
    let max = w
        .iter()
        .map(|x| x.bit_speed)
        .fold(f64::NEG_INFINITY, f64::max);
    let mean_speed = mean(&|x| x.bit_speed);
    let ssi = mean_speed
        .filter(|m| *m > 0.0)
        .map(|m| (max - min) / (2.0 * m));
    let sticks: Vec<f64> = run
        .events
        .iter()
        .filter(|e| e.kind == EventKind::StickStart && e.time >= start)
        .map(|e| e.time)
        .collect();
    let (period, note) = if sticks.len() >= 2 {
        let p = (sticks[sticks.len() - 1] - sticks[0]) / (sticks.len() - 1) as f64;
        if p >= 0.1 * run.torsional_period_s {
            (Some(p), None)
        } else {
            (
                None,
                Some(format!(
                    "{} stick starts {:.3e} s apart on average: switching faster than a tenth of the torsional period {:.3} s, not a stick-slip cycle",
                    sticks.len(),
                    p,
                    run.torsional_period_s
                )),
            )
        }
    } else {
        (None, None)
    };
    let finite = |v: f64| v.is_finite().then_some(v);
    WaveMeasures {
        ssi,
        speed_drop: finite(1.0 - min),
        stick_fraction: w.iter().filter(|x| x.regime == Regime::Stuck).count() as f64 / n,
        off_bottom_fraction: w.iter().filter(|x| x.regime == Regime::OffBottom).count() as f64 / n,
        stick_slip_period_s: period,
        stick_slip_note: note,
        stick_events: run
            .events
            .iter()
            .filter(|e| e.kind == EventKind::StickStart)
            .count(),
        lift_off_events: run
            .events
            .iter()
            .filter(|e| e.kind == EventKind::LiftOff)
            .count(),
        min_bit_speed: finite(min),
        max_bit_speed: finite(max),
        mean_torque_on_bit_n_m: mean(&|x| x.torque_on_bit_n_m),
        mean_surface_torque_n_m: mean(&|x| x.surface_torque_n_m),
        mean_weight_on_bit_n: mean(&|x| x.weight_on_bit_n),
        window_start_s: start,
    }
}

/// Growth rate and angular frequency (1/s, rad/s) of a signal sampled at equal spacing `h`,
/// assumed dominated by one complex pair: the least-squares linear prediction
/// x_{n+1} = p₁x_n + p₂x_{n−1}, whose roots are e^{λh}. `None` if the fit is singular or
/// its roots are real.
pub fn prony_pair(x: &[f64], h: f64) -> Option<(f64, f64)> {
    if x.len() < 8 {
        return None;
    }
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    // scale to avoid overflow of growing signals
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return None;
    }
    for k in 1..x.len() - 1 {
        let (x0, x1, x2) = (x[k] / scale, x[k - 1] / scale, x[k + 1] / scale);
        a11 += x0 * x0;
        a12 += x0 * x1;
        a22 += x1 * x1;
        b1 += x0 * x2;
        b2 += x1 * x2;
    }
    let det = a11 * a22 - a12 * a12;
    if det.abs() <= 1e-300 {
        return None;
    }
    let p1 = (b1 * a22 - b2 * a12) / det;
    let p2 = (a11 * b2 - a12 * b1) / det;
    // z² − p1 z − p2 = 0
    let disc = p1 * p1 + 4.0 * p2;
    if disc >= 0.0 {
        return None;
    }
    let z = Complex64::new(0.5 * p1, 0.5 * (-disc).sqrt());
    let l = z.ln() / h;
    Some((l.re, l.im))
}
