//! The stages of a plan on the design it writes: its seams equalized (or
//! measured as optimized: the walk-back's fallback, or where equalization
//! fails) and the equalized design solved ([`crate::design::optimize::written`]), the
//! robustness and pour checks, and the rig plan.

use super::error::PlanError;
use super::options::{PlanOptions, Waypoints};
use super::progress::{in_stage, Progress, Stage};
use super::stages::written_statics;
use super::stages::Designed;
use crate::design::optimize::settle::Settled;
use crate::design::optimize::written::{
    equalize_and_settle as make_written, WrittenError, WrittenSeams,
};
use crate::design::optimize::OptimizeOptions;
use crate::design::pour::{pour, Pour, PourOptions};
use crate::design::robustness::{check, Robustness, RobustnessOptions};
use crate::export::plan::{build_plan, PlanParams, PlanSource};
use crate::mesh::TriMesh;
use crate::model::Design;
use crate::panels::equalize::{EqualizeParams, EqualizeReport};
use crate::panels::fair::{fairness_error, FairReport};
use crate::physics::Model;
use crate::physics::StaticsFigures;
use crate::solve::{Method, NewtonParams, Solver};
use nalgebra::{Point3, Unit, Vector3};
use std::time::Instant;

/// The design as written and its equilibrium: what every figure and file after
/// equalization describes.
pub struct Written {
    /// The last design before equalization with its seams equalized (or, with
    /// `seams_fallback`, as optimized).
    pub design: Design,
    /// The written design's seam fairness before equalization (measured:
    /// nothing is moved by fairing here).
    pub fairing: FairReport,
    /// What equalization did (nothing moved with `seams_fallback`).
    pub equalization: EqualizeReport,
    /// Whether the seams were left as optimized
    /// ([`crate::design::optimize::robust::WalkBack::seams_fallback`]).
    pub seams_fallback: bool,
    /// Why equalization could not run, if it could not: the seams are then
    /// written as optimized too (still a pattern that sews, its seam sides off
    /// by the mismatch the report gives).
    pub equalize_failed: Option<String>,
    /// Its full-fill equilibrium, warm started from the last one.
    pub settled: Settled,
}

/// Seams equalized on the design that is written, after the supports'
/// re-optimization has moved its panels for the last time, and the equalized
/// design solved again from the last equilibrium: that solve is what every
/// later figure and file describes.
pub(super) fn equalize_and_settle(
    designed: &Designed,
    options: &OptimizeOptions,
    progress: &dyn Progress,
) -> Result<Written, PlanError> {
    let (last_design, last_predicted) = designed.last();
    let best = &designed.found.best;
    // The walk-back's fallback (its design passes the robustness check only
    // with the seams as optimized) holds for the design it checked: the one
    // written without supports.
    let seams_fallback = designed.supported.is_none() && best.walk_back.seams_fallback;
    write(
        last_design,
        last_predicted,
        best.params.up,
        seams_fallback,
        options,
        progress,
    )
}

/// [`equalize_and_settle`] of `last_design` at its equilibrium `last_predicted`
/// (m) hung along `up`, its seams left as optimized with `seams_fallback`.
pub(super) fn write(
    last_design: &Design,
    last_predicted: &[Point3<f64>],
    up: Unit<Vector3<f64>>,
    seams_fallback: bool,
    options: &OptimizeOptions,
    progress: &dyn Progress,
) -> Result<Written, PlanError> {
    in_stage(progress, Stage::Equalization, || {
        // Fairing moves sew-line vertices after the last optimization, and nothing
        // re-optimizes after it: on curved models its moves changed the predicted
        // shape by more than the deviation the optimizer had reached, so the
        // written design's seams are measured, not faired.
        let error = fairness_error(last_design);
        let fairing = FairReport {
            max_error_before_m: error,
            max_error_after_m: error,
            ..FairReport::default()
        };
        let params = EqualizeParams::default();
        let seams = if seams_fallback {
            WrittenSeams::AsOptimized
        } else {
            WrittenSeams::Equalized(&params)
        };
        let make = |seams| {
            make_written(
                last_design.clone(),
                seams,
                up,
                last_predicted,
                options,
                None,
            )
        };
        // When equalization cannot (a triangle beside a seam would collapse or
        // flip, a panel outline would cross itself, dependent seams, no
        // convergence; the design is then left as it is), the seams are kept as
        // optimized.
        let (written, equalize_failed) = match make(seams) {
            Err(WrittenError::Equalize(e)) => {
                (make(WrittenSeams::AsOptimized), Some(e.to_string()))
            }
            other => (other, None),
        };
        let written = written.map_err(PlanError::Written)?;
        Ok(Written {
            design: written.design,
            fairing,
            equalization: written.equalization,
            seams_fallback,
            equalize_failed,
            settled: written.settled,
        })
    })
}

