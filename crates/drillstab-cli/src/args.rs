//! Command-line arguments as parsed (clap), before validation by the library.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Stick-slip stability of drill strings: characteristic roots of the delayed
/// axial–torsional model (Shi & Li, corrected by ERRATA).
#[derive(Debug, Parser)]
#[command(name = "drillstab", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Rightmost characteristic roots and the stability verdict at one parameter point.
    Roots(RootsArgs),
    /// Every crossing of the imaginary axis along a line of one parameter.
    Critical(CriticalArgs),
    /// Stability chart in a plane of two parameters: picture (SVG) and data (CSV, JSON).
    Chart(ChartArgs),
    /// Reproduce the paper's Figures 5-9 (corrected by ERRATA) as pictures and data.
    Figure(FigureArgs),
    /// Nonlinear run in time: state-dependent delay, stick-slip and bit bounce.
    Simulate(SimulateArgs),
    /// Simulations along a parameter line, walked up and down with continuation: severity
    /// against the parameter (hysteresis shows as two branches).
    Sweep(SweepArgs),
    /// A rig file (geometry, materials, bit, rock) to lumped and dimensionless parameters.
    Convert(ConvertArgs),
    /// The stability chart of a rig in drilling units: RPM x WOB, with ROP iso-lines and the
    /// operating point's margins.
    Map(MapArgs),
    /// Top-drive tuning (issue 12): the soft controller's gains that maximise the stable weight
    /// on bit at the operating RPM, the boundary shift and the sensitivity to f_c.
    Tune(TuneArgs),
    /// A local web explorer: drag the operating point on the RPM x WOB map, simulate it.
    Serve(ServeArgs),
}

#[derive(Debug, Clone, Args)]
pub struct TuneArgs {
    /// The rig description (TOML), with its [operating] point and optionally a [top_drive].
    #[arg(long)]
    pub config: PathBuf,
    /// Controller family: soft_torque or soft_speed (K_p/zeta_p and f_c tuned), or z_torque
    /// (gamma and t_hp tuned) (default: the file's, else soft_torque).
    #[arg(long)]
    pub family: Option<String>,
    /// Top-drive inertia I_TD (kg m^2) (default: the file's [top_drive] inertia_kg_m2).
    #[arg(long, value_name = "KG_M2", allow_negative_numbers = true)]
    pub td_inertia: Option<f64>,
    /// Operating RPM (default: the file's [operating] rpm).
    #[arg(long, allow_negative_numbers = true)]
    pub rpm: Option<f64>,
    /// Nodes per axis of each grid (>= 3).
    #[arg(long, default_value_t = 16)]
    pub grid: usize,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct ServeArgs {
    /// The rig the page starts with (TOML); the example RGD oil-well rig without it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Port (0: any free port, printed on stderr).
    #[arg(long, default_value_t = 8050)]
    pub port: u16,
    /// Address to bind; anything but a loopback address exposes the explorer to the network
    /// (a warning is printed).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
}

#[derive(Debug, Clone, Args)]
pub struct MapArgs {
    /// The rig description (TOML).
    #[arg(long)]
    pub config: PathBuf,
    /// Rotary speed range LO:HI in RPM (or LO:HIrad/s).
    #[arg(long, default_value = "20:200")]
    pub rpm: String,
    /// Weight-on-bit range LO:HI in N, or with a unit kN / MN on the end (e.g. 0:150kN).
    #[arg(long, default_value = "0:150kN")]
    pub wob: String,
    /// Rate-of-penetration range LO:HI in m/h (or LO:HIm/s) on the vertical axis instead of
    /// the weight on bit.
    #[arg(long)]
    pub rop: Option<String>,
    /// Cells as NXxNY.
    #[arg(long, default_value = "160x120")]
    pub cells: String,
    /// Picture (.svg or .png).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Cells as CSV (in drilling units).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Chart, operating point and margins as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// What the rig holds fixed axially: feed (the feed velocity, the paper's model) or
    /// hook_load (the weight on bit). Default: the rig file's `operating.axial_boundary`, else
    /// feed.
    #[arg(long)]
    pub axial_boundary: Option<String>,
    /// The nonlinear envelope instead of the linear map: two simulations per cell, classes
    /// (stable, bistable, stick_slip, bit_bounce, ...) shaded with SSI as intensity, the
    /// linear boundaries overlaid (set --cells small: each cell is two runs).
    #[arg(long)]
    pub nonlinear: bool,
    /// Longest simulation per run with --nonlinear (τ; runs stop when settled).
    #[arg(long, default_value_t = 400.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Draw the torsional (stick-slip) onset of each of these top-drive controllers over the
    /// map, comma-separated (rigid, stiff, soft_torque, soft_speed, z_torque), with the
    /// critical WOB of each at the operating RPM (default: the rig file's [top_drive], if any).
    #[arg(long, value_delimiter = ',', conflicts_with = "nonlinear")]
    pub controllers: Vec<String>,
    /// Top-drive inertia I_TD (kg m^2) for --controllers (default: the file's [top_drive]).
    #[arg(long, value_name = "KG_M2", allow_negative_numbers = true)]
    pub td_inertia: Option<f64>,
    /// No summary on stdout.
    #[arg(long)]
    pub quiet: bool,
    /// The string model, lumped or distributed (default: the rig file's `model`, else
    /// lumped). The distributed map writes --csv, --json and --out (its cells shaded, the --controllers onset lines).
    #[arg(long)]
    pub model: Option<String>,
    /// Distributed model: the damping form of the verdict, roots and onsets: `exact` (the
    /// default: the model as written, sqrt(s(s+k)), roots continued from the quasi-polynomial's
    /// and counted on the exact closed loop) or `high-frequency` (the quasi-polynomial alone).
    #[arg(long, value_name = "FORM")]
    pub damping: Option<String>,
}

#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// The parameter to vary: omega, psi, kappa, nu, ca or ct.
    #[arg(long)]
    pub vary: String,
    /// One end of the line.
    #[arg(long, allow_negative_numbers = true)]
    pub from: f64,
    /// The other end.
    #[arg(long, allow_negative_numbers = true)]
    pub to: f64,
    /// Number of values (>= 2).
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
    /// Duration of each run (τ).
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Initial axial offset of the first run of each pass.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub perturb: f64,
    /// Table as CSV.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Severity against the parameter (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print the sweep as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// What the rig holds fixed axially: feed (default) or hook_load.
    #[arg(long, default_value = "feed")]
    pub axial_boundary: String,
}

