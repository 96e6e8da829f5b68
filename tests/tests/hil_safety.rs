//! HIL safety: the firmware stops by itself when the host dies mid-move, and a plan
//! the rig cannot execute moves nothing.

use std::time::Duration;

use formwork_tests::{is_state, Hil, Outcome};

/// A 4-winch ring with moves of several seconds and watchdog `watchdog_s`.
fn slow_ring(watchdog_s: f64) -> Hil {
    Hil::ring(
        4,
        |rig| {
            rig.motion.max_velocity_m_s = 0.05;
            rig.motion.watchdog_s = watchdog_s;
        },
        &[],
    )
}

#[test]
fn killing_the_host_mid_move_stops_the_firmware_within_its_watchdog() {
    let hil = slow_ring(0.3);
    let mut host = hil.apply_until_moving(4);
    host.kill().unwrap();
    host.wait().unwrap();

    let watchdog = hil.rig.motion.watchdog_s;
    for unit in 1..=4u8 {
        let fault = hil
            .sim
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
        let rest = hil
            .sim
            .wait_event(Duration::from_secs(5), |e| {
                e["event"] == "at_rest" && e["unit"] == unit
            })
            .expect("at rest after the stop");
        let stop = rest["t_s"].as_f64().unwrap() - fault["t_s"].as_f64().unwrap();
        let deadline = hil.rig.motion.max_velocity_m_s / hil.rig.motion.stop_decel_m_s2 + 0.002;
        assert!(
            stop <= deadline,
            "unit {unit}: {stop} s to rest, deadline {deadline} s"
        );
    }
}

#[test]
fn a_plan_the_rig_cannot_execute_moves_nothing() {
    let hil = Hil::ring(
        4,
        |rig| {
            rig.devices[2].travel_m = 0.35; // S3 needs 0.38 m
            rig.devices[3].serves = Some("S9".into());
        },
        &[],
    );
    let lengths = |o: &Outcome| -> Vec<f64> {
        o.devices()
            .iter()
            .map(|d| d["status"]["measured_length_m"].as_f64().unwrap())
            .collect()
    };
    let before = hil.run("status", &[]);
    assert_eq!(before.devices().len(), 4, "{}", before.stderr);
    let applied = hil.apply();
    let stderr = &applied.stderr;
    assert_eq!(applied.code, Some(6), "{stderr}");
    assert!(stderr.contains("nothing moved"), "{stderr}");
    assert!(
        stderr.contains("device W3: length 0.3800 m is outside its travel"),
        "{stderr}"
    );
    assert!(stderr.contains("string S4 has no device"), "{stderr}");
    assert!(stderr.contains("device W4 serves \"S9\""), "{stderr}");
    let after = hil.run("status", &[]);
    assert_eq!(lengths(&before), lengths(&after));
    for d in after.devices() {
        assert_eq!(d["status"]["state"], "NeedsHoming", "never homed: {d}");
    }
    let moved = hil
        .sim
        .events()
        .into_iter()
        .filter(|e| e["event"] == "state" && e["to"] != "NeedsHoming")
        .count();
    assert_eq!(moved, 0, "no device left NeedsHoming");
}

/// Every device went from Moving to Holding — a commanded stop, not a fault.
fn assert_stopped_not_faulted(hil: &Hil) {
    for unit in 1..=4u8 {
        let held = hil
            .sim
            .wait_event(Duration::from_secs(5), |e| is_state(e, unit, "Holding"))
            .unwrap_or_else(|| panic!("unit {unit} did not stop"));
        assert_eq!(
            held["from"], "Moving",
            "unit {unit} stopped mid-move: {held}"
        );
    }
    let faults = hil
        .sim
        .events()
        .into_iter()
        .filter(|e| e["to"] == "Fault")
        .count();
    assert_eq!(faults, 0, "a commanded stop latches no fault");
}

#[test]
fn interrupting_apply_stops_every_device_before_it_exits() {
    let hil = slow_ring(5.0); // the stop, not the watchdog, must halt them
    let host = hil.apply_until_moving(4);
    formwork_tests::signal(host.id(), "INT");
    let out = host.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(7), "{stderr}");
    assert!(
        stderr.contains("interrupted; every device stopped"),
        "{stderr}"
    );
    assert_stopped_not_faulted(&hil);
}

#[test]
fn rig_stop_halts_devices_a_dead_host_left_moving() {
    let hil = slow_ring(5.0);
    let mut host = hil.apply_until_moving(4);
    host.kill().unwrap();
    host.wait().unwrap();
    let stopped = hil.run("stop", &[]);
    stopped.ok();
    assert_eq!(stopped.devices().len(), 4);
    for d in stopped.devices() {
        assert!(d["failure"].is_null(), "{d}");
        assert_eq!(d["status"]["state"], "Holding", "{d}");
    }
    assert_stopped_not_faulted(&hil);
}
