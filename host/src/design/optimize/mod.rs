//! Local optimization of a design (paper §6.1): L-BFGS on the panel coordinates X,
//! the orientation d and the support variables (string and cable rest lengths,
//! plane offsets; [`Params::support_values`]), with the equilibrium eliminated
//! by the adjoint method ([`crate::design::adjoint`]).
//!
//! **Variables.** z = [X / D, a, b, s / D] (s the support variables): lengths in units of the target diagonal
//! D so that one step size fits every model size; (a, b) are the tangent-plane chart
//! of orientations around the start d₀ (radians to first order). Panel rotation is
//! part of X (the membrane is orthotropic, so turning a panel turns its grain);
//! panel translation is a gauge freedom, removed from every gradient and so from
//! every step.
//!
//! **Line search.** Backtracking Armijo along the L-BFGS direction, the first step
//! scaled so that no panel vertex moves more than `first_step` × D (later
//! `max_step` × D, and after a line search that had to shorten its first trial at
//! most twice the move it accepted: a trial beyond that costs a long forward
//! solve through wrinkled fabric and is usually refused). A trial whose
//! forward solve fails, whose model is invalid or whose panels get a triangle of
//! aspect ratio above `max_aspect` is treated as "too long": the step shrinks and
//! nothing from the trial enters the curvature memory. Only the accepted point's
//! gradient is computed (one adjoint solve per iteration), and each trial's forward
//! solve is warm started from the accepted equilibrium.
//!
//! **Stops.** The relative objective decrease of an iteration below `rel_decrease`
//! twice in a row; the deviation bound met; `max_iterations` or `max_forward_solves`
//! reached; or no acceptable step along the direction or along −g.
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
pub mod evaluate;
pub mod figures;
pub mod lbfgs;
pub mod problem;
pub mod restart;
pub mod search;
pub mod smooth;

use nalgebra::{Point2, Point3, Unit, Vector3};
use serde::Serialize;

use crate::design::adjoint::{chart, Gradient};
use crate::design::objective::{Terms, Weights};
use crate::mesh::Bvh;
use crate::model::Design;
use crate::solve::NewtonParams;
use compensate::{compensate, CompensateOptions, Compensation};
use evaluate::{EvalError, Evaluator, Point};
use figures::Deviation;
use lbfgs::Memory;
pub use problem::{Params, Physical, Problem};
use smooth::Smoother;

/// Every tunable of the local optimization.
#[derive(Clone, Debug)]
pub struct OptimizeOptions {
    /// Physical constants (fabric, density, suspension band).
    pub physical: Physical,
    /// Objective weights.
    pub weights: Weights,
    /// Forward-solve parameters.
    pub newton: NewtonParams,
    /// Iterations (accepted steps) at most. Default 40.
    pub max_iterations: usize,
    /// Forward solves at most (trials included). Default 120.
    pub max_forward_solves: usize,
    /// Stop when an iteration lowers O by less than this fraction, twice. Default 1e-4.
    pub rel_decrease: f64,
    /// Stop once the largest deviation is at most this fraction of D (None: never).
    pub target_max_rel: Option<f64>,
    /// ... and the mean deviation at most this fraction of D. Default 0.003.
    pub target_mean_rel: f64,
    /// Largest panel-vertex move of the first step, fraction of D. Default 0.002.
    pub first_step: f64,
    /// Largest panel-vertex move of any step, fraction of D. Default 0.02.
    pub max_step: f64,
    /// Whether d is a variable. Default true.
    pub optimize_orientation: bool,
    /// Whether the support variables (string and cable rest lengths, plane
    /// offsets) are variables. Default true.
    pub optimize_rest_lengths: bool,
    /// Largest panel-triangle aspect ratio a step may create. Default 40.
    pub max_aspect: f64,
    /// Remeshes of the panels at most when the aspect limit holds the optimizer
    /// back ([`restart`]); 0 turns remeshing off. Default 2.
    pub max_remeshes: usize,
    /// A panel is worn (remeshed) once a triangle's aspect ratio exceeds this
    /// fraction of the limit. Default 0.8.
    pub remesh_aspect: f64,
    /// Armijo constant. Default 1e-4.
    pub armijo: f64,
    /// Trials per line search. Default 8.
    pub max_trials: usize,
    /// L-BFGS memory. Default 8.
    pub memory: usize,
    /// Whether trial solves start from the first-order prediction of the
    /// equilibrium ([`crate::design::optimize::evaluate::Evaluator::predict`]) rather than the last one.
    /// Default false (see [`OptimizeOptions::compensated`]).
    pub predictor: bool,
    /// Sobolev smoothing length of the panel gradient in mean edge lengths
    /// ([`smooth`]); 0 turns it off. Default 0 (see [`OptimizeOptions::compensated`]).
    pub smoothing_edges: f64,
    /// Strain compensation of the start (see [`compensate`]); default: no passes
    /// (see [`OptimizeOptions::compensated`]).
    pub compensate: CompensateOptions,
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        Self {
            physical: Physical::default(),
            weights: Weights::default(),
            newton: forward_defaults(),
            max_iterations: 40,
            max_forward_solves: 120,
            rel_decrease: 1e-4,
            target_max_rel: Some(0.015),
            target_mean_rel: 0.003,
            first_step: 0.002,
            max_step: 0.02,
            optimize_orientation: true,
            optimize_rest_lengths: true,
            max_aspect: 40.0,
            max_remeshes: 2,
            remesh_aspect: 0.8,
            armijo: 1e-4,
            max_trials: 8,
            memory: 8,
            predictor: false,
            smoothing_edges: 0.0,
            compensate: CompensateOptions {
                passes: 0,
                ..CompensateOptions::default()
            },
        }
    }
}