#[derive(Debug, Clone, Args)]
pub struct ConvertArgs {
    /// The rig description (TOML, units in the key names; see examples/rgd_oil_well.toml).
    #[arg(long)]
    pub config: PathBuf,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Physical parameters (TOML) instead of the flags.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Duration in dimensionless time τ = ω_T t.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Initial axial offset u(0) in units of the steady depth of cut d₀.
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true)]
    pub perturb: f64,
    /// Wear-flat share of the steady weight, W_f/W_c0 (from --config: from the rig).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wf: f64,
    /// Wear-flat share of the steady torque, T_f/T_c0 (from --config: from the rig).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub tf: f64,
    /// Time series as CSV (t, u, du, phi, dphi, depth, weight, torque, bit_speed, top_speed,
    /// motor_torque, regime, delay).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Pictures (.svg or .png): bit speed and depth of cut over time (stuck blue, off bottom
    /// orange), phase portrait.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print the summary (measures, events) as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// What the rig holds fixed axially: feed (the feed velocity, the paper's model) or
    /// hook_load (the weight on bit). Default: the rig file's `operating.axial_boundary`, else
    /// feed.
    #[arg(long)]
    pub axial_boundary: Option<String>,
    /// Stop once the run has settled on a limit cycle or at the steady state (--duration is
    /// then the longest run).
    #[arg(long)]
    pub until_settled: bool,
    /// Relative tolerance of the integration (absolute: 1e-3 of it), in [1e-12, 1e-3]; default
    /// 1e-8 (the energy balance to 1e-6; the error norm holds the step's error on the stored
    /// rock surface beside the embedded estimate). Lumped model only. At the paper's typical
    /// point 1e-6 takes about 0.55 of the CPU time, with an energy residual of 7e-7 (a chaotic
    /// stick-slip: its measures move within their spread).
    #[arg(long)]
    pub rtol: Option<f64>,
    /// The largest relative energy residual a run may end with, in (0, 1e-2], or `none`
    /// (default 1e-6; `none` with --rtol, which is then kept exactly): a run above it (beyond
    /// rounding) is run again from its start at a tighter tolerance, at most twice, down to
    /// rtol 1e-12. Lightly damped, fast axial
    /// motion over many periods needs it (an undamped bounce at nu 0.01 over 1000 tau leaves
    /// 1.2e-5 at rtol 1e-8). Lumped model only.
    #[arg(long)]
    pub energy_target: Option<String>,
    #[command(flatten)]
    pub top_drive: TopDriveArgs,
    /// With --config: the string model, lumped or distributed (default: the rig file's
    /// `model`, else lumped). The distributed run (wave sections, method of
    /// characteristics) lasts --duration/omega_T seconds of the rig's lumped omega_T, or
    /// --seconds.
    #[arg(long)]
    pub model: Option<String>,
    /// Duration in seconds (the distributed model only; overrides --duration).
    #[arg(long, allow_negative_numbers = true)]
    pub seconds: Option<f64>,
    /// Time step in seconds of the distributed model (default: the shortest section travel
    /// time over 64).
    #[arg(long, allow_negative_numbers = true)]
    pub time_step: Option<f64>,
}

