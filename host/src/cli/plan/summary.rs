//! `formwork plan`'s human summary on stdout: the report's figures in lines,
//! the supports and the checks as the report's metric rows give them.

use formwork::design::optimize::figures::Deviation;
use formwork::plan::{
    pour_line, robustness_lines, support_lines, walk_back_line, FallbackReport, PlanReport, Report,
};
use std::io::Write;

/// The summary of `r`: the full plan's, or the fallback's.
pub(super) fn write_report(w: &mut dyn Write, r: &Report) -> std::io::Result<()> {
    match r {
        Report::Planned(r) => write_human(w, r),
        Report::Fallback(r) => write_fallback(w, r),
    }
}

/// The summary of a plan that stopped: what failed, the design written
/// instead, its warning and files.
fn write_fallback(w: &mut dyn Write, r: &FallbackReport) -> std::io::Result<()> {
    writeln!(
        w,
        "{}: {} vertices, {} panels, diagonal {:.3} m",
        r.file, r.vertices, r.panels, r.diag_m
    )?;
    writeln!(w, "stopped       {}: {}", r.failed.stage, r.failed.reason)?;
    writeln!(w, "written       the {}", r.written.describe())?;
    if let Some(d) = &r.deviation {
        writeln!(
            w,
            "deviation     max {:.2} mm, mean {:.2} mm",
            d.max_m * 1e3,
            d.mean_m * 1e3
        )?;
    }
    for warning in &r.warnings {
        writeln!(w, "warning: {warning}")?;
    }
    for f in &r.files {
        writeln!(w, "wrote {f}")?;
    }
    Ok(())
}

/// The summary of `r`, one figure a line, then its warnings and files.
fn write_human(w: &mut dyn Write, r: &PlanReport) -> std::io::Result<()> {
    writeln!(
        w,
        "{}: {} vertices, {} panels, diagonal {:.3} m",
        r.file, r.vertices, r.panels, r.diag_m
    )?;
    writeln!(
        w,
        "orientation   d = ({:+.3}, {:+.3}, {:+.3})  θ {:.1}°  φ {:.1}°  Φ {:+.3}  Φ̂ {}",
        r.orientation.up[0],
        r.orientation.up[1],
        r.orientation.up[2],
        r.orientation.polar_deg,
        r.orientation.azimuth_deg,
        r.stability.phi,
        r.stability.describe()
    )?;
    writeln!(w, "physics       {}", r.physics.describe())?;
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
    if let Some(line) = walk_back_line(&r.walk_back) {
        writeln!(w, "robust (opt.) {line}")?;
    }
    if let Some(s) = &r.supports {
        writeln!(w, "unsupported   {}", dev(&s.without))?;
        writeln!(w, "supported     {}", dev(&s.with_before_equalization))?;
    }
    writeln!(w, "written       {}", dev(&r.deviation.final_))?;
    if let Some(s) = &r.supports {
        for (k, v) in support_lines(s) {
            writeln!(w, "{k:<13} {v}")?;
        }
    }
    writeln!(
        w,
        "objective     {:.4e} → {:.4e} in {} iterations, {} forward solves ({:?}); written design {:.4e}",
        r.objective.initial,
        r.objective.final_,
        r.iterations,
        r.forward_solves,
        r.stop,
        r.objective.written
    )?;
    if r.equalization.fallback {
        writeln!(
            w,
            "seams         mismatch {:.3} mm, left as optimized (equalized, the design lies near a snap-through); wrinkle-prone area {:.1} %",
            r.seam_mismatch_max_m * 1e3,
            100.0 * r.wrinkle_area_fraction
        )?;
    } else {
        writeln!(
        w,
        "seams         mismatch {:.3} → {:.2e} mm (sew lines moved ≤ {:.3} mm, shape ≤ {:.3} mm); wrinkle-prone area {:.1} %",
        r.equalization.report.mismatch_before_m * 1e3,
        r.seam_mismatch_max_m * 1e3,
        r.equalization.report.max_move_m * 1e3,
        r.equalization.shape_moved_m * 1e3,
        100.0 * r.wrinkle_area_fraction
    )?;
    }
    for (k, v) in robustness_lines(&r.robustness) {
        writeln!(w, "{k:<13} {v}")?;
    }
    if let Some(p) = &r.pour {
        writeln!(w, "pour          {}", pour_line(p))?;
    }
    let s = &r.seconds;
    writeln!(
        w,
        "seconds       load {:.2}, panels {:.2}, orientation {:.2}, optimization {:.2}, supports {:.2}, equalization {:.2}, robustness {:.2}, pour {:.2}, outputs {:.2}, write {:.2}, total {:.2}",
        s.load,
        s.panels,
        s.orientation,
        s.optimization,
        s.supports,
        s.equalization,
        s.robustness,
        s.pour,
        s.outputs,
        s.write,
        s.total
    )?;
    for warning in &r.warnings {
        writeln!(w, "warning: {warning}")?;
    }
    for f in &r.files {
        writeln!(w, "wrote {f}")?;
    }
    Ok(())
}
