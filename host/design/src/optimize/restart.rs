//! Remesh and restart (paper §6.5 inside §6.1): when the aspect limit holds the
//! optimizer back, the worn panels are re-triangulated and the optimization goes
//! on from the remeshed design.
//!
//! **When.** A leg of the L-BFGS descent hands over when a line search refused a
//! trial because a panel triangle's aspect ratio would pass the leg's limit A
//! (`max_aspect`, or 1.25 × the leg start's worst) and either the accepted design
//! has a triangle above `remesh_aspect` × A, or the search found nothing at all.
//! At most `max_remeshes` times per optimization; each costs one forward solve.
//!
//! **How.** The current variables are stored into the design; every panel with a
//! triangle above `remesh_aspect` × A (after a failed search with none above it,
//! the single worst panel) is remeshed by [`crate::panels::remesh::remesh_panels`] (spade's refined
//! constrained Delaunay triangulation; partner panels of split seam edges
//! follow). New sewn vertices take their 3-D target position and their warm start
//! by the [`crate::panels::remesh::Transfer`]'s barycentric weights in the old panel triangles, so the new
//! target lies on the old one and the warm start on the old equilibrium. Supports
//! are renumbered: strings and cables must sit on kept vertices (a remesh that
//! would drop one is refused); a plane's contact region keeps the new vertices
//! whose heaviest source was in it. The Problem and Evaluator are rebuilt, the
//! remeshed design is solved from the carried equilibrium, and L-BFGS restarts
//! with empty memory and the iterations and forward solves left.
//!
//! **History.** The remeshed design has another discretization of the same
//! target, so its objective is not comparable with the last accepted one: it is
//! pushed to the history as a new baseline (index
//! [`Remeshing::history_index`]), and the objective decreases strictly between
//! baselines. When a remesh is refused or its design cannot be solved, the
//! optimization continues on the old design (re-solved from its own equilibrium,
//! one forward solve, the old limit kept) without further remeshing.
//!
//! **Which design is returned.** A remeshed leg can end worse than the design it
//! started from, so the last point of every leg that handed over to a remesh stays a
//! candidate, and the result is the candidate with the smallest largest
//! deviation from the starting design's target surface (the latest design on a
//! tie). The objective cannot decide: its terms are sums per vertex, per edge and
//! per seam point, so a finer discretization of the same shape has a larger O
//! (the reason a remesh starts a new baseline). The deviation is a distance to
//! one surface, the same for every candidate, and its maximum is the figure the
//! caller bounds (the optimizer's deviation stop, `plan --max-deviation`). The
//! remeshes tried all stay in the record, [`Remeshing::kept`] saying whether the
//! returned design carries each one.

use nalgebra::Point3;
use serde::Serialize;

use super::descent::{descend, Leg, LegEnd, Run};
use super::evaluate::{EvalError, Evaluator, Point};
use super::figures::Deviation;
use super::problem::{Params, Problem};
pub use super::remesh::RestartError;
use super::remesh::{carry, remesh};
use super::robust::Trail;
use super::variables::Layout;
use super::{OptimizeOptions, StopReason, ADJOINT_TOLERANCE};
use crate::model::Design;
use formwork_mesh::Bvh;

/// One remesh during an optimization.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Remeshing {
    /// Index in [`super::Optimized::history`] of the remeshed design's objective
    /// (the new baseline).
    pub history_index: usize,
    /// Panels re-triangulated (the worn ones and their seam partners).
    pub panels: Vec<usize>,
    /// Largest triangle aspect ratio over those panels before (1: equilateral).
    pub aspect_before: f64,
    /// ... and after.
    pub aspect_after: f64,
    /// Sewn vertices before.
    pub vertices_before: usize,
    /// Sewn vertices after.
    pub vertices_after: usize,
    /// Deviation from the starting design's target of the design handed over
    /// to this remesh (the end of the leg before it).
    pub deviation_before: Deviation,
    /// ... and of the end of the leg on the remeshed design.
    pub deviation_after: Deviation,
    /// Whether the returned design carries this remesh (false: an earlier
    /// design deviated less and was returned instead).
    pub kept: bool,
}

