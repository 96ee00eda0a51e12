//! `drillstab roots|critical|chart --quasi-polynomial FILE` from outside: the file format,
//! JSON names, closed-form answers, and refusals that name the term and field.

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

/// A file in a fresh temporary folder.
fn file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("drillstab-quasi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn example(name: &str) -> String {
    format!("{}/../../examples/quasi/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn refused(args: &[&str]) -> String {
    let out = drillstab(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn lambert_w_rightmost_pair_through_the_file() {
    // x' = −x(t − 1): λ + e^{−λ} = 0, rightmost pair W₀(−1) = −0.3181315052 ± 1.3372357014i
    let p = file(
        "lambert.toml",
        "[[term]]\npoly = [0, 1]\ndelay = 0\n[[term]]\npoly = [1]\ndelay = 1\n",
    );
    let v = json(&["roots", "--quasi-polynomial", p.to_str().unwrap(), "--json"]);
    assert_eq!(v["verdict"], "stable");
    assert_eq!(v["unstable_count"], 0);
    assert_eq!(v["neutral"], false);
    assert_eq!(v["essential_method"], "retarded");
    assert!(v["essential_abscissa"].is_null());
    let r = &v["roots"][0];
    assert!(
        (r["re"].as_f64().unwrap() + 0.318_131_505_2).abs() < 1e-9,
        "{r}"
    );
    assert!(
        (r["im"].as_f64().unwrap().abs() - 1.337_235_701_4).abs() < 1e-9,
        "{r}"
    );
    assert_eq!(v["complete"], true);
}

#[test]
fn the_term_file_and_the_preset_give_the_same_roots() {
    let preset = file(
        "preset.toml",
        "preset = \"torsional_wave\"\n[parameters]\neta = 0.7\nK = 0.2\nomega_bar = 1.0\n",
    );
    let a = json(&[
        "roots",
        "--quasi-polynomial",
        &example("torsional_wave.toml"),
        "--json",
    ]);
    let b = json(&[
        "roots",
        "--quasi-polynomial",
        preset.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(a["roots"], b["roots"]);
    assert_eq!(a["verdict"], "stable");
    assert_eq!(a["zero_deflated"], true);
    // c_D = ln(η)/2
    let c = a["essential_abscissa"].as_f64().unwrap();
    assert!((c - 0.5 * 0.7f64.ln()).abs() < 1e-15);
}

#[test]
fn critical_gain_with_a_matched_top_is_omega_bar() {
    // η = 0: s = K(1 − e^{−s t_N}), K_crit = 1/t_N = Ω̄₀
    let v = json(&[
        "critical",
        "--quasi-polynomial",
        &example("torsional_wave.toml"),
        "--set",
        "eta=0",
        "--set",
        "omega_bar=0.8",
        "--vary",
        "K",
        "--from",
        "0.01",
        "--to",
        "2",
        "--json",
    ]);
    let k = v["first_instability"].as_f64().unwrap();
    assert!((k - 0.8).abs() < 1e-9, "{v}");
    assert_eq!(v["critical"][0]["before"][0], "stable");
}

#[test]
fn chart_writes_picture_and_cells() {
    let dir = std::env::temp_dir().join(format!("drillstab-quasi-chart-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (svg, csv) = (dir.join("c.svg"), dir.join("c.csv"));
    let out = drillstab(&[
        "chart",
        "--quasi-polynomial",
        &example("torsional_wave.toml"),
        "--set",
        "eta=0",
        "--x",
        "omega_bar:0.5:1.5:10",
        "--y",
        "K:0:2:10",
        "--out",
        svg.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 100);
    // η = 0: stable exactly where K < Ω̄₀
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        let (ob, k): (f64, f64) = (f[0].parse().unwrap(), f[1].parse().unwrap());
        let want = if k < ob { "stable" } else { "unstable" };
        assert_eq!(f[2], want, "{row}");
    }
}

#[test]
fn refusals_name_the_term_and_the_field() {
    let p = file(
        "bad_expr.toml",
        "[[term]]\npoly = [1, \"2*(x\"]\n[parameters]\nx = 1\n",
    );
    let e = refused(&["roots", "--quasi-polynomial", p.to_str().unwrap()]);
    assert!(e.contains("term 1: poly[1]"), "{e}");
    let p = file(
        "bad_delay.toml",
        "[[term]]\npoly = [0, 1]\n[[term]]\npoly = [1]\ndelay = -1\n",
    );
    let e = refused(&["roots", "--quasi-polynomial", p.to_str().unwrap()]);
    assert!(
        e.contains("term 2: delay must be finite and >= 0, got -1"),
        "{e}"
    );
    let p = file("bad_key.toml", "[[term]]\npoly = [0, 1]\ndelays = 1\n");
    let e = refused(&["roots", "--quasi-polynomial", p.to_str().unwrap()]);
    assert!(e.contains("term 1: unknown key `delays`"), "{e}");
    let p = file(
        "bad_zero.toml",
        "deflate_zero = true\n[[term]]\npoly = [1, 1]\n",
    );
    let e = refused(&["roots", "--quasi-polynomial", p.to_str().unwrap()]);
    assert!(e.contains("deflate_zero"), "{e}");
    let p = file("bad_name.toml", "[[term]]\npoly = [\"y\", 1]\n");
    let e = refused(&["roots", "--quasi-polynomial", p.to_str().unwrap()]);
    assert!(e.contains("unknown parameter `y`"), "{e}");
    let e = refused(&[
        "roots",
        "--quasi-polynomial",
        &example("torsional_wave.toml"),
        "--set",
        "k=1",
    ]);
    assert!(e.contains("unknown parameter `k`"), "{e}");
    // a floor at the essential line: infinitely many roots right of it
    let e = refused(&[
        "roots",
        "--quasi-polynomial",
        &example("neutral_scalar.toml"),
        "--floor",
        "-0.7",
    ]);
    assert!(
        e.contains("floor must be right of the essential spectrum"),
        "{e}"
    );
}
