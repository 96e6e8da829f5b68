//! The driver of one local optimization (paper §6.1 with the remesh and
//! restart of §6.5): it owns the current design, its problem and evaluator,
//! the forward-solve budget (the evaluator's count) and the leg ends that may
//! still be returned, and runs a loop of explicit stages that ends with a pure
//! selection of the returned design.
//!
//! **Start** (before the loop). The design is validated and solved (Newton
//! with load continuation, relaxation where that fails), strain-compensated
//! ([`super::compensate`]) and its gradient taken; an error here is the only
//! one the optimization returns ([`OptimizeError`]), since nothing follows a
//! start that cannot be solved. The history starts with the naive objective
//! and each kept compensation pass.
//!
//! **Stages.**
//!
//! | stage | what runs | next |
//! |-------|-----------|------|
//! | `Descend` | one leg of L-BFGS on the current design (the private module `descent`) | `Done(stop)` at a stop; `Remesh(held)` when the aspect limit holds the leg back and the leg may remesh |
//! | `Remesh` | the worn panels re-triangulated ([`remesh`]) and the new design solved from the carried equilibrium | `Descend` on the new design; `Done(held's stop)` when fewer than two forward solves are left; after a refused remesh or a failed solve `Resolve` when a step left the worn panel, `Done(line search failed)` when the line search had found nothing |
//! | `Resolve` | the current design solved again from its own equilibrium | `Descend` on the same design without remeshing; `Done(line search failed)` when the solve fails |
//! | `Done` | the selection below | — |
//!
//! **Why remesh.** A step that would make a panel triangle's aspect ratio pass
//! the leg's limit is shortened, and once that holds the optimizer back the
//! thin triangles, not the objective, decide where it stops. Remeshing the worn
//! panels lifts the limit; a remesh costs one forward solve (the new design's)
//! and needs one more for a trial to be worth it, hence the two-solve rule. At
//! most `max_remeshes` remeshes per optimization: a leg on the last allowed
//! remesh's design keeps going under its limit instead.
//!
//! **How.** The current variables are stored into the design; every panel with
//! a triangle above `remesh_aspect` × A (after a failed search with none above
//! it, the single worst panel) is remeshed ([`remesh`]). The remeshed design's
//! problem and evaluator replace the current ones; its start is solved from
//! the old equilibrium carried over by the remesh's barycentric transfer, and
//! L-BFGS restarts with empty memory, a fresh solver and the iterations and
//! forward solves left.
//!
//! **Why resolve.** A refused remesh (a support on a dropped vertex, no thinner
//! triangles) or a remeshed design that cannot be solved leaves the old design,
//! which after an accepted step is still a valid place to continue: it is
//! solved again from its own equilibrium on a fresh solver (one forward solve),
//! keeps its aspect limit and its trail (its iterates stay walk-back
//! candidates) and is not remeshed again: the remesh of its worn panels has
//! just been refused or failed. After a failed line search there is no step to continue from, and the
//! optimization stops.
//!
//! **History.** A remeshed design has another discretization of the same
//! target, so its objective is not comparable with the last accepted one: it
//! is pushed to the history as a new baseline ([`Remeshing::history_index`]),
//! and the objective decreases strictly between baselines.
//!
//! **Done: which design is returned.** Every leg end handed over to a remesh
//! stays a candidate, because a remeshed leg can end worse than the design it
//! started from. The selection is pure (it reads figures already measured):
//!
//! 1. among the leg ends, the one with the smallest largest deviation from the
//!    starting design's target, the latest on a tie
//!    (the private module `selection`). The objective cannot decide: its terms
//!    are sums per vertex, per edge and per seam point, so a finer
//!    discretization of the same shape has a larger O (the reason a remesh
//!    starts a new baseline). The deviation is a distance to one surface, the
//!    same for every candidate, and its maximum is the figure the caller
//!    bounds (the deviation stop, `plan --max-deviation`). The remeshes tried
//!    all stay in the record, [`Remeshing::kept`] saying whether the returned
//!    design carries each one;
//! 2. on that leg end, with [`OptimizeOptions::robustness`], the newest
//!    iterate that is not near a snap-through ([`robust`], its order in
//!    `selection` too); not after [`StopReason::Outpaced`], whose design
//!    is written only when every other start failed.
//!
//! The stop reported is the last leg's. Everything is sequential and ordered
//! (the walk-back's checks run on helper threads with the verdicts of a loop),
//! so a run is deterministic for given input and options.

use nalgebra::{Point3, Unit, Vector3};
use typed_arena::Arena;

