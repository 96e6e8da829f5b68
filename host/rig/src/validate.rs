//! Checking a plan against a rig before anything moves: every support has exactly one
//! device of the right kind where the plan needs it, every length fits the device's
//! travel, every expected load is below its rating.

use super::description::{Device, DeviceKind, RigDescription};
use super::plan::RigPlan;

/// How far a device's mount may sit from where the plan needs it, m.
pub const MOUNT_TOLERANCE_M: f64 = 0.01;

/// One reason the rig cannot execute the plan.
#[derive(Clone, Debug, PartialEq)]
pub enum Violation {
    /// A plan string (or plane) that no device serves.
    Unassigned {
        /// `"string"` or `"plane"`.
        what: &'static str,
        /// Its id.
        id: String,
    },
    /// Two devices serve the same support.
    DoubleAssigned {
        /// The support id.
        id: String,
        /// The devices.
        devices: Vec<String>,
    },
    /// A device serves an id the plan does not have, or one of the other kind.
    UnknownSupport {
        /// The device.
        device: String,
        /// What it claims to serve.
        serves: String,
    },
    /// The device is not where the support needs it.
    Misplaced {
        /// The device.
        device: String,
        /// The support.
        id: String,
        /// Distance between mount and required position, m.
        offset_m: f64,
    },
    /// The set length is outside the device's travel.
    BeyondTravel {
        /// The device.
        device: String,
        /// The length the plan needs, m.
        length_m: f64,
        /// The device's shortest length, m.
        min_m: f64,
        /// The device's travel, m.
        travel_m: f64,
    },
    /// The expected tension or load reaches the device's rating.
    OverRating {
        /// The device.
        device: String,
        /// The highest expected tension or load over the fill, N.
        expected_n: f64,
        /// The device's rating, N.
        rating_n: f64,
    },
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Violation::Unassigned { what, id } => write!(f, "{what} {id} has no device"),
            Violation::DoubleAssigned { id, devices } => {
                write!(f, "{id} is served by several devices ({})", devices.join(", "))
            }
            Violation::UnknownSupport { device, serves } => {
                write!(f, "device {device} serves {serves:?}, which the plan does not have for its kind")
            }
            Violation::Misplaced { device, id, offset_m } => write!(
                f,
                "device {device} is mounted {:.1} mm from where {id} needs it (tolerance {:.0} mm)",
                offset_m * 1e3,
                MOUNT_TOLERANCE_M * 1e3
            ),
            Violation::BeyondTravel { device, length_m, min_m, travel_m } => write!(
                f,
                "device {device}: length {length_m:.4} m is outside its travel {min_m:.4}..{travel_m:.4} m"
            ),
            Violation::OverRating { device, expected_n, rating_n } => write!(
                f,
                "device {device}: expected {expected_n:.1} N is not below its rating {rating_n:.1} N"
            ),
        }
    }
}

/// What one device is to do under a validated plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    /// The device (a copy of its description).
    pub device: Device,
    /// The string or plane id it sets.
    pub support: String,
    /// The length to set, m: a string's unloaded length, a plane's height above base.
    pub target_m: f64,
    /// The expected tension (load) at full fill, N.
    pub expected_full_n: f64,
}

/// The plan's demand on one device: where, how long, how much load.
struct Need<'a> {
    id: &'a str,
    kind: DeviceKind,
    position_m: [f64; 3],
    length_m: f64,
    full_n: f64,
    peak_n: f64,
}

fn needs<'a>(plan: &'a RigPlan) -> Vec<Need<'a>> {
    let strings = plan.strings.iter().map(|s| Need {
        id: &s.id,
        kind: DeviceKind::Winch,
        position_m: s.anchor_m,
        length_m: s.unloaded_length_m,
        full_n: s.tension_full_n,
        peak_n: s
            .tension_by_fill_n
            .iter()
            .flatten()
            .fold(s.tension_full_n, |a, &b| a.max(b)),
    });
    let planes = plan.planes.iter().map(|p| Need {
        id: &p.id,
        kind: DeviceKind::Actuator,
        position_m: [p.origin_m[0], p.origin_m[1], plan.frame.base_z_m],
        length_m: p.height_above_base_m,
        full_n: p.load_full_n,
        peak_n: p.load_full_n,
    });
    strings.chain(planes).collect()
}

/// Check `plan` against `rig`; the assignments in plan order, or every violation.
pub fn validate(plan: &RigPlan, rig: &RigDescription) -> Result<Vec<Assignment>, Vec<Violation>> {
    let mut violations = Vec::new();
    let needs = needs(plan);
    for d in &rig.devices {
        let known = d
            .serves
            .as_deref()
            .is_some_and(|s| needs.iter().any(|n| n.id == s && n.kind == d.kind));
        match &d.serves {
            Some(s) if !known => violations.push(Violation::UnknownSupport {
                device: d.id.clone(),
                serves: s.clone(),
            }),
            _ => {}
        }
    }
    let mut assignments = Vec::new();
    for need in &needs {
        let devices: Vec<&Device> = rig
            .devices
            .iter()
            .filter(|d| d.kind == need.kind && d.serves.as_deref() == Some(need.id))
            .collect();
        let device = match devices.as_slice() {
            [] => {
                violations.push(Violation::Unassigned {
                    what: match need.kind {
                        DeviceKind::Winch => "string",
                        DeviceKind::Actuator => "plane",
                    },
                    id: need.id.to_string(),
                });
                continue;
            }
            [one] => *one,
            many => {
                violations.push(Violation::DoubleAssigned {
                    id: need.id.to_string(),
                    devices: many.iter().map(|d| d.id.clone()).collect(),
                });
                continue;
            }
        };
        let offset_m = distance(device.mount_m, need.position_m);
        if offset_m > MOUNT_TOLERANCE_M {
            violations.push(Violation::Misplaced {
                device: device.id.clone(),
                id: need.id.to_string(),
                offset_m,
            });
        }
        if !(need.length_m >= device.min_length_m && need.length_m <= device.travel_m) {
            violations.push(Violation::BeyondTravel {
                device: device.id.clone(),
                length_m: need.length_m,
                min_m: device.min_length_m,
                travel_m: device.travel_m,
            });
        }
        if need.peak_n >= device.tension_rating_n {
            violations.push(Violation::OverRating {
                device: device.id.clone(),
                expected_n: need.peak_n,
                rating_n: device.tension_rating_n,
            });
        }
        assignments.push(Assignment {
            device: device.clone(),
            support: need.id.to_string(),
            target_m: need.length_m,
            expected_full_n: need.full_n,
        });
    }
    if violations.is_empty() {
        Ok(assignments)
    } else {
        Err(violations)
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}
