//! Newton's method on the total energy Π with backtracking line search, a
//! diagonal shift when the Cholesky fails, and load continuation when a load
//! level cannot be reached; [`Method::TrustRegion`] finishes each load level
//! with the trust region of [`super::trust`] instead.
//!
//! Convergence is measured by the force residual relative to the external load:
//! r = Σ_free |∂Π/∂x̄ᵥ| / Σ_all |f_ext,ᵥ| (sums of per-vertex force norms; f_ext is
//! the load plus the supports), so it does not depend on units or mesh size.

use std::ops::ControlFlow;

use nalgebra::{Point3, Vector3};

use super::equilibrium::Equilibrium;
pub use super::params::{Method, NewtonParams, SolveStats};
use super::step::cap_step;
use super::symbolic::SymbolicFactor;
use super::SolveError;
use crate::{Assembler, Evaluation, HessianKind, Model};

/// A forward solver for one model topology: the Hessian pattern, its symbolic
/// factorization and the last diagonal shift are kept between solves.
#[derive(Clone, Debug)]
pub struct Solver {
    /// Assembly tables and the Hessian of the last evaluation.
    pub assembler: Assembler,
    pub(super) symbolic: SymbolicFactor,
    pub(super) last_shift: f64,
    /// Last non-zero shift that worked: where to restart when σ = 0 fails again.
    pub(super) remembered_shift: f64,
}

pub(super) enum Stage {
    /// The converged state, its evaluation, and whether the assembler's
    /// `hessian` still holds the exact Hessian there (the stage's last assembly).
    Converged(Vec<Point3<f64>>, Evaluation, bool),
    /// Stopped short of the tolerance: the last state the stage reached and its
    /// evaluation at the stage's load (None when that is not finite).
    Failed(Option<(Vec<Point3<f64>>, Evaluation)>),
}

/// Why a Newton stage ends at the head of an iteration ([`Solver::stage_head`]).
pub(super) enum Stop {
    Converged,
    /// Out of iterations, with a finite residual.
    Exhausted,
    /// The residual is not finite.
    Diverged,
}

impl Stop {
    /// The stage's outcome, with the state `x` it reached and its evaluation;
    /// `exact` when that evaluation assembled the exact Hessian.
    pub(super) fn stage(self, x: Vec<Point3<f64>>, ev: Evaluation, exact: bool) -> Stage {
        match self {
            Self::Converged => Stage::Converged(x, ev, exact),
            Self::Exhausted => Stage::Failed(Some((x, ev))),
            Self::Diverged => Stage::Failed(None),
        }
    }
}

