//! The plan: the whole inverse design of one model, as `formwork plan` runs it
//! and as tests and benches call it.
//!
//! [`plan`] takes the intake mesh and [`PlanOptions`] through every stage —
//! working mesh → panels → stability map → fill head → orientation search and
//! optimization → supports (each followed by re-optimization) → seam
//! equalization and the solve of the written design
//! ([`crate::design::optimize::written`]) → the robustness, pour and statics checks of
//! the written design → the outputs (design.json, the predicted shape, the
//! patterns, the report, plan.json with the rig plan) rendered in memory — and
//! returns a [`PlanOutcome`]: the report and the rendered files.
//! [`PlanOutcome::write`] then writes every file together (each checked first
//! and written atomically), so a failure of any stage leaves no new file
//! behind. The library never prints: stages are announced through
//! [`Progress`], and the caller renders the report.

mod checks;
mod error;
mod fallback;
mod fill_head;
mod options;
mod outputs;
mod progress;
mod report;
mod stages;
mod study;
mod written;

pub use error::{ErrorKind, PlanError};
pub use fallback::{BestDesign, Failed, FallbackReport};
pub use fill_head::{
    decisive, FillHeadChoice, HeadComparison, DECISIVE_SHARE, HEAD_AREA_THRESHOLD,
};
pub use options::{FillHead, PlanOptions, Waypoints, DEFAULT_MAX_FILL_HEAD_M};
pub use progress::{Progress, Quiet, Stage};
pub use report::{
    metrics, pour_line, robustness_lines, starts, support_lines, twins, walk_back_line,
    DeviationOut, EqualizationOut, ObjectiveOut, OrientationOut, PanelCountOut, PhysicsOut,
    PlanReport, Seconds, StabilityOut, SupportsOut, TermsOut,
};
pub use study::{split_row, split_step, SplitOutcome, SplitStepError, WrittenDesign};
pub use written::Written;

use crate::design::stability_map::StabilityMap;
use crate::export::run::Rendered;
use crate::mesh::intake::Loaded;
use crate::mesh::{remesh, TriMesh};
use crate::model::Design;
use crate::panels::PanelReport;
use fallback::Best;
use outputs::{render_outputs, write_outputs};
use progress::in_stage;
use report::warnings;
use stages::{design, panels, stability_map};
use std::path::Path;
use std::time::Instant;
use written::{check_written, equalize_and_settle};

/// Why a plan falls short of what it was asked for; its files are written all
/// the same.
#[derive(Clone, Debug, PartialEq)]
pub enum Shortfall {
    /// The written design deviates more than
    /// [`PlanOptions::max_deviation_m`] (exit code 5).
    DeviationBound {
        /// Its largest deviation, m.
        max_m: f64,
        /// The bound, m.
        bound_m: f64,
    },
    /// A stage failed and the best design reached was written instead
    /// ([`FallbackReport`]; the exit code of `kind`).
    Failed {
        /// The kind of failure.
        kind: ErrorKind,
        /// The failure.
        reason: String,
        /// The design written instead.
        written: BestDesign,
    },
}

/// A plan's report: the full one, or the fallback's when a stage failed.
/// Serialized as the object itself (`formwork plan --json`).
#[derive(serde::Serialize)]
#[serde(untagged)]
pub enum Report {
    /// Every stage ran.
    Planned(Box<PlanReport>),
    /// A stage failed; the best design reached was written instead.
    Fallback(Box<FallbackReport>),
}

impl Report {
    fn files_and_seconds(&mut self) -> (&mut Vec<String>, &mut Seconds) {
        match self {
            Self::Planned(r) => (&mut r.files, &mut r.seconds),
            Self::Fallback(r) => (&mut r.files, &mut r.seconds),
        }
    }
}

