use formwork_shared::registers as reg;
use formwork_shared::state::State;

use super::*;
use crate::fixtures::ring_plan;
use crate::layout::{layout, LayoutDefaults};
use crate::plan::StringSupport;
use crate::status::{STATUS_FIRST, STATUS_LAST};
use crate::validate::validate;

/// A Holding device's status words with tension `t` N.
fn holding(t: f64) -> DeviceStatus {
    let mut words = vec![0u16; usize::from(STATUS_LAST.last_addr() - STATUS_FIRST.addr + 1)];
    let at = |r: &reg::Register| usize::from(r.addr - STATUS_FIRST.addr);
    words[at(&reg::STATE)] = State::Holding as u16;
    let [hi, lo] = reg::i32_to_words(reg::TENSION.from_si(t).expect("tension in range"));
    words[at(&reg::TENSION)] = hi;
    words[at(&reg::TENSION) + 1] = lo;
    DeviceStatus::decode(&words)
}

/// A pour of `pour_s` s starting at 0.2 s (ending more than 0.2 s before the last
/// poll), polled from `from_s` on as `rig monitor` does: every `period_s` a poll
/// reads the devices in turn, `gap_s` apart, each seeing its string's expected
/// tension at the fill of its own instant plus `offset(unit, t)`. The plan, its
/// assignments and every poll's readings.
fn a_pour(
    from_s: f64,
    gap_s: f64,
    period_s: f64,
    pour_s: f64,
    offset: impl Fn(usize, f64) -> f64,
) -> (RigPlan, Vec<Assignment>, Vec<Vec<Reading>>) {
    let plan = ring_plan(4);
    let assignments = validate(&plan, &layout(&plan, &LayoutDefaults::default())).unwrap();
    let fill = |t: f64| ((t - 0.2) / pour_s).clamp(0.0, 1.0);
    let mut polls = Vec::new();
    let mut t = from_s;
    while t < 0.6 + pour_s {
        polls.push(
            assignments
                .iter()
                .enumerate()
                .map(|(i, a)| {
                    let at_s = t + gap_s * i as f64;
                    let s = plan.string(&a.support).unwrap();
                    Reading {
                        status: Some(holding(s.bridged_tension_n(fill(at_s)) + offset(i, at_s))),
                        at_s,
                    }
                })
                .collect(),
        );
        t += period_s + gap_s * assignments.len() as f64;
    }
    (plan, assignments, polls)
}

/// Every snapshot of [`a_pour`]`(…)` as the monitor takes them.
fn poll_a_pour(
    from_s: f64,
    gap_s: f64,
    period_s: f64,
    pour_s: f64,
    offset: impl Fn(usize, f64) -> f64,
) -> Vec<Snapshot> {
    let (plan, assignments, polls) = a_pour(from_s, gap_s, period_s, pour_s, offset);
    let mut pour = Pour::new();
    polls
        .iter()
        .map(|readings| pour.snapshot(&plan, &assignments, readings))
        .collect()
}

/// The strings of [`a_pour`]`(…)` off their expectation by more than the alarm band
/// when a poll is compared at one fill, as the monitor did before it stamped its
/// readings: the least-squares fill of the poll's tensions, ignoring their times.
fn off_at_one_fill_per_poll(gap_s: f64, period_s: f64, pour_s: f64) -> usize {
    let (plan, assignments, polls) = a_pour(0.0, gap_s, period_s, pour_s, |_, _| 0.0);
    let mut off = 0;
    for readings in &polls {
        let read: Vec<(&StringSupport, f64)> = assignments
            .iter()
            .zip(readings)
            .map(|(a, r)| {
                (
                    plan.string(&a.support).unwrap(),
                    r.status.as_ref().unwrap().tension_n,
                )
            })
            .collect();
        let cost = |f: f64| -> f64 {
            read.iter()
                .map(|(s, t)| (t - s.bridged_tension_n(f)).powi(2))
                .sum()
        };
        let f = (0..=200)
            .map(|k| f64::from(k) / 200.0)
            .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
            .unwrap();
        off += read
            .iter()
            .filter(|(s, t)| {
                let e = s.bridged_tension_n(f);
                (t - e).abs() > (ALARM_FRACTION * e).max(ALARM_FLOOR_N)
            })
            .count();
    }
    off
}

fn alarms(snaps: &[Snapshot]) -> Vec<&str> {
    snaps
        .iter()
        .flat_map(|s| s.alarms.iter().map(String::as_str))
        .collect()
}

#[test]
fn fill_is_recovered_from_consistent_tensions() {
    let plan = ring_plan(4);
    let samples = |f: f64| -> Vec<Sample> {
        plan.strings
            .iter()
            .map(|s| Sample {
                string: &s.id,
                tension_n: Some(s.bridged_tension_n(f)),
                at_s: 1.0,
            })
            .collect()
    };
    for f in [0.0, 0.13, 0.5, 0.77, 1.0] {
        let e = estimate_fill(&plan, &samples(f), 0.0).unwrap();
        assert!((e.fill - f).abs() <= 0.0025, "{f}: {e:?}");
        assert_eq!(e.at_s, 1.0);
    }
    let one_missing = [
        Sample {
            string: "S1",
            tension_n: None,
            at_s: 0.0,
        },
        Sample {
            string: "S2",
            tension_n: Some(plan.strings[1].bridged_tension_n(0.6)),
            at_s: 0.5,
        },
    ];
    let e = estimate_fill(&plan, &one_missing, 0.0).unwrap();
    assert!((e.fill - 0.6).abs() <= 0.0025);
    assert_eq!(e.at_s, 0.5, "only the strings read count for the time");
    assert_eq!(estimate_fill(&plan, &one_missing[..1], 0.0), None);
}

