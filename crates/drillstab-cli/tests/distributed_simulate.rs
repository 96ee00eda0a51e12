//! `simulate --config` on a rig file with `model = "distributed"`: the wave string runs (not
//! the lumped model), `--model lumped` still runs the lumped one, CSV written atomically,
//! bad input refused with the parameter named.

use std::path::PathBuf;
use std::process::{Command, Output};

const WELL_A: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/well_a_distributed.toml"
);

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
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("drillstab-wave-sim-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn distributed_rig_runs_the_wave_model() {
    let csv = dir().join("well_a.csv");
    let csv_s = csv.to_str().unwrap();
    let v = json(&[
        "simulate",
        "--config",
        WELL_A,
        "--seconds",
        "5",
        "--json",
        "--out",
        csv_s,
    ]);
    assert_eq!(v["model"], "distributed");
    assert_eq!(v["stop"], "finished");
    let t = v["duration_s"].as_f64().unwrap();
    assert!((t - 5.0).abs() < 0.01, "{t}");
    assert_eq!(v["torsional_cells"].as_array().unwrap().len(), 2);
    assert!(v["energy_residual"].as_f64().unwrap() < 1e-6);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("t_s,bit_speed_rad_per_s,")
    );
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 400);
    for r in &rows {
        for f in r.split(',').take(10) {
            assert!(f.parse::<f64>().unwrap().is_finite(), "{r}");
        }
    }
    // nothing left behind but the file
    let names: Vec<_> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        names.iter().all(|n| !n.to_string_lossy().contains("tmp")),
        "{names:?}"
    );
}

#[test]
fn model_lumped_still_runs_the_lumped_simulator() {
    let v = json(&[
        "simulate",
        "--config",
        WELL_A,
        "--model",
        "lumped",
        "--duration",
        "5",
        "--json",
    ]);
    assert!(v.get("model").is_none());
    assert!(v["parameters"]["nu"].as_f64().is_some());
}

#[test]
fn bad_input_is_refused_with_the_parameter() {
    for (args, needle) in [
        (vec!["--seconds", "-1"], "duration"),
        (vec!["--seconds", "1", "--time-step", "0"], "time_step_s"),
        (vec!["--seconds", "1", "--until-settled"], "--until-settled"),
        (vec!["--seconds", "1", "--model", "lumped"], "--seconds"),
        (vec!["--seconds", "1", "--model", "wave"], "model must be"),
    ] {
        let mut all = vec!["simulate", "--config", WELL_A];
        all.extend(args.iter().copied());
        let out = drillstab(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.stdout.is_empty() || !String::from_utf8_lossy(&out.stdout).contains("NaN"));
    }
}

#[test]
fn a_pi_top_drive_runs_on_the_wave_string_and_z_torque_is_refused() {
    // the soft-torque PI at the top of Well A's wave string (its impedance
    // (K_i + K_p s + I s²)/s): the run's lab-frame energy balance, which books the top's work
    // from T·Ω at the top, closes with the motor in it
    let rig = format!(
        "{}/../../examples/well_a_distributed.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let soft = json(&[
        "simulate",
        "--config",
        &rig,
        "--controller",
        "soft_torque",
        "--td-inertia",
        "2900",
        "--seconds",
        "10",
        "--json",
    ]);
    let rigid = json(&["simulate", "--config", &rig, "--seconds", "10", "--json"]);
    assert_eq!(soft["model"], "distributed");
    assert!(soft["energy_residual"].as_f64().unwrap() <= 1e-6, "{soft}");
    assert_ne!(soft["ssi"], rigid["ssi"]);
    let out = drillstab(&[
        "simulate",
        "--config",
        &rig,
        "--controller",
        "z_torque",
        "--td-inertia",
        "2900",
        "--seconds",
        "10",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not z_torque yet"));
}
