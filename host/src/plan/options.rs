//! The settings of a plan, typed and in SI units, with the defaults of
//! `formwork plan`; and the optimizer's and the orientation search's settings
//! they make.

use crate::design::objective::Weights;
use crate::design::optimize::{forward_method, OptimizeOptions, SCREEN_ITERATIONS};
use crate::design::race::RaceParams;
use crate::design::sampling::SamplingParams;
use crate::export::plan::DEFAULT_POUR_RATE_M3_S;
use crate::mesh::intake::Units;
use crate::mesh::RemeshOptions;
use crate::physics::{BendingStiffness, MembraneModel};
use crate::supports::SupportOptions;

/// The largest fill head a plan chooses by default, m: a standpipe a crew can
/// build above any cast the rig hangs, and enough for the statics of the shared
/// models to leave little of the surface unbalanced (docs/benchmarks.md, "Fill
/// head as the default").
pub const DEFAULT_MAX_FILL_HEAD_M: f64 = 0.25;

/// The fill head of the cast: given, or chosen by the plan from the statics of
/// the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FillHead {
    /// The liquid surface stands this many metres above the top of the
    /// suspension (a funnel or standpipe), p = ρg(h₀ + H − x·d).
    Given(f64),
    /// The plan chooses the head within [0, `max_m`] m: the statics of the
    /// target at the orientation the search starts from proposes the smallest
    /// of 0, `max_m`/4, …, `max_m` that leaves less than
    /// [`super::HEAD_AREA_THRESHOLD`] of the surface unbalanced, else the one
    /// that leaves the least, and the plan keeps it only when the orientation
    /// search under it does better than the search without a head
    /// ([`super::FillHeadChoice`]).
    Choose {
        /// The largest head tried, m.
        max_m: f64,
        /// A proposal whose unbalanced area is at most this share of the one
        /// without a head is kept without comparing searches; 0 compares every
        /// proposal (default [`super::DECISIVE_SHARE`]).
        decisive_share: f64,
    },
}

/// Newton iterations of each pour level below the full one (a waypoint).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Waypoints {
    /// The membrane law's default ([`crate::design::pour::PourOptions::for_law`]).
    LawDefault,
    /// Solved as the full level: load continuation, the whole Newton budget.
    Full,
    /// At most this many iterations in one stage at the waypoint's own load.
    Capped(usize),
}

