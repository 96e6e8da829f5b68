//! Watching the pour: measured tension per string against the plan's expectation at
//! the moment it was read, the fill progress inferred from the tensions, and alarms.
//!
//! The host cannot see the plaster, but every string's expected tension `E_i(f)` rises
//! with the fill fraction `f` in a known way. One poll reads the devices one after
//! another, tens of milliseconds apart, while the fill keeps rising, so reading `i`
//! (tension `T_i`, sampled at `t_i` s) is compared with the fill at its own time,
//! taken as linear in time across the poll about the poll's mean reading time `t̄`:
//!
//! ```text
//! f(t) = clamp(f̂ + ḟ·(t − t̄), 0, 1)
//! f̂    = argmin_f Σ_i ρ(T_i − E_i(clamp(f + ḟ·(t_i − t̄), 0, 1))),  f ∈ {0, 0.005, …, 1}
//! ρ(r) = r²/2 for |r| ≤ δ, δ·(|r| − δ/2) beyond  (Huber, δ = HUBER_N)
//! ```
//!
//! The Huber loss is least squares among the strings that agree, but one string off
//! its expectation — the fault the monitor is there to catch — pulls on the estimate
//! with a bounded force instead of dragging it (and the healthy strings' expectations)
//! along. The fill rate `ḟ` (1/s) comes from the estimates of successive polls,
//! `ḟ = max(0, (f̂_k − f̂_{k−1}) / (t̄_k − t̄_{k−1}))` (plaster does not flow out): a
//! poll is estimated with the previous rate, the rate is updated from that estimate,
//! and the poll is estimated once more with it ([`Pour::update`]). The first poll,
//! which may come in mid-pour, fits `f̂` and `ḟ` together from its own spread of
//! reading times ([`estimate_fill_and_rate`]).
//!
//! E_i bridges a fill level the plan could not compute
//! ([`super::plan::StringSupport::bridged_tension_n`]), so the estimate stays
//! continuous across it; but no deviation alarm is raised next to such a level,
//! where the plan has no expectation (`expected_n` is `None`).

use serde::Serialize;

use super::plan::{RigPlan, StringSupport};
use super::status::DeviceStatus;
use super::validate::Assignment;

/// Deviation from the expected tension that raises an alarm: this fraction of the
/// expectation, but never less than [`ALARM_FLOOR_N`].
pub const ALARM_FRACTION: f64 = 0.25;
/// The smallest tension deviation that raises an alarm, N.
pub const ALARM_FLOOR_N: f64 = 2.0;
/// Fraction of a device's rating at which its tension raises an alarm.
pub const RATING_ALARM: f64 = 0.9;
/// δ of the fill estimate's Huber loss, N: residuals within it count as squares,
/// beyond it linearly (half the alarm floor, well above load-cell noise).
pub const HUBER_N: f64 = 0.5 * ALARM_FLOOR_N;

/// One device's status read and when it was sampled.
#[derive(Clone, Debug)]
pub struct Reading {
    /// The status (`None` when the device did not answer).
    pub status: Option<DeviceStatus>,
    /// When the registers were read, s since the monitor started.
    pub at_s: f64,
}

/// One string's measured tension and when it was read.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// String id.
    pub string: &'a str,
    /// Measured tension, N (`None`: not read).
    pub tension_n: Option<f64>,
    /// When it was read, s.
    pub at_s: f64,
}

/// The fill as one poll sees it: `fill` at `at_s`, rising at `rate_per_s`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FillEstimate {
    /// Fill fraction at `at_s`, 0..=1.
    pub fill: f64,
    /// Fill rate, fraction per s (≥ 0).
    pub rate_per_s: f64,
    /// The poll's mean reading time, s.
    pub at_s: f64,
}

impl FillEstimate {
    /// Fill fraction at time `t_s` (s), 0..=1.
    pub fn at(&self, t_s: f64) -> f64 {
        (self.fill + self.rate_per_s * (t_s - self.at_s)).clamp(0.0, 1.0)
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
    /// Estimated fill fraction when it was read, 0..=1.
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
    /// Estimated fill fraction at the poll's mean reading time, 0..=1.
    pub fill: f64,
    /// Estimated fill rate, fraction per s.
    pub fill_rate_per_s: f64,
    /// The poll's mean reading time, s since the monitor started.
    pub at_s: f64,
    /// Per string.
    pub strings: Vec<StringReading>,
    /// What needs attention now.
    pub alarms: Vec<String>,
}

fn huber(r: f64) -> f64 {
    let a = r.abs();
    if a <= HUBER_N {
        0.5 * r * r
    } else {
        HUBER_N * (a - 0.5 * HUBER_N)
    }
}

/// The fill at the samples' mean time that best explains their tensions (the
/// module's `f̂`), the fill rising at `rate_per_s` across them; `None` when no
/// sample of a planned string has a tension.
pub fn estimate_fill(plan: &RigPlan, samples: &[Sample], rate_per_s: f64) -> Option<FillEstimate> {
    Fit::new(plan, samples).map(|f| f.best_fill(rate_per_s.max(0.0)).0)
}

/// Fill and rate together from one poll alone, when no earlier poll gives the rate:
/// the pair `(f̂, ḟ)`, `ḟ ∈ {0, 0.02, …, MAX_RATE_PER_S}`, of least Huber cost (the
/// smaller rate on a tie, so that readings that cannot tell — one string, a full
/// pour — give rate 0); `None` when no sample of a planned string has a tension.
pub fn estimate_fill_and_rate(plan: &RigPlan, samples: &[Sample]) -> Option<FillEstimate> {
    let fit = Fit::new(plan, samples)?;
    let steps = (MAX_RATE_PER_S / 0.02).round() as u32;
    let best = (1..=steps)
        .map(|k| fit.best_fill(f64::from(k) * 0.02))
        .fold(fit.best_fill(0.0), first_least);
    Some(best.0)
}

/// Of two (estimate, cost) pairs the one of less cost, the first on a tie.
fn first_least(best: (FillEstimate, f64), e: (FillEstimate, f64)) -> (FillEstimate, f64) {
    if e.1 < best.1 {
        e
    } else {
        best
    }
}

/// The fastest pour [`estimate_fill_and_rate`] considers, fill fraction per s (a
/// cast fills in minutes; the simulator's fastest test pours in a second).
pub const MAX_RATE_PER_S: f64 = 4.0;

/// The planned strings that were read, with their tensions and times.
struct Fit<'a> {
    read: Vec<(&'a StringSupport, f64, f64)>,
    at_s: f64,
}

impl<'a> Fit<'a> {
    fn new(plan: &'a RigPlan, samples: &[Sample]) -> Option<Self> {
        let read: Vec<_> = samples
            .iter()
            .filter_map(|s| Some((plan.string(s.string)?, s.tension_n?, s.at_s)))
            .collect();
        if read.is_empty() {
            return None;
        }
        let at_s = read.iter().map(|r| r.2).sum::<f64>() / read.len() as f64;
        Some(Self { read, at_s })
    }

