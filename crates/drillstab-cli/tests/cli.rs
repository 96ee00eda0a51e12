//! The `drillstab` binary from outside: exit codes, messages, JSON names.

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

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn roots_json_has_the_fixed_names_and_sorted_roots() {
    let v = json(&[
        "roots", "--blades", "4", "--nu", "0.1", "--kappa", "0.01", "--ca", "0.05", "--ct", "0.05",
        "--psi", "0.5", "--omega", "1", "--json",
    ]);
    assert_eq!(v["verdict"], "unstable");
    assert_eq!(v["unstable_count"], 6);
    assert_eq!(v["drift_root_removed"], false);
    // DDE-BIFTOOL reference (tests/data of the library): rightmost 0.75359444516602303 ± 10.70045080484581i
    let a = v["spectral_abscissa"].as_f64().unwrap();
    assert!((a - 0.753_594_445_166_023).abs() < 1e-10);
    let roots = v["roots"].as_array().unwrap();
    let re: Vec<f64> = roots.iter().map(|r| r["re"].as_f64().unwrap()).collect();
    assert!(
        re.windows(2).all(|w| w[0] >= w[1]),
        "sorted by decreasing real part"
    );
    assert!((roots[0]["im"].as_f64().unwrap() + roots[1]["im"].as_f64().unwrap()).abs() < 1e-12);
    for r in roots {
        assert!(r["residual"].as_f64().unwrap() <= 1e-12);
        assert!(["axial", "torsional", "coupled"].contains(&r["mode"].as_str().unwrap()));
    }
}

#[test]
fn count_limits_the_list() {
    let v = json(&["roots", "--json", "--count", "3"]);
    assert_eq!(v["roots"].as_array().unwrap().len(), 3);
}

#[test]
fn kappa_zero_sets_the_drift_root_aside() {
    let v = json(&["roots", "--json", "--kappa", "0"]);
    assert_eq!(v["drift_root_removed"], true);
    let roots = v["roots"].as_array().unwrap();
    assert!(
        roots
            .iter()
            .all(|r| r["re"].as_f64().unwrap().hypot(r["im"].as_f64().unwrap()) > 1e-6)
    );
}

