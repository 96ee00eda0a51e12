//! The server without a browser: refusals (400 with the field named), the rig file's message,
//! answers computed for the parameters asked, 1000 rapid slider requests (no stale answer,
//! no growth of memory or of the server's bookkeeping), cancellation of a superseded map.

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use drillstab::params::rig::RigDescription;
use drillstab_web::{EXAMPLE_RIG, example_rig};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use std::time::Duration;
use tower::ServiceExt;

mod common;
use common::{app, call, critical_wob_kn, rig_json};

fn point_request(seq: u64, wob_kn: f64, cells: [usize; 2]) -> String {
    json!({
        "client": "test",
        "seq": seq,
        "params": {
            "rig": rig_json(wob_kn),
            "map": { "rpm": [20.0, 200.0], "wob_kn": [0.0, 150.0], "cells": cells },
        },
    })
    .to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_requests_are_refused_with_400_and_a_message() {
    let (app, r) = app();
    let ok_rig = rig_json(60.0);
    let map = json!({ "rpm": [20.0, 200.0], "wob_kn": [0.0, 150.0], "cells": [10, 8] });
    let mut bad_rig = ok_rig.clone();
    bad_rig["pipe"]["length_m"] = json!(-5.0);
    let mut soft_rig = ok_rig.clone();
    soft_rig["top_drive"] = json!({"controller": "soft_torque"});
    let cases: Vec<(&str, String, &str)> = vec![
        ("/api/point", "not json".into(), "request: expected ident"),
        ("/api/point", "{}".into(), "request: missing field `client`"),
        (
            "/api/point",
            json!({"client": "t", "seq": 1, "params": {}, "extra": 1}).to_string(),
            "request: unknown field `extra`",
        ),
        (
            "/api/point",
            json!({"client": "t", "seq": -1, "params": {}}).to_string(),
            "request: invalid value: integer `-1`",
        ),
        (
            "/api/point",
            json!({"client": "", "seq": 1, "params": {}}).to_string(),
            "client must be 1 to 64 bytes, got 0",
        ),
        (
            "/api/map",
            json!({"client": "t", "seq": 1, "params": {"rig": ok_rig}}).to_string(),
            "params: missing field `map`",
        ),
        (
            "/api/map",
            json!({"client": "t", "seq": 2, "params": {"rig": ok_rig, "map": {"rpm": [20, 200], "wob_kn": [0, 150], "cells": [500, 500]}}}).to_string(),
            "map.cells must be at most 400 per axis and 40000 in all, got 500 x 500",
        ),
        (
            "/api/envelope",
            json!({"client": "t", "seq": 3, "params": {"rig": ok_rig, "map": {"rpm": [20, 200], "wob_kn": [0, 150], "cells": [50, 40]}}}).to_string(),
            "map.cells of the envelope must be at most 1200 in all (two simulations per cell), got 50 x 40",
        ),
        (
            "/api/point",
            json!({"client": "t2", "seq": 1, "params": {"rig": soft_rig, "map": map}}).to_string(),
            "top_drive.inertia_kg_m2 is required for controller = \"soft_torque\"",
        ),
        (
            "/api/map",
            json!({"client": "t", "seq": 3, "params": {"rig": ok_rig, "map": {"rpm": [200, 20], "wob_kn": [0, 150], "cells": [10, 8]}}}).to_string(),
            "rpm range",
        ),
        (
            "/api/point",
            json!({"client": "t", "seq": 4, "params": {"rig": bad_rig, "map": map}}).to_string(),
            "pipe.length_m must be > 0, got -5",
        ),
        (
            "/api/simulate",
            json!({"client": "t", "seq": 1, "params": {"rig": ok_rig, "duration": -1.0, "perturb": 0.0}}).to_string(),
            "duration must be in (0, 2000] (dimensionless time), got -1",
        ),
        (
            "/api/simulate",
            json!({"client": "t", "seq": 2, "params": {"rig": ok_rig, "duration": 10.0, "perturb": 5.0}}).to_string(),
            "perturb must be in [0, 1]",
        ),
        ("/api/toml", "{\"pipe\": 1}".into(), "rig: invalid type"),
    ];
    for (uri, body, expected) in cases {
        let (status, v) = call(&r, "POST", uri, body.clone()).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{uri} {body}: {v}");
        let msg = v["error"].as_str().unwrap_or_default();
        assert!(msg.starts_with(expected), "{uri} {body}: {msg:?}");
    }
    // refusals take no slot and cancel nothing (except the one with a valid envelope whose
    // parameters the library refused: it took its slot and finished)
    assert_eq!(app.slots.running(), 0);
    let (status, v) = call(&r, "GET", "/nowhere", Body::empty()).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(v["error"].as_str().unwrap().starts_with("no such route"));
    let (status, v) = call(&r, "POST", "/api/rig?name=x.toml", vec![0xff_u8, 0xfe]).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(
        v["error"]
            .as_str()
            .unwrap()
            .starts_with("x.toml: not UTF-8 text")
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_uploaded_rig_file_is_refused_with_the_cli_message() {
    let (_, r) = app();
    // the CLI prints "error: bad_rig.toml, line 11: ..." for this file (crates/drillstab-cli
    // reads it through the same params::rig::parse_rig_toml); the browser test compares with
    // the CLI binary itself
    let bad = EXAMPLE_RIG.replace("inner_diameter_m = 0.1086", "inner_diameter_m = 0.13");
    let (status, v) = call(&r, "POST", "/api/rig?name=bad_rig.toml", bad).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(
        v["error"],
        "bad_rig.toml, line 11: pipe.inner_diameter_m must be < pipe.outer_diameter_m (0.127), got 0.13"
    );
    let (status, v) = call(&r, "POST", "/api/rig?name=s.toml", "[pipe\n").await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(
        v["error"]
            .as_str()
            .unwrap()
            .starts_with("s.toml: TOML parse error at line 1"),
        "{v}"
    );
    let (status, v) = call(&r, "POST", "/api/rig?name=l.toml", "mass_kg = 1.0\n").await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(
        v["error"],
        "l.toml: map needs a rig description ([pipe], [collars], ...)"
    );
    // a good file is the example rig; exported as TOML and read back it is the same rig
    let (status, v) = call(&r, "POST", "/api/rig?name=ok.toml", EXAMPLE_RIG).await;
    assert_eq!(status, StatusCode::OK);
    let parsed: RigDescription = serde_json::from_value(v.clone()).unwrap();
    assert_eq!(parsed, example_rig());
    let req = Request::post("/api/toml")
        .body(Body::from(v.to_string()))
        .unwrap();
    let res = r.clone().oneshot(req).await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let text =
        String::from_utf8(res.into_body().collect().await.unwrap().to_bytes().to_vec()).unwrap();
    let (status, back) = call(&r, "POST", "/api/rig?name=export.toml", text).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(back, v);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_stick_slip_verdict_flips_at_the_critical_weight() {
    // the verdict is the spectrum's (roots and count at the point), the boundary the line
    // crossing's: two methods
    let (_, r) = app();
    let w_c = critical_wob_kn();
    for (seq, wob, expected) in [
        (1, w_c - 0.05, "stable"),
        (2, w_c + 0.05, "unstable"),
        (3, 60.0, "stable"),
    ] {
        let (status, v) = call(&r, "POST", "/api/point", point_request(seq, wob, [10, 8])).await;
        assert_eq!(status, StatusCode::OK, "{v}");
        assert_eq!(
            v["result"]["stick_slip"], expected,
            "at {wob} kN (critical {w_c})"
        );
        assert_eq!(v["seq"], seq);
    }
    // at 60 kN the margin upwards in WOB reaches the same crossing
    let (_, v) = call(&r, "POST", "/api/point", point_request(4, 60.0, [10, 8])).await;
    let up = v["result"]["operating"]["margin"]["wob_increase_kn"]
        .as_f64()
        .unwrap();
    assert!((60.0 + up - w_c).abs() < 1e-6 * w_c, "{up} vs {w_c}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_simulation_panel_answers_in_seconds_rpm_and_mm() {
    let (_, r) = app();
    let body = json!({"client": "t", "seq": 1, "params": {"rig": rig_json(60.0), "duration": 100.0, "perturb": 0.0}});
    let (status, v) = call(&r, "POST", "/api/simulate", body.to_string()).await;
    assert_eq!(status, StatusCode::OK, "{v}");
    let res = &v["result"];
    let omega_t = example_rig().torsional_frequency().unwrap();
    let t: Vec<f64> = serde_json::from_value(res["t_s"].clone()).unwrap();
    let rpm: Vec<f64> = serde_json::from_value(res["bit_rpm"].clone()).unwrap();
    let depth: Vec<f64> = serde_json::from_value(res["depth_mm"].clone()).unwrap();
    assert!(t.len() <= drillstab_web::api::MAX_PLOT_POINTS && t.len() == rpm.len());
    // τ = ω_T t: the run ends at τ = 100
    assert!(
        (t.last().unwrap() * omega_t - 100.0).abs() < 0.05,
        "{:?}",
        t.last()
    );
    // unperturbed: the bit stays at the steady state (60 RPM, d₀ = 2.1914 mm per blade from
    // d₀ = (W₀ − W_f)/(ζ s a N), `drillstab convert`)
    let d0_mm = (60e3 - 25.92e3) / (0.6 * 60e6 * 0.108 * 4.0) * 1e3;
    assert!((rpm[0] - 60.0).abs() < 1e-9 && (depth[0] - d0_mm).abs() < 1e-9 * d0_mm);
}

fn rss_kb() -> Option<u64> {
    std::fs::read_to_string("/proc/self/status")
        .ok()?
        .lines()
        .find(|l| l.starts_with("VmRSS:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

/// `n` slider moves from seq `from`: nine sent without waiting (a drag sends faster than
/// answers come), the tenth awaited (the hand pauses).
async fn burst(r: &Router, from: u64, n: u64) -> Vec<(u64, f64, StatusCode, Value)> {
    let mut tasks = Vec::new();
    let mut out = Vec::new();
    for seq in from..from + n {
        let wob = 40.0 + (seq % 100) as f64;
        let r = r.clone();
        let request = async move {
            let (status, v) =
                call(&r, "POST", "/api/point", point_request(seq, wob, [10, 8])).await;
            (seq, wob, status, v)
        };
        if (seq - from) % 10 == 9 {
            out.push(request.await);
        } else {
            tasks.push(tokio::spawn(request));
            tokio::time::sleep(Duration::from_micros(200)).await;
        }
    }
    for t in tasks {
        out.push(t.await.unwrap());
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_thousand_rapid_slider_requests_answer_nothing_stale_and_leak_nothing() {
    let (app, r) = app();
    burst(&r, 1, 100).await; // warm-up: allocator pools, thread pool
    let before = rss_kb();
    let answers = burst(&r, 101, 1000).await;
    let after = rss_kb();
    let mut stale = 0;
    let mut answered = 0;
    let mut newest_answered = 0; // seq of the latest 200 in the server's order
    // in the order the server answered (its stamps): the order in which the client's tasks
    // see their answers complete differs under load, an older answer recorded after a newer
    // one that the server sent later
    let mut by_order: Vec<_> = answers.iter().collect();
    by_order.sort_by_key(|a| a.3["answered"].as_u64().unwrap_or(u64::MAX));
    for (seq, wob, status, v) in by_order {
        match *status {
            StatusCode::OK => {
                answered += 1;
                // computed for exactly the parameters asked
                let w = v["result"]["operating"]["weight_on_bit_kn"]
                    .as_f64()
                    .unwrap();
                let echoed = v["params"]["rig"]["operating"]["weight_on_bit_n"]
                    .as_f64()
                    .unwrap();
                if v["seq"] != *seq || (w - wob).abs() > 1e-9 || (echoed - wob * 1e3).abs() > 1e-6 {
                    stale += 1;
                }
                // an answer older than one already answered would put old parameters on screen
                if *seq < newest_answered {
                    stale += 1;
                }
                newest_answered = *seq;
            }
            StatusCode::CONFLICT => assert_eq!(v["superseded"], true, "{v}"),
            s => panic!("seq {seq}: {s} {v}"),
        }
    }
    let last = answers.iter().find(|a| a.0 == 1100).unwrap();
    assert_eq!(last.2, StatusCode::OK, "the newest request is answered");
    assert_eq!(stale, 0, "stale answers");
    // every pause is answered (the awaited tenth request is the newest when it finishes)
    assert!(answered >= 100, "{answered} answered");
    eprintln!(
        "1000 requests: {answered} answered, {} superseded; RSS {before:?} -> {after:?} kB",
        1000 - answered
    );
    // the bookkeeping holds one slot and no running computation
    assert_eq!(app.slots.len(), 1);
    assert_eq!(app.slots.running(), 0);
    // memory: no growth beyond allocator noise (a leak of one map answer per request would
    // be > 50 MB here)
    if let (Some(b), Some(a)) = (before, after) {
        assert!(a < b + 16 * 1024, "RSS grew from {b} kB to {a} kB");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_newer_map_request_cancels_the_running_one() {
    let (app, r) = app();
    let map = |seq: u64, cells: [usize; 2]| {
        json!({"client": "t", "seq": seq, "params": {"rig": rig_json(60.0), "map": {"rpm": [20.0, 200.0], "wob_kn": [0.0, 150.0], "cells": cells}}}).to_string()
    };
    let r1 = r.clone();
    let big = tokio::spawn(async move { call(&r1, "POST", "/api/map", map(1, [200, 200])).await });
    // the big map takes seconds: the small one arrives while it runs
    while app.slots.running() == 0 {
        tokio::task::yield_now().await;
    }
    let (status, small) = call(&r, "POST", "/api/map", map(2, [12, 10])).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(small["result"]["display"]["x"]["cells"], 12);
    let (status, v) = big.await.unwrap();
    assert_eq!(status, StatusCode::CONFLICT, "{v}");
    assert_eq!(v["error"], "request 1 superseded by request 2");
    // a late request older than the newest is refused at once
    let (status, _) = call(&r, "POST", "/api/map", map(1, [12, 10])).await;
    assert_eq!(status, StatusCode::CONFLICT);
    assert_eq!(app.slots.running(), 0);
}
