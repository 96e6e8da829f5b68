//! The state machine, the motion it commands and the safety checks that stop it.
//!
//! `Machine` is plain data (`Copy`) and touches no hardware: the controller feeds it a
//! [`Sensors`] snapshot each poll and applies the returned [`Output`]. That makes a
//! multi-register write atomic (apply it to a copy, keep the copy only if every part was
//! accepted) and lets tests drive it without a HAL.
//!
//! Positions: the stepper's own microstep counter (`cmd_steps`, zero at power-up) and the
//! encoder count are tied to the spool by a reference taken at homing — at the HAL step
//! position `hal_ref` and encoder count `enc_ref` the drum had wound `turns_ref` turns —
//! so that
//!
//! ```text
//! commanded turns = turns_ref + (cmd_steps − hal_ref) / microsteps_per_rev
//! measured turns  = turns_ref + (encoder − enc_ref) / counts_per_rev
//! ```
//!
//! and the lengths follow from the spool model. Before homing only the difference of the
//! two (the stall check) means anything.

mod requests;

use crate::persist::Record;
use crate::settings::Settings;
use formwork_shared::profile::Trapezoid;
use formwork_shared::registers as reg;
use formwork_shared::spool::Drive;
use formwork_shared::state::{FaultCode, State};

/// Sensor readings of one poll.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// E-stop chain open.
    pub estop: bool,
    /// Home end stop closed.
    pub home_closed: bool,
    /// Cord tension, N.
    pub tension_n: f64,
    /// Encoder count.
    pub encoder: i64,
}

/// What the hardware should do after a poll.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Output {
    /// Absolute microstep target for the step generator.
    pub steps: i64,
    /// Driver energized.
    pub enabled: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    /// Holding `cmd_steps`.
    Still,
    /// Following a profile in paid-out length (m), started at `start_us`.
    Length { traj: Trapezoid, start_us: u64 },
    /// Homing: a profile in HAL microsteps, started at `start_us`.
    Homing { traj: Trapezoid, start_us: u64 },
}

/// How a fault stops the motor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stop {
    /// Decelerate at `STOP_DECEL` to rest, then hold.
    Controlled,
    /// Hold the commanded position from this poll on.
    Immediate,
    /// Hold the position the encoder measures (the motor could not follow).
    AtMeasured,
}

/// Firmware version register value: major in the high byte, minor in the low byte.
pub const FIRMWARE_VERSION: u16 = (parse_u8(env!("CARGO_PKG_VERSION_MAJOR")) as u16) << 8
    | parse_u8(env!("CARGO_PKG_VERSION_MINOR")) as u16;

const fn parse_u8(s: &str) -> u8 {
    let b = s.as_bytes();
    let mut i = 0;
    let mut v: u8 = 0;
    while i < b.len() {
        v = v.wrapping_mul(10).wrapping_add(b[i].wrapping_sub(b'0'));
        i += 1;
    }
    v
}

/// The controller's logical state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Machine {
    drive: Drive,
    counts_per_rev: f64,
    /// Configuration registers.
    pub settings: Settings,
    /// Boot counter and fault history.
    pub record: Record,
    state: State,
    fault: FaultCode,
    homed: bool,
    motion: Motion,
    target_um: i32,
    cmd_steps: i64,
    cmd_len: f64,
    cmd_vel: f64,
    hal_ref: i64,
    enc_ref: i64,
    turns_ref: f64,
    driver_enabled: bool,
    boot_us: u64,
    now_us: u64,
    arm_expires_us: u64,
    last_frame_us: u64,
    sensors: Sensors,
    prev_home_closed: bool,
}

fn to_raw(si: f64, per_count: f64) -> i32 {
    let v = libm::round(si / per_count);
    if v.is_nan() {
        0
    } else {
        v.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
    }
}

