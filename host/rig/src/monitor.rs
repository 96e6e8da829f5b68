//! Watching the pour: the fill tracked through the pour from every string's tension
//! ([`track`], a grid Bayes filter over fill and pour rate), each string's measured
//! tension against the plan's expectation at the tracked fill of the instant it was
//! read, and alarms.
//!
//! One poll reads the devices one after another, tens of milliseconds apart, while the
//! fill keeps rising, so reading `i` (tension `T_i`, read at `t_i` s) is compared with
//! the expectation at `f(t_i) = clamp(f̂ + ṙ·(t_i − t̄), 0, 1)`, where `f̂` is the
//! tracked fill at the poll's mean reading time `t̄` and `ṙ` the tracked rate.
//!
//! Alarms, each named by [`AlarmKind`]:
//! - a device in Fault, or one that did not answer;
//! - a tension at [`RATING_ALARM`] of its device's rating or more;
//! - a tension off its expectation by more than [`ALARM_FRACTION`] of it and more
//!   than [`ALARM_FLOOR_N`] (none next to a fill level the plan did not compute, where
//!   `expected_n` is `None`; the tracker bridges such a level);
//! - the fill stalled: under way (5 % quantile ≥ [`UNDER_WAY`]), not full (95 %
//!   quantile ≤ 1 − [`UNDER_WAY`]), the tracker at least [`ALARM_PROBABILITY`] sure that
//!   it rises slower than [`track::SLOW_FACTOR`] times the plan's rate, and so for at
//!   least the time the plan takes to pour [`STALL_VOLUME`] of the volume;
//! - the fill ahead of the plan: under way and not full, and the tracker at least
//!   [`ALARM_PROBABILITY`] sure that it rises faster than [`track::FAST_FACTOR`] times
//!   the plan's rate.
//!
//! Neither fill alarm is raised while the belief is ambiguous (the readings fit
//! several fills), which the snapshot says instead.

use serde::Serialize;

use super::plan::RigPlan;
use super::status::DeviceStatus;
use super::validate::Assignment;

pub mod track;

pub use track::{FillBelief, FillMode, FillTracker, Observation};

/// Deviation from the expected tension that raises an alarm: this fraction of the
/// expectation, but never less than [`ALARM_FLOOR_N`].
pub const ALARM_FRACTION: f64 = 0.25;
/// The smallest tension deviation that raises an alarm, N.
pub const ALARM_FLOOR_N: f64 = 2.0;
/// Fraction of a device's rating at which its tension raises an alarm.
pub const RATING_ALARM: f64 = 0.9;
/// How sure the tracker must be of a slow or fast pour to raise its alarm.
pub const ALARM_PROBABILITY: f64 = 0.9;
/// A pour is under way once the fill's 5 % quantile reaches this fraction, and not yet
/// full while its 95 % quantile stays this far below 1.
pub const UNDER_WAY: f64 = 0.05;
/// A stall is alarmed once it lasted as long as the plan takes to pour this fraction
/// of the volume.
pub const STALL_VOLUME: f64 = 0.05;
/// The fill rate assumed for a plan without a fill volume, fraction per s (one volume
/// a minute); such a plan raises no fill-rate alarm.
pub const FALLBACK_RATE_PER_S: f64 = 1.0 / 60.0;

/// One device's status read and when it was sampled.
#[derive(Clone, Debug)]
pub struct Reading {
    /// The status (`None` when the device did not answer).
    pub status: Option<DeviceStatus>,
    /// When the registers were read, s since the monitor started.
    pub at_s: f64,
}

/// What an alarm is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AlarmKind {
    /// A device is in Fault.
    Fault,
    /// A device did not answer.
    NoReply,
    /// A tension near its device's rating.
    Rating,
    /// A tension off its expectation at the tracked fill.
    Deviation,
    /// The fill stopped rising mid-pour.
    Stalled,
    /// The fill rises faster than the plan assumes.
    Ahead,
}

