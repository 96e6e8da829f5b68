//! What the bus asks of the machine: register reads, and writes with the commands,
//! arming and targets they carry, each refused with the exception the protocol names.

use super::{to_raw, Machine, Motion, FIRMWARE_VERSION};
use formwork_shared::frame::Exception;
use formwork_shared::profile::Trapezoid;
use formwork_shared::registers::{self as reg, Access, Register};
use formwork_shared::state::{status, Command, FaultCode, State, ARM_KEY_VALUE};

impl Machine {
    /// Value of any register (raw, as on the wire) at `now_us`.
    pub fn read(&self, r: &Register, now_us: u64) -> i32 {
        let a = r.addr;
        if let Some(v) = self.settings.get(r) {
            return v;
        }
        if let Some(i) = reg::FAULT_HISTORY.iter().position(|h| h.addr == a) {
            return i32::from(self.record.fault_history[i]);
        }
        let um = |m: f64| if self.homed { to_raw(m, 1e-6) } else { 0 };
        if a == reg::PROTOCOL_VERSION.addr {
            i32::from(reg::PROTOCOL_REVISION)
        } else if a == reg::FIRMWARE_VERSION.addr {
            i32::from(FIRMWARE_VERSION)
        } else if a == reg::STATE.addr {
            i32::from(self.state.as_u16())
        } else if a == reg::FAULT_CODE.addr {
            i32::from(self.fault.as_u16())
        } else if a == reg::STATUS_FLAGS.addr {
            i32::from(self.status_flags())
        } else if a == reg::BOOT_COUNT.addr {
            i32::from(self.record.boot_count)
        } else if a == reg::UPTIME.addr {
            i32::try_from(now_us.saturating_sub(self.boot_us) / 1_000_000).unwrap_or(i32::MAX)
        } else if a == reg::CURRENT_LENGTH.addr {
            um(self.cmd_len)
        } else if a == reg::MEASURED_LENGTH.addr {
            um(self.measured_length())
        } else if a == reg::CURRENT_VELOCITY.addr {
            to_raw(self.cmd_vel, 1e-6)
        } else if a == reg::TENSION.addr {
            if self.sensors.tension_n.is_nan() {
                i32::MAX
            } else {
                to_raw(self.sensors.tension_n, 1e-3)
            }
        } else if a == reg::ARM_REMAINING.addr {
            if matches!(self.state, State::Armed | State::Holding) {
                let ms = self.arm_expires_us.saturating_sub(now_us) / 1_000;
                i32::from(u16::try_from(ms).unwrap_or(u16::MAX))
            } else {
                0
            }
        } else if a == reg::TARGET_LENGTH.addr {
            self.target_um
        } else {
            0
        }
    }

    fn status_flags(&self) -> u16 {
        let mut f = 0;
        let mut set = |cond: bool, bit: u16| {
            if cond {
                f |= bit;
            }
        };
        set(self.homed, status::HOMED);
        set(self.sensors.home_closed, status::END_STOP);
        set(self.sensors.estop, status::ESTOP);
        set(self.cmd_vel != 0.0, status::IN_MOTION);
        set(self.driver_enabled, status::DRIVER_ENABLED);
        f
    }

    /// Apply one register write at `now_us`. On error nothing the caller keeps has
    /// changed only if it works on a copy; see [`Machine::write_all`].
    fn write(&mut self, r: &Register, raw: i32, now_us: u64) -> Result<(), Exception> {
        if r.access != Access::ReadWrite {
            return Err(Exception::IllegalDataAddress);
        }
        if !r.accepts(raw) {
            return Err(Exception::IllegalDataValue);
        }
        self.now_us = now_us;
        let a = r.addr;
        if a == reg::COMMAND.addr {
            // In range 0..=4 by the check above.
            match Command::from_u16(raw as u16) {
                Some(c) => self.command(c),
                None => Ok(()),
            }
        } else if a == reg::ARM_KEY.addr {
            self.arm(raw)
        } else if a == reg::TARGET_LENGTH.addr {
            self.start_move(raw)
        } else {
            let geometry = a == reg::TRAVEL_MIN.addr
                || a == reg::TRAVEL_MAX.addr
                || a == reg::HOME_LENGTH.addr;
            if geometry && self.settings.get(r) != Some(raw) {
                if matches!(self.state, State::Homing | State::Moving) {
                    return Err(Exception::ServerDeviceBusy);
                }
                // The homing reference is the home length: it cannot change under it.
                if a == reg::HOME_LENGTH.addr && self.homed {
                    return Err(Exception::ServerDeviceFailure);
                }
            }
            self.settings.set(r, raw);
            Ok(())
        }
    }

    /// Apply writes `(register, raw value)` in order, all or nothing: the first refused
    /// write (or broken relation between the settings) leaves `self` untouched.
    pub fn write_all<'r>(
        &mut self,
        writes: impl Iterator<Item = (&'r Register, i32)>,
        now_us: u64,
    ) -> Result<(), Exception> {
        let mut next = *self;
        for (r, raw) in writes {
            next.write(r, raw, now_us)?;
        }
        next.settings.validate(next.cord_length_um())?;
        *self = next;
        Ok(())
    }

