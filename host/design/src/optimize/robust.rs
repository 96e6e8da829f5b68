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
//! point is checked by [`crate::robustness::check`]. If it is flagged, its earlier
//! accepted iterates (the leg's start included) are checked newest first, at
//! most [`OptimizeOptions::walk_back`] of them, and the newest that passes is
//! returned; every figure of [`super::Optimized`] then describes it, and its
//! objective is the history entry at [`super::Optimized::history_index`]. When
//! none passes, the last point is returned as before and [`WalkBack`] says so. A
//! check that cannot run (no fill) returns the last point unchecked; an earlier
//! iterate whose check cannot run is skipped. With
//! [`OptimizeOptions::equalize`] each candidate is checked as it is written:
//! seams equalized ([`crate::panels::equalize`]) and solved again from its
//! equilibrium ([`super::settle`]); when none passes that way, the
//! candidates are checked again with their seams as optimized, and the one
//! returned is to be written so (the private module `selection` has the order).
//! The figures of [`super::Optimized`] stay those of the optimizer's iterate,
//! seams as optimized: plan equalizes it again (the same deterministic steps).
//!
//! **Cost.** Each check is one warm solve per perturbation (three by default),
//! on a fresh solver for each candidate (a solver keeps its last diagonal shift
//! from one solve to the next: with one shared solver a candidate's verdict would
//! depend on the candidates checked before it, and the checks could not be spread
//! over threads), and for an equalized candidate the equalization and one warm
//! solve before it, capped like the perturbed solves: next to a fold the
//! equalized design wanders far from its unequalized equilibrium, and one that
//! has not settled within the cap counts as flagged. A design that snaps would
//! wander to another branch in its denser-plaster solve, so
//! [`OptimizeOptions::compensated`] caps each perturbed solve
//! ([`crate::robustness::RobustnessOptions::iteration_cap`],
//! [`super::SCREEN_ITERATIONS`]): one that has not settled by then counts as
//! flagged, its move unknown. The density cases are solved first, and the
//! fill-level case only when neither is flagged ([`staged_check`]): a flagged
//! candidate is rejected either way, so its record (and a dropped design's) may
//! hold the density cases alone. The last point is checked alone; the checks
//! after a flagged one are independent, and they run in their order shared with
//! helper threads (one fewer than rayon's pool; the private module `ordered`),
//! with the same verdicts, record and choice as one after the other.
//!
//! **Not skipped.** A walk-back in which nothing passes has to make every
//! check to know it, and no cheaper sign is known: the compensated start of a
//! walk-back that ends flagged can itself pass, so the fold comes from the
//! descent, not from the orientation, and a check of the start would end
//! nothing early. Nor does a run of flags bound the walk-back: flags are not
//! monotone along the descent, and a design that passes can follow as many
//! flagged ones as the cap allows. Measured costs are in `docs/benchmarks.md`
//! ("The robustness walk-back").
//!
//! The leg keeps its last `walk_back`
//! accepted points (model, equilibrium with its factorization, evaluation)
//! and nothing when the check is off.

mod staged;
mod written;

use serde::Serialize;

use super::evaluate::Point;
use super::figures::Deviation;
use super::options::OptimizeOptions;
use super::problem::Problem;
use super::record::Path;
pub use super::selection::Seams;
use super::selection::{select, Verdict};
use crate::model::Design;
use crate::robustness::{Robustness, RobustnessError};
use formwork_physics::solve::{SolveError, Solver};
pub use staged::staged_check;
use written::written_check;

