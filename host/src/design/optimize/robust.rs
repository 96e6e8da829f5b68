//! A robust result: the newest accepted iterate that is not near a snap-through.
//!
//! **Why.** The descent lowers O by pressing the fabric into its target, and on
//! compressed, wrinkling fabric that can drive the design onto a fold of the
//! equilibrium branch: the last iterates deviate a little less, but 2 % denser
//! plaster makes them jump 5–20 mm where the linear response predicts 0.2–0.8 mm
//! (six of eleven models at 0.5 m, default plan), and such a design cannot be cast
//! as predicted. Earlier iterates with nearly the same deviation often pass, and
//! the flags are not monotone along a run (H: flagged, passing, flagged after 8,
//! 14 and 20 iterations), so the check has to look at the iterates themselves.
//!
//! **What.** When [`OptimizeOptions::robustness`] is set, the returned leg's last
//! point is checked by [`robustness::check`]. If it is flagged, its earlier
//! accepted iterates (the leg's start included) are checked newest first, at
//! most [`OptimizeOptions::walk_back`] of them, and the newest that passes is
//! returned; every figure of [`super::Optimized`] then describes it, and its
//! objective is the history entry at [`super::Optimized::history_index`]. When
//! none passes, the last point is returned as before and [`WalkBack`] says so. A
//! check that cannot run (no fill) returns the last point unchecked; an earlier
//! iterate whose check cannot run is skipped.
//!
//! **Cost.** Each check is one warm solve per perturbation (three by default:
//! 0.3–2 s at 3000 vertices for a design that passes), on a solver built for
//! the candidate's model and reused while the suspension set stays. A design
//! that snaps would cost up to 10 s (its denser-plaster solve wanders 35–114
//! Newton iterations to another branch), so [`OptimizeOptions::compensated`]
//! caps each perturbed solve ([`crate::design::robustness::RobustnessOptions::iteration_cap`],
//! [`super::SCREEN_ITERATIONS`]): one that has not settled by then counts as
//! flagged, its move unknown. The density cases are solved first, and the fill-level case only when
//! neither is flagged ([`staged_check`]): a flagged candidate is rejected either
//! way, so its record (and a dropped design's) may hold the density cases alone. The leg keeps its last `walk_back`
//! accepted points (model, equilibrium with its factorization, evaluation;
//! [`Trailed`]) and nothing when the check is off.

use std::collections::VecDeque;

use serde::Serialize;

use super::evaluate::Point;
use super::figures::Deviation;
use super::restart::Done;
use super::OptimizeOptions;
use crate::design::robustness::{self, Robustness, RobustnessError, RobustnessOptions};
use crate::mesh::{Bvh, TriMesh};
use crate::physics::Model;
use crate::solve::{Equilibrium, NewtonParams, Solver};

/// An accepted iterate kept for the walk-back.
#[derive(Clone, Debug)]
pub(super) struct Trailed {
    pub point: Point,
    /// Index of its objective in the history.
    pub history_index: usize,
}

/// The accepted iterates of a leg before its current point, oldest first.
pub(super) type Trail = VecDeque<Trailed>;

/// Keeps `item` as the newest of at most `cap` earlier iterates in `trail`.
pub(super) fn remember<T>(trail: &mut VecDeque<T>, item: T, cap: usize) {
    if cap == 0 {
        return;
    }
    trail.push_back(item);
    while trail.len() > cap {
        trail.pop_front();
    }
}

/// The leg's last point, when it was flagged and an earlier iterate returned.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Dropped {
    /// Its objective.
    pub objective: f64,
    /// Its deviation from the starting design's target.
    pub deviation: Deviation,
    /// Its robustness check.
    pub robustness: Robustness,
}

/// What the robustness check of the result did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct WalkBack {
    /// The check of the returned design (None: the check is off or could not run).
    pub robustness: Option<Robustness>,
    /// Why the check could not run, if it could not.
    pub error: Option<String>,
    /// Accepted iterations dropped: the returned design is this many history
    /// entries before the leg's last point.
    pub walked_back: usize,
    /// Designs checked, the leg's last point included.
    pub checked: usize,
    /// The leg's last point, when it was dropped.
    pub dropped: Option<Dropped>,
}

impl WalkBack {
    /// Whether the returned design passes the check (None: not checked).
    pub fn robust(&self) -> Option<bool> {
        self.robustness.as_ref().map(|r| !r.near_fold)
    }

    /// Whether the returned design was checked and flagged.
    pub fn flagged(&self) -> bool {
        self.robust() == Some(false)
    }
}

