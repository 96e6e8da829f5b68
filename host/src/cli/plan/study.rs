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
use formwork::design::optimize::figures::Deviation;
use formwork::design::optimize::OptimizeOptions;
use formwork::mesh::TriMesh;
use formwork::panels::SeamSummary;
use serde::Serialize;
use std::time::Instant;

/// One count of the study: the design `formwork plan --panels N` writes.
#[derive(Clone, Debug, Serialize)]
pub(super) struct StudyRow {
    /// The count asked for (`--panels`).
    pub requested: usize,
    /// Panels of the written design.
    pub panels: usize,
    /// Why `panels` differs from `requested` (null when it does not).
    pub reason: Option<String>,
    /// Seams of the written design.
    pub seams: usize,
    /// Total seam length on the sewn surface, m.
    pub seam_length_m: f64,
    /// Largest distance of a sew-line vertex from a smooth curve, m.
    pub max_fairness_error_m: f64,
    /// Deviation of the written design's predicted shape from the target.
    pub deviation: Deviation,
    /// Wrinkle-prone share of the written design's deformed area (§8.6).
    pub wrinkle_area_fraction: f64,
    /// Wall time of the count's stages, s.
    pub seconds: f64,
}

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
