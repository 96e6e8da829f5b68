//! Trust-region Newton on the exact Hessian: [`super::Method::TrustRegion`]
//! from a relative residual of [`super::NewtonParams::exact_below`] on (the
//! whole solve when that is infinite, as in the optimizer's forward solves).
//!
//! The StVK Hessian is indefinite where the fabric is compressed, and the
//! projected one (compressive geometric stiffness dropped) misses exactly that
//! curvature: the line search's Newton steps on it converge linearly near the
//! equilibrium, and its tries of the exact Hessian mostly fail the Cholesky
//! and cost a factorization per diagonal shift. Here each step minimizes the
//! exact quadratic model
//!
//!   m(s) = gᵀs + ½ sᵀHs   over ‖s‖_P ≤ Δ,   ‖s‖_P² = sᵀPs,
//!
//! approximately, by Steihaug–Toint conjugate gradients preconditioned by
//! P = H₊ + σI (H₊ the projected Hessian, σ the smallest shift of the Newton
//! schedule that factorizes): CG stops at the boundary when it meets negative
//! curvature or leaves the region, and otherwise at a relative residual
//! η = min(0.1, √r) (r the relative force residual: superlinear convergence).
//! Its iterates have increasing P-norm, tracked by the recurrences
//! zᵀPd ← β(zᵀPd + α dᵀPd), dᵀPd ← rᵀy + β² dᵀPd (y = P⁻¹r).
//!
//! A step is accepted when the actual decrease is at least 10⁻⁴ of the
//! predicted one (ρ), or both are below the energy's rounding; Δ shrinks to
//! half the step when ρ < ¼ and doubles when ρ > ¾ on the boundary (in plan's
//! compressed solves nearly every step ends on the boundary; shrinking to a
//! quarter made Δ cycle down and back up, and S_round's cold solve ran into
//! the stage's iteration limit and fell back to the line search: 264
//! iterations and 195 factorizations, against 130 and 10 with a half). The
//! preconditioner's factorization is kept across steps while CG needs at most
//! `refactor_after` iterations (a modified-Newton reuse: a stale P costs CG
//! iterations, never accuracy, since the model uses the exact H), so a step
//! costs one assembly, a few sparse products and triangular solves, and only
//! now and then a factorization. The first radius is the P-norm of −P⁻¹g, the
//! projected Newton step.

use std::ops::ControlFlow;

use nalgebra::Point3;

use super::factor::Factor;
use super::newton::{dot, Solver, Stage};
use super::params::{NewtonParams, SolveStats};
use super::step::{cap_step, energy_noise};
use crate::Model;

/// What one Steihaug–Toint solve returns.
struct Step {
    /// The step over the free degrees of freedom, m.
    s: Vec<f64>,
    /// Its P-norm.
    norm_p: f64,
    /// Whether it ends on the trust-region boundary.
    boundary: bool,
    /// CG iterations used.
    iterations: usize,
}

fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

/// τ ≥ 0 with ‖z + τd‖_P = Δ, from zᵀPz, zᵀPd, dᵀPd.
fn to_boundary(zpz: f64, zpd: f64, dpd: f64, radius: f64) -> f64 {
    let disc = (zpd * zpd + dpd * (radius * radius - zpz)).max(0.0);
    (disc.sqrt() - zpd) / dpd
}