/// The end of an optimization: the returned design (variables not yet stored),
/// that design's problem, its point, why the optimization stopped, the point's
/// deviation from the starting design's target, how many remeshes the design
/// carries, the index in the history of its objective and the accepted iterates
/// of its leg before it ([`super::robust`]).
pub(super) struct Done {
    pub design: Design,
    pub problem: Problem,
    pub point: Point,
    pub stop: StopReason,
    pub deviation: Deviation,
    pub remeshes_kept: usize,
    pub history_index: usize,
    pub trail: Trail,
}

/// Follows `leg` (run on `design`, whose problem is `problem`) through the
/// remeshes it asks for until a leg stops, and returns the best of the legs'
/// ends (module doc: the smallest largest deviation).
pub(super) fn continue_remeshed(
    design: Design,
    problem: Problem,
    leg: Leg,
    run: &mut Run<'_>,
    options: &OptimizeOptions,
) -> Done {
    let target = problem.target.clone();
    let bvh = Bvh::new(&target);
    let end = |design, problem, leg: Leg, stop, run: &Run<'_>| Done {
        deviation: Deviation::measure(&target, &bvh, &leg.point.equilibrium.positions),
        remeshes_kept: run.remeshes.len(),
        history_index: run.history.len() - 1,
        design,
        problem,
        point: leg.point,
        stop,
        trail: leg.trail,
    };
    let (last, handed_over) = follow(design, problem, leg, run, options, &end);
    let last_deviation = last.deviation;
    let done = match handed_over {
        Some(earlier) if earlier.deviation.max_m < last.deviation.max_m => {
            tracing::info!(
                remeshed_max_m = last.deviation.max_m,
                remeshed_mean_m = last.deviation.mean_m,
                returned_max_m = earlier.deviation.max_m,
                returned_mean_m = earlier.deviation.mean_m,
                remeshes_kept = earlier.remeshes_kept,
                "the remeshed design ended with a larger max deviation; returning the design before the remesh"
            );
            Done {
                stop: last.stop,
                ..earlier
            }
        }
        _ => last,
    };
    let ends: Vec<Deviation> = (run.remeshes.iter().skip(1))
        .map(|r| r.deviation_before)
        .chain([last_deviation])
        .collect();
    for (i, (r, after)) in run.remeshes.iter_mut().zip(ends).enumerate() {
        r.deviation_after = after;
        r.kept = i < done.remeshes_kept;
    }
    done
}

