//! The best design a plan has when a stage after the panels fails: written all
//! the same, with the reason, so that a plan whose starting design cannot be
//! solved, or that cannot meet its own checks, still gives its user the panels
//! it made (the naive ones when nothing better was reached). The fallback has
//! no predicted shape and no rig plan: nothing it writes can be hung on the rig.

use super::error::{ErrorKind, PlanError};
use super::progress::{in_stage, Progress, Stage};
use super::report::{PanelCountOut, Seconds};
use super::Start;
use crate::design::optimize::figures::Deviation;
use crate::export::from_design::pattern_input;
use crate::export::report::{stability_samples, Metric};
use crate::export::run::{render, ExportInput, ExportParams, Rendered};
use crate::model::Design;
use nalgebra::{Unit, Vector3};
use serde::Serialize;

/// Which design a fallback writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BestDesign {
    /// The naive panels: flattened from the target, not optimized.
    Naive,
    /// The orientation search's best design, before supports.
    Optimized,
    /// The supports stage's design, before seam equalization.
    Supported,
}

impl BestDesign {
    /// The design's name in a sentence ("the …").
    pub fn describe(self) -> &'static str {
        match self {
            Self::Naive => "naive design (flattened, not optimized)",
            Self::Optimized => "optimized design (before supports)",
            Self::Supported => "supported design (before seam equalization)",
        }
    }
}

/// The best design reached so far, as the stages hand it on.
pub(super) enum Best {
    /// Nothing past the naive panels of [`Start`].
    Naive,
    /// A design the search or the supports stage solved.
    Solved {
        /// Which one.
        which: BestDesign,
        /// The design.
        design: Box<Design>,
        /// Its hanging direction.
        up: Unit<Vector3<f64>>,
        /// Its predicted shape's deviation from the target.
        deviation: Deviation,
    },
}

/// The stage that failed and why.
#[derive(Clone, Debug, Serialize)]
pub struct Failed {
    /// The stage's label ([`Stage::label`]).
    pub stage: &'static str,
    /// The kind of failure (its exit code).
    pub kind: ErrorKind,
    /// The failure, as the command line prints it.
    pub reason: String,
}

/// The report of a plan that stopped after its panels: what failed, and the
/// design written instead.
#[derive(Serialize)]
pub struct FallbackReport {
    /// The model's name.
    pub file: String,
    /// Vertices of the working mesh.
    pub vertices: usize,
    /// Faces of the working mesh.
    pub faces: usize,
    /// Bounding-box diagonal of the working mesh, m.
    pub diag_m: f64,
    /// Panels of the design written.
    pub panels: usize,
    /// The panel stage's figures.
    pub panel_count: PanelCountOut,
    /// The stage that failed and why.
    pub failed: Failed,
    /// The design written.
    pub written: BestDesign,
    /// Its hanging direction (null for the naive design).
    pub up: Option<[f64; 3]>,
    /// Its predicted shape's deviation from the target (null for the naive
    /// design, which was never solved).
    pub deviation: Option<Deviation>,
    /// The warning that says what was written instead.
    pub warnings: Vec<String>,
    /// The files written.
    pub files: Vec<String>,
    /// Wall time of the stages that ran, s.
    pub seconds: Seconds,
}

/// The fallback report and outputs of the plan of `file` from `start`, stopped
/// by `error` with `best` the best design reached; `seconds` holds the stages
/// that ran.
pub(super) fn fallback(
    file: &str,
    start: &Start,
    best: Best,
    error: &PlanError,
    seconds: Seconds,
    progress: &dyn Progress,
) -> Result<(FallbackReport, Rendered), PlanError> {
    let (which, design, up, deviation) = match best {
        Best::Naive => (BestDesign::Naive, start.design.clone(), None, None),
        Best::Solved {
            which,
            design,
            up,
            deviation,
        } => (which, *design, Some([up.x, up.y, up.z]), Some(deviation)),
    };
    let failed = Failed {
        stage: error.stage().label(),
        kind: error.kind(),
        reason: error.to_string(),
    };
    let warning = format!(
        "the plan stopped at {}: {}; the {} is written instead, without a predicted shape or a rig plan",
        failed.stage,
        failed.reason,
        which.describe()
    );
    tracing::warn!("{warning}");
    let mut metrics = vec![
        Metric::new(
            "plan stopped",
            format!("{}: {}", failed.stage, failed.reason),
        ),
        Metric::new("design written", which.describe()),
    ];
    if let Some(d) = &deviation {
        metrics.push(Metric::new(
            "deviation (design written)",
            format!("max {:.2} mm, mean {:.2} mm", d.max_m * 1e3, d.mean_m * 1e3),
        ));
    }
    let name = file.rsplit('/').next().unwrap_or("model").to_string();
    let rendered = in_stage(progress, Stage::Outputs, || {
        let input = pattern_input(&design).map_err(PlanError::Patterns)?;
        let mut rendered = render(
            &ExportInput {
                name: &name,
                pattern: &input,
                target: &start.sewn,
                predicted: None,
                stability: &stability_samples(&start.map),
                up,
                metrics: &metrics,
                plan: None,
                design: Some(&design),
                panel_study: &[],
                statics: None,
            },
            &ExportParams::default(),
        )
        .map_err(PlanError::Export)?;
        rendered
            .files
            .insert(0, ("design.json", design.to_json().into_bytes()));
        Ok::<_, PlanError>(rendered)
    })?;
    let report = FallbackReport {
        file: file.to_string(),
        vertices: start.working.positions.len(),
        faces: start.working.faces.len(),
        diag_m: start.working.diag(),
        panels: design.panels.len(),
        panel_count: PanelCountOut::new(&start.panel_report),
        failed,
        written: which,
        up,
        deviation,
        warnings: vec![warning],
        files: Vec::new(),
        seconds,
    };
    Ok((report, rendered))
}