impl Solver {
    /// Newton iterations at one load level ([`super::Method::TrustRegion`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn stage_trust(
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
        let mut ev = self.assembler.evaluate_pair(model, &x, load);
        let mut precond: Option<Factor> = None;
        let mut radius = f64::NAN;
        let mut stage_iters = 0;
        loop {
            let r = match self.stage_head(&ev, load, tol, &mut stage_iters, p, stats) {
                ControlFlow::Continue(r) => r,
                ControlFlow::Break(stop) => return stop.stage(x, ev, false),
            };
            let g = self.assembler.gather(&ev.gradient);
            if precond.is_none() {
                let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
                let Some((d0, f)) = self.shifted_solve(true, &g, &rhs, p, stats) else {
                    return Stage::Failed(Some((x, ev)));
                };
                if radius.is_nan() {
                    // ‖−P⁻¹g‖_P = √(gᵀP⁻¹g).
                    radius = (-dot(&g, &d0)).sqrt();
                }
                precond = Some(f);
            }
            let pf = precond.as_ref().expect("set above");
            let eta = 0.1f64.min(r.sqrt());
            let step = self.steihaug(pf, &g, radius, eta, p.cg_iterations);
            stats.cg_iterations += step.iterations;
            if step.iterations > p.refactor_after {
                precond = None;
            }
            let mut s = step.s;
            let norm_p = step.norm_p * cap_step(&mut s, max_step);
            let hs = self.assembler.hessian.mul_vec(&s, 0.0);
            let predicted = -(dot(&g, &s) + 0.5 * dot(&s, &hs));
            let xt = self.assembler.step(&x, &s, 1.0);
            let e0 = ev.terms.total();
            let e = self.assembler.energy(model, &xt, load).total();
            let noise = energy_noise(&ev.terms);
            let actual = e0 - e;
            let rho = if !e.is_finite() {
                f64::NEG_INFINITY
            } else if predicted <= noise && actual >= -noise {
                1.0
            } else {
                actual / predicted
            };
            tracing::trace!(
                rho,
                radius,
                cg = step.iterations,
                boundary = step.boundary,
                refactor = precond.is_none(),
                "trust-region step"
            );
            if rho < 0.25 {
                radius = 0.5 * norm_p;
            } else if rho > 0.75 && step.boundary {
                radius *= 2.0;
            }
            if rho > 1e-4 {
                x = xt;
                ev = self.assembler.evaluate_pair(model, &x, load);
            } else if radius.is_nan() || radius <= 0.0 {
                return Stage::Failed(Some((x, ev)));
            }
        }
    }

    /// Steihaug–Toint preconditioned CG on H·s = −g within ‖s‖_P ≤ `radius`
    /// (module doc), H = [`crate::Assembler::hessian`], stopping at
    /// ‖Hs + g‖ ≤ η‖g‖ or after `max_iterations`.
    fn steihaug(
        &self,
        pf: &Factor,
        g: &[f64],
        radius: f64,
        eta: f64,
        max_iterations: usize,
    ) -> Step {
        let h = &self.assembler.hessian;
        let n = g.len();
        let mut z = vec![0.0; n];
        let mut r = g.to_vec();
        let mut y = pf.apply_inverse(&r);
        let mut d: Vec<f64> = y.iter().map(|v| -v).collect();
        let mut ry = dot(&r, &y);
        let (mut zpz, mut zpd, mut dpd) = (0.0, 0.0, ry);
        let target = eta * norm(g);
        let boundary_step = |z: &mut Vec<f64>, d: &[f64], zpz: f64, zpd: f64, dpd: f64| {
            let tau = to_boundary(zpz, zpd, dpd, radius);
            z.iter_mut().zip(d).for_each(|(a, b)| *a += tau * b);
        };
        for k in 0..max_iterations {
            let hd = h.mul_vec(&d, 0.0);
            let kappa = dot(&d, &hd);
            let alpha = ry / kappa;
            let next = zpz + 2.0 * alpha * zpd + alpha * alpha * dpd;
            // Negative curvature, or a step past the region: stop on its boundary.
            if kappa.is_nan() || kappa <= 0.0 || next >= radius * radius {
                boundary_step(&mut z, &d, zpz, zpd, dpd);
                return Step {
                    s: z,
                    norm_p: radius,
                    boundary: true,
                    iterations: k + 1,
                };
            }
            z.iter_mut().zip(&d).for_each(|(a, b)| *a += alpha * b);
            r.iter_mut().zip(&hd).for_each(|(a, b)| *a += alpha * b);
            zpz = next;
            if norm(&r) <= target {
                return Step {
                    s: z,
                    norm_p: zpz.sqrt(),
                    boundary: false,
                    iterations: k + 1,
                };
            }
            y = pf.apply_inverse(&r);
            let ry_next = dot(&r, &y);
            let beta = ry_next / ry;
            ry = ry_next;
            zpd = beta * (zpd + alpha * dpd);
            dpd = ry + beta * beta * dpd;
            d.iter_mut().zip(&y).for_each(|(a, b)| *a = beta * *a - b);
        }
        Step {
            s: z,
            norm_p: zpz.sqrt(),
            boundary: false,
            iterations: max_iterations,
        }
    }
}
