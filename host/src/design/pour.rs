//! The written design filled the way a cast is filled: the free surface rises
//! from the container's lowest point to the design's fill level h₀ in equal
//! steps, each level's equilibrium warm started from the last, the first from
//! the target shape (the container hung at its suspension and dressed to the
//! target, as a caster lays the fabric out before pouring).
//!
//! The predicted shape is the full-fill equilibrium the optimizer tracked,
//! warm start after warm start, from its first solve. A membrane that wrinkles
//! (compressed StVK fabric, `--membrane stvk`) has several equilibria at full
//! fill, and the one a pour reaches need not be that one. On the plan of
//! star_round at 0.5 m under StVK the pour ends 12.4, 14.2, 14.3 and 14.2 mm
//! from the prediction in 2, 4, 8 and 16 levels; bunny's 25.9 mm in 2 levels
//! and 26.6 mm in 4 to 16; blobby's 21.5, 20.3, 19.8 and 19.6 mm (4.2, 8.5,
//! 21.2 and 28.3 CPU s). A solve from the target at full fill, one level, ends
//! elsewhere again (11.7 mm from the prediction on star_round, 45.3 mm on
//! bunny): the end state depends on the path, hence several levels, and four
//! is where star_round's and bunny's settle (`cargo bench -p formwork --bench
//! pour -- stvk 4:150 2:150 8:150 16:150 1:150 DIR…`). The pour is the
//! path the cast itself takes, so its end state is the better guess of what a
//! cast will look like; this module measures how far it lands from the
//! prediction and how far it misses the target.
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
//! state; F_full/F_level is 9–30 at the first of four levels of the default
//! plans of S, bunny, hand and H_round at 0.5 m without supports):
//! the full level's solve removes a residual of that size anyway. Held to r ≤ τ
//! against its own small load, S's first level reached r = 2.2e-6 after 119
//! iterations (τ = 1e-6) and did not converge in 400. A waypoint gets one Newton
//! stage at its own load ([`PourOptions::waypoint_iterations`]): the solver's
//! load continuation scales the load of a start that is no equilibrium of any
//! smaller one, and on S it ended farther from equilibrium at half and quarter
//! load (relative residual 3.6e-4 and 0.9 at best) than at the full one. A
//! waypoint that does not settle in its budget hands on the state its stage
//! stopped on when that is nearer equilibrium (lower residual) than its start,
//! else its start ([`crate::solve::Solver::solve`]).
//!
//! Under StVK the budget is 150 iterations ([`WAYPOINT_ITERATIONS`]): on those
//! plans (`--membrane stvk`) the waypoints that settle take 44–141 iterations;
//! S's and bunny's first level (25 % fill, most of the fabric slack above the
//! liquid) stalls at a relative residual of 0.99 and 0.53 and costs the 150 —
//! solved in full it stalls there through the whole budget of 400. The capped
//! pour ends where the fully solved one does (departure max 35.6, 26.6, 17.6
//! and 25.7 mm on S, bunny, hand and H_round either way) in 6.5,
//! 8.3, 11.8 and 4.8 CPU s against 10.7, 12.7, 11.7 and 4.8 s (bench `stvk`:
//! settings `4:full 4:150`).
//!
//! Under the tension field (plan's default law), whose slack fabric has no
//! stiffness at all, most waypoints do not settle in 150 either: on the plans
//! of S, G, bunny and hand at 0.5 m, 11 of 12 stop there (hand's third level
//! settles in 141), their relative residual falling slowly to 1e-1–1e-5; the
//! energy being convex, the pour ends on the prediction whichever settle. So
//! there a waypoint gets 60 ([`WAYPOINT_ITERATIONS_TENSION_FIELD`]). On those
//! four plans the pour takes 4.5, 4.8, 4.9 and 6.9 CPU s against 10.5, 10.9,
//! 11.5 and 15.5 s with 150, its full level converges in 24, 31, 22 and 23
//! iterations (24, 41, 28 and 22 with 150), and the end state is the same:
//! within 0.01 mm of the prediction, its deviation from the target equal to
//! 0.001 % of the diagonal (`cargo bench -p formwork --bench pour -- 4:150
//! 4:60 DIR…`). On H_round, star_round and blobby it takes 4.3, 4.0 and 6.7 s
//! against 8.5, 6.1 and 15.5 s, the end state again unchanged; H_round's third
//! level settles (in 44; 41 with 150), star_round's second and third, which
//! settle in 74 and 65 with 150, stop at relative residuals of 1e-5.

mod outcome;

pub use outcome::{Level, Pour, Poured};

use nalgebra::{Point3, Vector3};

use super::optimize::figures::Deviation;
use crate::mesh::{Bvh, TriMesh};
use crate::physics::{Hydrostatic, Load, MembraneModel, Model, PhysicsError};
use crate::solve::{NewtonParams, Solver};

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
/// trials' budget ([`crate::design::optimize::OptimizeOptions::trial_iterations`]),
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
