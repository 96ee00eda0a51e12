//! The local web explorer of drillstab (`drillstab serve`): an [axum] router over the
//! `drillstab` library and one self-contained page (embedded with `include_str!`; no build
//! step, no files read at request time).
//!
//! Endpoints (all answers JSON, errors `{"error": message}`):
//!
//! | route | body | answer |
//! |---|---|---|
//! | `GET /` | – | the page |
//! | `GET /api/rig` | – | the rig the server started with (`--config`, else the example rig) |
//! | `POST /api/rig?name=FILE` | a rig TOML | the parsed rig, or 400 with the CLI's message for `FILE` |
//! | `POST /api/toml` | a rig (JSON) | the rig as TOML text |
//! | `POST /api/point` | `{client, seq, params: {rig, map}}` | verdict, stick-slip verdict, margins, rightmost roots |
//! | `POST /api/map` | `{client, seq, params: {rig, map}}` | the RPM × WOB map ([`drillstab::map::rig_map`]) |
//! | `POST /api/simulate` | `{client, seq, params: {rig, duration, perturb}}` | bit speed, depth of cut, stick and off-bottom intervals, measures |
//!
//! Every computing answer carries the request's `seq` and echoes its `params`; a request
//! superseded by a newer one of the same client and endpoint is cancelled through its
//! [`drillstab::budget::Budget`] and answered 409 (see [`slots`]), so a result is only ever
//! answered for the newest parameters. Malformed bodies and parameters outside the documented
//! ranges are answered 400 with one line naming the field (the library's messages); numerical
//! failures 422.

pub mod api;
pub mod controlled;
pub mod slots;

use axum::Router;
use axum::routing::{get, post};
use drillstab::params::rig::RigDescription;
use std::sync::Arc;

/// The page, embedded in the binary.
pub const PAGE: &str = include_str!("../assets/index.html");

/// The example rig (`examples/rgd_oil_well.toml`), embedded: the page's start when no
/// `--config` is given.
pub const EXAMPLE_RIG: &str = include_str!("../../../examples/rgd_oil_well.toml");

/// Shared state of the handlers.
#[derive(Debug)]
pub struct App {
    /// The rig the page starts with.
    pub initial: RigDescription,
    /// Newest-request-wins slots of the computing endpoints.
    pub slots: slots::Slots,
}

impl App {
    /// State with the page's starting rig.
    pub fn new(initial: RigDescription) -> Arc<Self> {
        Arc::new(Self {
            initial,
            slots: slots::Slots::default(),
        })
    }
}

/// The example rig, parsed.
pub fn example_rig() -> RigDescription {
    drillstab::params::rig::parse_rig_toml(EXAMPLE_RIG)
        .ok()
        .flatten()
        .expect("the embedded example rig is a valid rig description")
}

/// The router of the explorer over `app`.
pub fn router(app: Arc<App>) -> Router {
    Router::new()
        .route("/", get(api::page))
        .route("/api/rig", get(api::initial_rig).post(api::upload_rig))
        .route("/api/toml", post(api::rig_toml))
        .route("/api/point", post(api::point))
        .route("/api/map", post(api::map))
        .route("/api/simulate", post(api::simulate))
        .route("/api/envelope", post(api::envelope))
        .fallback(api::not_found)
        .with_state(app)
}

/// Serve `router` on `listener` until `shutdown` completes (the CLI passes a future that never
/// does: its Ctrl-C handler ends the process).
pub async fn serve(
    listener: tokio::net::TcpListener,
    router: Router,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    axum::serve(listener, router)
        .with_graceful_shutdown(shutdown)
        .await
}
