//! `formwork simulate` end to end: the real binary on scene files.

use std::path::Path;
use std::process::{Command, Output};

const SQUARE: &str = r#"
[mesh]
primitive = "grid_square"
size_m = 1.0
n = 16

[material]
e_warp_pa = 1e9
nu_warp_weft = 0.3
thickness_m = 1e-3

[load]
kind = "uniform"
pressure_pa = 1000

[fixed]
boundary = true
"#;

const CUP: &str = r#"
[mesh]
primitive = "cylinder"
radius_m = 0.042
height_m = 0.21
segments = 32
rings = 16
warp = [0, 0, 1]

[material]
preset = "cotton"

[load]
kind = "hydrostatic"
density_kg_m3 = 1130
up = [0, 0, 1]

[fixed]
top_within_m = 0.0

[[string]]
anchor_m = [0.0, 0.0, 0.0]
vertex = 0
rest_length_m = 0.2
ea_n = 500
"#;

fn simulate(dir: &Path, scene: &str, extra: &[&str]) -> (Output, serde_json::Value) {
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .arg("--json")
        .arg("simulate")
        .arg(&path)
        .args(extra)
        .output()
        .unwrap();
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out, json)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn square_scene_converges_and_writes_the_deformed_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let (o, j) = simulate(dir.path(), SQUARE, &["--out", out_dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(j["converged"], true);
    assert_eq!(j["membrane_model"], "stvk");
    assert!(j["residual_rel"].as_f64().unwrap() <= 1e-8);
    // The suspension takes the whole pressure force p·A (A = 1 m²).
    let rz = j["reaction_n"][2].as_f64().unwrap();
    assert!((rz + 1000.0).abs() < 1e-6 * 1000.0, "reaction {rz}");
    let w = j["center_displacement_m"].as_f64().unwrap();
    assert!((w - 0.0286).abs() < 0.001, "centre deflection {w}");
    assert!(j["fluid_weight_n"].is_null());
    let ply = std::fs::read_to_string(out_dir.join("deformed.ply")).unwrap();
    assert!(
        ply.starts_with("ply\n")
            && ply.contains("property double ux")
            && ply.contains("property double lambda2")
    );
    assert_eq!(ply.lines().filter(|l| l.starts_with("3 ")).count(), 512);
}

#[test]
fn hydrostatic_scene_reports_the_fluid_weight_as_reaction() {
    let dir = tempfile::tempdir().unwrap();
    let (o, j) = simulate(dir.path(), CUP, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(j["converged"], true);
    let weight = j["fluid_weight_n"].as_f64().unwrap();
    let rz = j["reaction_n"][2].as_f64().unwrap();
    // The string hangs from the bottom centre down to z = 0: slack, no force.
    assert!(
        (rz - weight).abs() <= 1e-6 * weight,
        "reaction {rz} vs ρgV {weight}"
    );
    assert!(j["max_displacement_m"].as_f64().unwrap() > 0.0);
}

/// `[membrane] model` picks the law. The clamped square is taut except for
/// small wrinkled patches at its corners, so both agree closely.
#[test]
fn the_membrane_model_is_a_scene_key() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = Vec::new();
    for model in ["stvk", "tension_field"] {
        let scene = format!("{SQUARE}\n[membrane]\nmodel = \"{model}\"\n");
        let (o, j) = simulate(dir.path(), &scene, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(j["membrane_model"], model);
        assert!(j["residual_rel"].as_f64().unwrap() <= 1e-8);
        w.push(j["center_displacement_m"].as_f64().unwrap());
        let loose = j["not_taut_area_fraction"].as_f64().unwrap();
        assert!(loose > 0.0 && loose < 0.1, "{model}: {loose}");
    }
    assert!((w[0] - w[1]).abs() < 1e-3 * w[0], "{w:?}");
    let (o, _) = simulate(
        dir.path(),
        &format!("{SQUARE}\n[membrane]\nmodel = \"neo_hookean\"\n"),
        &[],
    );
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr(&o).contains("neo_hookean"), "{}", stderr(&o));
}

#[test]
fn bad_scenes_exit_3_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            SQUARE.replace(
                "e_warp_pa = 1e9\nnu_warp_weft = 0.3\nthickness_m = 1e-3",
                "preset = \"silk\"",
            ),
            "unknown material `silk`",
        ),
        (
            SQUARE.replace("thickness_m = 1e-3", "thickness_m = -1e-3"),
            "thickness_m",
        ),
        (
            SQUARE.replace("boundary = true", "vertices = []"),
            "rigid motion",
        ),
        (
            SQUARE.replace("pressure_pa = 1000", "pressure_pa = nan"),
            "pressure_pa is not finite",
        ),
        (
            SQUARE.replace("kind = \"uniform\"", "kind = \"wind\""),
            "wind",
        ),
        (
            SQUARE.replace("boundary = true", "vertices = [0, 1, 5000]"),
            "5000",
        ),
        (SQUARE.replace("n = 16", "n = 16\ncolour = 3"), "colour"),
    ];
    for (scene, needle) in cases {
        let (o, j) = simulate(dir.path(), &scene, &[]);
        assert_eq!(o.status.code(), Some(3), "{needle}: {}", stderr(&o));
        assert!(j.is_null(), "nothing on stdout for a rejected scene");
        let e = stderr(&o);
        assert!(
            e.starts_with("formwork: ") && e.contains(needle),
            "expected `{needle}` in: {e}"
        );
    }
    let missing = Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(["simulate", "/nonexistent/scene.toml"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(1), "{}", stderr(&missing));
}

