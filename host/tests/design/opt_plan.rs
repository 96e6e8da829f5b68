//! `formwork plan` end to end on a small lopsided egg (remeshed to about 300 working
//! vertices): the JSON report carries the issue's fields and the physics it used,
//! the files are written, and an unmet --max-deviation exits with 5 after writing
//! the best design. On S_round, an orientation the compactness filter removed is
//! reported as filtered, not as unstable.

use crate::support::export::{egg, meshes};
use formwork::physics::{plate_stiffness, Material};
use std::process::Command;

/// `formwork plan MODEL --json --out OUT ARGS…`.
fn plan_with(
    model: &std::path::Path,
    out: &std::path::Path,
    args: &[&str],
) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("plan")
        .arg(model)
        .args(["--json", "--out"])
        .arg(out)
        .args(args)
        .output()
        .unwrap()
}

/// [`plan_with`] on the egg's small budget (4 panels, one start, 4 iterations,
/// about 300 working vertices) plus `extra`.
fn plan(model: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let base = [
        "--panels",
        "4",
        "--starts",
        "1",
        "--iterations",
        "4",
        "--resolution",
        "300",
    ];
    plan_with(model, out, &[&base[..], extra].concat())
}

/// The walk-back's record in plan's JSON `v`. Without supports it checked
/// each design as it is written (seams equalized, or as optimized with the
/// fallback, which the equalization record repeats), so a design it passed
/// passes the written design's check too; with supports it checked them as
/// optimized, and there is no fallback.
fn walk_back_checked_the_written_form(v: &serde_json::Value, supports: bool) {
    let wb = &v["walk_back"];
    let fallback = wb["seams_fallback"]
        .as_bool()
        .expect("walk_back.seams_fallback");
    assert_eq!(
        v["equalization"]["fallback"].as_bool(),
        Some(fallback),
        "{wb}"
    );
    if supports {
        assert_eq!(
            (&wb["seams"], fallback),
            (&"as_optimized".into(), false),
            "{wb}"
        );
        return;
    }
    let seams = if fallback {
        "as_optimized"
    } else {
        "equalized"
    };
    assert_eq!(wb["seams"], seams, "{wb}");
    if wb["robustness"]["near_fold"] == false {
        assert_eq!(v["robustness"]["near_fold"], false, "{}", v["robustness"]);
    }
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
        "not_taut_area_fraction",
        "iterations",
        "forward_solves",
        "seconds",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["wrinkle_area_fraction", "not_taut_area_fraction"] {
        let share = v[key].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&share), "{key} {share}");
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
    let st = &v["stability"];
    let filtered = st["filtered"].as_bool().unwrap();
    assert_eq!(
        filtered,
        st["compactness"].as_f64().unwrap() > st["max_compactness"].as_f64().unwrap(),
        "{st}"
    );
    // Without --fill-head the plan chooses the head from the statics, within
    // [0, 0.25] m, and every solve uses the one chosen.
    let head = v["fill_head_choice"]["fill_head_m"].as_f64().unwrap();
    assert!((0.0..=0.25).contains(&head), "{head}");
    assert_eq!(
        v["physics"],
        serde_json::json!({"membrane": "tension_field", "bending": "off", "bending_stiffness_n_m": 0.0, "fill_head_m": head})
    );
    // The robustness check of the written design: ±2 % density and a 1 % lower
    // fill, each solved from the design's equilibrium with finite figures.
    let rb = &v["robustness"];
    let cases = rb["cases"].as_array().expect("robustness.cases");
    let loads: Vec<&str> = cases.iter().map(|c| c["load"].as_str().unwrap()).collect();
    assert_eq!(loads, ["density+2%", "density-2%", "level-1%"]);
    for c in cases {
        assert_eq!(c["converged"], true, "{c}");
        for k in [
            "max_move_m",
            "max_move_rel_diag",
            "linear_move_m",
            "height_fraction",
        ] {
            let x = c[k].as_f64().unwrap_or_else(|| panic!("{k} in {c}"));
            assert!(x.is_finite() && x >= 0.0, "{k} in {c}");
        }
        assert!(
            c["vertex"].as_u64().is_some() && c["stable"].is_boolean(),
            "{c}"
        );
    }
    assert!(rb["near_fold"].is_boolean());
    walk_back_checked_the_written_form(&v, true);
    assert!(v["seconds"]["robustness"].as_f64().unwrap() >= 0.0);
    // The pour check: four levels up to the design's fill level, the full one
    // converged (a lower level from the target shape may stop short and hand on
    // its state: above the free surface the relaxed fabric is slack), and the
    // end state against the prediction and the target.
    let pour = &v["pour"];
    let levels = pour["levels"].as_array().expect("pour.levels");
    assert_eq!(levels.len(), 4, "{pour}");
    let heights: Vec<f64> = levels
        .iter()
        .map(|l| l["fill_level_m"].as_f64().unwrap())
        .collect();
    assert!(heights.windows(2).all(|w| w[0] < w[1]), "{heights:?}");
    assert_eq!(levels.last().unwrap()["converged"], true, "{pour}");
    assert!(
        levels
            .iter()
            .all(|l| l["residual_rel"].as_f64().is_some_and(f64::is_finite)),
        "{pour}"
    );
    // The levels below the full one get the default waypoint budget of plan's
    // default law, the tension field; every converged level met the tolerance
    // it reports.
    assert_eq!(
        pour["waypoint_iterations"],
        formwork::design::pour::WAYPOINT_ITERATIONS_TENSION_FIELD,
        "{pour}"
    );
    for l in levels.iter().filter(|l| l["converged"] == true) {
        let r = l["residual_rel"].as_f64().unwrap();
        assert!(r <= l["tolerance_rel"].as_f64().unwrap(), "{l}");
    }
    let poured = &pour["poured"];
    let departure = poured["max_departure_m"].as_f64().unwrap();
    assert!(departure.is_finite() && departure >= 0.0, "{pour}");
    assert!(poured["deviation"]["max_rel_diag"].as_f64().unwrap() >= 0.0);
    assert!(pour["departs"].is_boolean());
    assert!(v["seconds"]["pour"].as_f64().unwrap() >= 0.0);
    // The working mesh is the egg remeshed to about --resolution vertices.
    let n = v["vertices"].as_u64().unwrap();
    assert!((200..=400).contains(&n), "{n} working vertices");
    for f in ["design.json", "predicted.ply", "patterns.svg"] {
        assert!(out.join(f).exists(), "{f} not written");
    }
    formwork::model::Design::load(&out.join("design.json")).expect("design.json reads back");
}

