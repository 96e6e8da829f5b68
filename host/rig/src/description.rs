//! The rig description (`rig.toml`): the serial bus and the devices on it.
//!
//! ```toml
//! [bus]
//! baud = 115200
//! parity = "none"        # none | even | odd
//! stop_bits = 2          # optional: 2 without parity, 1 with (11 bits a character)
//!
//! [[device]]
//! id = "W1"
//! unit = 1               # Modbus unit id, 1..=247
//! kind = "winch"         # winch | actuator
//! serves = "S1"          # the plan's string (winch) or plane (actuator) id
//! mount_m = [0.1, 0.0, 0.4]
//! spool_radius_m = 0.02
//! cord_diameter_m = 0.0015
//! steps_per_rev = 3200
//! travel_m = 1.5
//! tension_rating_n = 200.0
//! ```
//!
//! Units: metres and newtons (suffixes say so), positions in the rig frame of the plan.
//! An actuator is a lead-screw axis: its `spool_radius_m` is the equivalent radius
//! lead / 2π (travel per revolution = 2π·r) and its `cord_diameter_m` is 0; its
//! length is the plate height above the frame base.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use formwork_shared::registers as reg;

use super::settings::reg_si;
pub use super::settings::{ClientConfig, MotionConfig};
use formwork_shared::spool::{Drive, Spool, SpoolError};
use serde::{Deserialize, Serialize};

/// A whole rig: one RS-485 bus and its devices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigDescription {
    /// The serial line.
    pub bus: BusConfig,
    /// Motion and safety settings written to every controller.
    #[serde(default)]
    pub motion: MotionConfig,
    /// How the host talks to the bus.
    #[serde(default)]
    pub client: ClientConfig,
    /// Winches and actuators (`[[device]]` tables).
    #[serde(rename = "device", default)]
    pub devices: Vec<Device>,
}

/// Serial line settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BusConfig {
    /// Baud rate, bit/s.
    pub baud: u32,
    /// Parity bit.
    pub parity: Parity,
    /// Stop bits (1 or 2); when absent, 2 without parity and 1 with, so that every
    /// character is 11 bits as the Modbus serial line specification asks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_bits: Option<u8>,
}

/// Serial parity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Parity {
    /// No parity bit.
    None,
    /// Even parity.
    Even,
    /// Odd parity.
    Odd,
}

impl BusConfig {
    /// Stop bits in effect (see [`BusConfig::stop_bits`]).
    pub fn effective_stop_bits(&self) -> u8 {
        self.stop_bits.unwrap_or(match self.parity {
            Parity::None => 2,
            _ => 1,
        })
    }

    /// Bits on the wire per character: start + 8 data + parity + stop (10 or 11).
    pub fn bits_per_char(&self) -> u32 {
        1 + 8 + u32::from(self.parity != Parity::None) + u32::from(self.effective_stop_bits())
    }

    /// Time one character takes on the wire, s.
    pub fn char_time_s(&self) -> f64 {
        f64::from(self.bits_per_char()) / f64::from(self.baud)
    }

    /// The silence that ends a frame, s: 3.5 characters, and the specification's fixed
    /// 1.75 ms above 19200 baud.
    pub fn t35_s(&self) -> f64 {
        if self.baud > 19_200 {
            1.75e-3
        } else {
            3.5 * self.char_time_s()
        }
    }

    /// Wire time of a request of `req` bytes and its reply of `resp` bytes: both
    /// frames, the t3.5 silence after which the server may answer, and the t3.5
    /// before the next request, s — the floor of one request cycle on this bus.
    pub fn round_trip_wire_s(&self, req: usize, resp: usize) -> f64 {
        (req + resp) as f64 * self.char_time_s() + 2.0 * self.t35_s()
    }
}

/// What a device moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceKind {
    /// A spool paying out a string's cord.
    Winch,
    /// A linear axis setting a plane's height.
    Actuator,
}

impl std::fmt::Display for DeviceKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DeviceKind::Winch => "winch",
            DeviceKind::Actuator => "actuator",
        })
    }
}

