//! `plan --panel-study N,M,…`: the plan's own design stages — panels,
//! stability map, fill head (`--max-fill-head`), orientation search and
//! optimization, supports, seam fairing
//! and equalization and the solve of the written design — run once per panel
//! count, and the figures of each written design: the trade-off between panel
//! count (the cost of cutting and sewing) and deviation.

use super::stages::{fill_head, panels, search_orientation, stability_map, supports, Designed};
use super::written::equalize_and_settle;
use super::Args;
use crate::cli::exit::Failure;
use formwork::design::optimize::OptimizeOptions;
use formwork::export::report::study::StudyRow;
use formwork::mesh::TriMesh;
use formwork::panels::SeamSummary;
use std::time::Instant;

/// The design stages of `args` at `count` panels on `working` (the plan's own,
/// in its order) and the figures of the written design.
fn row(
    args: &Args,
    count: u32,
    working: &TriMesh,
    options: &OptimizeOptions,
    file: &str,
) -> Result<StudyRow, Failure> {
    let t = Instant::now();
    let mut args = args.clone();
    args.panels = count;
    let mut options = options.clone();
    let (panelled, panel_report) = panels(&args, working, file)?;
    let (sewn, map) = stability_map(&panelled, &options, file)?;
    let fill_head = fill_head(&args, &sewn, &map, &mut options, file)?;
    let found = search_orientation(&args, &panelled, &map, &options, file)?;
    let supported = supports(&args, &found.best, &options, file)?;
    let designed = Designed {
        sewn,
        map,
        found,
        supported,
        panel_report,
        fill_head,
    };
    let written = equalize_and_settle(&designed, &options)?;
    let seams = SeamSummary::of(&written.design);
    Ok(StudyRow {
        requested: count as usize,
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

/// The study over `args.panel_study` (empty: none), one row per count in the
/// order given.
pub(super) fn panel_study(
    args: &Args,
    working: &TriMesh,
    options: &OptimizeOptions,
    file: &str,
) -> Result<Vec<StudyRow>, Failure> {
    let n = args.panel_study.len();
    args.panel_study
        .iter()
        .enumerate()
        .map(|(i, &count)| {
            tracing::info!("panel study: {count} panels ({}/{n})", i + 1);
            row(args, count, working, options, file)
        })
        .collect()
}
