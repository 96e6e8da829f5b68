//! `formwork plan`: the whole inverse design of one model — intake → working mesh →
//! panels → orientation search (stability map and sampling loop) → optimization →
//! supports (planes, strings, cables, each followed by re-optimization; skipped
//! with `--no-supports`) → seam equalization and one forward solve of the
//! equalized design (warm started from the last equilibrium; the predicted shape,
//! the deviation, the wrinkle figure, the tensions and the report all come from
//! it) — then writing design.json (with the supports), the predicted shape, the
//! patterns, plan.json and the report, all rendered in memory before the first
//! file is written.

mod checks;
mod report;

use super::exit::{Exit, Failure};
use super::intake_args::IntakeArgs;
use super::output::emit;
use super::progress::spinner;
use super::Ctx;
use checks::{closer_start_warning, seams_fallback_warning, walk_back_warning};
use formwork::design::optimize::figures::Deviation;
use formwork::design::optimize::search::search;
use formwork::design::optimize::{forward_method, OptimizeOptions};
use formwork::design::pour::{pour, Pour, PourOptions};
use formwork::design::race::RaceParams;
use formwork::design::robustness::{check, Robustness, RobustnessOptions};
use formwork::design::sampling::SamplingParams;
use formwork::design::settle::{settle, SettleError};
use formwork::design::sphere::to_angles;
use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::export::from_design::{pattern_input, target_mesh};
use formwork::export::plan::{build_plan, PlanBuildError, PlanParams, PlanSource};
use formwork::export::run::{render, write_rendered, ExportInput, ExportParams, Predicted};
use formwork::mesh::TriMesh;
use formwork::panels::equalize::EqualizeReport;
use formwork::panels::{make_panels, vsa::Target, PanelParams};
use formwork::physics::{BendingStiffness, MembraneModel, Model};
use formwork::solve::{Method, NewtonParams, Solver};
use formwork::supports::{place_and_optimize, SupportArgs, SupportError};
use report::{
    metrics, supports_out, worst_spot, write_human, DeviationOut, EqualizationOut, ObjectiveOut,
    OrientationOut, PhysicsOut, Report, Seconds, StabilityOut,
};
use std::path::PathBuf;
use std::time::Instant;

