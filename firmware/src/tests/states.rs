//! The state machine: homing, arming and its expiry, moves, refused transitions,
//! power cycle.

use super::mock::{MockHal, Rig};
use formwork_shared::registers as reg;
use formwork_shared::state::{status, Command, FaultCode, State};

#[test]
fn boot_needs_homing_and_homing_references_the_position() {
    let mut rig = Rig::new(115_200);
    assert_eq!(rig.state(), State::NeedsHoming);
    assert_eq!(rig.read(&reg::STATUS_FLAGS) & status::HOMED as i32, 0);
    rig.home();
    // The switch closed at 0.05 m physical, which HOME_LENGTH says is 50 000 µm.
    assert_eq!(rig.read(&reg::CURRENT_LENGTH), 50_000);
    let measured = rig.read(&reg::MEASURED_LENGTH);
    assert!((measured - 50_000).abs() <= 20, "{measured}");
    assert!((rig.hal().length() - 0.05).abs() < 1e-4);
    let flags = rig.read(&reg::STATUS_FLAGS) as u16;
    assert_ne!(flags & status::HOMED, 0);
    assert_ne!(flags & status::END_STOP, 0);
}

#[test]
fn an_armed_move_follows_the_profile_and_holds_at_the_target() {
    let mut rig = Rig::armed(115_200);
    rig.write(&reg::TARGET_LENGTH, 300_000).unwrap();
    assert_eq!(rig.state(), State::Moving);
    // 0.25 m at 20 mm/s with 50 mm/s²: 12.9 s.
    rig.run_polled(6_000_000, 100_000);
    let v = rig.read(&reg::CURRENT_VELOCITY);
    assert_eq!(v, 20_000);
    rig.run_polled(7_500_000, 100_000);
    assert_eq!(rig.state(), State::Holding);
    assert_eq!(rig.read(&reg::CURRENT_LENGTH), 300_000);
    // Within 2.5 microsteps (41 µm each on this spool) of homing and move rounding.
    assert!(
        (rig.hal().length() - 0.3).abs() < 1e-4,
        "{}",
        rig.hal().length()
    );
    assert_eq!(rig.read(&reg::TARGET_LENGTH), 300_000);
    // Holding accepts the next target while the arming lasts.
    rig.write(&reg::TARGET_LENGTH, 250_000).unwrap();
    assert_eq!(rig.state(), State::Moving);
}

#[test]
fn targets_outside_the_travel_are_refused() {
    let mut rig = Rig::armed(115_200);
    assert_eq!(rig.write(&reg::TARGET_LENGTH, 99_999), Err(3));
    assert_eq!(rig.write(&reg::TARGET_LENGTH, 2_000_001), Err(3));
    assert_eq!(rig.state(), State::Armed);
}

#[test]
fn arming_expires_back_to_ready() {
    let mut rig = Rig::new(115_200);
    rig.home();
    rig.write(&reg::ARM_TIMEOUT, 500).unwrap();
    rig.arm();
    let left = rig.read(&reg::ARM_REMAINING);
    assert!((400..=500).contains(&left), "{left}");
    rig.run_polled(600_000, 50_000);
    assert_eq!(rig.state(), State::Ready);
    assert_eq!(rig.read(&reg::ARM_REMAINING), 0);
    assert_eq!(rig.write(&reg::TARGET_LENGTH, 300_000), Err(4));
}

#[test]
fn holding_expires_after_the_arm_timeout_and_disarm_ends_it_early() {
    let mut rig = Rig::new(115_200);
    rig.home();
    rig.write(&reg::ARM_TIMEOUT, 300).unwrap();
    rig.arm();
    rig.write(&reg::TARGET_LENGTH, 110_000).unwrap();
    // 60 mm take 3.4 s, then 0.3 s of holding.
    rig.run_polled(4_000_000, 50_000);
    assert_eq!(rig.state(), State::Ready);
    rig.arm();
    rig.command(Command::Disarm).unwrap();
    assert_eq!(rig.state(), State::Ready);
}

#[test]
fn illegal_transitions_are_refused_with_an_exception_and_change_nothing() {
    let mut rig = Rig::new(115_200);
    assert_eq!(rig.write(&reg::ARM_KEY, 0xA55A), Err(4));
    assert_eq!(rig.write(&reg::TARGET_LENGTH, 300_000), Err(4));
    assert_eq!(rig.state(), State::NeedsHoming);
    rig.home();
    assert_eq!(rig.write(&reg::TARGET_LENGTH, 300_000), Err(4));
    // Home length cannot change under a homed reference.
    assert_eq!(rig.write(&reg::HOME_LENGTH, 40_000), Err(4));
    rig.arm();
    assert_eq!(rig.command(Command::Home), Err(4));
    assert_eq!(rig.write(&reg::ARM_KEY, 0xA55A), Err(4));
    rig.write(&reg::TARGET_LENGTH, 600_000).unwrap();
    assert_eq!(rig.write(&reg::TARGET_LENGTH, 700_000), Err(6));
    assert_eq!(rig.command(Command::Disarm), Err(6));
    assert_eq!(rig.command(Command::Home), Err(6));
    assert_eq!(rig.write(&reg::TRAVEL_MIN, 120_000), Err(6));
    assert_eq!(rig.read(&reg::TARGET_LENGTH), 600_000);
    assert_eq!(rig.state(), State::Moving);
    // Clearing without a fault is harmless.
    assert_eq!(rig.command(Command::ClearFault), Ok(()));
    assert_eq!(rig.state(), State::Moving);
}

