//! `rig.toml` as a person reads and edits it: every value rounded to the
//! resolution that field has on the rig, and a comment on every field naming
//! its unit.
//!
//! The resolutions: a value the controller holds in a register is rounded to
//! that register's count (lengths µm, speeds µm/s, accelerations µm/s², forces
//! mN, times ms), so what the file says is what the controller gets; a mount
//! position is set by hand to 0.1 mm (a mount within
//! [`crate::validate::MOUNT_TOLERANCE_M`] is accepted); the spool geometry to
//! the µm, except the spool radius, to the nm: an actuator's radius is its lead
//! / 2π, which no round number of µm is. Rounding to steps of `1/n` units is
//! `round(x · n) / n`, the double nearest a whole number of steps, whose
//! shortest decimal form (the one TOML is written with) has no more digits
//! than the step; rounding again changes nothing, so a written file parses
//! back to the rounded rig.

use super::{ClientConfig, Device, MotionConfig, RigDescription};

/// Steps per unit: µm per m (lengths, speeds, accelerations).
const UM: f64 = 1e6;
/// Mount-position steps (0.1 mm) per m.
const MOUNT: f64 = 1e4;
/// Spool-radius steps (nm) per m.
const NM: f64 = 1e9;
/// mN per N.
const MN: f64 = 1e3;
/// ms per s.
const MS: f64 = 1e3;

/// `x` rounded to a whole number of steps, `per_unit` of them in one unit:
/// `round(x · per_unit) / per_unit`, dividing by the exact integer so the
/// result is the double nearest that decimal (non-finite values unchanged, so
/// the check still names them).
fn to_step(x: f64, per_unit: f64) -> f64 {
    if x.is_finite() {
        (x * per_unit).round() / per_unit
    } else {
        x
    }
}

/// The comment written after each field: its unit and resolution, by
/// `section.key` (devices under `device`).
const COMMENTS: &[(&str, &str)] = &[
    ("bus.baud", "bit/s"),
    ("bus.parity", "none | even | odd"),
    ("bus.stop_bits", "1 or 2"),
    ("motion.max_velocity_m_s", "m/s, to the µm/s"),
    ("motion.max_accel_m_s2", "m/s², to the µm/s²"),
    ("motion.stop_decel_m_s2", "m/s², to the µm/s²"),
    ("motion.homing_velocity_m_s", "m/s, to the µm/s"),
    ("motion.stall_tolerance_m", "m, to the µm"),
    ("motion.watchdog_s", "s, to the ms"),
    ("motion.arm_timeout_s", "s, to the ms"),
    ("motion.verify_tolerance_m", "m, to the µm"),
    (
        "motion.homing_tension_limit_n",
        "N, to the mN; never homes a cord pulling more",
    ),
    ("client.reply_timeout_s", "s, to the ms"),
    ("client.retries", "further attempts after a failed request"),
    (
        "client.backoff_s",
        "s, to the ms; doubled for each next retry",
    ),
    ("client.operation_timeout_s", "s, to the ms"),
    ("client.reboot_recoveries", "re-homings after a reboot"),
    ("device.id", "name in tables and messages"),
    ("device.unit", "Modbus unit id, 1..=247"),
    ("device.kind", "winch | actuator"),
    (
        "device.serves",
        "the plan's string (winch) or plane (actuator)",
    ),
    ("device.mount_m", "m, rig frame (z up), to 0.1 mm"),
    (
        "device.spool_radius_m",
        "m, to the nm; core radius (winch) or lead / 2π (actuator)",
    ),
    ("device.cord_diameter_m", "m, to the µm; 0 for an actuator"),
    (
        "device.steps_per_rev",
        "microsteps per spool (screw) revolution",
    ),
    ("device.travel_m", "m, to the µm; longest length it sets"),
    ("device.tension_rating_n", "N, to the mN; the tension limit"),
    ("device.drum_width_m", "m, to the µm; between the flanges"),
    ("device.cord_length_m", "m, to the µm; cord on the spool"),
    (
        "device.encoder_counts_per_rev",
        "encoder counts per revolution",
    ),
    ("device.home_length_m", "m, to the µm; the home end stop"),
    ("device.min_length_m", "m, to the µm; shortest length"),
];

