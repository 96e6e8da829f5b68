//! Watching the pour: measured tension per string against the plan's expectation,
//! the fill progress inferred from the tensions, and alarms.
//!
//! The host cannot see the plaster, but every string's expected tension rises with
//! the fill in a known way, so the fill fraction is estimated as the one that best
//! explains all measured tensions together (least squares over a grid of fractions):
//!
//! ```text
//! f̂ = argmin_f Σ_i (T_i − E_i(f))²,  f ∈ {0, 0.005, …, 1}
//! ```
//!
//! E_i bridges a fill level the plan could not compute
//! ([`super::plan::StringSupport::bridged_tension_n`]), so the estimate stays
//! continuous across it; but no deviation alarm is raised next to such a level,
//! where the plan has no expectation (`expected_n` is `None`).

use serde::Serialize;

use super::plan::RigPlan;
use super::status::DeviceStatus;
use super::validate::Assignment;

/// Deviation from the expected tension that raises an alarm: this fraction of the
/// expectation, but never less than [`ALARM_FLOOR_N`].
pub const ALARM_FRACTION: f64 = 0.25;
/// The smallest tension deviation that raises an alarm, N.
pub const ALARM_FLOOR_N: f64 = 2.0;
/// Fraction of a device's rating at which its tension raises an alarm.
pub const RATING_ALARM: f64 = 0.9;

/// One string's reading.
#[derive(Clone, Debug, Serialize)]
pub struct StringReading {
    /// Device id.
    pub device: String,
    /// String id.
    pub string: String,
    /// Measured tension, N (`None` when the device did not answer).
    pub tension_n: Option<f64>,
    /// Expected tension at the estimated fill, N (`None` next to a fill level
    /// the plan did not compute).
    pub expected_n: Option<f64>,
    /// Device state.
    pub state: Option<String>,
}

/// One snapshot of the pour.
#[derive(Clone, Debug, Serialize)]
pub struct Snapshot {
    /// Estimated fill fraction, 0..=1.
    pub fill: f64,
    /// Per string.
    pub strings: Vec<StringReading>,
    /// What needs attention now.
    pub alarms: Vec<String>,
}

/// Estimate the fill fraction from the measured tensions (`None` = not read).
pub fn estimate_fill(plan: &RigPlan, measured: &[(&str, Option<f64>)]) -> f64 {
    let pairs: Vec<_> = measured
        .iter()
        .filter_map(|(id, t)| Some((plan.string(id)?, (*t)?)))
        .collect();
    if pairs.is_empty() {
        return 0.0;
    }
    let cost = |f: f64| -> f64 {
        pairs
            .iter()
            .map(|(s, t)| (t - s.bridged_tension_n(f)).powi(2))
            .sum()
    };
    (0..=200)
        .map(|k| f64::from(k) / 200.0)
        .fold((0.0, f64::INFINITY), |best, f| {
            let c = cost(f);
            if c < best.1 {
                (f, c)
            } else {
                best
            }
        })
        .0
}

/// A snapshot from the statuses of the assigned devices.
pub fn snapshot(
    plan: &RigPlan,
    assignments: &[Assignment],
    statuses: &[Option<DeviceStatus>],
) -> Snapshot {
    let strings: Vec<(&Assignment, Option<&DeviceStatus>)> = assignments
        .iter()
        .zip(statuses)
        .filter(|(a, _)| plan.string(&a.support).is_some())
        .map(|(a, s)| (a, s.as_ref()))
        .collect();
    let measured: Vec<(&str, Option<f64>)> = strings
        .iter()
        .map(|(a, s)| (a.support.as_str(), s.map(|s| s.tension_n)))
        .collect();
    let fill = estimate_fill(plan, &measured);
    let mut alarms = Vec::new();
    for (a, s) in assignments.iter().zip(statuses) {
        match s {
            None => alarms.push(format!("{}: no reply", a.device.id)),
            Some(s) if s.is_faulted() => alarms.push(format!("{}: Fault {}", a.device.id, s.fault)),
            Some(s) if s.tension_n >= RATING_ALARM * a.device.tension_rating_n => {
                alarms.push(format!(
                    "{}: tension {:.1} N is {:.0} % of its rating",
                    a.device.id,
                    s.tension_n,
                    100.0 * s.tension_n / a.device.tension_rating_n
                ))
            }
            Some(_) => {}
        }
    }
    let readings = strings
        .iter()
        .map(|(a, s)| {
            let expected = plan
                .string(&a.support)
                .and_then(|st| st.expected_tension_n(fill));
            if let (Some(t), Some(expected)) = (s.map(|s| s.tension_n), expected) {
                if (t - expected).abs() > (ALARM_FRACTION * expected).max(ALARM_FLOOR_N) {
                    alarms.push(format!(
                        "{} ({}): tension {t:.1} N, expected {expected:.1} N at {:.0} % fill",
                        a.device.id,
                        a.support,
                        fill * 100.0
                    ));
                }
            }
            StringReading {
                device: a.device.id.clone(),
                string: a.support.clone(),
                tension_n: s.map(|s| s.tension_n),
                expected_n: expected,
                state: s.map(|s| s.state.clone()),
            }
        })
        .collect();
    Snapshot {
        fill,
        strings: readings,
        alarms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::fixtures::ring_plan;

    #[test]
    fn fill_is_recovered_from_consistent_tensions() {
        let plan = ring_plan(4);
        for f in [0.0, 0.13, 0.5, 0.77, 1.0] {
            let measured: Vec<(&str, Option<f64>)> = plan
                .strings
                .iter()
                .map(|s| (s.id.as_str(), s.expected_tension_n(f)))
                .collect();
            assert!((estimate_fill(&plan, &measured) - f).abs() <= 0.0025, "{f}");
        }
        let one_missing = [
            ("S1", None),
            ("S2", plan.strings[1].expected_tension_n(0.6)),
        ];
        assert!((estimate_fill(&plan, &one_missing) - 0.6).abs() <= 0.0025);
        assert_eq!(estimate_fill(&plan, &[("S1", None)]), 0.0);
    }

    #[test]
    fn fill_is_estimated_across_a_level_not_computed() {
        let mut plan = ring_plan(3);
        for s in &mut plan.strings {
            s.tension_by_fill_n[1] = None;
        }
        for f in [0.12, 0.2, 0.27] {
            let measured: Vec<(&str, Option<f64>)> = plan
                .strings
                .iter()
                .map(|s| (s.id.as_str(), Some(s.bridged_tension_n(f))))
                .collect();
            assert!((estimate_fill(&plan, &measured) - f).abs() <= 0.0025, "{f}");
            assert!(plan
                .strings
                .iter()
                .all(|s| s.expected_tension_n(f).is_none()));
        }
    }
}
