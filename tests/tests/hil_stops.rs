//! HIL: the firmware's own stops under injected hardware faults — e-stop and a
//! stalled motor — reported by the host as rig faults (exit 7).

use formwork_tests::{apply_json, fast_rig, ring_plan, save_fixture, HilSim};

fn faulted_with(report: &serde_json::Value, fault: &str) -> Vec<String> {
    report["devices"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["status"]["fault"] == fault)
        .map(|d| d["device"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn estop_mid_move_faults_every_device_and_the_host_reports_it() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    rig.motion.max_velocity_m_s = 0.2;
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(
        dir.path(),
        &rig_path,
        Some(&plan_path),
        &["--estop", "move+0.1"],
    );
    let (code, report, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(7), "{stderr}");
    assert_eq!(
        faulted_with(&report, "EStop"),
        ["W1", "W2", "W3", "W4"],
        "{report:#}"
    );
    assert!(stderr.contains("EStop"), "{stderr}");
}

#[test]
fn stalled_motor_faults_its_winch_only() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    rig.motion.max_velocity_m_s = 0.2;
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(
        dir.path(),
        &rig_path,
        Some(&plan_path),
        &["--stall", "3@move+0.1"],
    );
    let (code, report, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(7), "{stderr}");
    assert_eq!(faulted_with(&report, "Stall"), ["W3"], "{report:#}");
    let held = report["devices"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["status"]["state"] == "Holding" && d["failure"].is_null())
        .count();
    assert_eq!(held, 3, "the other winches reach their targets: {report:#}");
}