/// A candidate's check, as the selection sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Verdict {
    /// Not near a snap-through.
    Passes,
    /// Near a snap-through.
    Flagged,
    /// The check could not run.
    Unknown,
}

/// The newest passing candidate of `candidates` (newest first, index 0 the
/// leg's last point), checking the last point and then at most `cap` earlier
/// ones: its index (0 when the last point passes, cannot be checked, or no
/// checked candidate passes) and every check made, in order.
pub(super) fn newest_passing<T, R>(
    candidates: &[T],
    cap: usize,
    mut check: impl FnMut(&T) -> R,
    verdict: impl Fn(&R) -> Verdict,
) -> (usize, Vec<R>) {
    let Some(last) = candidates.first() else {
        return (0, Vec::new());
    };
    let first = check(last);
    if verdict(&first) != Verdict::Flagged {
        return (0, vec![first]);
    }
    let mut checks = vec![first];
    for (i, c) in candidates.iter().enumerate().skip(1).take(cap) {
        let r = check(c);
        let passes = verdict(&r) == Verdict::Passes;
        checks.push(r);
        if passes {
            return (i, checks);
        }
    }
    (0, checks)
}

/// [`robustness::check`] with the density cases first and the fill-level case
/// only when neither of them is flagged (module doc: cost).
pub fn staged_check(
    model: &Model,
    eq: &Equilibrium,
    solver: &mut Solver,
    newton: &NewtonParams,
    options: &RobustnessOptions,
) -> Result<Robustness, RobustnessError> {
    if options.density_rel == 0.0 || options.level_rel == 0.0 {
        return robustness::check(model, eq, solver, newton, options);
    }
    let density = RobustnessOptions {
        level_rel: 0.0,
        ..*options
    };
    let mut r = robustness::check(model, eq, solver, newton, &density)?;
    if r.near_fold {
        return Ok(r);
    }
    let level = RobustnessOptions {
        density_rel: 0.0,
        ..*options
    };
    let l = robustness::check(model, eq, solver, newton, &level)?;
    r.near_fold = l.near_fold;
    r.cases.extend(l.cases);
    Ok(r)
}