impl OptimizeOptions {
    /// The options of `formwork plan`: the defaults plus a strain-compensated start
    /// ([`CompensateOptions::default`], three passes), predicted warm starts of
    /// the trial solves and a Sobolev-smoothed panel gradient (4 edge lengths). Both change the path the optimizer takes through a
    /// non-convex landscape (wrinkled, compressed fabric has several equilibria),
    /// so the plain defaults stay as they were for callers whose figures rest on
    /// them.
    pub fn compensated() -> Self {
        Self {
            predictor: true,
            smoothing_edges: 4.0,
            compensate: CompensateOptions::default(),
            ..Self::default()
        }
    }
}

/// Newton parameters for the optimizer's forward solves: a relative residual of
/// 1e-7 (ample for a gradient whose other errors are larger) and long stages,
/// because a naive panel set can leave the fabric far from equilibrium at the start
/// (flattening distortion), where progress through compressed regions is slow.
pub fn forward_defaults() -> NewtonParams {
    NewtonParams {
        tolerance: 1e-6,
        stage_iterations: 150,
        max_iterations: 400,
        ..NewtonParams::default()
    }
}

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
    /// [`crate::physics::wrinkles`]), 0–1.
    pub wrinkle_area_fraction: f64,
    /// Accepted iterations.
    pub iterations: usize,
    /// Forward solves (trials and failures included).
    pub forward_solves: usize,
    /// Objective after each accepted iteration (the start first); after a remesh
    /// the remeshed design's objective, a new baseline (its index is
    /// [`restart::Remeshing::history_index`]), then that design's iterations.
    pub history: Vec<f64>,
    /// Index in `history` of the returned design's last accepted objective: the
    /// last entry, or one before a remesh whose design ended worse
    /// ([`restart`]: the returned design is the leg end that deviates least).
    pub history_index: usize,
    /// Orientations of the accepted iterates (the start first).
    pub visited: Vec<Vector3<f64>>,
    /// Why it stopped.
    pub stop: StopReason,
    /// Adjoint solves that used the projected Hessian.
    pub projected_adjoints: usize,
    /// What the strain compensation of the start did.
    pub compensation: Compensation,
    /// Deviation after the compensation (the L-BFGS start).
    pub compensated_deviation: Deviation,
    /// Relative force residual of the result's equilibrium (see [`crate::solve`]).
    pub residual_rel: f64,
    /// The remeshes tried, in order; `design` carries those marked
    /// [`restart::Remeshing::kept`] (a prefix).
    pub remeshes: Vec<restart::Remeshing>,
}

/// The variable vector of the optimizer and its mapping to [`Params`].
struct Layout {
    n_panel: usize,
    orientation: bool,
    rest: bool,
    n_supports: usize,
    /// Largest panel-triangle aspect ratio a step may create: `max_aspect`, or a
    /// quarter above the start's worst when that is above it already (the
    /// remesher's slivers), since any step makes a sliver a little worse.
    max_aspect: f64,
    diag: f64,
    d0: Unit<Vector3<f64>>,
    base: Params,
}

impl Layout {
    /// The layout of `problem` with variables starting at `base`.
    fn new(problem: &Problem, base: &Params, options: &OptimizeOptions) -> Self {
        Self {
            n_panel: base.panel.len(),
            orientation: options.optimize_orientation,
            rest: options.optimize_rest_lengths && !base.support_values().is_empty(),
            n_supports: base.support_values().len(),
            max_aspect: options.max_aspect.max(1.25 * problem.worst_aspect(base)),
            diag: problem.diag(),
            d0: base.up,
            base: base.clone(),
        }
    }

