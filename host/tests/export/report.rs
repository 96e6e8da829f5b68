//! What a designer opens after `formwork plan`: the outputs land in a folder
//! named after the model (not the current directory's top level);
//! predicted.glb reads back through a third-party glTF reader (pygltflib) with
//! the written shape's counts and bounds; report.html loads in headless
//! Chromium without a script error, its 3-D canvas draws, and another
//! colouring picked by the URL hash draws other pixels.
//!
//! One small plan of the egg is shared by the tests.

use crate::support::export::{chromium, egg, missing, python_with};
use formwork::rig::plan::RigPlan;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The shared run: its working directory (kept alive) and the plan's output.
struct Run {
    dir: tempfile::TempDir,
    out: Output,
}

/// `formwork plan egg.obj` on a small budget, run in a fresh directory
/// without `--out`.
fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let model = egg(dir.path());
        let out = Command::new(env!("CARGO_BIN_EXE_formwork"))
            .current_dir(dir.path())
            .arg("--json")
            .arg("plan")
            .arg(model.file_name().unwrap())
            .args(["--panels", "4", "--iterations", "3", "--resolution", "300"])
            .args(["--no-supports", "--starts", "1", "--pour-steps", "0"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        Run { dir, out }
    })
}

/// The folder the shared run wrote into.
fn out_dir() -> PathBuf {
    run().dir.path().join("egg")
}

#[test]
fn default_out_is_a_folder_named_after_the_model() {
    let run = run();
    let mut top: Vec<String> = std::fs::read_dir(run.dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    top.sort();
    assert_eq!(top, ["egg", "egg.obj"], "nothing else at the top level");
    let v: serde_json::Value = serde_json::from_slice(&run.out.stdout).unwrap();
    for f in v["files"].as_array().unwrap() {
        let f = Path::new(f.as_str().unwrap());
        assert_eq!(f.parent(), Some(Path::new("./egg")), "{f:?}");
        assert!(run.dir.path().join(f).is_file(), "{f:?}");
    }
    assert!(out_dir().join("predicted.glb").is_file());
}

/// The v lines and f lines of an OBJ file.
fn obj_counts_and_points(path: &Path) -> (Vec<[f64; 3]>, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let points = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [c[0], c[1], c[2]]
        })
        .collect();
    (points, text.lines().filter(|l| l.starts_with("f ")).count())
}