/// The comment of `key` in `section`, if it has one.
pub(super) fn comment(section: &str, key: &str) -> Option<&'static str> {
    let full = format!("{section}.{key}");
    COMMENTS.iter().find(|(k, _)| *k == full).map(|(_, c)| *c)
}

impl MotionConfig {
    fn rounded(&self) -> Self {
        Self {
            max_velocity_m_s: to_step(self.max_velocity_m_s, UM),
            max_accel_m_s2: to_step(self.max_accel_m_s2, UM),
            stop_decel_m_s2: to_step(self.stop_decel_m_s2, UM),
            homing_velocity_m_s: to_step(self.homing_velocity_m_s, UM),
            stall_tolerance_m: to_step(self.stall_tolerance_m, UM),
            watchdog_s: to_step(self.watchdog_s, MS),
            arm_timeout_s: to_step(self.arm_timeout_s, MS),
            verify_tolerance_m: to_step(self.verify_tolerance_m, UM),
            homing_tension_limit_n: to_step(self.homing_tension_limit_n, MN),
        }
    }
}

impl ClientConfig {
    fn rounded(&self) -> Self {
        Self {
            reply_timeout_s: to_step(self.reply_timeout_s, MS),
            backoff_s: to_step(self.backoff_s, MS),
            operation_timeout_s: to_step(self.operation_timeout_s, MS),
            ..self.clone()
        }
    }
}

impl Device {
    fn rounded(&self) -> Self {
        Self {
            mount_m: self.mount_m.map(|x| to_step(x, MOUNT)),
            spool_radius_m: to_step(self.spool_radius_m, NM),
            cord_diameter_m: to_step(self.cord_diameter_m, UM),
            travel_m: to_step(self.travel_m, UM),
            tension_rating_n: to_step(self.tension_rating_n, MN),
            drum_width_m: to_step(self.drum_width_m, UM),
            cord_length_m: self.cord_length_m.map(|x| to_step(x, UM)),
            home_length_m: to_step(self.home_length_m, UM),
            min_length_m: to_step(self.min_length_m, UM),
            ..self.clone()
        }
    }
}

impl RigDescription {
    /// The description with every value at its field's resolution (the module
    /// doc lists them): what [`RigDescription::to_toml`] writes.
    pub fn rounded(&self) -> Self {
        Self {
            bus: self.bus.clone(),
            motion: self.motion.rounded(),
            client: self.client.rounded(),
            devices: self.devices.iter().map(Device::rounded).collect(),
        }
    }

    /// The description as TOML, [rounded](RigDescription::rounded), with the
    /// unit of every field in a comment after it.
    pub fn to_toml(&self) -> String {
        let plain = toml::to_string(&self.rounded()).unwrap_or_default();
        let mut out = String::from(
            "# formwork rig description: SI units (the suffix of each key says which),\n\
             # positions in the plan's rig frame. Edit to match the real hardware.\n\n",
        );
        let mut section = String::new();
        for line in plain.lines() {
            let trimmed = line.trim();
            if let Some(name) = trimmed
                .strip_prefix("[[")
                .and_then(|s| s.strip_suffix("]]"))
                .or_else(|| trimmed.strip_prefix('[').and_then(|s| s.strip_suffix(']')))
            {
                section = name.to_string();
                out.push_str(line);
            } else if let Some((key, _)) = line.split_once(" = ") {
                match comment(&section, key.trim()) {
                    Some(c) => out.push_str(&format!("{line}  # {c}")),
                    None => out.push_str(line),
                }
            } else {
                out.push_str(line);
            }
            out.push('\n');
        }
        out
    }
}
