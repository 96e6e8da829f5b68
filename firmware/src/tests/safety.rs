//! Every safety stop, each within its stated deadline: detection within one poll of the
//! cause, then at once (e-stop, stall, failed homing) or a controlled stop at rest within
//! v / STOP_DECEL.

use super::mock::{Rig, COUNTS_PER_REV};
use formwork_shared::registers as reg;
use formwork_shared::state::{Command, FaultCode, State};

/// Default STOP_DECEL (m/s²) and the cruising speed of `Rig::cruising` (m/s).
const STOP_DECEL: f64 = 0.1;
const CRUISE: f64 = 0.02;

/// After a controlled stop was detected: still moving right after detection, at rest
/// within v / STOP_DECEL + one poll, and staying there.
fn assert_controlled_stop(rig: &mut Rig) {
    let at_detection = rig.hal().motor_steps;
    rig.run(20_000);
    assert_ne!(
        rig.hal().motor_steps,
        at_detection,
        "a controlled stop decelerates"
    );
    let deadline_us = (CRUISE / STOP_DECEL * 1e6) as u64 + rig.tick_us;
    rig.run(deadline_us - 20_000);
    let at_rest = rig.hal().motor_steps;
    assert_eq!(rig.ctl.register(&reg::CURRENT_VELOCITY), 0);
    rig.run(100_000);
    assert_eq!(
        rig.hal().motor_steps,
        at_rest,
        "at rest within v / STOP_DECEL"
    );
}

/// From the detection poll on, the step command does not change.
fn assert_immediate_stop(rig: &mut Rig) {
    let at_detection = rig.hal().commanded_steps;
    rig.run(200_000);
    assert_eq!(rig.hal().commanded_steps, at_detection);
}

fn detected_within_one_poll(rig: &mut Rig, fault: FaultCode) {
    let t0 = rig.now();
    let t = rig.run_until_fault(1_000_000);
    assert_eq!(rig.ctl.fault(), fault);
    assert!(
        t - t0 <= rig.tick_us,
        "{fault:?} detected after {} µs",
        t - t0
    );
    assert_eq!(rig.ctl.state(), State::Fault);
    assert_eq!(rig.ctl.register(&reg::FAULT_HISTORY_0), fault as i32);
}

#[test]
fn estop_releases_the_driver_within_one_poll_and_needs_rehoming() {
    let mut rig = Rig::cruising();
    rig.hal().estop = true;
    detected_within_one_poll(&mut rig, FaultCode::EStop);
    assert!(!rig.hal().enabled);
    assert_immediate_stop(&mut rig);
    assert_eq!(rig.command(Command::ClearFault), Err(4));
    rig.hal().estop = false;
    rig.command(Command::ClearFault).unwrap();
    assert_eq!(rig.state(), State::NeedsHoming);
    assert!(rig.hal().enabled);
}

#[test]
fn estop_at_boot_latches_at_once() {
    let mut hal = super::mock::MockHal::new();
    hal.estop = true;
    let mut rig = Rig::with_hal(hal, 115_200);
    assert_eq!(rig.state(), State::Fault);
    assert_eq!(rig.read(&reg::FAULT_CODE), FaultCode::EStop as i32);
    assert!(!rig.hal().enabled);
}

#[test]
fn over_tension_stops_under_control_and_clears_once_relieved() {
    let mut rig = Rig::cruising();
    rig.hal().tension_n = 200.5;
    detected_within_one_poll(&mut rig, FaultCode::OverTension);
    assert_controlled_stop(&mut rig);
    assert_eq!(rig.read(&reg::TENSION), 200_500);
    assert_eq!(rig.command(Command::ClearFault), Err(4));
    rig.hal().tension_n = 150.0;
    rig.command(Command::ClearFault).unwrap();
    // The position is still known: straight back to Ready.
    assert_eq!(rig.state(), State::Ready);
}

#[test]
fn a_failed_load_cell_reads_as_over_tension() {
    let mut rig = Rig::cruising();
    rig.hal().tension_n = f64::NAN;
    detected_within_one_poll(&mut rig, FaultCode::OverTension);
    assert_controlled_stop(&mut rig);
}

#[test]
fn end_stop_outside_homing_stops_under_control() {
    let mut rig = Rig::cruising();
    rig.hal().switch_forced_closed = true;
    detected_within_one_poll(&mut rig, FaultCode::EndStop);
    assert_controlled_stop(&mut rig);
    assert_eq!(rig.command(Command::ClearFault), Err(4));
    rig.hal().switch_forced_closed = false;
    rig.command(Command::ClearFault).unwrap();
    assert_eq!(rig.state(), State::NeedsHoming);
}

