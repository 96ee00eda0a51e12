//! The handlers: request bodies parsed and checked against the documented limits before any
//! work, the work done by the library on a blocking thread with the request's budget, and the
//! answer tagged with the request's sequence number and parameters.

use crate::App;
use crate::slots::{Channel, MAX_CLIENT_ID, Superseded};
use axum::body::Bytes;
use axum::extract::rejection::QueryRejection;
use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Response};
use drillstab::Error;
use drillstab::budget::Budget;
use drillstab::characteristic::Mode;
use drillstab::chart::{Axis, ChartConfig};
use drillstab::map::{MapSpec, operating_point, rig_map};
use drillstab::params::Parameter;
use drillstab::params::rig::{Operating, RigDescription, parse_rig_toml};
use drillstab::simulate::measures::measures;
use drillstab::simulate::{Regime, SimulationConfig, simulate as run_simulation};
use drillstab::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::collections::HashMap;
use std::sync::Arc;

/// Most cells of one map request (the page asks for 100 × 80).
pub const MAX_MAP_CELLS: usize = 40_000;

/// Most cells on one axis of a map request.
pub const MAX_MAP_AXIS: usize = 400;

/// Longest simulation of the panel, in dimensionless time τ (about 300 torsional periods at
/// the example rig; a few seconds of work at most).
pub const MAX_DURATION: f64 = 2000.0;

/// Most points per plotted series of the simulation panel (the run is decimated to it).
pub const MAX_PLOT_POINTS: usize = 1500;

/// Roots listed for the operating point.
pub const LISTED_ROOTS: usize = 8;

/// An error answer: status and one line.
#[derive(Debug)]
pub struct ApiError {
    status: StatusCode,
    message: String,
}

impl ApiError {
    fn bad(message: impl Into<String>) -> Self {
        Self {
            status: StatusCode::BAD_REQUEST,
            message: message.into(),
        }
    }
}

impl From<Error> for ApiError {
    /// Bad input (the parameter named with its range) is 400, a cancelled computation 409,
    /// a numerical failure 422.
    fn from(e: Error) -> Self {
        let status = match e {
            Error::InvalidParameter { .. }
            | Error::InvalidRange { .. }
            | Error::InvalidSystem(_)
            | Error::InvalidTopDrive(_)
            | Error::TooLarge { .. } => StatusCode::BAD_REQUEST,
            Error::Cancelled => StatusCode::CONFLICT,
            _ => StatusCode::UNPROCESSABLE_ENTITY,
        };
        Self {
            status,
            message: e.to_string(),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status, axum::Json(json!({ "error": self.message }))).into_response()
    }
}

fn superseded(seq: u64, s: Superseded) -> Response {
    (
        StatusCode::CONFLICT,
        axum::Json(json!({
            "error": format!("request {seq} superseded by request {}", s.newest),
            "seq": seq,
            "superseded": true,
        })),
    )
        .into_response()
}

/// `GET /`: the page.
pub async fn page() -> Html<&'static str> {
    Html(crate::PAGE)
}

/// Unknown routes: 404 with a message.
pub async fn not_found() -> ApiError {
    ApiError {
        status: StatusCode::NOT_FOUND,
        message: "no such route (the page is /, the API under /api/)".into(),
    }
}

/// `GET /api/rig`: the rig the server started with.
pub async fn initial_rig(State(app): State<Arc<App>>) -> axum::Json<RigDescription> {
    axum::Json(app.initial)
}

/// `POST /api/rig?name=FILE`: a rig TOML (the body) parsed and validated by the CLI's parser;
/// a refusal carries the CLI's message for a file shown as `FILE`.
pub async fn upload_rig(
    query: Result<Query<HashMap<String, String>>, QueryRejection>,
    body: Bytes,
) -> Result<axum::Json<RigDescription>, ApiError> {
    let Query(q) = query.map_err(|e| ApiError::bad(format!("query: {e}")))?;
    let name = q.get("name").map_or("rig.toml", String::as_str);
    let text = std::str::from_utf8(&body)
        .map_err(|e| ApiError::bad(format!("{name}: not UTF-8 text ({e})")))?;
    match parse_rig_toml(text) {
        Ok(Some(rig)) => Ok(axum::Json(rig)),
        Ok(None) => Err(ApiError::bad(format!(
            "{name}: map needs a rig description ([pipe], [collars], ...)"
        ))),
        Err(e) => Err(ApiError::bad(e.in_file(name))),
    }
}