    fn command(&mut self, c: Command) -> Result<(), Exception> {
        match c {
            Command::Home => match self.state {
                State::NeedsHoming | State::Ready if !self.unloaded() => {
                    Err(Exception::ServerDeviceFailure)
                }
                State::NeedsHoming | State::Ready => self.start_homing(),
                State::Homing | State::Moving => Err(Exception::ServerDeviceBusy),
                _ => Err(Exception::ServerDeviceFailure),
            },
            Command::Stop => {
                match self.state {
                    State::Moving => {
                        let traj = Trapezoid::stop(
                            self.cmd_len,
                            self.cmd_vel,
                            self.settings.stop_decel_si(),
                        )
                        .unwrap_or(Trapezoid::rest(self.cmd_len));
                        self.motion = Motion::Length {
                            traj,
                            start_us: self.now_us,
                        };
                    }
                    State::Homing => {
                        self.motion = Motion::Still;
                        self.cmd_vel = 0.0;
                        self.state = State::NeedsHoming;
                    }
                    _ => {}
                }
                Ok(())
            }
            Command::ClearFault => self.clear_fault(),
            Command::Disarm => match self.state {
                State::Armed | State::Holding => {
                    self.state = State::Ready;
                    Ok(())
                }
                State::Homing | State::Moving => Err(Exception::ServerDeviceBusy),
                _ => Ok(()),
            },
        }
    }

    fn start_homing(&mut self) -> Result<(), Exception> {
        let mps = self.drive.metres_per_step(self.settings.home_length_si());
        let (_, hi) = self.settings.travel_si();
        // Reel in at most the whole travel plus a quarter (for the layer build-up's
        // change of step size) before declaring the end stop missing.
        let span =
            1.25 * (hi - self.settings.home_length_si()) + self.settings.stall_tolerance_si();
        let x0 = self.cmd_steps as f64;
        let traj = Trapezoid::plan(
            x0,
            0.0,
            x0 + span / mps,
            self.settings.homing_velocity_si() / mps,
            self.settings.max_accel_si() / mps,
        )
        .map_err(|_| Exception::IllegalDataValue)?;
        self.homed = false;
        self.state = State::Homing;
        self.motion = Motion::Homing {
            traj,
            start_us: self.now_us,
        };
        Ok(())
    }

    fn clear_fault(&mut self) -> Result<(), Exception> {
        if self.state != State::Fault {
            return Ok(());
        }
        if self.moving() {
            return Err(Exception::ServerDeviceBusy);
        }
        let s = self.sensors;
        let cause_present = match self.fault {
            FaultCode::EStop => s.estop,
            FaultCode::OverTension => !self.tension_ok(),
            FaultCode::EndStop => s.home_closed,
            _ => false,
        };
        if cause_present || s.estop {
            return Err(Exception::ServerDeviceFailure);
        }
        // A released driver (e-stop, even after another fault) may have let the spool
        // move under its brake: re-home rather than trust the old reference.
        if self.fault.loses_position() || !self.driver_enabled {
            self.homed = false;
        }
        self.driver_enabled = true;
        self.hold_at_measured();
        self.state = if self.homed {
            State::Ready
        } else {
            State::NeedsHoming
        };
        self.fault = FaultCode::None;
        Ok(())
    }

    fn arm(&mut self, key: i32) -> Result<(), Exception> {
        if key != i32::from(ARM_KEY_VALUE) {
            return Err(Exception::IllegalDataValue);
        }
        match self.state {
            State::Ready => {
                self.state = State::Armed;
                self.arm_expires_us = self.now_us.saturating_add(self.settings.arm_timeout_us());
                Ok(())
            }
            State::Homing | State::Moving => Err(Exception::ServerDeviceBusy),
            _ => Err(Exception::ServerDeviceFailure),
        }
    }

    fn start_move(&mut self, target_um: i32) -> Result<(), Exception> {
        match self.state {
            State::Armed | State::Holding => {}
            State::Homing | State::Moving => return Err(Exception::ServerDeviceBusy),
            _ => return Err(Exception::ServerDeviceFailure),
        }
        if target_um < self.settings.travel_min || target_um > self.settings.travel_max {
            return Err(Exception::IllegalDataValue);
        }
        let target = reg::TARGET_LENGTH.to_si(target_um);
        let traj = Trapezoid::plan(
            self.cmd_len,
            self.cmd_vel,
            target,
            self.settings.max_velocity_si(),
            self.settings.max_accel_si(),
        )
        .map_err(|_| Exception::IllegalDataValue)?;
        self.target_um = target_um;
        self.state = State::Moving;
        self.motion = Motion::Length {
            traj,
            start_us: self.now_us,
        };
        Ok(())
    }
}
