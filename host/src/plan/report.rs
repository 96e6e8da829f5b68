//! What a plan reports: the object `formwork plan --json` prints (assembled
//! from the stages' results in `from_stages`), the caster's description of the
//! worst spot, the warnings (in `warnings`), and the report's metric rows (in
//! `metrics`; the checks' texts are `super::checks`). Every "final" figure
//! describes the design as written (after seam equalization, solved again); the
//! figures before equalization sit beside them.

mod from_stages;
mod metrics;
mod warnings;

pub use super::checks::{pour_line, robustness_lines, walk_back_line};
pub use metrics::{metrics, starts, support_lines, twins};
pub(super) use warnings::warnings;

use crate::design::optimize::figures::Deviation;
use crate::design::optimize::robust::WalkBack;
use crate::design::optimize::search::{RunSummary, TwinSummary};
use crate::design::optimize::settle::Settled;
use crate::design::stability_map::{MapSample, StabilityMap};
use crate::mesh::TriMesh;
use crate::physics::StaticsFigures;
use crate::supports::{support_figures, Attempt, ReoptimizeStats, SupportFigures, Supported};
use serde::Serialize;

#[derive(Serialize)]
pub struct OrientationOut {
    pub up: [f64; 3],
    pub polar_rad: f64,
    pub azimuth_rad: f64,
    pub polar_deg: f64,
    pub azimuth_deg: f64,
}

/// The stability map at the final orientation d (its nearest sample).
#[derive(Serialize)]
pub struct StabilityOut {
    pub phi: f64,
    /// Φ̂(d) of the filtered, normalized map: 0 both where d is unstable and
    /// where the compactness filter removed d, which `filtered` tells apart.
    pub phi_hat: f64,
    /// Whether the compactness filter removed d: its suspension region is too long,
    /// thin or branched (`compactness` > `max_compactness`) to hang from a simple
    /// frame, so Φ̂(d) = 0 whatever Φ(d) says.
    pub filtered: bool,
    /// Whether d leaves part of an open-top model's opening below the
    /// suspension band (never for a written orientation: such orientations have
    /// Φ̂ = 0 and are no start, and the search holds an open-top model's
    /// orientation where it started).
    pub off_top: bool,
    /// L²/(4πA) of d's suspended region (1 for a disk).
    pub compactness: f64,
    /// The filter's limit.
    pub max_compactness: f64,
    pub any_stable_orientation: bool,
}

impl StabilityOut {
    /// The stability figures of the search's final map sample `s` on `map`.
    pub fn new(s: &MapSample, map: &StabilityMap) -> Self {
        Self {
            phi: s.stability.phi,
            phi_hat: s.phi_hat,
            filtered: s.filtered,
            off_top: s.off_top,
            compactness: s.stability.compactness,
            max_compactness: map.params().max_compactness,
            any_stable_orientation: map.stable(),
        }
    }

    /// The warning due when the filter removed d, naming the region and whether d
    /// is stable all the same.
    pub fn filtered_warning(&self) -> Option<String> {
        self.filtered.then(|| {
            format!(
                "the orientation found hangs from a suspension region of compactness {:.2}, above the limit {:.2} (long, thin or branched: the frame must hold all of it), so the compactness filter gives it Φ̂ = 0; unfiltered it is {} (Φ {:+.3})",
                self.compactness,
                self.max_compactness,
                if self.phi > 0.0 { "stable" } else { "unstable" },
                self.phi
            )
        })
    }

    /// Φ̂(d) as the report and the summary print it: the value, and when the
    /// filter zeroed it, why.
    pub fn describe(&self) -> String {
        if self.filtered {
            format!(
                "{:.3} (filtered: suspension region compactness {:.2} > {:.2})",
                self.phi_hat, self.compactness, self.max_compactness
            )
        } else {
            format!("{:.3}", self.phi_hat)
        }
    }
}

/// The physics every forward solve of the plan used.
#[derive(Serialize)]
pub struct PhysicsOut {
    /// `stvk` or `tension_field` (`--membrane`).
    pub membrane: &'static str,
    /// `off`, `material` (`--bending on`: the fabric's plate stiffness) or
    /// `given` (`--bending D`).
    pub bending: &'static str,
    /// The bending stiffness D the solves used, N·m (0 when off).
    pub bending_stiffness_n_m: f64,
    /// The fill head H above the top of the suspension, m (`--fill-head`, or
    /// chosen with `--max-fill-head`).
    pub fill_head_m: f64,
}