use super::compensate::{compensate, Compensation};
use super::descent::{descend, Held, LegEnd, LegStart, OnHeld, Rules, StopReason};
use super::evaluate::{EvalError, Evaluator, Point, ADJOINT_TOLERANCE};
use super::figures::{self, Deviation};
use super::options::OptimizeOptions;
use super::problem::{Params, Problem};
use super::record::{Path, Record, Trail};
use super::remesh::{self, carry, Remeshed, Remeshing};
use super::robust::{self, Dropped, WalkBack};
use super::selection;
use super::variables::Layout;
use crate::adjoint::Gradient;
use crate::model::Design;
use crate::objective::Terms;
use crate::race::Lane;
use formwork_mesh::Bvh;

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
    /// [`Remeshing::history_index`]), then that design's iterations.
    pub history: Vec<f64>,
    /// Index in `history` of the returned design's objective: the last entry,
    /// one before a remesh whose design ended worse (module doc: the returned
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
    /// Ψ, failed, and went on with the orientation held ([`super`] module doc: line
    /// search).
    pub orientation_holds: usize,
    /// What the strain compensation of the start did.
    pub compensation: Compensation,
    /// Deviation after the compensation (the L-BFGS start).
    pub compensated_deviation: Deviation,
    /// Relative force residual of the result's equilibrium (see [`formwork_physics::solve`]).
    pub residual_rel: f64,
    /// The remeshes tried, in order; `design` carries those marked
    /// [`Remeshing::kept`] (a prefix).
    pub remeshes: Vec<Remeshing>,
    /// The robustness check of the result and the walk-back to an earlier
    /// iterate ([`robust`]; empty when [`OptimizeOptions::robustness`] is None).
    pub walk_back: WalkBack,
}

/// A problem with the BVH of its target, allocated once per design.
struct Posed {
    problem: Problem,
    bvh: Bvh,
}

impl Posed {
    fn new(design: &Design, options: &OptimizeOptions) -> Self {
        let problem = Problem::new(design, options.physical.clone(), options.weights);
        let bvh = Bvh::new(&problem.target);
        Self { problem, bvh }
    }

    /// Deviation of `point` from this problem's target.
    fn deviation(&self, point: &Point) -> Deviation {
        Deviation::measure(
            &self.problem.target,
            &self.bvh,
            &point.equilibrium.positions,
        )
    }
}

/// One stage of the loop (module doc).
enum Stage {
    /// A leg of L-BFGS on the current design from its current point (boxed:
    /// the gradient is the largest part of a stage).
    Descend(Box<LegStart>, OnHeld),
    /// The aspect limit held the leg back: remesh the worn panels.
    Remesh(Held),
    /// Solve the current design again and go on without remeshing.
    Resolve,
    /// The optimization is over; select the returned design.
    Done(StopReason),
}

/// A leg end that may be returned (module doc: which design is returned).
struct Candidate<'a> {
    design: Design,
    posed: &'a Posed,
    path: Path,
    /// Deviation of its point from the starting design's target.
    deviation: Deviation,
    /// Remeshes the design carries.
    remeshes_kept: usize,
    /// Index in the history of its point's objective.
    history_index: usize,
}

/// What the start measured, for [`Optimized`].
struct Start {
    naive_predicted: Vec<Point3<f64>>,
    initial_objective: f64,
    initial_terms: Terms,
    naive_deviation: Deviation,
    compensation: Compensation,
    compensated_deviation: Deviation,
}

/// The state of one optimization (module doc).
struct Driver<'a> {
    options: &'a OptimizeOptions,
    lane: Option<&'a Lane<'a>>,
    /// Where the problems of the remeshed designs are allocated.
    problems: &'a Arena<Posed>,
    /// The starting design's problem: every candidate's deviation is measured
    /// from its target.
    origin: &'a Posed,
    /// The stability stored with the returned orientation (the input's).
    stability: Option<f64>,
    start: Start,
    /// The current design, its problem and evaluator, its point and trail.
    design: Design,
    posed: &'a Posed,
    ev: Evaluator<'a>,
    path: Path,
    /// The aspect limit of the current leg.
    max_aspect: f64,
    record: Record,
    remeshes: Vec<Remeshing>,
    /// Leg ends handed over to a remesh, in order.
    handed_over: Vec<Candidate<'a>>,
}