/// Compute panels, hanging orientation and optimized panel shapes for a model, and
/// write design.json, the predicted shape, the cutting patterns, the rig plan
/// (plan.json) and a report.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub intake: IntakeArgs,
    /// Number of panels requested (raised when a panel would not flatten).
    #[arg(long, value_name = "N", default_value_t = 8,
          value_parser = clap::value_parser!(u32).range(1..=500))]
    pub panels: u32,
    /// Output directory; created if missing.
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
    /// Largest acceptable deviation of the predicted shape from the target, m; exit
    /// code 5 when the best design does not meet it.
    #[arg(long, value_name = "M", value_parser = parse_positive)]
    pub max_deviation: Option<f64>,
    /// Local optimizations (orientation starts) at most.
    #[arg(long, value_name = "K", default_value_t = 2,
          value_parser = clap::value_parser!(u32).range(1..=64))]
    pub starts: u32,
    /// Starts beyond `--starts` while every finished start's design lies near
    /// a snap-through (the robustness check flags it and no earlier iterate
    /// passes) or failed: the next orientations by stability, until one passes.
    #[arg(long, value_name = "K", default_value_t = 2,
          value_parser = clap::value_parser!(u32).range(0..=64))]
    pub rescue_starts: u32,
    /// The race among the starts run together: one whose objective after
    /// `--race-after` iterations exceeds this many times the best of its batch
    /// (or of an earlier batch's acceptable starts) stops there; 0 turns the
    /// race off. Dimensionless.
    #[arg(long, value_name = "R", default_value_t = 3.0, value_parser = parse_race_ratio)]
    pub race_ratio: f64,
    /// Accepted iterations before the race compares the starts.
    #[arg(long, value_name = "N", default_value_t = 2,
          value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub race_after: u32,
    /// Accepted optimizer iterations per start at most (the default keeps a
    /// ~3000-vertex plan near a minute on two cores).
    #[arg(long, value_name = "N", default_value_t = 20,
          value_parser = clap::value_parser!(u32).range(0..=10_000))]
    pub iterations: u32,
    /// Membrane law of the forward solves: `tension_field` (the relaxation:
    /// fabric wrinkles instead of carrying compression) or `stvk` (the paper's,
    /// compression projected out of the Newton Hessian). The relaxed energy is
    /// convex in the positions, so a design has one predicted shape, the one
    /// its pour reaches; compressed StVK fabric without bending folds into one
    /// of several equilibria at the mesh's scale, 13–38 mm apart on the test
    /// models at 0.5 m, and the pour ends on another than the optimizer's.
    #[arg(long, value_name = "LAW", default_value = "tension_field", value_parser = parse_membrane)]
    pub membrane: MembraneModel,
    /// Fabric bending in every forward solve: `off`, `on` (the material's plate
    /// stiffness √(D_warp·D_weft), about 2.5e-3 N·m for cotton) or a stiffness
    /// in N·m.
    #[arg(long, value_name = "off|on|N·m", default_value = "off",
          value_parser = BendingStiffness::parse)]
    pub bending: BendingStiffness,
    /// Forward solves per start at most.
    #[arg(long, value_name = "N", default_value_t = 40,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub forward_solves: u32,
    /// Largest panel-triangle aspect ratio (longest edge over the height onto
    /// it, scaled to 1 for an equilateral triangle) an optimizer step may create;
    /// panels it holds back are remeshed. A start already past it may go a
    /// quarter above its worst.
    #[arg(long, value_name = "A", default_value_t = 40.0, value_parser = parse_aspect)]
    pub max_aspect: f64,
    /// Robustness check of the written design: relative plaster density change
    /// tried both ways (0 skips it).
    #[arg(long, value_name = "F", default_value_t = 0.02, value_parser = parse_fraction)]
    pub robustness_density: f64,
    /// Robustness check: fill-level drop as a fraction of the model's height (0
    /// skips it).
    #[arg(long, value_name = "F", default_value_t = 0.01, value_parser = parse_fraction)]
    pub robustness_level: f64,
    /// Pour check of the written design: fill levels, equally spaced from the
    /// container's bottom to the fill level, solved in turn from the target
    /// shape (0 skips it).
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub pour_steps: u32,
    /// Newton iterations each pour level below the full one (a waypoint) may
    /// take, in one stage at its own load, converged once its residual force
    /// (N) is within the bound the full level is held to; one that does not
    /// settle hands on the state its stage reached when that is nearer
    /// equilibrium than its start. 0 solves the waypoints as the full level
    /// (load continuation, the whole Newton budget, the relative residual
    /// against their own small load). Default: 60 under the tension field, 150
    /// under stvk.
    #[arg(long, value_name = "N",
          value_parser = clap::value_parser!(u32).range(0..=10000))]
    pub pour_waypoint_iterations: Option<u32>,
    /// When a start's optimized design lies near a snap-through (the default
    /// robustness check, inside each start), check at most N of its earlier
    /// iterates, newest first, and return the newest that passes; 0 checks the
    /// optimized design alone.
    #[arg(long, value_name = "N", default_value_t = 8,
          value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub walk_back: u32,
    /// Newton iterations each perturbed solve of that check may take (at full
    /// load) before the design counts as near a snap-through; 0 runs the full
    /// solves. The written design's own check always runs them in full.
    #[arg(long, value_name = "N",
          default_value_t = formwork::design::optimize::SCREEN_ITERATIONS as u32,
          value_parser = clap::value_parser!(u32).range(0..=10000))]
    pub walk_back_iterations: u32,
    #[command(flatten)]
    pub supports: SupportArgs,
}

fn parse_fraction(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if (0.0..0.5).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be a fraction in [0, 0.5), got {v}"))
    }
}

fn parse_membrane(s: &str) -> Result<MembraneModel, String> {
    [MembraneModel::StVK, MembraneModel::TensionField]
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("expected stvk or tension_field, got {s:?}"))
}

fn parse_aspect(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v >= 1.0 {
        Ok(v)
    } else {
        Err(format!("must be an aspect ratio of at least 1, got {v}"))
    }
}

fn parse_race_ratio(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v == 0.0 || (v.is_finite() && v >= 1.0) {
        Ok(v)
    } else {
        Err(format!("must be 0 (off) or a ratio of at least 1, got {v}"))
    }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a positive length in metres, got {v}"))
    }
}

