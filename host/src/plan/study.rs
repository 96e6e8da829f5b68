//! The panel study ([`super::PlanOptions::panel_study`]): the plan's own design stages — panels,
//! stability map, fill head (`--max-fill-head`), orientation search and
//! optimization, supports, seam fairing
//! and equalization and the solve of the written design — run once per panel
//! count, and the figures of each written design: the trade-off between panel
//! count (the cost of cutting and sewing) and deviation.
//!
//! **Split rows.** A count N of the study whose N − 1 is one too gets a
//! second row beside its fresh one: the written design of the N − 1 row with
//! the panel that carries the largest share of its deviation cut in two
//! ([`crate::panels::split`]) and re-optimized ([`split_step`]) — the step
//! between two counts that keeps every other panel, against a fresh
//! segmentation at the same count. A split that cannot be made (no straight
//! cut of any panel keeps the hard rules, or the split design cannot be
//! solved) gives no row and a warning in the plan's report; the study goes
//! on.

use super::error::PlanError;
use super::fallback::Best;
use super::options::PlanOptions;
use super::progress::{in_stage, Progress, Stage};
use super::stages::{design, panels, stability_map};
use super::written::{equalize_and_settle, write, Written};
use crate::design::optimize::{optimize_from, OptimizeError, OptimizeOptions, Optimized};
use crate::export::report::study::{Origin, StudyRow};
use crate::mesh::TriMesh;
use crate::model::Design;
use crate::panels::split::{split_worst, Split, SplitError, SplitParams};
use crate::panels::SeamSummary;
use nalgebra::{Point3, Unit, Vector3};
use std::time::Instant;

/// A written design and what the split step needs to continue from it: a
/// study row's, or the plan's own ([`super::PlanOutcome::written`]).
#[derive(Clone, Debug)]
pub struct WrittenDesign {
    /// The panel count asked for.
    pub requested: usize,
    /// The design as written.
    pub design: Design,
    /// Its full-fill equilibrium, m (one position per sewn vertex).
    pub equilibrium: Vec<Point3<f64>>,
    /// The orientation it hangs along.
    pub up: Unit<Vector3<f64>>,
    /// The optimizer's options it was made with (the fill head chosen).
    pub options: OptimizeOptions,
}

