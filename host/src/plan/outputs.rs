//! The files a plan writes: design.json, the predicted shape, the patterns,
//! the report and plan.json, every one rendered in memory first and then all
//! written together, so a failure of any leaves no new file behind.

use super::error::PlanError;
use super::options::PlanOptions;
use super::progress::{in_stage, Progress, Stage};
use super::report::{metrics, PlanReport};
use super::stages::Designed;
use super::written::{rig_plan, Written};
use crate::design::optimize::OptimizeOptions;
use crate::export::from_design::pattern_input;
use crate::export::report::stability_samples;
use crate::export::run::{
    render, write_rendered, ExportInput, ExportParams, ExportSummary, Predicted, Rendered,
};
use crate::mesh::TriMesh;
use std::path::Path;

/// Every output of the written design rendered in memory, design.json first,
/// with `report`'s figures in the HTML report and the statics map (per vertex of
/// the sewn target, Pa) on the sewn target;
/// the rig plan's partial-fill solves run here.
pub(super) fn render_outputs(
    plan: &PlanOptions,
    report: &PlanReport,
    designed: &Designed,
    written: &Written,
    statics_map: &[f64],
    options: &OptimizeOptions,
    progress: &dyn Progress,
) -> Result<Rendered, PlanError> {
    in_stage(progress, Stage::Outputs, || {
        render_in_memory(plan, report, designed, written, statics_map, options)
    })
}

fn render_in_memory(
    plan: &PlanOptions,
    report: &PlanReport,
    designed: &Designed,
    written: &Written,
    statics_map: &[f64],
    options: &OptimizeOptions,
) -> Result<Rendered, PlanError> {
    let name = report
        .file
        .rsplit('/')
        .next()
        .unwrap_or("model")
        .to_string();
    let design = &written.design;
    let model = &written.settled.model;
    let predicted = &written.settled.equilibrium.positions;
    let up = designed.found.best.params.up;
    let rig_plan = rig_plan(&name, plan, design, model, predicted, options)?;
    // The written design's own faces: an optimizer remesh gives it more than the
    // target has.
    let predicted_mesh = TriMesh {
        positions: predicted.clone(),
        faces: design.mesh.faces.clone(),
    };
    let stretches = model.principal_stretches(predicted);
    let tensions = model.principal_tensions(predicted);
    let input = pattern_input(design).map_err(PlanError::Patterns)?;
    let metrics = metrics(report);
    let mut rendered = render(
        &ExportInput {
            name: &name,
            pattern: &input,
            target: &designed.sewn,
            predicted: Some(Predicted {
                mesh: &predicted_mesh,
                stretches: &stretches,
                tensions: &tensions,
            }),
            stability: &stability_samples(&designed.map),
            up: Some([up.x, up.y, up.z]),
            metrics: &metrics,
            plan: Some(&rig_plan),
            design: Some(design),
            panel_study: report.panel_study.as_deref().unwrap_or_default(),
            statics: Some(statics_map),
        },
        &ExportParams::default(),
    )
    .map_err(PlanError::Export)?;
    rendered
        .files
        .insert(0, ("design.json", design.to_json().into_bytes()));
    Ok(rendered)
}

/// The rendered outputs written into `out` (created if missing), each checked
/// first and written atomically.
pub(super) fn write_outputs(
    out: &Path,
    rendered: Rendered,
    progress: &dyn Progress,
) -> Result<ExportSummary, PlanError> {
    in_stage(progress, Stage::Write, || {
        write_rendered(out, rendered).map_err(PlanError::Write)
    })
}
