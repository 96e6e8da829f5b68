//! End to end through the command line: a plan → `formwork rig layout --write` →
//! `hil_sim` on the written rig → `formwork rig apply` → `formwork rig status` shows
//! every device Holding at its planned length.
//!
//! The plan is built from the plan types (a 4-string ring plus one plane): `formwork
//! plan` is not on main yet; once it is, its plan.json of the default model replaces
//! this one.

use formwork::rig::description::RigDescription;
use formwork::rig::fixtures::{ring_plan, with_plane};
use formwork_tests::{formwork, HilSim};

#[test]
fn layout_then_apply_then_status_on_the_simulated_rig() {
    let dir = tempfile::tempdir().unwrap();
    let plan = with_plane(ring_plan(4));
    let plan_path = dir.path().join("plan.json");
    plan.save(&plan_path).unwrap();
    let rig_path = dir.path().join("rig.toml");
    let p = plan_path.to_str().unwrap();
    let r = rig_path.to_str().unwrap();

    let out = formwork(&["rig", "layout", p, "--write", r]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("4 winches, 1 actuators"), "{table}");

    // The workshop edits the starting description to its hardware; here: fast axes.
    let mut rig = RigDescription::load(&rig_path).unwrap();
    rig.motion.max_velocity_m_s = 0.5;
    rig.motion.max_accel_m_s2 = 2.0;
    rig.motion.homing_velocity_m_s = 0.1;
    rig.save(&rig_path).unwrap();

    let sim = HilSim::start(dir.path(), &rig_path, Some(&plan_path), &[]);
    let out = formwork(&["rig", "apply", p, "--rig", r, "--port", &sim.port]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(text.matches(" ok").count(), 5, "{text}");

    let out = formwork(&[
        "--json", "rig", "status", "--rig", r, "--port", &sim.port, "--plan", p,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let devices = v["devices"].as_array().unwrap();
    assert_eq!(devices.len(), 5);
    for d in devices {
        assert_eq!(d["status"]["state"], "Holding", "{d}");
        let planned = d["planned_m"].as_f64().unwrap();
        let measured = d["status"]["measured_length_m"].as_f64().unwrap();
        assert!(
            (measured - planned).abs() <= rig.motion.verify_tolerance_m,
            "{}: {measured} m, planned {planned} m",
            d["device"]
        );
        assert_eq!(d["plan_id"], format!("{:#010x}", plan.plan_id()));
    }
    assert_eq!(devices[4]["support"], "P1");
}