/// What a plan made: its report and every output rendered in memory (of the
/// best design reached, when a stage failed: [`Shortfall::Failed`]).
pub struct PlanOutcome {
    /// The report (`formwork plan --json`); `files` and the last timings are
    /// filled in by [`PlanOutcome::write`].
    pub report: Report,
    /// Every output, design.json first.
    pub rendered: Rendered,
    /// Why the plan falls short, if it does.
    pub shortfall: Option<Shortfall>,
    /// The written design as the panel study's split step continues from it
    /// ([`split_step`]); None when a stage failed and the best design reached
    /// was written instead.
    pub written: Option<WrittenDesign>,
    started: Instant,
}

impl PlanOutcome {
    /// Writes every output into `out` (created if missing), each checked first
    /// and written atomically, and returns the report with the files written
    /// and the write and total seconds filled in.
    pub fn write(self, out: &Path, progress: &dyn Progress) -> Result<Report, PlanError> {
        let mut report = self.report;
        let (summary, write_s) = timed(|| write_outputs(out, self.rendered, progress))?;
        let (files, seconds) = report.files_and_seconds();
        seconds.write = write_s;
        seconds.total = self.started.elapsed().as_secs_f64();
        *files = summary
            .files
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        Ok(report)
    }
}

/// The plan's first stages on a model: its working mesh, its panels (the
/// naive design every later stage starts from), the sewn target and the
/// stability map the orientation search samples its starts from.
pub struct Start {
    /// The intake mesh remeshed to the working resolution, m.
    pub working: TriMesh,
    /// The panels of the working mesh, flattened (the naive design).
    pub design: Design,
    /// The panel stage's figures.
    pub panel_report: PanelReport,
    /// The panelled target as sewn: every deviation's target.
    pub sewn: TriMesh,
    /// The stability map of `sewn` at the plan's suspension band.
    pub map: StabilityMap,
    /// Wall seconds of the working mesh, the panels and the map.
    seconds: [f64; 3],
}

/// The first stages of [`plan`] on `model` with `options`: the working mesh,
/// the panels and the stability map.
pub fn start(
    model: &Loaded,
    options: &PlanOptions,
    progress: &dyn Progress,
) -> Result<Start, PlanError> {
    let file = &model.file;
    // The working mesh: the intake mesh remeshed to the working resolution
    // (about 3000 vertices by default), so coarse CAD exports get usable
    // triangles.
    let (working, working_s) = timed(|| {
        in_stage(progress, Stage::WorkingMesh, || {
            let r = remesh(&model.mesh, &options.working).map_err(|e| e.in_file(file))?;
            tracing::info!(
                vertices = r.mesh.positions.len(),
                target_edge_m = r.target_edge,
                hausdorff_m = r.hausdorff,
                "working mesh"
            );
            Ok(r.mesh)
        })
    })?;
    let ((design, panel_report), panels_s) = timed(|| panels(options, &working, file, progress))?;
    let optimize = options.optimize_options(working.diag());
    let ((sewn, map), map_s) = timed(|| stability_map(&design, &optimize, file, progress))?;
    if let (Some(_), FillHead::Given(head_m)) = (map.opening(), options.fill_head) {
        if head_m > 0.0 {
            return Err(PlanError::HeadOnOpening {
                file: file.clone(),
                head_m,
            });
        }
    }
    Ok(Start {
        working,
        design,
        panel_report,
        sewn,
        map,
        seconds: [working_s, panels_s, map_s],
    })
}

