//! `formwork plan`: the whole inverse design of one model — intake → working mesh →
//! panels → orientation search (stability map and sampling loop) → optimization →
//! supports (planes, strings, cables, each followed by re-optimization; skipped
//! with `--no-supports`) → seam equalization — writing design.json (with the
//! supports), the predicted shape, the patterns, plan.json and the report.

use super::exit::{Exit, Failure};
use super::intake_args::IntakeArgs;
use super::output::emit;
use super::progress::spinner;
use super::Ctx;
use formwork::design::optimize::figures::Deviation;
use formwork::design::optimize::search::{search, RunSummary};
use formwork::design::optimize::OptimizeOptions;
use formwork::design::sampling::SamplingParams;
use formwork::design::sphere::to_angles;
use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::export::from_design::{pattern_input, target_mesh};
use formwork::export::plan::{build_plan, PlanBuildError, PlanParams, PlanSource};
use formwork::export::report::Metric;
use formwork::export::run::{export_to_dir, ExportInput, ExportParams, Predicted};
use formwork::mesh::TriMesh;
use formwork::panels::{make_panels, vsa::Target, PanelParams};
use formwork::physics::{MembraneModel, Model};
use formwork::solve::Solver;
use formwork::supports::{
    place_and_optimize, predict_wrinkles, Attempt, ReoptimizeStats, SupportArgs, SupportError,
    SupportFigures, Supported,
};
use serde::Serialize;
use std::io::Write;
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
    /// Accepted optimizer iterations per start at most (the default keeps a
    /// ~3000-vertex plan near a minute on two cores).
    #[arg(long, value_name = "N", default_value_t = 20,
          value_parser = clap::value_parser!(u32).range(0..=10_000))]
    pub iterations: u32,
    /// Membrane law of the forward solves: `stvk` (the paper's, compression
    /// projected out of the Newton Hessian) or `tension_field` (the relaxation:
    /// fabric wrinkles instead of carrying compression).
    #[arg(long, value_name = "LAW", default_value = "stvk", value_parser = parse_membrane)]
    pub membrane: MembraneModel,
    /// Forward solves per start at most.
    #[arg(long, value_name = "N", default_value_t = 40,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub forward_solves: u32,
    #[command(flatten)]
    pub supports: SupportArgs,
}

fn parse_membrane(s: &str) -> Result<MembraneModel, String> {
    [MembraneModel::StVK, MembraneModel::TensionField]
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("expected stvk or tension_field, got {s:?}"))
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a positive length in metres, got {v}"))
    }
}

#[derive(Serialize)]
struct OrientationOut {
    up: [f64; 3],
    polar_rad: f64,
    azimuth_rad: f64,
    polar_deg: f64,
    azimuth_deg: f64,
}

#[derive(Serialize)]
struct StabilityOut {
    phi: f64,
    phi_hat: f64,
    any_stable_orientation: bool,
}

#[derive(Serialize)]
struct TermsOut {
    deviation: f64,
    stability: f64,
    seam_length: f64,
    seam_smoothness: f64,
    span: f64,
}

impl From<formwork::design::objective::Terms> for TermsOut {
    fn from(t: formwork::design::objective::Terms) -> Self {
        Self {
            deviation: t.deviation,
            stability: t.stability,
            seam_length: t.seam_length,
            seam_smoothness: t.seam_smoothness,
            span: t.span,
        }
    }
}

#[derive(Serialize)]
struct ObjectiveOut {
    initial: f64,
    #[serde(rename = "final")]
    final_: f64,
    initial_terms: TermsOut,
    final_terms: TermsOut,
}

#[derive(Serialize)]
struct DeviationOut {
    naive: Deviation,
    compensated: Deviation,
    optimized: Deviation,
    /// The final design: with its supports, or the optimized one without.
    #[serde(rename = "final")]
    final_: Deviation,
}

/// The supports stage: the design re-optimized with and without supports under
/// the same per-support budget, and the supports placed.
#[derive(Serialize)]
struct SupportsOut {
    /// Deviation of the design without supports after one re-optimization.
    without: Deviation,
    /// Deviation of the design with the supports.
    with: Deviation,
    /// Strings (unloaded length the winch sets, tension at full fill), planes
    /// (pose, outline, load) and cables.
    figures: SupportFigures,
    /// Every support tried, kept or not.
    attempts: Vec<Attempt>,
    reoptimization: ReoptimizeStats,
    /// Wrinkle-prone share of the deformed area of the supported design (§8.6).
    wrinkle_area_fraction: f64,
    /// Faces flagged as wrinkling.
    wrinkled_faces: Vec<usize>,
}

