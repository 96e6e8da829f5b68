//! `formwork plan` writes the workshop's files into --out: design.json, the cutting
//! patterns, the predicted shape, plan.json and report.html; plan.json reads back
//! through the rig code's types (checksum verified) and describes the same hang, and
//! the patterns of the optimized, equalized design pass the independent check
//! (ezdxf, and the report rendered by headless Chromium).

mod export_support;

use export_support::{chromium, egg, missing, peer_check, python_with_ezdxf};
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