#[test]
fn comm_loss_while_moving_stops_within_watchdog_plus_one_poll() {
    let mut rig = Rig::new(115_200);
    rig.write(&reg::WATCHDOG_TIMEOUT, 200).unwrap();
    rig.home();
    rig.arm();
    rig.write(&reg::TARGET_LENGTH, 1_000_000).unwrap();
    rig.run_polled(3_000_000, 100_000);
    // The last frame's reply has just been sent; from now on the host is silent.
    rig.read(&reg::STATE);
    let last_frame = rig.now() - 5_000 - rig.char_us() * 7;
    let t = rig.run_until_fault(1_000_000);
    assert_eq!(rig.ctl.fault(), FaultCode::CommLoss);
    let silent = t - last_frame;
    assert!(
        silent > 200_000 && silent <= 200_000 + 2 * rig.tick_us + 1_000,
        "{silent} µs"
    );
    assert_controlled_stop(&mut rig);
    rig.command(Command::ClearFault).unwrap();
    assert_eq!(rig.state(), State::Ready);
}

#[test]
fn comm_loss_while_armed_faults_but_ready_is_not_watched() {
    let mut rig = Rig::new(115_200);
    rig.write(&reg::WATCHDOG_TIMEOUT, 100).unwrap();
    rig.home();
    rig.run(1_000_000);
    assert_eq!(rig.ctl.state(), State::Ready);
    rig.arm();
    rig.run(150_000);
    assert_eq!(rig.ctl.fault(), FaultCode::CommLoss);
}

#[test]
fn stall_holds_at_the_measured_position_within_one_poll_of_the_tolerance() {
    let mut rig = Rig::cruising();
    let t0 = rig.now();
    rig.hal().stalled = true;
    let t = rig.run_until_fault(1_000_000);
    assert_eq!(rig.ctl.fault(), FaultCode::Stall);
    // 2 mm of tolerance at 20 mm/s: 100 ms, plus one poll and one microstep's worth.
    let crossing_us = (0.002 / CRUISE * 1e6) as u64;
    assert!(t - t0 <= crossing_us + rig.tick_us + 3_000, "{} µs", t - t0);
    assert!(t - t0 >= crossing_us - 3_000, "{} µs", t - t0);
    let hal = rig.hal();
    assert_eq!(hal.commanded_steps, hal.motor_steps);
    assert_immediate_stop(&mut rig);
    rig.hal().stalled = false;
    rig.command(Command::ClearFault).unwrap();
    assert_eq!(rig.state(), State::NeedsHoming);
}

/// Encoder counts (negative: paying out) that move the measured length from `from` to
/// `to` metres on the mock spool.
fn encoder_counts(from: f64, to: f64) -> i64 {
    let s = super::mock::spool();
    let turns = s.turns_for_paid_out(to).unwrap() - s.turns_for_paid_out(from).unwrap();
    (turns * f64::from(COUNTS_PER_REV)).round() as i64
}

#[test]
fn travel_limit_stops_when_the_measured_length_leaves_the_travel() {
    let mut rig = Rig::new(115_200);
    rig.write(&reg::WATCHDOG_TIMEOUT, 60_000).unwrap();
    rig.write(&reg::TRAVEL_MAX, 400_000).unwrap();
    rig.home();
    rig.arm();
    rig.write(&reg::TARGET_LENGTH, 400_000).unwrap();
    rig.run_polled(16_000_000, 500_000);
    assert_eq!(rig.read(&reg::CURRENT_VELOCITY), 20_000);
    // The cord slips out to 3 mm beyond the travel (past the 2 mm allowance).
    let cmd = reg::CURRENT_LENGTH.to_si(rig.ctl.register(&reg::CURRENT_LENGTH));
    assert!(cmd < 0.4);
    rig.hal().encoder_offset += encoder_counts(cmd, 0.403);
    detected_within_one_poll(&mut rig, FaultCode::TravelLimit);
    assert_controlled_stop(&mut rig);
}

#[test]
fn homing_that_never_finds_the_end_stop_fails() {
    let mut rig = Rig::new(115_200);
    rig.tick_us = 1_000;
    rig.write(&reg::TRAVEL_MAX, 200_000).unwrap();
    rig.write(&reg::WATCHDOG_TIMEOUT, 60_000).unwrap();
    rig.hal().switch_stuck_open = true;
    rig.command(Command::Home).unwrap();
    // At most 1.25 × 150 mm + 2 mm at 5 mm/s: 38 s.
    rig.run_polled(39_000_000, 10_000_000);
    assert_eq!(rig.ctl.fault(), FaultCode::HomingFailed);
    assert_immediate_stop(&mut rig);
}

