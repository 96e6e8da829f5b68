use super::*;
use crate::fixtures::{peaked_plan, ring_plan, with_pour_seconds};
use crate::plan::RigPlan;

/// Seeded Gaussian noise (xorshift64* and Box–Muller), so that every run repeats.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * self.uniform()).cos()
    }
}

/// A pour watched by the tracker: polls every 0.5 s from `from_s` to `to_s`, the
/// strings read 20 ms apart, each seeing its table at the true fill `fill(t)` of its
/// instant plus `offset(string, t)` and Gaussian noise of 0.05 N. Every poll's true
/// fill (at the belief's time) and belief.
fn watch(
    plan: &RigPlan,
    (from_s, to_s): (f64, f64),
    fill: impl Fn(f64) -> f64,
    offset: impl Fn(usize, f64) -> f64,
) -> Vec<(f64, FillBelief)> {
    let mut tracker = FillTracker::new(plan.fill.planned_fill_rate_per_s().unwrap());
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
    let mut out = Vec::new();
    let mut t = from_s;
    while t <= to_s {
        let obs: Vec<Observation> = plan
            .strings
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let at_s = t + 0.02 * i as f64;
                Observation {
                    string: s,
                    tension_n: s.bridged_tension_n(fill(at_s))
                        + offset(i, at_s)
                        + 0.05 * noise.normal(),
                    at_s,
                }
            })
            .collect();
        let at = obs.iter().map(|o| o.at_s).sum::<f64>() / obs.len() as f64;
        let b = tracker.update(at, &obs);
        out.push((fill(b.at_s), b));
        t += 0.5;
    }
    out
}

/// A pour of `pour_s` s starting at 0.5 s.
fn linear(pour_s: f64) -> impl Fn(f64) -> f64 {
    move |t| ((t - 0.5) / pour_s).clamp(0.0, 1.0)
}

/// The checks of a pour watched to its end: no estimate below the previous poll's
/// lower bound (a grid cell of slack), no change by more than 10 % between polls, the
/// last within 5 % of the truth and the bounds (widened by a grid cell) holding the
/// truth at nine polls in ten or more. Prints the largest jump and the final error.
fn check_trace(name: &str, trace: &[(f64, FillBelief)]) {
    let h = 1.0 / FILL_CELLS as f64;
    let mut jump: f64 = 0.0;
    for w in trace.windows(2) {
        let (a, b) = (&w[0].1, &w[1].1);
        jump = jump.max((b.fill - a.fill).abs());
        assert!(
            b.fill >= a.low - h,
            "{name}: fell below the bounds: {a:?} → {b:?}"
        );
    }
    let (truth, last) = trace.last().unwrap();
    let error = (last.fill - truth).abs();
    let held = trace
        .iter()
        .filter(|(t, b)| b.low - h <= *t && *t <= b.high + h)
        .count();
    eprintln!(
        "{name}: {} polls, max jump {jump:.3}, final {:.3} (truth {truth:.3}), truth \
         within the bounds at {held}",
        trace.len(),
        last.fill
    );
    assert!(jump <= 0.1, "{name}: max jump {jump}");
    assert!(error <= 0.05, "{name}: final error {error}");
    assert!(
        held * 10 >= trace.len() * 9,
        "{name}: {held} of {}",
        trace.len()
    );
}

#[test]
fn a_peaked_table_is_tracked_through_its_peak_to_full() {
    // The pour: one string whose tension at full fill is also its tension at
    // 44 %, a 15 s pour, polled every 0.5 s for 20 s.
    let plan = with_pour_seconds(peaked_plan(), 15.0);
    let trace = watch(&plan, (0.0, 20.0), linear(15.0), |_, _| 0.0);
    check_trace("peaked, 1 string", &trace);
    for (truth, b) in &trace {
        assert!((b.fill - truth).abs() <= 0.1, "{truth}: {b:?}");
        assert!(
            !b.ambiguous,
            "the pour's history tells the branches apart: {b:?}"
        );
    }
}

#[test]
fn a_ring_of_strings_is_tracked_to_full_with_tight_bounds() {
    let plan = with_pour_seconds(ring_plan(4), 15.0);
    let trace = watch(&plan, (0.0, 20.0), linear(15.0), |_, _| 0.0);
    check_trace("ring, 4 strings", &trace);
    // Past the flat start of the quadratic tables the four strings pin the fill.
    for (truth, b) in trace.iter().filter(|(t, _)| (0.3..0.95).contains(t)) {
        assert!(b.high - b.low <= 0.05, "{truth}: {b:?}");
        assert!(b.p_slow < 0.5 && b.p_fast < 0.5, "{truth}: {b:?}");
    }
}