/// Everything a plan is made with; [`Default`] is `formwork plan` without flags.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// The working resolution the intake mesh is remeshed to (default: about
    /// 3000 vertices).
    pub working: RemeshOptions,
    /// The unit the model file's coordinates were in, recorded in plan.json
    /// (the mesh itself is in metres).
    pub source_units: Units,
    /// Panels asked for (default 8); more only where that many cannot all be
    /// disks that flatten without a flipped triangle or an overlapping outline.
    pub panels: usize,
    /// Panel study: the design stages run again at each of these counts, one
    /// row each in the report (empty: no study), and a split row at each count
    /// whose count below is in the study too ([`super::split_step`]).
    pub panel_study: Vec<usize>,
    /// Cut the working mesh's triangles along smooth segmentation boundaries
    /// before flattening (`panels::recut`) instead of sliding seam vertices
    /// along the surface (default false).
    pub recut_seams: bool,
    /// Largest acceptable deviation of the written design from the target, m;
    /// the outcome falls short ([`super::Shortfall::DeviationBound`]) beyond
    /// it. It also lowers the optimizer's goal below 1.5 % of the diagonal.
    pub max_deviation_m: Option<f64>,
    /// Local optimizations (orientation starts) at most (default 2).
    pub starts: usize,
    /// Starts beyond `starts` while every finished start lies near a
    /// snap-through or failed (default 2).
    pub rescue_starts: usize,
    /// The race among the starts run together: a start whose objective after
    /// `race_after` iterations exceeds this many times the best of its batch
    /// stops there; None runs no race. Dimensionless, ≥ 1 (default 3).
    pub race_ratio: Option<f64>,
    /// Accepted iterations before the race compares the starts (default 2).
    pub race_after: usize,
    /// Run a start even when a symmetry of the target maps an earlier start
    /// onto it (default false: such twins are skipped).
    pub run_twins: bool,
    /// Accepted optimizer iterations per start at most (default 20).
    pub iterations: usize,
    /// Forward solves per start at most (default 40).
    pub forward_solves: usize,
    /// Newton iterations of each forward solve at most, over all its load
    /// levels (default None: the optimizer's own budget).
    pub newton_iterations: Option<usize>,
    /// Membrane law of every forward solve (default the tension field).
    pub membrane: MembraneModel,
    /// Fabric bending in every forward solve (default off).
    pub bending: BendingStiffness,
    /// Largest panel-triangle aspect ratio an optimizer step may create (1 for
    /// an equilateral triangle; default 40).
    pub max_aspect: f64,
    /// Robustness check of the written design: relative density change tried
    /// both ways, 0 skips it (default 0.02).
    pub robustness_density: f64,
    /// Robustness check: fill-level drop as a fraction of the model's height,
    /// 0 skips it (default 0.01).
    pub robustness_level: f64,
    /// Pour check of the written design: fill levels solved in turn from the
    /// target shape, 0 skips it (default 4).
    pub pour_steps: usize,
    /// Newton iterations of each pour waypoint (default the law's).
    pub pour_waypoints: Waypoints,
    /// Earlier iterates the optimizer's robustness check may walk back to
    /// (default 8; 0 checks the optimized design alone).
    pub walk_back: usize,
    /// Newton iterations each perturbed solve of that check may take before
    /// the design counts as near a snap-through; None runs full solves
    /// (default [`SCREEN_ITERATIONS`]).
    pub walk_back_iterations: Option<usize>,
    /// Each panel's grain angle on the roll as a variable of the optimizer
    /// (default false).
    pub grain_angle: bool,
    /// The objective's weights and deviation exponent (default the paper's).
    pub weights: Weights,
    /// The pour rate the rig plan assumes, m³/s (default
    /// [`DEFAULT_POUR_RATE_M3_S`]).
    pub pour_rate_m3_s: f64,
    /// The fill head (default [`FillHead::Choose`] up to
    /// [`DEFAULT_MAX_FILL_HEAD_M`]).
    pub fill_head: FillHead,
    /// Support placement, each support followed by re-optimization; None
    /// places none (default [`SupportOptions::default`]).
    pub supports: Option<SupportOptions>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            working: RemeshOptions::default(),
            source_units: Units::M,
            panels: 8,
            panel_study: Vec::new(),
            recut_seams: false,
            max_deviation_m: None,
            starts: 2,
            rescue_starts: 2,
            race_ratio: Some(3.0),
            race_after: 2,
            run_twins: false,
            iterations: 20,
            forward_solves: 40,
            newton_iterations: None,
            membrane: MembraneModel::TensionField,
            bending: BendingStiffness::Off,
            max_aspect: 40.0,
            robustness_density: 0.02,
            robustness_level: 0.01,
            pour_steps: 4,
            pour_waypoints: Waypoints::LawDefault,
            walk_back: 8,
            walk_back_iterations: Some(SCREEN_ITERATIONS),
            grain_angle: false,
            weights: OptimizeOptions::compensated().weights,
            pour_rate_m3_s: DEFAULT_POUR_RATE_M3_S,
            fill_head: FillHead::Choose {
                max_m: DEFAULT_MAX_FILL_HEAD_M,
                decisive_share: super::DECISIVE_SHARE,
            },
            supports: Some(SupportOptions::default()),
        }
    }
}

impl PlanOptions {
    /// The share below which a proposed head is decisive (0 with a given head).
    pub(super) fn decisive_share(&self) -> f64 {
        match self.fill_head {
            FillHead::Choose { decisive_share, .. } => decisive_share,
            FillHead::Given(_) => 0.0,
        }
    }

    /// The optimizer's settings for a working mesh of diagonal `diag_m` (m): the
    /// compensated defaults with these budgets, physics and deviation goal (1.5 %
    /// of the diagonal, less when `max_deviation_m` asks for less).
    pub fn optimize_options(&self, diag_m: f64) -> OptimizeOptions {
        let mut options = OptimizeOptions {
            max_iterations: self.iterations,
            max_forward_solves: self.forward_solves,
            max_aspect: self.max_aspect,
            walk_back: self.walk_back,
            target_max_rel: Some(
                self.max_deviation_m
                    .map_or(0.015, |m| (m / diag_m).min(0.015)),
            ),
            ..OptimizeOptions::compensated()
        };
        options.weights = self.weights;
        options.physical.membrane = self.membrane;
        forward_method(&mut options.newton, self.membrane);
        if let Some(n) = self.newton_iterations {
            options.newton.max_iterations = n;
        }
        options.physical.bending = self.bending;
        options.optimize_grain = self.grain_angle;
        options.physical.fill_head_m = match self.fill_head {
            FillHead::Given(h) => h,
            FillHead::Choose { .. } => 0.0,
        };
        if let Some(r) = options.robustness.as_mut() {
            r.iteration_cap = self.walk_back_iterations;
        }
        // With supports the written design is the supports' re-optimization of
        // the optimizer's result, equalized: the walk-back's candidates are never
        // written equalized as they are, so they are checked as optimized.
        if self.supports.is_some() {
            options.equalize = None;
        }
        options
    }

    /// The orientation search's starts, rescue starts and race.
    pub fn sampling(&self) -> SamplingParams {
        SamplingParams {
            max_runs: self.starts,
            rescue_runs: self.rescue_starts,
            skip_twins: !self.run_twins,
            race: RaceParams {
                after: self.race_after,
                ratio: self.race_ratio.unwrap_or(f64::INFINITY),
            },
            ..SamplingParams::default()
        }
    }
}
