//! A plan's figures as text: the report's metric rows, and the lines they share
//! with the command line's summary (supports, starts, twins).

use super::super::checks::{pour_line, robustness_lines, walk_back_line};
use super::{PlanReport, SupportsOut};
use crate::design::optimize::figures::Deviation;
use crate::design::optimize::search::{RunSummary, TwinSummary};
use crate::design::optimize::StopReason;
use crate::export::report::Metric;

/// One row per support of the written design: its name and its figures.
pub fn support_lines(s: &SupportsOut) -> Vec<(String, String)> {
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
pub fn starts(runs: &[RunSummary]) -> String {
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
pub fn twins(twins: &[TwinSummary]) -> String {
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
pub fn metrics(r: &PlanReport) -> Vec<Metric> {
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