#[test]
fn a_peaked_table_read_only_after_the_pour_is_ambiguous() {
    // The monitor starts after the pour: 11.6 N fits 44 % and full alike, and a pour
    // paused at 44 % reads the same as a full one. (The longer the reading stays, the
    // less likely the pause, which the rate prior expects to end.)
    let plan = with_pour_seconds(peaked_plan(), 15.0);
    let trace = watch(&plan, (30.0, 33.0), linear(15.0), |_, _| 0.0);
    for (_, b) in &trace {
        assert!(b.ambiguous, "{b:?}");
        let near = |f: f64| {
            b.modes
                .iter()
                .any(|m| m.low - 0.01 <= f && f <= m.high + 0.01)
        };
        assert!(near(0.445) && near(1.0), "{b:?}");
        assert!(b.low < 0.5 && b.high > 0.95, "the bounds span both: {b:?}");
    }
}

#[test]
fn a_stalled_pour_is_seen_as_slow_and_a_fast_one_as_fast() {
    let plan = with_pour_seconds(ring_plan(4), 15.0);
    // Stalled from 6.5 s (40 %) to 10.5 s.
    let stalled = |t: f64| linear(15.0)(t.min(6.5) + (t - 10.5).max(0.0));
    let trace = watch(&plan, (0.0, 14.0), stalled, |_, _| 0.0);
    for (truth, b) in &trace {
        if (7.5..10.5).contains(&b.at_s) {
            assert!(b.p_slow >= 0.9, "stalled: {b:?}");
        }
        if (3.0..6.0).contains(&b.at_s) || b.at_s >= 12.0 {
            assert!(b.p_slow < 0.5, "pouring: {b:?}");
        }
        assert!((b.fill - truth).abs() <= 0.05, "{truth}: {b:?}");
    }
    // Poured in 5 s where the plan assumes 15 s.
    let trace = watch(&plan, (0.0, 14.0), linear(5.0), |_, _| 0.0);
    let fast: Vec<_> = trace
        .iter()
        .filter(|(t, _)| (0.3..0.9).contains(t))
        .collect();
    assert!(!fast.is_empty());
    for (truth, b) in fast {
        assert!((b.fill - truth).abs() <= 0.05, "{truth}: {b:?}");
        if *truth >= 0.5 {
            assert!(b.p_fast >= 0.9, "{b:?}");
        }
    }
}

#[test]
fn one_string_far_off_does_not_drag_the_fill() {
    let plan = with_pour_seconds(ring_plan(4), 15.0);
    // S2 reads 15 N more from 5 s on; S4's cord is cut at 9 s.
    let trace = watch(&plan, (0.0, 16.0), linear(15.0), |i, t| match i {
        1 if t >= 5.0 => 15.0,
        3 if t >= 9.0 => -(plan.strings[3].bridged_tension_n(linear(15.0)(t))),
        _ => 0.0,
    });
    for (truth, b) in trace.iter().filter(|(t, _)| *t >= 0.3) {
        assert!((b.fill - truth).abs() <= 0.03, "{truth}: {b:?}");
    }
}

#[test]
fn the_fill_is_tracked_across_a_level_not_computed() {
    let mut plan = with_pour_seconds(ring_plan(3), 15.0);
    for s in &mut plan.strings {
        s.tension_by_fill_n[4] = None;
    }
    let trace = watch(&plan, (0.0, 17.0), linear(15.0), |_, _| 0.0);
    check_trace("level 50 % not computed", &trace);
    for (truth, b) in trace.iter().filter(|(t, _)| (0.3..0.7).contains(t)) {
        assert!((b.fill - truth).abs() <= 0.03, "{truth}: {b:?}");
    }
}

#[test]
fn the_rate_prior_is_a_distribution_about_the_plan() {
    let m = rate_multiples();
    assert_eq!(m[0], 0.0);
    assert!((m[5] - 1.0).abs() < 1e-12 && (m[11] - 8.0).abs() < 1e-12);
    let p = rate_prior(&m);
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert_eq!(p[0], P_PAUSE);
    assert!(p[1..].windows(2).take(4).all(|w| w[0] < w[1]));
    assert!(p[5..].windows(2).all(|w| w[0] > w[1]));
    // Without readings the belief only moves on: from the empty start at the prior's
    // mean rate.
    let mut t = FillTracker::new(0.1);
    let b0 = t.update(0.0, &[]);
    let b1 = t.update(1.0, &[]);
    assert!(b1.rate_per_s > 0.0 && b1.low >= b0.low, "{b0:?} {b1:?}");
}
