//! One leg of the local optimization: L-BFGS on one design's variables until a
//! stop, or until the aspect limit holds it back and [`super::restart`] remeshes
//! (the stops are in the module doc of [`super`]), and the run's record across
//! legs.

use crate::adjoint::Gradient;
use crate::race::Lane;
use formwork_mesh::Bvh;
use nalgebra::Vector3;

use super::evaluate::{Evaluator, Point};
use super::figures::Deviation;
use super::lbfgs::Memory;
use super::line_search::line_search;
use super::problem::Params;
use super::restart;
use super::robust::{remember, Trail, Trailed};
use super::smooth::Smoother;
use super::variables::Layout;
use super::{OptimizeOptions, StopReason, ADJOINT_TOLERANCE};

/// What accumulates over the legs of one optimization (one leg per design: the
/// start's, then each remeshed one's), and the run's lane in the orientation
/// search's race.
pub(super) struct Run<'a> {
    pub(super) history: Vec<f64>,
    pub(super) visited: Vec<Vector3<f64>>,
    pub(super) iterations: usize,
    pub(super) forward_solves: usize,
    pub(super) projected_adjoints: usize,
    pub(super) orientation_holds: usize,
    pub(super) remeshes: Vec<restart::Remeshing>,
    pub(super) lane: Option<&'a Lane<'a>>,
}

impl Run<'_> {
    /// Whether the run has reached its race checkpoint with `objective` and is
    /// outpaced there ([`Lane::outpaced`]).
    fn outpaced(&self, objective: f64) -> bool {
        self.lane.is_some_and(|lane| {
            lane.checkpoint()
                .is_some_and(|k| self.iterations >= k && lane.outpaced(objective))
        })
    }

    /// Makes `point` the current iterate: the one it replaces joins `trail` (at
    /// most `keep` kept) and the run's counters and history take the new one.
    pub(super) fn accept(&mut self, cur: &mut Point, point: Point, trail: &mut Trail, keep: usize) {
        let previous = std::mem::replace(cur, point);
        let history_index = self.history.len() - 1;
        remember(
            trail,
            Trailed {
                point: previous,
                history_index,
            },
            keep,
        );
        self.iterations += 1;
        self.history.push(cur.eval.value);
        self.visited.push(cur.params.up.into_inner());
    }
}

/// How a leg ended.
pub(super) enum LegEnd {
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

/// The last point of a leg, its aspect limit, how it ended and the accepted
/// iterates before its last point that [`super::robust`] may walk back to.
pub(super) struct Leg {
    pub(super) point: Point,
    pub(super) max_aspect: f64,
    pub(super) end: LegEnd,
    pub(super) trail: Trail,
}

/// L-BFGS from `start` (gradient `grad`) on the evaluator's problem until a stop,
/// or with `may_remesh` until the aspect limit holds it back. Accepted iterates
/// go into `run`, and the points they replace into `trail` (the leg's, or the
/// one of the same design's leg before it; at most
/// [`OptimizeOptions::walk_back`] and only with the robustness check on); the
/// evaluator's counters are `run`'s on entry and exit.
#[allow(clippy::too_many_arguments)]
pub(super) fn descend(
    ev: &mut Evaluator<'_>,
    layout: Layout,
    start: Point,
    grad: &Gradient,
    bvh: &Bvh,
    run: &mut Run<'_>,
    may_remesh: bool,
    mut trail: Trail,
    options: &OptimizeOptions,
) -> Leg {
    let keep = options.robustness.map_or(0, |_| options.walk_back);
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
        if run.outpaced(cur.eval.value) {
            break LegEnd::Stop(StopReason::Outpaced);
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
        let mut holds = 0;
        let mut search = |ev: &mut Evaluator<'_>, memory: &Memory, move_cap: Option<f64>| {
            let sm = smoother.as_ref();
            let found = line_search(&layout, ev, &cur, &z, &g, memory, sm, move_cap, options);
            refused |= found.aspect_refused;
            holds += usize::from(found.orientation_held);
            found.step
        };
        let mut step = search(ev, &memory, last_move.map(|m| 2.0 * m));
        if step.is_none() && !memory.is_empty() {
            memory.clear();
            step = search(ev, &memory, None);
        }
        run.orientation_holds += holds;
        let Some((z_new, point, whole)) = step else {
            break if refused && may_remesh {
                LegEnd::Remesh {
                    failed_search: true,
                }
            } else {
                LegEnd::Stop(StopReason::LineSearchFailed)
            };
        };
        let grad = match ev.gradient(&point, ADJOINT_TOLERANCE) {
            Ok(grad) => grad,
            Err(e) => {
                tracing::warn!(%e, "adjoint failed at an accepted point; stopping there");
                let decrease = cur.eval.value - point.eval.value;
                if decrease > 0.0 {
                    run.accept(&mut cur, point, &mut trail, keep);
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
        run.accept(&mut cur, point, &mut trail, keep);
        held = refused && worn(&cur.params);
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
        trail,
    }
}
