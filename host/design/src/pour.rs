//! The written design filled the way a cast is filled: the free surface rises
//! from the container's lowest point to the design's fill level h₀ in equal
//! steps, each level's equilibrium warm started from the last, the first from
//! the target shape (the container hung at its suspension and dressed to the
//! target, as a caster lays the fabric out before pouring).
//!
//! The predicted shape is the full-fill equilibrium the optimizer tracked,
//! warm start after warm start, from its first solve. A membrane that wrinkles
//! (compressed StVK fabric, `--membrane stvk`) has several equilibria at full
//! fill, and the one a pour reaches need not be that one: the end state depends
//! on the path, so the pour climbs through several levels (four by default, the
//! count past which the end state stops moving; `docs/benchmarks.md`, "The pour").
//! The pour is the path the cast itself takes, so its end state is the better
//! guess of what a cast will look like; this module measures how far it lands
//! from the prediction and how far it misses the target.
//!
//! **Criterion.** With a = maxᵥ |x_pour,ᵥ − x_pred,ᵥ| and D the bounding-box
//! diagonal of the prediction, the pour departs from the prediction when
//! a > 0.5 % of D (the threshold of [`super::robustness`]).
//!
//! **Waypoints.** Only the level at h₀ must converge, by the Newton tolerance
//! τ on r = Σ|residual force| / F (F = Σᵥ|f_ext,ᵥ|, N). A level below it only
//! carries the fabric up the branch to the next, so it is held to the same
//! bound in newtons as the full level, Σ|residual| ≤ τ·F_full, that is
//! r ≤ τ·F_full/F_level (F_full on the prediction, F_level on the level's start
//! state; the ratio is large at the first levels, whose load is small): the full
//! level's solve removes a residual of that size anyway, while a waypoint held
//! to r ≤ τ against its own small load may not converge at all. A waypoint gets
//! one Newton stage at its own load ([`PourOptions::waypoint_iterations`]): the
//! solver's load continuation scales the load of a start that is no equilibrium
//! of any smaller one, and can end farther from equilibrium at a fraction of the
//! load than at the full one. A waypoint that does not settle in its budget hands
//! on the state its stage stopped on when that is nearer equilibrium (lower
//! residual) than its start, else its start ([`formwork_physics::solve::Solver::solve`]).
//!
//! Under StVK the budget is [`WAYPOINT_ITERATIONS`]: enough for the waypoints
//! that settle, while a first level with most of its fabric slack above the
//! liquid stalls whatever the budget, and the capped pour ends where the fully
//! solved one does. Under the tension field (plan's default law), whose slack
//! fabric has no stiffness at all, most waypoints do not settle in that budget
//! either, and the energy being convex the pour ends on the prediction whichever
//! settle, so a waypoint gets the smaller [`WAYPOINT_ITERATIONS_TENSION_FIELD`].
//! The measured end states and costs are in `docs/benchmarks.md` ("The pour").

mod outcome;

pub use outcome::{Level, Pour, Poured};

use nalgebra::{Point3, Vector3};

use super::optimize::figures::Deviation;
use formwork_mesh::{Bvh, TriMesh};
use formwork_physics::solve::{NewtonParams, Solver};
use formwork_physics::{Hydrostatic, Load, MembraneModel, Model, PhysicsError};

/// How the pour is run and judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PourOptions {
    /// Fill levels, equally spaced up to h₀ (at least 1). Default 4.
    pub steps: usize,
    /// The pour departs from the prediction when its largest vertex distance
    /// exceeds this fraction of the bounding-box diagonal. Default 0.005.
    pub min_rel_diag: f64,
    /// Newton iterations a waypoint (a level below h₀) may take, in one stage
    /// at its own load, judged by the full load's force bound (module doc);
    /// None solves waypoints as the full level (load continuation, the Newton
    /// parameters' budget, their tolerance against the level's own load).
    /// Default [`waypoint_iterations`] of the membrane law.
    pub waypoint_iterations: Option<usize>,
}

/// Newton iterations of a waypoint level at most under StVK: the line-search
/// trials' budget ([`crate::optimize::OptimizeOptions::trial_iterations`]),
/// a solve from a state that is no equilibrium of its load.
pub const WAYPOINT_ITERATIONS: usize = 150;

/// Newton iterations of a waypoint level at most under the tension field
/// (module doc): its full-fill equilibrium is unique, so the waypoints only
/// lead the fabric up, and a shorter stage hands on most of the progress a
/// long one makes.
pub const WAYPOINT_ITERATIONS_TENSION_FIELD: usize = 60;

/// The default waypoint budget of membrane law `law`, Newton iterations.
pub fn waypoint_iterations(law: MembraneModel) -> usize {
    match law {
        MembraneModel::StVK => WAYPOINT_ITERATIONS,
        MembraneModel::TensionField => WAYPOINT_ITERATIONS_TENSION_FIELD,
    }
}

impl PourOptions {
    /// The defaults for a model of membrane law `law`: 4 levels, a departure
    /// criterion of 0.5 % of the diagonal, [`waypoint_iterations`] of `law`.
    pub fn for_law(law: MembraneModel) -> Self {
        Self {
            steps: 4,
            min_rel_diag: 0.005,
            waypoint_iterations: Some(waypoint_iterations(law)),
        }
    }
}

impl Default for PourOptions {
    /// The defaults of the library's default law, StVK.
    fn default() -> Self {
        Self::for_law(MembraneModel::default())
    }
}

