//! `formwork rig layout` and the plan checks of `formwork rig apply`, run as the real
//! binary (no bus needed: both finish before any port is opened).

use std::process::Command;

use formwork::rig::description::{DeviceKind, RigDescription};
use formwork::rig::plan::{
    Attachment, Fill, ModelInfo, PlanUnits, RigFrame, RigPlan, StringSupport, Suspension,
    FILL_FRACTIONS, PLAN_SCHEMA_VERSION,
};

fn plan() -> RigPlan {
    let string = |i: usize| StringSupport {
        id: format!("S{}", i + 1),
        anchor_m: [0.3 * i as f64, 0.0, 0.5],
        attachment: Attachment {
            panel: 0,
            panel_point_m: [0.1, 0.1],
            point_m: [0.1 * i as f64, 0.0, -0.2],
        },
        unloaded_length_m: 0.5 + 0.1 * i as f64,
        tension_full_n: 30.0,
        tension_by_fill_n: FILL_FRACTIONS.map(|f| 30.0 * f),
    };
    RigPlan {
        schema_version: PLAN_SCHEMA_VERSION,
        checksum: String::new(),
        model: ModelInfo {
            name: "two".into(),
            source_units: "mm".into(),
        },
        units: PlanUnits::Si,
        frame: RigFrame {
            d: [0.0, 0.0, 1.0],
            x_axis: [1.0, 0.0, 0.0],
            origin_design_m: [0.0, 0.0, 0.0],
            base_z_m: -1.0,
        },
        suspension: Suspension {
            points_m: vec![[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.0, 0.2, 0.0]],
            polygon_m: vec![[0.0, 0.0], [0.2, 0.0], [0.0, 0.2]],
        },
        fill: Fill {
            level_m: 0.0,
            volume_m3: 0.01,
            density_kg_m3: 1500.0,
            mass_kg: 15.0,
        },
        strings: vec![string(0), string(1)],
        planes: vec![],
        cables: vec![],
    }
}

fn formwork(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_formwork"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn layout_prints_mounts_and_writes_a_rig_that_validates() {
    let dir = tempfile::tempdir().unwrap();
    let plan_path = dir.path().join("plan.json");
    plan().save(&plan_path).unwrap();
    let rig_path = dir.path().join("rig.toml");
    let out = formwork(&[
        "rig",
        "layout",
        plan_path.to_str().unwrap(),
        "--write",
        rig_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("2 winches") && text.contains("W2"), "{text}");
    assert!(text.contains("300.0"), "W2's x in mm: {text}");
    let rig = RigDescription::load(&rig_path).unwrap();
    assert_eq!(rig.devices.len(), 2);
    assert_eq!(rig.devices[1].kind, DeviceKind::Winch);
    assert_eq!(rig.devices[1].mount_m, [0.3, 0.0, 0.5]);
    assert!(formwork::rig::validate::validate(&plan().seal(), &rig).is_ok());

    let out = formwork(&["--json", "rig", "layout", plan_path.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["devices"].as_array().unwrap().len(), 2);
}

#[test]
fn apply_refuses_a_tampered_plan_and_a_plan_the_rig_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let plan_path = dir.path().join("plan.json");
    plan().save(&plan_path).unwrap();
    let rig_path = dir.path().join("rig.toml");
    let mut rig = formwork::rig::layout::layout(&plan().seal(), &Default::default());
    rig.devices[1].tension_rating_n = 20.0;
    rig.devices[0].travel_m = 0.4;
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
        err.contains("device W1: length 0.5000 m is outside its travel"),
        "{err}"
    );
    assert!(
        err.contains("device W2: expected 30.0 N is not below its rating 20.0 N"),
        "{err}"
    );

    let text = std::fs::read_to_string(&plan_path).unwrap();
    let tampered = dir.path().join("tampered.json");
    std::fs::write(&tampered, text.replacen("0.5", "0.55", 1)).unwrap();
    let out = apply(&tampered);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("checksum mismatch"));
}
