//! The designs the `formwork export` CLI tests run on (the panel stage's, saved
//! directly or made by the real `formwork panels`; a box with one panel grown),
//! and the export runs themselves.

use formwork::mesh::primitives::cuboid_subdivided;
use formwork::mesh::TriMesh;
use formwork::panels::equalize::{equalize_seams, EqualizeParams};
use formwork::panels::{make_panels, PanelParams};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn formwork() -> Command {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
}

/// Saves the panel stage's design of `mesh`, seams equalized, into `dir/design.json`.
pub fn design_of(mesh: &TriMesh, dir: &Path) -> PathBuf {
    let (mut design, _) = make_panels(mesh, &PanelParams::default()).unwrap();
    equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
    let path = dir.join("design.json");
    design.save(&path).unwrap();
    path
}

/// `formwork panels MESH INTAKE… --out DIR`: the real pipeline's design.json.
pub fn panels_cli(mesh: &Path, intake: &[&str], dir: &Path) -> PathBuf {
    let run = formwork()
        .arg("--json")
        .arg("panels")
        .arg(mesh)
        .args(intake)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON object");
    eprintln!(
        "{}: seam mismatch {:.4} mm → {:.2e} mm, sew-line vertices moved ≤ {:.4} mm",
        mesh.display(),
        v["equalization"]["mismatch_before_m"].as_f64().unwrap() * 1e3,
        v["seams"]["max_length_mismatch_m"].as_f64().unwrap() * 1e3,
        v["equalization"]["max_move_m"].as_f64().unwrap() * 1e3
    );
    dir.join("design.json")
}

pub fn box_design(dir: &Path) -> PathBuf {
    design_of(&cuboid_subdivided(Vector3::new(0.3, 0.2, 0.15), 6), dir)
}

/// The box design with panel 0 grown 1 %: its seams differ by about 1 mm.
pub fn grown_box_design(dir: &Path) -> PathBuf {
    let path = box_design(dir);
    let mut design = formwork::model::Design::load(&path).unwrap();
    for q in &mut design.panels[0].vertices_2d {
        *q = [1.01 * q[0], 1.01 * q[1]];
    }
    design.save(&path).unwrap();
    path
}

/// `formwork --json export DESIGN --out OUT --no-stability-map EXTRA…`.
pub fn export(design: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut all = vec!["--no-stability-map"];
    all.extend_from_slice(extra);
    export_with_map(design, out, &all)
}

/// [`export`], asserting success.
pub fn export_ok(design: &Path, out: &Path) -> Output {
    let run = export(design, out, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    run
}

pub fn export_with_map(design: &Path, out: &Path, extra: &[&str]) -> Output {
    formwork()
        .arg("--json")
        .arg("export")
        .arg(design)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}
