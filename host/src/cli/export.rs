//! `formwork export design.json [--out DIR]`: the cutting patterns (SVG, DXF) and
//! the report of a design, written atomically into DIR.

use super::exit::{Exit, Failure};
use super::output::emit;
use super::Ctx;
use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::export::from_design::pattern_input;
use formwork::export::layout::LayoutParams;
use formwork::export::pattern::PatternParams;
use formwork::export::report::{stability_samples, Metric};
use formwork::export::run::{export_to_dir, ExportInput, ExportParams, ExportSummary};
use formwork::model::{Design, ModelError};
use std::path::{Path, PathBuf};

/// Write the cutting patterns (patterns.svg, patterns.dxf, 1:1 in mm) and
/// report.html of a design.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// The design file (design.json).
    pub design: PathBuf,
    /// Output directory, created if missing (default: beside the design file).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Seam allowance between sew line and cut line, mm.
    #[arg(long, default_value_t = 10.0, value_name = "MM")]
    pub seam_allowance_mm: f64,
    /// Usable fabric width, mm.
    #[arg(long, default_value_t = 1500.0, value_name = "MM")]
    pub fabric_width_mm: f64,
    /// Target distance between seam notches, mm.
    #[arg(long, default_value_t = 50.0, value_name = "MM")]
    pub notch_spacing_mm: f64,
    /// Clearance between panels on the fabric, mm.
    #[arg(long, default_value_t = 10.0, value_name = "MM")]
    pub gap_mm: f64,
    /// Skip the suspension stability map in the report (it samples 10 000
    /// hanging directions).
    #[arg(long)]
    pub no_stability_map: bool,
    /// Fail with exit code 5 (after writing) when the two sides of a seam differ
    /// by more than this, mm.
    #[arg(long, value_name = "MM")]
    pub max_seam_mismatch_mm: Option<f64>,
}

fn positive_mm(name: &str, v: f64) -> Result<f64, Failure> {
    if v.is_finite() && v > 0.0 {
        Ok(v * 1e-3)
    } else {
        Err(Failure::new(
            Exit::Usage,
            format!("--{name}"),
            format!("{v} is not a positive length"),
        ))
    }
}

fn design_failure(path: &Path, e: ModelError) -> Failure {
    let exit = match e {
        ModelError::Io { .. } => Exit::Io,
        _ => Exit::Invalid,
    };
    let msg = e.to_string();
    let shown = path.display().to_string();
    if msg.contains(&shown) {
        Failure { exit, message: msg }
    } else {
        Failure::new(exit, shown, msg)
    }
}

/// Run `export`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let params = ExportParams {
        pattern: PatternParams {
            seam_allowance: positive_mm("seam-allowance-mm", args.seam_allowance_mm)?,
            notch_spacing: positive_mm("notch-spacing-mm", args.notch_spacing_mm)?,
            layout: LayoutParams {
                fabric_width: positive_mm("fabric-width-mm", args.fabric_width_mm)?,
                gap: positive_mm("gap-mm", args.gap_mm)?,
                ..LayoutParams::default()
            },
            ..PatternParams::default()
        },
    };
    let bound = args
        .max_seam_mismatch_mm
        .map(|v| positive_mm("max-seam-mismatch-mm", v))
        .transpose()?;
    let design = Design::load(&args.design).map_err(|e| design_failure(&args.design, e))?;
    let shown = args.design.display().to_string();
    let input = pattern_input(&design).map_err(|e| Failure::new(Exit::Invalid, &shown, e))?;
    let target = design.mesh.to_trimesh();
    let name = args
        .design
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "design".into());
    let mut metrics = vec![Metric::new(
        "target surface area",
        format!("{:.4} m²", target.area()),
    )];
    if let Some(o) = &design.orientation {
        metrics.push(Metric::new(
            "hanging direction d",
            format!("({:.4}, {:.4}, {:.4})", o.up[0], o.up[1], o.up[2]),
        ));
        if let Some(phi) = o.stability {
            let note = if o.filtered == Some(true) {
                " (d is removed by the compactness filter: its suspended region is too elongated, not unstable)"
            } else {
                ""
            };
            metrics.push(Metric::new("stability Φ̂(d)", format!("{phi:.3}{note}")));
        }
    }
    let stability = if args.no_stability_map {
        Vec::new()
    } else {
        let map = StabilityMap::compute(&target, &MapParams::default())
            .map_err(|e| Failure::new(Exit::Invalid, format!("stability map of {shown}"), e))?;
        stability_samples(&map)
    };
    let out = args.out.clone().unwrap_or_else(|| {
        args.design
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    });
    let summary = export_to_dir(
        &out,
        &ExportInput {
            name: &name,
            pattern: &input,
            target: &target,
            predicted: None,
            stability: &stability,
            up: design.orientation.as_ref().map(|o| o.up),
            metrics: &metrics,
            plan: None,
            design: Some(&design),
            panel_study: &[],
            statics: None,
        },
        &params,
    )
    .map_err(|e| {
        let exit = if e.is_invalid_input() {
            Exit::Invalid
        } else {
            Exit::Io
        };
        Failure::new(exit, format!("export of {shown}"), e)
    })?;
    if summary.max_seam_mismatch_m > 5e-4 {
        tracing::warn!(
            "the two sides of a seam differ by up to {:.2} mm; the notches spread the ease evenly",
            summary.max_seam_mismatch_m * 1e3
        );
    }
    emit(ctx, &summary, |w| write_summary(w, &summary))?;
    match bound {
        Some(b) if summary.max_seam_mismatch_m > b => Err(Failure::new(
            Exit::BoundNotMet,
            "seam length mismatch",
            format!(
                "{:.3} mm exceeds --max-seam-mismatch-mm {:.3}",
                summary.max_seam_mismatch_m * 1e3,
                b * 1e3
            ),
        )),
        _ => Ok(()),
    }
}

fn write_summary(w: &mut dyn std::io::Write, s: &ExportSummary) -> std::io::Result<()> {
    writeln!(w, "panels            {}", s.panels)?;
    writeln!(
        w,
        "seams             {} (largest side mismatch {:.2} mm)",
        s.seams.len(),
        s.max_seam_mismatch_m * 1e3
    )?;
    writeln!(
        w,
        "fabric area       {:.4} m² inside the cut lines",
        s.fabric_area_m2
    )?;
    writeln!(
        w,
        "fabric used       {:.1} mm of a {:.0} mm wide roll ({:.1} % used)",
        s.fabric_length_m * 1e3,
        s.fabric_width_m * 1e3,
        100.0 * s.utilisation
    )?;
    for f in &s.files {
        writeln!(w, "wrote             {}", f.display())?;
    }
    Ok(())
}