#[test]
fn readings_spread_over_a_rising_fill_are_each_read_at_their_own_fill() {
    let plan = ring_plan(4);
    // Fill 0.3 + 0.8/s·(t − 2), S1..S4 read at 1.85, 1.95, 2.05, 2.15 s.
    let truth = |t: f64| 0.3 + 0.8 * (t - 2.0);
    let samples: Vec<Sample> = plan
        .strings
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let at_s = 1.85 + 0.1 * i as f64;
            Sample {
                string: &s.id,
                tension_n: Some(s.bridged_tension_n(truth(at_s))),
                at_s,
            }
        })
        .collect();
    let e = estimate_fill(&plan, &samples, 0.8).unwrap();
    assert!((e.at_s - 2.0).abs() < 1e-12);
    assert!((e.fill - 0.3).abs() <= 0.0025, "{e:?}");
    for s in &samples {
        assert!((e.at(s.at_s) - truth(s.at_s)).abs() <= 0.0025);
    }
}

#[test]
fn one_string_off_its_expectation_does_not_drag_the_fill() {
    // Least squares would move the fill by 15·25 / Σ(2·T_full·f)² ≈ 0.12 at half fill.
    let plan = ring_plan(4);
    let samples: Vec<Sample> = plan
        .strings
        .iter()
        .map(|s| Sample {
            string: &s.id,
            tension_n: Some(s.bridged_tension_n(0.5) + if s.id == "S2" { 15.0 } else { 0.0 }),
            at_s: 0.0,
        })
        .collect();
    let e = estimate_fill(&plan, &samples, 0.0).unwrap();
    assert!((e.fill - 0.5).abs() <= 0.02, "{e:?}");
}

#[test]
fn a_fast_pour_read_slowly_raises_no_alarm_and_ends_full() {
    // 1 s pour, the four reads of a poll 100 ms apart (a loaded host or a slow bus).
    let snaps = poll_a_pour(0.0, 0.1, 0.1, 1.0, |_, _| 0.0);
    assert_eq!(alarms(&snaps), Vec::<&str>::new());
    let last = snaps.last().unwrap();
    assert!(last.fill >= 0.995, "{last:?}");
    let mid = snaps.iter().find(|s| s.fill > 0.3 && s.fill < 0.7).unwrap();
    assert!(
        (mid.fill_rate_per_s - 1.0).abs() <= 0.1,
        "mid-pour rate {}",
        mid.fill_rate_per_s
    );
    // The rate of the first poll into the pour averages over the time before it.
    for r in &mid.strings {
        assert!((r.fill - (r.at_s - 0.2)).abs() <= 0.03, "{r:?}");
    }
    // The same pour compared at one fill per poll: healthy strings alarm.
    assert!(off_at_one_fill_per_poll(0.1, 0.1, 1.0) > 0);
}

#[test]
fn a_string_off_its_expectation_mid_pour_alarms_alone() {
    for (dev, value) in [(1, 12.0), (3, -10.0)] {
        // From 0.8 s into a 1 s pour for 0.3 s (fill 0.8 to full), read 30 ms apart.
        let window = |t: f64| (1.0..1.3).contains(&t);
        let snaps = poll_a_pour(0.0, 0.03, 0.05, 1.0, |i, t| {
            if i == dev && window(t) {
                value
            } else {
                0.0
            }
        });
        let all = alarms(&snaps);
        let id = format!("W{}", dev + 1);
        assert!(
            all.iter()
                .any(|a| a.starts_with(&format!("{id} (S{}): tension", dev + 1))),
            "{value:+} N on {id}: {all:?}"
        );
        assert!(all.iter().all(|a| a.starts_with(&id)), "only {id}: {all:?}");
    }
}

#[test]
fn the_first_poll_mid_pour_fits_its_own_rate() {
    // The monitor starts once the pour is half done; no earlier poll gives a rate.
    let snaps = poll_a_pour(0.65, 0.1, 0.1, 1.0, |_, _| 0.0);
    assert_eq!(alarms(&snaps), Vec::<&str>::new());
    let first = &snaps[0];
    assert!((first.fill_rate_per_s - 1.0).abs() <= 0.05, "{first:?}");
    assert!((first.fill - (first.at_s - 0.2)).abs() <= 0.01, "{first:?}");
    // A single string cannot tell a rate: 0.
    let plan = ring_plan(4);
    let one = [Sample {
        string: "S3",
        tension_n: Some(plan.strings[2].bridged_tension_n(0.4)),
        at_s: 3.0,
    }];
    let e = estimate_fill_and_rate(&plan, &one).unwrap();
    assert_eq!(e.rate_per_s, 0.0);
    assert!((e.fill - 0.4).abs() <= 0.0025, "{e:?}");
}

#[test]
fn fill_is_estimated_across_a_level_not_computed() {
    let mut plan = ring_plan(3);
    for s in &mut plan.strings {
        s.tension_by_fill_n[1] = None;
    }
    for f in [0.12, 0.2, 0.27] {
        let samples: Vec<Sample> = plan
            .strings
            .iter()
            .map(|s| Sample {
                string: &s.id,
                tension_n: Some(s.bridged_tension_n(f)),
                at_s: 0.0,
            })
            .collect();
        let e = estimate_fill(&plan, &samples, 0.0).unwrap();
        assert!((e.fill - f).abs() <= 0.0025, "{f}: {e:?}");
        assert!(plan
            .strings
            .iter()
            .all(|s| s.expected_tension_n(f).is_none()));
    }
}
