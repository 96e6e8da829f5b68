//! `formwork inspect` through the real binary: figures on good input, and exit code
//! plus message on every kind of bad input.

use std::process::{Command, Output};

use crate::support::meshes::meshes;

fn formwork(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .expect("run formwork")
}

/// Run `inspect` on `bytes` saved as `name`; return (exit code, stderr).
fn inspect_bytes(name: &str, bytes: &[u8]) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    let out = formwork(&["inspect", p.to_str().unwrap()]);
    assert!(out.stdout.is_empty(), "nothing on stdout on failure");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_refused(name: &str, bytes: &[u8], needle: &str) {
    let (code, err) = inspect_bytes(name, bytes);
    assert_eq!(code, 3, "{name}: {err}");
    assert!(err.starts_with("formwork: "), "{err}");
    assert!(err.contains(name), "names the file: {err}");
    assert!(
        err.contains(needle),
        "{name}: expected {needle:?} in {err:?}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

fn binary_stl(claimed: u32, records: usize) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend(claimed.to_le_bytes());
    b.extend(std::iter::repeat_n(0u8, 50 * records));
    b
}

const TETRA: &str = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
const TETRA_FACES: &str = "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";

#[test]
fn empty_file_is_refused() {
    assert_refused("empty.stl", b"", "no triangles");
    assert_refused("blank.off", b"\n  \n", "no triangles");
}

#[test]
fn truncated_binary_stl_is_refused() {
    let mut b = binary_stl(10, 10);
    b.truncate(84 + 50 * 4 + 3);
    assert_refused(
        "cut.stl",
        &b,
        "truncated: header announces 584 bytes, file has 287",
    );
}

#[test]
fn stl_claiming_two_to_the_31_triangles_is_refused() {
    assert_refused("huge.stl", &binary_stl(1 << 31, 1), "2147483648 triangles");
}

#[test]
fn nan_coordinate_is_refused_with_its_vertex() {
    let off = format!("OFF\n4 4 0\n0 0 0\n1 0 0\n0 nan 0\n0 0 1\n{TETRA_FACES}");
    assert_refused(
        "nan.off",
        off.as_bytes(),
        "vertex 2 has a non-finite coordinate",
    );
}

#[test]
fn non_manifold_edge_is_refused() {
    // Three triangles on the edge 0–1 (a fin on a tetrahedron).
    let off = format!("OFF\n5 5 0\n{TETRA}0 -1 0\n{TETRA_FACES}3 0 1 4\n");
    assert_refused(
        "fin.off",
        off.as_bytes(),
        "non-manifold edge between vertices 0 and 1: shared by 3 faces",
    );
}

#[test]
fn two_components_are_refused() {
    let second = "5 0 0\n6 0 0\n5 1 0\n5 0 1\n";
    let faces2 = "3 4 6 5\n3 4 5 7\n3 5 6 7\n3 4 7 6\n";
    let off = format!("OFF\n8 8 0\n{TETRA}{second}{TETRA_FACES}{faces2}");
    assert_refused("two.off", off.as_bytes(), "2 disconnected components");
}

#[test]
fn open_surface_is_refused_with_the_hint() {
    let off = "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n";
    assert_refused(
        "open.off",
        off.as_bytes(),
        "1 boundary loop(s) (3 boundary edges); pass --open-top",
    );
}

#[test]
fn bad_index_and_garbage_are_refused() {
    let off = format!("OFF\n4 4 0\n{TETRA}3 0 2 1\n3 0 1 3\n3 1 2 9\n3 0 3 2\n");
    assert_refused("index.off", off.as_bytes(), "face 2 refers to vertex 9");
    assert_refused(
        "junk.ply",
        b"ply\nformat ascii 1.0\nelement vertex x\n",
        "line 3",
    );
    assert_refused(
        "junk.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n",
        "junk.obj",
    );
}

#[test]
fn directory_is_refused_and_missing_file_is_io() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("model.stl");
    std::fs::create_dir(&sub).unwrap();
    let out = formwork(&["inspect", sub.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a regular file"));
    let out = formwork(&["inspect", dir.path().join("nope.stl").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(
        formwork(&["inspect", "--units", "inch"]).status.code(),
        Some(2)
    );
    assert_eq!(formwork(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn help_documents_exit_codes() {
    let out = formwork(&["--help"]);
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("inspect") && s.contains("3  invalid input"),
        "{s}"
    );
    let out = formwork(&["inspect", "--help"]);
    let s = String::from_utf8_lossy(&out.stdout);
    for flag in ["--units", "--size", "--open-top", "--json", "[MODEL]"] {
        assert!(s.contains(flag), "{flag} in {s}");
    }
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = formwork(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.trim_end().lines().count(),
        1,
        "one JSON object: {text}"
    );
    serde_json::from_str(&text).unwrap()
}

#[test]
fn default_model_runs_without_arguments() {
    let v = json(&["inspect", "--json"]);
    assert_eq!(v["closed"], true);
    assert_eq!(v["genus"], 0);
    let diag = v["diag_m"].as_f64().unwrap();
    assert!((0.3..0.7).contains(&diag), "{diag}");
    assert!(v["working"]["hausdorff_m"].as_f64().unwrap() < 0.005 * diag);
}

#[test]
fn resolution_and_edge_flags_set_the_working_mesh() {
    let coarse = json(&["inspect", "--json", "--resolution", "800"]);
    let n = coarse["working"]["vertices"].as_u64().unwrap();
    assert!((600..1000).contains(&n), "{n}");
    let by_edge = json(&["inspect", "--json", "--edge", "0.03"]);
    assert!((by_edge["working"]["target_edge_m"].as_f64().unwrap() - 0.03).abs() < 1e-12);
    let out = formwork(&["inspect", "--resolution", "3"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resolution"));
    assert_eq!(
        formwork(&["inspect", "--resolution", "900", "--edge", "0.1"])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn s_in_millimetres_prints_its_figures() {
    let Some(dir) = meshes() else { return };
    let s = dir.join("S.stl");
    let v = json(&["inspect", s.to_str().unwrap(), "--units", "mm", "--json"]);
    for key in [
        "vertices",
        "faces",
        "boundary_loops",
        "components",
        "genus",
        "closed",
        "volume_m3",
        "centroid_m",
        "bbox_m",
        "diag_m",
        "mean_edge_m",
    ] {
        assert!(!v[key].is_null(), "{key} missing in {v}");
    }
    assert_eq!(v["vertices"], 196);
    assert_eq!(v["genus"], 0);
    let w = &v["working"];
    assert_eq!(w["closed"], true);
    assert_eq!(w["genus"], 0);
    let n = w["vertices"].as_u64().unwrap();
    assert!(
        (2400..3600).contains(&n),
        "about 3000 working vertices: {n}"
    );
    let diag = v["diag_m"].as_f64().unwrap();
    assert!(w["hausdorff_m"].as_f64().unwrap() < 0.005 * diag);
    assert!(w["min_angle_deg"].as_f64().unwrap() > 25.0);
    let h = v["bbox_m"][1][1].as_f64().unwrap() - v["bbox_m"][0][1].as_f64().unwrap();
    assert!((h - 0.5).abs() < 0.01, "500 mm tall: {h}");
}

#[test]
fn mushroom_with_open_top_reports_its_opening() {
    let Some(dir) = meshes() else { return };
    let m = dir.join("mushroom.off");
    let out = formwork(&["inspect", m.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--open-top"));
    let v = json(&["inspect", m.to_str().unwrap(), "--open-top", "--json"]);
    assert_eq!(v["boundary_loops"], 1);
    assert_eq!(v["intake"]["pour_openings"].as_array().unwrap().len(), 1);
}

#[test]
fn broken_pipe_is_not_an_error() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(["inspect"])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
}
