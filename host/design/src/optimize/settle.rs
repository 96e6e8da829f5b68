//! The shape of a finished design as it is written: one forward solve of the
//! design after the last touch on its panels (seam equalization moves sew-line
//! vertices by up to about a millimetre), so the predicted shape, the deviation,
//! the wrinkle figure and the supports' tensions all describe the fabric that is
//! cut, not the design before that touch.
//!
//! The solve is warm started from the last equilibrium (the optimizer's, or the
//! supports stage's): the panels moved little, and starting there keeps the
//! fabric on the branch the design was optimized on (fabric that wrinkles has
//! more than one equilibrium). Only when that start does not converge does it
//! fall back to the load continuation from the target.

use nalgebra::{Point3, Unit, Vector3};

use super::evaluate::{EvalError, Evaluator};
use super::figures::Deviation;
use super::options::OptimizeOptions;
use super::problem::Problem;
use crate::model::{Design, ModelError};
use crate::objective::Terms;
use formwork_mesh::Bvh;
use formwork_physics::solve::Equilibrium;
use formwork_physics::{predict_wrinkles, Model, WrinkleMap};

/// Why a finished design could not be settled.
#[derive(Debug, thiserror::Error)]
pub enum SettleError {
    /// The design is invalid.
    #[error("design: {0}")]
    Design(#[from] ModelError),
    /// The warm start did not converge, and neither did the solve from the target.
    #[error("forward solve of the written design: {0}")]
    Solve(#[from] EvalError),
    /// The warm start has a different vertex count than the design.
    #[error("warm start has {found} positions for {expected} sewn vertices")]
    WarmStart {
        /// Positions given.
        found: usize,
        /// Sewn vertices.
        expected: usize,
    },
}

/// A finished design solved at full fill.
#[derive(Clone, Debug)]
pub struct Settled {
    /// Its physical model (rest shapes, load, suspension and supports).
    pub model: Model,
    /// Its full-fill equilibrium, m.
    pub equilibrium: Equilibrium,
    /// The objective O there (the options' weights).
    pub objective: f64,
    /// Its terms.
    pub terms: Terms,
    /// Point-to-surface deviation of the equilibrium from the target.
    pub deviation: Deviation,
    /// Wrinkle flags and the wrinkle-prone share of the deformed area (§8.6).
    pub wrinkles: WrinkleMap,
    /// Share of the rest area (0..1) the tension-field law finds wrinkled or
    /// slack there ([`Model::not_taut_area_fraction`]).
    pub not_taut_area_fraction: f64,
    /// Whether the warm start converged (false: solved from the target).
    pub warm_started: bool,
    /// Largest vertex distance between the warm start and the equilibrium, m.
    pub moved_m: f64,
}

/// Solves `design` (hung along `up`, its supports included) from `warm` (m, one
/// position per sewn vertex) with the physics, weights and Newton settings of
/// `options`, and measures the result.
pub fn settle(
    design: &Design,
    up: Unit<Vector3<f64>>,
    warm: &[Point3<f64>],
    options: &OptimizeOptions,
) -> Result<Settled, SettleError> {
    solve(design, up, warm, options, None)
}

/// [`settle`] as a screen: the warm start alone, at full load, at most
/// `max_iterations` Newton iterations, and no fallback to the target. A design
/// that settles within them gets the very result of [`settle`] (the same
/// Newton steps); one that does not errs with [`EvalError::NotConverged`]:
/// its equilibrium lies far from the warm start.
pub fn settle_within(
    design: &Design,
    up: Unit<Vector3<f64>>,
    warm: &[Point3<f64>],
    options: &OptimizeOptions,
    max_iterations: usize,
) -> Result<Settled, SettleError> {
    solve(design, up, warm, options, Some(max_iterations))
}

fn solve(
    design: &Design,
    up: Unit<Vector3<f64>>,
    warm: &[Point3<f64>],
    options: &OptimizeOptions,
    cap: Option<usize>,
) -> Result<Settled, SettleError> {
    design.validate()?;
    if warm.len() != design.mesh.positions.len() {
        return Err(SettleError::WarmStart {
            found: warm.len(),
            expected: design.mesh.positions.len(),
        });
    }
    let problem = Problem::new(design, options.physical.clone(), options.weights);
    let params = problem.params_of(design, up);
    let mut evaluator = Evaluator::new(&problem, options.newton.clone());
    let first = match cap {
        Some(n) => evaluator.trial(&params, warm, n),
        None => evaluator.point(&params, Some(warm), None),
    };
    let (point, warm_started) = match first {
        Ok(p) => (p, true),
        Err(e) if cap.is_some() => return Err(e.into()),
        Err(e) => {
            tracing::warn!(%e, "the written design did not settle from the last equilibrium; solving it from the target");
            (evaluator.point(&params, None, None)?, false)
        }
    };
    let x = &point.equilibrium.positions;
    let bvh = Bvh::new(&problem.target);
    let deviation = Deviation::measure(&problem.target, &bvh, x);
    let moved_m = x
        .iter()
        .zip(warm)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    tracing::info!(
        warm_started,
        moved_mm = moved_m * 1e3,
        max_mm = deviation.max_m * 1e3,
        "written design settled"
    );
    Ok(Settled {
        wrinkles: predict_wrinkles(&point.model, x),
        not_taut_area_fraction: point.model.not_taut_area_fraction(x),
        objective: point.eval.value,
        terms: point.eval.terms,
        deviation,
        warm_started,
        moved_m,
        model: point.model,
        equilibrium: point.equilibrium,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::optimize;
    use crate::panels::equalize::{equalize_seams, EqualizeParams};
    use crate::panels::{make_panels, vsa::Target, PanelParams};
    use formwork_mesh::primitives::icosphere;
    use formwork_physics::solve::Solver;

    fn sphere_design() -> Design {
        let mut pp = PanelParams::default();
        pp.vsa.target = Target::Count(4);
        make_panels(&icosphere(0.15, 2), &pp).unwrap().0
    }

    fn options() -> OptimizeOptions {
        OptimizeOptions {
            max_iterations: 2,
            max_forward_solves: 6,
            ..OptimizeOptions::default()
        }
    }

    #[test]
    fn settled_shape_is_the_equilibrium_of_the_equalized_design() {
        let up = Unit::new_normalize(Vector3::z());
        let opts = options();
        let done = optimize(&sphere_design(), up, &opts).unwrap();
        let mut design = done.design.clone();
        let report = equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
        assert!(
            report.max_move_m > 0.0,
            "equalization moved nothing: {report:?}"
        );
        let s = settle(&design, up, &done.predicted, &opts).unwrap();
        assert!(s.warm_started && s.equilibrium.converged);
        assert!(
            s.equilibrium.residual_rel <= opts.newton.tolerance,
            "residual {}",
            s.equilibrium.residual_rel
        );
        // The model is the equalized design's: its rest shapes are the panels'.
        assert_eq!(s.model.rest.len(), design.mesh.faces.len());
        let rest = design.rest_triangles();
        for (m, d) in s.model.rest.iter().zip(&rest) {
            for (a, b) in m.iter().zip(d) {
                assert!((a.x - b[0]).abs() < 1e-15 && (a.y - b[1]).abs() < 1e-15);
            }
        }
        // Its equilibrium: the residual of an independent solve from there is
        // already within the tolerance.
        let again = Solver::new(&s.model)
            .unwrap()
            .solve(&s.model, &s.equilibrium.positions, &opts.newton)
            .unwrap();
        assert!(again.converged, "residual {}", again.residual_rel);
        assert!(
            again.stats.iterations <= 1,
            "{} Newton iterations from a settled state",
            again.stats.iterations
        );
        eprintln!(
            "sew lines moved ≤ {:.4} mm, the shape ≤ {:.4} mm; deviation max {:.4} → {:.4} mm",
            report.max_move_m * 1e3,
            s.moved_m * 1e3,
            done.deviation.max_m * 1e3,
            s.deviation.max_m * 1e3
        );
        assert!(
            s.moved_m > 0.0,
            "the equalized design has its own equilibrium"
        );
        assert!(s.deviation.max_m > 0.0 && s.wrinkles.wrinkled.len() == design.mesh.faces.len());
    }

    #[test]
    fn a_capped_settle_is_the_settle_within_its_cap_and_errs_beyond_it() {
        let up = Unit::new_normalize(Vector3::z());
        let opts = options();
        let done = optimize(&sphere_design(), up, &opts).unwrap();
        let mut design = done.design.clone();
        equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
        let full = settle(&design, up, &done.predicted, &opts).unwrap();
        let n = full.equilibrium.stats.iterations;
        assert!(n >= 2, "{n} Newton iterations: nothing to cap");
        let capped = settle_within(&design, up, &done.predicted, &opts, n).unwrap();
        assert_eq!(capped.equilibrium.positions, full.equilibrium.positions);
        assert_eq!(
            (capped.objective, capped.warm_started),
            (full.objective, true)
        );
        let err = settle_within(&design, up, &done.predicted, &opts, n - 1).unwrap_err();
        assert!(
            matches!(err, SettleError::Solve(EvalError::NotConverged { .. })),
            "{err}"
        );
    }

    #[test]
    fn warm_start_of_the_wrong_size_is_refused() {
        let up = Unit::new_normalize(Vector3::z());
        let design = sphere_design();
        let err = settle(&design, up, &[Point3::origin(); 3], &options()).unwrap_err();
        assert!(
            matches!(err, SettleError::WarmStart { found: 3, .. }),
            "{err}"
        );
    }
}
