//! HIL under faults: a noisy bus, a reboot mid-move and an over-tension, each with
//! `hil_sim` as a process and the real `formwork rig apply`.

use formwork_tests::{apply_json, fast_rig, ring_plan, save_fixture, HilSim};

#[test]
fn plan_completes_with_corrupted_bytes_and_dropped_replies() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    // Every lost reply costs a timeout: give the watchdog room for a few in a row.
    rig.motion.watchdog_s = 2.0;
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(
        dir.path(),
        &rig_path,
        Some(&plan_path),
        &[
            "--corrupt-rate",
            "0.01",
            "--drop-rate",
            "0.05",
            "--seed",
            "11",
        ],
    );
    let (code, report, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(0), "{stderr}\n{report:#}");
    for (d, s) in report["devices"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&plan.strings)
    {
        assert!(d["failure"].is_null(), "{d}");
        let err = d["error_m"].as_f64().unwrap();
        assert!(
            err.abs() <= rig.motion.verify_tolerance_m,
            "{}: {err}",
            s.id
        );
    }
    let bus = &report["bus"];
    let retries = bus["attempts"].as_u64().unwrap() - bus["requests"].as_u64().unwrap();
    assert!(retries > 0, "the faults must have cost retries: {bus}");
    assert!(
        sim.events().iter().any(|e| e["event"] == "reply_dropped"),
        "the simulator dropped replies"
    );
}

#[test]
fn reboot_mid_move_is_detected_and_recovered() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    // Slow enough that the reboot at 0.2 s into the move is mid-move.
    rig.motion.max_velocity_m_s = 0.2;
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(
        dir.path(),
        &rig_path,
        Some(&plan_path),
        &["--reboot", "3@move+0.2"],
    );
    let (code, report, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(0), "{stderr}\n{report:#}");
    let devices = report["devices"].as_array().unwrap();
    assert_eq!(devices[2]["recoveries"], 1, "{:#}", devices[2]);
    for d in devices {
        assert!(d["failure"].is_null(), "{d}");
        assert_eq!(d["status"]["state"], "Holding");
        assert!(d["error_m"].as_f64().unwrap().abs() <= rig.motion.verify_tolerance_m);
    }
    let events = sim.events();
    let reboot = events
        .iter()
        .find(|e| e["event"] == "reboot_injected")
        .expect("the reboot happened");
    assert_eq!(reboot["unit"], 3);
    let moving_before = events.iter().any(|e| {
        e["event"] == "state"
            && e["unit"] == 3
            && e["to"] == "Moving"
            && e["t_s"].as_f64() < reboot["t_s"].as_f64()
    });
    assert!(moving_before, "unit 3 was moving when it rebooted");
    assert_eq!(devices[2]["status"]["boot_count"], 2);
}

#[test]
fn over_tension_faults_one_winch_the_host_reports_it_and_the_others_hold() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let mut rig = fast_rig(&plan);
    rig.motion.max_velocity_m_s = 0.2;
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(
        dir.path(),
        &rig_path,
        Some(&plan_path),
        &["--tension-spike", "2@move+0.1"],
    );
    let (code, report, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(7), "a fault during the operation: {stderr}");
    assert!(
        stderr.contains("W2") && stderr.contains("OverTension"),
        "the host names the device and the fault: {stderr}"
    );
    let devices = report["devices"].as_array().unwrap();
    assert_eq!(devices[1]["status"]["state"], "Fault");
    assert_eq!(devices[1]["status"]["fault"], "OverTension");
    for i in [0, 2, 3] {
        let d = &devices[i];
        assert!(d["failure"].is_null(), "{d}");
        assert_eq!(d["status"]["state"], "Holding", "{d}");
        assert!(d["error_m"].as_f64().unwrap().abs() <= rig.motion.verify_tolerance_m);
    }
    let fault = sim
        .events()
        .into_iter()
        .find(|e| e["event"] == "state" && e["to"] == "Fault")
        .expect("a fault event");
    assert_eq!(fault["unit"], 2);
    assert_eq!(fault["fault"], "OverTension");
}