impl Machine {
    /// A machine in `Boot` for `drive` with an encoder of `counts_per_rev` and the boot
    /// `settings`, at `now_us`.
    pub fn new(
        drive: Drive,
        counts_per_rev: f64,
        settings: Settings,
        record: Record,
        now_us: u64,
    ) -> Machine {
        Machine {
            drive,
            counts_per_rev,
            settings,
            record,
            state: State::Boot,
            fault: FaultCode::None,
            homed: false,
            motion: Motion::Still,
            target_um: reg::TARGET_LENGTH.default,
            cmd_steps: 0,
            cmd_len: 0.0,
            cmd_vel: 0.0,
            hal_ref: 0,
            enc_ref: 0,
            turns_ref: 0.0,
            driver_enabled: false,
            boot_us: now_us,
            now_us,
            arm_expires_us: now_us,
            last_frame_us: now_us,
            sensors: Sensors {
                estop: false,
                home_closed: false,
                tension_n: 0.0,
                encoder: 0,
            },
            prev_home_closed: false,
        }
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Latched fault (`None` outside `Fault`).
    pub fn fault(&self) -> FaultCode {
        self.fault
    }

    /// Paid-out length from the encoder (m; meaningful once homed).
    pub fn measured_length(&self) -> f64 {
        let turns = self.turns_ref
            + self.sensors.encoder.wrapping_sub(self.enc_ref) as f64 / self.counts_per_rev;
        self.drive.spool.paid_out(turns)
    }

    /// Note a valid frame for this unit (feeds the comm-loss watchdog).
    pub fn frame_received(&mut self, now_us: u64) {
        self.last_frame_us = now_us;
    }

    fn cord_length_um(&self) -> i64 {
        libm::round(self.drive.spool.cord_length() * 1e6) as i64
    }

    fn length_to_hal_steps(&self, length: f64) -> i64 {
        let l = length.clamp(0.0, self.drive.spool.cord_length());
        let turns = self
            .drive
            .spool
            .turns_for_paid_out(l)
            .unwrap_or(self.turns_ref);
        self.hal_ref.saturating_add(libm::round(
            (turns - self.turns_ref) * self.drive.microsteps_per_rev,
        ) as i64)
    }

    fn measured_hal_steps(&self) -> i64 {
        let turns = self.sensors.encoder.wrapping_sub(self.enc_ref) as f64 / self.counts_per_rev;
        self.hal_ref
            .saturating_add(libm::round(turns * self.drive.microsteps_per_rev) as i64)
    }

    /// |commanded − measured| position as a cord length (m).
    fn deviation(&self) -> f64 {
        let cmd = self.cmd_steps.wrapping_sub(self.hal_ref) as f64 / self.drive.microsteps_per_rev;
        let meas = self.sensors.encoder.wrapping_sub(self.enc_ref) as f64 / self.counts_per_rev;
        let at = if self.homed {
            self.cmd_len
        } else {
            self.settings.home_length_si()
        };
        libm::fabs(cmd - meas) * self.drive.microsteps_per_rev * self.drive.metres_per_step(at)
    }

    /// Re-anchor the stall reference at the measured position (after the encoder and the
    /// command could legitimately part: driver released, stall).
    fn hold_at_measured(&mut self) {
        self.cmd_steps = self.measured_hal_steps();
        if self.homed {
            self.cmd_len = self.measured_length();
        }
        self.cmd_vel = 0.0;
        self.motion = Motion::Still;
    }

    /// First poll after power-up.
    fn boot(&mut self, sensors: Sensors) {
        self.sensors = sensors;
        self.enc_ref = sensors.encoder;
        self.prev_home_closed = sensors.home_closed;
        self.record.boot_count = self.record.boot_count.wrapping_add(1);
        self.driver_enabled = true;
        self.state = State::NeedsHoming;
        if sensors.estop {
            self.latch(FaultCode::EStop, Stop::Immediate);
            self.driver_enabled = false;
        }
    }

    fn latch(&mut self, fault: FaultCode, stop: Stop) {
        if self.state == State::Fault {
            return;
        }
        self.state = State::Fault;
        self.fault = fault;
        self.record.push_fault(fault);
        match stop {
            Stop::AtMeasured => self.hold_at_measured(),
            Stop::Controlled if self.homed && matches!(self.motion, Motion::Length { .. }) => {
                let traj =
                    Trapezoid::stop(self.cmd_len, self.cmd_vel, self.settings.stop_decel_si())
                        .unwrap_or(Trapezoid::rest(self.cmd_len));
                self.motion = Motion::Length {
                    traj,
                    start_us: self.now_us,
                };
            }
            Stop::Controlled | Stop::Immediate => {
                self.motion = Motion::Still;
                self.cmd_vel = 0.0;
            }
        }
    }

    /// Tension at or below the limit; a NaN reading (failed sensor) is not.
    fn tension_ok(&self) -> bool {
        self.tension_at_most(self.settings.tension_limit_si())
    }

    /// Tension at or below the homing limit (NaN is not): the cord carries no load that
    /// homing would lift.
    pub(crate) fn unloaded(&self) -> bool {
        self.tension_at_most(self.settings.homing_tension_limit_si())
    }

    fn tension_at_most(&self, limit_n: f64) -> bool {
        matches!(
            self.sensors.tension_n.partial_cmp(&limit_n),
            Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
        )
    }

    fn moving(&self) -> bool {
        self.motion != Motion::Still
    }

    /// One control step at `now_us`: safety checks, then the motion.
    pub fn step(&mut self, now_us: u64, sensors: Sensors) -> Output {
        self.now_us = now_us;
        self.sensors = sensors;
        if self.state == State::Boot {
            self.boot(sensors);
        }
        self.check_safety(now_us);
        self.advance(now_us);
        self.prev_home_closed = sensors.home_closed;
        Output {
            steps: self.cmd_steps,
            enabled: self.driver_enabled,
        }
    }

    fn check_safety(&mut self, now_us: u64) {
        let s = self.sensors;
        if s.estop {
            self.latch(FaultCode::EStop, Stop::Immediate);
            // Even when another fault came first: the chain is open, release at once.
            self.motion = Motion::Still;
            self.cmd_vel = 0.0;
            self.driver_enabled = false;
        }
        if !self.tension_ok() {
            self.latch(FaultCode::OverTension, Stop::Controlled);
        }
        if self.state == State::Homing && !self.unloaded() {
            // Reeling in a loaded cord lifts what hangs on it: hold where it is now.
            self.latch(FaultCode::HomingUnderLoad, Stop::Immediate);
        }
        let positioned = matches!(
            self.state,
            State::Ready | State::Armed | State::Moving | State::Holding
        );
        let reeling_in = self.cmd_vel < 0.0;
        if positioned && s.home_closed && (!self.prev_home_closed || reeling_in) {
            self.latch(FaultCode::EndStop, Stop::Controlled);
        }
        if self.homed && positioned {
            // The measured length left the travel while the command is inside it (after
            // homing the command starts below TRAVEL_MIN and moves in: not a violation).
            let (lo, hi) = self.settings.travel_si();
            let tol = self.settings.stall_tolerance_si();
            let l = self.measured_length();
            if (l > hi + tol && self.cmd_len <= hi) || (l < lo - tol && self.cmd_len >= lo) {
                self.latch(FaultCode::TravelLimit, Stop::Controlled);
            }
        }
        if self.driver_enabled && self.deviation() > self.settings.stall_tolerance_si() {
            self.latch(FaultCode::Stall, Stop::AtMeasured);
        }
        let watched = matches!(
            self.state,
            State::Homing | State::Armed | State::Moving | State::Holding
        );
        if watched && now_us.saturating_sub(self.last_frame_us) > self.settings.watchdog_us() {
            self.latch(FaultCode::CommLoss, Stop::Controlled);
        }
        if matches!(self.state, State::Armed | State::Holding) && now_us >= self.arm_expires_us {
            self.state = State::Ready;
        }
        if self.state == State::Homing && s.home_closed {
            self.finish_homing();
        }
    }

    fn finish_homing(&mut self) {
        let home = self.settings.home_length_si();
        self.hal_ref = self.cmd_steps;
        self.enc_ref = self.sensors.encoder;
        self.turns_ref = self.drive.spool.turns_for_paid_out(home).unwrap_or(0.0);
        self.cmd_len = home;
        self.cmd_vel = 0.0;
        self.motion = Motion::Still;
        self.homed = true;
        self.state = State::Ready;
    }

    fn advance(&mut self, now_us: u64) {
        match self.motion {
            Motion::Still => self.cmd_vel = 0.0,
            Motion::Length { traj, start_us } => {
                let t = now_us.saturating_sub(start_us) as f64 * 1e-6;
                let (x, v) = traj.sample(t);
                self.cmd_len = x;
                self.cmd_vel = v;
                self.cmd_steps = self.length_to_hal_steps(x);
                if t >= traj.duration() {
                    self.motion = Motion::Still;
                    self.cmd_vel = 0.0;
                    if self.state == State::Moving {
                        self.state = State::Holding;
                        self.arm_expires_us = now_us.saturating_add(self.settings.arm_timeout_us());
                    }
                }
            }
            Motion::Homing { traj, start_us } => {
                let t = now_us.saturating_sub(start_us) as f64 * 1e-6;
                let (x, v) = traj.sample(t);
                self.cmd_steps = libm::round(x) as i64;
                self.cmd_vel = -v * self.drive.metres_per_step(self.settings.home_length_si());
                if t >= traj.duration() {
                    self.latch(FaultCode::HomingFailed, Stop::Immediate);
                }
            }
        }
    }
}
