//! Robustness of a finished design to the two load uncertainties of a cast: the
//! plaster's density ρ (a mix's water ratio moves it by about 2 %) and the fill
//! level h₀ (the pour stops a little short of the rim).
//!
//! For each perturbed load p + Δp the equilibrium is solved again, warm started
//! from the design's equilibrium x* (same suspension, same solver), and compared
//! with its first-order prediction from the factorized Hessian H at x*:
//!
//!   Δx_lin = −H⁻¹·(∂g/∂p·Δp),  ∂g/∂ρ = g_fill/ρ,  ∂g/∂h₀ from the wet integral
//!
//! ([`formwork_physics::sensitivity`], [`Model::fill_change`]). On a smooth branch
//! Δx = x(p + Δp) − x* agrees with Δx_lin to O(Δp²). Near a fold (a limit point,
//! where the smallest eigenvalue of H tends to 0) it does not: past the fold the
//! fabric snaps to another branch, and just before it the response grows like √Δp. A compressed StVK membrane has
//! several nearby equilibria, and a design optimized hard towards its target can
//! end close to such a point although H is positive definite there.
//!
//! **Criterion.** With e = maxᵥ |Δxᵥ − Δx_lin,ᵥ| (the nonlinear part of the
//! response) and L = maxᵥ |Δx_lin,ᵥ|, a case is flagged when e > 2·L and
//! e > 0.5 % of the bounding-box diagonal D: the response departs from the
//! linear one by more than twice the linear move itself (so a move more than 3×
//! the prediction is always flagged), and by a distance a caster would see.
//! Below 0.5 % of D (2.5 mm on a 0.5 m model) a mismatch is harmless whatever
//! its ratio. A case is flagged too when its equilibrium is not strictly stable
//! (its exact Hessian not positive definite): the branch lost its stability
//! within the perturbation (a fold or a bifurcation, where the solver may still
//! find the unstable continuation), and a cast would not stay there. A case whose
//! solve fails, or whose linear prediction cannot be made (H not positive
//! definite at x*), is reported as such and not flagged.
//!
//! **Screening.** With [`RobustnessOptions::iteration_cap`] = N each perturbed
//! solve gets N Newton iterations at full load and no load continuation, and a
//! case that has not converged within them is flagged as a snap (its move is
//! unknown: no response is recorded). On a smooth branch the response to a 2 %
//! load change is nearly linear, so Newton's method from x* settles in a few
//! iterations (4–26 at 3000 vertices); a solve that snaps to another branch
//! wanders for tens or hundreds (32–330). The cap buys the optimizer's walk-back its
//! verdicts without paying for the jump; the written design's check runs the
//! full solve.

use nalgebra::Vector3;

use formwork_physics::solve::{Equilibrium, NewtonParams, Solver};
use formwork_physics::{Hydrostatic, Load, Model};

mod cases;

pub use cases::{newton_iterations, Case, Response, Robustness};
use cases::{perturbations, Perturbation};

/// Relative residual the linear predictions' solves must meet (that of the
/// optimizer's forward solves).
const LINEAR_TOLERANCE: f64 = 1e-6;

/// Which perturbations to try.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobustnessOptions {
    /// Relative density change δ: ρ(1 + δ) and ρ(1 − δ) are tried; 0 skips them.
    /// Default 0.02.
    pub density_rel: f64,
    /// Fill-level drop as a fraction of the equilibrium's height along up: h₀ −
    /// λ·H is tried; 0 skips it. Default 0.01.
    pub level_rel: f64,
    /// Flag when the nonlinear part of the response exceeds this multiple of the
    /// linear move. Default 2.
    pub nonlinear_ratio: f64,
    /// ... and this fraction of the bounding-box diagonal. Default 0.005.
    pub min_rel_diag: f64,
    /// Newton iterations each perturbed solve may take, at full load and with
    /// no load continuation; a case that does not converge within them is
    /// flagged (module doc: screening). None: the solve of the given Newton
    /// settings, continued as it needs. Default None.
    pub iteration_cap: Option<usize>,
}

impl Default for RobustnessOptions {
    fn default() -> Self {
        Self {
            density_rel: 0.02,
            level_rel: 0.01,
            nonlinear_ratio: 2.0,
            min_rel_diag: 0.005,
            iteration_cap: None,
        }
    }
}

/// Why the check could not run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RobustnessError {
    /// The model carries no hydrostatic fill to perturb.
    #[error("the model has no hydrostatic fill")]
    NoFill,
    /// The given state is not a converged equilibrium.
    #[error("the design's solve did not converge (relative residual {0:e})")]
    NotEquilibrium(f64),
    /// A perturbation outside [0, 0.5).
    #[error("{what} = {value} must be a fraction in [0, 0.5)")]
    BadOption {
        /// The option.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// An iteration cap of 0, which no solve could meet.
    #[error("iteration_cap must be at least 1")]
    ZeroIterationCap,
}

