//! `formwork inspect`: load a mesh, validate it and print its figures.

use super::exit::Failure;
use super::intake_args::IntakeArgs;
use super::output::emit;
use super::Ctx;
use formwork::mesh::intake::IntakeReport;
use formwork::mesh::MeshFigures;
use serde::Serialize;
use std::io::Write;

/// Load a mesh, validate it, build the working mesh and print the figures of both
/// (counts, topology, volume, centroid, bounding box, edge length; Hausdorff distance
/// of the working mesh to the input).
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub intake: IntakeArgs,
}

#[derive(Serialize)]
struct Report<'a> {
    file: &'a str,
    #[serde(flatten)]
    input: MeshFigures,
    intake: &'a IntakeReport,
    working: Working,
}

#[derive(Serialize)]
struct Working {
    #[serde(flatten)]
    figures: MeshFigures,
    /// Two-sided sampled Hausdorff distance to the input, m.
    hausdorff_m: f64,
    /// Target edge length of the remesher, m.
    target_edge_m: f64,
    /// Sharp feature edges found on the input (kept by the remesher).
    feature_edges: usize,
}

/// Run `inspect`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let loaded = args.intake.load()?;
    let input = MeshFigures::of(&loaded.mesh).map_err(|e| e.in_file(&loaded.file))?;
    let r = args.intake.working(&loaded)?;
    let working = Working {
        figures: MeshFigures::of(&r.mesh).map_err(|e| e.in_file(&loaded.file))?,
        hausdorff_m: r.hausdorff,
        target_edge_m: r.target_edge,
        feature_edges: r.feature_edges,
    };
    let report = Report {
        file: &loaded.file,
        input,
        intake: &loaded.report,
        working,
    };
    emit(ctx, &report, |w| {
        writeln!(w, "{}  ({})", report.file, report.intake.format)?;
        write_figures(w, &report.input)?;
        let r = report.intake;
        writeln!(
            w,
            "intake: {} vertices welded, {} degenerate and {} duplicate faces dropped, \
             {} faces re-oriented{}, scale {} m/unit",
            r.weld.welded_vertices,
            r.weld.dropped_degenerate,
            r.weld.dropped_duplicate,
            r.flipped_faces,
            if r.flipped_orientation {
                ", surface flipped outward"
            } else {
                ""
            },
            r.scale
        )?;
        if !r.pour_openings.is_empty() {
            let lens: Vec<usize> = r.pour_openings.iter().map(Vec::len).collect();
            writeln!(
                w,
                "pour openings: {} (vertices per loop {lens:?})",
                lens.len()
            )?;
        }
        let wk = &report.working;
        writeln!(
            w,
            "working mesh (target edge {:.4} m, {} feature edges kept):",
            wk.target_edge_m, wk.feature_edges
        )?;
        write_figures(w, &wk.figures)?;
        writeln!(
            w,
            "  hausdorff       {:.3e} m ({:.3} % of the diagonal)",
            wk.hausdorff_m,
            100.0 * wk.hausdorff_m / report.input.diag_m.max(f64::MIN_POSITIVE)
        )
    })
}

/// The human-readable block of figures.
pub fn write_figures(w: &mut dyn Write, f: &MeshFigures) -> std::io::Result<()> {
    let v3 = |p: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", p[0], p[1], p[2]);
    writeln!(w, "  vertices        {}", f.vertices)?;
    writeln!(w, "  faces           {}", f.faces)?;
    writeln!(w, "  boundary loops  {}", f.boundary_loops)?;
    writeln!(w, "  components      {}", f.components)?;
    writeln!(w, "  genus           {}", f.genus)?;
    writeln!(w, "  closed          {}", f.closed)?;
    writeln!(w, "  volume          {:.6e} m³", f.volume_m3)?;
    writeln!(w, "  centroid        {} m", v3(f.centroid_m))?;
    writeln!(
        w,
        "  bbox            {} – {} m",
        v3(f.bbox_m[0]),
        v3(f.bbox_m[1])
    )?;
    writeln!(w, "  diagonal        {:.4} m", f.diag_m)?;
    writeln!(w, "  mean edge       {:.4} m", f.mean_edge_m)?;
    writeln!(w, "  min angle       {:.1}°", f.min_angle_deg)
}