/// The relative force residual r of evaluation `ev` (module doc): the summed
/// force norms at the free vertices of `asm` over the external force; 0 with
/// no load and no residual, infinite with a residual and no load.
pub fn residual_rel(asm: &Assembler, ev: &Evaluation) -> f64 {
    let free: f64 = asm
        .block
        .iter()
        .zip(&ev.gradient)
        .filter(|(b, _)| b.is_some())
        .map(|(_, g)| g.norm())
        .sum();
    if ev.external_force > 0.0 {
        free / ev.external_force
    } else if free == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Solver {
    /// The stopping test at the head of every iteration of a Newton stage (line
    /// search or trust region) at load factor `load`, on the relative residual r
    /// of the current evaluation `ev`: converged at r ≤ `tol`; failed when r is
    /// not finite or the stage (`p.stage_iterations`, counted in `stage_iters`)
    /// or the whole solve (`p.max_iterations`, counted in `stats`) has used its
    /// iterations; else counts the iteration about to run in both and goes on
    /// with r.
    pub(super) fn stage_head(
        &self,
        ev: &Evaluation,
        load: f64,
        tol: f64,
        stage_iters: &mut usize,
        p: &NewtonParams,
        stats: &mut SolveStats,
    ) -> ControlFlow<Stop, f64> {
        let r = residual_rel(&self.assembler, ev);
        tracing::debug!(load, residual = r, energy = ev.terms.total(), "newton");
        if r <= tol {
            return ControlFlow::Break(Stop::Converged);
        }
        if !r.is_finite() {
            return ControlFlow::Break(Stop::Diverged);
        }
        if *stage_iters >= p.stage_iterations || stats.iterations >= p.max_iterations {
            return ControlFlow::Break(Stop::Exhausted);
        }
        *stage_iters += 1;
        stats.iterations += 1;
        ControlFlow::Continue(r)
    }

    /// Checks that `x0` is a valid state of `model` and that the model has the
    /// topology this solver was built for; sets faer to sequential, as every solve
    /// runs.
    pub(super) fn check_start(&self, model: &Model, x0: &[Point3<f64>]) -> Result<(), SolveError> {
        faer::set_global_parallelism(faer::Par::Seq);
        model.check_state(x0)?;
        if model.n_vertices != self.assembler.block.len() {
            return Err(SolveError::TopologyChanged);
        }
        Ok(())
    }

    /// Builds the pattern and its symbolic factorization for `model`.
    pub fn new(model: &Model) -> Result<Self, SolveError> {
        faer::set_global_parallelism(faer::Par::Seq);
        let assembler = Assembler::new(model);
        let symbolic = SymbolicFactor::new(&assembler.hessian)?;
        Ok(Self {
            assembler,
            symbolic,
            last_shift: 0.0,
            remembered_shift: 0.0,
        })
    }

    /// Equilibrium of `model` starting from `x0` (a rest, flat or warm start;
    /// fixed vertices stay where `x0` puts them). Never hangs: gives up after
    /// `params.max_iterations` and reports `converged = false`, with the state
    /// of lowest full-load residual among the last equilibrium it reached (at
    /// [`Equilibrium::load_factor`]) and the states its stages at full load
    /// stopped on (out of iterations, or with no descent step left): a Newton
    /// stage cut short at full load has still moved towards equilibrium, and a
    /// caller that warm starts from the result keeps that progress.
    pub fn solve(
        &mut self,
        model: &Model,
        x0: &[Point3<f64>],
        params: &NewtonParams,
    ) -> Result<Equilibrium, SolveError> {
        self.check_start(model, x0)?;
        let diag = bbox_diagonal(x0);
        let max_step = params.max_step_fraction * diag;
        let mut stats = SolveStats::default();
        let (mut done, mut target) = (0.0, 1.0);
        let mut x = x0.to_vec();
        // The last state of a failed full-load stage closest to equilibrium.
        let mut closest: Option<(Vec<Point3<f64>>, Evaluation)> = None;
        loop {
            stats.load_levels += 1;
            let tol = if target >= 1.0 {
                params.tolerance
            } else {
                params.stage_tolerance
            };
            let stage = match params.method {
                Method::TrustRegion if tol < params.exact_below => {
                    let until = params.exact_below;
                    match self.stage(model, &x, target, until, max_step, params, &mut stats) {
                        Stage::Converged(xn, _, _) => {
                            match self
                                .stage_trust(model, &xn, target, tol, max_step, params, &mut stats)
                            {
                                Stage::Failed(_) => self
                                    .stage(model, &xn, target, tol, max_step, params, &mut stats),
                                done => done,
                            }
                        }
                        failed => failed,
                    }
                }
                _ => self.stage(model, &x, target, tol, max_step, params, &mut stats),
            };
            match stage {
                Stage::Converged(xn, ev, exact) => {
                    x = xn;
                    if target >= 1.0 {
                        return self.finish(model, x, ev, 1.0, Some(exact), stats);
                    }
                    let inc = 2.0 * (target - done);
                    done = target;
                    target = (done + inc).min(1.0);
                }
                Stage::Failed(last) => {
                    if let Some(last) = last.filter(|_| target >= 1.0) {
                        closest = Some(match closest {
                            Some(c) => self.closer(c, last),
                            None => last,
                        });
                    }
                    let inc = 0.5 * (target - done);
                    if inc < params.min_load_increment || stats.iterations >= params.max_iterations
                    {
                        // Report the last reached equilibrium, or the state a
                        // full-load stage got to when that is closer to
                        // equilibrium, against the full load.
                        let ev = self.assembler.evaluate(model, &x, 1.0, None);
                        let (x, ev) = match closest {
                            Some(c) => self.closer((x, ev), c),
                            None => (x, ev),
                        };
                        return self.finish(model, x, ev, done, None, stats);
                    }
                    target = done + inc;
                }
            }
        }
    }

    /// Of two states with their full-load evaluations, `b` when its relative
    /// residual is lower than `a`'s, else `a` (a non-finite residual counts as
    /// infinite).
    fn closer(
        &self,
        a: (Vec<Point3<f64>>, Evaluation),
        b: (Vec<Point3<f64>>, Evaluation),
    ) -> (Vec<Point3<f64>>, Evaluation) {
        let r = |ev: &Evaluation| {
            let r = residual_rel(&self.assembler, ev);
            if r.is_finite() {
                r
            } else {
                f64::INFINITY
            }
        };
        if r(&b.1) < r(&a.1) {
            b
        } else {
            a
        }
    }

    /// The equilibrium of a finished solve at `x` (evaluation `ev` at `load`):
    /// `converged` is `Some(assembled)` when it converged, `assembled` telling
    /// whether the assembler's `hessian` already holds the exact Hessian at `x`
    /// and `load` (then it is factorized as it is, else assembled first).
    pub(super) fn finish(
        &mut self,
        model: &Model,
        x: Vec<Point3<f64>>,
        ev: Evaluation,
        load: f64,
        converged: Option<bool>,
        mut stats: SolveStats,
    ) -> Result<Equilibrium, SolveError> {
        let residual = residual_rel(&self.assembler, &ev);
        let factor = if let Some(assembled) = converged {
            if !assembled {
                self.assembler
                    .evaluate(model, &x, load, Some(HessianKind::Exact));
            }
            stats.factorizations += 1;
            self.symbolic.factor(&self.assembler.hessian, 0.0).ok()
        } else {
            None
        };
        Ok(Equilibrium {
            positions: x,
            converged: converged.is_some(),
            residual_rel: residual,
            load_factor: load,
            terms: ev.terms,
            gradient: ev.gradient,
            stats,
            block: self.assembler.block.clone(),
            factor,
        })
    }

    /// Newton iterations at one load level ([`Method::LineSearch`]).
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &mut self,
        model: &Model,
        x0: &[Point3<f64>],
        load: f64,
        tol: f64,
        max_step: f64,
        p: &NewtonParams,
        stats: &mut SolveStats,
    ) -> Stage {
        let mut x = x0.to_vec();
        let mut kind = HessianKind::Projected;
        let mut stage_iters = 0;
        // The tension angles at `x`, once a line search has found them.
        let mut angles = Vec::new();
        loop {
            let ev = self
                .assembler
                .evaluate_at(model, &x, load, Some(kind), &angles);
            if let ControlFlow::Break(stop) =
                self.stage_head(&ev, load, tol, &mut stage_iters, p, stats)
            {
                return stop.stage(x, ev, kind == HessianKind::Exact);
            }
            let g = self.assembler.gather(&ev.gradient);
            let Some(mut dx) = self.direction(&g, p, stats) else {
                return Stage::Failed(Some((x, ev)));
            };
            cap_step(&mut dx, max_step);
            let Some((xn, alpha)) = self.backtrack(
                model,
                &x,
                &ev.terms,
                &g,
                &dx,
                load,
                p.armijo,
                p.max_backtracks,
                &mut angles,
            ) else {
                return Stage::Failed(Some((x, ev)));
            };
            x = xn;
            kind = if alpha == 1.0 && self.last_shift == 0.0 {
                HessianKind::Exact
            } else {
                HessianKind::Projected
            };
        }
    }
}

pub(super) fn bbox_diagonal(x: &[Point3<f64>]) -> f64 {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in x {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    (hi - lo).norm()
}