/// The robustness and pour checks of the written design and the wall time of
/// each, s.
pub(super) struct Checks {
    /// The robustness check.
    pub robustness: Robustness,
    /// The pour check; None with `pour_steps` 0.
    pub pour: Option<Pour>,
    /// Its wall time, s.
    pub robustness_s: f64,
    /// Its wall time, s.
    pub pour_s: f64,
    /// The statics of the written target at its orientation and fill head.
    pub statics: StaticsFigures,
    /// Per vertex of the sewn target its unbalanced load (the working mesh's,
    /// interpolated onto a re-cut target's own vertices), Pa.
    pub statics_map: Vec<f64>,
    /// Its wall time, s.
    pub statics_s: f64,
}

/// The written design against a slightly different plaster density or fill
/// level (three warm solves from its equilibrium), and filled level by level as
/// the cast will be (whether it ends on the predicted equilibrium): two
/// independent checks, run side by side; then the statics of the `working` mesh
/// (the target the panels were cut from, as `formwork statics` reads it) at the
/// design's orientation and fill head.
pub(super) fn check_written(
    plan: &PlanOptions,
    working: &TriMesh,
    designed: &Designed,
    written: &Written,
    options: &OptimizeOptions,
    progress: &dyn Progress,
) -> Result<Checks, PlanError> {
    let (robustness, pour) = in_stage(progress, Stage::Checks, || {
        rayon::join(
            || {
                let t = Instant::now();
                robustness_check(plan, &written.settled, options)
                    .map(|r| (r, t.elapsed().as_secs_f64()))
            },
            || {
                let t = Instant::now();
                pour_check(plan, &written.design, &written.settled, options)
                    .map(|p| (p, t.elapsed().as_secs_f64()))
            },
        )
    });
    let ((robustness, robustness_s), (pour, pour_s)) = (robustness?, pour?);
    let t = Instant::now();
    let up = designed.found.best.params.up;
    let (statics, statics_map) = written_statics(working, &[up.x, up.y, up.z], options, progress)?;
    // A re-cut target has the working mesh's vertices and then its own.
    let statics_map = crate::panels::recut::carry_values(working, &designed.sewn, &statics_map);
    Ok(Checks {
        robustness,
        pour,
        robustness_s,
        pour_s,
        statics,
        statics_map,
        statics_s: t.elapsed().as_secs_f64(),
    })
}

/// The rig plan of the finished design at its full-fill equilibrium `full` (m), with
/// each string's tension at ten fill levels by partial-fill forward solves.
pub(super) fn rig_plan(
    name: &str,
    plan: &PlanOptions,
    design: &Design,
    model: &Model,
    full: &[nalgebra::Point3<f64>],
    options: &OptimizeOptions,
) -> Result<crate::rig::plan::RigPlan, PlanError> {
    let mut solver = Solver::new(model).map_err(PlanError::RigPlanSolver)?;
    let source = PlanSource {
        name,
        source_units: plan.source_units.symbol(),
        design,
        model,
        full,
    };
    build_plan(
        &source,
        &mut solver,
        &options.newton,
        &PlanParams {
            pour_rate_m3_s: plan.pour_rate_m3_s,
            ..PlanParams::default()
        },
    )
    .map_err(PlanError::RigPlan)
}

/// The robustness check of the written design ([`crate::design::robustness`]);
/// a perturbed solve that fails is reported in its case, not raised.
fn robustness_check(
    plan: &PlanOptions,
    settled: &Settled,
    options: &OptimizeOptions,
) -> Result<Robustness, PlanError> {
    let mut solver = Solver::new(&settled.model).map_err(PlanError::RobustnessSolver)?;
    let o = RobustnessOptions {
        density_rel: plan.robustness_density,
        level_rel: plan.robustness_level,
        ..RobustnessOptions::default()
    };
    check(
        &settled.model,
        &settled.equilibrium,
        &mut solver,
        &options.newton,
        &o,
    )
    .map_err(PlanError::Robustness)
}

/// The pour check of the written design ([`crate::design::pour`]), from the
/// target shape of its sewn mesh; None with `pour_steps` 0. A level that does
/// not converge is reported in the result, not raised.
fn pour_check(
    plan: &PlanOptions,
    design: &Design,
    settled: &Settled,
    options: &OptimizeOptions,
) -> Result<Option<Pour>, PlanError> {
    if plan.pour_steps == 0 {
        return Ok(None);
    }
    let target = design.mesh.to_trimesh();
    let mut solver = Solver::new(&settled.model).map_err(PlanError::PourSolver)?;
    let defaults = PourOptions::for_law(plan.membrane);
    let o = PourOptions {
        steps: plan.pour_steps,
        waypoint_iterations: match plan.pour_waypoints {
            Waypoints::Full => None,
            Waypoints::Capped(n) => Some(n),
            Waypoints::LawDefault => defaults.waypoint_iterations,
        },
        ..defaults
    };
    // The pour fills slack fabric from the target shape: cold solves, where
    // the line search takes fewer iterations than the trust region of the
    // optimizer's warm ones.
    let newton = NewtonParams {
        method: Method::LineSearch,
        ..options.newton.clone()
    };
    pour(
        &settled.model,
        &settled.equilibrium.positions,
        &target.positions,
        &target,
        &mut solver,
        &newton,
        &o,
    )
    .map(Some)
    .map_err(PlanError::Pour)
}