/// Checks `done`'s point and walks back over its trail as the module doc says;
/// deviations are measured from `target` (through `bvh`), the starting design's.
pub(super) fn walk_back(
    mut done: Done,
    target: &TriMesh,
    bvh: &Bvh,
    options: &OptimizeOptions,
) -> (Done, WalkBack) {
    let Some(robust) = options.robustness else {
        return (done, WalkBack::default());
    };
    let mut trail = std::mem::take(&mut done.trail);
    // Newest first: the leg's last point, then its trail backwards.
    let candidates: Vec<(&Point, usize)> = std::iter::once((&done.point, done.history_index))
        .chain(trail.iter().rev().map(|t| (&t.point, t.history_index)))
        .collect();
    let mut solver: Option<(Vec<usize>, Solver)> = None;
    let check = |&(p, history_index): &(&Point, usize)| -> Result<Robustness, String> {
        if solver.as_ref().is_none_or(|(s, _)| *s != p.suspended) {
            let fresh = Solver::new(&p.model).map_err(|e| e.to_string())?;
            solver = Some((p.suspended.clone(), fresh));
        }
        let (_, solver) = solver.as_mut().expect("set above");
        let t = std::time::Instant::now();
        let r = staged_check(&p.model, &p.equilibrium, solver, &options.newton, &robust)
            .map_err(|e| e.to_string());
        tracing::debug!(
            history_index,
            near_fold = r.as_ref().ok().map(|r| r.near_fold),
            newton_iterations = ?r.as_ref().ok().map(|r| r.cases.iter().map(|c| c.newton_iterations).collect::<Vec<_>>()),
            seconds = t.elapsed().as_secs_f64(),
            "robustness check of an iterate"
        );
        r
    };
    let verdict = |r: &Result<Robustness, String>| match r {
        Ok(r) if r.near_fold => Verdict::Flagged,
        Ok(_) => Verdict::Passes,
        Err(_) => Verdict::Unknown,
    };
    let (index, mut checks) = newest_passing(&candidates, options.walk_back, check, verdict);
    let checked = checks.len();
    if index == 0 {
        let (robustness, error) = match checks.swap_remove(0) {
            Ok(r) => (Some(r), None),
            Err(e) => (None, Some(e)),
        };
        if robustness.as_ref().is_some_and(|r| r.near_fold) {
            tracing::warn!(
                checked,
                "the optimized design is near a snap-through and no earlier iterate checked passes"
            );
        }
        let walk = WalkBack {
            robustness,
            error,
            walked_back: 0,
            checked,
            dropped: None,
        };
        return (done, walk);
    }
    let returned = checks.pop().and_then(Result::ok);
    let last_check = checks.swap_remove(0).ok();
    let chosen = trail
        .remove(trail.len() - index)
        .expect("candidate i > 0 is the trail's i-th from the back");
    let last = std::mem::replace(&mut done.point, chosen.point);
    let walked_back = done.history_index - chosen.history_index;
    let dropped = last_check.map(|robustness| Dropped {
        objective: last.eval.value,
        deviation: done.deviation,
        robustness,
    });
    done.deviation = Deviation::measure(target, bvh, &done.point.equilibrium.positions);
    done.history_index = chosen.history_index;
    tracing::info!(
        walked_back,
        checked,
        dropped_max_m = dropped.as_ref().map(|d| d.deviation.max_m),
        returned_max_m = done.deviation.max_m,
        "the optimized design is near a snap-through; returning the newest earlier iterate that is not"
    );
    let walk = WalkBack {
        robustness: returned,
        error: None,
        walked_back,
        checked,
        dropped,
    };
    (done, walk)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Candidates newest first, flagged or not (None: the check cannot run);
    /// returns the chosen index and the candidates checked, in order.
    fn pick(flags: &[Option<bool>], cap: usize) -> (usize, Vec<usize>) {
        let idx: Vec<usize> = (0..flags.len()).collect();
        let mut seen = Vec::new();
        let (i, checks) = newest_passing(
            &idx,
            cap,
            |&k| {
                seen.push(k);
                flags[k]
            },
            |f| match f {
                Some(true) => Verdict::Flagged,
                Some(false) => Verdict::Passes,
                None => Verdict::Unknown,
            },
        );
        assert_eq!(checks.len(), seen.len());
        (i, seen)
    }

    #[test]
    fn a_passing_last_point_is_kept_and_nothing_else_checked() {
        assert_eq!(
            pick(&[Some(false), Some(true), Some(false)], 8),
            (0, vec![0])
        );
    }

    #[test]
    fn the_newest_passing_iterate_wins_over_older_ones() {
        let flags = [Some(true), Some(true), Some(false), Some(false), Some(true)];
        assert_eq!(pick(&flags, 8), (2, vec![0, 1, 2]));
    }

    #[test]
    fn flags_need_not_be_monotone() {
        // Older than a passing one may be flagged again, and a flagged one may
        // sit between two passing ones.
        let flags = [Some(true), Some(false), Some(true), Some(false)];
        assert_eq!(pick(&flags, 8), (1, vec![0, 1]));
        let flags = [Some(true), Some(true), Some(false), Some(true), Some(false)];
        assert_eq!(pick(&flags, 8), (2, vec![0, 1, 2]));
    }

    #[test]
    fn the_cap_bounds_the_earlier_iterates_checked() {
        let flags = [Some(true), Some(true), Some(true), Some(false)];
        assert_eq!(pick(&flags, 2), (0, vec![0, 1, 2]));
        assert_eq!(pick(&flags, 3), (3, vec![0, 1, 2, 3]));
        // 0 checks the last point alone.
        assert_eq!(pick(&flags, 0), (0, vec![0]));
    }

    #[test]
    fn none_passing_falls_back_to_the_last_point() {
        assert_eq!(
            pick(&[Some(true), Some(true), Some(true)], 8),
            (0, vec![0, 1, 2])
        );
        assert_eq!(pick(&[Some(true)], 8), (0, vec![0]));
        assert_eq!(pick(&[], 8), (0, vec![]));
    }

    #[test]
    fn unknown_checks_stop_at_the_last_point_and_are_skipped_before_it() {
        assert_eq!(pick(&[None, Some(false)], 8), (0, vec![0]));
        assert_eq!(
            pick(&[Some(true), None, Some(false)], 8),
            (2, vec![0, 1, 2])
        );
    }

    #[test]
    fn the_trail_keeps_the_newest_within_its_cap() {
        let mut trail = VecDeque::new();
        for k in 0..5 {
            remember(&mut trail, k, 3);
        }
        assert_eq!(trail, [2, 3, 4]);
        let mut off = VecDeque::new();
        remember(&mut off, 0, 0);
        assert!(off.is_empty());
    }
}