/// The rig plan of the finished design at its full-fill equilibrium `full` (m), with
/// each string's tension at ten fill levels by partial-fill forward solves.
fn rig_plan(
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

/// Run `plan`: every stage and every output in memory first, then all files
/// written together (checked first, each atomically), so a failure of any stage
/// leaves no new file behind.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let t_all = Instant::now();
    let t = Instant::now();
    let loaded = args.intake.load()?;
    let load_s = t.elapsed().as_secs_f64();

    // The working mesh: the intake mesh remeshed to --resolution/--edge (about 3000
    // vertices by default), so coarse CAD exports get usable triangles.
    let t = Instant::now();
    let working = args.intake.working(&loaded)?.mesh;
    let working_s = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let spin = spinner("panels");
    let mut pp = PanelParams::default();
    pp.vsa.target = Target::Count(args.panels as usize);
    let (design, _report) =
        make_panels(&working, &pp).map_err(|e| Failure::new(Exit::Invalid, &loaded.file, e))?;
    spin.finish_and_clear();
    let panels_s = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let spin = spinner("stability map");
    let mut options = OptimizeOptions {
        max_iterations: args.iterations as usize,
        max_forward_solves: args.forward_solves as usize,
        max_aspect: args.max_aspect,
        walk_back: args.walk_back as usize,
        target_max_rel: Some(
            args.max_deviation
                .map_or(0.015, |m| (m / working.diag()).min(0.015)),
        ),
        ..OptimizeOptions::compensated()
    };
    options.physical.membrane = args.membrane;
    forward_method(&mut options.newton, args.membrane);
    options.physical.bending = args.bending;
    if let Some(r) = options.robustness.as_mut() {
        r.iteration_cap =
            (args.walk_back_iterations > 0).then_some(args.walk_back_iterations as usize);
    }
    // With supports the written design is the supports' re-optimization of
    // the optimizer's result, equalized: the walk-back's candidates are never
    // written equalized as they are, so they are checked as optimized.
    if !args.supports.no_supports {
        options.equalize = None;
    }
    let map_params = MapParams {
        epsilon_rel: options.physical.epsilon_rel,
        ..MapParams::default()
    };
    let sewn = target_mesh(&design);
    let map = StabilityMap::compute(&sewn, &map_params)
        .map_err(|e| Failure::new(Exit::Invalid, &loaded.file, e))?;
    spin.finish_and_clear();
    let orientation_s = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let spin = spinner("optimizing panels and orientation");
    let sampling = SamplingParams {
        max_runs: args.starts as usize,
        rescue_runs: args.rescue_starts as usize,
        race: RaceParams {
            after: args.race_after as usize,
            ratio: if args.race_ratio == 0.0 {
                f64::INFINITY
            } else {
                args.race_ratio
            },
        },
        ..SamplingParams::default()
    };
    let found = search(&design, &map, &sampling, &options)
        .map_err(|e| Failure::new(Exit::NotConverged, &loaded.file, e))?;
    spin.finish_and_clear();
    let optimization_s = t.elapsed().as_secs_f64();

    let best = &found.best;
    let up = best.params.up;

    let t = Instant::now();
    let supported = if args.supports.no_supports {
        None
    } else {
        let spin = spinner("placing supports");
        let s = place_and_optimize(
            &best.design,
            up,
            Some(&best.predicted),
            &options,
            &args.supports.options(),
        )
        .map_err(|e| support_failure(&loaded.file, e))?;
        spin.finish_and_clear();
        Some(s)
    };
    let supports_s = t.elapsed().as_secs_f64();

    // Seams are equalized on the design that is written, after the supports'
    // re-optimization has moved its panels for the last time; the equalized
    // design is solved again (from the last equilibrium), and that solve is what
    // every later figure and file describes.
    let t = Instant::now();
    let spin = spinner("equalizing seams");
    let (last_design, last_predicted) = match &supported {
        Some(s) => (&s.design, &s.placement.supported.equilibrium.positions),
        None => (&best.design, &best.predicted),
    };
    let mut design = last_design.clone();
    // The walk-back's fallback (its design passes the robustness check only
    // with the seams as optimized) holds for the design it checked: the one
    // written without supports.
    let seams_fallback = supported.is_none() && best.walk_back.seams_fallback;
    let equalization = if seams_fallback {
        seams_as_optimized(&design)?
    } else {
        super::panels::equalize(&mut design)?
    };
    let settled = settle(&design, up, last_predicted, &options).map_err(|e| {
        let exit = match e {
            SettleError::Solve(_) => Exit::NotConverged,
            SettleError::Design(_) | SettleError::WarmStart { .. } => Exit::Io,
        };
        Failure::new(exit, "predicted shape", e)
    })?;
    spin.finish_and_clear();
    let equalization_s = t.elapsed().as_secs_f64();
    let predicted = &settled.equilibrium.positions;

    // The written design against a slightly different plaster density or fill
    // level (three warm solves from its equilibrium), and filled level by level
    // as the cast will be (whether it ends on the predicted equilibrium): two
    // independent checks, run side by side.
    let spin = spinner("robustness and pour checks");
    let (robustness, pour) = rayon::join(
        || {
            let t = Instant::now();
            robustness_check(args, &settled, &options).map(|r| (r, t.elapsed().as_secs_f64()))
        },
        || {
            let t = Instant::now();
            pour_check(args, &design, &settled, &options).map(|p| (p, t.elapsed().as_secs_f64()))
        },
    );
    let ((robustness, robustness_s), (pour, pour_s)) = (robustness?, pour?);
    spin.finish_and_clear();
    let sewn_bvh = formwork::mesh::Bvh::new(&sewn);
    let before_equalization = Deviation::measure(&sewn, &sewn_bvh, last_predicted);
    let final_deviation = settled.deviation;

    let stability = StabilityOut::new(&found.stability, &map);
    let mut warnings = Vec::new();
    if !map.stable() {
        warnings.push(format!(
            "no stable orientation passes the compactness filter: the centre of mass hangs outside the suspension polygon of every orientation whose suspension region has compactness ≤ {:.2}; supports are needed",
            stability.max_compactness
        ));
    }
    warnings.extend(stability.filtered_warning());
    warnings.extend(walk_back_warning(&best.walk_back, &best.deviation));
    if seams_fallback {
        warnings.push(seams_fallback_warning(
            &best.walk_back,
            equalization.mismatch_after_m,
        ));
    }
    warnings.extend(closer_start_warning(&found.runs));
    if final_deviation.max_rel_diag > 0.015 || final_deviation.mean_rel_diag > 0.003 {
        let remedy = if supported.is_some() {
            "more supports or a finer panel set are needed"
        } else {
            "supports are needed"
        };
        warnings.push(format!(
            "the {} shape misses the target by up to {:.1} mm ({:.2} % of the diagonal, mean {:.2} %): {}; {remedy}",
            if supported.is_some() { "supported" } else { "optimized" },
            final_deviation.max_m * 1e3,
            100.0 * final_deviation.max_rel_diag,
            100.0 * final_deviation.mean_rel_diag,
            worst_spot(&sewn, predicted, &[up.x, up.y, up.z])
        ));
    }
    warnings.extend(robustness.warnings());
    warnings.extend(pour.as_ref().and_then(|p| p.warning(&final_deviation)));
    for w in &warnings {
        tracing::warn!("{w}");
    }

    let (theta, phi) = to_angles(&up);
    let mut report = Report {
        file: loaded.file.clone(),
        vertices: working.positions.len(),
        faces: working.faces.len(),
        diag_m: working.diag(),
        panels: design.panels.len(),
        orientation: OrientationOut {
            up: [up.x, up.y, up.z],
            polar_rad: theta,
            azimuth_rad: phi,
            polar_deg: theta.to_degrees(),
            azimuth_deg: phi.to_degrees(),
        },
        stability,
        physics: PhysicsOut::new(&options.physical),
        objective: ObjectiveOut {
            initial: best.initial_objective,
            final_: best.final_objective,
            initial_terms: best.initial_terms.into(),
            final_terms: best.final_terms.into(),
            written: settled.objective,
            written_terms: settled.terms.into(),
        },
        deviation: DeviationOut {
            naive: best.naive_deviation,
            compensated: best.compensated_deviation,
            optimized: best.deviation,
            before_equalization,
            final_: final_deviation,
        },
        seam_mismatch_max_m: equalization.mismatch_after_m,
        equalization: EqualizationOut {
            report: equalization,
            fallback: seams_fallback,
            warm_started: settled.warm_started,
            shape_moved_m: settled.moved_m,
            newton_iterations: settled.equilibrium.stats.iterations,
        },
        wrinkle_area_fraction: settled.wrinkles.area_fraction,
        wrinkle_area_fraction_optimized: best.wrinkle_area_fraction,
        iterations: best.iterations,
        forward_solves: best.forward_solves,
        stop: best.stop,
        remeshes: best.remeshes.len(),
        remeshes_kept: best.remeshes.iter().filter(|r| r.kept).count(),
        orientation_holds: best.orientation_holds,
        compensation: best.compensation.clone(),
        walk_back: best.walk_back.clone(),
        runs: found.runs.clone(),
        supports: supported
            .as_ref()
            .map(|s| supports_out(s, &settled, &sewn, &sewn_bvh)),
        robustness,
        pour,
        warnings,
        files: Vec::new(),
        seconds: Seconds {
            load: load_s,
            working_mesh: working_s,
            panels: panels_s,
            orientation: orientation_s,
            optimization: optimization_s,
            supports: supports_s,
            equalization: equalization_s,
            robustness: robustness_s,
            pour: pour_s,
            outputs: 0.0,
            write: 0.0,
            total: 0.0,
        },
    };

    let t = Instant::now();
    let spin = spinner("rendering outputs");
    let name = loaded
        .file
        .rsplit('/')
        .next()
        .unwrap_or("model")
        .to_string();
    let rig_plan = rig_plan(&name, args, &design, &settled.model, predicted, &options)?;
    // The written design's own faces: an optimizer remesh gives it more than the
    // target has.
    let predicted_mesh = TriMesh {
        positions: predicted.clone(),
        faces: design.mesh.faces.clone(),
    };
    let stretches = settled.model.principal_stretches(predicted);
    let input = pattern_input(&design).map_err(|e| Failure::new(Exit::Io, "patterns", e))?;
    let metrics = metrics(&report);
    let mut rendered = render(
        &ExportInput {
            name: &name,
            pattern: &input,
            target: &sewn,
            predicted: Some(Predicted {
                mesh: &predicted_mesh,
                stretches: &stretches,
            }),
            stability: &[],
            up: Some([up.x, up.y, up.z]),
            metrics: &metrics,
            plan: Some(&rig_plan),
        },
        &ExportParams::default(),
    )
    .map_err(|e| Failure::new(Exit::Io, "export", e))?;
    rendered
        .files
        .insert(0, ("design.json", design.to_json().into_bytes()));
    spin.finish_and_clear();
    report.seconds.outputs = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let spin = spinner("writing");
    let summary =
        write_rendered(&args.out, rendered).map_err(|e| Failure::new(Exit::Io, "writing", e))?;
    spin.finish_and_clear();
    report.seconds.write = t.elapsed().as_secs_f64();
    report.seconds.total = t_all.elapsed().as_secs_f64();
    report.files = summary
        .files
        .iter()
        .map(|p| p.display().to_string())
        .collect();

    emit(ctx, &report, |w| write_human(w, &report))?;
    match args.max_deviation {
        Some(m) if final_deviation.max_m > m => Err(Failure::new(
            Exit::BoundNotMet,
            "deviation",
            format!(
                "the best design deviates up to {:.2} mm, more than --max-deviation {:.2} mm (design written to {})",
                final_deviation.max_m * 1e3,
                m * 1e3,
                args.out.display()
            ),
        )),
        _ => Ok(()),
    }
}

/// The seams of `design` measured and left as they are: what equalization
/// would have started from, with nothing moved.
fn seams_as_optimized(design: &formwork::model::Design) -> Result<EqualizeReport, Failure> {
    let r = super::panels::equalize(&mut design.clone())?;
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
fn robustness_check(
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
fn pour_check(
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

/// A placement failure: a support option out of range is a usage error, a
/// target that is not a closed manifold invalid input, the rest a solver failure.
fn support_failure(file: &str, e: SupportError) -> Failure {
    let exit = match e {
        SupportError::Option { .. } => Exit::Usage,
        SupportError::TargetMismatch { .. } | SupportError::Mesh(_) => Exit::Invalid,
        SupportError::Physics(_) | SupportError::Solve(_) | SupportError::Optimize(_) => {
            Exit::NotConverged
        }
    };
    Failure::new(exit, format!("supports for {file}"), e)
}