/// Why the pour could not run.
#[derive(Debug, thiserror::Error)]
pub enum PourError {
    /// A fill level the model refuses.
    #[error("fill level: {0}")]
    Physics(#[from] PhysicsError),
    /// The model carries no hydrostatic fill to raise.
    #[error("the model has no hydrostatic fill")]
    NoFill,
    /// Zero steps.
    #[error("the pour needs at least one fill level")]
    NoSteps,
    /// A waypoint budget of zero Newton iterations.
    #[error("waypoint_iterations must be at least 1")]
    NoWaypointIterations,
    /// The positions given do not match the model.
    #[error("{what} has {found} positions for {expected} vertices")]
    Positions {
        /// Which positions.
        what: &'static str,
        /// Positions given.
        found: usize,
        /// Vertices of the model.
        expected: usize,
    },
}

/// Fills `model` (its hydrostatic fill at h₀) in `options.steps` levels from
/// `start` (m, one position per vertex: the target shape; fixed vertices stay
/// where it puts them) with `solver` and `newton`, and compares the end state
/// with `predicted` (the model's predicted equilibrium, m) and with `target`.
pub fn pour(
    model: &Model,
    predicted: &[Point3<f64>],
    start: &[Point3<f64>],
    target: &TriMesh,
    solver: &mut Solver,
    newton: &NewtonParams,
    options: &PourOptions,
) -> Result<Pour, PourError> {
    let Load::Hydrostatic(full) = model.load else {
        return Err(PourError::NoFill);
    };
    if options.steps == 0 {
        return Err(PourError::NoSteps);
    }
    if options.waypoint_iterations == Some(0) {
        return Err(PourError::NoWaypointIterations);
    }
    let n = model.n_vertices;
    for (what, x) in [("predicted", predicted), ("start", start)] {
        if x.len() != n {
            return Err(PourError::Positions {
                what,
                found: x.len(),
                expected: n,
            });
        }
    }
    let height = |x: &Point3<f64>| x.coords.dot(&full.up);
    let bottom = start.iter().map(height).fold(f64::INFINITY, f64::min);
    let mut x = start.to_vec();
    let mut levels = Vec::with_capacity(options.steps);
    let mut filled = model.clone();
    let budget = options
        .waypoint_iterations
        .map(|cap| cap.min(newton.max_iterations));
    // F_full: the full load's external force on the prediction, N.
    let full_force = solver
        .assembler
        .evaluate(model, predicted, 1.0, None)
        .external_force;
    for k in 1..=options.steps {
        let fill = Hydrostatic {
            fill_level: if k == options.steps {
                full.fill_level
            } else {
                bottom + (full.fill_level - bottom) * k as f64 / options.steps as f64
            },
            ..full
        };
        filled.set_load(Load::Hydrostatic(fill))?;
        let params = match budget {
            Some(cap) if k < options.steps => {
                let force = solver
                    .assembler
                    .evaluate(&filled, &x, 1.0, None)
                    .external_force;
                NewtonParams {
                    tolerance: waypoint_tolerance(newton.tolerance, full_force, force),
                    max_iterations: cap,
                    stage_iterations: cap,
                    ..newton.clone()
                }
            }
            _ => newton.clone(),
        };
        let (converged, newton_iterations, residual_rel) = match solver.solve(&filled, &x, &params)
        {
            Ok(eq) => {
                let r = (eq.converged, eq.stats.iterations, eq.residual_rel);
                // An unconverged solve returns the state closest to
                // equilibrium it reached (a capped waypoint: where its one
                // stage stopped), a waypoint as good as any on the way up.
                if eq
                    .positions
                    .iter()
                    .all(|p| p.coords.iter().all(|c| c.is_finite()))
                {
                    x = eq.positions;
                }
                r
            }
            Err(e) => {
                tracing::debug!(%e, level = fill.fill_level, "pour: solve failed");
                (false, 0, f64::NAN)
            }
        };
        tracing::debug!(
            level = fill.fill_level,
            converged,
            iterations = newton_iterations,
            residual = residual_rel,
            tolerance = params.tolerance,
            "pour level"
        );
        levels.push(Level {
            fill_level_m: fill.fill_level,
            converged,
            newton_iterations,
            residual_rel,
            tolerance_rel: params.tolerance,
        });
        if !converged && k == options.steps {
            return Ok(Pour {
                levels,
                poured: None,
                departs: false,
                waypoint_iterations: budget,
            });
        }
    }
    let (lo, hi, low, high) = predicted.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(lo, hi, low, high), p| {
            let h = height(p);
            (
                lo.inf(&p.coords),
                hi.sup(&p.coords),
                low.min(h),
                high.max(h),
            )
        },
    );
    let distances: Vec<f64> = x
        .iter()
        .zip(predicted)
        .map(|(a, b)| (a - b).norm())
        .collect();
    let (max_departure_m, vertex) =
        distances
            .iter()
            .enumerate()
            .fold((0.0, 0), |a, (i, &d)| if d > a.0 { (d, i) } else { a });
    let poured = Poured {
        max_departure_m,
        vertex,
        height_fraction: (height(&predicted[vertex]) - low) / (high - low).max(f64::MIN_POSITIVE),
        mean_departure_m: distances.iter().sum::<f64>() / n.max(1) as f64,
        deviation: Deviation::measure(target, &Bvh::new(target), &x),
    };
    Ok(Pour {
        levels,
        departs: max_departure_m > options.min_rel_diag * (hi - lo).norm(),
        poured: Some(poured),
        waypoint_iterations: budget,
    })
}

/// The relative tolerance at a waypoint whose load exerts `force` (N) that
/// bounds its residual force by the one `tolerance` allows at the full load,
/// `full_force` (N); `tolerance` itself when either force is not positive.
fn waypoint_tolerance(tolerance: f64, full_force: f64, force: f64) -> f64 {
    if full_force > 0.0 && force > 0.0 && full_force.is_finite() && force.is_finite() {
        tolerance * full_force / force
    } else {
        tolerance
    }
}
