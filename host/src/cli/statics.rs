//! `formwork statics`: where no tension can hold the target. The tension-only
//! membrane balance of the working mesh hung along a direction (given, or the one
//! `orient` ranks first), its summary figures, and the per-vertex map written to
//! `DIR/statics.ply`.

use super::exit::{Exit, Failure};
use super::intake_args::IntakeArgs;
use super::output::emit;
use super::progress::spinner;
use super::Ctx;
use formwork::design::optimize::problem::PLASTER_DENSITY;
use formwork::design::statics::{first_start, hang_statics};
use formwork::physics::statics::{statics_ply, StaticsError};
use formwork::physics::{StaticsFigures, StaticsParams};
use nalgebra::{Unit, Vector3};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Map the load no tension-only membrane on the target can carry when it hangs
/// filled from the frame.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub intake: IntakeArgs,
    /// Hanging direction d (up during the cast), model frame, any length but zero.
    /// Without it, the orientation `formwork orient` ranks first.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction, allow_hyphen_values = true)]
    pub up: Option<Unit<Vector3<f64>>>,
    /// Liquid surface M metres above the top of the held band (a funnel or
    /// standpipe): p = ρg(h₀ + M − x·d).
    #[arg(long, value_name = "M", default_value_t = 0.0, value_parser = parse_head,
          allow_hyphen_values = true)]
    pub fill_head: f64,
    /// Directory for the map (statics.ply); created if missing.
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
    /// Suspension band ε as a fraction of the bounding-box diagonal: vertices within ε
    /// of the top are held by the frame.
    #[arg(long, value_name = "REL", default_value_t = 0.02, value_parser = parse_epsilon)]
    pub epsilon: f64,
    /// Liquid density, kg/m³.
    #[arg(long, value_name = "KG_M3", default_value_t = PLASTER_DENSITY, value_parser = parse_density)]
    pub density: f64,
}

/// Parses `X,Y,Z` into a unit direction; a zero-length or non-finite vector is refused.
pub fn parse_direction(s: &str) -> Result<Unit<Vector3<f64>>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected three numbers X,Y,Z, got `{s}`"));
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse::<f64>()
            .map_err(|e| format!("component {} `{p}`: {e}", k + 1))?;
        if !v[k].is_finite() {
            return Err(format!("component {} is not finite: `{p}`", k + 1));
        }
    }
    Unit::try_new(Vector3::from(v), 1e-12)
        .ok_or_else(|| format!("the direction ({s}) has zero length"))
}

/// Parses a fill head in metres: finite and ≥ 0.
pub fn parse_head(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "the fill head must be a finite height ≥ 0 m, got {v}"
        ))
    }
}

fn parse_epsilon(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(format!("ε must lie in (0, 1), got {v}"))
    }
}

fn parse_density(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("the density must be finite and > 0 kg/m³, got {v}"))
    }
}

#[derive(Serialize)]
struct Solver {
    status: String,
    iterations: u32,
    equilibrium_residual: f64,
}

#[derive(Serialize)]
struct Report {
    file: String,
    vertices: usize,
    faces: usize,
    /// Unit hanging direction used.
    up: [f64; 3],
    /// `given` (--up) or `orient` (the first start of the sampling loop).
    up_source: &'static str,
    held_vertices: usize,
    max_pressure_pa: f64,
    unbalanced_share: f64,
    #[serde(flatten)]
    figures: StaticsFigures,
    solver: Solver,
    output: String,
    /// The conic program alone, s.
    statics_seconds: f64,
    /// Everything, s.
    seconds: f64,
}

fn statics_failure(file: &str, e: StaticsError) -> Failure {
    match e {
        StaticsError::Parameter { .. } => Failure::new(Exit::Usage, file, e),
        StaticsError::DegenerateFace { .. } => Failure::new(Exit::Invalid, file, e),
        other => Failure::new(Exit::NotConverged, file, other),
    }
}

/// Run `statics`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let t0 = Instant::now();
    let loaded = args.intake.load()?;
    let working = args.intake.working(&loaded)?.mesh;
    let file = &loaded.file;
    let (up, up_source) = match args.up {
        Some(u) => (u, "given"),
        None => {
            let spin = spinner("stability map");
            let d = first_start(&working, args.epsilon)
                .map_err(|e| Failure::new(Exit::Invalid, file, e))?;
            spin.finish_and_clear();
            (d, "orient")
        }
    };
    let params = StaticsParams::default();
    let spin = spinner("statics");
    let t_statics = Instant::now();
    let statics = hang_statics(
        &working,
        &up,
        args.epsilon,
        args.density,
        args.fill_head,
        &params,
    )
    .map_err(|e| statics_failure(file, e))?;
    let statics_seconds = t_statics.elapsed().as_secs_f64();
    spin.finish_and_clear();
    let figures = statics.figures(&params);

    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::new(Exit::Io, format!("creating {}", args.out.display()), e))?;
    let path = args.out.join("statics.ply");
    formwork::atomic::write_atomic(&path, statics_ply(&working, &statics).as_bytes())
        .map_err(|e| Failure::new(Exit::Io, format!("writing {}", path.display()), e))?;

    let report = Report {
        file: file.clone(),
        vertices: working.positions.len(),
        faces: working.faces.len(),
        up: [up.x, up.y, up.z],
        up_source,
        held_vertices: statics.held.iter().filter(|&&h| h).count(),
        max_pressure_pa: statics.pressure.iter().copied().fold(0.0, f64::max),
        unbalanced_share: params.unbalanced_share,
        figures,
        solver: Solver {
            status: statics.solver.status.clone(),
            iterations: statics.solver.iterations,
            equilibrium_residual: statics.solver.equilibrium_residual,
        },
        output: path.display().to_string(),
        statics_seconds,
        seconds: t0.elapsed().as_secs_f64(),
    };
    emit(ctx, &report, |w| write_human(w, &report))
}

fn write_human(w: &mut dyn Write, r: &Report) -> std::io::Result<()> {
    let f = &r.figures;
    writeln!(
        w,
        "{}: {} vertices, hung along ({:+.3}, {:+.3}, {:+.3}) ({}), {} held, fill head {} m",
        r.file, r.vertices, r.up[0], r.up[1], r.up[2], r.up_source, r.held_vertices, f.fill_head_m
    )?;
    writeln!(
        w,
        "  unbalanced area   {:.1} % of the surface (load > {:.0} % of max(p, {:.0} Pa))",
        100.0 * f.unbalanced_area_fraction,
        100.0 * r.unbalanced_share,
        f.pressure_floor_pa
    )?;
    writeln!(
        w,
        "  unbalanced load   {:.1} % of the load on the free vertices",
        100.0 * f.unbalanced_load_fraction
    )?;
    writeln!(
        w,
        "  max unbalanced    {:.0} Pa (max pressure {:.0} Pa)",
        f.max_unbalanced_pa, r.max_pressure_pa
    )?;
    writeln!(
        w,
        "  solver            {} in {} iterations, equilibrium residual {:.1e}",
        r.solver.status, r.solver.iterations, r.solver.equilibrium_residual
    )?;
    writeln!(w, "  map               {}", r.output)?;
    writeln!(
        w,
        "  time              {:.2} s ({:.2} s the conic program)",
        r.seconds, r.statics_seconds
    )
}
