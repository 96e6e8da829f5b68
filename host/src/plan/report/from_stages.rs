//! The report assembled from what plan's stages produced, before the outputs
//! are rendered: its warnings, files and the last two timings are filled in
//! after.

use super::{
    supports_out, DeviationOut, EqualizationOut, ObjectiveOut, OrientationOut, PanelCountOut,
    PhysicsOut, PlanReport, Seconds, StabilityOut,
};
use crate::design::optimize::figures::Deviation;
use crate::design::optimize::OptimizeOptions;
use crate::design::sphere::to_angles;
use crate::mesh::TriMesh;
use crate::plan::stages::Designed;
use crate::plan::written::{Checks, Written};

impl PlanReport {
    /// The report of the plan of `file` on the working mesh `working`: the
    /// optimizer's figures from `designed`, every final one from the design as
    /// `written` and its `checks`; `seconds` (s) holds the stages run so far.
    pub(in crate::plan) fn new(
        file: &str,
        working: &TriMesh,
        options: &OptimizeOptions,
        designed: &Designed,
        written: &Written,
        checks: Checks,
        seconds: Seconds,
    ) -> Self {
        let found = &designed.found;
        let best = &found.best;
        let up = best.params.up;
        let (theta, phi) = to_angles(&up);
        let settled = &written.settled;
        let sewn = &designed.sewn;
        let sewn_bvh = crate::mesh::Bvh::new(sewn);
        let (_, last_predicted) = designed.last();
        Self {
            file: file.to_string(),
            vertices: working.positions.len(),
            faces: working.faces.len(),
            diag_m: working.diag(),
            panels: written.design.panels.len(),
            panel_count: PanelCountOut::new(&designed.panel_report),
            orientation: OrientationOut {
                up: [up.x, up.y, up.z],
                polar_rad: theta,
                azimuth_rad: phi,
                polar_deg: theta.to_degrees(),
                azimuth_deg: phi.to_degrees(),
            },
            stability: StabilityOut::new(&found.stability, &designed.map),
            physics: PhysicsOut::new(&options.physical),
            objective: ObjectiveOut {
                initial: best.initial_objective,
                final_: best.final_objective,
                initial_terms: best.initial_terms.into(),
                final_terms: best.final_terms.into(),
                written: settled.objective,
                written_terms: settled.terms.into(),
                weights: options.weights.into(),
                deviation_power: options.weights.deviation_power,
            },
            deviation: DeviationOut {
                naive: best.naive_deviation,
                compensated: best.compensated_deviation,
                optimized: best.deviation,
                before_equalization: Deviation::measure(sewn, &sewn_bvh, last_predicted),
                final_: settled.deviation,
            },
            seam_mismatch_max_m: written.equalization.mismatch_after_m,
            seams: crate::panels::SeamSummary::of(&written.design),
            fairing: written.fairing.clone(),
            equalization: EqualizationOut {
                report: written.equalization.clone(),
                fallback: written.seams_fallback,
                failed: written.equalize_failed.clone(),
                warm_started: settled.warm_started,
                shape_moved_m: settled.moved_m,
                newton_iterations: settled.equilibrium.stats.iterations,
            },
            wrinkle_area_fraction: settled.wrinkles.area_fraction,
            not_taut_area_fraction: settled.not_taut_area_fraction,
            wrinkle_area_fraction_optimized: best.wrinkle_area_fraction,
            iterations: best.iterations,
            forward_solves: best.forward_solves,
            stop: best.stop,
            remeshes: best.remeshes.len(),
            remeshes_kept: best.remeshes.iter().filter(|r| r.kept).count(),
            orientation_holds: best.orientation_holds,
            compensation: best.compensation.clone(),
            walk_back: best.walk_back.clone(),
            runs: found.runs.clone(),
            twins: found.twins.clone(),
            supports: designed
                .supported
                .as_ref()
                .map(|s| supports_out(s, settled, sewn, &sewn_bvh)),
            robustness: checks.robustness,
            pour: checks.pour,
            statics: checks.statics,
            fill_head_choice: designed.fill_head.clone(),
            panel_study: None,
            warnings: Vec::new(),
            files: Vec::new(),
            seconds,
        }
    }
}
