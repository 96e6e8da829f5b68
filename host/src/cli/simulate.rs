//! `formwork simulate SCENE.toml`: one forward solve of a scene; prints the
//! equilibrium figures and, with `--out DIR`, writes `DIR/deformed.ply`.

use super::exit::{Exit, Failure};
use super::output::emit;
use super::Ctx;
use formwork::physics::scene::{deformed_ply, Scene};
use formwork::physics::{BendingStiffness, Load};
use formwork::solve::{NewtonParams, Solver};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Simulate the filled (or pressurized) membrane of a scene file to equilibrium.
///
/// Exits with 4 (after printing the figures) when the solve does not converge.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// Scene file (TOML; the format is in docs/simulate.md).
    #[arg(value_name = "SCENE")]
    pub scene: PathBuf,
    /// Write the deformed mesh with displacements and principal stretches to
    /// DIR/deformed.ply (only when the solve converged).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Newton iteration budget over all load steps.
    #[arg(long, value_name = "N", default_value_t = NewtonParams::default().max_iterations)]
    pub max_iterations: usize,
    /// Fabric bending: `off`, `on` (the material's plate stiffness
    /// √(D_warp·D_weft)) or a stiffness in N·m; overrides the scene's
    /// `[membrane] bending_n_m`.
    #[arg(long, value_name = "off|on|N·m", value_parser = BendingStiffness::parse)]
    pub bending: Option<BendingStiffness>,
}

#[derive(Serialize)]
struct Report {
    scene: String,
    mesh: String,
    vertices: usize,
    faces: usize,
    membrane_model: &'static str,
    bending_n_m: Option<f64>,
    bending_energy_j: f64,
    converged: bool,
    newton_iterations: usize,
    factorizations: usize,
    load_factor: f64,
    residual_rel: f64,
    energy_j: f64,
    volume_m3: f64,
    reaction_n: [f64; 3],
    fluid_weight_n: Option<f64>,
    max_displacement_m: f64,
    center_displacement_m: f64,
    not_taut_area_fraction: f64,
    seconds: f64,
    output: Option<String>,
}

/// Run `simulate`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let t0 = Instant::now();
    let name = args.scene.display().to_string();
    let mut scene = Scene::load(&args.scene).map_err(|e| {
        let exit = if e.is_invalid_input() {
            Exit::Invalid
        } else {
            Exit::Io
        };
        Failure {
            exit,
            message: format!("scene {e}"),
        }
    })?;
    if let Some(b) = args.bending {
        let d = b.resolve(&scene.model.material);
        scene
            .model
            .set_bending(&scene.mesh.positions, d)
            .map_err(|e| Failure::new(Exit::Invalid, format!("scene {name}"), e))?;
    }
    let model = &scene.model;
    let spin = super::progress::spinner("solving");
    let params = NewtonParams {
        max_iterations: args.max_iterations,
        ..NewtonParams::default()
    };
    let eq = Solver::new(model)
        .and_then(|mut s| s.solve(model, &scene.mesh.positions, &params))
        .map_err(|e| Failure::new(Exit::Io, format!("solving {name}"), e))?;
    spin.finish_and_clear();
    let x = &eq.positions;
    let rest = &scene.mesh.positions;
    let volume = model.volume(x);
    let fluid_weight = match &model.load {
        Load::Hydrostatic(h) => Some(h.fluid_weight(volume)),
        _ => None,
    };
    let r = eq.reaction();
    let max_disp = x
        .iter()
        .zip(rest)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    let centre = scene.centre_vertex();
    let mut output = None;
    if let (Some(dir), true) = (&args.out, eq.converged) {
        std::fs::create_dir_all(dir)
            .map_err(|e| Failure::new(Exit::Io, format!("creating {}", dir.display()), e))?;
        let path = dir.join("deformed.ply");
        let ply = deformed_ply(rest, x, &model.faces, &model.principal_stretches(x));
        formwork::atomic::write_atomic(&path, ply.as_bytes())
            .map_err(|e| Failure::new(Exit::Io, format!("writing {}", path.display()), e))?;
        output = Some(path.display().to_string());
    }
    let report = Report {
        scene: name.clone(),
        mesh: scene.mesh_name.clone(),
        vertices: x.len(),
        faces: model.faces.len(),
        membrane_model: model.membrane_model.name(),
        bending_n_m: model.bending.as_ref().map(|b| b.stiffness_n_m),
        bending_energy_j: eq.terms.bending,
        converged: eq.converged,
        newton_iterations: eq.stats.iterations,
        factorizations: eq.stats.factorizations,
        load_factor: eq.load_factor,
        residual_rel: eq.residual_rel,
        energy_j: eq.terms.total(),
        volume_m3: volume,
        reaction_n: [r.x, r.y, r.z],
        fluid_weight_n: fluid_weight,
        max_displacement_m: max_disp,
        center_displacement_m: (x[centre] - rest[centre]).norm(),
        not_taut_area_fraction: model.not_taut_area_fraction(x),
        seconds: t0.elapsed().as_secs_f64(),
        output,
    };
    emit(ctx, &report, |w| {
        writeln!(
            w,
            "{}  ({}, {} vertices, {} faces)",
            report.scene, report.mesh, report.vertices, report.faces
        )?;
        writeln!(w, "  membrane         {}", report.membrane_model)?;
        if let Some(d) = report.bending_n_m {
            writeln!(
                w,
                "  bending          D = {d:.3e} N·m, {:.6e} J",
                report.bending_energy_j
            )?;
        }
        writeln!(
            w,
            "  converged        {} ({} Newton iterations, {} factorizations, load factor {})",
            report.converged, report.newton_iterations, report.factorizations, report.load_factor
        )?;
        writeln!(
            w,
            "  residual         {:.3e} of the load",
            report.residual_rel
        )?;
        writeln!(w, "  energy           {:.6e} J", report.energy_j)?;
        writeln!(w, "  volume           {:.6e} m³", report.volume_m3)?;
        writeln!(
            w,
            "  reaction         ({:.6}, {:.6}, {:.6}) N",
            r.x, r.y, r.z
        )?;
        if let Some(wt) = report.fluid_weight_n {
            writeln!(w, "  fluid weight     {wt:.6} N")?;
        }
        writeln!(w, "  max displacement {:.6e} m", report.max_displacement_m)?;
        writeln!(
            w,
            "  centre displ.    {:.6e} m",
            report.center_displacement_m
        )?;
        writeln!(
            w,
            "  not taut         {:.1} % of the area",
            100.0 * report.not_taut_area_fraction
        )?;
        if let Some(o) = &report.output {
            writeln!(w, "  wrote            {o}")?;
        }
        writeln!(w, "  time             {:.3} s", report.seconds)
    })?;
    if !eq.converged {
        return Err(Failure::new(
            Exit::NotConverged,
            format!("simulating {name}"),
            format!(
                "not converged after {} Newton iterations (residual {:.3e} of the load, load factor {})",
                eq.stats.iterations, eq.residual_rel, eq.load_factor
            ),
        ));
    }
    Ok(())
}