#[derive(Debug, Clone, Args)]
pub struct FigureArgs {
    /// Which figure: 5a, 5b, 6a, 6b, 7, 8, 9 or all.
    pub which: String,
    /// Folder for the pictures and data (created if missing).
    #[arg(long, default_value = "figures")]
    pub out: PathBuf,
    /// No progress and summary.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Clone, Args)]
pub struct ChartArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Horizontal axis as NAME:LO:HI[:CELLS], e.g. omega:0.1:20 (NAME: omega, psi, kappa, nu, ca, ct).
    #[arg(long)]
    pub x: String,
    /// Vertical axis as NAME:LO:HI[:CELLS], e.g. psi:0:15.
    #[arg(long)]
    pub y: String,
    /// Picture to write (.svg).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Cell data to write as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Everything (cells, curves, agreement) to write as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Draw only the torsional-mode (stick-slip) boundary, without whole-system shading.
    #[arg(long)]
    pub torsional_only: bool,
    /// Colour cells by the spectral abscissa (one full spectrum per cell: slower).
    #[arg(long)]
    pub abscissa: bool,
    /// A characteristic quasi-polynomial file (TOML: [[term]] poly = [c0, c1, ...], delay = tau;
    /// optional deflate_zero, [parameters], preset; see docs/quasi_polynomials.md) instead of
    /// the drill string; --x and --y then name two of its parameters.
    #[arg(long, value_name = "FILE")]
    pub quasi_polynomial: Option<PathBuf>,
    /// With --quasi-polynomial: set a named parameter of the file, NAME=VALUE (repeatable).
    #[arg(long, value_name = "NAME=VALUE", requires = "quasi_polynomial")]
    pub set: Vec<String>,
    /// No summary on stdout.
    #[arg(long)]
    pub quiet: bool,
    /// The nonlinear envelope instead of the linear chart: two simulations per cell (from the
    /// steady state, and from a developed stick-slip state), classified as stable, bistable,
    /// limit_cycle, stick_slip, bit_bounce, stick_slip_and_bounce, stalled or undetermined,
    /// with the linear boundaries overlaid.
    #[arg(long)]
    pub nonlinear: bool,
    /// Longest simulation per run with --nonlinear (runs stop when settled).
    #[arg(long, default_value_t = 400.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// The axial boundary of the runs with --nonlinear: feed or hook_load.
    #[arg(long, default_value = "feed")]
    pub axial_boundary: String,
    #[command(flatten)]
    pub top_drive: ChartTopDriveArgs,
}

/// A top drive on the chart's lumped string in dimensionless groups (docs/top_drive.md §3):
/// all three of --td-j, --td-gp, --td-gi give a PI; adding --td-gamma, --td-z and --td-theta
/// gives Z-torque. Without them the top is rigid (today's chart).
#[derive(Debug, Clone, Args, Default)]
pub struct ChartTopDriveArgs {
    /// j = I_TD/I, the top-drive inertia over the lumped string's, in (0, 1e12].
    #[arg(long, value_name = "J", allow_negative_numbers = true)]
    pub td_j: Option<f64>,
    /// g_p = K_p/sqrt(k_T I), the proportional gain over the string's impedance, in [0, 1e12].
    #[arg(long, value_name = "G_P", allow_negative_numbers = true)]
    pub td_gp: Option<f64>,
    /// g_i = K_i/k_T, the integral gain over the string's stiffness, in [0, 1e12].
    #[arg(long, value_name = "G_I", allow_negative_numbers = true)]
    pub td_gi: Option<f64>,
    /// Z-torque's tuning factor gamma on the pipe-torque correction, in [0, 10].
    #[arg(long, value_name = "GAMMA", allow_negative_numbers = true)]
    pub td_gamma: Option<f64>,
    /// Z-torque's z = zeta_p/sqrt(k_T I), the pipe impedance of the correction, in (0, 1e6].
    #[arg(long, value_name = "Z", allow_negative_numbers = true)]
    pub td_z: Option<f64>,
    /// Z-torque's theta = omega_T t_hp, the high-pass time constant, in (0, 1e6].
    #[arg(long, value_name = "THETA", allow_negative_numbers = true)]
    pub td_theta: Option<f64>,
}