#[derive(Serialize)]
struct Seconds {
    load: f64,
    working_mesh: f64,
    panels: f64,
    orientation: f64,
    optimization: f64,
    supports: f64,
    write: f64,
    total: f64,
}

#[derive(Serialize)]
struct Report {
    file: String,
    vertices: usize,
    faces: usize,
    diag_m: f64,
    panels: usize,
    orientation: OrientationOut,
    stability: StabilityOut,
    objective: ObjectiveOut,
    deviation: DeviationOut,
    seam_mismatch_max_m: f64,
    equalization: formwork::panels::equalize::EqualizeReport,
    wrinkle_area_fraction: f64,
    iterations: usize,
    forward_solves: usize,
    stop: formwork::design::optimize::StopReason,
    compensation: formwork::design::optimize::compensate::Compensation,
    runs: Vec<RunSummary>,
    /// Null with --no-supports.
    supports: Option<SupportsOut>,
    warnings: Vec<String>,
    files: Vec<String>,
    seconds: Seconds,
}

/// Where the deviation is worst, said the way a caster would: how far and which way
/// (sag below the target along gravity, or bulge) and where on the model.
fn worst_spot(target: &TriMesh, predicted: &[nalgebra::Point3<f64>], up: &[f64; 3]) -> String {
    let bvh = formwork::mesh::Bvh::new(target);
    let up = nalgebra::Vector3::from(*up);
    let mut worst = (0.0, 0usize, nalgebra::Vector3::zeros());
    for (v, p) in predicted.iter().enumerate() {
        if let Some(c) = bvh.closest_point(target, p) {
            if c.distance > worst.0 {
                worst = (c.distance, v, p - c.point);
            }
        }
    }
    let h = |p: &nalgebra::Point3<f64>| p.coords.dot(&up);
    let (hmin, hmax) = target
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(h(p)), b.max(h(p)))
        });
    let at = target.positions[worst.1];
    let rel_height = (h(&at) - hmin) / (hmax - hmin).max(f64::MIN_POSITIVE);
    let way = if worst.2.dot(&up) < -0.5 * worst.2.norm() {
        "sags"
    } else if worst.2.dot(&up) > 0.5 * worst.2.norm() {
        "rises"
    } else {
        "bulges sideways"
    };
    format!(
        "the fabric {way} {:.1} mm at vertex {} ({:.0} % of the height from the bottom, at ({:.3}, {:.3}, {:.3}) m)",
        worst.0 * 1e3,
        worst.1,
        100.0 * rel_height,
        at.x,
        at.y,
        at.z
    )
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
        PlanBuildError::Solve { .. } | PlanBuildError::NotConverged { .. } => failure(&e),
        other => Failure::new(Exit::Io, "rig plan", other),
    })
}