/// Plans `model` (the intake mesh, in metres) with `options`: every stage and
/// every output in memory (module doc), stages announced to `progress`. The
/// report's `seconds.load` is left 0 for the caller that loaded the model.
///
/// When a stage after the panels fails on a solve or a check (the starting
/// design cannot be solved, a support's re-optimization or the written
/// design's solve does not converge, the rig plan fails its own checks), the
/// outcome is the best design reached instead — the naive panels when nothing
/// better was — with the reason in its report and
/// [`Shortfall::Failed`] (the module `fallback`). Other failures (the model is
/// rejected, an option is out of range, an output cannot be rendered) are
/// errors.
pub fn plan(
    model: &Loaded,
    options: &PlanOptions,
    progress: &dyn Progress,
) -> Result<PlanOutcome, PlanError> {
    let started = Instant::now();
    let start = start(model, options, progress)?;
    let [working_mesh, panels, orientation] = start.seconds;
    let mut seconds = Seconds {
        working_mesh,
        panels,
        orientation,
        ..Seconds::default()
    };
    let mut best = Best::Naive;
    match finish(model, options, &start, &mut best, &mut seconds, progress) {
        Ok((report, rendered, written)) => {
            let last = &report.deviation.final_;
            let shortfall = match options.max_deviation_m {
                Some(bound_m) if last.max_m > bound_m => Some(Shortfall::DeviationBound {
                    max_m: last.max_m,
                    bound_m,
                }),
                _ => None,
            };
            Ok(PlanOutcome {
                report: Report::Planned(Box::new(report)),
                rendered,
                shortfall,
                written: Some(written),
                started,
            })
        }
        Err(e) if e.keeps_best() => {
            let (report, rendered) =
                fallback::fallback(&model.file, &start, best, &e, seconds, progress)?;
            let shortfall = Some(Shortfall::Failed {
                kind: report.failed.kind,
                reason: report.failed.reason.clone(),
                written: report.written,
            });
            Ok(PlanOutcome {
                report: Report::Fallback(Box::new(report)),
                rendered,
                shortfall,
                written: None,
                started,
            })
        }
        Err(e) => Err(e),
    }
}

/// The stages of [`plan`] after [`start`], handing the best design reached to
/// `best` and each stage's wall time to `seconds`; with the written design as
/// the split step continues from it.
fn finish(
    model: &Loaded,
    options: &PlanOptions,
    start: &Start,
    best: &mut Best,
    seconds: &mut Seconds,
    progress: &dyn Progress,
) -> Result<(PlanReport, Rendered, WrittenDesign), PlanError> {
    let file = &model.file;
    let working = &start.working;
    let mut optimize = options.optimize_options(working.diag());
    let ((study, unsplit), study_s) =
        timed(|| study::panel_study(options, working, &optimize, file, progress))?;
    seconds.panel_study = study_s;
    let (designed, stage_s) = design(
        options,
        start.design.clone(),
        start.panel_report.clone(),
        start.sewn.clone(),
        start.map.clone(),
        &mut optimize,
        file,
        progress,
        best,
    )?;
    [seconds.statics, seconds.optimization, seconds.supports] = stage_s;
    let (written, equalization_s) = timed(|| equalize_and_settle(&designed, &optimize, progress))?;
    seconds.equalization = equalization_s;
    let mut checks = check_written(options, working, &designed, &written, &optimize, progress)?;
    let statics_map = std::mem::take(&mut checks.statics_map);
    seconds.robustness = checks.robustness_s;
    seconds.pour = checks.pour_s;
    seconds.statics += checks.statics_s;
    let mut report = PlanReport::new(
        file,
        working,
        &optimize,
        &designed,
        &written,
        checks,
        seconds.clone(),
    );
    report.panel_study = (!options.panel_study.is_empty()).then_some(study);
    report.warnings = warnings(
        &report,
        &designed.sewn,
        &written.settled.equilibrium.positions,
    );
    report.warnings.extend(unsplit);
    for w in &report.warnings {
        tracing::warn!("{w}");
    }
    let (rendered, outputs_s) = timed(|| {
        render_outputs(
            options,
            &report,
            &designed,
            &written,
            &statics_map,
            &optimize,
            progress,
        )
    })?;
    report.seconds.outputs = outputs_s;
    let written = WrittenDesign {
        requested: options.panels,
        design: written.design,
        equilibrium: written.settled.equilibrium.positions,
        up: designed.found.best.params.up,
        options: optimize,
    };
    Ok((report, rendered, written))
}

/// One stage run and timed: its result and its wall time, s (the report's
/// `seconds`).
fn timed<T>(stage: impl FnOnce() -> Result<T, PlanError>) -> Result<(T, f64), PlanError> {
    let t = Instant::now();
    let out = stage()?;
    Ok((out, t.elapsed().as_secs_f64()))
}