/// Optimizes `design` from `start_up` (when it has no orientation), its first
/// solve warm started from `warm` when the count fits, in the race of `lane`.
pub(super) fn optimize(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    warm: Option<&[Point3<f64>]>,
    lane: Option<&Lane<'_>>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    design.validate()?;
    let problems = Arena::new();
    let (driver, first) = Driver::start(&problems, design, start_up, warm, lane, options)?;
    Ok(driver.run(first))
}

impl<'a> Driver<'a> {
    /// The start of the module doc, and the first leg.
    fn start(
        problems: &'a Arena<Posed>,
        design: &Design,
        start_up: Unit<Vector3<f64>>,
        warm: Option<&[Point3<f64>]>,
        lane: Option<&'a Lane<'a>>,
        options: &'a OptimizeOptions,
    ) -> Result<(Self, Stage), OptimizeError> {
        let origin: &'a Posed = problems.alloc(Posed::new(design, options));
        let problem = &origin.problem;
        let base = problem.params_of(design, start_up);
        let layout = Layout::new(problem, &base, options);
        let mut ev = Evaluator::new(problem, options.newton.clone());
        let warm = warm.filter(|w| w.len() == problem.target.positions.len());
        let naive = ev.start(&base, warm)?;
        let naive_deviation = origin.deviation(&naive);
        let (initial_objective, initial_terms) = (naive.eval.value, naive.eval.terms);
        let naive_predicted = naive.equilibrium.positions.clone();
        let (point, compensation) = compensate(&mut ev, naive, &origin.bvh, &options.compensate);
        let compensated_deviation = origin.deviation(&point);
        let grad = ev.gradient(&point, ADJOINT_TOLERANCE)?;
        // The objective of the naive start, then of each kept compensation pass.
        let mut history = vec![initial_objective];
        history.extend(
            (compensation.passes.iter())
                .filter(|p| p.accepted)
                .map(|p| p.objective),
        );
        let record = Record {
            visited: vec![point.params.up.into_inner()],
            history,
            iterations: 0,
            orientation_holds: 0,
        };
        let on_held = if options.max_remeshes > 0 {
            OnHeld::Remesh
        } else {
            OnHeld::KeepGoing
        };
        let driver = Self {
            options,
            lane,
            problems,
            origin,
            stability: design.orientation.as_ref().and_then(|o| o.stability),
            start: Start {
                naive_predicted,
                initial_objective,
                initial_terms,
                naive_deviation,
                compensation,
                compensated_deviation,
            },
            design: design.clone(),
            posed: origin,
            ev,
            path: Path {
                point,
                trail: Trail::new(),
            },
            max_aspect: layout.max_aspect,
            record,
            remeshes: Vec::new(),
            handed_over: Vec::new(),
        };
        Ok((
            driver,
            Stage::Descend(Box::new(LegStart { layout, grad }), on_held),
        ))
    }

    /// The stage loop of the module doc, from `stage`.
    fn run(mut self, mut stage: Stage) -> Optimized {
        loop {
            stage = match stage {
                Stage::Descend(start, on_held) => self.descend(*start, on_held),
                Stage::Remesh(held) => self.remesh(held),
                Stage::Resolve => self.resolve(),
                Stage::Done(stop) => return self.finish(stop),
            };
        }
    }

    /// `Descend`: one leg from the current point.
    fn descend(&mut self, start: LegStart, on_held: OnHeld) -> Stage {
        self.max_aspect = start.layout.max_aspect;
        let rules = Rules {
            options: self.options,
            bvh: &self.posed.bvh,
            lane: self.lane,
            on_held,
        };
        match descend(
            &mut self.ev,
            &mut self.path,
            &mut self.record,
            start,
            &rules,
        ) {
            LegEnd::Stop(stop) => Stage::Done(stop),
            LegEnd::Held(held) => Stage::Remesh(held),
        }
    }

    /// `Remesh`: the current design's worn panels, or the way on without.
    fn remesh(&mut self, held: Held) -> Stage {
        let held_stop = match held {
            Held::SearchFailed => StopReason::LineSearchFailed,
            Held::AfterStep => StopReason::MaxForwardSolves,
        };
        // The remeshed design's solve and at least one trial.
        if self.ev.forward_solves + 2 > self.options.max_forward_solves {
            return Stage::Done(held_stop);
        }
        let worn_above = self.options.remesh_aspect * self.max_aspect;
        let problem = &self.posed.problem;
        match remesh::remesh(&self.design, problem, &self.path.point.params, worn_above) {
            Ok(remeshed) => match self.continue_remeshed(remeshed) {
                Ok(next) => return next,
                Err(e) => {
                    tracing::warn!(%e, "remeshed design could not be solved; keeping the old panels")
                }
            },
            Err(e) => tracing::warn!(%e, "remesh refused; keeping the old panels"),
        }
        match held {
            Held::SearchFailed => Stage::Done(StopReason::LineSearchFailed),
            Held::AfterStep => Stage::Resolve,
        }
    }