impl PhysicsOut {
    pub fn new(physical: &crate::design::optimize::problem::Physical) -> Self {
        use crate::physics::BendingStiffness;
        Self {
            membrane: physical.membrane.name(),
            bending: match physical.bending {
                BendingStiffness::Off => "off",
                BendingStiffness::Material => "material",
                BendingStiffness::Value(_) => "given",
            },
            bending_stiffness_n_m: physical.bending.resolve(&physical.material).unwrap_or(0.0),
            fill_head_m: physical.fill_head_m,
        }
    }

    /// The physics in words: the membrane law and the bending stiffness.
    pub fn describe(&self) -> String {
        let bending = match self.bending {
            "off" => "bending off".to_string(),
            mode => format!(
                "bending D = {:.3e} N·m ({})",
                self.bending_stiffness_n_m,
                if mode == "material" {
                    "the fabric's plate stiffness"
                } else {
                    "given"
                }
            ),
        };
        format!("membrane {}, {bending}", self.membrane)
    }
}

/// The five objective terms (normalized, unweighted) or their weights;
/// dimensionless.
#[derive(Serialize)]
pub struct TermsOut {
    deviation: f64,
    stability: f64,
    seam_length: f64,
    seam_smoothness: f64,
    span: f64,
}

impl From<crate::design::objective::Weights> for TermsOut {
    fn from(w: crate::design::objective::Weights) -> Self {
        Self {
            deviation: w.deviation,
            stability: w.stability,
            seam_length: w.seam_length,
            seam_smoothness: w.seam_smoothness,
            span: w.span,
        }
    }
}

impl From<crate::design::objective::Terms> for TermsOut {
    fn from(t: crate::design::objective::Terms) -> Self {
        Self {
            deviation: t.deviation,
            stability: t.stability,
            seam_length: t.seam_length,
            seam_smoothness: t.seam_smoothness,
            span: t.span,
        }
    }
}

#[derive(Serialize)]
pub struct ObjectiveOut {
    pub initial: f64,
    /// At the optimizer's result.
    #[serde(rename = "final")]
    pub final_: f64,
    pub initial_terms: TermsOut,
    pub final_terms: TermsOut,
    /// At the written design (plan's weights; supports and equalization included).
    pub written: f64,
    pub written_terms: TermsOut,
    /// The weights of every objective above (`--weight`).
    pub weights: TermsOut,
    /// The exponent p of the deviation term (`--deviation-power`; 2: Eq. 4).
    pub deviation_power: f64,
}

#[derive(Serialize)]
pub struct DeviationOut {
    pub naive: Deviation,
    pub compensated: Deviation,
    pub optimized: Deviation,
    /// The last design before seam equalization: with its supports, or the
    /// optimized one without.
    pub before_equalization: Deviation,
    /// The design as written: the equilibrium of the equalized design.
    #[serde(rename = "final")]
    pub final_: Deviation,
}

/// Seam equalization and the forward solve of the equalized design.
#[derive(Serialize)]
pub struct EqualizationOut {
    #[serde(flatten)]
    pub report: crate::panels::equalize::EqualizeReport,
    /// Whether the seams were left as optimized (the walk-back's fallback,
    /// [`WalkBack::seams_fallback`]: with them equalized, every iterate it
    /// checked lies near a snap-through); the report then says nothing moved,
    /// and its mismatch after is the one written.
    pub fallback: bool,
    /// Why equalization could not run, if it could not (a triangle beside a
    /// seam would flip, …): the seams are then written as optimized and the
    /// report says nothing moved.
    pub failed: Option<String>,
    /// Whether the solve of the equalized design converged from the last
    /// equilibrium (false: from the target).
    pub warm_started: bool,
    /// Largest vertex displacement of the predicted shape it caused, m.
    pub shape_moved_m: f64,
    /// Newton iterations of that solve.
    pub newton_iterations: usize,
}

