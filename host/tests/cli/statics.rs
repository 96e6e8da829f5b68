//! `formwork statics` through the real binary: one JSON object with the figures,
//! the map file, the orientation `orient` would pick, and exit 2 on bad input.

use std::path::Path;
use std::process::{Command, Output};

fn formwork(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .expect("run formwork")
}

fn statics_json(dir: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "--json",
        "statics",
        "--resolution",
        "600",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = formwork(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim_end().lines().count(), 1, "one line: {text}");
    serde_json::from_str(&text).expect("one JSON object")
}

#[test]
fn statics_json_is_one_object_with_the_figures_and_writes_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let v = statics_json(dir.path(), &["--up", "0,0,1"]);
    for key in [
        "unbalanced_area_fraction",
        "unbalanced_load_fraction",
        "max_unbalanced_pa",
        "fill_head_m",
        "seconds",
        "pressure_floor_pa",
    ] {
        assert!(v[key].is_number(), "{key} missing in {v}");
    }
    assert_eq!(v["up_source"], "given");
    assert_eq!(v["fill_head_m"], 0.0);
    let area = v["unbalanced_area_fraction"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&area), "{v}");
    assert!(v["solver"]["equilibrium_residual"].as_f64().unwrap() < 1e-6);
    let ply = std::fs::read_to_string(dir.path().join("statics.ply")).unwrap();
    for prop in ["unbalanced_pa", "tension_max_n_m", "tension_min_n_m"] {
        assert!(ply.contains(&format!("property double {prop}\n")), "{prop}");
    }
    let n = v["vertices"].as_u64().unwrap();
    assert!(ply.contains(&format!("element vertex {n}\n")));
    // The largest unbalanced load in the file is the one reported.
    let header_end = ply.find("end_header\n").unwrap() + "end_header\n".len();
    let max = ply[header_end..]
        .lines()
        .take(n as usize)
        .map(|l| l.split_whitespace().nth(3).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    let reported = v["max_unbalanced_pa"].as_f64().unwrap();
    assert!(
        (max - reported).abs() <= 1e-9 * reported.max(1.0),
        "{max} vs {reported}"
    );
}

#[test]
fn a_fill_head_lowers_the_unbalanced_load() {
    let dir = tempfile::tempdir().unwrap();
    let none = statics_json(dir.path(), &["--up", "0,0,1"]);
    let head = statics_json(dir.path(), &["--up", "0,0,1", "--fill-head", "0.3"]);
    assert_eq!(head["fill_head_m"], 0.3);
    let load = |v: &serde_json::Value| v["unbalanced_load_fraction"].as_f64().unwrap();
    assert!(
        load(&head) < load(&none),
        "{} vs {}",
        load(&head),
        load(&none)
    );
}

#[test]
fn without_up_it_hangs_along_orients_first_candidate() {
    let dir = tempfile::tempdir().unwrap();
    let v = statics_json(dir.path(), &[]);
    assert_eq!(v["up_source"], "orient");
    let up: Vec<f64> = (0..3).map(|k| v["up"][k].as_f64().unwrap()).collect();
    assert!((up.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9);
    let out = formwork(&[
        "--json",
        "orient",
        "--resolution",
        "600",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    if out.status.success() {
        // orient maps the intake mesh, statics the working mesh: the same peak within a sample.
        let o: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let d: Vec<f64> = (0..3)
            .map(|k| o["candidates"][0]["direction"][k].as_f64().unwrap())
            .collect();
        let cos: f64 = up.iter().zip(&d).map(|(a, b)| a * b).sum();
        assert!(
            cos > 0.95,
            "statics up {up:?}, orient's first candidate {d:?}"
        );
    }
}

#[test]
fn bad_input_exits_2_naming_the_problem_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    for (args, needle) in [
        (vec!["--up", "0,0,0"], "zero length"),
        (vec!["--up", "0,nan,1"], "not finite"),
        (vec!["--up", "1,2"], "three numbers"),
        (vec!["--fill-head", "-0.5"], "fill head"),
        (vec!["--fill-head", "NaN"], "fill head"),
    ] {
        let mut all = vec!["statics", "--out", d];
        all.extend(&args);
        let out = formwork(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: expected {needle:?} in {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!dir.path().join("statics.ply").exists());
}
