//! `formwork plan` through an optimizer remesh: blobby at 0.5 m on an 800-vertex
//! working mesh with the StVK membrane and `--max-aspect 1` (the aspect limit a quarter above the
//! start's worst triangle) remeshes its worn panels after three iterations and
//! keeps the remeshed design, so the written design has more sewn vertices than
//! the working mesh. Every output must describe that design: the predicted shape
//! carries its faces (the remesh once crashed `plan` because the predicted shape
//! took the target's), plan.json reads back, and the reported final deviation is
//! the written shape's.

use crate::support::meshes::meshes;
use formwork::design::optimize::figures::Deviation;
use formwork::mesh::Bvh;
use formwork::model::Design;
use formwork::rig::plan::RigPlan;
use nalgebra::Point3;
use std::path::Path;
use std::process::Command;

/// The vertices (m) and faces (0-based) of an OBJ file that formwork wrote.
fn obj(path: &Path) -> (Vec<Point3<f64>>, Vec<[usize; 3]>) {
    let text = std::fs::read_to_string(path).unwrap();
    let numbers = |l: &str| -> Vec<f64> {
        l.split_whitespace()
            .map(|x| x.parse().expect("a number"))
            .collect()
    };
    let vertices = (text.lines().filter_map(|l| l.strip_prefix("v ")))
        .map(|l| {
            let c = numbers(l);
            Point3::new(c[0], c[1], c[2])
        })
        .collect();
    let faces = (text.lines().filter_map(|l| l.strip_prefix("f ")))
        .map(|l| {
            let c = numbers(l);
            [c[0] as usize - 1, c[1] as usize - 1, c[2] as usize - 1]
        })
        .collect();
    (vertices, faces)
}

/// The `element <name> N` count of a PLY header.
fn ply_count(bytes: &[u8], name: &str) -> usize {
    let header = String::from_utf8_lossy(&bytes[..bytes.len().min(2048)]);
    let key = format!("element {name} ");
    header
        .lines()
        .find_map(|l| l.strip_prefix(&key))
        .unwrap_or_else(|| panic!("no {key:?} in the PLY header"))
        .trim()
        .parse()
        .unwrap()
}

#[test]
fn plan_through_a_remesh_writes_outputs_of_the_remeshed_design() {
    let Some(dir) = meshes() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("plan")
        .arg(dir.join("blobby.off"))
        .args(["--size", "0.5", "--panels", "8", "--starts", "1"])
        .args(["--resolution", "800", "--iterations", "8", "--no-supports"])
        .args(["--max-aspect", "1", "--membrane", "stvk", "--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "stderr: {stderr}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let remeshes = v["remeshes"].as_u64().unwrap();
    let kept = v["remeshes_kept"].as_u64().unwrap();
    eprintln!(
        "remeshes {remeshes} (kept {kept}), {} iterations, {} forward solves, {:.1} s",
        v["iterations"],
        v["forward_solves"],
        v["seconds"]["total"].as_f64().unwrap()
    );
    assert!(
        remeshes >= 1 && kept >= 1,
        "this input no longer provokes a kept remesh ({remeshes} tried, {kept} kept): pick another; stderr: {stderr}"
    );
    assert!(kept <= remeshes);

    let design = Design::load(&out.join("design.json")).expect("design.json reads back");
    design.validate().expect("the written design is valid");
    let working = v["vertices"].as_u64().unwrap() as usize;
    let n = design.mesh.positions.len();
    assert!(n > working, "{n} sewn vertices, working mesh {working}");

    let (predicted, faces) = obj(&out.join("predicted.obj"));
    assert_eq!(predicted.len(), n);
    assert_eq!(faces, design.mesh.faces);
    let ply = std::fs::read(out.join("predicted.ply")).unwrap();
    assert_eq!(ply_count(&ply, "vertex"), n);
    assert_eq!(ply_count(&ply, "face"), design.mesh.faces.len());

    let plan = RigPlan::load(&out.join("plan.json")).expect("plan.json reads back, checksum ok");
    assert_eq!(plan.model.name, "blobby.off");
    assert!(plan.suspension.points_m.len() >= 3);
    assert!(plan.fill.volume_m3 > 0.0);

    let target = design.mesh.to_trimesh();
    let written = Deviation::measure(&target, &Bvh::new(&target), &predicted);
    let reported = v["deviation"]["final"]["max_m"].as_f64().unwrap();
    assert!(
        (reported - written.max_m).abs() <= 1e-9 * written.max_m,
        "final max {reported} m is not the written shape's {} m",
        written.max_m
    );
}
