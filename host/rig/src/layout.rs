//! From a plan to the rig that can execute it: where each winch and actuator goes,
//! and a starting `rig.toml` to edit to the workshop's real hardware.

use super::description::{
    default_drum_width, default_home_length, default_min_length, BusConfig, ClientConfig, Device,
    DeviceKind, MotionConfig, Parity, RigDescription,
};
use super::plan::RigPlan;

/// Hardware assumed for a starting description (edit the written file to match the
/// real devices).
#[derive(Clone, Debug, PartialEq)]
pub struct LayoutDefaults {
    /// Baud rate, bit/s (default 115200).
    pub baud: u32,
    /// Winch spool core radius, m (default 0.02).
    pub spool_radius_m: f64,
    /// Cord diameter, m (default 0.0015).
    pub cord_diameter_m: f64,
    /// Actuator lead per revolution, m (default 0.005).
    pub actuator_lead_m: f64,
    /// Microsteps per revolution (default 3200: 200-step motor at 1/16).
    pub steps_per_rev: u32,
    /// Rating as a multiple of the highest expected load (default 2).
    pub rating_margin: f64,
    /// Travel as a multiple of the set length (default 1.25).
    pub travel_margin: f64,
}

impl Default for LayoutDefaults {
    fn default() -> Self {
        Self {
            baud: 115_200,
            spool_radius_m: 0.02,
            cord_diameter_m: 0.0015,
            actuator_lead_m: 0.005,
            steps_per_rev: 3200,
            rating_margin: 2.0,
            travel_margin: 1.25,
        }
    }
}

/// The smallest value of the 1–2–5 series (…, 10, 20, 50, 100, …) that is ≥ `x` > 0:
/// the ratings devices are sold in.
fn round_up_125(x: f64) -> f64 {
    let decade = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|v| *v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * decade)
}

/// Round `x` up to the next multiple of `step`.
fn round_up(x: f64, step: f64) -> f64 {
    (x / step).ceil() * step
}

/// Home end stop and shortest target (m) of a device that is to set `length_m`: the
/// firmware's defaults (home 50 mm, shortest 100 mm) when the length allows them,
/// else 40 % and 80 % of the length to the micrometre — a string from a frame just
/// above the model is short, and a starting rig must be able to set it (the end stop
/// is then mounted to match).
fn home_and_min(length_m: f64) -> (f64, f64) {
    let (home, min) = (default_home_length(), default_min_length());
    if length_m >= min {
        return (home, min);
    }
    let um = |x: f64| (x * 1e6).floor() / 1e6;
    (um(0.4 * length_m), um(0.8 * length_m))
}

/// The optional device fields at their documented defaults.
fn device_defaults() -> Device {
    Device {
        id: String::new(),
        unit: 0,
        kind: DeviceKind::Winch,
        serves: None,
        mount_m: [0.0; 3],
        spool_radius_m: 0.0,
        cord_diameter_m: 0.0,
        steps_per_rev: 0,
        travel_m: 0.0,
        tension_rating_n: 0.0,
        drum_width_m: default_drum_width(),
        cord_length_m: None,
        encoder_counts_per_rev: None,
        home_length_m: default_home_length(),
        min_length_m: default_min_length(),
    }
}