#[test]
fn bad_input_exits_2_with_one_line_naming_the_parameter() {
    for (args, message) in [
        (vec!["roots", "--omega", "-1"], "omega must be > 0, got -1"),
        (
            vec!["roots", "--kappa", "2"],
            "kappa must be in [0, 1], got 2",
        ),
        (
            vec!["roots", "--nu", "NaN"],
            "nu must be finite and > 0, got NaN",
        ),
        (
            vec!["roots", "--blades", "0"],
            "blades must be an integer >= 1, got 0",
        ),
        (vec!["roots", "--psi", "-0.5"], "psi must be >= 0, got -0.5"),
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
fn scalar_system_file_gives_lambert_w_pair() {
    let dir = std::env::temp_dir().join(format!("drillstab-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sys.toml");
    std::fs::write(&path, "a = [[0.0]]\nb = [[-1.0]]\ntau = 1.0\n").unwrap();
    let v = json(&[
        "roots",
        "--system",
        path.to_str().unwrap(),
        "--json",
        "--count",
        "2",
    ]);
    // x' = -x(t-1): rightmost pair -0.318132 ± 1.337236i (W_0(-1))
    let r = &v["roots"][0];
    assert!((r["re"].as_f64().unwrap() + 0.318132).abs() < 1e-6);
    assert!((r["im"].as_f64().unwrap().abs() - 1.337236).abs() < 1e-6);
    assert_eq!(v["verdict"], "stable");
    std::fs::write(&path, "a = [[0.0, 1.0]]\nb = [[-1.0]]\ntau = 1.0\n").unwrap();
    let out = drillstab(&["roots", "--system", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("must be square"));
}

#[test]
fn physical_config_matches_its_dimensionless_point() {
    let v = json(&["roots", "--config", &data("rig.toml"), "--json"]);
    let p = &v["parameters"];
    let nu = p["nu"].as_f64().unwrap();
    let kappa = p["kappa"].as_f64().unwrap();
    // ERRATA §7: ν ≈ 0.13, κ ≈ 0.04 for this rig
    assert!(
        (nu - 0.13).abs() < 0.005 && (kappa - 0.043).abs() < 0.002,
        "{p}"
    );
    let flags: Vec<String> = ["nu", "kappa", "psi", "omega"]
        .iter()
        .flat_map(|k| [format!("--{k}"), p[*k].as_f64().unwrap().to_string()])
        .chain(["--ca".into(), p["c_axial"].as_f64().unwrap().to_string()])
        .chain([
            "--ct".into(),
            p["c_torsional"].as_f64().unwrap().to_string(),
        ])
        .collect();
    let mut args = vec!["roots", "--json"];
    args.extend(flags.iter().map(String::as_str));
    let w = json(&args);
    assert_eq!(v["verdict"], w["verdict"]);
    assert_eq!(v["spectral_abscissa"], w["spectral_abscissa"]);
}

#[test]
fn unknown_config_key_is_named() {
    let dir = std::env::temp_dir().join(format!("drillstab-cli-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    let text = std::fs::read_to_string(data("rig.toml")).unwrap() + "bit_colour = 3\n";
    std::fs::write(&path, text).unwrap();
    let out = drillstab(&["roots", "--config", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bit_colour") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn critical_json_names_and_torsional_minimum() {
    // κ = 1 (pure torsion): the first instability along Ψ is on the closed-form boundary
    // Ψ(ω) = [(1−ω²)² + 4c_T²ω²] / (2(1−ω²)) at the crossing frequency (ERRATA §4).
    let v = json(&[
        "critical", "--vary", "psi", "--from", "0", "--to", "30", "--kappa", "1", "--omega", "1",
        "--json",
    ]);
    assert_eq!(v["unstable_at_start"], false);
    let t = &v["transitions"][0];
    assert_eq!(t["direction"], "destabilizing");
    assert_eq!(t["mode"], "torsional");
    let w = t["frequency"].as_f64().unwrap();
    let psi = ((1.0 - w * w).powi(2) + 4.0 * 0.05f64.powi(2) * w * w) / (2.0 * (1.0 - w * w));
    assert!((t["value"].as_f64().unwrap() / psi - 1.0).abs() < 1e-10);
    assert_eq!(v["first_instability"], t["value"]);
}

#[test]
fn critical_walks_downwards_and_filters_modes() {
    let v = json(&[
        "critical", "--vary", "kappa", "--from", "1", "--to", "0", "--psi", "0", "--json",
    ]);
    let values: Vec<f64> = v["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["value"].as_f64().unwrap())
        .collect();
    assert!(
        !values.is_empty() && values.windows(2).all(|w| w[0] > w[1]),
        "{values:?}"
    );
    let t = json(&[
        "critical",
        "--vary",
        "psi",
        "--from",
        "0",
        "--to",
        "30",
        "--mode",
        "torsional",
        "--json",
    ]);
    assert!(
        t["transitions"]
            .as_array()
            .unwrap()
            .iter()
            .all(|x| x["mode"] != "axial")
    );
    let out = drillstab(&["critical", "--vary", "speed", "--from", "0", "--to", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("vary must be one of"));
    let out = drillstab(&["critical", "--vary", "omega", "--from", "-1", "--to", "1"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("omega must be > 0, got -1"));
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("drillstab-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn chart_writes_picture_and_data_and_agrees_with_roots() {
    let dir = temp_dir("chart");
    let (svg, png, csv, js) = (
        dir.join("c.svg"),
        dir.join("c.png"),
        dir.join("c.csv"),
        dir.join("c.json"),
    );
    let out = drillstab(&[
        "chart",
        "--x",
        "omega:0.5:6:24",
        "--y",
        "psi:0:3:16",
        "--kappa",
        "1",
        "--out",
        svg.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        js.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("torsional-mode boundary"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    assert_eq!(v["undetermined"], 0);
    // a cell's verdict equals `drillstab roots` at the cell centre
    let rows: Vec<String> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(String::from)
        .collect();
    assert_eq!(rows.len(), 24 * 16);
    for row in rows.iter().step_by(37) {
        let f: Vec<&str> = row.split(',').collect();
        let r = json(&[
            "roots", "--kappa", "1", "--omega", f[0], "--psi", f[1], "--json",
        ]);
        assert_eq!(r["verdict"], f[2], "{row}");
    }
    let out = drillstab(&[
        "chart",
        "--x",
        "omega:0.5:6:24",
        "--y",
        "psi:0:3:16",
        "--kappa",
        "1",
        "--out",
        png.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success());
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
}

#[test]
fn chart_bad_input_names_the_problem_and_writes_nothing() {
    let dir = temp_dir("chart-bad");
    let pdf = dir.join("c.pdf");
    let rig = repo_file("examples/rgd_oil_well.toml");
    for (args, message) in [
        (
            vec!["chart", "--x", "speed:0:1", "--y", "psi:0:1"],
            "axis parameter must be one of",
        ),
        (
            vec!["chart", "--x", "omega:2:1", "--y", "psi:0:1"],
            "omega range must be finite and above the lower end 2",
        ),
        (
            vec!["chart", "--x", "omega:0:1", "--y", "psi:0:1"],
            "omega must be > 0, got 0",
        ),
        (
            vec![
                "chart",
                "--x",
                "omega:0.5:1:8",
                "--y",
                "psi:0:1:8",
                "--out",
                pdf.to_str().unwrap(),
            ],
            "out must end in .svg or .png",
        ),
        // refused before the map is computed: a nonlinear map of 200 x 200 cells would take
        // ten minutes first
        (
            vec![
                "map",
                "--config",
                rig.as_str(),
                "--nonlinear",
                "--cells",
                "200x200",
                "--out",
                pdf.to_str().unwrap(),
            ],
            "out must end in .svg or .png",
        ),
    ] {
        let out = drillstab(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(message) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
    }
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "no file left behind"
    );
}

#[test]
fn figure_6a_reproduces_with_zero_disagreements() {
    let dir = temp_dir("fig");
    let out = drillstab(&["figure", "6a", "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in [
        "fig6a.svg",
        "fig6a.png",
        "fig6a.json",
        "fig6a_curves.csv",
        "fig6a_cells.csv",
    ] {
        assert!(dir.join(name).exists(), "{name}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fig6a.json")).unwrap()).unwrap();
    assert_eq!(v["disagreements"], 0);
    let out = drillstab(&["figure", "10"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("figure must be one of"));
}

#[test]
fn simulate_json_matches_roots_in_the_linear_limit() {
    let r = json(&["roots", "--json"]);
    let v = json(&[
        "simulate",
        "--duration",
        "40",
        "--perturb",
        "1e-12",
        "--json",
    ]);
    for key in [
        "growth_rate",
        "dominant_frequency",
        "ssi",
        "stick_fraction",
        "off_bottom_fraction",
        "stick_events",
        "lift_off_events",
    ] {
        assert!(v.get(key).is_some(), "{key} missing");
    }
    let (g, w) = (
        v["growth_rate"].as_f64().unwrap(),
        v["dominant_frequency"].as_f64().unwrap(),
    );
    let (re, im) = (
        r["roots"][0]["re"].as_f64().unwrap(),
        r["roots"][0]["im"].as_f64().unwrap(),
    );
    assert!(
        (g / re - 1.0).abs() < 0.01 && (w / im.abs() - 1.0).abs() < 0.01,
        "{g} {w} vs {re} {im}"
    );
    let dir = temp_dir("sim");
    let (csv, svg) = (dir.join("run.csv"), dir.join("run.svg"));
    let out = drillstab(&[
        "simulate",
        "--psi",
        "0.3",
        "--omega",
        "3",
        "--duration",
        "30",
        "--perturb",
        "1e-3",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with(
        "t,u,du,phi,dphi,depth,weight,torque,bit_speed,top_speed,motor_torque,regime,delay"
    ));
    assert!(text.contains("off_bottom"));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let out = drillstab(&["simulate", "--duration", "NaN"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("duration must be finite and > 0, got NaN")
    );
}

fn repo_file(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn convert_the_rgd_rig() {
    let v = json(&[
        "convert",
        "--config",
        &repo_file("examples/rgd_oil_well.toml"),
        "--json",
    ]);
    // ERRATA §7: k_T ≈ 938, I ≈ 116, m ≈ 3.4e4, k_A ≈ 7e5 (within 5 %)
    for (key, quoted) in [
        ("torsional_stiffness_n_m_per_rad", 938.0),
        ("inertia_kg_m2", 116.0),
        ("mass_kg", 3.4e4),
        ("axial_stiffness_n_per_m", 7.0e5),
    ] {
        let ours = v["lumped"][key].as_f64().unwrap();
        assert!((ours / quoted - 1.0).abs() < 0.05, "{key}: {ours}");
    }
    for key in ["nu", "kappa", "psi", "omega"] {
        assert!(v["dimensionless"][key].as_f64().is_some(), "{key}");
    }
    // the same rig as --config of roots gives the verdict of its dimensionless point
    let d = &v["dimensionless"];
    let r1 = json(&[
        "roots",
        "--config",
        &repo_file("examples/rgd_oil_well.toml"),
        "--json",
    ]);
    let args: Vec<String> = [
        ("--nu", "nu"),
        ("--kappa", "kappa"),
        ("--ca", "c_axial"),
        ("--ct", "c_torsional"),
        ("--psi", "psi"),
        ("--omega", "omega"),
    ]
    .iter()
    .flat_map(|(flag, key)| [flag.to_string(), d[*key].as_f64().unwrap().to_string()])
    .collect();
    let mut a = vec!["roots", "--json"];
    a.extend(args.iter().map(String::as_str));
    let r2 = json(&a);
    assert_eq!(r1["verdict"], r2["verdict"]);
    assert_eq!(r1["spectral_abscissa"], r2["spectral_abscissa"]);
    let coal = json(&[
        "convert",
        "--config",
        &repo_file("examples/coal_seam_gas_drainage.toml"),
        "--json",
    ]);
    assert!(coal["dimensionless"]["psi"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_rig_files_name_the_key() {
    let good = std::fs::read_to_string(repo_file("examples/rgd_oil_well.toml")).unwrap();
    let dir = temp_dir("rig");
    let cases: Vec<(String, &str)> = vec![
        (
            good.replace("length_m = 200.0\n", ""),
            "missing field `length_m`",
        ),
        (
            good.replace("[bit]\n", "[bit]\ncolour = 1\n"),
            "unknown field `colour`",
        ),
        (
            good.replace("length_m = 1000.0", "length_m = -1000.0"),
            "pipe.length_m must be > 0, got -1000",
        ),
        (
            good.replace("inner_diameter_m = 0.1086", "inner_diameter_m = 0.2"),
            "pipe.inner_diameter_m must be < pipe.outer_diameter_m (0.127), got 0.2",
        ),
        (
            good.replace("blades = 4", "blades = 0"),
            "bit.blades must be an integer >= 1, got 0",
        ),
        (
            good.replace("friction_coefficient = 0.6", "friction_coefficient = nan"),
            "rock.friction_coefficient must be finite and >= 0, got NaN",
        ),
    ];
    for (k, (text, message)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = drillstab(&["convert", "--config", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{message}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(message) && err.lines().count() == 1,
            "{message}: {err}"
        );
    }
    // the validation errors carry the line of the key too
    let path = dir.join("bad2.toml");
    let out = drillstab(&["convert", "--config", path.to_str().unwrap()]);
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("bad2.toml, line 9: pipe.length_m must be > 0"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // toml's own messages carry the line
    let path = dir.join("bad0.toml");
    let out = drillstab(&["convert", "--config", path.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("line"));
}

#[test]
fn map_agrees_with_roots_and_chart() {
    let rig = repo_file("examples/rgd_oil_well.toml");
    let dir = temp_dir("map");
    let (png, js) = (dir.join("map.png"), dir.join("map.json"));
    let out = drillstab(&[
        "map",
        "--config",
        &rig,
        "--rpm",
        "20:200",
        "--wob",
        "0:150kN",
        "--cells",
        "40x30",
        "--out",
        png.to_str().unwrap(),
        "--json",
        js.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    // the operating point's verdict is that of `drillstab roots` at the converted point
    let roots = json(&["roots", "--config", &rig, "--json"]);
    assert_eq!(v["operating_point"]["verdict"], roots["verdict"]);
    // a point of the map's torsional boundary, back in Ω–Ψ, is a crossing found by `critical`
    let d = &v["operating_point"]["dimensionless"];
    let curve = v["chart_dimensionless"]["curves"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["mode"] == "torsional")
        .expect("a torsional boundary");
    let pts = curve["points"].as_array().unwrap();
    let p = &pts[pts.len() / 2];
    let (omega, psi) = (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap());
    assert!(
        critical_finds(d, "psi", omega, psi),
        "Ψ = {psi} at Ω = {omega} not found by critical"
    );
    let out = drillstab(&["map", "--config", &rig, "--wob", "0:10kN"]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("wob must reach above the wear-flat weight")
    );
}

#[test]
fn map_by_rate_of_penetration() {
    let rig = repo_file("examples/rgd_oil_well.toml");
    let dir = temp_dir("maprop");
    let js = dir.join("map.json");
    let out = drillstab(&[
        "map",
        "--config",
        &rig,
        "--rop",
        "0:150",
        "--cells",
        "40x30",
        "--json",
        js.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    assert_eq!(v["chart_dimensionless"]["disagreements"], 0);
    assert_eq!(v["chart_dimensionless"]["y"]["parameter"], "psi_omega");
    // a torsional boundary point (Ω, ΨΩ) is a crossing of `critical --vary psi_omega` at that Ω
    let d = &v["operating_point"]["dimensionless"];
    let curve = v["chart_dimensionless"]["curves"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["mode"] == "torsional")
        .unwrap();
    let pts = curve["points"].as_array().unwrap();
    let p = &pts[pts.len() / 3];
    let (omega, po) = (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap());
    assert!(
        critical_finds(d, "psi_omega", omega, po),
        "ΨΩ = {po} at Ω = {omega} not found by critical"
    );
}

#[test]
fn sweep_walks_both_ways() {
    let v = json(&[
        "sweep",
        "--vary",
        "psi",
        "--from",
        "0.05",
        "--to",
        "0.4",
        "--steps",
        "3",
        "--kappa",
        "1",
        "--duration",
        "200",
        "--json",
    ]);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 3);
    assert!(
        pts.iter()
            .all(|p| p["up"]["ssi"].as_f64().is_some() && p["down"]["ssi"].as_f64().is_some())
    );
    // the linear torsional boundary along the line is marked: the κ = 1 closed form at Ω = 1
    let c = v["linear_torsional_crossings"].as_array().unwrap();
    assert_eq!(c.len(), 1);
    let out = drillstab(&[
        "sweep", "--vary", "psi", "--from", "0.1", "--to", "0.2", "--steps", "1",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("steps must be >= 2, got 1"));
}

/// Whether `critical --vary <vary>` along [0, 2·value] at Ω = `omega`, with ν, κ, c_A, c_T of
/// the JSON point `d`, finds a crossing at `value` (to 1e-8).
fn critical_finds(d: &serde_json::Value, vary: &str, omega: f64, value: f64) -> bool {
    let mut args: Vec<String> = ["critical", "--vary", vary, "--json"]
        .map(String::from)
        .to_vec();
    for (flag, key) in [
        ("--nu", "nu"),
        ("--kappa", "kappa"),
        ("--ca", "c_axial"),
        ("--ct", "c_torsional"),
    ] {
        args.extend([flag.to_string(), d[key].as_f64().unwrap().to_string()]);
    }
    args.extend([
        "--omega".into(),
        omega.to_string(),
        "--from".into(),
        "0".into(),
        "--to".into(),
        (2.0 * value).to_string(),
    ]);
    let c = json(&args.iter().map(String::as_str).collect::<Vec<_>>());
    c["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .any(|t| (t["value"].as_f64().unwrap() / value - 1.0).abs() < 1e-8)
}

#[test]
fn simulate_takes_the_axial_boundary_psi_zero_and_stops_when_settled() {
    // Ψ = 0 (the axial model) grows at the rightmost root of `roots --psi 0`
    let r = json(&["roots", "--psi", "0", "--json"]);
    let v = json(&[
        "simulate",
        "--psi",
        "0",
        "--duration",
        "30",
        "--perturb",
        "1e-12",
        "--json",
    ]);
    let (g, re) = (
        v["growth_rate"].as_f64().unwrap(),
        r["roots"][0]["re"].as_f64().unwrap(),
    );
    assert!((g / re - 1.0).abs() < 0.01, "{g} vs {re}");
    assert_eq!(v["axial_boundary"], "feed");
    // a hook load: the run's growth rate is that of roots at κ = 0, ν/√(1−κ), c_A/√(1−κ)
    let s = (1.0f64 - 0.5).sqrt();
    let (nu, ca) = (format!("{}", 0.1 / s), format!("{}", 0.05 / s));
    let r = json(&["roots", "--kappa", "0", "--nu", &nu, "--ca", &ca, "--json"]);
    let v = json(&[
        "simulate",
        "--axial-boundary",
        "hook_load",
        "--duration",
        "40",
        "--perturb",
        "1e-12",
        "--json",
    ]);
    let (g, re) = (
        v["growth_rate"].as_f64().unwrap(),
        r["roots"][0]["re"].as_f64().unwrap(),
    );
    assert!((g / re - 1.0).abs() < 0.01, "{g} vs {re}");
    assert_eq!(v["axial_boundary"], "hook_load");
    // and `roots --axial-boundary hook_load` is that mapped point's spectrum
    let h = json(&["roots", "--axial-boundary", "hook_load", "--json"]);
    assert_eq!(h["roots"][0]["re"], r["roots"][0]["re"]);
    assert_eq!(h["roots"][0]["im"], r["roots"][0]["im"]);
    // until settled: the classical torsional stick-slip cycle
    let v = json(&[
        "simulate",
        "--kappa",
        "1",
        "--psi",
        "0.5",
        "--duration",
        "3000",
        "--perturb",
        "1e-3",
        "--until-settled",
        "--json",
    ]);
    assert!(
        v["stop"]["settled"]["time"].as_f64().unwrap() < 3000.0,
        "{v}"
    );
    let period = v["cycle_period"].as_f64().unwrap();
    assert!((v["stick_slip_period"].as_f64().unwrap() / period - 1.0).abs() < 1e-3);
    assert!(v["energy_residual"].as_f64().unwrap() <= 1e-6);
    // a stall is a stated regime, not a failure: Ψκ = 1.5 under the feed
    let v = json(&[
        "simulate",
        "--kappa",
        "0.5",
        "--psi",
        "3",
        "--duration",
        "300",
        "--perturb",
        "1e-3",
        "--json",
    ]);
    assert!(v["stop"]["stalled"]["onset"].as_f64().is_some(), "{v}");
    let out = drillstab(&["simulate", "--axial-boundary", "rope"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("axial boundary must be feed or hook_load, got rope")
    );
    let out = drillstab(&["simulate", "--axial-boundary", "hook_load", "--kappa", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("kappa must be < 1 under a hook load"));
}

#[test]
fn map_under_a_hook_load_agrees_with_roots_under_a_hook_load() {
    let rig = repo_file("examples/rgd_oil_well.toml");
    let dir = temp_dir("maphook");
    let js = dir.join("map.json");
    let out = drillstab(&[
        "map",
        "--config",
        &rig,
        "--cells",
        "20x15",
        "--axial-boundary",
        "hook_load",
        "--json",
        js.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    let roots = json(&[
        "roots",
        "--config",
        &rig,
        "--axial-boundary",
        "hook_load",
        "--json",
    ]);
    assert_eq!(v["operating_point"]["verdict"], roots["verdict"]);
    // the chart is of the linearised point: κ = 0
    assert_eq!(v["chart_dimensionless"]["base"]["kappa"], 0.0);
    let bad = drillstab(&["map", "--config", &rig, "--axial-boundary", "rope"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("axial"));
}

#[test]
fn nonlinear_chart_writes_classes_consistent_with_the_linear_chart() {
    let dir = temp_dir("envelope");
    let (csv, js) = (dir.join("env.csv"), dir.join("env.json"));
    let out = drillstab(&[
        "chart",
        "--nonlinear",
        "--kappa",
        "1",
        "--x",
        "omega:1:3:3",
        "--y",
        "psi:0.05:0.3:3",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        js.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "omega,psi,class,ssi,stick_fraction,off_bottom_fraction,period,torque_peak_to_peak,settled,linear"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 9);
    // the linear column is the linear chart's verdict (`drillstab chart` on the same cells)
    let lin_csv = dir.join("lin.csv");
    let lin = drillstab(&[
        "chart",
        "--kappa",
        "1",
        "--x",
        "omega:1:3:3",
        "--y",
        "psi:0.05:0.3:3",
        "--csv",
        lin_csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(lin.status.success());
    let lin_text = std::fs::read_to_string(&lin_csv).unwrap();
    for (row, l) in rows.iter().zip(lin_text.lines().skip(1)) {
        assert_eq!(row[9], l.split(',').nth(2).unwrap());
        if row[9] == "unstable" {
            assert_ne!(row[2], "stable");
        }
        if row[2] == "bistable" {
            assert_eq!(row[9], "stable");
        }
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    let total: u64 = v["counts"]
        .as_object()
        .unwrap()
        .values()
        .map(|n| n.as_u64().unwrap())
        .sum();
    assert_eq!(total, 9);
    let bad = drillstab(&[
        "chart",
        "--nonlinear",
        "--x",
        "omega:1:3:3",
        "--y",
        "psi:0:1:3",
        "--duration",
        "-1",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("duration must be finite and > 0"));
}

#[test]
fn nonlinear_map_cells_follow_the_linear_map() {
    let rig = repo_file("examples/rgd_oil_well.toml");
    let dir = temp_dir("envmap");
    let (csv, lin) = (dir.join("env.csv"), dir.join("lin.csv"));
    for (extra, path) in [(Some("--nonlinear"), &csv), (None, &lin)] {
        let mut args = vec![
            "map",
            "--config",
            &rig,
            "--cells",
            "4x3",
            "--csv",
            path.to_str().unwrap(),
            "--quiet",
        ];
        args.extend(extra);
        let out = drillstab(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // a map too large for simulation is refused before the linear map is computed
    let big = drillstab(&["map", "--config", &rig, "--nonlinear", "--cells", "400x400"]);
    assert_eq!(big.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&big.stderr).contains("cells"));
    let env = std::fs::read_to_string(&csv).unwrap();
    let lin = std::fs::read_to_string(&lin).unwrap();
    assert!(env.starts_with(
        "rpm,wob_kn,class,ssi,stick_fraction,off_bottom_fraction,period,torque_peak_to_peak,settled,linear\n"
    ));
    let (env, lin): (Vec<&str>, Vec<&str>) =
        (env.lines().skip(1).collect(), lin.lines().skip(1).collect());
    assert_eq!(env.len(), 12);
    for (e, l) in env.iter().zip(&lin) {
        let (e, l): (Vec<&str>, Vec<&str>) = (e.split(',').collect(), l.split(',').collect());
        // same cell centres in RPM and kN, same linear verdict as `drillstab map`
        assert_eq!((e[0], e[1], e[9]), (l[0], l[1], l[2]));
        if e[9] == "unstable" {
            assert_ne!(e[2], "stable");
        }
    }
}

#[test]
fn simulate_takes_a_tolerance_and_refuses_one_out_of_range() {
    // the paper's typical point in full stick-slip with bounce: the lab-frame energy balance
    // (from the sampled trajectory, not the integrated right-hand side) follows the tolerance
    let run = |rtol: &str| {
        let out = drillstab(&[
            "simulate",
            "--kappa",
            "0.01",
            "--psi",
            "10",
            "--omega",
            "1",
            "--duration",
            "100",
            "--perturb",
            "1e-3",
            "--rtol",
            rtol,
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (
            v["energy_residual"].as_f64().unwrap(),
            v["steps"].as_u64().unwrap(),
        )
    };
    let (e9, n9) = run("1e-9");
    let (e6, n6) = run("1e-6");
    assert!(e9 <= 1e-6 && e6 <= 1e-4, "{e9} {e6}");
    assert!(n6 < n9, "{n6} vs {n9}");
    let bad = drillstab(&["simulate", "--rtol", "0.1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("rtol must be in [1e-12, 1e-3], got 0.1")
    );
    for target in ["0", "0.1", "x"] {
        let bad = drillstab(&["simulate", "--energy-target", target]);
        assert_eq!(bad.status.code(), Some(2));
        let err = String::from_utf8_lossy(&bad.stderr);
        assert!(
            err.contains(&format!(
                "energy-target must be a number in (0, 1e-2] or none, got {target}"
            )),
            "{err}"
        );
    }
}

#[test]
fn simulate_runs_a_run_again_for_its_energy_target() {
    // an undamped axial bounce (N 1, ν 0.01, c 0, Ψ 0, Ω 0.01, u(0) 0.3) over 150 τ: its
    // balance (global error ∝ rtol) misses 1e-7 at rtol 1e-8, and the rerun's tolerance
    // 1e-8·0.3·1e-7/residual meets it
    let run = |target: &str| {
        json(&[
            "simulate",
            "--blades",
            "1",
            "--nu",
            "0.01",
            "--kappa",
            "0",
            "--ca",
            "0",
            "--ct",
            "0",
            "--psi",
            "0",
            "--omega",
            "0.01",
            "--duration",
            "150",
            "--perturb",
            "0.3",
            "--energy-target",
            target,
            "--json",
        ])
    };
    let (once, again) = (run("none"), run("1e-7"));
    let first = once["energy_residual"].as_f64().unwrap();
    assert_eq!(
        (once["reruns"].as_u64(), once["rtol"].as_f64()),
        (Some(0), Some(1e-8))
    );
    assert!(first > 1e-7, "{once}");
    assert_eq!(again["reruns"].as_u64(), Some(1));
    let rtol = again["rtol"].as_f64().unwrap();
    assert!(
        (rtol / (1e-8 * 0.3 * 1e-7 / first) - 1.0).abs() < 1e-12,
        "{again}"
    );
    assert!(
        again["energy_residual"].as_f64().unwrap() <= 1e-7,
        "{again}"
    );
    assert_eq!(again["energy_target"].as_f64(), Some(1e-7));
}

#[test]
fn simulate_says_why_a_run_has_no_ssi() {
    // two whole-domain draws (1000 τ, u(0) 0.3) whose window's mean bit speed is not
    // positive, so (max − min)/(2·mean) is undefined: a bit at rest throughout (stuck from
    // τ 0.23 for good), and one turning backwards off bottom for most of its window
    for (flags, mean_speed, says) in [
        (
            ["8", "0.414", "0.229", "0.03", "0.16", "66.766", "5.612"],
            "at rest",
            "the bit was at rest throughout the window",
        ),
        (
            ["1", "0.096", "0.927", "0.13", "0.23", "70.417", "0.039"],
            "backwards",
            "the bit turned backwards on average over the window",
        ),
    ] {
        let mut args = vec!["simulate"];
        for (name, value) in [
            "--blades", "--nu", "--kappa", "--ca", "--ct", "--psi", "--omega",
        ]
        .iter()
        .zip(flags)
        {
            args.extend([*name, value]);
        }
        args.extend(["--duration", "1000", "--perturb", "0.3"]);
        let text = drillstab(&args);
        assert!(text.status.success(), "{mean_speed}");
        let out = String::from_utf8_lossy(&text.stdout);
        assert!(out.contains(&format!("no SSI: {says}")), "{out}");
        args.push("--json");
        let summary = json(&args);
        assert!(summary["ssi"].is_null(), "{summary}");
        assert!(summary["peak_speed_ratio"].is_null(), "{summary}");
        let min = summary["min_bit_speed"].as_f64().unwrap();
        match mean_speed {
            "at rest" => assert_eq!((min, summary["stick_fraction"].as_f64()), (0.0, Some(1.0))),
            _ => assert!(min < 0.0 && summary["off_bottom_fraction"].as_f64() > Some(0.5)),
        }
    }
}
