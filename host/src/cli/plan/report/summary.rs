//! `formwork plan`'s figures as text: the human summary on stdout and the report's
//! metric rows, with the lines they share (supports, starts, deviations in mm).

use super::super::checks::{pour_line, robustness_lines, walk_back_line};
use super::{Report, SupportsOut};
use formwork::design::optimize::figures::Deviation;
use formwork::design::optimize::search::{RunSummary, TwinSummary};
use formwork::design::optimize::StopReason;
use formwork::export::report::Metric;
use std::io::Write;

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

fn mm(d: &Deviation) -> String {
    format!("max {:.2} mm, mean {:.2} mm", d.max_m * 1e3, d.mean_m * 1e3)
}

/// One clause per start of the orientation search: where it began, its final
/// objective and the deviation it reached (or why it failed).
fn starts(runs: &[RunSummary]) -> String {
    runs.iter()
        .map(|run| {
            let [x, y, z] = run.start;
            let robust = match (run.robust, run.walked_back) {
                _ if run.stop == Some(StopReason::Outpaced) => {
                    ", stopped by the race: far behind another start".into()
                }
                (Some(true), 0) => String::new(),
                (Some(true), n) => format!(", {n} iterations walked back"),
                (Some(false), _) => ", near a snap-through".into(),
                (None, _) => String::new(),
            };
            let end = match (&run.deviation, &run.error) {
                (Some(d), _) => format!(
                    "objective {:.4e}, max {:.2} %, mean {:.2} %{robust}",
                    run.objective,
                    100.0 * d.max_rel_diag,
                    100.0 * d.mean_rel_diag
                ),
                (None, Some(e)) => format!("failed: {e}"),
                (None, None) => "failed".into(),
            };
            format!("d₀ ({x:+.2}, {y:+.2}, {z:+.2}): {end}")
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// One clause per start skipped as a symmetric twin: where it is and whose
/// image it is.
fn twins(twins: &[TwinSummary]) -> String {
    twins
        .iter()
        .map(|t| {
            let ([x, y, z], [a, b, c]) = (t.start, t.twin_of);
            format!("d₀ ({x:+.2}, {y:+.2}, {z:+.2}): a symmetry of the target maps ({a:+.2}, {b:+.2}, {c:+.2}) onto it")
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The report's metric rows.
pub(in crate::cli::plan) fn metrics(r: &Report) -> Vec<Metric> {
    let mut out = vec![
        Metric::new(
            "objective",
            format!(
                "{:.4e} → {:.4e} (written design {:.4e})",
                r.objective.initial, r.objective.final_, r.objective.written
            ),
        ),
        Metric::new("deviation (naive panels)", mm(&r.deviation.naive)),
        Metric::new("deviation (optimized)", mm(&r.deviation.optimized)),
    ];
    if let Some(line) = walk_back_line(&r.walk_back) {
        out.push(Metric::new("robustness (optimized)", line));
    }
    out.extend([
        Metric::new("deviation (written design)", mm(&r.deviation.final_)),
        Metric::new(
            "stability Φ(d), Φ̂(d)",
            format!("{:+.3}, {}", r.stability.phi, r.stability.describe()),
        ),
        Metric::new("physics", r.physics.describe()),
        Metric::new("starts (best first)", starts(&r.runs)),
    ]);
    if !r.twins.is_empty() {
        out.push(Metric::new("starts skipped as twins", twins(&r.twins)));
    }
    if let Some(s) = &r.supports {
        out.push(Metric::new("deviation without supports", mm(&s.without)));
        out.push(Metric::new("deviation with supports", mm(&s.with)));
        out.extend(support_lines(s).into_iter().map(|(k, v)| Metric::new(k, v)));
    }
    out.push(Metric::new(
        "wrinkle-prone area",
        format!(
            "{:.1} % (§8.6); not taut under the tension field {:.1} %",
            100.0 * r.wrinkle_area_fraction,
            100.0 * r.not_taut_area_fraction
        ),
    ));
    out.extend(
        robustness_lines(&r.robustness)
            .into_iter()
            .map(|(k, v)| Metric::new(k, v)),
    );
    out.extend(r.pour.as_ref().map(|p| Metric::new("pour", pour_line(p))));
    out
}

pub(in crate::cli::plan) fn write_human(w: &mut dyn Write, r: &Report) -> std::io::Result<()> {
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
