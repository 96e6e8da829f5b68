//! The options of the local optimization ([`super::optimize`]): every tunable
//! with its default, the options of `formwork plan`
//! ([`OptimizeOptions::compensated`]) and the forward-solve parameters.

use super::compensate::CompensateOptions;
use super::problem::Physical;
use crate::objective::Weights;
use crate::panels::equalize::EqualizeParams;
use crate::robustness::RobustnessOptions;
use formwork_physics::solve::{Method, NewtonParams};
use formwork_physics::MembraneModel;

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
    /// Whether each panel's grain angle on the roll is a variable (the
    /// `variables` module doc: a turn about the panel's centroid). Default false.
    pub optimize_grain: bool,
    /// Largest panel-triangle aspect ratio a step may create. Default 40.
    pub max_aspect: f64,
    /// Remeshes of the panels at most when the aspect limit holds the optimizer
    /// back ([`super::driver`]); 0 turns remeshing off. Default 2.
    pub max_remeshes: usize,
    /// A panel is worn (remeshed) once a triangle's aspect ratio exceeds this
    /// fraction of the limit. Default 0.8.
    pub remesh_aspect: f64,
    /// Armijo constant. Default 1e-4.
    pub armijo: f64,
    /// Trials per line search. Default 8.
    pub max_trials: usize,
    /// Newton iterations a line-search trial's solve may take, at full load
    /// only, before the trial counts as failed and the step is shortened
    /// ([`super::evaluate::Evaluator::trial`]). Default 150, above the longest
    /// converged trial measured on the shared models (`docs/benchmarks.md`,
    /// "Optimizer budgets").
    pub trial_iterations: usize,
    /// L-BFGS memory. Default 8.
    pub memory: usize,
    /// Whether trial solves start from the first-order prediction of the
    /// equilibrium ([`crate::optimize::evaluate::Evaluator::predict`]) rather than the last one.
    /// Default false (see [`OptimizeOptions::compensated`]).
    pub predictor: bool,
    /// Sobolev smoothing length of the panel gradient in mean edge lengths
    /// ([`super::smooth`]); 0 turns it off. Default 0 (see [`OptimizeOptions::compensated`]).
    pub smoothing_edges: f64,
    /// Strain compensation of the start (see [`mod@super::compensate`]); default: no passes
    /// (see [`OptimizeOptions::compensated`]).
    pub compensate: CompensateOptions,
    /// The robustness check of the result ([`crate::robustness`]) and the
    /// walk-back to an earlier iterate when it is flagged ([`super::robust`]);
    /// None: no check. Default None (see [`OptimizeOptions::compensated`]).
    pub robustness: Option<RobustnessOptions>,
    /// Earlier accepted iterates checked at most, newest first, when the result
    /// is flagged; 0 checks the result alone. Each check costs one warm
    /// solve per perturbation. Default 8.
    pub walk_back: usize,
    /// Seam equalization of the written design: with it, the robustness check
    /// looks at each candidate as `formwork plan` writes it, seams equalized
    /// with these parameters and solved again ([`super::robust`]); None: as
    /// optimized. Default None (see [`OptimizeOptions::compensated`]).
    pub equalize: Option<EqualizeParams>,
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
            optimize_grain: false,
            max_aspect: 40.0,
            max_remeshes: 2,
            remesh_aspect: 0.8,
            armijo: 1e-4,
            max_trials: 8,
            trial_iterations: 150,
            memory: 8,
            predictor: false,
            smoothing_edges: 0.0,
            compensate: CompensateOptions {
                passes: 0,
                ..CompensateOptions::default()
            },
            robustness: None,
            walk_back: 8,
            equalize: None,
        }
    }
}

impl OptimizeOptions {
    /// The options of `formwork plan`: the defaults plus a strain-compensated start
    /// ([`CompensateOptions::default`], three passes), predicted warm starts of
    /// the trial solves and a Sobolev-smoothed panel gradient (4 edge lengths). Both change the path the optimizer takes through a
    /// non-convex landscape (wrinkled, compressed fabric has several equilibria),
    /// so the plain defaults stay as they were for callers whose figures rest on
    /// them. The result is checked for robustness ([`RobustnessOptions::default`],
    /// each perturbed solve capped at [`SCREEN_ITERATIONS`] Newton iterations)
    /// and walked back when it lies near a snap-through ([`super::robust`]),
    /// each candidate checked with its seams equalized as plan writes it.
    pub fn compensated() -> Self {
        Self {
            predictor: true,
            smoothing_edges: 4.0,
            compensate: CompensateOptions::default(),
            robustness: Some(RobustnessOptions {
                iteration_cap: Some(SCREEN_ITERATIONS),
                ..RobustnessOptions::default()
            }),
            equalize: Some(EqualizeParams::default()),
            ..Self::default()
        }
    }
}

/// Newton iterations a perturbed solve of the optimizer's robustness check may
/// take before its case counts as a snap
/// ([`RobustnessOptions::iteration_cap`]). 40: between the iterations the passing
/// cases of the walk-back checks take and those of the snapping ones, with room
/// for a fill-level case that settles smoothly but slowly (`docs/benchmarks.md`,
/// "Optimizer budgets").
pub const SCREEN_ITERATIONS: usize = 40;

/// Newton parameters for the optimizer's forward solves: a relative residual of
/// 1e-6 (ample for a gradient whose other errors are larger) and long stages,
/// because a naive panel set can leave the fabric far from equilibrium at the start
/// (flattening distortion), where progress through compressed regions is slow.
/// The line search; [`forward_method`] picks the method for a membrane law.
pub fn forward_defaults() -> NewtonParams {
    NewtonParams {
        tolerance: 1e-6,
        stage_iterations: 150,
        max_iterations: 400,
        ..NewtonParams::default()
    }
}

/// Sets the step method of the optimizer's forward solves `newton` for
/// membrane law `law`.
///
/// StVK: the trust region from the start ([`Method::TrustRegion`],
/// `exact_below` infinite). The warm solves slide along long flat valleys of
/// the compressed fabric, where the line search factorizes once per
/// iteration and its tries of the indefinite exact Hessian often fail the
/// Cholesky, while the trust region reuses one factorization for several steps.
///
/// Tension field: the line search. Its exact Hessian is positive
/// semi-definite, so the line search's steps are already full Newton steps
/// on one factorization each, and the trust region only adds iterations.
/// Both choices are measured in `docs/benchmarks.md` ("Optimizer budgets").
pub fn forward_method(newton: &mut NewtonParams, law: MembraneModel) {
    match law {
        MembraneModel::StVK => {
            newton.method = Method::TrustRegion;
            newton.exact_below = f64::INFINITY;
        }
        MembraneModel::TensionField => newton.method = Method::LineSearch,
    }
}
