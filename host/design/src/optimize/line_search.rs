//! One line search of the local optimization.
//!
//! Backtracking Armijo along the L-BFGS direction, the first step
//! scaled so that no panel vertex moves more than `first_step` × D (later
//! `max_step` × D, and after a line search that had to shorten its first trial at
//! most twice the move it accepted: a trial beyond that costs a long forward
//! solve through wrinkled fabric and is usually refused). A trial whose
//! forward solve fails, whose model is invalid or whose panels get a triangle of
//! aspect ratio above `max_aspect` or an outline that overlaps itself in the plane
//! ([`super::Problem::outlines_simple`]) is treated as "too long": the step shrinks and
//! nothing from the trial enters the curvature memory. Only the accepted point's
//! gradient is computed (one adjoint solve per iteration), and each trial's forward
//! solve is warm started from the accepted equilibrium.
//!
//! The suspension set Ψ is piecewise constant in d: where a trial moves a vertex
//! into or out of the suspension band, the hang changes by a whole attachment
//! point and the shape jumps, which the gradient (it sees only the smooth part of
//! d: gravity and fill level) cannot foresee. A trial that moves Ψ and fails is
//! therefore retried at the same length with the orientation held, so the panel
//! part of the step is not lost to the jump; a trial that moves Ψ and passes is
//! taken.

use nalgebra::Point3;

use super::evaluate::{Evaluator, Point};
use super::lbfgs::Memory;
use super::options::OptimizeOptions;
use super::smooth::Smoother;
use super::variables::Layout;

/// Where a line search starts: the current point, its variables `z` and
/// gradient `g` in `layout`, the curvature memory and the gradient smoother.
pub(super) struct Origin<'s> {
    pub layout: &'s Layout,
    pub point: &'s Point,
    pub z: &'s [f64],
    pub g: &'s [f64],
    pub memory: &'s Memory,
    pub smoother: Option<&'s Smoother>,
}

/// An accepted step: its variables, its point and whether the first trial
/// was taken whole (not shortened).
pub(super) struct Step {
    pub z: Vec<f64>,
    pub point: Point,
    pub whole: bool,
}

/// What one line search found: the accepted step (None: nothing acceptable),
/// whether a trial was refused for the aspect limit and whether the
/// orientation was held because a trial moved Ψ.
pub(super) struct Found {
    pub step: Option<Step>,
    pub aspect_refused: bool,
    pub orientation_held: bool,
}

/// One backtracking line search from `origin`, its first panel move at most
/// `move_cap` × D when given.
pub(super) fn line_search(
    ev: &mut Evaluator<'_>,
    origin: &Origin<'_>,
    move_cap: Option<f64>,
    options: &OptimizeOptions,
) -> Found {
    let Origin {
        layout,
        point: cur,
        z,
        g,
        memory,
        smoother,
    } = *origin;
    let none = |aspect_refused, orientation_held| Found {
        step: None,
        aspect_refused,
        orientation_held,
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
        return none(false, false);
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
    let predict = |ev: &mut Evaluator<'_>, dir: &[f64]| {
        options.predictor.then(|| {
            let zt: Vec<f64> = z.iter().zip(dir).map(|(a, d)| a + alpha0 * d).collect();
            ev.predict(cur, &layout.decode(&zt))
        })?
    };
    let mut predicted = predict(ev, &dir);
    let mut aspect_refused = false;
    let mut orientation_held = false;
    for _ in 0..options.max_trials {
        if ev.forward_solves >= options.max_forward_solves {
            return none(aspect_refused, orientation_held);
        }
        let zt: Vec<f64> = z.iter().zip(&dir).map(|(a, d)| a + alpha * d).collect();
        let params = layout.decode(&zt);
        if problem.worst_aspect(&params) > layout.max_aspect {
            aspect_refused = true;
            alpha *= 0.3;
            continue;
        }
        if !problem.outlines_simple(&params) {
            alpha *= 0.3;
            continue;
        }
        let crosses = layout.orientation_slots().is_some()
            && !orientation_held
            && problem.suspended(&params.up) != cur.suspended;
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
        let result = ev.trial(&params, &warm, options.trial_iterations);
        let bound = cur.eval.value + options.armijo * alpha * slope;
        if crosses && !matches!(&result, Ok(p) if p.eval.value <= bound) {
            orientation_held = true;
            for k in layout.orientation_slots().into_iter().flatten() {
                dir[k] = 0.0;
            }
            slope = dot(&dir, g);
            if slope.is_nan() || slope >= 0.0 {
                return none(aspect_refused, orientation_held);
            }
            predicted = predict(ev, &dir);
            continue;
        }
        match result {
            Ok(p) if p.eval.value <= bound => {
                return Found {
                    step: Some(Step {
                        z: zt,
                        point: p,
                        whole: alpha == alpha0,
                    }),
                    aspect_refused,
                    orientation_held,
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
    none(aspect_refused, orientation_held)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
