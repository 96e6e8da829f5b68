//! The host-writable configuration registers, kept as raw register values (the table's
//! fixed-point units) and converted to SI where the controller uses them.

use formwork_shared::frame::Exception;
use formwork_shared::registers::{self as reg, Register};

/// Raw values of the configuration registers (units as in the register table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Settings {
    /// `PLAN_ID`.
    pub plan_id: i32,
    /// `MAX_VELOCITY`, µm/s.
    pub max_velocity: i32,
    /// `MAX_ACCEL`, µm/s².
    pub max_accel: i32,
    /// `STOP_DECEL`, µm/s².
    pub stop_decel: i32,
    /// `TENSION_LIMIT`, mN.
    pub tension_limit: i32,
    /// `TRAVEL_MIN`, µm.
    pub travel_min: i32,
    /// `TRAVEL_MAX`, µm.
    pub travel_max: i32,
    /// `HOME_LENGTH`, µm.
    pub home_length: i32,
    /// `HOMING_VELOCITY`, µm/s.
    pub homing_velocity: i32,
    /// `STALL_TOLERANCE`, µm.
    pub stall_tolerance: i32,
    /// `WATCHDOG_TIMEOUT`, ms.
    pub watchdog_ms: i32,
    /// `ARM_TIMEOUT`, ms.
    pub arm_timeout_ms: i32,
    /// `HOMING_TENSION_LIMIT`, mN.
    pub homing_tension_limit: i32,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            plan_id: reg::PLAN_ID.default,
            max_velocity: reg::MAX_VELOCITY.default,
            max_accel: reg::MAX_ACCEL.default,
            stop_decel: reg::STOP_DECEL.default,
            tension_limit: reg::TENSION_LIMIT.default,
            travel_min: reg::TRAVEL_MIN.default,
            travel_max: reg::TRAVEL_MAX.default,
            home_length: reg::HOME_LENGTH.default,
            homing_velocity: reg::HOMING_VELOCITY.default,
            stall_tolerance: reg::STALL_TOLERANCE.default,
            watchdog_ms: reg::WATCHDOG_TIMEOUT.default,
            arm_timeout_ms: reg::ARM_TIMEOUT.default,
            homing_tension_limit: reg::HOMING_TENSION_LIMIT.default,
        }
    }
}

impl Settings {
    /// The boot settings for a spool holding `cord_length_um` µm of cord: the table's
    /// defaults with `TRAVEL_MAX` cut to the cord length if that is shorter; `None` when
    /// even that leaves no travel above `TRAVEL_MIN`.
    pub fn for_cord(cord_length_um: i64) -> Option<Settings> {
        let mut s = Settings::default();
        let cord = i32::try_from(cord_length_um).unwrap_or(i32::MAX);
        s.travel_max = s.travel_max.min(cord);
        s.validate(cord_length_um).ok().map(|()| s)
    }

    fn slot(&mut self, r: &Register) -> Option<&mut i32> {
        let a = r.addr;
        Some(if a == reg::PLAN_ID.addr {
            &mut self.plan_id
        } else if a == reg::MAX_VELOCITY.addr {
            &mut self.max_velocity
        } else if a == reg::MAX_ACCEL.addr {
            &mut self.max_accel
        } else if a == reg::STOP_DECEL.addr {
            &mut self.stop_decel
        } else if a == reg::TENSION_LIMIT.addr {
            &mut self.tension_limit
        } else if a == reg::TRAVEL_MIN.addr {
            &mut self.travel_min
        } else if a == reg::TRAVEL_MAX.addr {
            &mut self.travel_max
        } else if a == reg::HOME_LENGTH.addr {
            &mut self.home_length
        } else if a == reg::HOMING_VELOCITY.addr {
            &mut self.homing_velocity
        } else if a == reg::STALL_TOLERANCE.addr {
            &mut self.stall_tolerance
        } else if a == reg::WATCHDOG_TIMEOUT.addr {
            &mut self.watchdog_ms
        } else if a == reg::ARM_TIMEOUT.addr {
            &mut self.arm_timeout_ms
        } else if a == reg::HOMING_TENSION_LIMIT.addr {
            &mut self.homing_tension_limit
        } else {
            return None;
        })
    }

    /// The raw value of a configuration register; `None` for any other register.
    pub fn get(&self, r: &Register) -> Option<i32> {
        let mut copy = *self;
        copy.slot(r).map(|v| *v)
    }