impl ChartTopDriveArgs {
    /// Whether any of the flags was given.
    pub fn any(&self) -> bool {
        [
            self.td_j,
            self.td_gp,
            self.td_gi,
            self.td_gamma,
            self.td_z,
            self.td_theta,
        ]
        .iter()
        .any(Option::is_some)
    }
}

/// Which crossings count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    /// Every crossing.
    All,
    /// Axial-type crossings (axial fraction >= 1/2).
    Axial,
    /// Torsional-type crossings (the stick-slip limit).
    Torsional,
}

#[derive(Debug, Clone, Args)]
pub struct CriticalArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Physical parameters (TOML) for the fixed parameters instead of the flags.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The parameter to vary: omega, psi, kappa, nu, ca or ct.
    #[arg(long)]
    pub vary: String,
    /// Start of the line (the walk goes from here towards --to).
    #[arg(long, allow_negative_numbers = true)]
    pub from: f64,
    /// End of the line (may be below --from).
    #[arg(long, allow_negative_numbers = true)]
    pub to: f64,
    /// Which crossings count.
    #[arg(long, value_enum, default_value_t = ModeArg::All)]
    pub mode: ModeArg,
    /// A characteristic quasi-polynomial file (TOML: [[term]] poly = [c0, c1, ...], delay = tau;
    /// optional deflate_zero, [parameters], preset; see docs/quasi_polynomials.md) instead of
    /// the drill string; --vary then names one of its parameters.
    #[arg(long, value_name = "FILE")]
    pub quasi_polynomial: Option<PathBuf>,
    /// With --quasi-polynomial: set a named parameter of the file, NAME=VALUE (repeatable).
    #[arg(long, value_name = "NAME=VALUE", requires = "quasi_polynomial")]
    pub set: Vec<String>,
    /// With --quasi-polynomial or the distributed model: scan points before bisection (>= 2).
    #[arg(long, default_value_t = 65)]
    pub scan: usize,
    #[command(flatten)]
    pub top_drive: TopDriveArgs,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// With --config: the string model, lumped or distributed (default: the rig file's
    /// `model`, else lumped). The distributed model varies rpm, wob, top_reflection,
    /// torsional_damping_per_s or axial_damping_per_s.
    #[arg(long, requires = "config")]
    pub model: Option<String>,
    /// Distributed model: the damping form of the verdict, roots and onsets: `exact` (the
    /// default: the model as written, sqrt(s(s+k)), roots continued from the quasi-polynomial's
    /// and counted on the exact closed loop) or `high-frequency` (the quasi-polynomial alone).
    #[arg(long, value_name = "FORM", requires = "config")]
    pub damping: Option<String>,
}

/// The top drive on a rig file's string (issue 12): the named tuning and overrides. Without
/// these flags the rig file's `[top_drive]` table is used; without either the top is rigid.
#[derive(Debug, Clone, Args, Default)]
pub struct TopDriveArgs {
    /// Top-drive controller: rigid, stiff, soft_torque, soft_speed or z_torque (needs --config
    /// with a rig description; replaces the file's [top_drive] controller).
    #[arg(long, value_name = "NAME")]
    pub controller: Option<String>,
    /// Top-drive inertia I_TD (kg m^2).
    #[arg(long, value_name = "KG_M2", allow_negative_numbers = true)]
    pub td_inertia: Option<f64>,
    /// Proportional gain K_p (N m s/rad), replacing the tuning's.
    #[arg(long, allow_negative_numbers = true)]
    pub kp: Option<f64>,
    /// Integral gain K_i (N m/rad), replacing the tuning's.
    #[arg(long, allow_negative_numbers = true)]
    pub ki: Option<f64>,
    /// K_p/zeta_p of the soft tunings (default 4).
    #[arg(long, allow_negative_numbers = true)]
    pub kp_factor: Option<f64>,
    /// Tuning frequency f_c (Hz) of the soft tunings (default: the string's first torsional mode).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub fc_hz: Option<f64>,
}