#[test]
fn stop_command_decelerates_to_holding() {
    let mut rig = Rig::armed(115_200);
    rig.write(&reg::TARGET_LENGTH, 1_000_000).unwrap();
    rig.run_polled(3_000_000, 100_000);
    rig.command(Command::Stop).unwrap();
    // 20 mm/s at STOP_DECEL 100 mm/s²: 0.2 s.
    rig.run_polled(300_000, 50_000);
    assert_eq!(rig.state(), State::Holding);
    assert_eq!(rig.read(&reg::CURRENT_VELOCITY), 0);
    assert!(rig.read(&reg::CURRENT_LENGTH) < 1_000_000);
}

#[test]
fn a_multi_register_write_is_all_or_nothing() {
    let mut rig = Rig::armed(115_200);
    let mut words = std::vec::Vec::new();
    words.extend([0u16, 0, 0]); // COMMAND 0, ARM_KEY 0 (wrong key), then TARGET
    words.extend(reg::i32_to_words(300_000));
    let pdu = rig.call(&formwork_shared::frame::Request::WriteMultiple {
        addr: reg::COMMAND.addr,
        values: formwork_shared::frame::Words::Values(&words[1..]),
    });
    assert_eq!(pdu[0], 0x90);
    assert_eq!(rig.state(), State::Armed);
    assert_eq!(rig.read(&reg::TARGET_LENGTH), 0);
}

#[test]
fn power_cycle_counts_the_boot_and_forgets_the_homing() {
    let mut rig = Rig::armed(115_200);
    rig.write(&reg::PLAN_ID, 77).unwrap();
    assert_eq!(rig.read(&reg::BOOT_COUNT), 1);
    rig.hal().tension_n = 1e6;
    rig.run(1_000);
    assert_eq!(rig.ctl.fault(), FaultCode::OverTension);
    let mut hal: MockHal = rig.ctl.into_hal();
    hal.power_cycle();
    hal.tension_n = super::mock::UNLOADED_N;
    let mut rig = Rig::with_hal(hal, 115_200);
    assert_eq!(rig.state(), State::NeedsHoming);
    assert_eq!(rig.read(&reg::BOOT_COUNT), 2);
    assert_eq!(rig.read(&reg::PLAN_ID), 0);
    assert_eq!(rig.read(&reg::FAULT_CODE), 0);
    assert_eq!(
        rig.read(&reg::FAULT_HISTORY_0),
        FaultCode::OverTension as i32
    );
    assert_eq!(rig.read(&reg::UPTIME), 0);
    rig.home();
}

#[test]
fn a_short_cord_boots_with_the_travel_cut_to_it_and_a_too_short_one_is_refused() {
    use super::mock::{config, STEPS_PER_REV};
    use crate::{ConfigError, Controller};
    use formwork_shared::spool::{Drive, Spool};
    let drive =
        |cord| Drive::new(Spool::new(0.02, 0.03, 0.002, cord).unwrap(), STEPS_PER_REV).unwrap();
    let mut short = config(115_200);
    short.drive = drive(1.5);
    let mut ctl = Controller::new(MockHal::new(), short).unwrap();
    ctl.poll();
    assert_eq!(ctl.register(&reg::TRAVEL_MAX), 1_500_000);
    let mut tiny = config(115_200);
    tiny.drive = drive(0.1);
    assert!(matches!(
        Controller::new(MockHal::new(), tiny),
        Err(ConfigError::CordTooShort)
    ));
    let mut bad = config(115_200);
    bad.unit_id = 0;
    assert!(matches!(
        Controller::new(MockHal::new(), bad),
        Err(ConfigError::UnitId(0))
    ));
    bad.unit_id = 248;
    assert!(matches!(
        Controller::new(MockHal::new(), bad),
        Err(ConfigError::UnitId(248))
    ));
    let mut bad = config(0);
    assert!(matches!(
        Controller::new(MockHal::new(), bad),
        Err(ConfigError::Baud)
    ));
    bad.baud = 9_600;
    bad.encoder_counts_per_rev = 0;
    assert!(matches!(
        Controller::new(MockHal::new(), bad),
        Err(ConfigError::EncoderResolution)
    ));
}
