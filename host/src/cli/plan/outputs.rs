//! The files `formwork plan` writes: design.json, the predicted shape, the
//! patterns, the report and plan.json, every one rendered in memory first and
//! then all written together, so a failure of any leaves no new file behind.

use super::report::{metrics, Report};
use super::stages::Designed;
use super::written::{rig_plan, Written};
use super::Args;
use crate::cli::exit::{Exit, Failure};
use crate::cli::progress::spinner;
use formwork::design::optimize::OptimizeOptions;
use formwork::export::from_design::pattern_input;
use formwork::export::report::stability_samples;
use formwork::export::run::{
    render, write_rendered, ExportInput, ExportParams, ExportSummary, Predicted, Rendered,
};
use formwork::mesh::TriMesh;
use std::path::Path;

/// Every output of the written design rendered in memory, design.json first,
/// with `report`'s figures in the HTML report; the rig plan's partial-fill
/// solves run here.
pub(super) fn render_outputs(
    args: &Args,
    report: &Report,
    designed: &Designed,
    written: &Written,
    options: &OptimizeOptions,
) -> Result<Rendered, Failure> {
    let spin = spinner("rendering outputs");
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
    let rig_plan = rig_plan(&name, args, design, model, predicted, options)?;
    // The written design's own faces: an optimizer remesh gives it more than the
    // target has.
    let predicted_mesh = TriMesh {
        positions: predicted.clone(),
        faces: design.mesh.faces.clone(),
    };
    let stretches = model.principal_stretches(predicted);
    let tensions = model.principal_tensions(predicted);
    let input = pattern_input(design).map_err(|e| Failure::new(Exit::Io, "patterns", e))?;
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
        },
        &ExportParams::default(),
    )
    .map_err(|e| Failure::new(Exit::Io, "export", e))?;
    rendered
        .files
        .insert(0, ("design.json", design.to_json().into_bytes()));
    spin.finish_and_clear();
    Ok(rendered)
}

/// The rendered outputs written into `out` (created if missing), each checked
/// first and written atomically.
pub(super) fn write_outputs(out: &Path, rendered: Rendered) -> Result<ExportSummary, Failure> {
    let spin = spinner("writing");
    let summary =
        write_rendered(out, rendered).map_err(|e| Failure::new(Exit::Io, "writing", e))?;
    spin.finish_and_clear();
    Ok(summary)
}
