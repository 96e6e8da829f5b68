//! Implicit viscous relaxation: the fallback forward solve for states where
//! much of the fabric carries no load, e.g. a container filled to 20 %, whose
//! fabric above the liquid is slack.
//!
//! # Why Newton stalls there
//!
//! A slack (or, under StVK, compressed) region has no stiffness against moving
//! out of its surface: the Hessian is singular or indefinite along those modes.
//! Newton with a diagonal shift then takes steps that fling the slack fabric
//! across the container, the line search cuts them, the shift is dropped again
//! at the next iterate, and the residual of the loaded part stalls; load
//! continuation cannot help, because a warm start from the neighbouring fill
//! level is no equilibrium of any smaller load.
//!
//! # The method
//!
//! Overdamped dynamics with a drag c (N·s/m per vertex) settle where the fabric
//! is in equilibrium: c·ẋ = −∇Π(x). Backward Euler with time step τ, linearized
//! at xₖ, is a shifted Newton step
//!
//!   (H + μI)·Δx = −∇Π(xₖ),   μ = c/τ  (N/m),
//!
//! the proximal-point (Levenberg–Marquardt) iteration on Π. The step is kept
//! when Π decreases by the Armijo fraction of its first-order prediction, and
//! then μ shrinks ÷[`RelaxParams::drag_decrease`] (the time step grows);
//! otherwise μ grows ×[`RelaxParams::drag_increase`] and the step is retried.
//! Unlike the Newton solver's shift, which is only as large as needed to make
//! the Cholesky succeed and is cut tenfold at every iterate, μ is carried from
//! step to step, so the slack modes stay damped while the loaded part
//! converges.
//!
//! This is no regularization of the answer: a fixed point of the iteration has
//! Δx = 0, hence ∇Π = 0, and convergence is judged on the same unregularized
//! force residual as Newton's. As μ → 0 near the equilibrium the step becomes
//! Newton's, with the exact Hessian whenever H + μI is positive definite and
//! gives a descent direction, else the projected one (positive semi-definite).
//! The drag only selects where fabric that carries no force comes to rest —
//! the closest equilibrium along the damped path from the warm start, as a
//! pour that fills slowly would — and a slack region's position changes no
//! load on the supports.

use nalgebra::Point3;

use super::equilibrium::Equilibrium;
use super::newton::{bbox_diagonal, dot, residual_rel, SolveStats, Solver};
use super::params::NewtonParams;
use super::step::cap_step;
use super::SolveError;
use crate::{HessianKind, MembraneModel, Model};

/// Tunables of [`Solver::relax`].
#[derive(Clone, Debug)]
pub struct RelaxParams {
    /// Relative force residual for convergence (default 1e-8).
    pub tolerance: f64,
    /// Relaxation steps, accepted or not, before giving up (default 2000).
    pub max_iterations: usize,
    /// Starting μ as a fraction of the Hessian's mean diagonal (default 1e-3).
    pub initial_drag: f64,
    /// Smallest μ as a fraction of the Hessian's mean diagonal (default 1e-12):
    /// keeps the shifted matrix factorizable where the Hessian is singular.
    pub min_drag: f64,
    /// μ divisor after an accepted step (default 3).
    pub drag_decrease: f64,
    /// μ factor after a rejected step (default 4).
    pub drag_increase: f64,
    /// Armijo sufficient-decrease constant (default 1e-4).
    pub armijo: f64,
    /// Step halvings tried along one direction before μ grows (default 3).
    pub backtracks: usize,
    /// Largest vertex move per step as a fraction of the start's bounding-box
    /// diagonal (default 0.1).
    pub max_step_fraction: f64,
    /// Relative residual a step's linear solve must meet (default 1e-8).
    pub step_solve_tolerance: f64,
}

impl Default for RelaxParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-8,
            max_iterations: 2000,
            initial_drag: 1e-3,
            min_drag: 1e-12,
            drag_decrease: 3.0,
            drag_increase: 4.0,
            armijo: 1e-4,
            backtracks: 3,
            max_step_fraction: 0.1,
            step_solve_tolerance: 1e-8,
        }
    }
}