/// One alarm.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Alarm {
    /// What it is about.
    pub kind: AlarmKind,
    /// The device it concerns (`None` for the fill alarms).
    pub device: Option<String>,
    /// What to tell the crew, e.g. `W2 (S2): tension 14.1 N, expected 3.2 N at 40 % fill`.
    pub message: String,
}

impl std::fmt::Display for Alarm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// One string's reading.
#[derive(Clone, Debug, Serialize)]
pub struct StringReading {
    /// Device id.
    pub device: String,
    /// String id.
    pub string: String,
    /// Measured tension, N (`None` when the device did not answer).
    pub tension_n: Option<f64>,
    /// When it was read, s since the monitor started.
    pub at_s: f64,
    /// Tracked fill fraction when it was read, 0..=1.
    pub fill: f64,
    /// Expected tension at that fill, N (`None` next to a fill level the plan did
    /// not compute).
    pub expected_n: Option<f64>,
    /// Device state.
    pub state: Option<String>,
}

/// One snapshot of the pour.
#[derive(Clone, Debug, Serialize)]
pub struct Snapshot {
    /// The poll's mean reading time, s since the monitor started.
    pub at_s: f64,
    /// Tracked fill fraction at `at_s` (the most probable mode's median), 0..=1.
    pub fill: f64,
    /// 5 % quantile of the fill fraction.
    pub fill_low: f64,
    /// 95 % quantile of the fill fraction.
    pub fill_high: f64,
    /// Tracked fill rate, fraction per s.
    pub fill_rate_per_s: f64,
    /// The readings fit several fills (listed in `modes`) and cannot tell them apart.
    pub ambiguous: bool,
    /// The fills the readings support, most probable first.
    pub modes: Vec<FillMode>,
    /// Per string.
    pub strings: Vec<StringReading>,
    /// What needs attention now.
    pub alarms: Vec<Alarm>,
}

/// The pour as the monitor follows it from poll to poll.
#[derive(Clone, Debug)]
pub struct Pour {
    tracker: FillTracker,
    /// The plan's fill rate, fraction per s (`None`: no fill volume).
    planned_per_s: Option<f64>,
    /// Since when (s) the fill has been rising slower than the plan.
    slow_since: Option<f64>,
}

impl Pour {
    /// Nothing seen yet of the pour `plan` describes.
    pub fn new(plan: &RigPlan) -> Self {
        let planned_per_s = plan
            .fill
            .planned_fill_rate_per_s()
            .filter(|r| r.is_finite() && *r > 0.0);
        Self {
            tracker: FillTracker::new(planned_per_s.unwrap_or(FALLBACK_RATE_PER_S)),
            planned_per_s,
            slow_since: None,
        }
    }

