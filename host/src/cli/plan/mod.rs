//! `formwork plan`: the whole inverse design of one model — intake → working mesh →
//! panels → orientation search (stability map and sampling loop) → optimization →
//! supports (planes, strings, cables, each followed by re-optimization; skipped
//! with `--no-supports`) → seam equalization and one forward solve of the
//! equalized design (warm started from the last equilibrium; the predicted shape,
//! the deviation, the wrinkle figure, the tensions and the report all come from
//! it) — then writing design.json (with the supports), the predicted shape, the
//! patterns, plan.json and the report, all rendered in memory before the first
//! file is written.

mod args;
mod checks;
mod report;
mod written;

pub use args::Args;

use super::exit::{Exit, Failure};
use super::output::emit;
use super::progress::spinner;
use super::Ctx;
use checks::{closer_start_warning, seams_fallback_warning, walk_back_warning};
use formwork::design::optimize::figures::Deviation;
use formwork::design::optimize::search::search;
use formwork::design::optimize::{forward_method, OptimizeOptions};
use formwork::design::race::RaceParams;
use formwork::design::sampling::SamplingParams;
use formwork::design::settle::{settle, SettleError};
use formwork::design::sphere::to_angles;
use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::export::from_design::{pattern_input, target_mesh};
use formwork::export::run::{render, write_rendered, ExportInput, ExportParams, Predicted};
use formwork::mesh::TriMesh;
use formwork::panels::{make_panels, vsa::Target, PanelParams};
use formwork::supports::{place_and_optimize, SupportError};
use report::{
    metrics, supports_out, worst_spot, write_human, DeviationOut, EqualizationOut, ObjectiveOut,
    OrientationOut, PhysicsOut, Report, Seconds, StabilityOut,
};
use std::time::Instant;
use written::{pour_check, rig_plan, robustness_check, seams_as_optimized};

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
