//! HIL under faults: a noisy bus, a reboot mid-move and an over-tension, each with
//! `hil_sim` as a process and the real `formwork rig apply`.

use formwork_tests::{Hil, Outcome};

#[test]
fn plan_completes_with_corrupted_bytes_and_dropped_replies() {
    // Every lost reply costs a timeout: give the watchdog room for a few in a row.
    let hil = Hil::ring(
        4,
        |rig| rig.motion.watchdog_s = 2.0,
        &[
            "--corrupt-rate",
            "0.01",
            "--drop-rate",
            "0.05",
            "--seed",
            "11",
        ],
    );
    // Without RUST_LOG: tokio-modbus's warning about each mangled frame stays quiet,
    // the client's retries speak for it.
    let applied: Outcome = hil
        .command("apply", &[hil.plan_arg(), "--json"])
        .env_remove("RUST_LOG")
        .output()
        .unwrap()
        .into();
    let report = applied.ok();
    assert_eq!(applied.devices().len(), 4);
    hil.assert_holding(&applied);
    for noise in ["after dropping", "Failed to decode"] {
        assert!(!applied.stderr.contains(noise), "{}", applied.stderr);
    }
    let bus = &report["bus"];
    let retries = bus["attempts"].as_u64().unwrap() - bus["requests"].as_u64().unwrap();
    assert!(retries > 0, "the faults must have cost retries: {bus}");
    assert!(
        hil.sim
            .events()
            .iter()
            .any(|e| e["event"] == "reply_dropped"),
        "the simulator dropped replies"
    );
}

#[test]
fn reboot_mid_move_is_detected_and_recovered() {
    // Slow enough that the reboot at 0.2 s into the move is mid-move.
    let hil = Hil::ring(
        4,
        |rig| rig.motion.max_velocity_m_s = 0.2,
        &["--reboot", "3@move+0.2"],
    );
    let applied = hil.apply();
    applied.ok();
    let devices = applied.devices();
    assert_eq!(devices.len(), 4);
    assert_eq!(devices[2]["recoveries"], 1, "{:#}", devices[2]);
    hil.assert_holding(&applied);
    let events = hil.sim.events();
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
    let hil = Hil::ring(
        4,
        |rig| rig.motion.max_velocity_m_s = 0.2,
        &["--tension-spike", "2@move+0.1"],
    );
    let applied = hil.apply();
    let stderr = &applied.stderr;
    assert_eq!(
        applied.code,
        Some(7),
        "a fault during the operation: {stderr}"
    );
    assert!(
        stderr.contains("W2") && stderr.contains("OverTension"),
        "the host names the device and the fault: {stderr}"
    );
    let devices = applied.devices();
    assert_eq!(devices.len(), 4);
    assert_eq!(devices[1]["status"]["state"], "Fault");
    assert_eq!(devices[1]["status"]["fault"], "OverTension");
    for i in [0, 2, 3] {
        hil.assert_device_holds(&devices[i]);
    }
    let fault = hil
        .sim
        .events()
        .into_iter()
        .find(|e| e["event"] == "state" && e["to"] == "Fault")
        .expect("a fault event");
    assert_eq!(fault["unit"], 2);
    assert_eq!(fault["fault"], "OverTension");
    assert_cleared(&hil);
}

/// `rig clear` after the over-tension: W2's latched fault is cleared (the
/// spike is over), the others are left alone, and W2 is no longer in Fault.
fn assert_cleared(hil: &Hil) {
    let cleared = hil.run("clear", &[]);
    let rows = cleared.ok()["devices"].as_array().unwrap().clone();
    assert_eq!(rows.len(), 4);
    for (i, row) in rows.iter().enumerate() {
        let result = row["result"].as_str().unwrap();
        if i == 1 {
            assert!(result.starts_with("OverTension cleared"), "{row}");
        } else {
            assert!(result.starts_with("no fault"), "{row}");
        }
    }
    let after = hil.status();
    let w2 = &after.devices()[1];
    assert_ne!(w2["status"]["state"], "Fault", "{w2:#}");
}

/// A lost reply to ClearFault: the bus retries the write, the controller,
/// already cleared, accepts it again (ClearFault outside Fault does nothing),
/// and `rig clear` reports the fault cleared rather than a failure.
#[test]
fn a_lost_reply_to_clear_fault_still_reports_the_fault_cleared() {
    let hil = Hil::ring(
        4,
        |rig| rig.motion.max_velocity_m_s = 0.2,
        &["--tension-spike", "2@move+0.1", "--drop-command-reply", "3"],
    );
    assert_eq!(hil.apply().code, Some(7));
    assert_cleared(&hil);
    assert!(
        hil.sim
            .events()
            .iter()
            .any(|e| e["event"] == "reply_dropped" && e["unit"] == 2),
        "the reply to W2's ClearFault was lost"
    );
}