    fn len(&self) -> usize {
        2 * self.n_panel
            + if self.orientation { 2 } else { 0 }
            + if self.rest { self.n_supports } else { 0 }
    }

    fn encode(&self, p: &Params) -> Vec<f64> {
        let mut z = Vec::with_capacity(self.len());
        for v in &p.panel {
            z.push(v.x / self.diag);
            z.push(v.y / self.diag);
        }
        if self.orientation {
            // The chart is centred on d₀ and the start is d₀.
            z.extend([0.0, 0.0]);
        }
        if self.rest {
            z.extend(p.support_values().iter().map(|l| l / self.diag));
        }
        z
    }

    fn decode(&self, z: &[f64]) -> Params {
        let panel = (0..self.n_panel)
            .map(|i| Point2::new(z[2 * i] * self.diag, z[2 * i + 1] * self.diag))
            .collect();
        let mut k = 2 * self.n_panel;
        let up = if self.orientation {
            k += 2;
            chart(&self.d0, z[k - 2], z[k - 1]).0
        } else {
            self.base.up
        };
        let mut params = Params {
            panel,
            up,
            ..self.base.clone()
        };
        if self.rest {
            let s: Vec<f64> = z[k..k + self.n_supports]
                .iter()
                .map(|l| l * self.diag)
                .collect();
            params.set_support_values(&s);
        }
        params
    }

