//! The `[motion]` and `[client]` sections of `rig.toml`, and the configuration
//! registers they become on each controller.

use formwork_shared::registers as reg;
use serde::{Deserialize, Serialize};

use super::description::{Device, RigDescription};

/// The register default of `r` in SI units.
pub(super) fn reg_si(r: &reg::Register) -> f64 {
    r.to_si(r.default)
}

/// Motion and safety settings, written to every controller before it moves (SI; the
/// defaults are the register defaults of the firmware).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotionConfig {
    /// Cruise speed, m/s.
    pub max_velocity_m_s: f64,
    /// Acceleration and deceleration of moves, m/s².
    pub max_accel_m_s2: f64,
    /// Deceleration of safety stops, m/s².
    pub stop_decel_m_s2: f64,
    /// Reel-in speed while homing, m/s.
    pub homing_velocity_m_s: f64,
    /// Largest commanded-vs-encoder difference before a Stall fault, m.
    pub stall_tolerance_m: f64,
    /// Comm-loss watchdog: without a valid frame for this long a moving, armed or
    /// holding controller stops and faults, s (default 5: time to start `rig status`
    /// or `rig monitor` after `rig apply`; keep it short where motion is dangerous).
    pub watchdog_s: f64,
    /// How long an arming (and a finished move) stays valid, s.
    pub arm_timeout_s: f64,
    /// Largest |measured − planned| length accepted when verifying a plan, m.
    pub verify_tolerance_m: f64,
    /// Homing interlock, N: a device whose cord pulls more than this is never homed
    /// (the firmware refuses Home and stops a homing move that meets it; the host
    /// refuses first, exit 6). Above the tension of a slack cord, below any load a cast
    /// puts on it; at most every device's `tension_rating_n`.
    pub homing_tension_limit_n: f64,
}

impl Default for MotionConfig {
    fn default() -> Self {
        Self {
            max_velocity_m_s: reg_si(&reg::MAX_VELOCITY),
            max_accel_m_s2: reg_si(&reg::MAX_ACCEL),
            stop_decel_m_s2: reg_si(&reg::STOP_DECEL),
            homing_velocity_m_s: reg_si(&reg::HOMING_VELOCITY),
            stall_tolerance_m: reg_si(&reg::STALL_TOLERANCE),
            watchdog_s: 5.0,
            arm_timeout_s: reg::ARM_TIMEOUT.to_si(reg::ARM_TIMEOUT.max),
            verify_tolerance_m: 0.5e-3,
            homing_tension_limit_n: reg_si(&reg::HOMING_TENSION_LIMIT),
        }
    }
}

/// Request timing of the host.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClientConfig {
    /// How long to wait for a reply beyond its wire time, s (default 0.1). A
    /// controller answers within a poll period after the request's t3.5 silence, but
    /// the reply also waits for a USB adapter's latency timer (16 ms by default on
    /// FTDI, each way) and for the scheduler of a loaded host — or, with `hil_sim`,
    /// for the simulated controller's own process, which at a load of 12 on 2 cores
    /// answered up to 46 ms late. A margin this short there made whole rounds of
    /// attempts time out; the longer wait costs time only when a reply is lost.
    pub reply_timeout_s: f64,
    /// Further attempts after a failed request (default 6).
    pub retries: u32,
    /// Wait before the first retry, doubled for each next one, s (default 0.002).
    pub backoff_s: f64,
    /// How long a whole homing or move may take before the host gives up, s
    /// (default 120).
    pub operation_timeout_s: f64,
    /// How many times a device that rebooted during an operation is re-homed and
    /// re-applied before the host gives up (default 2).
    pub reboot_recoveries: u32,
}

impl Default for ClientConfig {
    fn default() -> Self {
        Self {
            reply_timeout_s: 0.1,
            retries: 6,
            backoff_s: 0.002,
            operation_timeout_s: 120.0,
            reboot_recoveries: 2,
        }
    }
}

impl MotionConfig {
    pub(super) fn check(&self) -> Vec<String> {
        let fields = [
            ("max_velocity_m_s", self.max_velocity_m_s),
            ("max_accel_m_s2", self.max_accel_m_s2),
            ("stop_decel_m_s2", self.stop_decel_m_s2),
            ("homing_velocity_m_s", self.homing_velocity_m_s),
            ("stall_tolerance_m", self.stall_tolerance_m),
            ("watchdog_s", self.watchdog_s),
            ("arm_timeout_s", self.arm_timeout_s),
            ("verify_tolerance_m", self.verify_tolerance_m),
            ("homing_tension_limit_n", self.homing_tension_limit_n),
        ];
        fields
            .iter()
            .filter(|(_, v)| !(v.is_finite() && *v > 0.0))
            .map(|(f, v)| format!("motion.{f} {v} must be positive"))
            .collect()
    }
}

impl ClientConfig {
    pub(super) fn check(&self) -> Vec<String> {
        let fields = [
            ("reply_timeout_s", self.reply_timeout_s),
            ("backoff_s", self.backoff_s),
            ("operation_timeout_s", self.operation_timeout_s),
        ];
        fields
            .iter()
            .filter(|(_, v)| !(v.is_finite() && *v > 0.0))
            .map(|(f, v)| format!("client.{f} {v} must be positive"))
            .collect()
    }
}

impl RigDescription {
    /// The raw configuration register values for `device` (settings from
    /// `[motion]`, its own travel and rating, and `plan_id`), in register order
    /// `PLAN_ID..=HOMING_TENSION_LIMIT`; the error names the first value out of its
    /// range.
    pub fn config_words(&self, device: &Device, plan_id: i32) -> Result<Vec<u16>, String> {
        let m = &self.motion;
        if m.homing_tension_limit_n > device.tension_rating_n {
            return Err(format!(
                "device {}: motion.homing_tension_limit_n {} N exceeds its tension_rating_n {} N",
                device.id, m.homing_tension_limit_n, device.tension_rating_n
            ));
        }
        let values: [(&reg::Register, f64); 13] = [
            (&reg::PLAN_ID, f64::from(plan_id)),
            (&reg::MAX_VELOCITY, m.max_velocity_m_s),
            (&reg::MAX_ACCEL, m.max_accel_m_s2),
            (&reg::STOP_DECEL, m.stop_decel_m_s2),
            (&reg::TENSION_LIMIT, device.tension_rating_n),
            (&reg::TRAVEL_MIN, device.min_length_m),
            (&reg::TRAVEL_MAX, device.travel_m),
            (&reg::HOME_LENGTH, device.home_length_m),
            (&reg::HOMING_VELOCITY, m.homing_velocity_m_s),
            (&reg::STALL_TOLERANCE, m.stall_tolerance_m),
            (&reg::WATCHDOG_TIMEOUT, m.watchdog_s),
            (&reg::ARM_TIMEOUT, m.arm_timeout_s),
            (&reg::HOMING_TENSION_LIMIT, m.homing_tension_limit_n),
        ];
        let mut words = Vec::new();
        for (r, si) in values {
            let raw = r.from_si(si).ok_or_else(|| {
                format!(
                    "device {}: {} = {si} is outside {}..={} ({})",
                    device.id,
                    r.name,
                    r.to_si(r.min),
                    r.to_si(r.max),
                    r.unit.symbol()
                )
            })?;
            match r.kind {
                reg::Kind::U16 => words.push(raw as u16),
                reg::Kind::I32 => words.extend(reg::i32_to_words(raw)),
            }
        }
        Ok(words)
    }
}
