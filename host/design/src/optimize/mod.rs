//! Local optimization of a design (paper §6.1): L-BFGS on the panel coordinates X,
//! the orientation d and the support variables (string and cable rest lengths,
//! plane offsets; [`Params::support_values`]), with the equilibrium eliminated
//! by the adjoint method ([`crate::adjoint`]).
//!
//! **Variables** (`variables`): panel coordinates, orientation chart and support
//! values in one vector scaled by the target diagonal.
//!
//! **Line search** (`line_search`): backtracking Armijo along the L-BFGS
//! direction, trials too long for the solver or the aspect limit shortened; a
//! trial that moves a vertex into or out of the suspension set Ψ and fails is
//! retried at the same length with the orientation held.
//!
//! **Descent** (`descent`): one leg of L-BFGS on one design, until a stop or a
//! remesh.
//!
//! **Stops.** The relative objective decrease of an iteration below `rel_decrease`
//! twice in a row; the deviation bound met; `max_iterations` or `max_forward_solves`
//! reached; no acceptable step along the direction or along −g; or, in the
//! orientation search, the start is outpaced by another at the race's
//! checkpoint ([`crate::race`]: the result is then not checked for
//! robustness, since it will not be written unless every other start failed).
//!
//! **Remeshing.** A step that would make a panel triangle's aspect ratio exceed
//! `max_aspect` is shortened instead. When that holds the optimizer back (see
//! [`restart`]), the worn panels are remeshed, the equilibrium is carried over as
//! the warm start and the optimization continues on the new design with the budget
//! left; the history records the remeshed design's objective as a new baseline.
//! The result is the leg end that deviates least from the target, which need
//! not be the remeshed one.
//!
//! Everything is sequential and ordered, so a run is deterministic for given input
//! and options.

pub mod compensate;
mod descent;
pub mod evaluate;
pub mod figures;
pub mod lbfgs;
mod line_search;
mod options;
pub mod problem;
mod remesh;
pub mod restart;
pub mod robust;
pub mod search;
mod selection;
pub mod smooth;
mod variables;

use nalgebra::{Point3, Unit, Vector3};
use serde::Serialize;

use crate::model::Design;
use crate::objective::Terms;
use crate::race::Lane;
use compensate::{compensate, Compensation};
use descent::{descend, Run};
use evaluate::{EvalError, Evaluator};
use figures::Deviation;
use formwork_mesh::Bvh;
pub use options::{forward_defaults, forward_method, OptimizeOptions, SCREEN_ITERATIONS};
pub use problem::{Params, Physical, Problem};
use robust::{Trail, WalkBack};
use variables::Layout;

/// Relative residual the optimizer's adjoint solves must reach: that of the forward
/// solves themselves ([`forward_defaults`]), since a gradient more exact than the
/// equilibrium it linearizes gains nothing, and a tighter bound stops runs whose
/// iterative refinement cannot reach it.
const ADJOINT_TOLERANCE: f64 = 1e-6;

/// Why the optimizer stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The objective stopped decreasing (relative decrease below the bound).
    Converged,
    /// The deviation bound was met.
    DeviationReached,
    /// The iteration limit.
    MaxIterations,
    /// The forward-solve budget.
    MaxForwardSolves,
    /// No step along the search direction or the gradient was acceptable.
    LineSearchFailed,
    /// Another start of the orientation search was far ahead at the race's
    /// checkpoint ([`crate::race`]).
    Outpaced,
}