/// Run `plan`.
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
        target_max_rel: Some(
            args.max_deviation
                .map_or(0.015, |m| (m / working.diag()).min(0.015)),
        ),
        ..OptimizeOptions::compensated()
    };
    options.physical.membrane = args.membrane;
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
    let sewn_bvh = formwork::mesh::Bvh::new(&sewn);
    let (final_design, predicted, model) = match &supported {
        Some(s) => (
            &s.design,
            s.placement.supported.equilibrium.positions.clone(),
            s.placement.supported.model.clone(),
        ),
        None => {
            let problem = formwork::design::optimize::Problem::new(
                &best.design,
                options.physical.clone(),
                options.weights,
            );
            let model: Model = problem
                .model(&best.params, &problem.suspended(&up))
                .map_err(|e| Failure::new(Exit::Io, "predicted shape", e))?;
            (&best.design, best.predicted.clone(), model)
        }
    };
    // Seams are equalized on the design that is written, after the supports'
    // re-optimization has moved its panels for the last time.
    let mut design = final_design.clone();
    let equalization = super::panels::equalize(&mut design)?;
    let final_deviation = Deviation::measure(&sewn, &sewn_bvh, &predicted);
    let supports_out = supported
        .as_ref()
        .map(|s| supports_out(s, &sewn, &sewn_bvh));

    let mut warnings = Vec::new();
    if !map.stable() {
        warnings.push(
            "no stable orientation: the centre of mass hangs outside every suspension polygon; supports are needed".to_string(),
        );
    }
    let diag = working.diag();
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
            worst_spot(&sewn, &predicted, &[up.x, up.y, up.z])
        ));
    }
    for w in &warnings {
        tracing::warn!("{w}");
    }

    let t = Instant::now();
    let spin = spinner("writing");
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::new(Exit::Io, format!("creating {}", args.out.display()), e))?;
    let design_path = args.out.join("design.json");
    design
        .save(&design_path)
        .map_err(|e| Failure::new(Exit::Io, format!("writing {}", design_path.display()), e))?;
    let predicted_mesh = TriMesh {
        positions: predicted.clone(),
        faces: sewn.faces.clone(),
    };
    let stretches = model.principal_stretches(&predicted);
    let input = pattern_input(&design).map_err(|e| Failure::new(Exit::Io, "patterns", e))?;
    let mut metrics = vec![
        Metric::new(
            "objective",
            format!(
                "{:.4e} → {:.4e}",
                best.initial_objective, best.final_objective
            ),
        ),
        Metric::new(
            "deviation (naive panels)",
            format!(
                "max {:.2} mm, mean {:.2} mm",
                best.naive_deviation.max_m * 1e3,
                best.naive_deviation.mean_m * 1e3
            ),
        ),
        Metric::new(
            "deviation (optimized)",
            format!(
                "max {:.2} mm, mean {:.2} mm",
                best.deviation.max_m * 1e3,
                best.deviation.mean_m * 1e3
            ),
        ),
        Metric::new("stability Φ̂(d)", format!("{:.3}", found.stability_phi_hat)),
    ];
    if let Some(s) = &supports_out {
        metrics.extend(support_metrics(s));
    }
    let name = loaded
        .file
        .rsplit('/')
        .next()
        .unwrap_or("model")
        .to_string();
    let rig_plan = rig_plan(&name, args, &design, &model, &predicted, &options)?;
    let summary = export_to_dir(
        &args.out,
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
    spin.finish_and_clear();
    let write_s = t.elapsed().as_secs_f64();

    let mut files = vec![design_path.display().to_string()];
    files.extend(summary.files.iter().map(|p| p.display().to_string()));
    let (theta, phi) = to_angles(&up);
    let report = Report {
        file: loaded.file.clone(),
        vertices: working.positions.len(),
        faces: working.faces.len(),
        diag_m: diag,
        panels: final_design.panels.len(),
        orientation: OrientationOut {
            up: [up.x, up.y, up.z],
            polar_rad: theta,
            azimuth_rad: phi,
            polar_deg: theta.to_degrees(),
            azimuth_deg: phi.to_degrees(),
        },
        stability: StabilityOut {
            phi: found.stability_phi,
            phi_hat: found.stability_phi_hat,
            any_stable_orientation: map.stable(),
        },
        objective: ObjectiveOut {
            initial: best.initial_objective,
            final_: best.final_objective,
            initial_terms: best.initial_terms.into(),
            final_terms: best.final_terms.into(),
        },
        deviation: DeviationOut {
            naive: best.naive_deviation,
            compensated: best.compensated_deviation,
            optimized: best.deviation,
            final_: final_deviation,
        },
        seam_mismatch_max_m: equalization.mismatch_after_m,
        equalization,
        wrinkle_area_fraction: best.wrinkle_area_fraction,
        iterations: best.iterations,
        forward_solves: best.forward_solves,
        stop: best.stop,
        compensation: best.compensation.clone(),
        runs: found.runs.clone(),
        supports: supports_out,
        warnings,
        files,
        seconds: Seconds {
            load: load_s,
            working_mesh: working_s,
            panels: panels_s,
            orientation: orientation_s,
            optimization: optimization_s,
            supports: supports_s,
            write: write_s,
            total: t_all.elapsed().as_secs_f64(),
        },
    };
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

fn supports_out(s: &Supported, sewn: &TriMesh, bvh: &formwork::mesh::Bvh) -> SupportsOut {
    let p = &s.placement;
    let wrinkles = predict_wrinkles(&p.supported.model, &p.supported.equilibrium.positions);
    SupportsOut {
        without: Deviation::measure(sewn, bvh, &p.unsupported.equilibrium.positions),
        with: Deviation::measure(sewn, bvh, &p.supported.equilibrium.positions),
        figures: p.figures(&s.cast),
        attempts: p.attempts.clone(),
        reoptimization: s.stats,
        wrinkle_area_fraction: wrinkles.area_fraction,
        wrinkled_faces: (0..wrinkles.wrinkled.len())
            .filter(|&f| wrinkles.wrinkled[f])
            .collect(),
    }
}

fn support_lines(s: &SupportsOut) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (k, q) in s.figures.strings.iter().enumerate() {
        out.push((
            format!("string S{}", k + 1),
            format!(
                "vertex {}: unloaded length {:.1} mm (the winch setting), tension {:.1} N at full fill",
                q.vertex,
                q.unloaded_length_m * 1e3,
                q.tension_full_n
            ),
        ));
    }
    for (k, q) in s.figures.planes.iter().enumerate() {
        out.push((
            format!("plane P{}", k + 1),
            format!(
                "point ({:.3}, {:.3}, {:.3}) m, normal ({:+.3}, {:+.3}, {:+.3}), {} contact vertices, load {:.1} N at full fill",
                q.origin_m[0],
                q.origin_m[1],
                q.origin_m[2],
                q.normal[0],
                q.normal[1],
                q.normal[2],
                q.contact.len(),
                q.load_full_n
            ),
        ));
    }
    for (k, q) in s.figures.cables.iter().enumerate() {
        out.push((
            format!("cable C{}", k + 1),
            format!(
                "{} vertices: rest length {:.1} mm, {:.1} mm and tension {:.1} N at full fill",
                q.vertices.len(),
                q.rest_length_m * 1e3,
                q.loaded_length_m * 1e3,
                q.tension_full_n
            ),
        ));
    }
    out
}

