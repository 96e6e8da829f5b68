//! The stages `formwork plan` runs on the design it writes: seam equalization
//! (or the seams measured as optimized: the walk-back's fallback, or where
//! equalization fails) and the solve of the
//! equalized design, the robustness and pour checks, and the rig plan.

use super::stages::written_statics;
use super::stages::Designed;
use super::Args;
use crate::cli::exit::{Exit, Failure};
use crate::cli::progress::spinner;
use formwork::design::optimize::OptimizeOptions;
use formwork::design::pour::{pour, Pour, PourOptions};
use formwork::design::robustness::{check, Robustness, RobustnessOptions};
use formwork::design::settle::{settle, SettleError, Settled};
use formwork::export::plan::{build_plan, PlanBuildError, PlanParams, PlanSource};
use formwork::mesh::TriMesh;
use formwork::model::Design;
use formwork::panels::equalize::{equalize_seams, measure_seams, EqualizeParams, EqualizeReport};
use formwork::panels::fair::{fairness_error, FairReport};
use formwork::physics::Model;
use formwork::physics::StaticsFigures;
use formwork::solve::{Method, NewtonParams, Solver};
use std::time::Instant;

/// The design as written and its equilibrium: what every figure and file after
/// equalization describes.
pub(super) struct Written {
    /// The last design before equalization with its seams equalized (or, with
    /// `seams_fallback`, as optimized).
    pub design: Design,
    /// The written design's seam fairness before equalization (measured:
    /// nothing is moved by fairing here).
    pub fairing: FairReport,
    /// What equalization did (nothing moved with `seams_fallback`).
    pub equalization: EqualizeReport,
    /// Whether the seams were left as optimized
    /// ([`formwork::design::optimize::robust::WalkBack::seams_fallback`]).
    pub seams_fallback: bool,
    /// Why equalization could not run, if it could not: the seams are then
    /// written as optimized too.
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
) -> Result<Written, Failure> {
    let spin = spinner("equalizing seams");
    let (last_design, last_predicted) = designed.last();
    let best = &designed.found.best;
    let mut design = last_design.clone();
    // The walk-back's fallback (its design passes the robustness check only
    // with the seams as optimized) holds for the design it checked: the one
    // written without supports.
    let seams_fallback = designed.supported.is_none() && best.walk_back.seams_fallback;
    // Fairing moves sew-line vertices after the last optimization, and nothing
    // re-optimizes after it: on curved models its moves changed the predicted
    // shape by more than the deviation the optimizer had reached, so the
    // written design's seams are measured, not faired.
    let error = fairness_error(&design);
    let fairing = FairReport {
        max_error_before_m: error,
        max_error_after_m: error,
        ..FairReport::default()
    };
    let (equalization, equalize_failed) = if seams_fallback {
        (measure_seams(&design), None)
    } else {
        equalize_or_keep(&mut design)
    };
    let settled = settle(&design, best.params.up, last_predicted, options).map_err(|e| {
        let exit = match e {
            SettleError::Solve(_) => Exit::NotConverged,
            SettleError::Design(_) | SettleError::WarmStart { .. } => Exit::Io,
        };
        Failure::new(exit, "predicted shape", e)
    })?;
    spin.finish_and_clear();
    Ok(Written {
        design,
        fairing,
        equalization,
        seams_fallback,
        equalize_failed,
        settled,
    })
}

/// The robustness and pour checks of the written design and the wall time of
/// each, s.
pub(super) struct Checks {
    pub robustness: Robustness,
    /// None with `--pour-steps 0`.
    pub pour: Option<Pour>,
    pub robustness_s: f64,
    pub pour_s: f64,
    /// The statics of the written target at its orientation and fill head.
    pub statics: StaticsFigures,
    pub statics_s: f64,
}

/// The written design against a slightly different plaster density or fill
/// level (three warm solves from its equilibrium), and filled level by level as
/// the cast will be (whether it ends on the predicted equilibrium): two
/// independent checks, run side by side; then the statics of the `working` mesh
/// (the target the panels were cut from, as `formwork statics` reads it) at the
/// design's orientation and fill head.
pub(super) fn check_written(
    args: &Args,
    working: &TriMesh,
    designed: &Designed,
    written: &Written,
    options: &OptimizeOptions,
) -> Result<Checks, Failure> {
    let spin = spinner("robustness and pour checks");
    let (robustness, pour) = rayon::join(
        || {
            let t = Instant::now();
            robustness_check(args, &written.settled, options)
                .map(|r| (r, t.elapsed().as_secs_f64()))
        },
        || {
            let t = Instant::now();
            pour_check(args, &written.design, &written.settled, options)
                .map(|p| (p, t.elapsed().as_secs_f64()))
        },
    );
    let ((robustness, robustness_s), (pour, pour_s)) = (robustness?, pour?);
    spin.finish_and_clear();
    let t = Instant::now();
    let up = designed.found.best.params.up;
    let statics = written_statics(working, &[up.x, up.y, up.z], options, "statics")?;
    Ok(Checks {
        robustness,
        pour,
        robustness_s,
        pour_s,
        statics,
        statics_s: t.elapsed().as_secs_f64(),
    })
}

