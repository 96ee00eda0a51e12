//! The explorer with a controlled top drive (the rig's `[top_drive]`): the point's verdict and
//! margins, the map's onset line and the simulation through the top drive's model. In their own
//! process, apart from the memory count of `server.rs`'s rapid-request test.

use axum::http::StatusCode;
use drillstab::params::rig::RigDescription;
use drillstab_web::example_rig;
use serde_json::{Value, json};

mod common;
use common::{app, call, critical_wob_kn, rig_json};

fn soft_rig_json(wob_kn: f64) -> Value {
    let mut rig = rig_json(wob_kn);
    rig["top_drive"] = json!({"controller": "soft_torque", "inertia_kg_m2": 2900.0});
    rig
}

fn soft_point_request(seq: u64, wob_kn: f64) -> String {
    json!({
        "client": "soft",
        "seq": seq,
        "params": {
            "rig": soft_rig_json(wob_kn),
            "map": { "rpm": [20.0, 200.0], "wob_kn": [0.0, 150.0], "cells": [10, 8] },
        },
    })
    .to_string()
}

/// The soft-torque top drive's stick-slip onset at `rpm` by the D-subdivision of its
/// characteristic function (`map --controllers`' method), in kN.
fn soft_onset_kn(rpm: f64) -> f64 {
    let rig: RigDescription = serde_json::from_value(soft_rig_json(60.0)).unwrap();
    let td = rig.top_drive(None).unwrap();
    drillstab::top_drive::tune::onset_wob_along_rpm(&rig, &td, &[rpm], Default::default()).unwrap()
        [0]
    .expect("a torsional onset")
        / 1e3
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_controlled_top_drive_moves_the_verdict_to_its_own_onset() {
    // the verdict is the controlled quasi-polynomial's spectrum (roots and the argument-principle
    // count); the onset the D-subdivision of the same characteristic: two methods
    let (_, r) = app();
    let rpm = example_rig().operating.unwrap().rpm;
    let w_soft = soft_onset_kn(rpm);
    let w_rigid = critical_wob_kn();
    // soft torque buys weight on bit at this RPM (and the two onsets are far enough apart
    // for the probes below to tell them apart)
    assert!(w_soft > w_rigid + 1.0, "{w_soft} vs {w_rigid}");
    for (seq, wob, expected) in [
        (1, w_soft - 0.05, "stable"),
        (2, w_soft + 0.05, "unstable"),
        // between the rigid top's onset and the soft one: stable only with the top drive
        (3, 0.5 * (w_rigid + w_soft), "stable"),
    ] {
        let (status, v) = call(&r, "POST", "/api/point", soft_point_request(seq, wob)).await;
        assert_eq!(status, StatusCode::OK, "{v}");
        let res = &v["result"];
        assert_eq!(
            res["stick_slip"], expected,
            "at {wob} kN (soft onset {w_soft})"
        );
        assert_eq!(res["top_drive"]["controller"], "soft_torque");
        let onset = res["top_drive"]["onset_wob_kn"].as_f64().unwrap();
        assert!(
            (onset - w_soft).abs() < 1e-9 * w_soft,
            "{onset} vs {w_soft}"
        );
    }
    // the WOB margin reaches the onset; at the RPM margin the onset line passes through W₀
    let w0 = 0.5 * (w_rigid + w_soft);
    let (_, v) = call(&r, "POST", "/api/point", soft_point_request(4, w0)).await;
    let m = &v["result"]["operating"]["margin"];
    let up = m["wob_increase_kn"].as_f64().unwrap();
    assert!((w0 + up - w_soft).abs() < 1e-6 * w_soft, "{up}");
    assert!(m["wob_decrease_kn"].is_null());
    for (key, sign) in [("rpm_increase", 1.0), ("rpm_decrease", -1.0)] {
        if let Some(d) = m[key].as_f64() {
            let w = soft_onset_kn(rpm + sign * d);
            assert!((w - w0).abs() < 1e-3 * w0, "{key} {d}: onset {w} vs {w0}");
        }
    }
    // the map carries the onset line, equal to the library's at the operating RPM's neighbours
    let body = json!({"client": "soft-map", "seq": 1, "params": {"rig": soft_rig_json(60.0), "map": {"rpm": [20.0, 200.0], "wob_kn": [0.0, 150.0], "cells": [10, 8]}}});
    let (status, v) = call(&r, "POST", "/api/map", body.to_string()).await;
    assert_eq!(status, StatusCode::OK, "{v}");
    let line = &v["result"]["top_drive_onset"];
    assert_eq!(v["result"]["shading"], "rigid_top");
    let rpms: Vec<f64> = serde_json::from_value(line["rpm"].clone()).unwrap();
    let wobs: Vec<Option<f64>> = serde_json::from_value(line["wob_kn"].clone()).unwrap();
    assert_eq!(rpms.len(), drillstab_web::controlled::ONSET_LINE_POINTS);
    let k = rpms.len() / 3;
    let w = wobs[k].expect("an onset");
    assert!((w - soft_onset_kn(rpms[k])).abs() < 1e-9 * w);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_simulation_panel_runs_the_controlled_top_drive() {
    // unperturbed, the controlled string starts at its steady state (the PI's integrator holds
    // the steady torque, the top turns at the set speed); the example rig's steady state is
    // unstable in its axial (bit-bounce) mode at every weight at 60 RPM, with the top drive
    // as without, so round-off grows at the rate Re λ₁ ≈ 1.17 and is seen only after τ ≈ 20
    let (_, r) = app();
    let body = json!({"client": "t", "seq": 1, "params": {"rig": soft_rig_json(60.0), "duration": 10.0, "perturb": 0.0}});
    let (status, v) = call(&r, "POST", "/api/simulate", body.to_string()).await;
    assert_eq!(status, StatusCode::OK, "{v}");
    let rpm: Vec<f64> = serde_json::from_value(v["result"]["bit_rpm"].clone()).unwrap();
    let worst = rpm.iter().map(|x| (x - 60.0).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-6, "{worst}");
    // a small perturbation grows at the controlled spectrum's rate (1 %): the simulation's
    // 7-state model against the characteristic quasi-polynomial of the point answer
    let body = json!({"client": "t", "seq": 2, "params": {"rig": soft_rig_json(60.0), "duration": 100.0, "perturb": 0.0}});
    let (_, sim) = call(&r, "POST", "/api/simulate", body.to_string()).await;
    let (_, point) = call(&r, "POST", "/api/point", soft_point_request(5, 60.0)).await;
    let rate = sim["result"]["measures"]["growth_rate"].as_f64().unwrap();
    let abscissa = point["result"]["spectral_abscissa"].as_f64().unwrap();
    assert!(
        (rate - abscissa).abs() < 1e-2 * abscissa,
        "{rate} vs {abscissa}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_envelope_runs_with_the_controlled_top_drive() {
    // the library's rig_envelope with the rig's top drive (runs and per-cell verdicts
    // controlled): at high RPM, where the axial mode is stable, the soft top is stable over a
    // wider band of weight than the rigid one
    let (_, r) = app();
    let req = |rig: Value| json!({"client": "env", "seq": 1, "params": {"rig": rig, "map": {"rpm": [150.0, 200.0], "wob_kn": [100.0, 180.0], "cells": [2, 4]}}});
    let stable = |v: &Value| v["result"]["counts"]["stable"].as_u64().unwrap_or(0);
    let (status, soft) = call(
        &r,
        "POST",
        "/api/envelope",
        req(soft_rig_json(60.0)).to_string(),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{soft}");
    let (_, rigid) = call(&r, "POST", "/api/envelope", req(rig_json(60.0)).to_string()).await;
    let total: u64 = soft["result"]["counts"]
        .as_object()
        .unwrap()
        .values()
        .map(|n| n.as_u64().unwrap())
        .sum();
    assert_eq!(total, 8);
    assert!(stable(&soft) > stable(&rigid), "{soft} {rigid}");
}