    /// Solves `remeshed`'s design from the carried equilibrium and makes it
    /// the current design, the old one's leg end a candidate; on an error the
    /// current design stays (its evaluator counting the failed solve).
    fn continue_remeshed(&mut self, remeshed: Remeshed) -> Result<Stage, EvalError> {
        let Remeshed {
            design,
            transfer,
            record: remeshing,
        } = remeshed;
        let posed: &'a Posed = self.problems.alloc(Posed::new(&design, self.options));
        let params = posed.problem.params_of(&design, self.path.point.params.up);
        let warm = carry(&transfer, &self.path.point.equilibrium.positions);
        let (ev, solved) = solve(
            &mut self.ev,
            &posed.problem,
            &params,
            &warm,
            true,
            self.options,
        );
        let (point, grad) = solved?;
        let layout = Layout::new(&posed.problem, &point.params, self.options);
        // The old design's leg end, carrying the remeshes so far.
        let history_index = self.record.history.len();
        let deviation = self.origin.deviation(&self.path.point);
        let fresh = Path {
            point,
            trail: Trail::new(),
        };
        let old = Candidate {
            design: std::mem::replace(&mut self.design, design),
            posed: std::mem::replace(&mut self.posed, posed),
            path: std::mem::replace(&mut self.path, fresh),
            deviation,
            remeshes_kept: self.remeshes.len(),
            history_index: history_index - 1,
        };
        self.ev = ev;
        self.record.history.push(self.path.point.eval.value);
        tracing::info!(
            panels = ?remeshing.panels,
            aspect_before = remeshing.aspect_before,
            aspect_after = remeshing.aspect_after,
            objective = self.record.history[history_index],
            "remeshed worn panels; continuing"
        );
        self.remeshes.push(Remeshing {
            history_index,
            deviation_before: old.deviation,
            ..remeshing
        });
        self.handed_over.push(old);
        let on_held = if self.remeshes.len() < self.options.max_remeshes {
            OnHeld::Remesh
        } else {
            OnHeld::KeepGoing
        };
        Ok(Stage::Descend(Box::new(LegStart { layout, grad }), on_held))
    }

    /// `Resolve`: the current design again from its own equilibrium.
    fn resolve(&mut self) -> Stage {
        let problem = &self.posed.problem;
        let at = &self.path.point;
        let options = self.options;
        let (ev, solved) = solve(
            &mut self.ev,
            problem,
            &at.params,
            &at.equilibrium.positions,
            false,
            options,
        );
        match solved {
            Ok((point, grad)) => {
                self.ev = ev;
                // The same design goes on: its iterates stay walk-back candidates.
                self.path.point = point;
                let mut layout = Layout::new(problem, &self.path.point.params, options);
                layout.max_aspect = self.max_aspect;
                Stage::Descend(Box::new(LegStart { layout, grad }), OnHeld::KeepGoing)
            }
            Err(e) => {
                tracing::warn!(%e, "re-solving the current design failed; stopping there");
                Stage::Done(StopReason::LineSearchFailed)
            }
        }
    }