#[test]
fn glb_round_trips_through_pygltflib() {
    let out = out_dir();
    let Some(py) = python_with("pygltflib") else {
        return missing("python3 with pygltflib");
    };
    let check = Command::new(py)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf_check.py"))
        .arg(out.join("predicted.glb"))
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    assert_eq!(v["version"], "2.0");
    assert_eq!(v["scene_nodes"], serde_json::json!([0, 1]));
    let nodes = v["nodes"].as_array().unwrap();
    let names: Vec<&str> = nodes.iter().map(|n| n["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["target", "predicted"]);
    for n in nodes {
        assert_eq!(n["mode"], 4, "triangles");
        assert_eq!(n["unit_normals"], true);
        assert_eq!(n["colours_in_range"], true);
        assert_eq!(
            n["min"], n["accessor_min"],
            "declared bounds are the data's"
        );
        assert_eq!(n["max"], n["accessor_max"]);
        assert!(n["max_index"].as_u64().unwrap() < n["vertices"].as_u64().unwrap());
    }
    // The predicted node is predicted.obj: same counts, and its bounds are the
    // OBJ's in the plan's rig frame turned y-up, (x, z, −y).
    let (points, faces) = obj_counts_and_points(&out.join("predicted.obj"));
    let pred = &nodes[1];
    assert_eq!(pred["vertices"].as_u64().unwrap() as usize, points.len());
    assert_eq!(pred["triangles"].as_u64().unwrap() as usize, faces);
    let plan = RigPlan::load(&out.join("plan.json")).unwrap();
    let f = &plan.frame;
    let y = [
        f.d[1] * f.x_axis[2] - f.d[2] * f.x_axis[1],
        f.d[2] * f.x_axis[0] - f.d[0] * f.x_axis[2],
        f.d[0] * f.x_axis[1] - f.d[1] * f.x_axis[0],
    ];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let gltf: Vec<[f64; 3]> = points
        .iter()
        .map(|p| {
            let q = std::array::from_fn(|k| p[k] - f.origin_design_m[k]);
            [dot(q, f.x_axis), dot(q, f.d), -dot(q, y)]
        })
        .collect();
    for k in 0..3 {
        let lo = gltf.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
        let hi = gltf.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
        let (glo, ghi) = (
            pred["min"][k].as_f64().unwrap(),
            pred["max"][k].as_f64().unwrap(),
        );
        assert!(
            (glo - lo).abs() < 1e-6 && (ghi - hi).abs() < 1e-6,
            "axis {k}: glb {glo}..{ghi}, obj {lo}..{hi}"
        );
    }
    // y-up: the suspension (rig z = 0) is the top of the hanging shape.
    assert!(pred["max"][1].as_f64().unwrap().abs() < 0.02, "{pred}");
    // The target lies where the prediction does (within the deviation).
    let target = &nodes[0];
    for k in 0..3 {
        for b in ["min", "max"] {
            let (t, p) = (target[b][k].as_f64().unwrap(), pred[b][k].as_f64().unwrap());
            assert!((t - p).abs() < 0.05, "{b}[{k}]: target {t}, predicted {p}");
        }
    }
}

/// Headless Chromium with WebGL on SwiftShader (the CPU renderer).
fn chromium_cmd(chrome: &Path, profile: &Path) -> Command {
    let mut c = Command::new(chrome);
    c.args([
        "--headless",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--no-first-run",
        "--disable-background-networking",
        "--enable-logging=stderr",
        "--v=0",
        "--window-size=1000,800",
        "--virtual-time-budget=5000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

/// The RGB pixels of a PNG screenshot.
fn pixels(path: &Path) -> Vec<[u8; 3]> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let step = info.color_type.samples();
    buf[..info.buffer_size()]
        .chunks(step)
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}

#[test]
fn report_draws_in_chromium_and_the_colouring_changes_the_pixels() {
    let out = out_dir();
    let Some(chrome) = chromium() else {
        return missing("chromium");
    };
    let work = tempfile::tempdir().unwrap();
    let url = |hash: &str| format!("file://{}#{hash}", out.join("report.html").display());
    let dom = chromium_cmd(&chrome, &work.path().join("p0"))
        .arg("--dump-dom")
        .arg(url("colour=deviation"))
        .output()
        .unwrap();
    let html = String::from_utf8_lossy(&dom.stdout);
    let stderr = String::from_utf8_lossy(&dom.stderr);
    let console: Vec<&str> = stderr.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console messages: {console:?}");
    assert!(!html.contains("id=\"fw-errors\""), "script errors: {html}");
    if html.contains("data-viewer=\"no-webgl\"") {
        return missing("WebGL in headless chromium (SwiftShader)");
    }
    assert!(
        html.contains("data-viewer=\"drawn\"") && html.contains("data-colour=\"deviation\""),
        "the viewer did not draw: {}",
        &html[..html.len().min(600)]
    );
    let shot = |name: &str, hash: &str| {
        let path = work.path().join(name);
        let o = chromium_cmd(&chrome, &work.path().join(name.replace(".png", "")))
            .arg(format!("--screenshot={}", path.display()))
            .arg(url(hash))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(path.is_file(), "no screenshot: {stderr}");
        let console: Vec<&str> = stderr.lines().filter(|l| l.contains(":CONSOLE")).collect();
        assert!(
            console.is_empty(),
            "console messages at {hash}: {console:?}"
        );
        pixels(&path)
    };
    let empty = shot("empty.png", "show=");
    let deviation = shot("deviation.png", "colour=deviation");
    let wrinkle = shot("wrinkle.png", "colour=wrinkle");
    let differ = |a: &[[u8; 3]], b: &[[u8; 3]]| a.iter().zip(b).filter(|(p, q)| p != q).count();
    let drawn = differ(&empty, &deviation);
    let recoloured = differ(&deviation, &wrinkle);
    eprintln!(
        "{drawn} pixels drawn against the empty view, {recoloured} recoloured by #colour=wrinkle"
    );
    assert!(drawn > 20_000, "the canvas drew {drawn} pixels");
    assert!(
        recoloured > 2_000,
        "the colouring changed {recoloured} pixels"
    );
}