fn support_metrics(s: &SupportsOut) -> Vec<Metric> {
    let mut out = vec![
        Metric::new(
            "deviation without supports",
            format!(
                "max {:.2} mm, mean {:.2} mm",
                s.without.max_m * 1e3,
                s.without.mean_m * 1e3
            ),
        ),
        Metric::new(
            "deviation with supports",
            format!(
                "max {:.2} mm, mean {:.2} mm",
                s.with.max_m * 1e3,
                s.with.mean_m * 1e3
            ),
        ),
    ];
    out.extend(support_lines(s).into_iter().map(|(k, v)| Metric::new(k, v)));
    out.push(Metric::new(
        "wrinkle-prone area (with supports)",
        format!("{:.1} %", 100.0 * s.wrinkle_area_fraction),
    ));
    out
}

fn write_human(w: &mut dyn Write, r: &Report) -> std::io::Result<()> {
    writeln!(
        w,
        "{}: {} vertices, {} panels, diagonal {:.3} m",
        r.file, r.vertices, r.panels, r.diag_m
    )?;
    writeln!(
        w,
        "orientation   d = ({:+.3}, {:+.3}, {:+.3})  θ {:.1}°  φ {:.1}°  Φ {:+.3}  Φ̂ {:.3}",
        r.orientation.up[0],
        r.orientation.up[1],
        r.orientation.up[2],
        r.orientation.polar_deg,
        r.orientation.azimuth_deg,
        r.stability.phi,
        r.stability.phi_hat
    )?;
    let dev = |d: &Deviation| {
        format!(
            "max {:.2} mm ({:.2} %), mean {:.2} mm ({:.3} %), rms {:.2} mm",
            d.max_m * 1e3,
            100.0 * d.max_rel_diag,
            d.mean_m * 1e3,
            100.0 * d.mean_rel_diag,
            d.rms_m * 1e3
        )
    };
    writeln!(w, "naive panels  {}", dev(&r.deviation.naive))?;
    writeln!(
        w,
        "compensated   {} ({} of {} passes kept)",
        dev(&r.deviation.compensated),
        r.compensation.accepted,
        r.compensation.passes.len()
    )?;
    writeln!(w, "optimized     {}", dev(&r.deviation.optimized))?;
    if let Some(s) = &r.supports {
        writeln!(w, "unsupported   {}", dev(&s.without))?;
        writeln!(w, "supported     {}", dev(&s.with))?;
        for (k, v) in support_lines(s) {
            writeln!(w, "{k:<13} {v}")?;
        }
    }
    writeln!(
        w,
        "objective     {:.4e} → {:.4e} in {} iterations, {} forward solves ({:?})",
        r.objective.initial, r.objective.final_, r.iterations, r.forward_solves, r.stop
    )?;
    writeln!(
        w,
        "seams         mismatch ≤ {:.2} mm; wrinkle-prone area {:.1} %",
        r.seam_mismatch_max_m * 1e3,
        100.0 * r.wrinkle_area_fraction
    )?;
    let s = &r.seconds;
    writeln!(
        w,
        "seconds       load {:.2}, panels {:.2}, orientation {:.2}, optimization {:.2}, supports {:.2}, write {:.2}, total {:.2}",
        s.load, s.panels, s.orientation, s.optimization, s.supports, s.write, s.total
    )?;
    for warning in &r.warnings {
        writeln!(w, "warning: {warning}")?;
    }
    for f in &r.files {
        writeln!(w, "wrote {f}")?;
    }
    Ok(())
}