/// `POST /api/toml`: a rig (JSON) written as a rig TOML file.
pub async fn rig_toml(body: Bytes) -> Result<Response, ApiError> {
    let rig: RigDescription = parse_json(&body, "rig")?;
    rig.validate()?;
    let text = toml::to_string(&rig).map_err(|e| ApiError::bad(format!("rig: {e}")))?;
    Ok((
        [(header::CONTENT_TYPE, "application/toml; charset=utf-8")],
        text,
    )
        .into_response())
}

fn parse_json<T: DeserializeOwned>(body: &[u8], what: &str) -> Result<T, ApiError> {
    serde_json::from_slice(body).map_err(|e| ApiError::bad(format!("{what}: {e}")))
}

/// The envelope of a computing request.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Envelope {
    /// The page's id (one per tab): requests of one client cancel each other.
    client: String,
    /// Increasing per client and endpoint.
    seq: u64,
    /// What to compute (echoed in the answer).
    params: Value,
}

/// The map's ranges in drilling units.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapRange {
    /// RPM range.
    pub rpm: [f64; 2],
    /// WOB range (kN).
    pub wob_kn: [f64; 2],
    /// Cells (RPM, WOB).
    pub cells: [usize; 2],
}

impl MapRange {
    /// The library's spec; the axial boundary is the rig's (`operating.axial_boundary`).
    fn spec(&self, rig: &RigDescription) -> Result<MapSpec, ApiError> {
        let [nx, ny] = self.cells;
        if nx > MAX_MAP_AXIS || ny > MAX_MAP_AXIS || nx * ny > MAX_MAP_CELLS {
            return Err(ApiError::bad(format!(
                "map.cells must be at most {MAX_MAP_AXIS} per axis and {MAX_MAP_CELLS} in all, got {nx} x {ny}"
            )));
        }
        Ok(MapSpec {
            rpm: (self.rpm[0], self.rpm[1]),
            wob_n: (self.wob_kn[0] * 1e3, self.wob_kn[1] * 1e3),
            rop_m_per_h: None,
            cells: (nx, ny),
            axial_boundary: rig
                .operating
                .and_then(|o| o.axial_boundary)
                .unwrap_or_default(),
        })
    }
}

/// Parameters of `/api/map` and `/api/point`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapParams {
    /// The rig, with its operating point.
    pub rig: RigDescription,
    /// The map's ranges.
    pub map: MapRange,
}

/// Parameters of `/api/simulate`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulateParams {
    /// The rig, with its operating point.
    pub rig: RigDescription,
    /// Duration in τ (torsional periods × 2π), in (0, [`MAX_DURATION`]].
    pub duration: f64,
    /// Initial axial offset u(0) in units of d₀, in [0, 1].
    pub perturb: f64,
}