    /// Set a configuration register (range already checked); false if `r` is not one.
    pub fn set(&mut self, r: &Register, raw: i32) -> bool {
        match self.slot(r) {
            Some(v) => {
                *v = raw;
                true
            }
            None => false,
        }
    }

    /// Check the relations between registers: `HOME_LENGTH < TRAVEL_MIN < TRAVEL_MAX ≤`
    /// the cord length (µm), and `HOMING_TENSION_LIMIT ≤ TENSION_LIMIT` (a homing limit
    /// above the over-tension limit would never act).
    pub fn validate(&self, cord_length_um: i64) -> Result<(), Exception> {
        let ok = self.home_length < self.travel_min
            && self.travel_min < self.travel_max
            && i64::from(self.travel_max) <= cord_length_um
            && self.homing_tension_limit <= self.tension_limit;
        if ok {
            Ok(())
        } else {
            Err(Exception::IllegalDataValue)
        }
    }

    /// Cruise speed limit, m/s.
    pub fn max_velocity_si(&self) -> f64 {
        reg::MAX_VELOCITY.to_si(self.max_velocity)
    }

    /// Acceleration limit, m/s².
    pub fn max_accel_si(&self) -> f64 {
        reg::MAX_ACCEL.to_si(self.max_accel)
    }

    /// Stop deceleration, m/s².
    pub fn stop_decel_si(&self) -> f64 {
        reg::STOP_DECEL.to_si(self.stop_decel)
    }

    /// Tension limit, N.
    pub fn tension_limit_si(&self) -> f64 {
        reg::TENSION_LIMIT.to_si(self.tension_limit)
    }

    /// Homing tension limit, N.
    pub fn homing_tension_limit_si(&self) -> f64 {
        reg::HOMING_TENSION_LIMIT.to_si(self.homing_tension_limit)
    }

    /// Home length, m.
    pub fn home_length_si(&self) -> f64 {
        reg::HOME_LENGTH.to_si(self.home_length)
    }

    /// Travel limits, m.
    pub fn travel_si(&self) -> (f64, f64) {
        (
            reg::TRAVEL_MIN.to_si(self.travel_min),
            reg::TRAVEL_MAX.to_si(self.travel_max),
        )
    }

    /// Homing speed, m/s.
    pub fn homing_velocity_si(&self) -> f64 {
        reg::HOMING_VELOCITY.to_si(self.homing_velocity)
    }

    /// Stall tolerance, m.
    pub fn stall_tolerance_si(&self) -> f64 {
        reg::STALL_TOLERANCE.to_si(self.stall_tolerance)
    }

    /// Watchdog timeout, µs.
    pub fn watchdog_us(&self) -> u64 {
        u64::try_from(self.watchdog_ms).unwrap_or(0) * 1_000
    }

    /// Arming duration, µs.
    pub fn arm_timeout_us(&self) -> u64 {
        u64::try_from(self.arm_timeout_ms).unwrap_or(0) * 1_000
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_shared::registers::{Access, REGISTERS};

    #[test]
    fn defaults_are_consistent() {
        assert_eq!(Settings::default().validate(10_000_000), Ok(()));
        assert_eq!(
            Settings::default().validate(1_000_000),
            Err(Exception::IllegalDataValue)
        );
    }

    #[test]
    fn a_short_cord_cuts_the_default_travel() {
        assert_eq!(Settings::for_cord(10_000_000), Some(Settings::default()));
        assert_eq!(
            Settings::for_cord(1_500_000).map(|s| s.travel_max),
            Some(1_500_000)
        );
        assert_eq!(Settings::for_cord(100_000), None);
    }

    #[test]
    fn every_config_register_has_a_slot() {
        let actions = [
            reg::COMMAND.addr,
            reg::ARM_KEY.addr,
            reg::TARGET_LENGTH.addr,
        ];
        let mut s = Settings::default();
        for r in REGISTERS.iter().filter(|r| r.access == Access::ReadWrite) {
            let is_action = actions.contains(&r.addr);
            assert_eq!(s.get(r).is_some(), !is_action, "{}", r.name);
            assert_eq!(s.set(r, r.max), !is_action, "{}", r.name);
            if !is_action {
                assert_eq!(s.get(r), Some(r.max));
            }
        }
        assert_eq!(s.get(&reg::STATE), None);
    }
}
