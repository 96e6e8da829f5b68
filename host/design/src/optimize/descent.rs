//! One leg of the local optimization: L-BFGS on one design's variables from
//! its current iterate until a stop (the stops are in the module doc of
//! [`super`]), or until the aspect limit holds it back and the driver
//! remeshes ([`super::driver`]).
//!
//! **Held back.** A line search refuses a trial whose panel triangle would pass
//! the leg's aspect limit A ([`Layout::max_aspect`]). The leg is held back when
//! such a refusal comes with an accepted design that has a triangle above
//! `remesh_aspect` × A ([`Held::AfterStep`], checked before the next
//! iteration) or with a line search that found nothing ([`Held::SearchFailed`]).

use serde::Serialize;

use super::evaluate::{Evaluator, ADJOINT_TOLERANCE};
use super::figures::Deviation;
use super::lbfgs::Memory;
use super::line_search::{line_search, Found, Origin, Step};
use super::options::OptimizeOptions;
use super::problem::Params;
use super::record::{Path, Record};
use super::smooth::Smoother;
use super::variables::Layout;
use crate::adjoint::Gradient;
use crate::race::Lane;
use formwork_mesh::Bvh;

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

/// What a leg does when the aspect limit holds it back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum OnHeld {
    /// It ends, handing over to a remesh.
    Remesh,
    /// It goes on under the limit; a line search that then finds nothing
    /// stops the optimization ([`StopReason::LineSearchFailed`]).
    KeepGoing,
}

/// How the aspect limit held a leg back (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Held {
    /// An accepted step left a worn panel.
    AfterStep,
    /// The last line search found nothing.
    SearchFailed,
}

/// How a leg ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum LegEnd {
    /// The optimization is over.
    Stop(StopReason),
    /// The aspect limit holds it back (only with [`OnHeld::Remesh`]).
    Held(Held),
}

/// The start of a leg at its path's current point: the variables' layout
/// (with the leg's aspect limit) and the gradient there.
pub(super) struct LegStart {
    pub layout: Layout,
    pub grad: Gradient,
}

/// What a leg is measured against and what it may do.
pub(super) struct Rules<'r> {
    pub options: &'r OptimizeOptions,
    /// The BVH of the leg's own target (the deviation stop).
    pub bvh: &'r Bvh,
    /// The run's lane in the orientation search's race.
    pub lane: Option<&'r Lane<'r>>,
    pub on_held: OnHeld,
}

impl Rules<'_> {
    /// Whether the run has reached its race checkpoint after `iterations`
    /// with `objective` and is outpaced there ([`Lane::outpaced`]).
    fn outpaced(&self, iterations: usize, objective: f64) -> bool {
        self.lane.is_some_and(|lane| {
            lane.checkpoint()
                .is_some_and(|k| iterations >= k && lane.outpaced(objective))
        })
    }
}

/// L-BFGS from `path`'s point (`start`) on the evaluator's problem until a
/// stop, or with [`OnHeld::Remesh`] until the aspect limit holds it back.
/// Accepted iterates go into `record` and `path`, the points they replace into
/// its trail (at most [`OptimizeOptions::walk_back`], and only with the
/// robustness check on).
pub(super) fn descend(
    ev: &mut Evaluator<'_>,
    path: &mut Path,
    record: &mut Record,
    start: LegStart,
    rules: &Rules<'_>,
) -> LegEnd {
    let options = rules.options;
    let LegStart { layout, grad } = start;
    let keep = options.robustness.map_or(0, |_| options.walk_back);
    let remesh = rules.on_held == OnHeld::Remesh;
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
    let mut z = layout.encode(&path.point.params);
    let mut g = layout.gradient(&z, &grad);
    let mut memory = Memory::new(options.memory);
    let mut small = 0;
    let mut last_move: Option<f64> = None;
    let mut held = false;
    loop {
        let cur = &path.point;
        if let Some(max_rel) = options.target_max_rel {
            let dev = Deviation::measure(&problem.target, rules.bvh, &cur.equilibrium.positions);
            if dev.max_rel_diag <= max_rel && dev.mean_rel_diag <= options.target_mean_rel {
                return LegEnd::Stop(StopReason::DeviationReached);
            }
        }
        if rules.outpaced(record.iterations, cur.eval.value) {
            return LegEnd::Stop(StopReason::Outpaced);
        }
        if record.iterations >= options.max_iterations {
            return LegEnd::Stop(StopReason::MaxIterations);
        }
        if ev.forward_solves >= options.max_forward_solves {
            return LegEnd::Stop(StopReason::MaxForwardSolves);
        }
        if held && remesh {
            return LegEnd::Held(Held::AfterStep);
        }
        let mut refused = false;
        let mut holds = 0;
        let mut search = |ev: &mut Evaluator<'_>, memory: &Memory, move_cap: Option<f64>| {
            let origin = Origin {
                layout: &layout,
                point: cur,
                z: &z,
                g: &g,
                memory,
                smoother: smoother.as_ref(),
            };
            let Found {
                step,
                aspect_refused,
                orientation_held,
            } = line_search(ev, &origin, move_cap, options);
            refused |= aspect_refused;
            holds += usize::from(orientation_held);
            step
        };
        let mut step = search(ev, &memory, last_move.map(|m| 2.0 * m));
        if step.is_none() && !memory.is_empty() {
            memory.clear();
            step = search(ev, &memory, None);
        }
        record.orientation_holds += holds;
        let Some(Step {
            z: z_new,
            point,
            whole,
        }) = step
        else {
            return if refused && remesh {
                LegEnd::Held(Held::SearchFailed)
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
                    record.accept(path, point, keep);
                }
                return LegEnd::Stop(StopReason::LineSearchFailed);
            }
        };
        let g_new = layout.gradient(&z_new, &grad);
        let s: Vec<f64> = z_new.iter().zip(&z).map(|(a, b)| a - b).collect();
        last_move = (!whole).then(|| layout.panel_move(&s));
        let y: Vec<f64> = g_new.iter().zip(&g).map(|(a, b)| a - b).collect();
        memory.push(s, y);
        let rel = (cur.eval.value - point.eval.value) / cur.eval.value.abs().max(f64::MIN_POSITIVE);
        tracing::debug!(
            iteration = record.iterations,
            objective = point.eval.value,
            rel,
            forward_solves = ev.forward_solves,
            "accepted step"
        );
        z = z_new;
        g = g_new;
        record.accept(path, point, keep);
        held = refused && worn(&path.point.params);
        small = if rel < options.rel_decrease {
            small + 1
        } else {
            0
        };
        if small >= 2 {
            return LegEnd::Stop(StopReason::Converged);
        }
    }
}