/// Parse the envelope and its parameters (400 on any defect, before any work), take the
/// client's slot on `channel` (cancelling its previous computation), compute on a blocking
/// thread, and answer only if no newer request arrived meanwhile.
async fn run<P, F>(app: Arc<App>, channel: Channel, body: Bytes, compute: F) -> Response
where
    P: DeserializeOwned + Send + 'static,
    F: FnOnce(P, Budget) -> Result<Value, ApiError> + Send + 'static,
{
    let env: Envelope = match parse_json(&body, "request") {
        Ok(e) => e,
        Err(e) => return e.into_response(),
    };
    if env.client.is_empty() || env.client.len() > MAX_CLIENT_ID {
        return ApiError::bad(format!(
            "client must be 1 to {MAX_CLIENT_ID} bytes, got {}",
            env.client.len()
        ))
        .into_response();
    }
    let params: P = match serde_json::from_value(env.params.clone()) {
        Ok(p) => p,
        Err(e) => return ApiError::bad(format!("params: {e}")).into_response(),
    };
    let budget = match app.slots.begin(&env.client, channel, env.seq) {
        Ok(b) => b,
        Err(s) => return superseded(env.seq, s),
    };
    let result = tokio::task::spawn_blocking(move || compute(params, budget)).await;
    let current = app.slots.finish(&env.client, channel, env.seq);
    match (result, current) {
        (_, Err(s)) => superseded(env.seq, s),
        (Ok(Ok(value)), Ok(stamp)) => axum::Json(json!({
            "seq": env.seq,
            "answered": stamp,
            "params": env.params,
            "result": value,
        }))
        .into_response(),
        (Ok(Err(e)), Ok(_)) => e.into_response(),
        (Err(join), Ok(_)) => ApiError {
            status: StatusCode::INTERNAL_SERVER_ERROR,
            message: format!("computation failed: {join}"),
        }
        .into_response(),
    }
}

/// `POST /api/map`: the RPM × WOB map of the rig ([`rig_map`]), cancelled by a newer request.
pub async fn map(State(app): State<Arc<App>>, body: Bytes) -> Response {
    run(app, Channel::Map, body, |p: MapParams, budget| {
        let spec = p.map.spec(&p.rig)?;
        let config = ChartConfig {
            budget,
            ..ChartConfig::default()
        };
        let m = rig_map(&p.rig, &spec, &config)?;
        Ok(json!({
            "display": m.display,
            "iso_lines": m.iso_lines,
            "friction_weight_kn": m.friction_weight_n / 1e3,
            "disagreements": m.chart.disagreements,
            // the shading is the rigid top's; with a controlled top drive its stick-slip
            // onset is the line `top_drive_onset` ([`crate::controlled`])
            "shading": "rigid_top",
            "top_drive_onset": m.top_drive_onset,
        }))
    })
    .await
}

/// Most cells of an envelope request (each is up to two simulations of up to 400 τ: about
/// 30 ms of CPU per cell on the example rig, so 1200 cells take some 20 s on 2 cores).
pub const MAX_ENVELOPE_CELLS: usize = 1200;

/// Parameters of `/api/envelope`: the map's rig and range, with its own (coarse) cells.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeParams {
    /// The rig (its operating point is not used).
    pub rig: RigDescription,
    /// The range; `cells` at most [`MAX_ENVELOPE_CELLS`] in all.
    pub map: MapRange,
}

/// The nonlinear envelope over the map's range ([`drillstab::map::rig_envelope`]): each
/// cell's class and SSI, with the linear map of the same cells.
pub fn envelope_answer(p: &EnvelopeParams, budget: Budget) -> Result<Value, ApiError> {
    let [nx, ny] = p.map.cells;
    if nx * ny > MAX_ENVELOPE_CELLS {
        return Err(ApiError::bad(format!(
            "map.cells of the envelope must be at most {MAX_ENVELOPE_CELLS} in all (two simulations per cell), got {nx} x {ny}"
        )));
    }
    let spec = p.map.spec(&p.rig)?;
    let chart = ChartConfig {
        budget: budget.clone(),
        ..ChartConfig::default()
    };
    let cfg = drillstab::envelope::EnvelopeConfig {
        budget,
        ..drillstab::envelope::EnvelopeConfig::default()
    };
    let (m, e) = drillstab::map::rig_envelope(&p.rig, &spec, &chart, &cfg)?;
    let classes: Vec<&str> = e.cells.iter().map(|c| c.class.name()).collect();
    let ssi: Vec<Option<f64>> = e.cells.iter().map(|c| c.ssi).collect();
    let counts: serde_json::Map<String, Value> = e
        .counts
        .iter()
        .map(|(c, n)| (c.name().to_string(), json!(n)))
        .collect();
    Ok(json!({
        "x": m.display.x,
        "y": m.display.y,
        "classes": classes,
        "ssi": ssi,
        "counts": counts,
    }))
}