    /// The selection of the module doc and the outcome.
    fn finish(self, stop: StopReason) -> Optimized {
        let Driver {
            options,
            origin,
            stability,
            start,
            design,
            posed,
            ev,
            path,
            record,
            mut remeshes,
            handed_over: mut legs,
            ..
        } = self;
        let deviation = |p: &Point| origin.deviation(p);
        let last_deviation = deviation(&path.point);
        legs.push(Candidate {
            design,
            posed,
            path,
            deviation: last_deviation,
            remeshes_kept: remeshes.len(),
            history_index: record.last_index(),
        });
        let maxima: Vec<f64> = legs.iter().map(|c| c.deviation.max_m).collect();
        let chosen = selection::returned_leg(&maxima);
        let mut c = legs.swap_remove(chosen);
        if chosen + 1 < maxima.len() {
            tracing::info!(
                remeshed_max_m = last_deviation.max_m,
                remeshed_mean_m = last_deviation.mean_m,
                returned_max_m = c.deviation.max_m,
                returned_mean_m = c.deviation.mean_m,
                remeshes_kept = c.remeshes_kept,
                "the remeshed design ended with a larger max deviation; returning the design before the remesh"
            );
        }
        let ends: Vec<Deviation> = (remeshes.iter().skip(1))
            .map(|r| r.deviation_before)
            .chain([last_deviation])
            .collect();
        for (i, (r, after)) in remeshes.iter_mut().zip(ends).enumerate() {
            r.deviation_after = after;
            r.kept = i < c.remeshes_kept;
        }
        let walk = (stop != StopReason::Outpaced)
            .then(|| {
                robust::walk_back(
                    &c.path,
                    c.history_index,
                    &c.design,
                    &c.posed.problem,
                    options,
                )
            })
            .flatten();
        let walk_back = match walk {
            None => WalkBack::default(),
            Some(walk) if walk.index == 0 => walk.record,
            Some(walk) => {
                let trail = &mut c.path.trail;
                let earlier = trail
                    .remove(trail.len() - walk.index)
                    .expect("candidate i > 0 is the trail's i-th from the back");
                let last = std::mem::replace(&mut c.path.point, earlier.point);
                let walked_back = c.history_index - earlier.history_index;
                let dropped = walk.last_check.map(|robustness| Dropped {
                    objective: last.eval.value,
                    deviation: c.deviation,
                    robustness,
                });
                c.deviation = deviation(&c.path.point);
                c.history_index = earlier.history_index;
                tracing::info!(
                    walked_back,
                    checked = walk.record.checked,
                    seams_fallback = walk.record.seams_fallback,
                    dropped_max_m = dropped.as_ref().map(|d| d.deviation.max_m),
                    returned_max_m = c.deviation.max_m,
                    "the optimized design is near a snap-through; returning the newest earlier iterate that is not"
                );
                WalkBack {
                    walked_back,
                    dropped,
                    ..walk.record
                }
            }
        };
        let Candidate {
            mut design,
            posed,
            path,
            deviation,
            history_index,
            ..
        } = c;
        let (problem, cur) = (&posed.problem, path.point);
        problem.store(&cur.params, &mut design, stability);
        Optimized {
            seam_mismatch_max_m: figures::seam_mismatch_max(problem, &cur.params),
            wrinkle_area_fraction: formwork_physics::predict_wrinkles(
                &cur.model,
                &cur.equilibrium.positions,
            )
            .area_fraction,
            design,
            predicted: cur.equilibrium.positions.clone(),
            naive_predicted: start.naive_predicted,
            initial_objective: start.initial_objective,
            final_objective: cur.eval.value,
            initial_terms: start.initial_terms,
            final_terms: cur.eval.terms,
            naive_deviation: start.naive_deviation,
            deviation,
            iterations: record.iterations,
            forward_solves: ev.forward_solves,
            history: record.history,
            history_index,
            visited: record.visited,
            stop,
            projected_adjoints: ev.projected_adjoints,
            orientation_holds: record.orientation_holds,
            compensation: start.compensation,
            compensated_deviation: start.compensated_deviation,
            residual_rel: cur.equilibrium.residual_rel,
            params: cur.params,
            remeshes,
            walk_back,
        }
    }
}

/// Solves `params` of `problem` warm started from `warm` on a fresh
/// evaluator (a fresh solver: one keeps its last diagonal shift from one
/// solve to the next) that goes on with `current`'s counts, and takes the
/// gradient there. On an error `current` takes the counts.
///
/// A `carried` start (the old equilibrium carried onto a remeshed design) is
/// solved as a starting design is ([`Evaluator::start`]: relaxation where
/// Newton with load continuation stalls): the carried positions put the new
/// triangles, flattened afresh, at strains the old ones did not have, some
/// slack or compressed, and from such a start load continuation fails down to
/// load factor 0 (`formwork_physics::solve::relax`).
fn solve<'a>(
    current: &mut Evaluator<'a>,
    problem: &'a Problem,
    params: &Params,
    warm: &[Point3<f64>],
    carried: bool,
    options: &OptimizeOptions,
) -> (Evaluator<'a>, Result<(Point, Gradient), EvalError>) {
    let mut ev = Evaluator::new(problem, options.newton.clone());
    ev.forward_solves = current.forward_solves;
    ev.projected_adjoints = current.projected_adjoints;
    let point = if carried {
        ev.start(params, Some(warm))
    } else {
        ev.point(params, Some(warm), None)
    };
    let solved = point.and_then(|p| {
        let grad = ev.gradient(&p, ADJOINT_TOLERANCE)?;
        Ok((p, grad))
    });
    if solved.is_err() {
        current.forward_solves = ev.forward_solves;
        current.projected_adjoints = ev.projected_adjoints;
    }
    (ev, solved)
}