impl Solver {
    /// Equilibrium of `model` from `x0` by implicit viscous relaxation (module
    /// doc). Never hangs: gives up after `params.max_iterations` and reports
    /// `converged = false` with the last accepted state. `stats.max_shift` is
    /// the largest μ used (N/m); `load_levels` is 1 (the full load throughout).
    pub fn relax(
        &mut self,
        model: &Model,
        x0: &[Point3<f64>],
        params: &RelaxParams,
    ) -> Result<Equilibrium, SolveError> {
        self.check_start(model, x0)?;
        // The relaxed law's exact Hessian is already positive semi-definite
        // (tension_field.rs), so only StVK has an exact Hessian worth trying.
        let try_exact = model.membrane_model == MembraneModel::StVK;
        let max_step = params.max_step_fraction * bbox_diagonal(x0);
        let mut stats = SolveStats {
            load_levels: 1,
            ..SolveStats::default()
        };
        let mut x = x0.to_vec();
        let mut ev = self
            .assembler
            .evaluate(model, &x, 1.0, Some(HessianKind::Projected));
        // μ is scaled by the Hessian of the start, so that its fractions mean
        // the same for any material, mesh size and load.
        let base = self
            .assembler
            .hessian
            .mean_abs_diagonal()
            .max(f64::MIN_POSITIVE);
        let (mut mu, min_mu) = (params.initial_drag * base, params.min_drag * base);
        let mut angles = Vec::new();
        while stats.iterations < params.max_iterations {
            let r = residual_rel(&self.assembler, &ev);
            if r <= params.tolerance {
                return self.finish(model, x, ev, 1.0, Some(false), stats);
            }
            if !r.is_finite() {
                break;
            }
            stats.iterations += 1;
            let g = self.assembler.gather(&ev.gradient);
            let Some(mut dx) = self.drag_step(model, &x, &g, mu, try_exact, params, &mut stats)
            else {
                mu *= params.drag_increase;
                continue;
            };
            stats.max_shift = stats.max_shift.max(mu);
            cap_step(&mut dx, max_step);
            let accepted = self.backtrack(
                model,
                &x,
                &ev.terms,
                &g,
                &dx,
                1.0,
                params.armijo,
                params.backtracks,
                &mut angles,
            );
            match accepted {
                Some((xt, alpha)) => {
                    x = xt;
                    ev = self.assembler.evaluate_at(model, &x, 1.0, None, &angles);
                    if alpha == 1.0 {
                        mu = (mu / params.drag_decrease).max(min_mu);
                    }
                }
                None => mu *= params.drag_increase,
            }
            tracing::debug!(residual = r, drag = mu / base, "relax");
        }
        let ev = self.assembler.evaluate(model, &x, 1.0, None);
        self.finish(model, x, ev, 1.0, None, stats)
    }

    /// Equilibrium of `model` from `x0` that does not give up where Newton does:
    /// [`Solver::solve`] (Newton with load continuation), and when that does not
    /// converge, relaxation at full load ([`Solver::relax`]) from the state Newton
    /// returned — its closest to equilibrium against the full load. Load
    /// continuation fails all the way down to load factor 0 where the start has
    /// slack or compressed fabric: a small load leaves those modes without
    /// stiffness, so each Newton step flings them and its line search cuts the step
    /// to nothing, at every load; the drag keeps them damped instead. Returns the
    /// relaxed state when it converged or ended closer to equilibrium, else
    /// Newton's; `stats` count both solves.
    pub fn solve_or_relax(
        &mut self,
        model: &Model,
        x0: &[Point3<f64>],
        newton: &NewtonParams,
        relax: &RelaxParams,
    ) -> Result<Equilibrium, SolveError> {
        let eq = self.solve(model, x0, newton)?;
        if eq.converged {
            return Ok(eq);
        }
        let mut relaxed = self.relax(model, &eq.positions, relax)?;
        tracing::debug!(
            newton_residual = eq.residual_rel,
            load_factor = eq.load_factor,
            relaxed_residual = relaxed.residual_rel,
            converged = relaxed.converged,
            "Newton did not converge: relaxed"
        );
        if relaxed.converged || relaxed.residual_rel < eq.residual_rel {
            relaxed.stats.iterations += eq.stats.iterations;
            relaxed.stats.factorizations += eq.stats.factorizations;
            relaxed.stats.failed_factorizations += eq.stats.failed_factorizations;
            relaxed.stats.load_levels += eq.stats.load_levels;
            relaxed.stats.max_shift = relaxed.stats.max_shift.max(eq.stats.max_shift);
            Ok(relaxed)
        } else {
            Ok(eq)
        }
    }

    /// The step −(H + μI)⁻¹g at `x`, with the exact Hessian when `try_exact`
    /// and it gives a positive definite system and a descent direction, else
    /// the projected one. None when neither factorizes or descends at this μ.
    #[allow(clippy::too_many_arguments)]
    fn drag_step(
        &mut self,
        model: &Model,
        x: &[Point3<f64>],
        g: &[f64],
        mu: f64,
        try_exact: bool,
        p: &RelaxParams,
        stats: &mut SolveStats,
    ) -> Option<Vec<f64>> {
        let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
        let descent = |dx: Vec<f64>| (dot(&dx, g) < 0.0).then_some(dx);
        if try_exact {
            self.assembler
                .evaluate(model, x, 1.0, Some(HessianKind::Exact));
            stats.factorizations += 1;
            let exact = self
                .symbolic
                .factor(&self.assembler.hessian, mu)
                .and_then(|f| f.solve(&rhs, p.step_solve_tolerance))
                .ok()
                .and_then(|(dx, _)| descent(dx));
            if exact.is_some() {
                return exact;
            }
        }
        self.assembler
            .evaluate(model, x, 1.0, Some(HessianKind::Projected));
        stats.factorizations += 1;
        self.symbolic
            .factor(&self.assembler.hessian, mu)
            .and_then(|f| f.solve(&rhs, p.step_solve_tolerance))
            .ok()
            .and_then(|(dx, _)| descent(dx))
    }
}
