//! Helpers of the server tests: one request through the router, the app on the example rig,
//! the example rig as JSON at a weight on bit.

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use drillstab::Parameter;
use drillstab::boundary::{CrossingConfig, crossings_along};
use drillstab::characteristic::Mode;
use drillstab_web::{App, example_rig, router};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use std::sync::Arc;
use tower::ServiceExt;

pub async fn call(
    r: &Router,
    method: &str,
    uri: &str,
    body: impl Into<Body>,
) -> (StatusCode, Value) {
    let req = Request::builder()
        .method(method)
        .uri(uri)
        .header("content-type", "application/json")
        .body(body.into())
        .unwrap();
    let res = r.clone().oneshot(req).await.unwrap();
    let status = res.status();
    let bytes = res.into_body().collect().await.unwrap().to_bytes();
    let value = serde_json::from_slice(&bytes)
        .unwrap_or_else(|_| Value::String(String::from_utf8_lossy(&bytes).into_owned()));
    (status, value)
}

pub fn app() -> (Arc<App>, Router) {
    let app = App::new(example_rig());
    let r = router(app.clone());
    (app, r)
}

pub fn rig_json(wob_kn: f64) -> Value {
    let mut rig = serde_json::to_value(example_rig()).unwrap();
    rig["operating"]["weight_on_bit_n"] = json!(wob_kn * 1e3);
    rig
}

/// The first torsional crossing along Ψ at the operating RPM, by the D-subdivision (the
/// `critical` command's method), as a WOB in kN.
pub fn critical_wob_kn() -> f64 {
    let rig = example_rig();
    let p = rig.physical(None).unwrap().to_dimensionless().unwrap();
    let line = crossings_along(&p, Parameter::Psi, 0.0, 20.0, &CrossingConfig::default()).unwrap();
    let first = line
        .transitions
        .iter()
        .find(|t| t.mode == Mode::Torsional)
        .expect("a torsional crossing below Psi = 20");
    rig.wob_of_psi(first.value).unwrap() / 1e3
}
