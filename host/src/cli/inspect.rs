//! `formwork inspect`: load a mesh, validate it and print its figures.

use super::exit::Failure;
use super::intake_args::IntakeArgs;
use super::output::emit;
use super::Ctx;
use formwork::mesh::intake::IntakeReport;
use formwork::mesh::MeshFigures;
use serde::Serialize;
use std::io::Write;

/// Load a mesh, validate it and print its figures (counts, topology, volume,
/// centroid, bounding box, edge length).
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
}

/// Run `inspect`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let loaded = args.intake.load()?;
    let input = MeshFigures::of(&loaded.mesh).map_err(|e| e.in_file(&loaded.file))?;
    let report = Report {
        file: &loaded.file,
        input,
        intake: &loaded.report,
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
        Ok(())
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
