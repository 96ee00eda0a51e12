//! Issue 13, "every input answered in bounded time": a fuzz-style battery over flags and rig
//! files. Every case must end (a generous timeout only detects hangs; speed is measured by
//! hand in release), exit 0 or 2, print no panic, write no NaN and leave no partial or
//! temporary file; an exit 2 is one line on stderr. Ctrl-C stops long work with exit 130 and
//! no output file.
//!
//! Size: the exact cases of the issue, the bad inputs of the earlier CLI tests, a table of
//! extreme values per flag, and proptest draws (`BOUNDED_CASES`, default 40, per strategy).
//! The longest case and the total are printed (`cargo test --test bounded -- --nocapture`).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Only detects hangs: the dev build (opt-level 1) is several times slower than release.
const HANG: Duration = Duration::from_secs(120);

thread_local! {
    /// (seconds, command) of every run of the current test.
    static LOG: RefCell<Vec<(f64, String)>> = const { RefCell::new(Vec::new()) };
}

/// Print the size and the longest case of the current test's battery.
fn report(test: &str) {
    LOG.with(|log| {
        let log = log.borrow();
        let total: f64 = log.iter().map(|l| l.0).sum();
        if let Some((s, what)) = log.iter().max_by(|a, b| a.0.total_cmp(&b.0)) {
            println!(
                "{test}: {} runs in {total:.1} s, longest {s:.2} s: drillstab {what}",
                log.len()
            );
        }
    });
}