    /// A snapshot from the readings of the assigned devices (same order): the tracker
    /// updated with every planned string's tension, each compared with its
    /// expectation at the tracked fill of its own instant, and the alarms.
    pub fn snapshot(
        &mut self,
        plan: &RigPlan,
        assignments: &[Assignment],
        readings: &[Reading],
    ) -> Snapshot {
        let strings: Vec<_> = assignments
            .iter()
            .zip(readings)
            .filter_map(|(a, r)| Some((a, r, plan.string(&a.support)?)))
            .collect();
        let observations: Vec<Observation> = strings
            .iter()
            .filter_map(|(_, r, s)| {
                Some(Observation {
                    string: s,
                    tension_n: r.status.as_ref()?.tension_n,
                    at_s: r.at_s,
                })
            })
            .collect();
        let at_s = if observations.is_empty() {
            mean(readings.iter().map(|r| r.at_s))
        } else {
            mean(observations.iter().map(|o| o.at_s))
        };
        let belief = self.tracker.update(at_s, &observations);
        let mut alarms = Vec::new();
        for (a, r) in assignments.iter().zip(readings) {
            let device = |kind, message| Alarm {
                kind,
                device: Some(a.device.id.clone()),
                message,
            };
            match &r.status {
                None => alarms.push(device(
                    AlarmKind::NoReply,
                    format!("{}: no reply", a.device.id),
                )),
                Some(s) if s.is_faulted() => alarms.push(device(
                    AlarmKind::Fault,
                    format!("{}: Fault {}", a.device.id, s.fault),
                )),
                Some(s) if s.tension_n >= RATING_ALARM * a.device.tension_rating_n => {
                    alarms.push(device(
                        AlarmKind::Rating,
                        format!(
                            "{}: tension {:.1} N is {:.0} % of its rating",
                            a.device.id,
                            s.tension_n,
                            100.0 * s.tension_n / a.device.tension_rating_n
                        ),
                    ))
                }
                Some(_) => {}
            }
        }
        let readings = strings
            .iter()
            .map(|(a, r, st)| {
                let f = self.tracker.fill_at(r.at_s);
                let expected = st.expected_tension_n(f);
                let tension = r.status.as_ref().map(|s| s.tension_n);
                if let (Some(t), Some(expected)) = (tension, expected) {
                    if (t - expected).abs() > (ALARM_FRACTION * expected).max(ALARM_FLOOR_N) {
                        alarms.push(Alarm {
                            kind: AlarmKind::Deviation,
                            device: Some(a.device.id.clone()),
                            message: format!(
                                "{} ({}): tension {t:.1} N, expected {expected:.1} N at {:.0} % fill",
                                a.device.id,
                                a.support,
                                f * 100.0
                            ),
                        });
                    }
                }
                StringReading {
                    device: a.device.id.clone(),
                    string: a.support.clone(),
                    tension_n: tension,
                    at_s: r.at_s,
                    fill: f,
                    expected_n: expected,
                    state: r.status.as_ref().map(|s| s.state.clone()),
                }
            })
            .collect();
        alarms.extend(self.fill_alarms(&belief));
        Snapshot {
            at_s: belief.at_s,
            fill: belief.fill,
            fill_low: belief.low,
            fill_high: belief.high,
            fill_rate_per_s: belief.rate_per_s,
            ambiguous: belief.ambiguous,
            modes: belief.modes,
            strings: readings,
            alarms,
        }
    }

    /// The stalled and ahead alarms of `belief` (the module's rules).
    fn fill_alarms(&mut self, belief: &FillBelief) -> Option<Alarm> {
        let planned = self.planned_per_s?;
        let pouring =
            !belief.ambiguous && belief.low >= UNDER_WAY && belief.high <= 1.0 - UNDER_WAY;
        let slow = pouring && belief.p_slow >= ALARM_PROBABILITY;
        self.slow_since = match self.slow_since {
            Some(since) if slow => Some(since),
            _ => slow.then_some(belief.at_s),
        };
        let stalled_s = self.slow_since.map_or(0.0, |since| belief.at_s - since);
        let message = if slow && stalled_s >= STALL_VOLUME / planned {
            (
                AlarmKind::Stalled,
                format!(
                    "fill stalled at {:.0} % for {:.1} s (rising {:.2} %/s, the plan pours {:.2} %/s)",
                    belief.fill * 100.0,
                    stalled_s,
                    belief.rate_per_s * 100.0,
                    planned * 100.0
                ),
            )
        } else if pouring && belief.p_fast >= ALARM_PROBABILITY {
            (
                AlarmKind::Ahead,
                format!(
                    "fill ahead of the plan at {:.0} %: rising {:.2} %/s, the plan assumes {:.2} %/s",
                    belief.fill * 100.0,
                    belief.rate_per_s * 100.0,
                    planned * 100.0
                ),
            )
        } else {
            return None;
        };
        Some(Alarm {
            kind: message.0,
            device: None,
            message: message.1,
        })
    }
}

/// The mean of `xs` (0 when there are none).
fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (n, sum) = xs.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

#[cfg(test)]
mod tests;
