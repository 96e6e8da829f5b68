//! Solve-then-evaluate: the forward equilibrium for a set of variables, the
//! objective there and (on request) its adjoint gradient.
//!
//! One solver (Hessian pattern and symbolic factorization) is kept per suspension
//! set Ψ, which is piecewise constant in the orientation; forward solves are warm
//! started from the previous equilibrium.

use std::borrow::Cow;

use nalgebra::{Point3, Unit, Vector3};

use super::problem::{Params, Problem};
use crate::adjoint::{self, Gradient};
use crate::objective::{Evaluation, ObjectiveError};
use formwork_physics::solve::{
    Equilibrium, Factor, FactorError, NewtonParams, RelaxParams, SolveError, Solver, SymbolicFactor,
};
use formwork_physics::{HessianKind, Model, PhysicsError};

/// Relative residual the optimizer's adjoint solves must reach: that of the forward
/// solves themselves ([`super::forward_defaults`]), since a gradient more exact than the
/// equilibrium it linearizes gains nothing, and a tighter bound stops runs whose
/// iterative refinement cannot reach it.
pub(super) const ADJOINT_TOLERANCE: f64 = 1e-6;

/// Why one evaluation failed (the optimizer treats every one as "step too long").
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The variables give an invalid model (for example a flipped rest triangle).
    #[error("model: {0}")]
    Physics(#[from] PhysicsError),
    /// The forward solve could not run.
    #[error("forward solve: {0}")]
    Solve(#[from] SolveError),
    /// The forward solve ran out of iterations before equilibrium.
    #[error("forward solve did not converge (relative residual {residual:e}, load factor {load_factor})")]
    NotConverged {
        /// Relative force residual reached.
        residual: f64,
        /// Highest load factor reached.
        load_factor: f64,
    },
    /// The objective rejected the state.
    #[error("objective: {0}")]
    Objective(#[from] ObjectiveError),
    /// The adjoint system could not be solved.
    #[error("adjoint: {0}")]
    Adjoint(#[from] FactorError),
}

/// A solved and evaluated design point.
#[derive(Clone, Debug)]
pub struct Point {
    /// The variables.
    pub params: Params,
    /// Ψ used.
    pub suspended: Vec<usize>,
    /// The physical model of `params`.
    pub model: Model,
    /// Its equilibrium.
    pub equilibrium: Equilibrium,
    /// The objective there.
    pub eval: Evaluation,
}

struct Piece {
    suspended: Vec<usize>,
    solver: Solver,
    symbolic: Option<SymbolicFactor>,
}

/// Forward solves and objective evaluations for one problem.
pub struct Evaluator<'a> {
    problem: &'a Problem,
    newton: NewtonParams,
    piece: Option<Piece>,
    /// Forward solves run so far (failed ones included).
    pub forward_solves: usize,
    /// Linearizations (adjoint gradients, predictions, Gauss–Newton products) that
    /// fell back to the projected Hessian.
    pub projected_adjoints: usize,
}

impl<'a> Evaluator<'a> {
    /// An evaluator with the given Newton parameters.
    pub fn new(problem: &'a Problem, newton: NewtonParams) -> Self {
        Self {
            problem,
            newton,
            piece: None,
            forward_solves: 0,
            projected_adjoints: 0,
        }
    }

    /// The problem.
    pub fn problem(&self) -> &'a Problem {
        self.problem
    }

    /// Solves and evaluates `params`, warm started from `warm` (m, one per vertex;
    /// the target when None). Ψ follows `params.up` unless `suspended` pins it.
    pub fn point(
        &mut self,
        params: &Params,
        warm: Option<&[Point3<f64>]>,
        suspended: Option<&[usize]>,
    ) -> Result<Point, EvalError> {
        let newton = self.newton.clone();
        self.solve_point(params, warm, suspended, &newton, None)
    }

    /// [`Evaluator::point`] for the starting design of an optimization, which
    /// must reach an equilibrium for anything to follow: where Newton with load
    /// continuation does not converge, relaxation takes over
    /// ([`Solver::solve_or_relax`], to the same residual tolerance).
    pub fn start(
        &mut self,
        params: &Params,
        warm: Option<&[Point3<f64>]>,
    ) -> Result<Point, EvalError> {
        let newton = self.newton.clone();
        let relax = RelaxParams {
            tolerance: newton.tolerance,
            ..RelaxParams::default()
        };
        self.solve_point(params, warm, None, &newton, Some(&relax))
    }

    /// [`Evaluator::point`] for a line-search trial, which the caller may refuse:
    /// the solve gets `max_iterations` Newton iterations at
    /// full load and no load continuation. A converged trial is the same point;
    /// one that needs more has jumped to a far equilibrium, which load
    /// continuation through halved loads rarely reaches either, and a shorter
    /// step is the cheaper answer.
    pub fn trial(
        &mut self,
        params: &Params,
        warm: &[Point3<f64>],
        max_iterations: usize,
    ) -> Result<Point, EvalError> {
        let newton = NewtonParams {
            max_iterations,
            stage_iterations: max_iterations,
            ..self.newton.clone()
        };
        self.solve_point(params, Some(warm), None, &newton, None)
    }

    fn solve_point(
        &mut self,
        params: &Params,
        warm: Option<&[Point3<f64>]>,
        suspended: Option<&[usize]>,
        newton: &NewtonParams,
        relax: Option<&RelaxParams>,
    ) -> Result<Point, EvalError> {
        let problem = self.problem;
        let sus = suspended.map_or_else(|| problem.suspended(&params.up), <[usize]>::to_vec);
        let model = problem.model(params, &sus)?;
        if self.piece.as_ref().is_none_or(|p| p.suspended != sus) {
            self.piece = Some(Piece {
                suspended: sus.clone(),
                solver: Solver::new(&model)?,
                symbolic: None,
            });
        }
        let piece = self.piece.as_mut().expect("set above");
        let mut x0: Vec<Point3<f64>> =
            warm.map_or_else(|| problem.target.positions.clone(), <[_]>::to_vec);
        for &v in &sus {
            x0[v] = problem.target.positions[v];
        }
        self.forward_solves += 1;
        let t = std::time::Instant::now();
        let eq = match relax {
            Some(r) => piece.solver.solve_or_relax(&model, &x0, newton, r)?,
            None => piece.solver.solve(&model, &x0, newton)?,
        };
        tracing::debug!(
            newton_iterations = eq.stats.iterations,
            factorizations = eq.stats.factorizations,
            failed_factorizations = eq.stats.failed_factorizations,
            cg_iterations = eq.stats.cg_iterations,
            converged = eq.converged,
            residual = eq.residual_rel,
            seconds = t.elapsed().as_secs_f64(),
            "forward solve"
        );
        if !eq.converged {
            return Err(EvalError::NotConverged {
                residual: eq.residual_rel,
                load_factor: eq.load_factor,
            });
        }
        let objective = problem.objective(params.up, sus.clone())?;
        let eval = objective.evaluate(&eq.positions, &params.panel)?;
        Ok(Point {
            params: params.clone(),
            suspended: sus,
            model,
            equilibrium: eq,
            eval,
        })
    }

    /// The factorization the linearization at `point` uses (which this evaluator
    /// produced last, so its solver holds the right pattern): the exact Hessian's,
    /// kept by the solve, or where the equilibrium Hessian is not positive definite
    /// (slack, compressed fabric) the projected (tension-only) Hessian's with the
    /// smallest diagonal shift that factorizes — derivatives through it are of the
    /// Gauss–Newton kind instead of exact.
    pub fn factor<'p>(&mut self, point: &'p Point) -> Result<Cow<'p, Factor>, EvalError> {
        match &point.equilibrium.factor {
            Some(f) => Ok(Cow::Borrowed(f)),
            None => {
                self.projected_adjoints += 1;
                Ok(Cow::Owned(self.projected_factor(point)?))
            }
        }
    }

    /// The adjoint gradient at `point` (see [`Evaluator::factor`]). Where the
    /// exact Hessian factorizes but is too ill-conditioned for its solve to reach
    /// `tolerance` (compressed fabric near a fold), the projected Hessian's
    /// Gauss–Newton-like gradient stands in, as it does where the exact one does
    /// not factorize: an approximate descent direction the line search can still
    /// use, where stopping would end the optimization.
    pub fn gradient(&mut self, point: &Point, tolerance: f64) -> Result<Gradient, EvalError> {
        let problem = self.problem;
        let pull_back = |factor: &Factor, tolerance: f64| {
            adjoint::gradient(
                problem,
                &point.params,
                &point.model,
                &point.equilibrium,
                &point.eval,
                factor,
                tolerance,
            )
        };
        let projected_tolerance = tolerance.max(1e-6);
        match self.factor(point)? {
            Cow::Borrowed(exact) => match pull_back(exact, tolerance) {
                Err(FactorError::Residual { residual, .. }) => {
                    tracing::debug!(residual, "exact adjoint too inaccurate; projected Hessian");
                    self.projected_adjoints += 1;
                    let projected = self.projected_factor(point)?;
                    Ok(pull_back(&projected, projected_tolerance)?)
                }
                done => Ok(done?),
            },
            Cow::Owned(projected) => Ok(pull_back(&projected, projected_tolerance)?),
        }
    }

    /// The first-order change of `point`'s equilibrium for the variables `next`
    /// ([`Equilibrium::predict_step`] of [`adjoint::residual_change`]), m per
    /// vertex; None when no factorization solves (see [`Evaluator::factor`]).
    pub fn predict(&mut self, point: &Point, next: &Params) -> Option<Vec<Vector3<f64>>> {
        let factor = self.factor(point).ok()?;
        let eq = &point.equilibrium;
        let dg = adjoint::residual_change(
            self.problem,
            &point.params,
            &point.model,
            &eq.positions,
            next,
        );
        eq.predict_step(&factor, &dg, 1e-6)
            .ok()
            .map(|(step, _)| step)
    }

    fn projected_factor(&mut self, point: &Point) -> Result<Factor, EvalError> {
        let piece = self.piece.as_mut().ok_or(SolveError::NoFactorization)?;
        let asm = &mut piece.solver.assembler;
        asm.evaluate(
            &point.model,
            &point.equilibrium.positions,
            1.0,
            Some(HessianKind::Projected),
        );
        if piece.symbolic.is_none() {
            piece.symbolic = Some(SymbolicFactor::new(&asm.hessian).map_err(SolveError::from)?);
        }
        let symbolic = piece.symbolic.as_ref().expect("set above");
        let base = 1e-8 * asm.hessian.mean_abs_diagonal();
        let mut shift = 0.0;
        for _ in 0..12 {
            match symbolic.factor(&asm.hessian, shift) {
                Ok(f) => return Ok(f),
                Err(FactorError::NotPositiveDefinite { .. }) => {
                    shift = if shift == 0.0 { base } else { 10.0 * shift };
                }
                Err(e) => return Err(SolveError::from(e).into()),
            }
        }
        Err(SolveError::NoFactorization.into())
    }
}

/// d for chart coordinates (a, b) around `d0` (see [`adjoint::chart`]).
pub fn up_at(d0: &Unit<Vector3<f64>>, a: f64, b: f64) -> Unit<Vector3<f64>> {
    adjoint::chart(d0, a, b).0
}