/// Whether a text holds a non-finite number (`NaN`, `inf`, `-inf`) as a word.
fn has_non_finite(text: &str) -> bool {
    text.split(|c: char| !(c.is_alphanumeric() || c == '-' || c == '+' || c == '.'))
        .any(|w| {
            let w = w.trim_start_matches(['-', '+']);
            w.eq_ignore_ascii_case("nan") || w.eq_ignore_ascii_case("inf")
        })
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("drillstab-bounded-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn repo_file(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// What one run left behind.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Run the binary in `dir` (outputs are named relative to it) with stdout and stderr going to
/// files (no pipe can fill up), killing it if it outlives [`HANG`].
fn run_in(dir: &Path, args: &[String]) -> Run {
    let out = dir.join("stdout.txt");
    let err = dir.join("stderr.txt");
    let started = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_drillstab"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("binary runs");
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if started.elapsed() > HANG {
            let _ = child.kill();
            let _ = child.wait();
            panic!("no answer within {HANG:?}: drillstab {}", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let seconds = started.elapsed().as_secs_f64();
    LOG.with(|log| log.borrow_mut().push((seconds, args.join(" "))));
    let run = Run {
        code: status.code(),
        stdout: std::fs::read_to_string(&out).unwrap(),
        stderr: std::fs::read_to_string(&err).unwrap(),
    };
    std::fs::remove_file(out).unwrap();
    std::fs::remove_file(err).unwrap();
    run
}

/// The invariants of every case; `outputs` are the files the command was asked to write.
fn check(dir: &Path, args: &[String], outputs: &[&str]) -> Run {
    let r = run_in(dir, args);
    let what = format!("drillstab {}", args.join(" "));
    assert!(
        matches!(r.code, Some(0) | Some(2)),
        "{what}: exit {:?}\n{}",
        r.code,
        r.stderr
    );
    assert!(
        !r.stderr.contains("panicked") && !r.stderr.contains("RUST_BACKTRACE"),
        "{what}: {}",
        r.stderr
    );
    if r.code == Some(2) {
        assert_eq!(r.stderr.lines().count(), 1, "{what}: {}", r.stderr);
        assert!(r.stderr.starts_with("error: "), "{what}: {}", r.stderr);
    }
    assert!(
        !has_non_finite(&r.stdout),
        "{what}: NaN in stdout\n{}",
        r.stdout
    );
    if r.code == Some(0) {
        for name in outputs {
            assert!(dir.join(name).exists(), "{what}: {name} not written");
        }
    }
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        assert!(!name.contains(".tmp"), "{what}: temporary file {name} left");
        if name.ends_with(".toml") {
            continue;
        }
        assert!(
            r.code == Some(0) && outputs.contains(&name.as_str()),
            "{what}: exit {:?} left {name}",
            r.code
        );
        let bytes = std::fs::read(&path).unwrap();
        if !name.ends_with(".png") {
            let text = String::from_utf8_lossy(&bytes);
            assert!(!has_non_finite(&text), "{what}: NaN in {name}");
        }
        assert!(!bytes.is_empty(), "{what}: empty {name}");
        std::fs::remove_file(&path).unwrap();
    }
    if r.code == Some(0) {
        assert!(
            !r.stdout.is_empty() || !outputs.is_empty(),
            "{what}: no answer"
        );
    }
    r
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

/// Extreme and malformed numbers for every numeric flag.
const EXTREMES: [&str; 16] = [
    "0", "-0", "-1", "1e-300", "1e-9", "1e-6", "1e-3", "0.5", "3", "1e3", "1e6", "1e9", "1e308",
    "inf", "-inf", "NaN",
];

#[test]
fn the_seven_cases_of_the_issue_answer_or_refuse() {
    let dir = temp_dir("issue");
    for (args, exit, answer) in [
        // refused: ranges name what the user typed
        (
            "roots --omega 1e-300",
            2,
            "omega must be in [1.5708e-9, 1.5708e9]",
        ),
        ("roots --nu 1e-9", 2, "nu must be in [1e-6, 1e6]"),
        // answered at once: no root right of 1e9, the verdict from the count right of 0
        ("roots --floor 1e9 --json", 0, "\"count_right_of_floor\": 0"),
        // refused with the estimate and the floor to use instead
        (
            "roots --floor -1e9",
            2,
            "floor = -1e9: an estimated more than 1e308 roots lie near or right of Re λ = -1e9",
        ),
        (
            "chart --x omega:0.1:20:100000 --y psi:0:15:100000",
            2,
            "omega cells must be <= 20000 per axis",
        ),
        (
            "sweep --vary psi --from 0.1 --to 1 --steps 1000000",
            2,
            "steps must be <= 2000, got 1000000",
        ),
        (
            "roots --omega 1e308",
            2,
            "omega must be in [1.5708e-9, 1.5708e9] with 4 blades",
        ),
    ] {
        let args: Vec<String> = args.split(' ').map(String::from).collect();
        let r = check(&dir, &args, &[]);
        assert_eq!(r.code, Some(exit), "{args:?}: {}", r.stderr);
        let text = if exit == 0 { &r.stdout } else { &r.stderr };
        assert!(text.contains(answer), "{args:?}: {text}");
    }
    // The far-right floor: the verdict is the count right of 0 at this point (6 roots, see
    // the README example), and the list right of 1e9 is empty and complete.
    let r = check(&dir, &strings(&["roots", "--floor", "1e9", "--json"]), &[]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["verdict"], "unstable");
    assert_eq!(v["unstable_count"], 6);
    assert_eq!(v["complete"], true);
    assert_eq!(v["roots"].as_array().unwrap().len(), 0);
    // The suggested floor of the −1e9 refusal is accepted and answered completely.
    let r = check(&dir, &strings(&["roots", "--floor", "-1e9"]), &[]);
    let floor = r
        .stderr
        .split("use a floor >= ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .unwrap()
        .to_string();
    let r = check(&dir, &strings(&["roots", "--json", "--floor", &floor]), &[]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["complete"], true, "{floor}: {:?}", v["notes"]);
    let listed = v["roots"].as_array().unwrap().len();
    assert!((1000..=4000).contains(&listed), "{floor}: {listed} roots");
    report("the_seven_cases");
}

#[test]
fn refusals_carry_the_estimate_and_what_to_do() {
    let dir = temp_dir("estimates");
    // A long delay (Ω = 1e-7, Δτ = 1.6e7): the long-delay estimate of the roots near the
    // axis, (τ/π)·|{ω : |P₀| < 8|P₁|}|, is far above the limit of 1e5 counted roots.
    let r = check(&dir, &strings(&["roots", "--omega", "1e-7"]), &[]);
    assert_eq!(r.code, Some(2));
    assert!(r.stderr.contains("omega = 1e-7: the delay"), "{}", r.stderr);
    assert!(r.stderr.contains("use omega >= about"), "{}", r.stderr);
    // The suggested omega is answered.
    let omega = r.stderr.split("use omega >= about ").nth(1).unwrap().trim();
    let r = check(&dir, &strings(&["roots", "--json", "--omega", omega]), &[]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["verdict"], "unstable");
    assert!(v["unstable_count"].as_u64().unwrap() > 1000);
    // Small ν: the axial roots near 1/ν are to blame, and the message says so.
    let r = check(&dir, &strings(&["roots", "--nu", "1e-6"]), &[]);
    assert_eq!(r.code, Some(2));
    assert!(
        r.stderr.contains("nu = 1e-6: the axial roots near 1/nu"),
        "{}",
        r.stderr
    );
    // A chart within the per-axis limit but over the total.
    let r = check(
        &dir,
        &strings(&["chart", "--x", "omega:0.1:20:5000", "--y", "psi:0:15:5000"]),
        &[],
    );
    assert!(
        r.stderr
            .contains("cells = 2.5e7: a chart of 5000 x 5000 cells"),
        "{}",
        r.stderr
    );
    report("refusals");
}

#[test]
fn bad_inputs_of_the_earlier_tests_and_extreme_flags() {
    let dir = temp_dir("flags");
    let mut cases: Vec<Vec<String>> = [
        "roots --omega -1",
        "roots --kappa 2",
        "roots --nu NaN",
        "roots --blades 0",
        "roots --blades 4000000000",
        "roots --psi -0.5",
        "roots --count 0",
        "chart --x speed:0:1 --y psi:0:1",
        "chart --x omega:2:1 --y psi:0:1",
        "chart --x omega:0:1 --y psi:0:1",
        "chart --x omega:0.5:1:8 --y omega:0:1:8",
        "chart --x psi_omega:0.5:1:8 --y psi:0:1:8",
        "critical --vary speed --from 0 --to 1",
        "critical --vary psi --from 1 --to 1",
        "critical --vary omega --from 1e-9 --to 1",
        "sweep --vary psi --from 1 --to 1",
        "sweep --vary psi --from 0 --to 1 --steps 1",
        "figure 10",
        // the nonlinear envelope: refused before any run, or small and answered
        "chart --nonlinear --x omega:0.1:20:300 --y psi:0:15:300",
        "chart --nonlinear --x omega:1:2:2 --y psi:0.1:0.2:2 --kappa 1 --duration 0",
        "chart --nonlinear --x omega:1:2:2 --y psi:0.1:0.2:2 --kappa 1 --duration 20",
        "chart --nonlinear --x omega:1:2:2 --y psi:0.1:0.2:2 --axial-boundary rope",
        "chart --nonlinear --x omega:1:2:2 --y psi:0.1:0.2:2 --axial-boundary hook_load --kappa 1",
    ]
    .iter()
    .map(|s| s.split(' ').map(String::from).collect())
    .collect();
    for flag in ["nu", "kappa", "ca", "ct", "psi", "omega", "floor"] {
        for v in EXTREMES {
            cases.push(strings(&["roots", "--json", &format!("--{flag}={v}")]));
            cases.push(strings(&["roots", &format!("--{flag}"), v]));
        }
    }
    for v in ["1", "3", "1000", "1001", "-1", "99999999999"] {
        cases.push(strings(&["roots", "--blades", v]));
    }
    for flag in ["from", "to"] {
        for v in EXTREMES {
            let (from, to) = if flag == "from" { (v, "5") } else { ("0.5", v) };
            cases.push(strings(&[
                "critical",
                "--vary",
                "psi",
                &format!("--from={from}"),
                &format!("--to={to}"),
                "--json",
            ]));
        }
    }
    for args in &cases {
        check(&dir, args, &[]);
    }
    report("bad_inputs");
}

/// A rig file's numbers: each either kept or replaced.
fn rig_with(values: &[Option<f64>]) -> String {
    let good = std::fs::read_to_string(repo_file("examples/rgd_oil_well.toml")).unwrap();
    let mut k = 0;
    good.lines()
        .map(|line| {
            let numeric = line
                .split_once(" = ")
                .filter(|(key, v)| !key.starts_with('#') && v.trim().parse::<f64>().is_ok());
            let out = match numeric {
                Some((key, _)) => {
                    let v = values.get(k).copied().flatten();
                    k += 1;
                    match v {
                        // keep integers integers where the file has them (blades)
                        Some(v) if key == "blades" => format!("{key} = {}", v.abs().round() as i64),
                        Some(v) if v.is_nan() => format!("{key} = nan"),
                        Some(v) if v.is_infinite() => {
                            format!("{key} = {}inf", if v < 0.0 { "-" } else { "" })
                        }
                        Some(v) => format!("{key} = {v:e}"),
                        None => line.to_string(),
                    }
                }
                None => line.to_string(),
            };
            out + "\n"
        })
        .collect()
}

/// Log-uniform magnitudes over 1e-12 … 1e12 with either sign, exact extremes and ordinary
/// values: most draws are in range, many are not.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-3.0f64..2.0).prop_map(|e| 10f64.powf(e)),
        2 => (-12.0f64..12.0).prop_map(|e| 10f64.powf(e)),
        1 => (-12.0f64..12.0).prop_map(|e| -(10f64.powf(e))),
        1 => prop::sample::select(vec![0.0, -0.0, 1e-300, 1e308, f64::INFINITY, f64::NAN, -1.0]),
    ]
}

/// Mostly inside [lo, hi] (log-uniform), sometimes anything.
fn around(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (lo.log10()..hi.log10()).prop_map(|e| 10f64.powf(e)),
        1 => number(),
    ]
}

/// A seeded runner (the same draws in every CI run; `BOUNDED_SEED` picks others).
fn runner(cases: u32) -> TestRunner {
    let seed: u64 = std::env::var("BOUNDED_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(13);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    )
}

fn cases() -> u32 {
    std::env::var("BOUNDED_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(40)
}

#[test]
fn proptest_over_flags() {
    let dir = temp_dir("prop-flags");
    let mut runner = runner(cases());
    // Around the allowed ranges (ν in [1e-6, 1e6], c in [0, 1e3], Ψ in [0, 1e6], Ω from the
    // delay range), where the work limits matter, and sometimes outside.
    let point = (
        1u32..13,
        around(1e-6, 1e3),
        (0.0f64..1.05),
        around(1e-4, 1e3),
        around(1e-4, 1e3),
        around(1e-3, 1e6),
        around(1e-7, 1e8),
        prop::option::of(-30.0f64..30.0),
    );
    runner
        .run(&point, |(blades, nu, kappa, ca, ct, psi, omega, floor)| {
            let mut args = strings(&["roots", "--json"]);
            for (flag, v) in [
                ("--blades", f64::from(blades)),
                ("--nu", nu),
                ("--kappa", kappa),
                ("--ca", ca),
                ("--ct", ct),
                ("--psi", psi),
                ("--omega", omega),
            ] {
                args.push(format!("{flag}={v}"));
            }
            if let Some(f) = floor {
                args.push(format!("--floor={f}"));
            }
            let r = check(&dir, &args, &[]);
            if r.code == Some(0) {
                let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
                // A listed root is a polished root (the architecture's invariant).
                for root in v["roots"].as_array().unwrap() {
                    prop_assert!(root["residual"].as_f64().unwrap() <= 1e-12, "{args:?}");
                }
            }
            Ok(())
        })
        .unwrap();
    report("proptest_over_flags");
}

#[test]
fn proptest_over_small_charts_and_lines() {
    let dir = temp_dir("prop-charts");
    let mut runner = runner(cases() / 4);
    let names = prop::sample::select(vec!["omega", "psi", "kappa", "nu", "ca", "ct"]);
    let case = (
        names.clone(),
        names,
        around(1e-3, 50.0),
        around(1e-3, 50.0),
        around(1e-3, 50.0),
        around(1e-3, 50.0),
        2usize..7,
        2usize..7,
    );
    runner
        .run(&case, |(xn, yn, x0, x1, y0, y1, nx, ny)| {
            let args = strings(&[
                "chart",
                "--quiet",
                "--x",
                &format!("{xn}:{x0}:{x1}:{nx}"),
                "--y",
                &format!("{yn}:{y0}:{y1}:{ny}"),
                "--csv",
                "c.csv",
                "--json",
                "c.json",
                "--out",
                "c.svg",
            ]);
            check(&dir, &args, &["c.csv", "c.json", "c.svg"]);
            let args = strings(&[
                "critical",
                "--json",
                "--vary",
                xn,
                &format!("--from={x0}"),
                &format!("--to={x1}"),
            ]);
            check(&dir, &args, &[]);
            Ok(())
        })
        .unwrap();
    report("proptest_over_small_charts_and_lines");
}

#[test]
fn proptest_over_rig_files() {
    let dir = temp_dir("prop-rig");
    let good = std::fs::read_to_string(repo_file("examples/rgd_oil_well.toml")).unwrap();
    let n_numbers = good
        .lines()
        .filter(|l| {
            l.split_once(" = ")
                .is_some_and(|(k, v)| !k.starts_with('#') && v.trim().parse::<f64>().is_ok())
        })
        .count();
    assert!(n_numbers >= 15, "{n_numbers} numbers in the rig file");
    // The unchanged file is answered.
    std::fs::write(dir.join("rig.toml"), rig_with(&[])).unwrap();
    let r = check(&dir, &strings(&["roots", "--config", "rig.toml"]), &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let mut runner = runner(cases());
    // Each number kept (3 in 4) or replaced by a draw (scaled from its own value or not).
    let values = prop::collection::vec(
        prop_oneof![3 => Just(None), 1 => number().prop_map(Some)],
        n_numbers,
    );
    runner
        .run(&values, |values| {
            std::fs::write(dir.join("rig.toml"), rig_with(&values)).unwrap();
            for command in ["roots", "convert"] {
                check(
                    &dir,
                    &strings(&[command, "--config", "rig.toml", "--json"]),
                    &[],
                );
            }
            Ok(())
        })
        .unwrap();
    report("proptest_over_rig_files");
}

#[test]
fn ctrl_c_stops_a_long_chart_without_leaving_a_file() {
    let dir = temp_dir("ctrl-c");
    let started = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_drillstab"))
        .args([
            "chart",
            "--quiet",
            "--x",
            "omega:0.1:20:600",
            "--y",
            "psi:0:15:600",
            "--csv",
            "c.csv",
            "--json",
            "c.json",
            "--out",
            "c.png",
        ])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(800));
    assert!(child.try_wait().unwrap().is_none(), "the chart is long");
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let seconds = started.elapsed().as_secs_f64();
    println!("ctrl-c: chart 600 x 600 interrupted after 0.8 s, ended at {seconds:.2} s");
    assert_eq!(out.status.code(), Some(130));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim(),
        "error: interrupted"
    );
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "no file left behind"
    );
}