/// A starting rig for `plan`: one winch per string at its anchor, one actuator per
/// plane on the frame base below the plane's origin, unit ids 1, 2, … in plan order;
/// travel is the set length × margin rounded up to 0.25 m, the rating the highest
/// expected load × margin rounded up in the 1–2–5 series (at least 10 N), home and
/// shortest length the firmware's defaults or, for a shorter set length, 40 % and
/// 80 % of it; every value at the resolution `rig.toml` is written with
/// ([`RigDescription::rounded`]).
pub fn layout(plan: &RigPlan, defaults: &LayoutDefaults) -> RigDescription {
    let mut devices = Vec::new();
    for (i, s) in plan.strings.iter().enumerate() {
        let peak = s
            .tension_by_fill_n
            .iter()
            .flatten()
            .fold(s.tension_full_n, |a, &b| a.max(b));
        let (home_length_m, min_length_m) = home_and_min(s.unloaded_length_m);
        devices.push(Device {
            id: format!("W{}", i + 1),
            unit: 0,
            kind: DeviceKind::Winch,
            serves: Some(s.id.clone()),
            mount_m: s.anchor_m,
            spool_radius_m: defaults.spool_radius_m,
            cord_diameter_m: defaults.cord_diameter_m,
            steps_per_rev: defaults.steps_per_rev,
            travel_m: round_up(s.unloaded_length_m * defaults.travel_margin, 0.25),
            tension_rating_n: round_up_125((peak * defaults.rating_margin).max(10.0)),
            home_length_m,
            min_length_m,
            ..device_defaults()
        });
    }
    for (i, p) in plan.planes.iter().enumerate() {
        let (home_length_m, min_length_m) = home_and_min(p.height_above_base_m);
        devices.push(Device {
            id: format!("A{}", i + 1),
            unit: 0,
            kind: DeviceKind::Actuator,
            serves: Some(p.id.clone()),
            mount_m: [p.origin_m[0], p.origin_m[1], plan.frame.base_z_m],
            spool_radius_m: defaults.actuator_lead_m / std::f64::consts::TAU,
            cord_diameter_m: 0.0,
            steps_per_rev: defaults.steps_per_rev,
            travel_m: round_up(p.height_above_base_m * defaults.travel_margin, 0.25),
            tension_rating_n: round_up_125((p.load_full_n * defaults.rating_margin).max(10.0)),
            home_length_m,
            min_length_m,
            ..device_defaults()
        });
    }
    for (unit, d) in (1u8..).zip(devices.iter_mut()) {
        d.unit = unit;
    }
    RigDescription {
        bus: BusConfig {
            baud: defaults.baud,
            parity: Parity::None,
            stop_bits: None,
        },
        motion: MotionConfig::default(),
        client: ClientConfig::default(),
        devices,
    }
    .rounded()
}

/// A human-readable table of where to mount each device (mm, N).
pub fn layout_table(rig: &RigDescription) -> String {
    let mut out = format!(
        "{:<6} {:>4} {:<9} {:<8} {:>9} {:>9} {:>9} {:>9} {:>9}\n",
        "device", "unit", "kind", "serves", "x mm", "y mm", "z mm", "travel mm", "rating N"
    );
    for d in &rig.devices {
        out += &format!(
            "{:<6} {:>4} {:<9} {:<8} {:>9.1} {:>9.1} {:>9.1} {:>9.0} {:>9.0}\n",
            d.id,
            d.unit,
            d.kind.to_string(),
            d.serves.as_deref().unwrap_or("-"),
            d.mount_m[0] * 1e3,
            d.mount_m[1] * 1e3,
            d.mount_m[2] * 1e3,
            d.travel_m * 1e3,
            d.tension_rating_n
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratings_round_up_in_the_125_series() {
        assert_eq!(round_up_125(10.0), 10.0);
        assert_eq!(round_up_125(11.0), 20.0);
        assert_eq!(round_up_125(20.1), 50.0);
        assert_eq!(round_up_125(51.0), 100.0);
        assert_eq!(round_up_125(0.3), 0.5);
    }

    #[test]
    fn short_lengths_get_a_shorter_home_and_minimum_and_validate() {
        let defaults = (default_home_length(), default_min_length());
        assert!((defaults.0 - 0.05).abs() < 1e-12 && (defaults.1 - 0.1).abs() < 1e-12);
        assert_eq!(home_and_min(defaults.1), defaults);
        assert_eq!(home_and_min(0.7), defaults);
        let short = 0.042_087_5;
        let (home, min) = home_and_min(short);
        assert!(home <= 0.4 * short && home > 0.4 * short - 1e-6, "{home}");
        assert!(min <= 0.8 * short && min > 0.8 * short - 1e-6, "{min}");

        let mut plan = crate::fixtures::ring_plan(2);
        plan.strings[1].unloaded_length_m = short;
        let plan = plan.seal();
        let rig = layout(&plan, &LayoutDefaults::default());
        // The register default 100 000 µm, written as the decimal 0.1 m.
        assert_eq!(rig.devices[0].min_length_m, 0.1);
        assert_eq!(rig.devices[1].min_length_m, min);
        let assignments = crate::validate::validate(&plan, &rig).unwrap();
        assert_eq!(assignments[1].target_m, short);
    }
}