#[test]
fn the_first_fault_stays_latched_and_history_keeps_eight() {
    let mut rig = Rig::cruising();
    rig.hal().tension_n = 1e6;
    rig.run(1_000);
    rig.hal().stalled = true;
    rig.run(500_000);
    assert_eq!(rig.ctl.fault(), FaultCode::OverTension);
    rig.hal().stalled = false;
    for _ in 0..8 {
        rig.hal().tension_n = super::mock::UNLOADED_N;
        rig.run(300_000);
        rig.command(Command::ClearFault).unwrap();
        rig.hal().estop = true;
        rig.run(1_000);
        rig.hal().estop = false;
        rig.run(1_000);
    }
    assert_eq!(rig.read(&reg::FAULT_HISTORY_0), FaultCode::EStop as i32);
    assert_eq!(rig.read(&reg::FAULT_HISTORY_7), FaultCode::EStop as i32);
    assert!(rig.hal().stores >= 9);
}

#[test]
fn an_estop_during_another_fault_releases_the_driver_and_forces_rehoming() {
    let mut rig = Rig::cruising();
    rig.hal().tension_n = 1e6;
    rig.run(1_000);
    assert_eq!(rig.ctl.fault(), FaultCode::OverTension);
    rig.hal().estop = true;
    rig.run(rig.tick_us);
    assert!(!rig.hal().enabled);
    assert_immediate_stop(&mut rig);
    rig.hal().estop = false;
    rig.hal().tension_n = super::mock::UNLOADED_N;
    rig.command(Command::ClearFault).unwrap();
    assert_eq!(rig.ctl.fault(), FaultCode::None);
    assert_eq!(rig.state(), State::NeedsHoming);
}

/// Default HOMING_TENSION_LIMIT, N.
const HOMING_LIMIT: f64 = 2.0;

#[test]
fn home_is_refused_while_the_cord_is_loaded() {
    let mut rig = Rig::new(115_200);
    let steps = rig.hal().commanded_steps;
    for loaded in [HOMING_LIMIT + 0.01, 13.6, 150.0] {
        rig.hal().tension_n = loaded;
        rig.run(1_000);
        assert_eq!(rig.command(Command::Home), Err(4), "at {loaded} N");
        assert_eq!(rig.state(), State::NeedsHoming);
    }
    rig.run(200_000);
    assert_eq!(rig.hal().commanded_steps, steps, "nothing moved");
    assert_eq!(
        rig.ctl.fault(),
        FaultCode::None,
        "a refusal latches nothing"
    );
    // At the limit itself the cord counts as unloaded.
    rig.hal().tension_n = HOMING_LIMIT;
    rig.run(1_000);
    rig.home();
    // Homed and Ready: a re-homing under load is refused just the same.
    rig.hal().tension_n = 13.6;
    rig.run(1_000);
    assert_eq!(rig.command(Command::Home), Err(4));
    assert_eq!(rig.state(), State::Ready);
    assert_ne!(rig.read(&reg::STATUS_FLAGS) & 1, 0, "still homed");
    // A higher limit the host configured lets it home (at once: it is at the end stop).
    rig.write(&reg::HOMING_TENSION_LIMIT, 20_000).unwrap();
    rig.home();
}

#[test]
fn homing_that_meets_load_stops_at_once_and_latches_why() {
    let mut rig = Rig::new(115_200);
    rig.command(Command::Home).unwrap();
    rig.run(500_000);
    assert_eq!(rig.state(), State::Homing);
    assert_ne!(rig.ctl.register(&reg::CURRENT_VELOCITY), 0, "reeling in");
    // The cord goes taut against the cast.
    rig.hal().tension_n = 3.0;
    detected_within_one_poll(&mut rig, FaultCode::HomingUnderLoad);
    assert_immediate_stop(&mut rig);
    assert_eq!(rig.ctl.register(&reg::CURRENT_VELOCITY), 0);
    // Clearing leaves the position unknown; homing stays refused while loaded.
    rig.command(Command::ClearFault).unwrap();
    assert_eq!(rig.state(), State::NeedsHoming);
    assert_eq!(rig.command(Command::Home), Err(4));
    rig.hal().tension_n = super::mock::UNLOADED_N;
    rig.run(1_000);
    rig.home();
}

#[test]
fn the_homing_limit_cannot_exceed_the_tension_limit() {
    let mut rig = Rig::new(115_200);
    let over = reg::TENSION_LIMIT.default + 1;
    assert_eq!(rig.write(&reg::HOMING_TENSION_LIMIT, over), Err(3));
    assert_eq!(
        rig.read(&reg::HOMING_TENSION_LIMIT),
        reg::HOMING_TENSION_LIMIT.default
    );
    rig.write(&reg::HOMING_TENSION_LIMIT, reg::TENSION_LIMIT.default)
        .unwrap();
    assert_eq!(rig.write(&reg::TENSION_LIMIT, 1_000), Err(3));
}