/// `POST /api/envelope`: the nonlinear envelope on demand, cancelled by a newer request.
pub async fn envelope(State(app): State<Arc<App>>, body: Bytes) -> Response {
    run(app, Channel::Envelope, body, |p: EnvelopeParams, budget| {
        envelope_answer(&p, budget)
    })
    .await
}

/// Unstable roots of one mode family.
fn unstable_of(roots: &[drillstab::spectrum::Root], modes: &[Mode]) -> usize {
    roots
        .iter()
        .filter(|r| r.re > 0.0 && modes.contains(&r.mode))
        .count()
}

/// The verdict of the steady state and of its torsional (stick-slip) and axial (bit-bounce)
/// modes at the rig's operating point, the margins in WOB and RPM to the nearest crossing
/// (searched over the map's range, [`operating_point`]), and the rightmost roots.
pub fn point_answer(p: &MapParams, budget: Budget) -> Result<Value, ApiError> {
    let top = crate::controlled::controlled_top(&p.rig)?;
    let spec = p.map.spec(&p.rig)?;
    p.rig.validate()?;
    spec.validate(&p.rig)?;
    let Some(op) = p.rig.operating else {
        return Err(ApiError::bad(
            "operating: the explorer needs an operating point (rpm and weight_on_bit_n)",
        ));
    };
    if let Some(td) = &top {
        let op = Operating {
            axial_boundary: Some(spec.axial_boundary),
            ..op
        };
        return crate::controlled::point_answer(&p.rig, td, op, &spec, budget);
    }
    let w_f = p.rig.friction_weight_n();
    let x = Axis {
        parameter: Parameter::Omega,
        lo: p.rig.omega_of_rpm(spec.rpm.0)?,
        hi: p.rig.omega_of_rpm(spec.rpm.1)?,
        cells: spec.cells.0,
    };
    let y = Axis {
        parameter: Parameter::Psi,
        lo: p.rig.psi_of_wob(spec.wob_n.0.max(w_f))?,
        hi: p.rig.psi_of_wob(spec.wob_n.1)?,
        cells: spec.cells.1,
    };
    let dimensionless = p.rig.physical(Some(op))?.to_dimensionless()?;
    let spectrum = drill_string_spectrum(
        &dimensionless,
        &SpectrumConfig {
            budget: budget.clone(),
            ..SpectrumConfig::default()
        },
    )?;
    budget.check()?;
    let operating = operating_point(&p.rig, op, &x, &y)?;
    let family = |modes: &[Mode]| {
        if unstable_of(&spectrum.roots, modes) > 0 {
            Verdict::Unstable
        } else if spectrum.verdict == Verdict::Marginal {
            Verdict::Marginal
        } else {
            Verdict::Stable
        }
    };
    let roots: Vec<Value> = spectrum
        .roots
        .iter()
        .filter(|r| r.im >= 0.0)
        .take(LISTED_ROOTS)
        .map(|r| json!({ "re": r.re, "im": r.im, "mode": r.mode, "residual": r.residual }))
        .collect();
    Ok(json!({
        "verdict": spectrum.verdict,
        "stick_slip": family(&[Mode::Torsional, Mode::Coupled]),
        "bit_bounce": family(&[Mode::Axial, Mode::Coupled]),
        "unstable_count": spectrum.unstable_count,
        "spectral_abscissa": spectrum.spectral_abscissa,
        "roots": roots,
        "operating": operating,
        "friction_weight_kn": w_f / 1e3,
    }))
}

/// `POST /api/point`: [`point_answer`], superseded by a newer request.
pub async fn point(State(app): State<Arc<App>>, body: Bytes) -> Response {
    run(app, Channel::Point, body, |p: MapParams, budget| {
        point_answer(&p, budget)
    })
    .await
}

/// An interval of time (s) in one regime.
#[derive(Debug, Clone, Copy, Serialize)]
struct Interval {
    start_s: f64,
    end_s: f64,
}