/// The rig plan of the finished design at its full-fill equilibrium `full` (m), with
/// each string's tension at ten fill levels by partial-fill forward solves.
pub(super) fn rig_plan(
    name: &str,
    args: &Args,
    design: &Design,
    model: &Model,
    full: &[nalgebra::Point3<f64>],
    options: &OptimizeOptions,
) -> Result<formwork::rig::plan::RigPlan, Failure> {
    let failure = |e: &dyn std::fmt::Display| Failure::new(Exit::NotConverged, "rig plan", e);
    let mut solver = Solver::new(model).map_err(|e| failure(&e))?;
    let source = PlanSource {
        name,
        source_units: args.intake.units.symbol(),
        design,
        model,
        full,
    };
    build_plan(
        &source,
        &mut solver,
        &options.newton,
        &PlanParams {
            pour_rate_m3_s: args.pour_rate_l_min * 1e-3 / 60.0,
            ..PlanParams::default()
        },
    )
    .map_err(|e| match e {
        PlanBuildError::Solve { .. } => failure(&e),
        other => Failure::new(Exit::Io, "rig plan", other),
    })
}

/// The seams of `design` equalized, or, when equalization cannot (a triangle
/// beside a seam would collapse or flip, dependent seams, no convergence; the
/// design is then left as it is), kept as optimized: still a pattern that
/// sews, its seam sides off by the mismatch the report gives. Returns the
/// report and why equalization failed.
fn equalize_or_keep(design: &mut Design) -> (EqualizeReport, Option<String>) {
    match equalize_seams(design, &EqualizeParams::default()) {
        Ok(r) => (r, None),
        Err(e) => (measure_seams(design), Some(e.to_string())),
    }
}

/// The robustness check of the written design ([`formwork::design::robustness`]);
/// a perturbed solve that fails is reported in its case, not raised.
fn robustness_check(
    args: &Args,
    settled: &Settled,
    options: &OptimizeOptions,
) -> Result<Robustness, Failure> {
    let failure = |e: &dyn std::fmt::Display| Failure::new(Exit::Io, "robustness check", e);
    let mut solver = Solver::new(&settled.model).map_err(|e| failure(&e))?;
    let o = RobustnessOptions {
        density_rel: args.robustness_density,
        level_rel: args.robustness_level,
        ..RobustnessOptions::default()
    };
    check(
        &settled.model,
        &settled.equilibrium,
        &mut solver,
        &options.newton,
        &o,
    )
    .map_err(|e| failure(&e))
}

/// The pour check of the written design ([`formwork::design::pour`]), from the
/// target shape of its sewn mesh; None with `--pour-steps 0`. A level that does
/// not converge is reported in the result, not raised.
fn pour_check(
    args: &Args,
    design: &Design,
    settled: &Settled,
    options: &OptimizeOptions,
) -> Result<Option<Pour>, Failure> {
    if args.pour_steps == 0 {
        return Ok(None);
    }
    let failure = |e: &dyn std::fmt::Display| Failure::new(Exit::Io, "pour check", e);
    let target = design.mesh.to_trimesh();
    let mut solver = Solver::new(&settled.model).map_err(|e| failure(&e))?;
    let defaults = PourOptions::for_law(args.membrane);
    let o = PourOptions {
        steps: args.pour_steps as usize,
        waypoint_iterations: match args.pour_waypoint_iterations {
            Some(0) => None,
            Some(n) => Some(n as usize),
            None => defaults.waypoint_iterations,
        },
        ..defaults
    };
    // The pour fills slack fabric from the target shape: cold solves, where
    // the line search takes fewer iterations than the trust region of the
    // optimizer's warm ones (plan on G, 4 levels: 257 against 626).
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
    .map_err(|e| failure(&e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork::mesh::primitives::icosphere;
    use formwork::panels::{make_panels, vsa::Target, PanelParams};

    /// A seam side with a zero-length edge cannot be equalized (its direction
    /// is undefined): the design is kept as it is, with its mismatch and the
    /// reason, instead of failing the plan.
    #[test]
    fn seams_that_cannot_be_equalized_are_kept_as_optimized() {
        let mut params = PanelParams::default();
        params.vsa.target = Target::Count(4);
        let (mut design, _) = make_panels(&icosphere(0.1, 2), &params).unwrap();
        let (r, failed) = equalize_or_keep(&mut design.clone());
        assert!(
            failed.is_none() && r.mismatch_after_m <= 1e-7,
            "{r:?} {failed:?}"
        );
        let seam = &design.seams[0];
        let (p, a, b) = (seam.panels[0], seam.sides[0][0], seam.sides[0][1]);
        design.panels[p].vertices_2d[b] = design.panels[p].vertices_2d[a];
        let before = design.clone();
        let (r, failed) = equalize_or_keep(&mut design);
        let why = failed.expect("equalization fails on a zero-length seam edge");
        assert!(why.contains("zero-length edge"), "{why}");
        assert_eq!(design, before, "nothing moved");
        assert_eq!((r.iterations, r.max_move_m), (0, 0.0));
        assert_eq!(r.mismatch_after_m, measure_seams(&before).mismatch_before_m);
        assert!(r.mismatch_after_m > 0.0);
    }
}
