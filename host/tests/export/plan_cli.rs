//! `formwork plan` writes the workshop's files into --out: design.json, the cutting
//! patterns, the predicted shape, plan.json and report.html; plan.json reads back
//! through the rig code's types (checksum verified) and describes the same hang, and
//! the patterns of the optimized, equalized design pass the independent check
//! (ezdxf, and the report rendered by headless Chromium). The final deviation it
//! reports is that of the shape it writes, and a failure before the files are
//! written leaves none of them.

use crate::support::export::{chromium, egg, missing, obj_vertices, peer_check, python_with_ezdxf};
use formwork::design::optimize::figures::Deviation;
use formwork::mesh::Bvh;
use formwork::model::Design;
use formwork::rig::plan::RigPlan;
use std::process::Command;

#[test]
fn plan_writes_plan_json_patterns_shape_and_report_into_out() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("--json")
        .arg("plan")
        .arg(&model)
        .args(["--panels", "4", "--starts", "1", "--iterations", "4"])
        .args(["--resolution", "300"])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let files: Vec<String> = v["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    for name in [
        "design.json",
        "patterns.svg",
        "patterns.dxf",
        "predicted.ply",
        "predicted.obj",
        "plan.json",
        "report.html",
    ] {
        assert!(out.join(name).is_file(), "{name} not written");
        assert!(
            files.iter().any(|f| f.ends_with(name)),
            "{name} not listed in {files:?}"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') || n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");

    let mismatch = v["seam_mismatch_max_m"].as_f64().unwrap();
    let before = v["equalization"]["mismatch_before_m"].as_f64().unwrap();
    eprintln!(
        "seam mismatch after optimization {:.4} mm → {:.2e} mm after equalization (moved ≤ {:.4} mm)",
        before * 1e3,
        mismatch * 1e3,
        v["equalization"]["max_move_m"].as_f64().unwrap() * 1e3
    );
    assert!(mismatch <= 5e-5, "seams equal within 0.05 mm: {mismatch}");

    let plan = RigPlan::load(&out.join("plan.json")).expect("plan.json reads back, checksum ok");
    assert_eq!(plan.model.name, "egg.obj");
    assert_eq!(plan.model.source_units, "m");
    let up: Vec<f64> = v["orientation"]["up"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (d, u) in plan.frame.d.iter().zip(&up) {
        assert!((d - u).abs() < 1e-9, "frame d is the hang");
    }
    assert!(plan.suspension.points_m.len() >= 3);
    assert!(plan.suspension.polygon_m.len() >= 3);
    assert!(plan.fill.volume_m3 > 0.0 && plan.fill.mass_kg > 0.0);
    // The egg fills about half its 0.22 × 0.2 × 0.24 m bounding box (an ellipsoid
    // fills π/6 ≈ 0.52 of its box), filled to the suspension height.
    let fraction = plan.fill.volume_m3 / (0.22 * 0.2 * 0.24);
    eprintln!(
        "plaster volume {:.5} m³, {fraction:.3} of the box",
        plan.fill.volume_m3
    );
    assert!((0.3..0.7).contains(&fraction), "{fraction}");
    assert!((plan.fill.mass_kg / plan.fill.volume_m3 - plan.fill.density_kg_m3).abs() < 1e-9);
    assert!(plan.frame.base_z_m < 0.0);

    let design = Design::load(&out.join("design.json")).unwrap();
    // The final figures describe the written shape: predicted.obj measured
    // against design.json's target gives the reported final deviation.
    let target = design.mesh.to_trimesh();
    let written = Deviation::measure(
        &target,
        &Bvh::new(&target),
        &obj_vertices(&out.join("predicted.obj")),
    );
    let fin = &v["deviation"]["final"];
    for (key, value) in [
        ("max_m", written.max_m),
        ("mean_m", written.mean_m),
        ("rms_m", written.rms_m),
    ] {
        let reported = fin[key].as_f64().unwrap();
        assert!(
            (reported - value).abs() <= 1e-12 * value.max(1e-9),
            "final {key} {reported} is not the written shape's {value}"
        );
    }
    let before = v["deviation"]["before_equalization"]["max_m"]
        .as_f64()
        .unwrap();
    eprintln!(
        "deviation max {:.4} mm before equalization, {:.4} mm written; shape moved {:.4} mm",
        before * 1e3,
        written.max_m * 1e3,
        v["equalization"]["shape_moved_m"].as_f64().unwrap() * 1e3
    );
    assert!(v["equalization"]["warm_started"].as_bool().unwrap());
    let Some(py) = python_with_ezdxf() else {
        return missing("python3 with ezdxf");
    };
    let chrome = chromium();
    if chrome.is_none() {
        missing("chromium (report.html not rendered)");
    }
    let (ok, said) = peer_check(&py, &out.join("design.json"), &out, chrome.as_deref());
    assert!(
        ok && said.contains(&format!("checked {} panels", design.panels.len())),
        "{said}"
    );
    eprint!("{said}");
}

#[test]
fn plan_that_cannot_write_its_last_file_writes_none() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("out");
    // plan.json is the last file written; a directory in its place used to leave
    // design.json and five other files behind.
    std::fs::create_dir_all(out.join("plan.json")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("plan")
        .arg(&model)
        .args(["--panels", "4", "--starts", "1", "--iterations", "1"])
        .args(["--resolution", "200", "--no-supports"])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "I/O failure exit code: {stderr}");
    assert!(
        stderr.contains("formwork: writing: cannot write")
            && stderr.contains("plan.json")
            && stderr.contains("(nothing was written)"),
        "{stderr}"
    );
    let left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["plan.json"], "no new output");
    assert!(o.stdout.is_empty(), "no report on stdout");
}

#[test]
fn a_plan_that_cannot_solve_its_design_still_writes_the_best_one_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let model = egg(dir.path());
    let out = dir.path().join("out");
    // One Newton iteration per forward solve: no solve converges, so the plan
    // stops at a solve after the panels and exits 4 with the best design it has.
    let o = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("--json")
        .arg("plan")
        .arg(&model)
        .args(["--panels", "4", "--starts", "1", "--iterations", "2"])
        .args([
            "--resolution",
            "200",
            "--no-supports",
            "--newton-iterations",
            "1",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(4), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["failed"]["kind"], "not_converged", "{v}");
    let reason = v["failed"]["reason"].as_str().unwrap();
    assert!(reason.contains("did not converge"), "{reason}");
    let written = v["written"].as_str().unwrap();
    assert!(
        ["naive", "optimized"].contains(&written),
        "no supports were asked for: {written}"
    );
    assert!(
        stderr.contains(reason) && stderr.contains("written to"),
        "{stderr}"
    );
    let design = Design::load(&out.join("design.json")).expect("the best design is written");
    assert_eq!(v["panels"], design.panels.len());
    for name in ["patterns.svg", "patterns.dxf", "report.html"] {
        assert!(out.join(name).is_file(), "{name} not written");
    }
    for name in [
        "plan.json",
        "predicted.obj",
        "predicted.ply",
        "predicted.glb",
    ] {
        assert!(
            !out.join(name).exists(),
            "{name}: nothing hangable is written"
        );
    }
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains("plan stopped"), "the report says why");
}
