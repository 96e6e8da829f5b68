//! The command line of `formwork plan`: its options, their defaults and units, the
//! parsers that check their ranges, and the library's [`PlanOptions`] they make.

use crate::cli::intake_args::IntakeArgs;
use crate::cli::support_args::SupportArgs;
use formwork::design::objective::Weights;
use formwork::export::plan::DEFAULT_POUR_RATE_M3_S;
use formwork::physics::{BendingStiffness, MembraneModel};
use formwork::plan::{FillHead, PlanOptions, Waypoints, DECISIVE_SHARE, DEFAULT_MAX_FILL_HEAD_M};
use std::path::PathBuf;

/// Compute panels, hanging orientation and optimized panel shapes for a model, and
/// write design.json, the predicted shape, the cutting patterns, the rig plan
/// (plan.json) and a report.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub intake: IntakeArgs,
    /// Number of panels (more only where that many cannot all be disks that
    /// flatten without a flipped triangle or an overlapping outline; the report
    /// says why).
    #[arg(long, value_name = "N", default_value_t = 8,
          value_parser = clap::value_parser!(u32).range(1..=500))]
    pub panels: u32,
    /// Panel study: the plan's design stages run again at each of these counts
    /// (comma-separated, e.g. 4,6,8,12,16), and per count the panels, seams,
    /// total seam length, deviation and wrinkle-prone area of the design a plan
    /// with that `--panels` writes (`panel_study` in --json). A count N whose
    /// N − 1 is in the study too also gets a row made by splitting the worst
    /// panel of the N − 1 design and re-optimizing. The plan itself is still
    /// made at `--panels`.
    #[arg(long, value_name = "N,M,…", value_delimiter = ',',
          value_parser = clap::value_parser!(u32).range(1..=500))]
    pub panel_study: Vec<u32>,
    /// Output directory, created if missing (default: a folder named after the
    /// model in the current directory, `./bean/` for the built-in one).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Largest acceptable deviation of the predicted shape from the target, m; exit
    /// code 5 when the best design does not meet it.
    #[arg(long, value_name = "M", value_parser = parse_positive)]
    pub max_deviation: Option<f64>,
    /// Local optimizations (orientation starts) at most.
    #[arg(long, value_name = "K", default_value_t = 2,
          value_parser = clap::value_parser!(u32).range(1..=64))]
    pub starts: u32,
    /// Starts beyond `--starts` while every finished start's design lies near
    /// a snap-through (the robustness check flags it and no earlier iterate
    /// passes) or failed: the next orientations by stability, until one passes.
    #[arg(long, value_name = "K", default_value_t = 2,
          value_parser = clap::value_parser!(u32).range(0..=64))]
    pub rescue_starts: u32,
    /// The race among the starts run together: one whose objective after
    /// `--race-after` iterations exceeds this many times the best of its batch
    /// (or of an earlier batch's acceptable starts) stops there; 0 turns the
    /// race off. Dimensionless.
    #[arg(long, value_name = "R", default_value_t = 3.0, value_parser = parse_race_ratio)]
    pub race_ratio: f64,
    /// Accepted iterations before the race compares the starts.
    #[arg(long, value_name = "N", default_value_t = 2,
          value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub race_after: u32,
    /// Run a start even when a symmetry of the target (a mirror, a half turn
    /// or the inversion about its centroid) maps an earlier start onto it; by
    /// default such a twin is skipped and the next distinct orientation runs.
    #[arg(long)]
    pub run_twins: bool,
    /// Accepted optimizer iterations per start at most (the default keeps a
    /// ~3000-vertex plan near a minute on two cores).
    #[arg(long, value_name = "N", default_value_t = 20,
          value_parser = clap::value_parser!(u32).range(0..=10_000))]
    pub iterations: u32,
    /// Membrane law of the forward solves: `tension_field` (the relaxation:
    /// fabric wrinkles instead of carrying compression) or `stvk` (the paper's,
    /// compression projected out of the Newton Hessian). The relaxed energy is
    /// convex in the positions, so a design has one predicted shape, the one
    /// its pour reaches; compressed StVK fabric without bending folds into one
    /// of several equilibria at the mesh's scale, 14–36 mm apart on six test
    /// models at 0.5 m, and the pour ends on another than the optimizer's.
    #[arg(long, value_name = "LAW", default_value = "tension_field", value_parser = parse_membrane)]
    pub membrane: MembraneModel,
    /// Fabric bending in every forward solve: `off`, `on` (the material's plate
    /// stiffness √(D_warp·D_weft), about 2.5e-3 N·m for cotton) or a stiffness
    /// in N·m.
    #[arg(long, value_name = "off|on|N·m", default_value = "off",
          value_parser = BendingStiffness::parse)]
    pub bending: BendingStiffness,
    /// Forward solves per start at most.
    #[arg(long, value_name = "N", default_value_t = 40,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub forward_solves: u32,
    /// Newton iterations of each forward solve at most, over all its load
    /// levels (default: the optimizer's own budget).
    #[arg(long, value_name = "N",
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub newton_iterations: Option<u32>,
    /// Largest panel-triangle aspect ratio (longest edge over the height onto
    /// it, scaled to 1 for an equilateral triangle) an optimizer step may create;
    /// panels it holds back are remeshed. A start already past it may go a
    /// quarter above its worst.
    #[arg(long, value_name = "A", default_value_t = 40.0, value_parser = parse_aspect)]
    pub max_aspect: f64,
    /// Cut the working mesh's triangles along smooth curves where the
    /// segmentation's boundaries run, before flattening (the triangles stay in
    /// their planes, so the target surface does not move), instead of sliding
    /// the seam vertices along the surface.
    #[arg(long)]
    pub recut_seams: bool,
    /// Robustness check of the written design: relative plaster density change
    /// tried both ways (0 skips it).
    #[arg(long, value_name = "F", default_value_t = 0.02, value_parser = parse_fraction)]
    pub robustness_density: f64,
    /// Robustness check: fill-level drop as a fraction of the model's height (0
    /// skips it).
    #[arg(long, value_name = "F", default_value_t = 0.01, value_parser = parse_fraction)]
    pub robustness_level: f64,
    /// Pour check of the written design: fill levels, equally spaced from the
    /// container's bottom to the fill level, solved in turn from the target
    /// shape (0 skips it).
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub pour_steps: u32,
    /// Newton iterations each pour level below the full one (a waypoint) may
    /// take, in one stage at its own load, converged once its residual force
    /// (N) is within the bound the full level is held to; one that does not
    /// settle hands on the state its stage reached when that is nearer
    /// equilibrium than its start. 0 solves the waypoints as the full level
    /// (load continuation, the whole Newton budget, the relative residual
    /// against their own small load). Default: 60 under the tension field, 150
    /// under stvk.
    #[arg(long, value_name = "N",
          value_parser = clap::value_parser!(u32).range(0..=10000))]
    pub pour_waypoint_iterations: Option<u32>,
    /// When a start's optimized design lies near a snap-through (the default
    /// robustness check, inside each start), check at most N of its earlier
    /// iterates, newest first, and return the newest that passes; 0 checks the
    /// optimized design alone.
    #[arg(long, value_name = "N", default_value_t = 8,
          value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub walk_back: u32,
    /// Newton iterations each perturbed solve of that check may take (at full
    /// load) before the design counts as near a snap-through; 0 runs the full
    /// solves. The written design's own check always runs them in full.
    #[arg(long, value_name = "N",
          default_value_t = formwork::design::optimize::SCREEN_ITERATIONS as u32,
          value_parser = clap::value_parser!(u32).range(0..=10000))]
    pub walk_back_iterations: u32,
    /// Make each panel's grain angle on the roll a variable of the optimizer
    /// (without it a panel keeps the grain it was flattened with, turned only
    /// as far as its vertex steps turn it).
    #[arg(long)]
    pub grain_angle: bool,
    /// Objective weight of one term, `TERM=W` (repeatable): deviation (default
    /// 0.005), stability (0.05), seam_length (1), seam_smoothness (0.03) or
    /// span (0.005), the paper's. The terms are scale-free, so a weight means
    /// the same for a 0.3 m or a 3 m model. Dimensionless, finite, ≥ 0.
    #[arg(long = "weight", value_name = "TERM=W", value_parser = parse_weight)]
    pub weights: Vec<(Term, f64)>,
    /// Exponent p of the deviation term, N·((1/N) Σ rᵢᵖ)^(2/p) over the
    /// vertices' distances rᵢ to the target: 2 is the paper's sum of squares
    /// (it ranks designs by their mean); larger p weighs the worst vertices
    /// more and tends to the maximum. Dimensionless, finite, ≥ 2.
    #[arg(long, value_name = "P", default_value_t = 2.0, value_parser = parse_deviation_power)]
    pub deviation_power: f64,
    /// The pour rate the plan assumes, litres per minute: written to plan.json
    /// (`fill.pour_rate_m3_s`), where `rig monitor` tracks the fill with it and
    /// alarms when the fill rises faster.
    #[arg(long, value_name = "L/MIN", default_value_t = DEFAULT_POUR_RATE_M3_S * 60e3, value_parser = parse_rate)]
    pub pour_rate_l_min: f64,
    /// Fill head: the liquid surface stands M metres above the top of the
    /// suspension (a funnel or standpipe), p = ρg(h₀ + M − x·d); `--fill-head 0`
    /// pours without one. Without this flag the plan chooses the head (below).
    #[arg(long, value_name = "M", value_parser = crate::cli::statics::parse_head,
          allow_hyphen_values = true, conflicts_with = "max_fill_head")]
    pub fill_head: Option<f64>,
    /// Let the plan choose the fill head within [0, M] metres from the statics of
    /// the target at the orientation the search starts from: the smallest of
    /// 0, M/4, …, M that leaves less than 10 % of the surface unbalanced, else the
    /// one that leaves the least. Default 0.25 m.
    #[arg(long, value_name = "M", value_parser = crate::cli::statics::parse_head,
          allow_hyphen_values = true)]
    pub max_fill_head: Option<f64>,
    #[command(flatten)]
    pub supports: SupportArgs,
}

