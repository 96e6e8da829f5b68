//! `formwork panels` through the real binary.

use formwork::mesh::primitives;
use formwork::mesh::write::{encode, Encoding};
use formwork::mesh::TriMesh;
use formwork::model::Design;
use std::path::{Path, PathBuf};
use std::process::Command;

fn formwork() -> Command {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
}

/// Writes `mesh` as OBJ to DIR/NAME and returns the path.
fn model(dir: &Path, name: &str, mesh: &TriMesh) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, encode(mesh, Encoding::Obj)).unwrap();
    path
}

#[test]
fn panels_writes_design_and_svg_and_prints_one_json_object() {
    let dir = tempfile::tempdir().unwrap();
    let model = model(dir.path(), "ball.obj", &primitives::icosphere(0.25, 3));
    let out = dir.path().join("out");
    let run = formwork()
        .args(["panels", "--panels", "8", "--json", "--out"])
        .arg(&out)
        .arg(&model)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let panels = json["panels"].as_array().unwrap();
    assert_eq!(panels.len(), 8);
    for key in [
        "id",
        "triangles",
        "area_3d_m2",
        "area_2d_m2",
        "max_stretch",
        "min_stretch",
        "boundary_length_error_rel",
        "is_disk",
        "flipped_triangles",
    ] {
        assert!(panels[0].get(key).is_some(), "panel field {key} missing");
    }
    assert_eq!(json["seams"]["all_paired"], true);
    assert!(json["seams"]["count"].as_u64().unwrap() > 0);
    assert!(json["seams"]["max_length_mismatch_m"].as_f64().is_some());
    let design = Design::load(&out.join("design.json")).unwrap();
    assert_eq!(design.panels.len(), 8);
    let svg = std::fs::read_to_string(out.join("panels.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<g id=\"panel-").count(), 8);
}

#[test]
fn torus_in_one_panel_is_raised_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let model = model(
        dir.path(),
        "torus.obj",
        &primitives::torus(0.2, 0.07, 32, 16),
    );
    let run = formwork()
        .args(["panels", "--panels", "1", "--json", "--out"])
        .arg(dir.path().join("out"))
        .arg(&model)
        .output()
        .unwrap();
    assert!(run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("requested 1 panels; made"), "{stderr}");
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(json["genus"], 1);
    assert!(json["notes"][0].as_str().unwrap().contains("genus 1"));
    assert!(json["panels"].as_array().unwrap().len() > 1);
    assert!(json["panels"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["is_disk"] == true));
}

#[test]
fn count_and_error_bound_together_are_a_usage_error() {
    let run = formwork()
        .args(["panels", "--panels", "3", "--panel-error", "0.1"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
}

#[test]
fn unreadable_model_is_invalid_input_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("bad.off");
    std::fs::write(&model, "OFF\n3 1 0\n0 0 0\n1 0 0\n").unwrap();
    let out = dir.path().join("out");
    let run = formwork()
        .arg("panels")
        .arg(&model)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        run.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stderr).starts_with("formwork: "));
    assert!(!out.join("design.json").exists());
}

/// The set is written together: with a directory where panels.svg goes, the run
/// fails with exit 1 before design.json is touched, so the previous design stays.
#[test]
fn panels_that_cannot_write_the_svg_leave_the_previous_design() {
    let dir = tempfile::tempdir().unwrap();
    let model = model(dir.path(), "ball.obj", &primitives::icosphere(0.25, 2));
    let out = dir.path().join("out");
    std::fs::create_dir_all(out.join("panels.svg")).unwrap();
    std::fs::write(out.join("design.json"), "previous").unwrap();
    let run = formwork()
        .args(["panels", "--panels", "4", "--out"])
        .arg(&out)
        .arg(&model)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(
        run.status.code(),
        Some(1),
        "I/O failure exit code: {stderr}"
    );
    assert!(
        stderr.contains("formwork: writing: cannot write")
            && stderr.contains("panels.svg")
            && stderr.contains("(nothing was written)"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("design.json")).unwrap(),
        "previous"
    );
    let mut left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(
        left,
        ["design.json", "panels.svg"],
        "no new or temporary file"
    );
    assert!(out.join("panels.svg").is_dir());
    assert!(run.stdout.is_empty(), "no report on stdout");
}
