//! Issue 12 from outside: `roots` and `critical` with a top drive from the rig file or flags.

use std::process::{Command, Output};

fn drillstab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_drillstab"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = drillstab(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn example(name: &str) -> String {
    format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn rig_file_top_drive_gives_its_roots_and_onset_and_critical_agrees() {
    let rig = example("rgd_top_drive.toml");
    let v = json(&["roots", "--config", &rig, "--json"]);
    assert_eq!(v["top_drive"]["controller"]["kind"], "pi");
    assert_eq!(v["degree"], 6);
    assert_eq!(v["complete"], true);
    let onset = v["torsional_onset"]["psi"].as_f64().unwrap();
    for r in v["roots"].as_array().unwrap() {
        assert!(r["residual"].as_f64().unwrap() <= 1e-12);
    }
    // critical along Ψ: the count rises by a pair exactly at the onset (a second method)
    let c = json(&[
        "critical", "--config", &rig, "--vary", "psi", "--from", "0", "--to", "15", "--scan", "16",
        "--json",
    ]);
    assert_eq!(c["torsional_onset"]["psi"].as_f64().unwrap(), onset);
    let crossing = c["critical"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| (k["value"].as_f64().unwrap() / onset - 1.0).abs() < 1e-8)
        .expect("a count change at the onset");
    assert_eq!(
        crossing["after"][1].as_u64().unwrap(),
        crossing["before"][1].as_u64().unwrap() + 2
    );
}

#[test]
fn rigid_controller_flag_is_todays_answer() {
    let rig = example("rgd_top_drive.toml");
    let plain = json(&["roots", "--config", &example("rgd_oil_well.toml"), "--json"]);
    let rigid = json(&["roots", "--config", &rig, "--controller", "rigid", "--json"]);
    assert_eq!(plain, rigid);
    // stiff with flags on a rig without [top_drive]
    let stiff = json(&[
        "roots",
        "--config",
        &example("rgd_oil_well.toml"),
        "--controller",
        "stiff",
        "--td-inertia",
        "2900",
        "--json",
    ]);
    assert_eq!(stiff["top_drive"]["inertia_kg_m2"], 2900.0);
    // K_p = 100 ζ_p
    let kp = stiff["top_drive"]["controller"]["kp"].as_f64().unwrap();
    let zeta = stiff["pipe_impedance_n_m_s"].as_f64().unwrap();
    assert!((kp / zeta - 100.0).abs() < 1e-12);
}