/// Why the split step made no design.
#[derive(Debug, thiserror::Error)]
pub enum SplitStepError {
    /// No panel could be cut.
    #[error("split: {0}")]
    Split(#[from] SplitError),
    /// The split design could not be solved at the start of its optimization.
    #[error("re-optimization: {0}")]
    Optimize(#[from] OptimizeError),
    /// The re-optimized design could not be written.
    #[error("{0}")]
    Written(#[from] PlanError),
}

/// What the split step made: the split and the re-optimized design as written.
pub struct SplitOutcome {
    /// The cut.
    pub split: Split,
    /// The re-optimization of the split design (its stop, iterations and
    /// forward solves).
    pub optimized: Optimized,
    /// The re-optimized design as the plan writes it: seams equalized (or as
    /// optimized where equalization cannot, or where the walk-back kept them)
    /// and solved again.
    pub written: Written,
}

/// The split step on `parent`: its worst panel cut in two (the panel keeps
/// its optimized flat coordinates but along the straightened cut, and every
/// other panel keeps its own), the split design optimized from its
/// orientation without strain compensation (its panels are optimized
/// already), the first solve warm started from the parent's equilibrium (the
/// split design's rest shapes are the parent's but at the cut), and the
/// result written as the plan writes its own design.
pub fn split_step(
    parent: &WrittenDesign,
    progress: &dyn Progress,
) -> Result<SplitOutcome, SplitStepError> {
    let split = split_worst(&parent.design, &parent.equilibrium, &SplitParams::default())?;
    // Strain compensation is the start of an optimization from naive panels;
    // these are optimized already.
    let mut options = parent.options.clone();
    options.compensate.passes = 0;
    let optimized = in_stage(progress, Stage::Optimization, || {
        optimize_from(
            &split.design,
            parent.up,
            Some(&parent.equilibrium),
            &options,
        )
    })?;
    let written = write(
        &optimized.design,
        &optimized.predicted,
        optimized.params.up,
        optimized.walk_back.seams_fallback,
        &parent.options,
        progress,
    )?;
    Ok(SplitOutcome {
        split,
        optimized,
        written,
    })
}

/// The study row of `written`.
fn figures(
    origin: Origin,
    requested: usize,
    reason: Option<String>,
    written: &Written,
    seconds: f64,
) -> StudyRow {
    let seams = SeamSummary::of(&written.design);
    StudyRow {
        origin,
        requested,
        panels: written.design.panels.len(),
        reason,
        seams: seams.count,
        seam_length_m: seams.total_length_m,
        max_fairness_error_m: seams.max_fairness_error_m,
        deviation: written.settled.deviation,
        wrinkle_area_fraction: written.settled.wrinkles.area_fraction,
        seconds,
    }
}

/// The split row of the study from `parent` (module doc), with the step's
/// wall seconds.
pub fn split_row(
    parent: &WrittenDesign,
    progress: &dyn Progress,
) -> Result<StudyRow, SplitStepError> {
    let t = Instant::now();
    let out = split_step(parent, progress)?;
    let share = out.split.shares[out.split.panel];
    let origin = Origin::Split {
        from: parent.requested,
        panel: out.split.panel,
        deviation_share: share.deviation_share,
        area_share: share.area_share,
        cut_length_m: out.split.cut_length_m,
    };
    Ok(figures(
        origin,
        parent.requested + 1,
        None,
        &out.written,
        t.elapsed().as_secs_f64(),
    ))
}

/// The design stages of `plan` at `count` panels on `working` (the plan's own,
/// in its order), the figures of the written design and the design as the
/// split step continues from it.
fn row(
    plan: &PlanOptions,
    count: usize,
    working: &TriMesh,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<(StudyRow, WrittenDesign), PlanError> {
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
    let row = figures(
        Origin::Fresh,
        count,
        designed.panel_report.notes.first().cloned(),
        &written,
        t.elapsed().as_secs_f64(),
    );
    let parent = WrittenDesign {
        requested: count,
        equilibrium: written.settled.equilibrium.positions.clone(),
        design: written.design,
        up: designed.found.best.params.up,
        options,
    };
    Ok((row, parent))
}

/// The study over `plan.panel_study` (empty: none), one fresh row per count
/// in the order given, each followed by its split row when the count below
/// it is in the study too (module doc); with the warning of each split that
/// could not be made.
pub(super) fn panel_study(
    plan: &PlanOptions,
    working: &TriMesh,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<(Vec<StudyRow>, Vec<String>), PlanError> {
    let counts = &plan.panel_study;
    let n = counts.len();
    let mut fresh = Vec::with_capacity(n);
    for (i, &count) in counts.iter().enumerate() {
        tracing::info!("panel study: {count} panels ({}/{n})", i + 1);
        fresh.push(row(plan, count, working, options, file, progress)?);
    }
    let mut rows = Vec::with_capacity(2 * n);
    let mut unsplit = Vec::new();
    for (row, _) in &fresh {
        rows.push(row.clone());
        let count = row.requested;
        let Some((_, parent)) = fresh.iter().find(|(r, _)| r.requested + 1 == count) else {
            continue;
        };
        tracing::info!(
            "panel study: {count} panels by splitting the {} panel design",
            count - 1
        );
        match split_row(parent, progress) {
            Ok(split) => rows.push(split),
            Err(e) => unsplit.push(format!(
                "panel study: no split row at {count} panels (from the {} panel design): {e}",
                count - 1
            )),
        }
    }
    Ok((rows, unsplit))
}