/// Why the optimizer could not start.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// The design is invalid.
    #[error("design: {0}")]
    Design(#[from] crate::model::ModelError),
    /// The starting design could not be solved or evaluated.
    #[error("starting design: {0}")]
    Start(#[from] EvalError),
}

/// The outcome of one local optimization.
#[derive(Clone, Debug)]
pub struct Optimized {
    /// The optimized design (panels, orientation, string lengths).
    pub design: Design,
    /// Its variables.
    pub params: Params,
    /// Predicted (deformed) positions of the sewn vertices, m.
    pub predicted: Vec<Point3<f64>>,
    /// Predicted positions with the starting (naive) panels, m, on the starting
    /// design's sewn vertices (after a remesh their count differs from `predicted`).
    pub naive_predicted: Vec<Point3<f64>>,
    /// O before and after.
    pub initial_objective: f64,
    /// O at the result.
    pub final_objective: f64,
    /// Terms before.
    pub initial_terms: Terms,
    /// Terms at the result.
    pub final_terms: Terms,
    /// Deviation of the naive panels' shape.
    pub naive_deviation: Deviation,
    /// Deviation of the optimized shape from the starting design's target.
    pub deviation: Deviation,
    /// Largest seam length mismatch of the result, m.
    pub seam_mismatch_max_m: f64,
    /// Wrinkle-prone fraction of the deformed area (paper §8.6,
    /// [`formwork_physics::wrinkles`]), 0–1.
    pub wrinkle_area_fraction: f64,
    /// Accepted iterations.
    pub iterations: usize,
    /// Forward solves (trials and failures included).
    pub forward_solves: usize,
    /// Objective after each accepted iteration (the start first); after a remesh
    /// the remeshed design's objective, a new baseline (its index is
    /// [`restart::Remeshing::history_index`]), then that design's iterations.
    pub history: Vec<f64>,
    /// Index in `history` of the returned design's objective: the last entry,
    /// one before a remesh whose design ended worse ([`restart`]: the returned
    /// design is the leg end that deviates least), or an earlier iterate when
    /// the leg's end was near a snap-through ([`robust`]).
    pub history_index: usize,
    /// Orientations of the accepted iterates (the start first).
    pub visited: Vec<Vector3<f64>>,
    /// Why it stopped.
    pub stop: StopReason,
    /// Adjoint solves that used the projected Hessian.
    pub projected_adjoints: usize,
    /// Line searches whose trial moved a vertex into or out of the suspension set
    /// Ψ, failed, and went on with the orientation held (module doc: line search).
    pub orientation_holds: usize,
    /// What the strain compensation of the start did.
    pub compensation: Compensation,
    /// Deviation after the compensation (the L-BFGS start).
    pub compensated_deviation: Deviation,
    /// Relative force residual of the result's equilibrium (see [`formwork_physics::solve`]).
    pub residual_rel: f64,
    /// The remeshes tried, in order; `design` carries those marked
    /// [`restart::Remeshing::kept`] (a prefix).
    pub remeshes: Vec<restart::Remeshing>,
    /// The robustness check of the result and the walk-back to an earlier
    /// iterate ([`robust`]; empty when [`OptimizeOptions::robustness`] is None).
    pub walk_back: WalkBack,
}

/// Optimizes `design` from its own panels and orientation (or `start_up` when it has
/// none). Errors only when the starting design cannot be solved; a run that cannot
/// improve returns the start with its figures.
pub fn optimize(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    optimize_with(design, start_up, None, None, options)
}

/// [`optimize`] as one start of the orientation search: at `lane`'s checkpoint
/// the run asks whether another start is far ahead, and stops there if so
/// ([`StopReason::Outpaced`]).
pub fn optimize_in_race(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    lane: &Lane<'_>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    optimize_with(design, start_up, None, Some(lane), options)
}

/// [`optimize`] with the first forward solve warm started from `warm` (m, one
/// position per sewn vertex; ignored when the count differs) instead of the
/// target. Fabric that wrinkles has more than one equilibrium, and continuing an
/// optimization (after adding a support, say) must stay on the branch it left.
pub fn optimize_from(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    warm: Option<&[Point3<f64>]>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    optimize_with(design, start_up, warm, None, options)
}

fn optimize_with(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    warm: Option<&[Point3<f64>]>,
    lane: Option<&Lane<'_>>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    design.validate()?;
    let problem = Problem::new(design, options.physical.clone(), options.weights);
    let base = problem.params_of(design, start_up);
    let layout = Layout::new(&problem, &base, options);
    let mut ev = Evaluator::new(&problem, options.newton.clone());
    let warm = warm.filter(|w| w.len() == problem.target.positions.len());
    let start = ev.start(&base, warm)?;
    let bvh = Bvh::new(&problem.target);
    let naive_deviation = Deviation::measure(&problem.target, &bvh, &start.equilibrium.positions);
    let initial = (start.eval.value, start.eval.terms);
    let naive_predicted = start.equilibrium.positions.clone();
    let (start, compensation) = compensate(&mut ev, start, &bvh, &options.compensate);
    let compensated_deviation =
        Deviation::measure(&problem.target, &bvh, &start.equilibrium.positions);
    let grad0 = ev.gradient(&start, ADJOINT_TOLERANCE)?;

    // The objective of the naive start, then of each kept compensation pass.
    let mut history = vec![initial.0];
    history.extend(
        compensation
            .passes
            .iter()
            .filter(|p| p.accepted)
            .map(|p| p.objective),
    );
    let mut run = Run {
        visited: vec![start.params.up.into_inner()],
        history,
        iterations: 0,
        forward_solves: 0,
        projected_adjoints: 0,
        orientation_holds: 0,
        remeshes: Vec::new(),
        lane,
    };
    let leg = descend(
        &mut ev,
        layout,
        start,
        &grad0,
        &bvh,
        &mut run,
        options.max_remeshes > 0,
        Trail::new(),
        options,
    );
    drop(ev);
    let target = problem.target.clone();
    let done = restart::continue_remeshed(design.clone(), problem, leg, &mut run, options);
    let (done, walk_back) = if done.stop == StopReason::Outpaced {
        (done, WalkBack::default())
    } else {
        robust::walk_back(done, &target, &bvh, options)
    };
    let (problem, cur) = (&done.problem, done.point);
    let mut out = done.design;
    problem.store(
        &cur.params,
        &mut out,
        design.orientation.as_ref().and_then(|o| o.stability),
    );
    Ok(Optimized {
        seam_mismatch_max_m: figures::seam_mismatch_max(problem, &cur.params),
        wrinkle_area_fraction: formwork_physics::predict_wrinkles(
            &cur.model,
            &cur.equilibrium.positions,
        )
        .area_fraction,
        design: out,
        predicted: cur.equilibrium.positions.clone(),
        naive_predicted,
        initial_objective: initial.0,
        final_objective: cur.eval.value,
        initial_terms: initial.1,
        final_terms: cur.eval.terms,
        naive_deviation,
        deviation: done.deviation,
        iterations: run.iterations,
        forward_solves: run.forward_solves,
        history: run.history,
        history_index: done.history_index,
        visited: run.visited,
        stop: done.stop,
        projected_adjoints: run.projected_adjoints,
        orientation_holds: run.orientation_holds,
        compensation,
        compensated_deviation,
        residual_rel: cur.equilibrium.residual_rel,
        params: cur.params,
        remeshes: run.remeshes,
        walk_back,
    })
}