/// Why the robustness check of a walk-back candidate could not run (the
/// candidate's verdict is then unknown: the private module `selection`).
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// The candidate's solver could not be set up (its Hessian pattern).
    #[error(transparent)]
    Solver(#[from] SolveError),
    /// The check refused the candidate ([`RobustnessError`]: no fill, not an
    /// equilibrium).
    #[error(transparent)]
    Robustness(#[from] RobustnessError),
    /// The check of the candidate as `formwork plan` writes it (seams
    /// equalized and solved again) failed; the message names the step.
    #[error("{0}")]
    Written(String),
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
    /// The returned design's seams in its check, and as it is to be written
    /// (None: not checked): [`Seams::Equalized`] as `formwork plan` writes it,
    /// [`Seams::AsOptimized`] when the options do not equalize or when the
    /// fallback was taken.
    pub seams: Option<Seams>,
    /// Whether the fallback of the module doc was taken: no candidate checked
    /// passes with its seams equalized, and the returned one passes with its
    /// seams as optimized, as it is to be written.
    pub seams_fallback: bool,
    /// With the fallback, the returned design's check with its seams equalized
    /// (None: that check could not run).
    pub equalized_check: Option<Robustness>,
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

/// What the walk-back chose: the candidate (0: the path's point, i > 0: its
/// trail's i-th from the back), the record of its checks (the walk-back's
/// length and the dropped point left for the caller, who moves to the chosen
/// iterate) and the check of the path's point.
pub(super) struct Walk {
    pub index: usize,
    pub record: WalkBack,
    pub last_check: Option<Robustness>,
}

/// Checks `path`'s point (its objective at `history_index` in the history)
/// and walks back over its trail as the module doc says; `design` and
/// `problem` are the path's. None when the check is off.
pub(super) fn walk_back(
    path: &Path,
    history_index: usize,
    design: &Design,
    problem: &Problem,
    options: &OptimizeOptions,
) -> Option<Walk> {
    let robust = options.robustness?;
    // Newest first: the path's point, then its trail backwards.
    let candidates: Vec<(&Point, usize)> = std::iter::once((&path.point, history_index))
        .chain(path.trail.iter().rev().map(|t| (&t.point, t.history_index)))
        .collect();
    let check = |&(p, history_index): &(&Point, usize), seams: Seams| {
        let t = std::time::Instant::now();
        let r = match (seams, &options.equalize) {
            (Seams::Equalized, Some(params)) => {
                written_check(design, problem, p, params, &robust, options)
                    .map_err(CheckError::Written)
            }
            _ => Solver::new(&p.model)
                .map_err(CheckError::from)
                .and_then(|mut solver| {
                    Ok(staged_check(
                        &p.model,
                        &p.equilibrium,
                        &mut solver,
                        &options.newton,
                        &robust,
                    )?)
                }),
        };
        tracing::debug!(
            history_index,
            ?seams,
            near_fold = r.as_ref().ok().map(|r| r.near_fold),
            newton_iterations = ?r.as_ref().ok().map(|r| r.cases.iter().map(|c| c.newton_iterations).collect::<Vec<_>>()),
            seconds = t.elapsed().as_secs_f64(),
            "robustness check of an iterate"
        );
        r
    };
    let verdict = |r: &Result<Robustness, CheckError>| match r {
        Ok(r) if r.near_fold => Verdict::Flagged,
        Ok(_) => Verdict::Passes,
        Err(_) => Verdict::Unknown,
    };
    let equalize = options.equalize.is_some();
    let chosen = select(&candidates, options.walk_back, equalize, check, verdict);
    let checked = chosen.checks.len();
    let written = if equalize {
        Seams::Equalized
    } else {
        Seams::AsOptimized
    };
    let seams_fallback = chosen.passes && chosen.seams != written;
    let equalized_check = seams_fallback
        .then(|| chosen.check_of(chosen.index, Seams::Equalized))
        .flatten()
        .and_then(|r| r.as_ref().ok().cloned());
    let (robustness, error) = match chosen.check_of(chosen.index, chosen.seams) {
        Some(Ok(r)) => (Some(r.clone()), None),
        Some(Err(e)) => (None, Some(e.to_string())),
        None => (None, None),
    };
    let seams = robustness.as_ref().map(|_| chosen.seams);
    if chosen.index == 0 {
        if robustness.as_ref().is_some_and(|r| r.near_fold) {
            tracing::warn!(
                checked,
                "the optimized design is near a snap-through and no earlier iterate checked passes"
            );
        }
        if seams_fallback {
            tracing::warn!(
                checked,
                "the optimized design is near a snap-through with its seams equalized and not with them as optimized; they are kept as optimized"
            );
        }
    }
    let last_check = (chosen.index > 0)
        .then(|| chosen.checks[0].result.as_ref().ok().cloned())
        .flatten();
    let record = WalkBack {
        robustness,
        error,
        walked_back: 0,
        checked,
        dropped: None,
        seams,
        seams_fallback,
        equalized_check,
    };
    Some(Walk {
        index: chosen.index,
        record,
        last_check,
    })
}
