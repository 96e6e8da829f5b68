//! The written design filled the way a cast is filled: the free surface rises
//! from the container's lowest point to the design's fill level h₀ in equal
//! steps, each level's equilibrium warm started from the last, the first from
//! the target shape (the container hung at its suspension and dressed to the
//! target, as a caster lays the fabric out before pouring).
//!
//! The predicted shape is the full-fill equilibrium the optimizer tracked,
//! warm start after warm start, from its first solve. A membrane that wrinkles
//! (compressed StVK fabric, plan's default) has several equilibria at full
//! fill, and the one a pour reaches need not be that one. On the default plan
//! of star_round at 0.5 m the pour ends 13.1, 12.5 and 12.5 mm from the
//! prediction in 2, 4 and 16 levels; bunny's 40 mm in 2 levels, 33 mm in 8;
//! blobby's 16.6 and 16.1 mm in 2 and 4 (2 levels cost 5.6 s on blobby, 4
//! cost 12.8 s under load). A solve from the target at full fill, one level,
//! ends elsewhere again (11.9 mm from the prediction and 12.4 mm from the
//! 8-level pour on star_round): the end state depends a little on the path,
//! hence several levels, and four is where star_round's settles. The pour is the
//! path the cast itself takes, so its end state is the better guess of what a
//! cast will look like; this module measures how far it lands from the
//! prediction and how far it misses the target.
//!
//! **Criterion.** With a = maxᵥ |x_pour,ᵥ − x_pred,ᵥ| and D the bounding-box
//! diagonal of the prediction, the pour departs from the prediction when
//! a > 0.5 % of D (the threshold of [`super::robustness`]).

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use super::optimize::figures::Deviation;
use crate::mesh::{Bvh, TriMesh};
use crate::physics::{Hydrostatic, Load, Model, PhysicsError};
use crate::solve::{NewtonParams, Solver};

/// How the pour is run and judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PourOptions {
    /// Fill levels, equally spaced up to h₀ (at least 1). Default 4.
    pub steps: usize,
    /// The pour departs from the prediction when its largest vertex distance
    /// exceeds this fraction of the bounding-box diagonal. Default 0.005.
    pub min_rel_diag: f64,
}

impl Default for PourOptions {
    fn default() -> Self {
        Self {
            steps: 4,
            min_rel_diag: 0.005,
        }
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

/// One fill level of the pour.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Level {
    /// Height of the free surface along up, m.
    pub fill_level_m: f64,
    /// Whether its solve converged.
    pub converged: bool,
    /// Newton iterations it took.
    pub newton_iterations: usize,
    /// Relative force residual reached.
    pub residual_rel: f64,
}

/// Where the pour ended, against the prediction and the target.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Poured {
    /// Largest vertex distance from the predicted shape, m.
    pub max_departure_m: f64,
    /// Its vertex.
    pub vertex: usize,
    /// Its height above the prediction's lowest point, fraction of the height.
    pub height_fraction: f64,
    /// Mean vertex distance from the predicted shape, m.
    pub mean_departure_m: f64,
    /// The poured shape's point-to-surface deviation from the target.
    pub deviation: Deviation,
}

/// The outcome of a pour.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pour {
    /// Every level, lowest first, the last at h₀. A level below h₀ that does
    /// not converge hands the next one the state it reached: at a low level the
    /// small load makes the relative residual criterion strict while the rest
    /// strains of the target shape are not (bunny's first of four levels, 25 %
    /// fill, stopped at a relative residual of 5.5e4 after 400 iterations; the
    /// second converged from there in 95).
    pub levels: Vec<Level>,
    /// The end state, when the level at h₀ converged.
    pub poured: Option<Poured>,
    /// Whether the end state lies farther from the prediction than the criterion allows.
    pub departs: bool,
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
        let (converged, newton_iterations, residual_rel) = match solver.solve(&filled, &x, newton) {
            Ok(eq) => {
                let r = (eq.converged, eq.stats.iterations, eq.residual_rel);
                // An unconverged solve returns the state of the highest load
                // factor it reached, a waypoint as good as any on the way up.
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
        levels.push(Level {
            fill_level_m: fill.fill_level,
            converged,
            newton_iterations,
            residual_rel,
        });
        if !converged && k == options.steps {
            return Ok(Pour {
                levels,
                poured: None,
                departs: false,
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
    })
}

impl Pour {
    /// The warning due: the pour ends on another equilibrium (`predicted` is the
    /// prediction's deviation from the target), or a level did not converge.
    pub fn warning(&self, predicted: &Deviation) -> Option<String> {
        match &self.poured {
            Some(p) if self.departs => Some(format!(
                "filled in {} steps from the target shape, the fabric settles on another equilibrium: up to {:.1} mm from the predicted shape at vertex {} ({:.0} % of the height), mean {:.1} mm; that shape misses the target by up to {:.2} % of the diagonal (mean {:.2} %) against the prediction's {:.2} % ({:.2} %); a cast may take either",
                self.levels.len(),
                p.max_departure_m * 1e3,
                p.vertex,
                100.0 * p.height_fraction,
                p.mean_departure_m * 1e3,
                100.0 * p.deviation.max_rel_diag,
                100.0 * p.deviation.mean_rel_diag,
                100.0 * predicted.max_rel_diag,
                100.0 * predicted.mean_rel_diag,
            )),
            Some(_) => None,
            None => {
                let last = self.levels.last()?;
                Some(format!(
                    "the pour check could not solve the full fill level {:.3} m (level {} of the pour; relative residual {:.1e}): which equilibrium a cast reaches is unknown",
                    last.fill_level_m,
                    self.levels.len(),
                    last.residual_rel
                ))
            }
        }
    }
}