impl TopDriveArgs {
    /// Whether any top-drive flag was given.
    pub fn any(&self) -> bool {
        self.controller.is_some()
            || self.td_inertia.is_some()
            || self.kp.is_some()
            || self.ki.is_some()
            || self.kp_factor.is_some()
            || self.fc_hz.is_some()
    }
}

/// The dimensionless point (defaults: the paper's N = 4, ν = 0.1, c_A = c_T = 0.05 with
/// κ = 0.5, Ψ = 2, Ω = 1).
#[derive(Debug, Clone, Args)]
pub struct PointArgs {
    /// Number of blades N (integer >= 1).
    #[arg(long, default_value_t = 4, allow_negative_numbers = true)]
    pub blades: i64,
    /// ν = ω_T/ω_A, torsional over axial natural frequency (> 0).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub nu: f64,
    /// κ = k_A/(k_A + ζsaN), axial stiffness of the string relative to the rock (in [0, 1]).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub kappa: f64,
    /// Axial damping ratio c_A (>= 0).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub ca: f64,
    /// Torsional damping ratio c_T (>= 0).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub ct: f64,
    /// Dimensionless cutting depth Ψ (>= 0).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub psi: f64,
    /// Dimensionless rotary speed Ω = Ω_rot/ω_T (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub omega: f64,
}

#[derive(Debug, Clone, Args)]
pub struct RootsArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Physical parameters (TOML, SI units in the key names) instead of the flags above.
    #[arg(long, conflicts_with = "system")]
    pub config: Option<PathBuf>,
    /// A general linear delay system x' = A x + B x(t - tau) (TOML: a, b, tau).
    #[arg(long, conflicts_with = "quasi_polynomial")]
    pub system: Option<PathBuf>,
    /// A characteristic quasi-polynomial file (TOML: [[term]] poly = [c0, c1, ...], delay = tau;
    /// optional deflate_zero, [parameters], preset; see docs/quasi_polynomials.md) instead of
    /// the drill string.
    #[arg(long, value_name = "FILE")]
    pub quasi_polynomial: Option<PathBuf>,
    /// With --quasi-polynomial: set a named parameter of the file, NAME=VALUE (repeatable).
    #[arg(long, value_name = "NAME=VALUE", requires = "quasi_polynomial")]
    pub set: Vec<String>,
    /// List at most K roots.
    #[arg(long, value_name = "K")]
    pub count: Option<usize>,
    /// List every root with Re λ above this floor (default: automatic, the rightmost dozen).
    #[arg(long, allow_negative_numbers = true)]
    pub floor: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// The rig's axial boundary: feed (default; the paper's model) or hook_load (weight on bit
    /// held: linearised as the feed model at kappa = 0 with nu/sqrt(1-kappa), c_A/sqrt(1-kappa)).
    #[arg(long, default_value = "feed", conflicts_with = "system")]
    pub axial_boundary: String,
    #[command(flatten)]
    pub top_drive: TopDriveArgs,
    /// With --config: the string model, lumped or distributed (default: the rig file's
    /// `model`, else lumped).
    #[arg(long, requires = "config")]
    pub model: Option<String>,
    /// Distributed model: the damping form of the verdict, roots and onsets: `exact` (the
    /// default: the model as written, sqrt(s(s+k)), roots continued from the quasi-polynomial's
    /// and counted on the exact closed loop) or `high-frequency` (the quasi-polynomial alone).
    #[arg(long, value_name = "FORM", requires = "config")]
    pub damping: Option<String>,
    /// Distributed model: the exact damping form (the default, as `--damping exact`), and list
    /// the exact root each high-frequency root was continued to (JSON
    /// `exact_damping_roots`, paired with `high_frequency.roots`).
    #[arg(long, requires = "config")]
    pub exact_damping: bool,
}

impl RootsArgs {
    /// The `--axial-boundary` flag when it differs from the default `feed` (the distributed
    /// model then reads the rig file's `operating.axial_boundary`).
    pub fn axial_boundary_flag(&self) -> Option<&str> {
        (self.axial_boundary != "feed").then_some(self.axial_boundary.as_str())
    }
}