/// An objective term of `--weight`, by its name in the JSON report's `terms`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Term {
    Deviation,
    Stability,
    SeamLength,
    SeamSmoothness,
    Span,
}

impl Term {
    const NAMES: [(&'static str, Term); 5] = [
        ("deviation", Term::Deviation),
        ("stability", Term::Stability),
        ("seam_length", Term::SeamLength),
        ("seam_smoothness", Term::SeamSmoothness),
        ("span", Term::Span),
    ];

    /// This term's weight in `w`.
    fn weight(self, w: &mut Weights) -> &mut f64 {
        match self {
            Term::Deviation => &mut w.deviation,
            Term::Stability => &mut w.stability,
            Term::SeamLength => &mut w.seam_length,
            Term::SeamSmoothness => &mut w.seam_smoothness,
            Term::Span => &mut w.span,
        }
    }
}

impl Args {
    /// The output directory: `--out`, or `./<model file stem>/` (`./bean/`
    /// without a model), so a plan never writes into the current directory's
    /// top level.
    pub(super) fn out_dir(&self) -> PathBuf {
        if let Some(out) = &self.out {
            return out.clone();
        }
        let stem = self
            .intake
            .model
            .as_ref()
            .and_then(|m| m.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty() && s != "." && s != "..")
            .unwrap_or_else(|| "bean".to_string());
        PathBuf::from(".").join(stem)
    }

