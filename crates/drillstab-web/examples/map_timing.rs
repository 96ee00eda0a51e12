//! Where the time of the explorer's 100 × 80 map goes: the example rig's map with the curves
//! and the per-cell counts switched on and off (`cargo run --release -p drillstab-web
//! --example map_timing`).

use drillstab::chart::ChartConfig;
use drillstab::map::{MapSpec, rig_map};
use std::time::Instant;

/// CPU time of this process (user + system, s) from /proc/self/stat (Linux; 0 elsewhere): on
/// a machine shared with other work the wall time overstates the map's cost, the CPU time
/// does not.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // after the command name (in parentheses) come fields 3, 4, …: utime is field 14, stime 15
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |k: usize| f.get(k).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn main() {
    let mut rig = drillstab_web::example_rig();
    rig.operating = None;
    let spec = MapSpec {
        rpm: (20.0, 200.0),
        wob_n: (0.0, 150e3),
        rop_m_per_h: None,
        cells: (100, 80),
        axial_boundary: drillstab::AxialBoundary::ImposedFeed,
    };
    for (curves, verify) in [(true, true), (false, true), (true, false), (false, false)] {
        let config = ChartConfig {
            curves,
            verify_cells: verify,
            ..ChartConfig::default()
        };
        let t = Instant::now();
        let cpu = cpu_seconds();
        let runs = 3;
        let mut m = None;
        for _ in 0..runs {
            m = Some(rig_map(&rig, &spec, &config).unwrap());
        }
        let m = m.unwrap();
        println!(
            "curves {curves:5} per-cell counts {verify:5}: {:7.1} ms wall, {:7.1} ms CPU ({} curves, {} disagreements)",
            t.elapsed().as_secs_f64() * 1e3 / runs as f64,
            (cpu_seconds() - cpu) * 1e3 / runs as f64,
            m.chart.curves.len(),
            m.chart.disagreements
        );
    }
    // a controlled top drive (soft torque): the onset line drawn over the map, and the point
    // answer through the controlled characteristic, against the rigid point
    let mut soft = drillstab_web::example_rig();
    soft.top_drive = Some(drillstab::top_drive::TopDriveSpec::of(
        drillstab::top_drive::Tuning::SoftTorque,
        Some(2900.0),
    ));
    let td = drillstab::map::controlled_top(&soft).unwrap().unwrap();
    let budget = drillstab::budget::Budget::unlimited();
    let runs = 5;
    let t = Instant::now();
    for _ in 0..runs {
        drillstab::map::onset_line(&soft, &td, "soft_torque", spec.rpm, spec.axial_boundary)
            .unwrap();
    }
    println!(
        "soft-torque onset line ({} RPMs): {:7.1} ms wall",
        drillstab::map::ONSET_LINE_POINTS,
        t.elapsed().as_secs_f64() * 1e3 / runs as f64
    );
    let params = |rig: &drillstab::params::rig::RigDescription| drillstab_web::api::MapParams {
        rig: *rig,
        map: serde_json::from_value(
            serde_json::json!({"rpm": [20.0, 200.0], "wob_kn": [0.0, 150.0], "cells": [100, 80]}),
        )
        .unwrap(),
    };
    for (name, rig) in [
        ("rigid", drillstab_web::example_rig()),
        ("soft torque", soft),
    ] {
        let p = params(&rig);
        let t = Instant::now();
        for _ in 0..runs {
            drillstab_web::api::point_answer(&p, budget.clone()).unwrap();
        }
        println!(
            "point answer, {name}: {:7.1} ms wall",
            t.elapsed().as_secs_f64() * 1e3 / runs as f64
        );
    }
}
