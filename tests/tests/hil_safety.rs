//! HIL safety: the firmware stops by itself when the host dies mid-move, and a plan
//! the rig cannot execute moves nothing.

use std::process::Command;
use std::time::Duration;

use formwork_tests::{
    apply_json, bin, fast_rig, is_state, ring_plan, save_fixture, status_json, HilSim,
};

#[test]
fn killing_the_host_mid_move_stops_the_firmware_within_its_watchdog() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    rig.motion.max_velocity_m_s = 0.05; // moves of several seconds
    rig.motion.watchdog_s = 0.3;
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(dir.path(), &rig_path, Some(&plan_path), &[]);
    let mut host = Command::new(bin("formwork"))
        .args(["rig", "apply"])
        .arg(&plan_path)
        .arg("--rig")
        .arg(&rig_path)
        .args(["--port", &sim.port])
        .spawn()
        .unwrap();
    // Targets are written in unit order: once unit 4 moves, all do.
    let moving = sim.wait_event(Duration::from_secs(20), |e| is_state(e, 4, "Moving"));
    assert!(moving.is_some(), "the last winch started moving");
    host.kill().unwrap();
    host.wait().unwrap();

    let watchdog = rig.motion.watchdog_s;
    for unit in 1..=4u8 {
        let fault = sim
            .wait_event(Duration::from_secs(5), |e| is_state(e, unit, "Fault"))
            .unwrap_or_else(|| panic!("unit {unit} did not stop by itself"));
        assert_eq!(fault["fault"], "CommLoss", "{fault}");
        assert_eq!(fault["from"], "Moving", "unit {unit} was mid-move: {fault}");
        let silent = fault["t_s"].as_f64().unwrap() - fault["last_frame_s"].as_f64().unwrap();
        // Detected at the first poll after the timeout: within one control tick.
        assert!(
            silent >= watchdog && silent <= watchdog + 0.002,
            "unit {unit}: fault {silent} s after its last frame, watchdog {watchdog} s"
        );
        let rest = sim
            .wait_event(Duration::from_secs(5), |e| {
                e["event"] == "at_rest" && e["unit"] == unit
            })
            .expect("at rest after the stop");
        let stop = rest["t_s"].as_f64().unwrap() - fault["t_s"].as_f64().unwrap();
        let deadline = rig.motion.max_velocity_m_s / rig.motion.stop_decel_m_s2 + 0.002;
        assert!(
            stop <= deadline,
            "unit {unit}: {stop} s to rest, deadline {deadline} s"
        );
    }
}

#[test]
fn a_plan_the_rig_cannot_execute_moves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    rig.devices[2].travel_m = 0.35; // S3 needs 0.38 m
    rig.devices[3].serves = Some("S9".into());
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(dir.path(), &rig_path, Some(&plan_path), &[]);
    let lengths = |v: &serde_json::Value| -> Vec<f64> {
        v["devices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d["status"]["measured_length_m"].as_f64().unwrap())
            .collect()
    };
    let before = status_json(&rig_path, &sim.port);
    let (code, _, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(6), "{stderr}");
    assert!(stderr.contains("nothing moved"), "{stderr}");
    assert!(
        stderr.contains("device W3: length 0.3800 m is outside its travel"),
        "{stderr}"
    );
    assert!(stderr.contains("string S4 has no device"), "{stderr}");
    assert!(stderr.contains("device W4 serves \"S9\""), "{stderr}");
    let after = status_json(&rig_path, &sim.port);
    assert_eq!(lengths(&before), lengths(&after));
    for d in after["devices"].as_array().unwrap() {
        assert_eq!(d["status"]["state"], "NeedsHoming", "never homed: {d}");
    }
    let moved = sim
        .events()
        .into_iter()
        .filter(|e| e["event"] == "state" && e["to"] != "NeedsHoming")
        .count();
    assert_eq!(moved, 0, "no device left NeedsHoming");
}

/// Start `formwork rig apply` in the background and return once unit 4 moves.
fn apply_until_moving(
    sim: &HilSim,
    plan: &std::path::Path,
    rig: &std::path::Path,
) -> std::process::Child {
    let host = Command::new(bin("formwork"))
        .args(["rig", "apply"])
        .arg(plan)
        .arg("--rig")
        .arg(rig)
        .args(["--port", &sim.port])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let moving = sim.wait_event(Duration::from_secs(20), |e| is_state(e, 4, "Moving"));
    assert!(moving.is_some(), "the winches started moving");
    host
}

/// Every device went from Moving to Holding — a commanded stop, not a fault.
fn assert_stopped_not_faulted(sim: &HilSim) {
    for unit in 1..=4u8 {
        let held = sim
            .wait_event(Duration::from_secs(5), |e| is_state(e, unit, "Holding"))
            .unwrap_or_else(|| panic!("unit {unit} did not stop"));
        assert_eq!(
            held["from"], "Moving",
            "unit {unit} stopped mid-move: {held}"
        );
    }
    let faults = sim
        .events()
        .into_iter()
        .filter(|e| e["to"] == "Fault")
        .count();
    assert_eq!(faults, 0, "a commanded stop latches no fault");
}

#[test]
fn interrupting_apply_stops_every_device_before_it_exits() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    rig.motion.max_velocity_m_s = 0.05;
    rig.motion.watchdog_s = 5.0; // the stop, not the watchdog, must halt them
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(dir.path(), &rig_path, Some(&plan_path), &[]);
    let host = apply_until_moving(&sim, &plan_path, &rig_path);
    formwork_tests::signal(host.id(), "INT");
    let out = host.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(7), "{stderr}");
    assert!(
        stderr.contains("interrupted; every device stopped"),
        "{stderr}"
    );
    assert_stopped_not_faulted(&sim);
}

#[test]
fn rig_stop_halts_devices_a_dead_host_left_moving() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    rig.motion.max_velocity_m_s = 0.05;
    rig.motion.watchdog_s = 5.0;
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(dir.path(), &rig_path, Some(&plan_path), &[]);
    let mut host = apply_until_moving(&sim, &plan_path, &rig_path);
    host.kill().unwrap();
    host.wait().unwrap();
    let out = formwork_tests::formwork(&[
        "rig",
        "stop",
        "--rig",
        rig_path.to_str().unwrap(),
        "--port",
        &sim.port,
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for d in report["devices"].as_array().unwrap() {
        assert!(d["failure"].is_null(), "{d}");
        assert_eq!(d["status"]["state"], "Holding", "{d}");
    }
    assert_stopped_not_faulted(&sim);
}