    /// The grid fill of least Huber cost at `rate_per_s`, and that cost.
    fn best_fill(&self, rate_per_s: f64) -> (FillEstimate, f64) {
        let at = |k: u32| {
            let e = FillEstimate {
                fill: f64::from(k) / 200.0,
                rate_per_s,
                at_s: self.at_s,
            };
            let cost = self
                .read
                .iter()
                .map(|(s, t, at)| huber(t - s.bridged_tension_n(e.at(*at))))
                .sum::<f64>();
            (e, cost)
        };
        (1..=200).map(at).fold(at(0), first_least)
    }
}

/// The pour as the monitor follows it from poll to poll: the last estimate.
#[derive(Clone, Debug, Default)]
pub struct Pour {
    last: Option<FillEstimate>,
}

impl Pour {
    /// Nothing seen yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// This poll's fill estimate (the module's two passes), remembered for the next
    /// poll. Without a single tension the fill stays where it was last seen.
    pub fn update(&mut self, plan: &RigPlan, samples: &[Sample]) -> FillEstimate {
        let Some(prev) = self.last else {
            return match estimate_fill_and_rate(plan, samples) {
                Some(e) => *self.last.insert(e),
                None => FillEstimate {
                    fill: 0.0,
                    rate_per_s: 0.0,
                    at_s: mean_time(samples),
                },
            };
        };
        let Some(first) = estimate_fill(plan, samples, prev.rate_per_s) else {
            return FillEstimate {
                fill: prev.fill,
                rate_per_s: 0.0,
                at_s: mean_time(samples),
            };
        };
        let dt = first.at_s - prev.at_s;
        let rate = if dt > 0.0 {
            ((first.fill - prev.fill) / dt).max(0.0)
        } else {
            prev.rate_per_s
        };
        let e = estimate_fill(plan, samples, rate).unwrap_or(first);
        *self.last.insert(e)
    }

    /// A snapshot from the readings of the assigned devices (same order), each
    /// string's tension compared with its expectation at the fill when it was read.
    pub fn snapshot(
        &mut self,
        plan: &RigPlan,
        assignments: &[Assignment],
        readings: &[Reading],
    ) -> Snapshot {
        let strings: Vec<(&Assignment, &Reading)> = assignments
            .iter()
            .zip(readings)
            .filter(|(a, _)| plan.string(&a.support).is_some())
            .collect();
        let samples: Vec<Sample> = strings
            .iter()
            .map(|(a, r)| Sample {
                string: &a.support,
                tension_n: r.status.as_ref().map(|s| s.tension_n),
                at_s: r.at_s,
            })
            .collect();
        let fill = self.update(plan, &samples);
        let mut alarms = Vec::new();
        for (a, r) in assignments.iter().zip(readings) {
            match &r.status {
                None => alarms.push(format!("{}: no reply", a.device.id)),
                Some(s) if s.is_faulted() => {
                    alarms.push(format!("{}: Fault {}", a.device.id, s.fault))
                }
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
            .map(|(a, r)| {
                let f = fill.at(r.at_s);
                let expected = plan
                    .string(&a.support)
                    .and_then(|st| st.expected_tension_n(f));
                let tension = r.status.as_ref().map(|s| s.tension_n);
                if let (Some(t), Some(expected)) = (tension, expected) {
                    if (t - expected).abs() > (ALARM_FRACTION * expected).max(ALARM_FLOOR_N) {
                        alarms.push(format!(
                            "{} ({}): tension {t:.1} N, expected {expected:.1} N at {:.0} % fill",
                            a.device.id,
                            a.support,
                            f * 100.0
                        ));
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
        Snapshot {
            fill: fill.fill,
            fill_rate_per_s: fill.rate_per_s,
            at_s: fill.at_s,
            strings: readings,
            alarms,
        }
    }
}

fn mean_time(samples: &[Sample]) -> f64 {
    if samples.is_empty() {
        0.0
    } else {
        samples.iter().map(|s| s.at_s).sum::<f64>() / samples.len() as f64
    }
}

#[cfg(test)]
mod tests;
