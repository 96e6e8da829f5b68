//! HIL: the firmware's own stops under injected hardware faults — e-stop and a
//! stalled motor — reported by the host as rig faults (exit 7).

use formwork_tests::{Hil, Outcome};

/// Apply a 4-winch ring at 0.2 m/s with `hil_sim FAULT`; the rig must report a fault.
fn apply_with(fault: &[&str]) -> Outcome {
    let hil = Hil::ring(4, |rig| rig.motion.max_velocity_m_s = 0.2, fault);
    let applied = hil.apply();
    assert_eq!(applied.code, Some(7), "{}", applied.stderr);
    applied
}

fn faulted_with(report: &Outcome, fault: &str) -> Vec<String> {
    report
        .devices()
        .iter()
        .filter(|d| d["status"]["fault"] == fault)
        .map(|d| d["device"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn estop_mid_move_faults_every_device_and_the_host_reports_it() {
    let applied = apply_with(&["--estop", "move+0.1"]);
    assert_eq!(
        faulted_with(&applied, "EStop"),
        ["W1", "W2", "W3", "W4"],
        "{:#}",
        applied.json
    );
    assert!(applied.stderr.contains("EStop"), "{}", applied.stderr);
}

#[test]
fn stalled_motor_faults_its_winch_only() {
    let applied = apply_with(&["--stall", "3@move+0.1"]);
    assert_eq!(
        faulted_with(&applied, "Stall"),
        ["W3"],
        "{:#}",
        applied.json
    );
    let held = applied
        .devices()
        .iter()
        .filter(|d| d["status"]["state"] == "Holding" && d["failure"].is_null())
        .count();
    assert_eq!(
        held, 3,
        "the other winches reach their targets: {:#}",
        applied.json
    );
}
