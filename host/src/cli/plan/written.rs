//! The stages `formwork plan` runs on the design it writes, after the seams are
//! equalized: the seams measured as optimized (the fallback), the robustness and
//! pour checks, and the rig plan.

use super::Args;
use crate::cli::exit::{Exit, Failure};
use formwork::design::optimize::OptimizeOptions;
use formwork::design::pour::{pour, Pour, PourOptions};
use formwork::design::robustness::{check, Robustness, RobustnessOptions};
use formwork::export::plan::{build_plan, PlanBuildError, PlanParams, PlanSource};
use formwork::panels::equalize::EqualizeReport;
use formwork::physics::Model;
use formwork::solve::{Method, NewtonParams, Solver};

/// The rig plan of the finished design at its full-fill equilibrium `full` (m), with
/// each string's tension at ten fill levels by partial-fill forward solves.
pub(super) fn rig_plan(
    name: &str,
    args: &Args,
    design: &formwork::model::Design,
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
        &PlanParams::default(),
    )
    .map_err(|e| match e {
        PlanBuildError::Solve { .. } => failure(&e),
        other => Failure::new(Exit::Io, "rig plan", other),
    })
}

/// The seams of `design` measured and left as they are: what equalization
/// would have started from, with nothing moved.
pub(super) fn seams_as_optimized(
    design: &formwork::model::Design,
) -> Result<EqualizeReport, Failure> {
    let r = crate::cli::panels::equalize(&mut design.clone())?;
    Ok(EqualizeReport {
        iterations: 0,
        mismatch_after_m: r.mismatch_before_m,
        max_move_m: 0.0,
        rms_move_m: 0.0,
        ..r
    })
}

/// The robustness check of the written design ([`formwork::design::robustness`]);
/// a perturbed solve that fails is reported in its case, not raised.
pub(super) fn robustness_check(
    args: &Args,
    settled: &formwork::design::settle::Settled,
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
pub(super) fn pour_check(
    args: &Args,
    design: &formwork::model::Design,
    settled: &formwork::design::settle::Settled,
    options: &OptimizeOptions,
) -> Result<Option<Pour>, Failure> {
    if args.pour_steps == 0 {
        return Ok(None);
    }
    let failure = |e: &dyn std::fmt::Display| Failure::new(Exit::Io, "pour check", e);
    let target = formwork::export::from_design::target_mesh(design);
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