/// One winch or actuator controller on the bus.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Device {
    /// Name used in tables and messages, e.g. `"W1"`.
    pub id: String,
    /// Modbus unit id, 1..=247.
    pub unit: u8,
    /// Winch or actuator.
    pub kind: DeviceKind,
    /// The plan support it sets: a string id (winch) or plane id (actuator).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub serves: Option<String>,
    /// Mount position, rig frame, m: the cord exit of a winch, the foot of an actuator.
    pub mount_m: [f64; 3],
    /// Spool radius at the core (winch) or lead / 2π (actuator), m.
    pub spool_radius_m: f64,
    /// Cord diameter, m (layer build-up on the spool); 0 for an actuator.
    #[serde(default)]
    pub cord_diameter_m: f64,
    /// Motor microsteps per spool (or screw) revolution.
    pub steps_per_rev: u32,
    /// Usable travel from home, m: the longest length it can set.
    pub travel_m: f64,
    /// Rated tension (winch) or load (actuator), N; the controller's tension limit.
    pub tension_rating_n: f64,
    /// Drum width between the flanges, m (winch; default 0.04).
    #[serde(default = "default_drum_width")]
    pub drum_width_m: f64,
    /// Cord on the spool, m (default: travel + 0.25 m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cord_length_m: Option<f64>,
    /// Encoder counts per drum revolution (default: `steps_per_rev`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_counts_per_rev: Option<u32>,
    /// Paid-out length at which the home end stop closes, m (default 0.05).
    #[serde(default = "default_home_length")]
    pub home_length_m: f64,
    /// Shortest length the device may be set to, m (default 0.1); above
    /// `home_length_m`.
    #[serde(default = "default_min_length")]
    pub min_length_m: f64,
}

pub(super) fn default_drum_width() -> f64 {
    0.04
}

pub(super) fn default_home_length() -> f64 {
    reg_si(&reg::HOME_LENGTH)
}

pub(super) fn default_min_length() -> f64 {
    reg_si(&reg::TRAVEL_MIN)
}

/// Cord diameter and drum width that make a lead screw a one-layer "spool": the
/// radius never grows over the travel, so length is linear in turns.
const ACTUATOR_CORD_M: f64 = 1e-6;
const ACTUATOR_WIDTH_M: f64 = 1e3;

impl Device {
    /// Cord on the spool, m.
    pub fn cord_length(&self) -> f64 {
        self.cord_length_m.unwrap_or(self.travel_m + 0.25)
    }

    /// Encoder counts per revolution.
    pub fn counts_per_rev(&self) -> u32 {
        self.encoder_counts_per_rev.unwrap_or(self.steps_per_rev)
    }

    /// The length ↔ microstep kinematics of this device (the one the firmware runs).
    pub fn drive(&self) -> Result<Drive, SpoolError> {
        let spool = match self.kind {
            DeviceKind::Winch => Spool::new(
                self.spool_radius_m,
                self.drum_width_m,
                self.cord_diameter_m,
                self.cord_length(),
            )?,
            DeviceKind::Actuator => Spool::new(
                self.spool_radius_m - ACTUATOR_CORD_M / 2.0,
                ACTUATOR_WIDTH_M,
                ACTUATOR_CORD_M,
                self.cord_length(),
            )?,
        };
        Drive::new(spool, self.steps_per_rev)
    }
}

/// Why a rig description was refused.
#[derive(Debug, thiserror::Error)]
pub enum RigDescriptionError {
    /// Reading or writing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not TOML or not shaped like a rig description.
    #[error("{}: not a valid rig description: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// Well-formed but wrong; every problem found is listed.
    #[error("{}: invalid rig description: {}", path.display(), problems.join("; "))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Each problem, naming the device.
        problems: Vec<String>,
    },
}