/// The simulation panel: a bounded run at the rig's operating point (the CLI's `simulate
/// --config`: wear-flat shares from the steady state, the rig's axial boundary), in seconds,
/// RPM and mm.
pub fn simulate_answer(p: &SimulateParams, budget: Budget) -> Result<Value, ApiError> {
    let top_drive = match crate::controlled::controlled_top(&p.rig)? {
        Some(td) => p.rig.top_boundary_at_operating(&td)?,
        None => drillstab::top_drive::linear::TopBoundary::Rigid,
    };
    if !(p.duration > 0.0 && p.duration <= MAX_DURATION) {
        return Err(ApiError::bad(format!(
            "duration must be in (0, {MAX_DURATION}] (dimensionless time), got {}",
            p.duration
        )));
    }
    if !(0.0..=1.0).contains(&p.perturb) {
        return Err(ApiError::bad(format!(
            "perturb must be in [0, 1] (initial axial offset in units of d0), got {}",
            p.perturb
        )));
    }
    let phys = p.rig.physical(None)?;
    let ss = phys.steady_state()?;
    let d = phys.to_dimensionless()?;
    let axial_boundary = p
        .rig
        .operating
        .and_then(|o| o.axial_boundary)
        .unwrap_or_default();
    let config = SimulationConfig {
        duration: p.duration,
        perturbation: p.perturb,
        friction_weight_ratio: ss.friction_weight_n / ss.cutting_weight_n,
        friction_torque_ratio: ss.friction_torque_n_m / ss.cutting_torque_n_m,
        axial_boundary,
        budget,
        top_drive,
        ..SimulationConfig::default()
    };
    let run = run_simulation(&d, &config)?;
    let advance = f64::from(d.n_blades) * d.omega / (2.0 * std::f64::consts::PI);
    let m = measures(&run, d.psi, advance);
    // τ = ω_T t; bit speed Θ′/Ω × RPM; depth δ·d₀ (mm)
    let seconds = 1.0 / ss.torsional_frequency_rad_per_s;
    let rpm = p.rig.operating.map_or(0.0, |o| o.rpm);
    let d0_mm = ss.depth_of_cut_m * 1e3;
    let stride = run.samples.len().div_ceil(MAX_PLOT_POINTS).max(1);
    let picked: Vec<_> = run.samples.iter().step_by(stride).collect();
    let intervals = |regime: Regime| {
        let mut out: Vec<Interval> = Vec::new();
        let mut start: Option<f64> = None;
        for s in &run.samples {
            match (s.regime == regime, start) {
                (true, None) => start = Some(s.t),
                (false, Some(t0)) => {
                    out.push(Interval {
                        start_s: t0 * seconds,
                        end_s: s.t * seconds,
                    });
                    start = None;
                }
                _ => {}
            }
        }
        if let (Some(t0), Some(last)) = (start, run.samples.last()) {
            out.push(Interval {
                start_s: t0 * seconds,
                end_s: last.t * seconds,
            });
        }
        out
    };
    Ok(json!({
        "t_s": picked.iter().map(|s| s.t * seconds).collect::<Vec<_>>(),
        "bit_rpm": picked.iter().map(|s| s.bit_speed * rpm).collect::<Vec<_>>(),
        "depth_mm": picked.iter().map(|s| s.depth * d0_mm).collect::<Vec<_>>(),
        "stick": intervals(Regime::Stuck),
        "off_bottom": intervals(Regime::OffBottom),
        "measures": m,
        "stop": run.stop,
        "samples": run.samples.len(),
        "rpm": rpm,
        "depth_of_cut_mm": d0_mm,
    }))
}

/// `POST /api/simulate`: [`simulate_answer`], cancelled by a newer request.
pub async fn simulate(State(app): State<Arc<App>>, body: Bytes) -> Response {
    run(app, Channel::Simulate, body, |p: SimulateParams, budget| {
        simulate_answer(&p, budget)
    })
    .await
}
