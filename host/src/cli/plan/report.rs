//! What `formwork plan` reports: the `--json` object, the human summary on
//! stdout, the report's metric rows and the caster's description of the worst
//! spot. Every "final" figure describes the design as written (after seam
//! equalization, solved again); the figures before equalization sit beside them.

use formwork::design::optimize::figures::Deviation;
use formwork::design::optimize::robust::WalkBack;
use formwork::design::optimize::search::RunSummary;
use formwork::design::settle::Settled;
use formwork::design::stability_map::{MapSample, StabilityMap};
use formwork::export::report::Metric;
use formwork::mesh::TriMesh;
use formwork::supports::{support_figures, Attempt, ReoptimizeStats, SupportFigures, Supported};
use serde::Serialize;
use std::io::Write;

#[derive(Serialize)]
pub(super) struct OrientationOut {
    pub up: [f64; 3],
    pub polar_rad: f64,
    pub azimuth_rad: f64,
    pub polar_deg: f64,
    pub azimuth_deg: f64,
}

/// The stability map at the final orientation d (its nearest sample).
#[derive(Serialize)]
pub(super) struct StabilityOut {
    pub phi: f64,
    /// Φ̂(d) of the filtered, normalized map: 0 both where d is unstable and
    /// where the compactness filter removed d, which `filtered` tells apart.
    pub phi_hat: f64,
    /// Whether the compactness filter removed d: its suspension region is too long,
    /// thin or branched (`compactness` > `max_compactness`) to hang from a simple
    /// frame, so Φ̂(d) = 0 whatever Φ(d) says.
    pub filtered: bool,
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
pub(super) struct PhysicsOut {
    /// `stvk` or `tension_field` (`--membrane`).
    pub membrane: &'static str,
    /// `off`, `material` (`--bending on`: the fabric's plate stiffness) or
    /// `given` (`--bending D`).
    pub bending: &'static str,
    /// The bending stiffness D the solves used, N·m (0 when off).
    pub bending_stiffness_n_m: f64,
}

impl PhysicsOut {
    pub fn new(physical: &formwork::design::optimize::problem::Physical) -> Self {
        use formwork::physics::BendingStiffness;
        Self {
            membrane: physical.membrane.name(),
            bending: match physical.bending {
                BendingStiffness::Off => "off",
                BendingStiffness::Material => "material",
                BendingStiffness::Value(_) => "given",
            },
            bending_stiffness_n_m: physical.bending.resolve(&physical.material).unwrap_or(0.0),
        }
    }