/// The supports stage: the design re-optimized with and without supports under
/// the same per-support budget, and the supports placed.
#[derive(Serialize)]
pub struct SupportsOut {
    /// Deviation of the design without supports after one re-optimization.
    pub without: Deviation,
    /// Deviation of the design with the supports, before seam equalization.
    pub with_before_equalization: Deviation,
    /// Deviation of the written (equalized) design with the supports.
    pub with: Deviation,
    /// Strings (unloaded length the winch sets, tension at full fill), planes
    /// (pose, outline, load) and cables, of the written design.
    pub figures: SupportFigures,
    /// Every support tried, kept or not.
    pub attempts: Vec<Attempt>,
    pub reoptimization: ReoptimizeStats,
    /// Wrinkle-prone share of the deformed area of the written design (§8.6).
    pub wrinkle_area_fraction: f64,
    /// Faces flagged as wrinkling.
    pub wrinkled_faces: Vec<usize>,
}

/// The panel stage: the count asked for and made, and the stretch of the
/// initial flattenings (a preference, never a reason for more panels).
#[derive(Serialize)]
pub struct PanelCountOut {
    /// `--panels`.
    pub requested: Option<usize>,
    /// Panels the panel stage made.
    pub made: usize,
    /// Genus of the working mesh (its handles).
    pub genus: usize,
    /// Why `made` differs from `requested` (null when it does not).
    pub reason: Option<String>,
    /// The preferred stretch bound s ([1/s, s]).
    pub stretch_preference: f64,
    /// Largest principal stretch of an initial flattening.
    pub max_stretch: f64,
    /// Smallest principal stretch of an initial flattening.
    pub min_stretch: f64,
    /// Initial flattenings outside [1/s, s].
    pub panels_over_stretch: usize,
}

impl PanelCountOut {
    pub fn new(r: &crate::panels::PanelReport) -> Self {
        let (least, worst) = crate::panels::report::stretch_range(&r.panels);
        Self {
            requested: r.requested_panels,
            made: r.panels.len(),
            genus: r.genus,
            reason: r.notes.first().cloned(),
            stretch_preference: r.stretch_preference,
            max_stretch: worst,
            min_stretch: least,
            panels_over_stretch: r.panels_over_stretch(),
        }
    }
}

/// Wall time of each stage, s.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Seconds {
    /// The panel study's stages at every count (`--panel-study`).
    pub panel_study: f64,
    pub load: f64,
    pub working_mesh: f64,
    pub panels: f64,
    pub orientation: f64,
    pub optimization: f64,
    pub supports: f64,
    /// Seam equalization and the solve of the equalized design.
    pub equalization: f64,
    /// The robustness check's perturbed solves.
    pub robustness: f64,
    /// The pour check's level solves.
    pub pour: f64,
    /// The fill head's choice (`--max-fill-head`) and the written target's statics.
    pub statics: f64,
    /// Rendering every output in memory and the rig plan's partial fills.
    pub outputs: f64,
    pub write: f64,
    pub total: f64,
}

