use formwork_shared::registers as reg;
use formwork_shared::state::State;

use super::*;
use crate::fixtures::{ring_plan, with_pour_seconds};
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
/// poll) on [`ring_plan`]`(4)`, polled from `from_s` on as `rig monitor` does: every
/// `period_s` a poll reads the devices in turn, `gap_s` apart, each seeing its
/// string's expected tension at the fill of its own instant plus `offset(unit, t)`.
/// The plan, its assignments and every poll's readings.
fn a_pour(
    from_s: f64,
    gap_s: f64,
    period_s: f64,
    pour_s: f64,
    offset: impl Fn(usize, f64) -> f64,
) -> (RigPlan, Vec<Assignment>, Vec<Vec<Reading>>) {
    a_pour_of(
        ring_plan(4),
        from_s,
        gap_s,
        period_s,
        |t| ((t - 0.2) / pour_s).clamp(0.0, 1.0),
        0.6 + pour_s,
        offset,
    )
}

/// [`a_pour`] of `plan` with the fill `fill(t)`, polled until `to_s`.
fn a_pour_of(
    plan: RigPlan,
    from_s: f64,
    gap_s: f64,
    period_s: f64,
    fill: impl Fn(f64) -> f64,
    to_s: f64,
    offset: impl Fn(usize, f64) -> f64,
) -> (RigPlan, Vec<Assignment>, Vec<Vec<Reading>>) {
    let assignments = validate(&plan, &layout(&plan, &LayoutDefaults::default())).unwrap();
    let mut polls = Vec::new();
    let mut t = from_s;
    while t < to_s {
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
    watch(&plan, &assignments, &polls)
}

/// Every snapshot of `polls` as the monitor takes them.
fn watch(plan: &RigPlan, assignments: &[Assignment], polls: &[Vec<Reading>]) -> Vec<Snapshot> {
    let mut pour = Pour::new(plan);
    polls
        .iter()
        .map(|readings| pour.snapshot(plan, assignments, readings))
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

/// Every snapshot of a pour `fill(t)` on [`ring_plan`]`(4)` assuming a 15 s pour,
/// polled every 0.25 s until `to_s`, the strings read 20 ms apart.
fn watch_a_ring_assuming_15_s(fill: impl Fn(f64) -> f64, to_s: f64) -> Vec<Snapshot> {
    let plan = with_pour_seconds(ring_plan(4), 15.0);
    let (plan, assignments, polls) = a_pour_of(plan, 0.0, 0.02, 0.25, fill, to_s, |_, _| 0.0);
    watch(&plan, &assignments, &polls)
}

/// The snapshots with an alarm of `kind`.
fn with_alarm(snaps: &[Snapshot], kind: AlarmKind) -> Vec<&Snapshot> {
    snaps
        .iter()
        .filter(|s| s.alarms.iter().any(|a| a.kind == kind))
        .collect()
}

fn alarms(snaps: &[Snapshot]) -> Vec<&str> {
    snaps
        .iter()
        .flat_map(|s| s.alarms.iter().map(|a| a.message.as_str()))
        .collect()
}

#[test]
fn a_fast_pour_read_slowly_raises_no_alarm_and_ends_full() {
    // 1 s pour, the four reads of a poll 100 ms apart (a loaded host or a slow bus).
    let snaps = poll_a_pour(0.0, 0.1, 0.1, 1.0, |_, _| 0.0);
    assert_eq!(alarms(&snaps), Vec::<&str>::new());
    let last = snaps.last().unwrap();
    assert!(last.fill >= 0.99, "{last:?}");
    let mid = snaps.iter().find(|s| s.fill > 0.4 && s.fill < 0.7).unwrap();
    assert!(
        (mid.fill_rate_per_s - 1.0).abs() <= 0.25,
        "mid-pour rate {}",
        mid.fill_rate_per_s
    );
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
        assert!(snaps
            .iter()
            .flat_map(|s| &s.alarms)
            .all(|a| a.kind == AlarmKind::Deviation && a.device.as_deref() == Some(&id)));
    }
}

#[test]
fn a_monitor_started_mid_pour_follows_it_without_alarms() {
    // The monitor starts once the pour is half done.
    let snaps = poll_a_pour(0.65, 0.1, 0.1, 1.0, |_, _| 0.0);
    assert_eq!(alarms(&snaps), Vec::<&str>::new());
    for s in &snaps {
        let truth = (s.at_s - 0.2).clamp(0.0, 1.0);
        assert!((s.fill - truth).abs() <= 0.03, "{s:?}");
        assert!(!s.ambiguous, "{s:?}");
    }
}

#[test]
fn a_stalled_pour_alarms_once_the_stall_lasts() {
    // A 15 s pour stalled from 6.2 s (40 %) to 12.2 s, polled every 0.25 s.
    let pour = |t: f64| ((t.min(6.2) + (t - 12.2).max(0.0) - 0.2) / 15.0).clamp(0.0, 1.0);
    let snaps = watch_a_ring_assuming_15_s(pour, 22.0);
    let stalled = with_alarm(&snaps, AlarmKind::Stalled);
    assert!(!stalled.is_empty(), "{:?}", alarms(&snaps));
    // Raised once the stall lasted the 0.75 s the plan takes for 5 % of the volume,
    // and only during it.
    assert!(
        stalled.iter().all(|s| (7.0..12.6).contains(&s.at_s)),
        "{stalled:?}"
    );
    assert!(stalled.iter().any(|s| s.at_s < 8.5), "{stalled:?}");
    let message = &stalled[0].alarms[0].message;
    assert!(message.starts_with("fill stalled at 40 %"), "{message}");
    assert!(alarms(&snaps).iter().all(|a| a.starts_with("fill stalled")));
}

#[test]
fn a_pour_faster_than_the_plan_alarms_ahead() {
    // Poured in 5 s where the plan assumes 15 s.
    let snaps = watch_a_ring_assuming_15_s(|t| ((t - 0.2) / 5.0).clamp(0.0, 1.0), 8.0);
    let ahead = with_alarm(&snaps, AlarmKind::Ahead);
    assert!(!ahead.is_empty(), "{:?}", alarms(&snaps));
    assert!(
        ahead.iter().all(|s| s.fill < 0.96),
        "not once full: {ahead:?}"
    );
    assert!(alarms(&snaps).iter().all(|a| a.starts_with("fill ahead")));
    // At the planned rate: no fill alarm.
    let (plan, assignments, polls) = a_pour_of(
        with_pour_seconds(ring_plan(4), 5.0),
        0.0,
        0.02,
        0.25,
        |t| ((t - 0.2) / 5.0).clamp(0.0, 1.0),
        8.0,
        |_, _| 0.0,
    );
    assert_eq!(
        alarms(&watch(&plan, &assignments, &polls)),
        Vec::<&str>::new()
    );
}

#[test]
fn no_deviation_alarm_next_to_a_level_not_computed() {
    let mut plan = ring_plan(3);
    for s in &mut plan.strings {
        s.tension_by_fill_n[1] = None;
    }
    let (plan, assignments, polls) = a_pour_of(
        plan.seal(),
        0.0,
        0.02,
        0.05,
        |t| ((t - 0.2) / 1.0).clamp(0.0, 1.0),
        1.6,
        |_, _| 0.0,
    );
    let snaps = watch(&plan, &assignments, &polls);
    assert_eq!(alarms(&snaps), Vec::<&str>::new());
    let between: Vec<&StringReading> = snaps
        .iter()
        .flat_map(|s| &s.strings)
        .filter(|r| r.fill > 0.11 && r.fill < 0.29)
        .collect();
    assert!(!between.is_empty());
    assert!(
        between.iter().all(|r| r.expected_n.is_none()),
        "{between:?}"
    );
    assert!(snaps.last().unwrap().fill >= 0.99);
}