    fn describe(&self) -> String {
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

#[derive(Serialize)]
pub(super) struct TermsOut {
    deviation: f64,
    stability: f64,
    seam_length: f64,
    seam_smoothness: f64,
    span: f64,
}

impl From<formwork::design::objective::Terms> for TermsOut {
    fn from(t: formwork::design::objective::Terms) -> Self {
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
pub(super) struct ObjectiveOut {
    pub initial: f64,
    /// At the optimizer's result.
    #[serde(rename = "final")]
    pub final_: f64,
    pub initial_terms: TermsOut,
    pub final_terms: TermsOut,
    /// At the written design (plan's weights; supports and equalization included).
    pub written: f64,
    pub written_terms: TermsOut,
}

#[derive(Serialize)]
pub(super) struct DeviationOut {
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
pub(super) struct EqualizationOut {
    #[serde(flatten)]
    pub report: formwork::panels::equalize::EqualizeReport,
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
pub(super) struct SupportsOut {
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

#[derive(Serialize)]
pub(super) struct Seconds {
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
    /// Rendering every output in memory and the rig plan's partial fills.
    pub outputs: f64,
    pub write: f64,
    pub total: f64,
}

#[derive(Serialize)]
pub(super) struct Report {
    pub file: String,
    pub vertices: usize,
    pub faces: usize,
    pub diag_m: f64,
    pub panels: usize,
    pub orientation: OrientationOut,
    pub stability: StabilityOut,
    pub physics: PhysicsOut,
    pub objective: ObjectiveOut,
    pub deviation: DeviationOut,
    pub seam_mismatch_max_m: f64,
    pub equalization: EqualizationOut,
    /// Of the written design.
    pub wrinkle_area_fraction: f64,
    /// Of the optimizer's result (before supports and equalization).
    pub wrinkle_area_fraction_optimized: f64,
    pub iterations: usize,
    pub forward_solves: usize,
    pub stop: formwork::design::optimize::StopReason,
    /// Panel remeshes tried during the optimization of the best start.
    pub remeshes: usize,
    /// Of those, the ones the returned design carries (fewer when a remeshed
    /// design ended worse than the one before it).
    pub remeshes_kept: usize,
    /// Line searches of the best start that held the orientation because a
    /// trial moved the suspension set.
    pub orientation_holds: usize,
    pub compensation: formwork::design::optimize::compensate::Compensation,
    /// The robustness check of the best start's optimized design (before
    /// supports and equalization) and the iterations it walked back.
    pub walk_back: WalkBack,
    pub runs: Vec<RunSummary>,
    /// Null with --no-supports.
    pub supports: Option<SupportsOut>,
    /// The written design under a slightly different density or fill level.
    pub robustness: formwork::design::robustness::Robustness,
    /// The written design filled level by level (null with --pour-steps 0).
    pub pour: Option<formwork::design::pour::Pour>,
    pub warnings: Vec<String>,
    pub files: Vec<String>,
    pub seconds: Seconds,
}

/// Where the deviation is worst, said the way a caster would: how far and which way
/// (sag below the target along gravity, or bulge) and where on the model.
pub(super) fn worst_spot(
    target: &TriMesh,
    predicted: &[nalgebra::Point3<f64>],
    up: &[f64; 3],
) -> String {
    let bvh = formwork::mesh::Bvh::new(target);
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
pub(super) fn supports_out(
    s: &Supported,
    settled: &Settled,
    sewn: &TriMesh,
    bvh: &formwork::mesh::Bvh,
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

fn support_lines(s: &SupportsOut) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (k, q) in s.figures.strings.iter().enumerate() {
        out.push((
            format!("string S{}", k + 1),
            format!(
                "vertex {}: unloaded length {:.1} mm (the winch setting), tension {:.1} N at full fill",
                q.vertex,
                q.unloaded_length_m * 1e3,
                q.tension_full_n
            ),
        ));
    }
    for (k, q) in s.figures.planes.iter().enumerate() {
        out.push((
            format!("plane P{}", k + 1),
            format!(
                "point ({:.3}, {:.3}, {:.3}) m, normal ({:+.3}, {:+.3}, {:+.3}), {} contact vertices, load {:.1} N at full fill",
                q.origin_m[0],
                q.origin_m[1],
                q.origin_m[2],
                q.normal[0],
                q.normal[1],
                q.normal[2],
                q.contact.len(),
                q.load_full_n
            ),
        ));
    }
    for (k, q) in s.figures.cables.iter().enumerate() {
        out.push((
            format!("cable C{}", k + 1),
            format!(
                "{} vertices: rest length {:.1} mm, {:.1} mm and tension {:.1} N at full fill",
                q.vertices.len(),
                q.rest_length_m * 1e3,
                q.loaded_length_m * 1e3,
                q.tension_full_n
            ),
        ));
    }
    out
}

fn mm(d: &Deviation) -> String {
    format!("max {:.2} mm, mean {:.2} mm", d.max_m * 1e3, d.mean_m * 1e3)
}

/// One clause per start of the orientation search: where it began, its final
/// objective and the deviation it reached (or why it failed).
fn starts(runs: &[RunSummary]) -> String {
    runs.iter()
        .map(|run| {
            let [x, y, z] = run.start;
            let robust = match (run.robust, run.walked_back) {
                (Some(true), 0) => String::new(),
                (Some(true), n) => format!(", {n} iterations walked back"),
                (Some(false), _) => ", near a snap-through".into(),
                (None, _) => String::new(),
            };
            let end = match (&run.deviation, &run.error) {
                (Some(d), _) => format!(
                    "objective {:.4e}, max {:.2} %, mean {:.2} %{robust}",
                    run.objective,
                    100.0 * d.max_rel_diag,
                    100.0 * d.mean_rel_diag
                ),
                (None, Some(e)) => format!("failed: {e}"),
                (None, None) => "failed".into(),
            };
            format!("d₀ ({x:+.2}, {y:+.2}, {z:+.2}): {end}")
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// A warning when a start other than the chosen one (the first, best by the
/// objective) ended with a smaller largest deviation: the objective also weighs
/// suspension stability, seams and spans, so the user should know the closer
/// match exists and what it costs.
pub(super) fn closer_start_warning(runs: &[RunSummary]) -> Option<String> {
    let chosen = runs.first()?.deviation?;
    let (run, d) = runs[1..]
        .iter()
        .filter_map(|r| r.deviation.map(|d| (r, d)))
        .min_by(|a, b| a.1.max_rel_diag.total_cmp(&b.1.max_rel_diag))?;
    (d.max_rel_diag < chosen.max_rel_diag).then(|| {
        let [x, y, z] = run.start;
        let why = if run.robust == Some(false) && runs[0].robust == Some(true) {
            format!(
                "but its design lies near a snap-through and the chosen one does not (objective {:.4e} against {:.4e})",
                run.objective, runs[0].objective
            )
        } else {
            format!(
                "but with a higher objective ({:.4e} against {:.4e}): the objective also weighs suspension stability, seams and spans",
                run.objective, runs[0].objective
            )
        };
        format!(
            "the start from d₀ ({x:+.2}, {y:+.2}, {z:+.2}) ended closer to the target (max {:.2} %, mean {:.2} %) than the chosen design (max {:.2} %, mean {:.2} %), {why}",
            100.0 * d.max_rel_diag,
            100.0 * d.mean_rel_diag,
            100.0 * chosen.max_rel_diag,
            100.0 * chosen.mean_rel_diag,
        )
    })
}

/// A case whose capped solve did not settle, as a clause: its move is unknown.
fn unsettled(c: &formwork::design::robustness::Case) -> String {
    format!(
        "{} does not settle within {} (it snaps; its move was not solved)",
        c.description,
        formwork::design::robustness::newton_iterations(
            c.iteration_cap.unwrap_or(c.newton_iterations)
        )
    )
}

/// The first flagged case of `r` as a clause: what moves the fabric how far
/// against the linear prediction.
fn flagged_move(r: &formwork::design::robustness::Robustness) -> String {
    r.cases
        .iter()
        .find_map(|c| {
            if c.unsettled {
                return Some(unsettled(c));
            }
            let m = c.response.as_ref().filter(|_| c.near_fold)?;
            let linear = c
                .linear_move_m
                .map_or("no linear prediction".to_string(), |l| {
                    format!("{:.2} mm predicted", l * 1e3)
                });
            Some(format!(
                "{} moves it {:.2} mm against {linear}{}",
                c.description,
                m.max_move_m * 1e3,
                if m.stable {
                    ""
                } else {
                    ", to an unstable equilibrium"
                }
            ))
        })
        .unwrap_or_else(|| "a perturbed load leaves its branch".into())
}

/// The optimizer's robustness check as one report row (None when it did not run).
pub(super) fn walk_back_line(w: &WalkBack) -> Option<String> {
    if let Some(e) = &w.error {
        return Some(format!("not checked: {e}"));
    }
    let robust = w.robust()?;
    let checked = match w.checked {
        1 => "1 design checked".to_string(),
        n => format!("{n} designs checked"),
    };
    Some(match (&w.dropped, robust) {
        (Some(d), true) => format!(
            "passes after {} dropped ({checked}; the dropped design: max {:.2} mm, mean {:.2} mm, {})",
            match w.walked_back {
                1 => "the last iteration was".to_string(),
                n => format!("the last {n} iterations were"),
            },
            d.deviation.max_m * 1e3,
            d.deviation.mean_m * 1e3,
            flagged_move(&d.robustness)
        ),
        (_, true) => format!("passes ({checked})"),
        (_, false) => format!(
            "near a snap-through, no earlier iterate passes ({checked}): {}",
            w.robustness.as_ref().map_or(String::new(), flagged_move)
        ),
    })
}

/// The warning due when the optimizer had to walk back, or found no iterate
/// that passes its robustness check.
pub(super) fn walk_back_warning(w: &WalkBack, optimized: &Deviation) -> Option<String> {
    if let Some(e) = &w.error {
        return Some(format!(
            "the robustness check of the optimized design could not run ({e}): whether it lies near a snap-through is unknown"
        ));
    }
    match (&w.dropped, w.robust()?) {
        (Some(d), true) => Some(format!(
            "{}: {} near a snap-through ({}); the design returned is the newest earlier iterate that passes the robustness check (max {:.2} % instead of {:.2} %, mean {:.2} % instead of {:.2} % of the diagonal)",
            match w.walked_back {
                1 => "the last iteration was dropped".to_string(),
                n => format!("the last {n} iterations were dropped"),
            },
            if w.walked_back == 1 { "it lies" } else { "they lie" },
            flagged_move(&d.robustness),
            100.0 * optimized.max_rel_diag,
            100.0 * d.deviation.max_rel_diag,
            100.0 * optimized.mean_rel_diag,
            100.0 * d.deviation.mean_rel_diag
        )),
        (_, true) => None,
        (_, false) => Some(format!(
            "the optimized design lies near a snap-through ({}) and {}: it is returned as optimized; a cast may not match the prediction",
            w.robustness.as_ref().map_or(String::new(), flagged_move),
            match w.checked.saturating_sub(1) {
                0 => "no earlier iterate was checked".to_string(),
                1 => "the one earlier iterate checked does not pass either".to_string(),
                n => format!("none of the {n} earlier iterates checked passes"),
            }
        )),
    }
}

/// The report's metric rows.
pub(super) fn metrics(r: &Report) -> Vec<Metric> {
    let mut out = vec![
        Metric::new(
            "objective",
            format!(
                "{:.4e} → {:.4e} (written design {:.4e})",
                r.objective.initial, r.objective.final_, r.objective.written
            ),
        ),
        Metric::new("deviation (naive panels)", mm(&r.deviation.naive)),
        Metric::new("deviation (optimized)", mm(&r.deviation.optimized)),
    ];
    if let Some(line) = walk_back_line(&r.walk_back) {
        out.push(Metric::new("robustness (optimized)", line));
    }
    out.extend([
        Metric::new("deviation (written design)", mm(&r.deviation.final_)),
        Metric::new(
            "stability Φ(d), Φ̂(d)",
            format!("{:+.3}, {}", r.stability.phi, r.stability.describe()),
        ),
        Metric::new("physics", r.physics.describe()),
        Metric::new("starts (best first)", starts(&r.runs)),
    ]);
    if let Some(s) = &r.supports {
        out.push(Metric::new("deviation without supports", mm(&s.without)));
        out.push(Metric::new("deviation with supports", mm(&s.with)));
        out.extend(support_lines(s).into_iter().map(|(k, v)| Metric::new(k, v)));
    }
    out.push(Metric::new(
        "wrinkle-prone area",
        format!("{:.1} %", 100.0 * r.wrinkle_area_fraction),
    ));
    out.extend(
        robustness_lines(&r.robustness)
            .into_iter()
            .map(|(k, v)| Metric::new(k, v)),
    );
    out.extend(r.pour.as_ref().map(|p| Metric::new("pour", pour_line(p))));
    out
}

/// The pour check in one line: where the poured shape ends against the
/// prediction, and how it misses the target.
fn pour_line(p: &formwork::design::pour::Pour) -> String {
    match &p.poured {
        Some(e) => format!(
            "{} levels: ends {:.2} mm from the prediction at vertex {} ({:.0} % of the height), mean {:.2} mm; deviation max {:.2} %, mean {:.3} %{}",
            p.levels.len(),
            e.max_departure_m * 1e3,
            e.vertex,
            100.0 * e.height_fraction,
            e.mean_departure_m * 1e3,
            100.0 * e.deviation.max_rel_diag,
            100.0 * e.deviation.mean_rel_diag,
            if p.departs { ": another equilibrium" } else { "" }
        ),
        None => format!("level {} did not converge", p.levels.len()),
    }
}

/// One row per robustness case: the move, its linear prediction and where.
fn robustness_lines(r: &formwork::design::robustness::Robustness) -> Vec<(String, String)> {
    r.cases
        .iter()
        .map(|c| {
            let value = match &c.response {
                Some(m) => format!(
                    "moves {:.2} mm (linear {}) at vertex {}, {:.0} % of the height{}",
                    m.max_move_m * 1e3,
                    c.linear_move_m
                        .map_or("n/a".to_string(), |l| format!("{:.2} mm", l * 1e3)),
                    m.vertex,
                    100.0 * m.height_fraction,
                    if c.near_fold {
                        ": near a snap-through"
                    } else {
                        ""
                    }
                ),
                None if c.unsettled => format!("{}: near a snap-through", unsettled(c)),
                None => format!(
                    "not solved: {}",
                    c.error.as_deref().unwrap_or("no equilibrium")
                ),
            };
            (format!("robustness {}", c.load), value)
        })
        .collect()
}

pub(super) fn write_human(w: &mut dyn Write, r: &Report) -> std::io::Result<()> {
    writeln!(
        w,
        "{}: {} vertices, {} panels, diagonal {:.3} m",
        r.file, r.vertices, r.panels, r.diag_m
    )?;
    writeln!(
        w,
        "orientation   d = ({:+.3}, {:+.3}, {:+.3})  θ {:.1}°  φ {:.1}°  Φ {:+.3}  Φ̂ {}",
        r.orientation.up[0],
        r.orientation.up[1],
        r.orientation.up[2],
        r.orientation.polar_deg,
        r.orientation.azimuth_deg,
        r.stability.phi,
        r.stability.describe()
    )?;
    writeln!(w, "physics       {}", r.physics.describe())?;
    let dev = |d: &Deviation| {
        format!(
            "max {:.2} mm ({:.2} %), mean {:.2} mm ({:.3} %), rms {:.2} mm",
            d.max_m * 1e3,
            100.0 * d.max_rel_diag,
            d.mean_m * 1e3,
            100.0 * d.mean_rel_diag,
            d.rms_m * 1e3
        )
    };
    writeln!(w, "naive panels  {}", dev(&r.deviation.naive))?;
    writeln!(
        w,
        "compensated   {} ({} of {} passes kept)",
        dev(&r.deviation.compensated),
        r.compensation.accepted,
        r.compensation.passes.len()
    )?;
    writeln!(w, "optimized     {}", dev(&r.deviation.optimized))?;
    if let Some(line) = walk_back_line(&r.walk_back) {
        writeln!(w, "robust (opt.) {line}")?;
    }
    if let Some(s) = &r.supports {
        writeln!(w, "unsupported   {}", dev(&s.without))?;
        writeln!(w, "supported     {}", dev(&s.with_before_equalization))?;
    }
    writeln!(w, "written       {}", dev(&r.deviation.final_))?;
    if let Some(s) = &r.supports {
        for (k, v) in support_lines(s) {
            writeln!(w, "{k:<13} {v}")?;
        }
    }
    writeln!(
        w,
        "objective     {:.4e} → {:.4e} in {} iterations, {} forward solves ({:?}); written design {:.4e}",
        r.objective.initial,
        r.objective.final_,
        r.iterations,
        r.forward_solves,
        r.stop,
        r.objective.written
    )?;
    writeln!(
        w,
        "seams         mismatch {:.3} → {:.2e} mm (sew lines moved ≤ {:.3} mm, shape ≤ {:.3} mm); wrinkle-prone area {:.1} %",
        r.equalization.report.mismatch_before_m * 1e3,
        r.seam_mismatch_max_m * 1e3,
        r.equalization.report.max_move_m * 1e3,
        r.equalization.shape_moved_m * 1e3,
        100.0 * r.wrinkle_area_fraction
    )?;
    for (k, v) in robustness_lines(&r.robustness) {
        writeln!(w, "{k:<13} {v}")?;
    }
    if let Some(p) = &r.pour {
        writeln!(w, "pour          {}", pour_line(p))?;
    }
    let s = &r.seconds;
    writeln!(
        w,
        "seconds       load {:.2}, panels {:.2}, orientation {:.2}, optimization {:.2}, supports {:.2}, equalization {:.2}, robustness {:.2}, pour {:.2}, outputs {:.2}, write {:.2}, total {:.2}",
        s.load,
        s.panels,
        s.orientation,
        s.optimization,
        s.supports,
        s.equalization,
        s.robustness,
        s.pour,
        s.outputs,
        s.write,
        s.total
    )?;
    for warning in &r.warnings {
        writeln!(w, "warning: {warning}")?;
    }
    for f in &r.files {
        writeln!(w, "wrote {f}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(max: f64, objective: f64) -> RunSummary {
        RunSummary {
            start: [0.0, 0.0, 1.0],
            end: [0.0, 0.0, 1.0],
            start_phi_hat: 1.0,
            objective,
            deviation: Some(Deviation {
                max_rel_diag: max,
                mean_rel_diag: max / 5.0,
                ..Deviation::default()
            }),
            error: None,
            robust: Some(true),
            walked_back: 0,
            robustness_checks: 1,
        }
    }

    fn checked(near_fold: bool) -> formwork::design::robustness::Robustness {
        use formwork::design::robustness::{Case, Response, Robustness};
        let moved = if near_fold { 0.0058 } else { 0.0004 };
        Robustness {
            cases: vec![Case {
                load: "density+2%".into(),
                description: "2 % denser plaster".into(),
                density_kg_m3: 1152.6,
                fill_level_m: 0.4,
                converged: true,
                residual_rel: 1e-7,
                newton_iterations: 6,
                linear_move_m: Some(0.00041),
                response: Some(Response {
                    max_move_m: moved,
                    max_move_rel_diag: moved / 0.5,
                    nonlinear_move_m: Some(moved - 0.00041),
                    vertex: 380,
                    position_m: [0.0; 3],
                    height_fraction: 0.3,
                    stable: true,
                }),
                near_fold,
                iteration_cap: None,
                unsettled: false,
                error: None,
            }],
            near_fold,
        }
    }

    fn deviation(max_rel: f64, mean_rel: f64) -> Deviation {
        Deviation {
            max_m: 0.5 * max_rel,
            mean_m: 0.5 * mean_rel,
            rms_m: 0.5 * mean_rel,
            max_rel_diag: max_rel,
            mean_rel_diag: mean_rel,
        }
    }

    #[test]
    fn the_walk_back_is_reported_and_warned_about() {
        use formwork::design::optimize::robust::Dropped;
        let kept = deviation(0.0352, 0.0068);
        let off = WalkBack::default();
        assert_eq!(
            (walk_back_line(&off), walk_back_warning(&off, &kept)),
            (None, None)
        );
        let passes = WalkBack {
            robustness: Some(checked(false)),
            checked: 1,
            ..WalkBack::default()
        };
        assert_eq!(
            walk_back_line(&passes).as_deref(),
            Some("passes (1 design checked)")
        );
        assert_eq!(walk_back_warning(&passes, &kept), None);
        let walked = WalkBack {
            robustness: Some(checked(false)),
            walked_back: 3,
            checked: 4,
            dropped: Some(Dropped {
                objective: 1e-3,
                deviation: deviation(0.0334, 0.0068),
                robustness: checked(true),
            }),
            ..WalkBack::default()
        };
        let w = walk_back_warning(&walked, &kept).expect("a warning");
        assert!(w.starts_with("the last 3 iterations were dropped: they lie near a snap-through (2 % denser plaster moves it 5.80 mm against 0.41 mm predicted)"), "{w}");
        assert!(
            w.contains("max 3.52 % instead of 3.34 %, mean 0.68 % instead of 0.68 %"),
            "{w}"
        );
        let line = walk_back_line(&walked).expect("a row");
        assert!(
            line.starts_with("passes after the last 3 iterations were dropped (4 designs checked"),
            "{line}"
        );
        let one = WalkBack {
            walked_back: 1,
            ..walked.clone()
        };
        let w = walk_back_warning(&one, &kept).unwrap();
        assert!(
            w.starts_with("the last iteration was dropped: it lies near"),
            "{w}"
        );
        let none = WalkBack {
            robustness: Some(checked(true)),
            checked: 9,
            ..WalkBack::default()
        };
        let w = walk_back_warning(&none, &kept).expect("a warning");
        assert!(
            w.contains("none of the 8 earlier iterates checked passes"),
            "{w}"
        );
        assert!(walk_back_line(&none)
            .unwrap()
            .starts_with("near a snap-through, no earlier iterate passes (9 designs checked)"));
        // A dropped design whose capped solve did not settle: its move is not
        // a number.
        let mut snapped = checked(true);
        let c = &mut snapped.cases[0];
        (c.converged, c.response, c.unsettled) = (false, None, true);
        (c.iteration_cap, c.newton_iterations) = (Some(25), 25);
        let capped = WalkBack {
            dropped: Some(Dropped {
                robustness: snapped,
                ..walked.dropped.clone().unwrap()
            }),
            ..walked.clone()
        };
        let w = walk_back_warning(&capped, &kept).unwrap();
        assert!(w.contains("they lie near a snap-through (2 % denser plaster does not settle within 25 Newton iterations (it snaps; its move was not solved))"), "{w}");
        assert!(!w.contains("0.00 mm"), "{w}");
        let failed = WalkBack {
            error: Some("the model has no hydrostatic fill".into()),
            ..WalkBack::default()
        };
        assert!(walk_back_warning(&failed, &kept)
            .unwrap()
            .contains("could not run (the model has no hydrostatic fill)"));
        assert_eq!(
            walk_back_line(&failed).as_deref(),
            Some("not checked: the model has no hydrostatic fill")
        );
    }

    #[test]
    fn a_closer_start_is_named_only_when_it_beats_the_chosen_one() {
        assert_eq!(
            closer_start_warning(&[run(0.03, 1e-3), run(0.04, 2e-3)]),
            None
        );
        assert_eq!(closer_start_warning(&[run(0.03, 1e-3)]), None);
        let mut failed = run(0.0, f64::INFINITY);
        failed.deviation = None;
        failed.error = Some("forward solve".into());
        assert_eq!(closer_start_warning(&[run(0.03, 1e-3), failed]), None);
        let w = closer_start_warning(&[run(0.05, 1e-3), run(0.04, 3e-3), run(0.045, 2e-3)])
            .expect("a closer start");
        assert!(w.contains("max 4.00 %, mean 0.80 %"), "{w}");
        assert!(w.contains("max 5.00 %"), "{w}");
        assert!(w.contains("3.0000e-3 against 1.0000e-3"), "{w}");
        let mut flagged = run(0.04, 0.5e-3);
        flagged.robust = Some(false);
        let w = closer_start_warning(&[run(0.05, 1e-3), flagged]).expect("a closer start");
        assert!(w.contains("near a snap-through and the chosen one does not (objective 5.0000e-4 against 1.0000e-3)"), "{w}");
    }
}