/// The loop of [`continue_remeshed`]: the last leg's end (by `end`) and the best
/// end of a leg that handed over to a remesh.
fn follow(
    mut design: Design,
    mut problem: Problem,
    mut leg: Leg,
    run: &mut Run<'_>,
    options: &OptimizeOptions,
    end: &dyn Fn(Design, Problem, Leg, StopReason, &Run<'_>) -> Done,
) -> (Done, Option<Done>) {
    let mut handed_over: Option<Done> = None;
    loop {
        let failed_search = match leg.end {
            LegEnd::Stop(stop) => return (end(design, problem, leg, stop, run), handed_over),
            LegEnd::Remesh { failed_search } => failed_search,
        };
        let held_stop = if failed_search {
            StopReason::LineSearchFailed
        } else {
            StopReason::MaxForwardSolves
        };
        // The remeshed design's solve and at least one trial.
        if run.forward_solves + 2 > options.max_forward_solves {
            return (end(design, problem, leg, held_stop, run), handed_over);
        }
        match remesh(&design, &problem, &leg, options) {
            Ok((new_design, transfer, remeshing)) => {
                let new_problem =
                    Problem::new(&new_design, options.physical.clone(), options.weights);
                let params = new_problem.params_of(&new_design, leg.point.params.up);
                let warm = carry(&transfer, &leg.point.equilibrium.positions);
                let history_index = run.history.len();
                let may_remesh = run.remeshes.len() + 1 < options.max_remeshes;
                // The old design carries the remeshes so far, not this one.
                let kept_remeshes = run.remeshes.len();
                match start_leg(
                    &new_problem,
                    &params,
                    &warm,
                    None,
                    true,
                    may_remesh,
                    &mut Trail::new(),
                    run,
                    options,
                ) {
                    Ok(next) => {
                        tracing::info!(
                            panels = ?remeshing.panels,
                            aspect_before = remeshing.aspect_before,
                            aspect_after = remeshing.aspect_after,
                            objective = run.history[history_index],
                            "remeshed worn panels; continuing"
                        );
                        let old_design = std::mem::replace(&mut design, new_design);
                        let old_problem = std::mem::replace(&mut problem, new_problem);
                        let old = std::mem::replace(&mut leg, next);
                        let mut before = end(old_design, old_problem, old, held_stop, run);
                        before.remeshes_kept = kept_remeshes;
                        before.history_index = history_index - 1;
                        run.remeshes.push(Remeshing {
                            history_index,
                            deviation_before: before.deviation,
                            ..remeshing
                        });
                        if handed_over
                            .as_ref()
                            .is_none_or(|h| before.deviation.max_m <= h.deviation.max_m)
                        {
                            handed_over = Some(before);
                        }
                        continue;
                    }
                    Err(e) => {
                        tracing::warn!(%e, "remeshed design could not be solved; keeping the old panels")
                    }
                }
            }
            Err(e) => tracing::warn!(%e, "remesh refused; keeping the old panels"),
        }
        if failed_search {
            let stop = StopReason::LineSearchFailed;
            return (end(design, problem, leg, stop, run), handed_over);
        }
        let (params, positions) = (&leg.point.params, &leg.point.equilibrium.positions);
        let limit = Some(leg.max_aspect);
        // The same design goes on: its iterates stay candidates for the walk-back.
        let mut trail = std::mem::take(&mut leg.trail);
        match start_leg(
            &problem, params, positions, limit, false, false, &mut trail, run, options,
        ) {
            Ok(next) => leg = next,
            Err(e) => {
                tracing::warn!(%e, "re-solving the current design failed; stopping there");
                leg.trail = trail;
                let stop = StopReason::LineSearchFailed;
                return (end(design, problem, leg, stop, run), handed_over);
            }
        }
    }
}

/// Solves `params` of `problem` warm started from `warm`, pushes its objective to
/// the history when it is a `baseline`, and runs a leg from there (its aspect
/// limit `limit` when given) that takes over `trail` once the solve succeeded.
#[allow(clippy::too_many_arguments)]
fn start_leg(
    problem: &Problem,
    params: &Params,
    warm: &[Point3<f64>],
    limit: Option<f64>,
    baseline: bool,
    may_remesh: bool,
    trail: &mut Trail,
    run: &mut Run<'_>,
    options: &OptimizeOptions,
) -> Result<Leg, EvalError> {
    let mut ev = Evaluator::new(problem, options.newton.clone());
    ev.forward_solves = run.forward_solves;
    ev.projected_adjoints = run.projected_adjoints;
    let started = ev
        .point(params, Some(warm), None)
        .and_then(|p| Ok((ev.gradient(&p, ADJOINT_TOLERANCE)?, p)));
    run.forward_solves = ev.forward_solves;
    run.projected_adjoints = ev.projected_adjoints;
    let (grad, point) = started?;
    if baseline {
        run.history.push(point.eval.value);
    }
    let mut layout = Layout::new(problem, &point.params, options);
    if let Some(limit) = limit {
        layout.max_aspect = limit;
    }
    let bvh = Bvh::new(&problem.target);
    let trail = std::mem::take(trail);
    Ok(descend(
        &mut ev, layout, point, &grad, &bvh, run, may_remesh, trail, options,
    ))
}