#[test]
fn a_solve_that_does_not_converge_exits_4_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let (o, j) = simulate(
        dir.path(),
        SQUARE,
        &["--max-iterations", "1", "--out", out_dir.to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert_eq!(j["converged"], false);
    assert!(j["residual_rel"].as_f64().unwrap() > 1e-8);
    assert!(stderr(&o).contains("not converged"));
    assert!(!out_dir.join("deformed.ply").exists());
}

/// `[membrane] bending_n_m` and `--bending` add fabric bending; on the
/// pressurized square (Eh = 1e6 N/m, D ≈ 0.09 N·m) it barely changes the
/// membrane's deflection, so the membrane closed forms keep holding.
#[test]
fn bending_is_a_scene_key_and_a_flag() {
    let dir = tempfile::tempdir().unwrap();
    let (o, plain) = simulate(dir.path(), SQUARE, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(plain["bending_n_m"].is_null());
    assert_eq!(plain["bending_energy_j"], 0.0);
    let w0 = plain["center_displacement_m"].as_f64().unwrap();
    let keyed = format!("{SQUARE}\n[membrane]\nbending_n_m = 0.05\n");
    let plate = 1e9 * 1e-9 / (12.0 * (1.0 - 0.09));
    for (scene, extra, d) in [
        (keyed.as_str(), &[][..], Some(0.05)),
        (SQUARE, &["--bending", "on"][..], Some(plate)),
        (keyed.as_str(), &["--bending", "off"][..], None),
    ] {
        let (o, j) = simulate(dir.path(), scene, extra);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(j["residual_rel"].as_f64().unwrap() <= 1e-8);
        match d {
            Some(d) => {
                let got = j["bending_n_m"].as_f64().unwrap();
                assert!((got / d - 1.0).abs() < 1e-12, "{extra:?}: D {got} vs {d}");
                assert!(j["bending_energy_j"].as_f64().unwrap() > 0.0);
                let w = j["center_displacement_m"].as_f64().unwrap();
                assert!((w - w0).abs() < 1e-3 * w0, "{extra:?}: {w} vs {w0}");
            }
            None => assert!(j["bending_n_m"].is_null()),
        }
    }
    let (o, _) = simulate(
        dir.path(),
        &format!("{SQUARE}\n[membrane]\nbending_n_m = -1.0\n"),
        &[],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("bending"), "{}", stderr(&o));
    let (o, _) = simulate(dir.path(), SQUARE, &["--bending", "stiff"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
