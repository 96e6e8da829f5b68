//! `formwork plan` end to end on a small lopsided egg (remeshed to about 300 working
//! vertices): the JSON report carries the issue's fields, the files are written, and an unmet --max-deviation exits with 5
//! after writing the best design.

mod export_support;

use export_support::egg;
use std::process::Command;

fn plan(model: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("plan")
        .arg(model)
        .args([
            "--panels",
            "4",
            "--starts",
            "1",
            "--iterations",
            "4",
            "--resolution",
            "300",
            "--json",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn plan_reports_the_issue_fields_and_writes_the_design() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("out");
    let o = plan(&model, &out, &[]);
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    for key in [
        "vertices",
        "panels",
        "orientation",
        "stability",
        "objective",
        "deviation",
        "seam_mismatch_max_m",
        "wrinkle_area_fraction",
        "iterations",
        "forward_solves",
        "seconds",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let up: Vec<f64> = v["orientation"]["up"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((up.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9);
    for which in ["naive", "compensated", "optimized"] {
        for k in ["max_m", "mean_m", "rms_m", "max_rel_diag", "mean_rel_diag"] {
            assert!(
                v["deviation"][which][k].as_f64().unwrap() >= 0.0,
                "{which}.{k}"
            );
        }
    }
    assert!(
        v["objective"]["final"].as_f64().unwrap() <= v["objective"]["initial"].as_f64().unwrap()
    );
    // The working mesh is the egg remeshed to about --resolution vertices.
    let n = v["vertices"].as_u64().unwrap();
    assert!((200..=400).contains(&n), "{n} working vertices");
    for f in ["design.json", "predicted.ply", "patterns.svg"] {
        assert!(out.join(f).exists(), "{f} not written");
    }
    formwork::model::Design::load(&out.join("design.json")).expect("design.json reads back");
}

#[test]
fn unmet_deviation_bound_exits_5_with_the_design_written() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("out");
    let o = plan(&model, &out, &["--max-deviation", "1e-6"]);
    assert_eq!(
        o.status.code(),
        Some(5),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("formwork: deviation:"), "{err}");
    assert!(out.join("design.json").exists());
}
