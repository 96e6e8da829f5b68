//! Shared helpers of the export tests: the independent peers (Python ezdxf,
//! headless Chromium), the shared meshes, export_check.py, and a small curved model.
#![allow(dead_code)]

pub mod designs;

use formwork::mesh::primitives;
use formwork::mesh::write::{encode, Encoding};
use std::path::{Path, PathBuf};
use std::process::Command;

#[allow(unused_imports)]
pub use super::meshes::meshes;

/// `formwork plan MODEL --json --out OUT` on a small budget (4 panels, 3
/// iterations, about 300 working vertices, no supports) plus `extra`.
pub fn plan_small(model: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("plan")
        .arg(model)
        .args(["--json", "--out"])
        .arg(out)
        .args([
            "--panels",
            "4",
            "--iterations",
            "3",
            "--resolution",
            "300",
            "--no-supports",
        ])
        .args(extra)
        .output()
        .unwrap()
}

/// The vertices of an OBJ file that formwork wrote, m.
pub fn obj_vertices(path: &Path) -> Vec<nalgebra::Point3<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            nalgebra::Point3::new(c[0], c[1], c[2])
        })
        .collect()
}

/// The workspace root.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A peer is missing: SKIP on stderr, or fail under CI=true.
pub fn missing(peer: &str) {
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("{peer} is required when CI=true");
    }
    eprintln!("SKIP: {peer} not available");
}

/// A Python that can import `module`: the CI venv first, then python3.
pub fn python_with(module: &str) -> Option<PathBuf> {
    [
        workspace().join(".ci/venv/bin/python"),
        PathBuf::from("python3"),
    ]
    .into_iter()
    .find(|py| {
        Command::new(py)
            .args(["-c", &format!("import {module}")])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// A Python that can import ezdxf.
pub fn python_with_ezdxf() -> Option<PathBuf> {
    python_with("ezdxf")
}

/// A headless-capable Chromium on PATH.
pub fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser"]
        .into_iter()
        .map(PathBuf::from)
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

/// Runs export_check.py on a design and its exported folder, with the report
/// rendered by `chromium` when given; (passed, stdout and stderr).
pub fn peer_check(py: &Path, design: &Path, out: &Path, chromium: Option<&Path>) -> (bool, String) {
    let mut cmd = Command::new(py);
    cmd.arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export_check.py"))
        .arg(design)
        .arg(out);
    if let Some(c) = chromium {
        cmd.arg("--chromium").arg(c);
    }
    let check = cmd.output().unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );
    (check.status.success(), said)
}

/// A lopsided egg of 162 vertices about 0.22 × 0.2 × 0.24 m, written as OBJ into
/// `dir`: curved everywhere, and small enough for a `formwork plan` in seconds.
pub fn egg(dir: &Path) -> PathBuf {
    let mut mesh = primitives::icosphere(0.1, 2);
    for p in &mut mesh.positions {
        let s = if p.x > 0.0 { 1.0 + 2.0 * p.x } else { 1.0 };
        p.x *= s;
        p.z *= 1.2;
    }
    let path = dir.join("egg.obj");
    std::fs::write(&path, encode(&mesh, Encoding::Obj)).unwrap();
    path
}
