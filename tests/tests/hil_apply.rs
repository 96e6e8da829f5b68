//! HIL: a 4-winch plan applied through the real `formwork rig apply` to the real
//! firmware in `hil_sim`, verified by the client and by `rig status`.

use formwork_tests::{fast_rig, formwork, ring_plan, HilSim};

#[test]
fn four_winch_plan_is_applied_and_verified() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let rig = fast_rig(&plan);
    let (plan_path, rig_path) = (dir.path().join("plan.json"), dir.path().join("rig.toml"));
    plan.save(&plan_path).unwrap();
    rig.save(&rig_path).unwrap();
    let sim = HilSim::start(dir.path(), &rig_path, Some(&plan_path), &[]);

    let out = formwork(&[
        "rig",
        "apply",
        plan_path.to_str().unwrap(),
        "--rig",
        rig_path.to_str().unwrap(),
        "--port",
        &sim.port,
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "apply failed: {stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["plan_id"], format!("{:#010x}", plan.plan_id()));
    let devices = report["devices"].as_array().unwrap();
    assert_eq!(devices.len(), 4);
    for (d, s) in devices.iter().zip(&plan.strings) {
        assert!(d["failure"].is_null(), "{d}");
        assert_eq!(d["support"], s.id.as_str());
        assert_eq!(d["status"]["state"], "Holding");
        let err = d["error_m"].as_f64().unwrap();
        assert!(
            err.abs() <= rig.motion.verify_tolerance_m,
            "{} off by {err} m",
            s.id
        );
    }

    let out = formwork(&[
        "rig",
        "status",
        "--rig",
        rig_path.to_str().unwrap(),
        "--port",
        &sim.port,
        "--plan",
        plan_path.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let status: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (d, s) in status["devices"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&plan.strings)
    {
        assert_eq!(d["status"]["state"], "Holding", "{d}");
        assert_eq!(d["plan_id"], format!("{:#010x}", plan.plan_id()));
        let measured = d["status"]["measured_length_m"].as_f64().unwrap();
        assert!((measured - s.unloaded_length_m).abs() <= rig.motion.verify_tolerance_m);
    }
    assert!(
        sim.terminate().success(),
        "hil_sim exits cleanly on SIGTERM"
    );
}
