//! The panel study ([`super::PlanOptions::panel_study`]): the plan's own design stages — panels,
//! stability map, fill head (`--max-fill-head`), orientation search and
//! optimization, supports, seam fairing
//! and equalization and the solve of the written design — run once per panel
//! count, and the figures of each written design: the trade-off between panel
//! count (the cost of cutting and sewing) and deviation.

use super::error::PlanError;
use super::fallback::Best;
use super::options::PlanOptions;
use super::progress::Progress;
use super::stages::{design, panels, stability_map};
use super::written::equalize_and_settle;
use crate::design::optimize::OptimizeOptions;
use crate::export::report::study::StudyRow;
use crate::mesh::TriMesh;
use crate::panels::SeamSummary;
use std::time::Instant;

/// The design stages of `plan` at `count` panels on `working` (the plan's own,
/// in its order) and the figures of the written design.
fn row(
    plan: &PlanOptions,
    count: usize,
    working: &TriMesh,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<StudyRow, PlanError> {
    let t = Instant::now();
    let plan = PlanOptions {
        panels: count,
        ..plan.clone()
    };
    let mut options = options.clone();
    let (panelled, panel_report) = panels(&plan, working, file, progress)?;
    let (sewn, map) = stability_map(&panelled, &options, file, progress)?;
    let (designed, _) = design(
        &plan,
        panelled,
        panel_report,
        sewn,
        map,
        &mut options,
        file,
        progress,
        &mut Best::Naive,
    )?;
    let written = equalize_and_settle(&designed, &options, progress)?;
    let seams = SeamSummary::of(&written.design);
    Ok(StudyRow {
        requested: count,
        panels: written.design.panels.len(),
        reason: designed.panel_report.notes.first().cloned(),
        seams: seams.count,
        seam_length_m: seams.total_length_m,
        max_fairness_error_m: seams.max_fairness_error_m,
        deviation: written.settled.deviation,
        wrinkle_area_fraction: written.settled.wrinkles.area_fraction,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// The study over `plan.panel_study` (empty: none), one row per count in the
/// order given.
pub(super) fn panel_study(
    plan: &PlanOptions,
    working: &TriMesh,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<Vec<StudyRow>, PlanError> {
    let n = plan.panel_study.len();
    plan.panel_study
        .iter()
        .enumerate()
        .map(|(i, &count)| {
            tracing::info!("panel study: {count} panels ({}/{n})", i + 1);
            row(plan, count, working, options, file, progress)
        })
        .collect()
}