/// The largest norm of a per-vertex field and its vertex.
fn max_norm(v: impl Iterator<Item = Vector3<f64>>) -> (f64, usize) {
    v.enumerate()
        .map(|(i, d)| (d.norm(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

/// The design's equilibrium and what the cases are measured against.
struct Base<'a> {
    model: &'a Model,
    eq: &'a Equilibrium,
    fill: Hydrostatic,
    /// Lowest and highest height along up, m.
    heights: (f64, f64),
    /// Bounding-box diagonal, m.
    diag: f64,
}

/// Checks the equilibrium `eq` of `model` (its solver `solver`, Newton settings
/// `newton`) against the perturbations of `options`: one warm solve each.
pub fn check(
    model: &Model,
    eq: &Equilibrium,
    solver: &mut Solver,
    newton: &NewtonParams,
    options: &RobustnessOptions,
) -> Result<Robustness, RobustnessError> {
    for (what, value) in [
        ("density_rel", options.density_rel),
        ("level_rel", options.level_rel),
    ] {
        if !(0.0..0.5).contains(&value) {
            return Err(RobustnessError::BadOption { what, value });
        }
    }
    if options.iteration_cap == Some(0) {
        return Err(RobustnessError::ZeroIterationCap);
    }
    let Load::Hydrostatic(fill) = model.load else {
        return Err(RobustnessError::NoFill);
    };
    if !eq.converged {
        return Err(RobustnessError::NotEquilibrium(eq.residual_rel));
    }
    let x = &eq.positions;
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        -Vector3::repeat(f64::INFINITY),
    );
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in x {
        (lo, hi) = (lo.inf(&p.coords), hi.sup(&p.coords));
        let h = p.coords.dot(&fill.up);
        (low, high) = (low.min(h), high.max(h));
    }
    let base = Base {
        model,
        eq,
        fill,
        heights: (low, high),
        diag: (hi - lo).norm(),
    };
    let capped = options.iteration_cap.map(|n| NewtonParams {
        max_iterations: n,
        stage_iterations: n,
        ..newton.clone()
    });
    let newton = capped.as_ref().unwrap_or(newton);
    let cases: Vec<Case> = perturbations(&fill, high - low, options)
        .into_iter()
        .map(|p| base.case(p, solver, newton, options))
        .collect();
    Ok(Robustness {
        near_fold: cases.iter().any(|c| c.near_fold),
        cases,
    })
}

impl Base<'_> {
    /// Solves one perturbation and measures it.
    fn case(
        &self,
        p: Perturbation,
        solver: &mut Solver,
        newton: &NewtonParams,
        options: &RobustnessOptions,
    ) -> Case {
        let (model, eq, x) = (self.model, self.eq, &self.eq.positions);
        let dg = model.fill_change(x, &self.fill, &p.fill);
        let linear = eq.factor.as_ref().and_then(|f| {
            eq.predict_step(f, &dg, LINEAR_TOLERANCE)
                .map_err(|e| tracing::debug!(%e, case = p.name, "no linear prediction"))
                .ok()
                .map(|(step, _)| step)
        });
        let linear_move_m = linear.as_ref().map(|l| max_norm(l.iter().copied()).0);
        let mut case = Case {
            load: p.name,
            description: p.description,
            density_kg_m3: p.fill.density,
            fill_level_m: p.fill.fill_level,
            converged: false,
            residual_rel: f64::NAN,
            newton_iterations: 0,
            linear_move_m,
            response: None,
            near_fold: false,
            iteration_cap: options.iteration_cap,
            unsettled: false,
            error: None,
        };
        let mut perturbed = model.clone();
        let solved = perturbed
            .set_load(Load::Hydrostatic(p.fill))
            .map_err(|e| e.to_string())
            .and_then(|()| {
                solver
                    .solve(&perturbed, x, newton)
                    .map_err(|e| e.to_string())
            });
        let next = match solved {
            Ok(next) if next.converged => next,
            Ok(next) => {
                case.newton_iterations = next.stats.iterations;
                case.residual_rel = next.residual_rel;
                if options.iteration_cap.is_some() {
                    case.unsettled = true;
                    case.near_fold = true;
                    return case;
                }
                case.error = Some(format!(
                    "did not converge (relative residual {:e}, load factor {})",
                    next.residual_rel, next.load_factor
                ));
                return case;
            }
            Err(e) => {
                case.error = Some(e);
                return case;
            }
        };
        case.converged = true;
        case.residual_rel = next.residual_rel;
        case.newton_iterations = next.stats.iterations;
        let moves: Vec<Vector3<f64>> = next.positions.iter().zip(x).map(|(a, b)| a - b).collect();
        let (m, v) = max_norm(moves.iter().copied());
        let nonlinear = linear
            .as_ref()
            .map(|lin| max_norm(moves.iter().zip(lin).map(|(a, b)| a - b)).0);
        let stable = next.factor.is_some();
        case.near_fold = !stable;
        if let (Some(e), Some(l)) = (nonlinear, linear_move_m) {
            case.near_fold |=
                e > options.nonlinear_ratio * l && e > options.min_rel_diag * self.diag;
        }
        let (low, high) = self.heights;
        case.response = Some(Response {
            max_move_m: m,
            max_move_rel_diag: m / self.diag,
            nonlinear_move_m: nonlinear,
            vertex: v,
            position_m: [x[v].x, x[v].y, x[v].z],
            height_fraction: (x[v].coords.dot(&self.fill.up) - low)
                / (high - low).max(f64::MIN_POSITIVE),
            stable,
        });
        case
    }
}