    fn gradient(&self, z: &[f64], g: &Gradient) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len());
        for v in &g.panel {
            out.push(v.x * self.diag);
            out.push(v.y * self.diag);
        }
        let mut k = 2 * self.n_panel;
        if self.orientation {
            let (_, j) = chart(&self.d0, z[k], z[k + 1]);
            out.push(g.up.dot(&j[0]));
            out.push(g.up.dot(&j[1]));
            k += 2;
        }
        if self.rest {
            out.extend(g.support_values().iter().map(|v| v * self.diag));
        }
        debug_assert_eq!(k + if self.rest { self.n_supports } else { 0 }, out.len());
        out
    }

    /// Largest panel-vertex move of step `dz`, in units of D.
    fn panel_move(&self, dz: &[f64]) -> f64 {
        (0..self.n_panel)
            .map(|i| dz[2 * i].hypot(dz[2 * i + 1]))
            .fold(0.0, f64::max)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Optimizes `design` from its own panels and orientation (or `start_up` when it has
/// none). Errors only when the starting design cannot be solved; a run that cannot
/// improve returns the start with its figures.
pub fn optimize(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    optimize_from(design, start_up, None, options)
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
    design.validate()?;
    let problem = Problem::new(design, options.physical.clone(), options.weights);
    let base = problem.params_of(design, start_up);
    let layout = Layout::new(&problem, &base, options);
    let mut ev = Evaluator::new(&problem, options.newton.clone());
    let warm = warm.filter(|w| w.len() == problem.target.positions.len());
    let start = ev.point(&base, warm, None)?;
    let bvh = Bvh::new(&problem.target);
    let naive_deviation = Deviation::measure(&problem.target, &bvh, &start.equilibrium.positions);
    let initial = (start.eval.value, start.eval.terms);
    let naive_predicted = start.equilibrium.positions.clone();
    let (start, compensation) = compensate(&mut ev, start, &bvh, &options.compensate);
    let compensated_deviation =
        Deviation::measure(&problem.target, &bvh, &start.equilibrium.positions);
    let grad0 = ev.gradient(&start, 1e-8)?;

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
        remeshes: Vec::new(),
    };
    let leg = descend(
        &mut ev,
        layout,
        start,
        &grad0,
        &bvh,
        &mut run,
        options.max_remeshes > 0,
        options,
    );
    drop(ev);
    let done = restart::continue_remeshed(design.clone(), problem, leg, &mut run, options);
    let (problem, cur) = (&done.problem, done.point);
    let mut out = done.design;
    problem.store(
        &cur.params,
        &mut out,
        design.orientation.as_ref().and_then(|o| o.stability),
    );
    Ok(Optimized {
        seam_mismatch_max_m: figures::seam_mismatch_max(problem, &cur.params),
        wrinkle_area_fraction: crate::physics::predict_wrinkles(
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
        compensation,
        compensated_deviation,
        residual_rel: cur.equilibrium.residual_rel,
        params: cur.params,
        remeshes: run.remeshes,
    })
}

/// What accumulates over the legs of one optimization (one leg per design: the
/// start's, then each remeshed one's).
struct Run {
    history: Vec<f64>,
    visited: Vec<Vector3<f64>>,
    iterations: usize,
    forward_solves: usize,
    projected_adjoints: usize,
    remeshes: Vec<restart::Remeshing>,
}

/// How a leg ended.
enum LegEnd {
    /// The optimization is over.
    Stop(StopReason),
    /// The aspect limit holds it back: after an accepted step that left a worn
    /// panel (`failed_search` false) or in a line search that found nothing
    /// (`failed_search` true).
    Remesh {
        /// Whether the last line search failed.
        failed_search: bool,
    },
}

/// The last point of a leg, its aspect limit and how it ended.
struct Leg {
    point: Point,
    max_aspect: f64,
    end: LegEnd,
}

/// L-BFGS from `start` (gradient `grad`) on the evaluator's problem until a stop,
/// or with `may_remesh` until the aspect limit holds it back. Accepted iterates
/// go into `run`; the evaluator's counters are `run`'s on entry and exit.
#[allow(clippy::too_many_arguments)]
fn descend(
    ev: &mut Evaluator<'_>,
    layout: Layout,
    start: Point,
    grad: &Gradient,
    bvh: &Bvh,
    run: &mut Run,
    may_remesh: bool,
    options: &OptimizeOptions,
) -> Leg {
    let problem = ev.problem();
    let smoother = if options.smoothing_edges > 0.0 {
        match Smoother::new(problem, options.smoothing_edges) {
            Ok(s) => Some(s),
            Err(e) => {
                tracing::warn!(%e, "gradient smoother unavailable; using the plain gradient");
                None
            }
        }
    } else {
        None
    };
    let worn = |p: &Params| problem.worst_aspect(p) > options.remesh_aspect * layout.max_aspect;
    let mut z = layout.encode(&start.params);
    let mut g = layout.gradient(&z, grad);
    let mut cur = start;
    let mut memory = Memory::new(options.memory);
    let mut small = 0;
    let mut last_move: Option<f64> = None;
    let mut held = false;
    let end = loop {
        if let Some(max_rel) = options.target_max_rel {
            let dev = Deviation::measure(&problem.target, bvh, &cur.equilibrium.positions);
            if dev.max_rel_diag <= max_rel && dev.mean_rel_diag <= options.target_mean_rel {
                break LegEnd::Stop(StopReason::DeviationReached);
            }
        }
        if run.iterations >= options.max_iterations {
            break LegEnd::Stop(StopReason::MaxIterations);
        }
        if ev.forward_solves >= options.max_forward_solves {
            break LegEnd::Stop(StopReason::MaxForwardSolves);
        }
        if held && may_remesh {
            break LegEnd::Remesh {
                failed_search: false,
            };
        }
        let mut refused = false;
        let mut search = |ev: &mut Evaluator<'_>, memory: &Memory, move_cap: Option<f64>| {
            let sm = smoother.as_ref();
            let found = line_search(&layout, ev, &cur, &z, &g, memory, sm, move_cap, options);
            refused |= found.aspect_refused;
            found.step
        };
        let mut step = search(ev, &memory, last_move.map(|m| 2.0 * m));
        if step.is_none() && !memory.is_empty() {
            memory.clear();
            step = search(ev, &memory, None);
        }
        let Some((z_new, point, whole)) = step else {
            break if refused && may_remesh {
                LegEnd::Remesh {
                    failed_search: true,
                }
            } else {
                LegEnd::Stop(StopReason::LineSearchFailed)
            };
        };
        let grad = match ev.gradient(&point, 1e-8) {
            Ok(grad) => grad,
            Err(e) => {
                tracing::warn!(%e, "adjoint failed at an accepted point; stopping there");
                let decrease = cur.eval.value - point.eval.value;
                if decrease > 0.0 {
                    cur = point;
                    run.iterations += 1;
                    run.history.push(cur.eval.value);
                    run.visited.push(cur.params.up.into_inner());
                }
                break LegEnd::Stop(StopReason::LineSearchFailed);
            }
        };
        let g_new = layout.gradient(&z_new, &grad);
        let s: Vec<f64> = z_new.iter().zip(&z).map(|(a, b)| a - b).collect();
        last_move = (!whole).then(|| layout.panel_move(&s));
        let y: Vec<f64> = g_new.iter().zip(&g).map(|(a, b)| a - b).collect();
        memory.push(s, y);
        let rel = (cur.eval.value - point.eval.value) / cur.eval.value.abs().max(f64::MIN_POSITIVE);
        tracing::debug!(
            iteration = run.iterations,
            objective = point.eval.value,
            rel,
            forward_solves = ev.forward_solves,
            "accepted step"
        );
        z = z_new;
        g = g_new;
        cur = point;
        held = refused && worn(&cur.params);
        run.iterations += 1;
        run.history.push(cur.eval.value);
        run.visited.push(cur.params.up.into_inner());
        small = if rel < options.rel_decrease {
            small + 1
        } else {
            0
        };
        if small >= 2 {
            break LegEnd::Stop(StopReason::Converged);
        }
    };
    run.forward_solves = ev.forward_solves;
    run.projected_adjoints = ev.projected_adjoints;
    Leg {
        point: cur,
        max_aspect: layout.max_aspect,
        end,
    }
}

/// What one line search found: the accepted variables, point and whether the
/// first trial was taken whole (None: nothing acceptable), and whether a trial
/// was refused for the aspect limit.
struct Found {
    step: Option<(Vec<f64>, Point, bool)>,
    aspect_refused: bool,
}

/// One backtracking line search from `cur` (variables `z`, gradient `g`), its
/// first panel move at most `move_cap` × D when given.
#[allow(clippy::too_many_arguments)]
fn line_search(
    layout: &Layout,
    ev: &mut Evaluator<'_>,
    cur: &Point,
    z: &[f64],
    g: &[f64],
    memory: &Memory,
    smoother: Option<&Smoother>,
    move_cap: Option<f64>,
    options: &OptimizeOptions,
) -> Found {
    let none = |aspect_refused| Found {
        step: None,
        aspect_refused,
    };
    let mut dir = match smoother {
        Some(sm) => memory.preconditioned_direction(g, &mut |v| sm.apply(v)),
        None => memory.direction(g),
    };
    let mut slope = dot(&dir, g);
    if slope.is_nan() || slope >= 0.0 {
        dir = g.iter().map(|v| -v).collect();
        slope = -dot(g, g);
    }
    if slope == 0.0 {
        return none(false);
    }
    let moves = layout.panel_move(&dir);
    let cap = if memory.is_empty() {
        options.first_step
    } else {
        options.max_step
    };
    let cap = move_cap.map_or(cap, |m| cap.min(m));
    let mut alpha = if moves > cap { cap / moves } else { 1.0 };
    let problem = ev.problem();
    // The predictor is linear in the step, so one solve serves every trial: the
    // warm start of trial α is x + (α/α₀)·Δx₀.
    let alpha0 = alpha;
    let predicted = if options.predictor {
        let zt: Vec<f64> = z.iter().zip(&dir).map(|(a, d)| a + alpha0 * d).collect();
        ev.predict(cur, &layout.decode(&zt))
    } else {
        None
    };
    let mut aspect_refused = false;
    for _ in 0..options.max_trials {
        if ev.forward_solves >= options.max_forward_solves {
            return none(aspect_refused);
        }
        let zt: Vec<f64> = z.iter().zip(&dir).map(|(a, d)| a + alpha * d).collect();
        let params = layout.decode(&zt);
        if problem.worst_aspect(&params) > layout.max_aspect {
            aspect_refused = true;
            alpha *= 0.3;
            continue;
        }
        let warm: Vec<Point3<f64>> = match &predicted {
            Some(dx) => cur
                .equilibrium
                .positions
                .iter()
                .zip(dx)
                .map(|(x, d)| x + d * (alpha / alpha0))
                .collect(),
            None => cur.equilibrium.positions.clone(),
        };
        match ev.point(&params, Some(&warm), None) {
            Ok(p) if p.eval.value <= cur.eval.value + options.armijo * alpha * slope => {
                return Found {
                    step: Some((zt, p, alpha == alpha0)),
                    aspect_refused,
                };
            }
            Ok(p) => {
                // Minimizer of the quadratic through f(0), f'(0) and f(α), kept in [0.1α, 0.5α].
                let f0 = cur.eval.value;
                let denom = 2.0 * (p.eval.value - f0 - slope * alpha);
                let next = if denom > 0.0 {
                    -slope * alpha * alpha / denom
                } else {
                    0.5 * alpha
                };
                alpha = next.clamp(0.1 * alpha, 0.5 * alpha);
            }
            Err(e) => {
                tracing::debug!(%e, alpha, "trial step failed; shortening");
                alpha *= 0.3;
            }
        }
    }
    none(aspect_refused)
}
