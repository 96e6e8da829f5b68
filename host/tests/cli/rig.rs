//! `formwork rig layout` and the plan checks of `formwork rig apply`, run as the real
//! binary (no bus needed: both finish before any port is opened).

use std::process::Command;

use formwork::rig::description::{DeviceKind, RigDescription};
use formwork::rig::fixtures::ring_plan;

fn formwork(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(args)
        .output()
        .unwrap()
}

/// `formwork rig layout DIR/plan.json --write DIR/rig.toml` for `plan`: both paths
/// and the output.
fn layout_of(
    plan: &formwork::rig::plan::RigPlan,
    dir: &std::path::Path,
) -> (std::path::PathBuf, std::path::PathBuf, std::process::Output) {
    let (plan_path, rig_path) = (dir.join("plan.json"), dir.join("rig.toml"));
    plan.save(&plan_path).unwrap();
    let out = formwork(&[
        "rig",
        "layout",
        plan_path.to_str().unwrap(),
        "--write",
        rig_path.to_str().unwrap(),
    ]);
    (plan_path, rig_path, out)
}

#[test]
fn layout_prints_mounts_and_writes_a_rig_that_validates() {
    let dir = tempfile::tempdir().unwrap();
    let (plan_path, rig_path, out) = layout_of(&ring_plan(2), dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("2 winches") && text.contains("W2"), "{text}");
    assert!(text.contains("-400.0"), "W2's x in mm: {text}");
    let rig = RigDescription::load(&rig_path).unwrap();
    assert_eq!(rig.devices.len(), 2);
    assert_eq!(rig.devices[1].kind, DeviceKind::Winch);
    // At the anchor, to the 0.1 mm a mount is written with.
    let anchor = ring_plan(2).strings[1].anchor_m;
    assert!(
        (0..3).all(|k| (rig.devices[1].mount_m[k] - anchor[k]).abs() <= 0.5e-4),
        "{:?} vs {anchor:?}",
        rig.devices[1].mount_m
    );
    assert!(formwork::rig::validate::validate(&ring_plan(2), &rig).is_ok());

    let out = formwork(&["--json", "rig", "layout", plan_path.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["devices"].as_array().unwrap().len(), 2);
}

#[test]
fn apply_refuses_a_tampered_plan_and_a_plan_the_rig_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let plan_path = dir.path().join("plan.json");
    ring_plan(2).save(&plan_path).unwrap();
    let rig_path = dir.path().join("rig.toml");
    let mut rig = formwork::rig::layout::layout(&ring_plan(2), &Default::default());
    rig.devices[1].tension_rating_n = 20.0;
    rig.devices[0].travel_m = 0.25;
    rig.save(&rig_path).unwrap();
    // The port does not exist: refusal must come before any attempt to open it.
    let apply = |p: &std::path::Path| {
        formwork(&[
            "rig",
            "apply",
            p.to_str().unwrap(),
            "--rig",
            rig_path.to_str().unwrap(),
            "--port",
            "/nonexistent/tty",
        ])
    };
    let out = apply(&plan_path);
    assert_eq!(out.status.code(), Some(6));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("formwork: rig apply:"), "{err}");
    assert!(
        err.contains("device W1: length 0.3000 m is outside its travel"),
        "{err}"
    );
    assert!(
        err.contains("device W2: expected 25.0 N is not below its rating 20.0 N"),
        "{err}"
    );

    let text = std::fs::read_to_string(&plan_path).unwrap();
    let tampered = dir.path().join("tampered.json");
    let edited = text.replacen(
        "\"unloaded_length_m\": 0.3,",
        "\"unloaded_length_m\": 0.35,",
        1,
    );
    assert_ne!(edited, text, "the edit must hit");
    std::fs::write(&tampered, edited).unwrap();
    let out = apply(&tampered);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("checksum mismatch"));
}

#[test]
fn layout_of_a_plan_without_strings_or_planes_says_there_is_nothing_to_set() {
    let dir = tempfile::tempdir().unwrap();
    let (_, rig_path, out) = layout_of(&ring_plan(0), dir.path());
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("formwork: rig layout: ") && err.contains("nothing for a rig to set"),
        "{err}"
    );
    assert!(!rig_path.exists(), "no rig.toml written");
}