#[test]
fn bad_top_drive_input_exits_2_naming_the_key() {
    let rig = example("rgd_top_drive.toml");
    let plain = example("rgd_oil_well.toml");
    for (args, message) in [
        (
            vec!["roots", "--config", &rig, "--td-inertia", "-3"],
            "top_drive.inertia_kg_m2 must be in (0, 1e12], got -3",
        ),
        (
            vec!["roots", "--config", &plain, "--controller", "soft_torque"],
            "top_drive.inertia_kg_m2 is required for controller = \"soft_torque\"",
        ),
        (
            vec!["roots", "--controller", "stiff"],
            "--controller and the top-drive flags need --config with a rig file",
        ),
        (
            vec!["roots", "--config", &rig, "--controller", "softer"],
            "top_drive.controller must be one of rigid, stiff, soft_torque, soft_speed, z_torque, got `softer`",
        ),
        (
            vec![
                "critical", "--config", &rig, "--vary", "kappa", "--from", "0", "--to", "1",
            ],
            "with a top drive, vary must be psi or omega, got kappa",
        ),
        (
            vec![
                "map",
                "--config",
                &rig,
                "--nonlinear",
                "--cells",
                "2x2",
                "--td-inertia",
                "100",
            ],
            "--controllers and --td-inertia draw linear onset lines; map --nonlinear simulates the rig file's [top_drive]",
        ),
    ] {
        let out = drillstab(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn tune_finds_gains_whose_onset_roots_confirms() {
    let rig = example("rgd_top_drive.toml");
    let t = json(&["tune", "--config", &rig, "--grid", "10", "--json"]);
    let r = &t["result"];
    let best = r["best"]["psi"].as_f64().unwrap();
    assert!(best >= r["published"]["psi"].as_f64().unwrap());
    assert!(t["shift_over_rigid"].as_f64().unwrap() > 1.0);
    let kp = r["top_drive"]["controller"]["kp"].as_f64().unwrap();
    let ki = r["top_drive"]["controller"]["ki"].as_f64().unwrap();
    // the same gains through `roots` give the same onset
    let v = json(&[
        "roots",
        "--config",
        &rig,
        "--kp",
        &format!("{kp:e}"),
        "--ki",
        &format!("{ki:e}"),
        "--json",
    ]);
    let onset = v["torsional_onset"]["psi"].as_f64().unwrap();
    assert!((onset / best - 1.0).abs() < 1e-9, "{onset} vs {best}");
}

#[test]
fn map_draws_each_controllers_onset_and_the_rigid_one_is_the_maps_margin() {
    let rig = example("rgd_top_drive.toml");
    let dir = std::env::temp_dir().join(format!("drillstab-td-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (svg, js) = (dir.join("map.svg"), dir.join("map.json"));
    let out = drillstab(&[
        "map",
        "--config",
        &rig,
        "--cells",
        "24x16",
        "--controllers",
        "rigid,soft_torque,z_torque",
        "--out",
        svg.to_str().unwrap(),
        "--json",
        js.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&js).unwrap()).expect("JSON");
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("stick-slip onset, soft_torque"));
    let c = v["controllers"].as_array().unwrap();
    assert_eq!(c.len(), 3);
    let at = |k: usize| c[k]["operating_wob_kn"].as_f64().unwrap();
    let reach = |v: &serde_json::Value| {
        let o = &v["operating_point"];
        o["weight_on_bit_kn"].as_f64().unwrap() + o["margin"]["wob_increase_kn"].as_f64().unwrap()
    };
    // the rig's own soft-torque top: the operating point's WOB margin is to its onset
    assert!(
        (at(1) / reach(&v) - 1.0).abs() < 1e-9,
        "{} vs {}",
        at(1),
        reach(&v)
    );
    // rigid: the rigid rig's map margin (chart crossing search) to the torsional boundary
    let plain = example("rgd_oil_well.toml");
    let out = drillstab(&[
        "map",
        "--config",
        &plain,
        "--cells",
        "24x16",
        "--json",
        js.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success());
    let rigid: serde_json::Value = serde_json::from_slice(&std::fs::read(&js).unwrap()).unwrap();
    assert!(
        (at(0) / reach(&rigid) - 1.0).abs() < 1e-9,
        "{} vs {}",
        at(0),
        reach(&rigid)
    );
    // soft_torque: the rig file's top drive, the onset `roots` reports
    let r = json(&["roots", "--config", &rig, "--json"]);
    let w = r["torsional_onset"]["weight_on_bit_n"].as_f64().unwrap() / 1e3;
    assert!((at(1) / w - 1.0).abs() < 1e-12);
    assert_eq!(c[1]["rpm"].as_array().unwrap().len(), 121);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn simulate_takes_the_top_drive_and_balances_the_motors_work() {
    let rig = example("rgd_top_drive.toml");
    let v = json(&[
        "simulate",
        "--config",
        &rig,
        "--duration",
        "40",
        "--perturb",
        "1e-3",
        "--json",
    ]);
    assert_eq!(v["top_drive"]["kind"], "controlled");
    assert!(v["energy_residual"].as_f64().unwrap() <= 1e-6, "{v}");
    let rigid = json(&[
        "simulate",
        "--config",
        &rig,
        "--controller",
        "rigid",
        "--duration",
        "40",
        "--perturb",
        "1e-3",
        "--json",
    ]);
    let plain = json(&[
        "simulate",
        "--config",
        &example("rgd_oil_well.toml"),
        "--duration",
        "40",
        "--perturb",
        "1e-3",
        "--json",
    ]);
    assert_eq!(rigid, plain);
    assert_eq!(plain["top_drive"]["kind"], "rigid");
}

#[test]
fn map_draws_the_rig_files_own_top_drive_by_default() {
    let dir = std::env::temp_dir().join(format!("drillstab-td-map2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let js = dir.join("map.json");
    let run = |rig: &str| {
        let out = drillstab(&[
            "map",
            "--config",
            &example(rig),
            "--cells",
            "12x8",
            "--json",
            js.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&js).unwrap()).unwrap();
        // absent when no line is drawn (the map object stays the Python RigMap's)
        v["controllers"].as_array().cloned().unwrap_or_default()
    };
    let with = run("rgd_top_drive.toml");
    assert_eq!(with.len(), 1);
    assert_eq!(with[0]["controller"], "soft_torque");
    assert!(run("rgd_oil_well.toml").is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tune_z_torque_reports_its_correction() {
    let t = json(&[
        "tune",
        "--config",
        &example("rgd_top_drive.toml"),
        "--family",
        "z_torque",
        "--grid",
        "8",
        "--json",
    ]);
    assert_eq!(t["family"], "z_torque");
    let r = &t["result"];
    assert!(r["best"]["psi"].as_f64().unwrap() >= r["published"]["psi"].as_f64().unwrap());
    assert_eq!(r["top_drive"]["controller"]["kind"], "z_torque");
    assert_eq!(r["sensitivity"].as_array().unwrap().len(), 6);
}

#[test]
fn roots_notes_a_steady_torque_beyond_the_motor_limit() {
    let text = std::fs::read_to_string(example("rgd_top_drive.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("drillstab-td-limit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let notes = |limit: f64| {
        let path = dir.join(format!("rig-{limit}.toml"));
        std::fs::write(
            &path,
            text.replace(
                "inertia_kg_m2 = 2900.0",
                &format!("inertia_kg_m2 = 2900.0\ntorque_limit_n_m = {limit:?}"),
            ),
        )
        .unwrap();
        let v = json(&["roots", "--config", path.to_str().unwrap(), "--json"]);
        v["notes"].as_array().unwrap().clone()
    };
    // the steady torque at 60 kN (the rig's operating point) is about 3.9 kN m
    let over = notes(1000.0);
    assert!(over.iter().any(|n| {
        n.as_str()
            .unwrap()
            .contains("exceeds the top drive's limit")
    }));
    let inside = notes(60e3);
    assert!(!inside.iter().any(|n| n.as_str().unwrap().contains("limit")));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `chart ... --json FILE` and the file's JSON.
fn chart_json(extra: &[&str]) -> serde_json::Value {
    let path = std::env::temp_dir().join(format!(
        "drillstab-td-chart-{}-{}.json",
        std::process::id(),
        extra.len()
    ));
    let mut args = vec![
        "chart",
        "--x",
        "omega:0.6:2.6:4",
        "--y",
        "psi:0.02:0.62:24",
        "--kappa",
        "1",
        "--quiet",
        "--json",
    ];
    let p = path.to_str().unwrap().to_string();
    args.push(&p);
    args.extend_from_slice(extra);
    let out = drillstab(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

#[test]
fn chart_with_a_very_stiff_top_drive_has_the_rigid_boundary() {
    // today's rigid chart (D-subdivision on the closed-form D along each column) against the
    // top-drive chart (count changes bisected) of n = G(λ² + 1.4λ + 1), G = 1e10
    let rigid = chart_json(&[]);
    let stiff = chart_json(&["--td-j", "1e10", "--td-gp", "1.4e10", "--td-gi", "1e10"]);
    let pts = |v: &serde_json::Value| -> Vec<(f64, f64)> {
        v["chart"]["column_crossings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
            .collect()
    };
    let (a, b) = (pts(&rigid), pts(&stiff));
    assert!(a.len() >= 4 && a.len() == b.len(), "{a:?} vs {b:?}");
    for ((xa, ya), (xb, yb)) in a.iter().zip(&b) {
        assert_eq!(xa, xb);
        assert!((ya / yb - 1.0).abs() <= 1e-8, "Ω = {xa}: {ya} vs {yb}");
    }
    assert_eq!(rigid["chart"]["states"], stiff["chart"]["states"]);
    // a soft top moves it, and the caption names the groups
    let soft = chart_json(&["--td-j", "25", "--td-gp", "3.72", "--td-gi", "25"]);
    assert!(
        soft["caption"][2]
            .as_str()
            .unwrap()
            .starts_with("Top drive: PI, j = 25")
    );
    assert_ne!(pts(&soft)[0].1, a[0].1);
    // bad groups: the flag and its range
    let out = drillstab(&[
        "chart",
        "--x",
        "omega:0.6:2.6:4",
        "--y",
        "psi:0.02:0.62:6",
        "--td-j",
        "2",
        "--td-gp",
        "1",
        "--td-gi",
        "1",
        "--td-gamma",
        "20",
        "--td-z",
        "1",
        "--td-theta",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim(),
        "error: --td-gamma must be in [0, 10], got 20"
    );
}

#[test]
fn nonlinear_map_simulates_the_rig_files_top_drive_with_its_own_verdicts() {
    // each cell's `linear` column is the controlled spectrum's verdict at the cell centre, as
    // `roots --config` gives it for a rig file moved to that RPM and WOB (roots and the count
    // of the controlled quasi-polynomial, not the rigid chart's state)
    let dir = std::env::temp_dir().join(format!("drillstab-td-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rig = example("rgd_top_drive.toml");
    let csv = dir.join("env.csv");
    let out = drillstab(&[
        "map",
        "--config",
        &rig,
        "--nonlinear",
        "--cells",
        "3x3",
        "--wob",
        "100:180kN",
        "--rpm",
        "150:200",
        "--csv",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let base = std::fs::read_to_string(&rig).unwrap();
    let mut verdicts = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (rpm, wob_kn, class, linear) = (f[0], f[1], f[2], f[9]);
        let moved = base.replace("rpm = 60.0", &format!("rpm = {rpm}")).replace(
            "weight_on_bit_n = 60.0e3",
            &format!("weight_on_bit_n = {}", wob_kn.parse::<f64>().unwrap() * 1e3),
        );
        assert_ne!(moved, base);
        let cell_rig = dir.join("cell.toml");
        std::fs::write(&cell_rig, moved).unwrap();
        let v = json(&["roots", "--config", cell_rig.to_str().unwrap(), "--json"]);
        assert_eq!(v["top_drive"]["controller"]["kind"], "pi");
        assert_eq!(v["verdict"], linear, "{line}");
        if linear == "unstable" {
            assert_ne!(class, "stable", "{line}");
        }
        verdicts.push(linear.to_string());
    }
    // the window spans the soft-torque onset (about 140 kN there, above the axial boundary's
    // RPM): both verdicts occur
    assert!(
        verdicts.iter().any(|v| v == "stable") && verdicts.iter().any(|v| v == "unstable"),
        "{verdicts:?}"
    );
    // the flags that draw other controllers' linear lines do not apply to the simulation
    let refused = drillstab(&[
        "map",
        "--config",
        &rig,
        "--nonlinear",
        "--cells",
        "2x2",
        "--controllers",
        "stiff",
    ]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--controllers"));
    std::fs::remove_dir_all(&dir).unwrap();
}