#[test]
fn every_start_reports_its_deviation_and_a_closer_one_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("out");
    let o = plan_with(
        &model,
        &out,
        &[
            "--panels",
            "4",
            "--starts",
            "2",
            "--iterations",
            "3",
            "--resolution",
            "300",
            "--pour-steps",
            "0",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert!(
        v["pour"].is_null(),
        "--pour-steps 0 skips the pour: {}",
        v["pour"]
    );
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "{}", v["runs"]);
    let max = |r: &serde_json::Value| r["deviation"]["max_rel_diag"].as_f64().unwrap();
    for r in runs {
        assert!(max(r).is_finite() && max(r) > 0.0, "{r}");
    }
    assert_eq!(
        max(&runs[0]),
        v["deviation"]["optimized"]["max_rel_diag"]
            .as_f64()
            .unwrap(),
        "the first run is the chosen design"
    );
    let named = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("ended closer to the target"));
    assert_eq!(named, max(&runs[1]) < max(&runs[0]), "{}", v["warnings"]);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("starts (best first)"),
        "report.html lists the starts"
    );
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

#[test]
fn the_membrane_law_and_the_bending_stiffness_are_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("out");
    let o = plan(
        &model,
        &out,
        &["--no-supports", "--bending", "on", "--membrane", "stvk"],
    );
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let p = &v["physics"];
    assert_eq!(p["membrane"], "stvk");
    assert_eq!(p["bending"], "material");
    let d = plate_stiffness(&Material::cotton());
    assert_eq!(p["bending_stiffness_n_m"].as_f64().unwrap(), d);
    walk_back_checked_the_written_form(&v, false);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let row = format!("membrane stvk, bending D = {d:.3e} N·m");
    assert!(html.contains(&row), "no {row:?} in report.html");
}

/// S_round at 0.5 m on a 600-vertex working mesh with the StVK membrane: the
/// optimizer turns the orientation onto a sample whose suspension region
/// (compactness ≈ 3.2) the filter removed, where Φ̂ = 0 although Φ ≈ 0.58.
#[test]
fn an_orientation_the_filter_removed_is_reported_as_filtered() {
    let Some(meshes) = meshes() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = plan_with(
        &meshes.join("S_round.stl"),
        &out,
        &[
            "--units",
            "mm",
            "--size",
            "0.5",
            "--resolution",
            "600",
            "--starts",
            "1",
            "--iterations",
            "10",
            "--no-supports",
            "--membrane",
            "stvk",
            // The premise (the optimizer ends on a filtered sample) is that of
            // the pour without a standpipe.
            "--fill-head",
            "0",
        ],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "stderr: {stderr}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let st = &v["stability"];
    assert!(
        st["filtered"].as_bool().unwrap(),
        "this input no longer ends on a filtered orientation ({st}): pick another"
    );
    let compactness = st["compactness"].as_f64().unwrap();
    assert!(
        compactness > st["max_compactness"].as_f64().unwrap(),
        "{st}"
    );
    assert_eq!(st["phi_hat"].as_f64().unwrap(), 0.0);
    assert!(st["phi"].as_f64().unwrap() > 0.0, "{st}");
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("compactness filter") && w.contains("unfiltered it is stable")),
        "{warnings:?}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let said = format!("filtered: suspension region compactness {compactness:.2}");
    assert!(html.contains(&said), "no {said:?} in report.html");
    // design.json keeps the filter's verdict, so `formwork export` reads Φ̂ = 0 as
    // filtered rather than as unstable.
    let design = formwork::model::Design::load(&out.join("design.json")).unwrap();
    let orientation = design.orientation.expect("an orientation");
    assert_eq!(
        (orientation.stability, orientation.filtered),
        (Some(0.0), Some(true))
    );
    let exported = dir.path().join("export");
    let o = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("export")
        .arg(out.join("design.json"))
        .args(["--no-stability-map", "--out"])
        .arg(&exported)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(exported.join("report.html")).unwrap();
    assert!(
        html.contains("removed by the compactness filter"),
        "export's report reads the stored Φ̂ as filtered"
    );
}