    /// The library's options these flags select (the defaults of
    /// [`PlanOptions`] without flags).
    pub(super) fn options(&self) -> PlanOptions {
        let mut weights = PlanOptions::default().weights;
        for &(term, w) in &self.weights {
            *term.weight(&mut weights) = w;
        }
        weights.deviation_power = self.deviation_power;
        PlanOptions {
            working: self.intake.remesh_options(),
            source_units: self.intake.units,
            panels: self.panels as usize,
            panel_study: self.panel_study.iter().map(|&n| n as usize).collect(),
            max_deviation_m: self.max_deviation,
            starts: self.starts as usize,
            rescue_starts: self.rescue_starts as usize,
            race_ratio: (self.race_ratio != 0.0).then_some(self.race_ratio),
            race_after: self.race_after as usize,
            run_twins: self.run_twins,
            iterations: self.iterations as usize,
            forward_solves: self.forward_solves as usize,
            newton_iterations: self.newton_iterations.map(|n| n as usize),
            membrane: self.membrane,
            bending: self.bending,
            max_aspect: self.max_aspect,
            recut_seams: self.recut_seams,
            robustness_density: self.robustness_density,
            robustness_level: self.robustness_level,
            pour_steps: self.pour_steps as usize,
            pour_waypoints: match self.pour_waypoint_iterations {
                None => Waypoints::LawDefault,
                Some(0) => Waypoints::Full,
                Some(n) => Waypoints::Capped(n as usize),
            },
            walk_back: self.walk_back as usize,
            walk_back_iterations: (self.walk_back_iterations > 0)
                .then_some(self.walk_back_iterations as usize),
            grain_angle: self.grain_angle,
            weights,
            pour_rate_m3_s: self.pour_rate_l_min * 1e-3 / 60.0,
            fill_head: match (self.fill_head, self.max_fill_head) {
                (Some(h), _) => FillHead::Given(h),
                (None, max_m) => FillHead::Choose {
                    max_m: max_m.unwrap_or(DEFAULT_MAX_FILL_HEAD_M),
                    decisive_share: DECISIVE_SHARE,
                },
            },
            supports: (!self.supports.no_supports).then(|| self.supports.options()),
        }
    }
}

fn parse_fraction(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if (0.0..0.5).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be a fraction in [0, 0.5), got {v}"))
    }
}

