//! `convert`, `roots` and `critical` on rig files with `model = "distributed"`: the wave
//! block, the model printed, closed forms through the CLI, refusals naming the key.

use std::path::PathBuf;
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
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn text(args: &[&str]) -> String {
    let out = drillstab(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("drillstab-distributed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn well_a() -> String {
    format!(
        "{}/../../examples/well_a_distributed.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn convert_shows_waves_and_the_well_a_fundamental() {
    let v = json(&["convert", "--config", &well_a(), "--json"]);
    assert_eq!(v["model"], "distributed");
    let pipe = &v["waves"]["sections"][0];
    let c = (61e9f64 / 7850.0).sqrt();
    assert!((pipe["torsional_wave_speed_m_per_s"].as_f64().unwrap() / c - 1.0).abs() < 1e-12);
    assert!((pipe["torsional_travel_time_s"].as_f64().unwrap() / (2270.0 / c) - 1.0).abs() < 1e-12);
    // ζ_p = 498.3 N·m·s and f₁ = 0.226 Hz (deep_strings.md §1.4(a), 2500 m)
    assert!((pipe["torsional_impedance_n_m_s"].as_f64().unwrap() - 498.3).abs() < 0.05);
    let f1 = v["waves"]["torsional_fixed_top_hz"][0].as_f64().unwrap();
    assert!((f1 - 0.226).abs() <= 0.0005, "{f1}");
    let t = text(&["convert", "--config", &well_a()]);
    assert!(
        t.contains("waves:   (model = \"distributed\"; free bit end)"),
        "{t}"
    );
    assert!(t.contains("torsional modes (Hz): fixed top 0.2261"), "{t}");
}

/// A uniform string (collars the pipe's size) under a matched top, torsion only, lossless.
fn matched(rpm: f64) -> PathBuf {
    let text = std::fs::read_to_string(well_a())
        .unwrap()
        .replace("outer_diameter_m = 0.1778", "outer_diameter_m = 0.146529")
        .replace("inner_diameter_m = 0.10763", "inner_diameter_m = 0.123024")
        .replace(
            "top_reflection = 1.0",
            "top_reflection = 0.0\naxial = false",
        )
        .replace(
            "torsional_damping_per_s = 0.398",
            "torsional_damping_per_s = 0.0",
        )
        .replace("rpm = 60.0", &format!("rpm = {rpm}"));
    file(&format!("matched_{rpm}.toml"), &text)
}

#[test]
fn matched_top_critical_weight_is_the_closed_form() {
    // η = 0: K_crit t_N = 1 (issue 11) is T_c0 = ζ_t ω₀ at every speed, i.e.
    // W_crit = W_f + 2ζ ζ_t ω₀/a with W_f = σaNℓ
    for rpm in [40.0, 120.0] {
        let p = matched(rpm);
        let p = p.to_str().unwrap();
        let v = json(&[
            "critical", "--config", p, "--vary", "wob", "--from", "3.3e4", "--to", "2e5", "--json",
        ]);
        assert_eq!(v["model"], "distributed");
        let zeta_t = std::f64::consts::PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0
            * (61e9f64 * 7850.0).sqrt();
        let omega0 = rpm * 2.0 * std::f64::consts::PI / 60.0;
        let w_f = 60e6 * 0.108 * 5.0 * 1e-3;
        let want = w_f + 2.0 * 0.6 * zeta_t * omega0 / 0.108;
        let got = v["first_instability"].as_f64().expect("a crossing");
        assert!(
            (got / want - 1.0).abs() < 1e-9,
            "rpm {rpm}: {got} vs {want}"
        );
    }
}

#[test]
fn roots_print_the_model_and_the_same_file_runs_lumped() {
    let p = matched(60.0);
    let p = p.to_str().unwrap();
    let t = text(&["roots", "--config", p]);
    assert!(t.starts_with("model: distributed"), "{t}");
    assert!(t.contains("verdict: "), "{t}");
    let v = json(&["roots", "--config", p, "--json"]);
    assert_eq!(v["model"], "distributed");
    assert!(v["time_unit_s"].as_f64().unwrap() > 0.0);
    // a matched lossless top: no neutral part (η = 0), a retarded equation
    assert_eq!(v["neutral"], false);
    let t = text(&["roots", "--config", p, "--model", "lumped"]);
    assert!(t.starts_with("model: lumped; drill string"), "{t}");
}

#[test]
fn bad_models_and_tables_are_refused_with_the_key() {
    let base = std::fs::read_to_string(well_a()).unwrap();
    let p = file(
        "bad_eta.toml",
        &base.replace("top_reflection = 1.0", "top_reflection = 1.5"),
    );
    let out = drillstab(&["roots", "--config", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("distributed.top_reflection must be in [-1, 1], got 1.5"),
        "{e}"
    );
    let line = base
        .lines()
        .position(|l| l.starts_with("top_reflection"))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("line {line}:")), "{e}");
    let p = file(
        "bad_model.toml",
        &base.replace("model = \"distributed\"", "model = \"wave\""),
    );
    let out = drillstab(&["roots", "--config", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("model") && e.contains("lumped") && e.contains("distributed"),
        "{e}"
    );
    let out = drillstab(&["roots", "--config", &well_a(), "--model", "wave"]);
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("model must be lumped or distributed, got wave"),
        "{e}"
    );
}

#[test]
fn distributed_map_writes_cells_that_follow_the_closed_form() {
    let p = matched(60.0);
    let csv = p.with_file_name("map.csv");
    let out = text(&[
        "map",
        "--config",
        p.to_str().unwrap(),
        "--rpm",
        "20:200",
        "--wob",
        "33:200kN",
        "--cells",
        "12x10",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.starts_with("model: distributed"), "{out}");
    let body = std::fs::read_to_string(&csv).unwrap();
    let mut lines = body.lines();
    assert_eq!(lines.next(), Some("rpm,wob_kn,state,count"));
    let zeta_t = std::f64::consts::PI * (0.146529f64.powi(4) - 0.123024f64.powi(4)) / 32.0
        * (61e9f64 * 7850.0).sqrt();
    let w_f = 60e6 * 0.108 * 5.0 * 1e-3;
    let mut n = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let (rpm, wob): (f64, f64) = (f[0].parse().unwrap(), f[1].parse::<f64>().unwrap() * 1e3);
        let crit = w_f + 2.0 * 0.6 * zeta_t * rpm * 2.0 * std::f64::consts::PI / 60.0 / 0.108;
        let want = if wob < crit { "stable" } else { "unstable" };
        assert_eq!(f[2], want, "{l} (critical {crit} N)");
        n += 1;
    }
    assert_eq!(n, 120);
    // the picture: the same cells shaded (one <rect> fill per state colour at least)
    let svg = file("map.svg", "");
    text(&[
        "map",
        "--config",
        p.to_str().unwrap(),
        "--wob",
        "33:200kN",
        "--cells",
        "12x10",
        "--out",
        svg.to_str().unwrap(),
        "--quiet",
    ]);
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(
        picture.starts_with("<svg") || picture.starts_with("<?xml"),
        "{}",
        &picture[..60]
    );
    assert!(picture.contains("Distributed (wave) stick-slip map"));
}

#[test]
fn exact_damping_is_the_default_and_the_high_frequency_form_is_shown_beside_it() {
    // Well A torsion only, k = 0.398 1/s: the exact form moves the roots by O(k/|s|)
    let body = std::fs::read_to_string(well_a()).unwrap().replace(
        "axial_damping_per_s = 0.398",
        "axial_damping_per_s = 0.398\naxial = false",
    );
    let p = file("well_a_torsional.toml", &body);
    let p = p.to_str().unwrap();
    let v = json(&[
        "roots",
        "--config",
        p,
        "--exact-damping",
        "--json",
        "--floor",
        "-0.1",
    ]);
    assert_eq!(v["damping"], "exact");
    let roots = v["roots"].as_array().unwrap();
    let hf = v["high_frequency"]["roots"].as_array().unwrap();
    let exact = v["exact_damping_roots"].as_array().unwrap();
    assert_eq!(hf.len(), exact.len());
    assert!(!roots.is_empty());
    let pair = |r: &serde_json::Value| (r["re"].as_f64().unwrap(), r["im"].as_f64().unwrap());
    for (r, e) in hf.iter().zip(exact) {
        let (a, b) = (pair(r), pair(e));
        let shift = (a.0 - b.0).hypot(a.1 - b.1);
        assert!(shift > 0.0 && shift < 0.02 * a.0.hypot(a.1), "{r} vs {e}");
        // each continued root right of the floor is one of the listed exact roots
        if b.0 > -0.1 {
            let near = |x: &serde_json::Value| {
                let c = pair(x);
                (c.0 - b.0).hypot(c.1 - b.1) <= 1e-10 * b.0.hypot(b.1)
            };
            assert!(roots.iter().any(near), "{e} not listed");
        }
    }
    // without the flag the same exact answer; --damping high-frequency is the
    // quasi-polynomial alone, the default run's `high_frequency` block
    let plain = json(&["roots", "--config", p, "--json", "--floor", "-0.1"]);
    assert_eq!(plain["roots"], v["roots"]);
    assert_eq!(plain["verdict"], v["verdict"]);
    assert!(plain.get("exact_damping_roots").is_none());
    let quasi = json(&[
        "roots",
        "--config",
        p,
        "--json",
        "--floor",
        "-0.1",
        "--damping",
        "high-frequency",
    ]);
    assert_eq!(quasi["damping"], "high_frequency");
    assert_eq!(quasi["roots"], v["high_frequency"]["roots"]);
    assert_eq!(quasi["verdict"], v["high_frequency"]["verdict"]);
    assert!(quasi.get("high_frequency").is_none());
    let t = text(&["roots", "--config", p, "--exact-damping"]);
    assert!(t.contains("damping: exact sqrt(s(s+k)) form"), "{t}");
    assert!(
        t.contains("exact sqrt(s(s+k)) damping: each high-frequency root"),
        "{t}"
    );
    assert!(
        t.contains("high-frequency damping form (the quasi-polynomial alone): verdict stable"),
        "{t}"
    );
    // bad names and contradictions are refused by name
    for args in [
        vec!["roots", "--config", p, "--damping", "lossless"],
        vec![
            "roots",
            "--config",
            p,
            "--damping",
            "high-frequency",
            "--exact-damping",
        ],
        // the lumped model has no distributed damping
        vec![
            "roots",
            "--config",
            p,
            "--model",
            "lumped",
            "--exact-damping",
        ],
        vec![
            "roots",
            "--config",
            p,
            "--model",
            "lumped",
            "--damping",
            "exact",
        ],
    ] {
        let out = drillstab(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("damping"), "{args:?}: {err}");
    }
}

/// Well A torsion only (the bit axially rigid), with an optional `[top_drive]` table.
fn well_a_torsion(top_drive: &str) -> PathBuf {
    let text = std::fs::read_to_string(well_a()).unwrap().replace(
        "axial_damping_per_s = 0.398",
        "axial_damping_per_s = 0.398\naxial = false",
    );
    let name = format!("well_a_torsion_{}.toml", top_drive.len());
    file(&name, &format!("{text}\n{top_drive}"))
}

#[test]
fn top_drive_on_the_distributed_string_from_flags_or_the_table() {
    let plain = well_a_torsion("");
    let p = plain.to_str().unwrap();
    // `--controller rigid` is the rigid top: the same roots as without a controller
    let base = json(&["roots", "--config", p, "--json"]);
    let rigid = json(&["roots", "--config", p, "--controller", "rigid", "--json"]);
    assert_eq!(base["roots"], rigid["roots"]);
    assert!(rigid.get("top_drive").is_none());
    // the flags and the table give the same top drive and the same answer
    let flags = json(&[
        "roots",
        "--config",
        p,
        "--controller",
        "soft_torque",
        "--td-inertia",
        "2900",
        "--json",
    ]);
    let table =
        well_a_torsion("[top_drive]\ncontroller = \"soft_torque\"\ninertia_kg_m2 = 2900.0\n");
    let from_table = json(&["roots", "--config", table.to_str().unwrap(), "--json"]);
    assert_eq!(flags["top_drive"], from_table["top_drive"]);
    assert_eq!(flags["roots"], from_table["roots"]);
    assert_eq!(flags["model"], "distributed");
    // K_p = 4ζ_p, K_i = (2π f₁)² I_TD with f₁ the wave string's fixed-top fundamental
    // (0.2261 Hz, deep_strings.md §1.4(a)), not the lumped ω_T/2π = 0.2287 Hz
    let kp = flags["top_drive"]["controller"]["kp"].as_f64().unwrap();
    let ki = flags["top_drive"]["controller"]["ki"].as_f64().unwrap();
    let zeta = 61e9f64.sqrt()
        * 7850f64.sqrt()
        * std::f64::consts::PI
        * (0.146529f64.powi(4) - 0.123024f64.powi(4))
        / 32.0;
    assert!((kp / (4.0 * zeta) - 1.0).abs() < 1e-12, "{kp}");
    let f1 = (ki / 2900.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert_eq!(format!("{f1:.4}"), "0.2261");
    // a table's top drive and a top_reflection other than 1 both set the top: refused
    let both = file(
        "both.toml",
        &std::fs::read_to_string(&table)
            .unwrap()
            .replace("top_reflection = 1.0", "top_reflection = 0.5"),
    );
    let out = drillstab(&["roots", "--config", both.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("both set the torsional top"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // bad flags name the key and the range
    let out = drillstab(&[
        "roots",
        "--config",
        p,
        "--controller",
        "soft_torque",
        "--td-inertia",
        "2900",
        "--kp",
        "-3",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim(),
        "error: top_drive.kp must be in [0, 1e12], got -3"
    );
}

#[test]
fn map_controller_lines_equal_the_critical_weight_on_the_distributed_string() {
    let plain = well_a_torsion("");
    let p = plain.to_str().unwrap();
    // critical: the first instability along the weight at the file's 60 RPM
    let crit = json(&[
        "critical",
        "--config",
        p,
        "--controller",
        "soft_torque",
        "--td-inertia",
        "2900",
        "--vary",
        "wob",
        "--from",
        "33e3",
        "--to",
        "80e3",
        "--scan",
        "17",
        "--json",
    ]);
    let first = crit["first_instability"].as_f64().unwrap();
    let rigid = json(&[
        "critical", "--config", p, "--vary", "wob", "--from", "33e3", "--to", "80e3", "--scan",
        "17", "--json",
    ])["first_instability"]
        .as_f64()
        .unwrap();
    // the soft top raises the onset (library test: 41.35 -> 48.37 kN in this damping form)
    assert!(first > rigid * 1.1, "{rigid} -> {first}");
    // map --controllers: the same onset at the operating RPM through the map's line search
    let out = file("map.json", "");
    text(&[
        "map",
        "--config",
        p,
        "--rpm",
        "40:80",
        "--wob",
        "33:80kN",
        "--cells",
        "2x2",
        "--controllers",
        "rigid,soft_torque",
        "--td-inertia",
        "2900",
        "--json",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let lines = m["controllers"].as_array().unwrap();
    assert_eq!(lines.len(), 2);
    for (line, want) in lines.iter().zip([rigid, first]) {
        let got = line["operating_wob_kn"].as_f64().unwrap() * 1e3;
        assert!(
            (got / want - 1.0).abs() < 1e-5,
            "{}: {got} vs {want}",
            line["controller"]
        );
        assert_eq!(line["rpm"].as_array().unwrap().len(), 25);
    }
}

#[test]
fn map_and_critical_say_which_damping_form_they_used() {
    let p = well_a_torsion("");
    let p = p.to_str().unwrap();
    let out = |name: &str| file(name, "");
    let (exact, quasi) = (out("map_exact.json"), out("map_hf.json"));
    let t = text(&[
        "map",
        "--config",
        p,
        "--rpm",
        "20:200",
        "--wob",
        "35:80kN",
        "--cells",
        "8x6",
        "--json",
        exact.to_str().unwrap(),
    ]);
    assert!(t.contains("damping: exact sqrt(s(s+k)) form"), "{t}");
    assert!(
        t.contains("the high-frequency damping form gives another verdict or count in"),
        "{t}"
    );
    text(&[
        "map",
        "--config",
        p,
        "--rpm",
        "20:200",
        "--wob",
        "35:80kN",
        "--cells",
        "8x6",
        "--json",
        quasi.to_str().unwrap(),
        "--damping",
        "high-frequency",
        "--quiet",
    ]);
    let read = |f: &PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap()
    };
    let (e, q) = (read(&exact), read(&quasi));
    assert_eq!(e["map"]["damping"], "exact");
    assert_eq!(q["map"]["damping"], "high_frequency");
    assert!(q["map"]["high_frequency_disagreements"].is_null());
    // the disagreements are exactly the cells whose verdict or count differs between the runs
    let cells = |v: &serde_json::Value| -> Vec<(String, Option<u64>)> {
        let s = v["map"]["states"].as_array().unwrap();
        let c = v["map"]["counts"].as_array().unwrap();
        s.iter()
            .zip(c)
            .map(|(s, c)| (s.as_str().unwrap().to_string(), c.as_u64()))
            .collect()
    };
    let differ = cells(&e)
        .iter()
        .zip(cells(&q))
        .filter(|(a, b)| **a != *b)
        .count();
    assert_eq!(
        e["map"]["high_frequency_disagreements"].as_u64(),
        Some(differ as u64)
    );
    let c = json(&[
        "critical", "--config", p, "--vary", "wob", "--from", "34000", "--to", "80000", "--scan",
        "9", "--json",
    ]);
    assert_eq!(c["damping"], "exact");
    let out = drillstab(&[
        "map",
        "--config",
        p,
        "--model",
        "lumped",
        "--damping",
        "exact",
        "--cells",
        "4x3",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--damping applies to the distributed model")
    );
}
