//! `formwork panels`: segment a model into flat fabric panels, flatten and pair them,
//! equalize the seam lengths, and write `design.json` plus an SVG of the flat panels.

use super::exit::{Exit, Failure};
use super::intake_args::IntakeArgs;
use super::output::emit;
use super::Ctx;
use formwork::atomic::write_set;
use formwork::model::Design;
use formwork::panels::equalize::{equalize_seams, measure_seams, EqualizeParams, EqualizeReport};
use formwork::panels::fair::{fair_seams, FairParams, FairReport};
use formwork::panels::report::stretch_range;
use formwork::panels::vsa::Target;
use formwork::panels::{make_panels, svg, PanelError, PanelInfo, PanelParams, SeamSummary};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Segment the working mesh of the model into near-planar disk panels (VSA), flatten each with low
/// distortion, pair the seams, make both sides of every seam equally long, and write
/// DIR/design.json and DIR/panels.svg (both rendered, then checked, then each written
/// atomically, so a failure leaves neither new file).
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub intake: IntakeArgs,
    /// Number of panels. A different count only where that many cannot all be
    /// disks that flatten without a flipped triangle or an overlapping outline (the
    /// notes say why).
    #[arg(long, value_name = "N", conflicts_with = "panel_error",
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub panels: Option<u32>,
    /// Error bound instead of a count: the fewest panels whose normalized L2,1 error
    /// (area-weighted mean of |n - N|², dimensionless, 0..4) is at most E.
    /// Default when neither is given: 0.1.
    #[arg(long, value_name = "E", value_parser = parse_error_bound)]
    pub panel_error: Option<f64>,
    /// Cut the working mesh's triangles along smooth curves where the
    /// segmentation's boundaries run (the triangles stay in their planes),
    /// instead of sliding the seam vertices along the surface.
    #[arg(long)]
    pub recut_seams: bool,
    /// Output directory (created if missing; default: the current directory).
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
}

fn parse_error_bound(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(e) if e.is_finite() && e > 0.0 && e <= 4.0 => Ok(e),
        _ => Err(format!("{s:?} is not an error bound in (0, 4]")),
    }
}

/// Default error bound when neither --panels nor --panel-error is given.
pub const DEFAULT_PANEL_ERROR: f64 = 0.1;

#[derive(Serialize)]
struct Report<'a> {
    file: &'a str,
    vertices: usize,
    faces: usize,
    hausdorff_m: f64,
    requested_panels: Option<usize>,
    panel_error: Option<f64>,
    vsa_error: f64,
    stretch_bound: f64,
    genus: usize,
    panels_over_stretch: usize,
    panels: &'a [PanelInfo],
    seams: &'a SeamSummary,
    fairing: FairReport,
    equalization: &'a EqualizeReport,
    /// Why the seams could not be equalized (null when they were).
    equalization_failed: Option<String>,
    notes: &'a [String],
    design: String,
    svg: String,
    seconds: f64,
}

/// Run `panels`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let start = Instant::now();
    let loaded = args.intake.load()?;
    let working = args.intake.working(&loaded)?;
    let mut params = PanelParams::default();
    params.vsa.target = match (args.panels, args.panel_error) {
        (Some(n), _) => Target::Count(n as usize),
        (None, Some(e)) => Target::Error(e),
        (None, None) => Target::Error(DEFAULT_PANEL_ERROR),
    };
    if args.recut_seams {
        params.smooth.recut = Some(formwork::panels::recut::RecutParams::default());
    }
    let spin = super::progress::spinner("segmenting and flattening");
    let result = make_panels(&working.mesh, &params);
    spin.finish_and_clear();
    let (mut design, mut report) = result.map_err(|e| match e {
        PanelError::Mesh(m) => Failure::from(m.in_file(&loaded.file)),
        other => Failure::new(Exit::Invalid, &loaded.file, other),
    })?;
    for note in &report.notes {
        tracing::warn!("{note}");
    }
    let fairing = fair_seams(&mut design, &FairParams::default());
    let (equalization, equalization_failed) = equalize(&mut design);
    report.seams = SeamSummary::of(&design);
    // Both files are rendered before either is written, and written as one set.
    let files = [
        ("design.json", design.to_json().into_bytes()),
        ("panels.svg", svg::panels_svg(&design).into_bytes()),
    ];
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::new(Exit::Io, args.out.display(), e))?;
    write_set(&args.out, &files).map_err(|e| Failure::new(Exit::Io, "writing", e))?;
    let design_path = args.out.join(files[0].0);
    let svg_path = args.out.join(files[1].0);
    let out = Report {
        file: &loaded.file,
        vertices: working.mesh.positions.len(),
        faces: working.mesh.faces.len(),
        hausdorff_m: working.hausdorff,
        requested_panels: report.requested_panels,
        panel_error: match params.vsa.target {
            Target::Error(e) => Some(e),
            Target::Count(_) => None,
        },
        vsa_error: report.vsa_error,
        stretch_bound: params.max_stretch,
        genus: report.genus,
        panels_over_stretch: report.panels_over_stretch(),
        panels: &report.panels,
        seams: &report.seams,
        fairing,
        equalization: &equalization,
        equalization_failed,
        notes: &report.notes,
        design: design_path.display().to_string(),
        svg: svg_path.display().to_string(),
        seconds: start.elapsed().as_secs_f64(),
    };
    emit(ctx, &out, |w| {
        let (least, worst) = stretch_range(out.panels);
        writeln!(
            w,
            "{}: {} panels, {} seams",
            out.file,
            out.panels.len(),
            out.seams.count
        )?;
        writeln!(
            w,
            "  principal stretch  [{least:.4}, {worst:.4}] ({} panels outside the preferred 1/{1} .. {1})",
            out.panels_over_stretch, out.stretch_bound
        )?;
        for note in out.notes {
            writeln!(w, "  note               {note}")?;
        }
        writeln!(w, "  seams paired       {}", out.seams.all_paired)?;
        writeln!(
            w,
            "  sew-line fairness  {:.3} mm → {:.3} mm from a smooth curve",
            out.fairing.max_error_before_m * 1e3,
            out.seams.max_fairness_error_m * 1e3
        )?;
        writeln!(
            w,
            "  seam mismatch      {:.3} mm → {:.6} mm (sew-line vertices moved ≤ {:.3} mm)",
            out.equalization.mismatch_before_m * 1e3,
            out.seams.max_length_mismatch_m * 1e3,
            out.equalization.max_move_m * 1e3
        )?;
        writeln!(w, "  wrote              {} and {}", out.design, out.svg)?;
        Ok(())
    })
}

/// Equalizes the seam lengths of a finished design ([`equalize_seams`] with default
/// parameters), or, when it cannot (a triangle beside a seam would collapse or
/// flip, no convergence; the design is then left as it is), keeps the seams as
/// flattened: a pattern that still sews, its seam sides off by the mismatch the
/// report gives. Returns the report and why equalization failed.
pub fn equalize(design: &mut Design) -> (EqualizeReport, Option<String>) {
    match equalize_seams(design, &EqualizeParams::default()) {
        Ok(report) => {
            tracing::info!(
                before_m = report.mismatch_before_m,
                after_m = report.mismatch_after_m,
                max_move_m = report.max_move_m,
                "seam lengths equalized"
            );
            (report, None)
        }
        Err(e) => {
            let report = measure_seams(design);
            tracing::warn!(
                "the seam lengths could not be equalized ({e}): the seams are written as flattened, the two sides of one differing by up to {:.2} mm",
                report.mismatch_before_m * 1e3
            );
            (report, Some(e.to_string()))
        }
    }
}