#[derive(Serialize)]
pub struct PlanReport {
    pub file: String,
    pub vertices: usize,
    pub faces: usize,
    pub diag_m: f64,
    pub panels: usize,
    pub panel_count: PanelCountOut,
    pub orientation: OrientationOut,
    pub stability: StabilityOut,
    pub physics: PhysicsOut,
    pub objective: ObjectiveOut,
    pub deviation: DeviationOut,
    pub seam_mismatch_max_m: f64,
    /// The written design's seams: count, total length, length mismatch and
    /// fairness (the largest distance of a sew-line vertex from a smooth curve).
    pub seams: crate::panels::SeamSummary,
    /// Seam fairing before equalization.
    pub fairing: crate::panels::fair::FairReport,
    pub equalization: EqualizationOut,
    /// Of the written design.
    pub wrinkle_area_fraction: f64,
    /// Share of the written design's rest area the tension-field law finds
    /// wrinkled or slack (its own verdict, beside §8.6's stretch criterion).
    pub not_taut_area_fraction: f64,
    /// Of the optimizer's result (before supports and equalization).
    pub wrinkle_area_fraction_optimized: f64,
    pub iterations: usize,
    pub forward_solves: usize,
    pub stop: crate::design::optimize::StopReason,
    /// Panel remeshes tried during the optimization of the best start.
    pub remeshes: usize,
    /// Of those, the ones the returned design carries (fewer when a remeshed
    /// design ended worse than the one before it).
    pub remeshes_kept: usize,
    /// Line searches of the best start that held the orientation because a
    /// trial moved the suspension set.
    pub orientation_holds: usize,
    pub compensation: crate::design::optimize::compensate::Compensation,
    /// The robustness check of the best start's optimized design (before
    /// supports and equalization) and the iterations it walked back.
    pub walk_back: WalkBack,
    pub runs: Vec<RunSummary>,
    /// Starts not run because a symmetry of the target maps a run's start
    /// onto them (`--run-twins` runs them).
    pub twins: Vec<TwinSummary>,
    /// Null with --no-supports.
    pub supports: Option<SupportsOut>,
    /// The written design under a slightly different density or fill level.
    pub robustness: crate::design::robustness::Robustness,
    /// The written design filled level by level (null with --pour-steps 0).
    pub pour: Option<crate::design::pour::Pour>,
    /// The statics of the working mesh at the design's orientation and fill head
    /// (the figures `formwork statics` prints for them).
    pub statics: StaticsFigures,
    /// The head the plan chose, the statics' proposal and the searches with
    /// and without it (null with `--fill-head`).
    pub fill_head_choice: Option<crate::plan::FillHeadChoice>,
    /// `--panel-study`: per count, the figures of the design a plan with that
    /// `--panels` writes (null without the study).
    pub panel_study: Option<Vec<crate::export::report::study::StudyRow>>,
    pub warnings: Vec<String>,
    pub files: Vec<String>,
    pub seconds: Seconds,
}

/// Where the deviation is worst, said the way a caster would: how far and which way
/// (sag below the target along gravity, or bulge) and where on the model.
pub fn worst_spot(target: &TriMesh, predicted: &[nalgebra::Point3<f64>], up: &[f64; 3]) -> String {
    let bvh = crate::mesh::Bvh::new(target);
    let up = nalgebra::Vector3::from(*up);
    // The predicted vertices need not be the target's (a remeshed design has
    // more), so the spot is named by the closest target point, not by index.
    let mut worst = (
        0.0,
        0usize,
        nalgebra::Vector3::zeros(),
        nalgebra::Point3::origin(),
    );
    for (v, p) in predicted.iter().enumerate() {
        if let Some(c) = bvh.closest_point(target, p) {
            if c.distance > worst.0 {
                worst = (c.distance, v, p - c.point, c.point);
            }
        }
    }
    let h = |p: &nalgebra::Point3<f64>| p.coords.dot(&up);
    let (hmin, hmax) = target
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(h(p)), b.max(h(p)))
        });
    let at = worst.3;
    let rel_height = (h(&at) - hmin) / (hmax - hmin).max(f64::MIN_POSITIVE);
    let way = if worst.2.dot(&up) < -0.5 * worst.2.norm() {
        "sags"
    } else if worst.2.dot(&up) > 0.5 * worst.2.norm() {
        "rises"
    } else {
        "bulges sideways"
    };
    format!(
        "the fabric {way} {:.1} mm at vertex {} ({:.0} % of the height from the bottom, at ({:.3}, {:.3}, {:.3}) m)",
        worst.0 * 1e3,
        worst.1,
        100.0 * rel_height,
        at.x,
        at.y,
        at.z
    )
}

/// The supports stage's figures, measured on the written design `settled`.
pub fn supports_out(
    s: &Supported,
    settled: &Settled,
    sewn: &TriMesh,
    bvh: &crate::mesh::Bvh,
) -> SupportsOut {
    let p = &s.placement;
    let x = &settled.equilibrium.positions;
    let (_, written) = s.cast.measure(x);
    SupportsOut {
        without: Deviation::measure(sewn, bvh, &p.unsupported.equilibrium.positions),
        with_before_equalization: Deviation::measure(sewn, bvh, &p.supported.equilibrium.positions),
        with: settled.deviation,
        figures: support_figures(
            &settled.model,
            x,
            &s.cast.target.positions,
            &p.unsupported.deviation,
            &written,
        ),
        attempts: p.attempts.clone(),
        reoptimization: s.stats,
        wrinkle_area_fraction: settled.wrinkles.area_fraction,
        wrinkled_faces: (0..settled.wrinkles.wrinkled.len())
            .filter(|&f| settled.wrinkles.wrinkled[f])
            .collect(),
    }
}