fn parse_membrane(s: &str) -> Result<MembraneModel, String> {
    [MembraneModel::StVK, MembraneModel::TensionField]
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("expected stvk or tension_field, got {s:?}"))
}

fn parse_aspect(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v >= 1.0 {
        Ok(v)
    } else {
        Err(format!("must be an aspect ratio of at least 1, got {v}"))
    }
}

fn parse_race_ratio(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v == 0.0 || (v.is_finite() && v >= 1.0) {
        Ok(v)
    } else {
        Err(format!("must be 0 (off) or a ratio of at least 1, got {v}"))
    }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a positive length in metres, got {v}"))
    }
}

fn parse_rate(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "must be a positive rate in litres per minute, got {v}"
        ))
    }
}

fn parse_weight(s: &str) -> Result<(Term, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("expected TERM=W, got {s:?}"))?;
    let term = Term::NAMES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, t)| t)
        .ok_or_else(|| {
            let names: Vec<&str> = Term::NAMES.iter().map(|(n, _)| *n).collect();
            format!(
                "unknown term {name:?}: expected one of {}",
                names.join(", ")
            )
        })?;
    let w: f64 = value
        .parse()
        .map_err(|e| format!("weight of {name}: {e}"))?;
    if w.is_finite() && w >= 0.0 {
        Ok((term, w))
    } else {
        Err(format!(
            "weight of {name} must be finite and at least 0, got {w}"
        ))
    }
}

fn parse_deviation_power(s: &str) -> Result<f64, String> {
    let p: f64 = s.parse().map_err(|e| format!("deviation power: {e}"))?;
    if p.is_finite() && p >= 2.0 {
        Ok(p)
    } else {
        Err(format!(
            "deviation power must be finite and at least 2, got {p}"
        ))
    }
}