impl RigDescription {
    /// Parse and check a description; `path` only labels errors.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, RigDescriptionError> {
        let rig: RigDescription =
            toml::from_str(text).map_err(|e| RigDescriptionError::Syntax {
                path: path.to_path_buf(),
                message: e.to_string().trim_end().to_string(),
            })?;
        let problems = rig.check();
        if problems.is_empty() {
            Ok(rig)
        } else {
            Err(RigDescriptionError::Invalid {
                path: path.to_path_buf(),
                problems,
            })
        }
    }

    /// Read and check `rig.toml`.
    pub fn load(path: &Path) -> Result<Self, RigDescriptionError> {
        let text = std::fs::read_to_string(path).map_err(|source| RigDescriptionError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Check the [rounded](RigDescription::rounded) description, then write
    /// it atomically ([`RigDescription::to_toml`]).
    pub fn save(&self, path: &Path) -> Result<(), RigDescriptionError> {
        let problems = self.rounded().check();
        if !problems.is_empty() {
            return Err(RigDescriptionError::Invalid {
                path: path.to_path_buf(),
                problems,
            });
        }
        formwork_atomic::write_atomic(path, self.to_toml().as_bytes()).map_err(|source| {
            RigDescriptionError::Io {
                path: path.to_path_buf(),
                source,
            }
        })
    }

    /// Every problem with the description itself (independent of any plan).
    pub fn check(&self) -> Vec<String> {
        let mut p = Vec::new();
        if self.bus.baud < 300 || self.bus.baud > 4_000_000 {
            p.push(format!(
                "bus.baud {} is outside 300..=4000000",
                self.bus.baud
            ));
        }
        if let Some(s) = self.bus.stop_bits {
            if s != 1 && s != 2 {
                p.push(format!("bus.stop_bits {s} must be 1 or 2"));
            }
        }
        p.extend(self.motion.check());
        p.extend(self.client.check());
        if self.devices.is_empty() {
            p.push("no [[device]] on the bus".into());
        }
        let (mut ids, mut units) = (BTreeSet::new(), BTreeSet::new());
        for d in &self.devices {
            let name = &d.id;
            if name.trim().is_empty() {
                p.push(format!("device with unit {}: empty id", d.unit));
            } else if !ids.insert(name.clone()) {
                p.push(format!("device {name}: duplicate id"));
            }
            if !(1..=247).contains(&d.unit) {
                p.push(format!(
                    "device {name}: unit id {} is outside 1..=247",
                    d.unit
                ));
            } else if !units.insert(d.unit) {
                p.push(format!("device {name}: unit id {} is used twice", d.unit));
            }
            if d.mount_m.iter().any(|x| !x.is_finite()) {
                p.push(format!("device {name}: mount_m is not finite"));
            }
            for (field, v) in [
                ("spool_radius_m", d.spool_radius_m),
                ("travel_m", d.travel_m),
                ("tension_rating_n", d.tension_rating_n),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    p.push(format!("device {name}: {field} {v} must be positive"));
                }
            }
            if !(d.cord_diameter_m.is_finite() && d.cord_diameter_m >= 0.0) {
                p.push(format!(
                    "device {name}: cord_diameter_m {} must not be negative",
                    d.cord_diameter_m
                ));
            }
            if d.steps_per_rev == 0 {
                p.push(format!("device {name}: steps_per_rev must be positive"));
            }
            if !(d.home_length_m > 0.0 && d.home_length_m < d.min_length_m) {
                p.push(format!(
                    "device {name}: home_length_m {} must be positive and below min_length_m {}",
                    d.home_length_m, d.min_length_m
                ));
            }
            if !(d.min_length_m < d.travel_m && d.travel_m <= d.cord_length()) {
                p.push(format!(
                    "device {name}: needs min_length_m {} < travel_m {} <= cord length {}",
                    d.min_length_m,
                    d.travel_m,
                    d.cord_length()
                ));
            }
            if d.kind == DeviceKind::Winch && d.cord_diameter_m <= 0.0 {
                p.push(format!(
                    "device {name}: a winch needs a positive cord_diameter_m"
                ));
            }
            if let Err(e) = d.drive() {
                p.push(format!("device {name}: spool rejected: {e:?}"));
            }
        }
        p
    }

    /// The device with this unit id.
    pub fn device_by_unit(&self, unit: u8) -> Option<&Device> {
        self.devices.iter().find(|d| d.unit == unit)
    }
}

#[cfg(test)]
mod tests;
mod written;
