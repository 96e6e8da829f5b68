//! Automatic placement of external supports (paper §4, §7).
//!
//! [`place_supports`] works in the paper's order, each support followed by
//! re-optimization ([`Reoptimize`]) and a fresh look at the deviation:
//!
//! 1. [`planes`]: flat target regions that sag get a plate;
//! 2. [`strings`]: the heuristic error h·((x̂ − x̄)·d)² picks an attachment with a
//!    clear line up to the frame, repeated while M_d drops by more than a
//!    threshold, up to a count;
//! 3. [`cables`]: necks of the target (level-set loops of minimal length,
//!    [`levelset`]) ranked by mean positive stretch get a tension-only loop.
//!
//! A support is kept only when the re-optimized equilibrium converges and M_d
//! (Eq. 4) drops by the option's fraction below the reference: the
//! configuration before it re-optimized once more without it (so a support is
//! not credited with the iterations its re-optimization adds; a better
//! reference becomes the current configuration). [`reoptimize`] is the re-optimization
//! `formwork plan` runs (the local optimization of the design, supports' lengths
//! and plane offsets free); [`EquilibriumOnly`] measures supports at their
//! target lengths on fixed panels. [`figures`] turns the result into
//! the plain numbers the exporter writes (unloaded string lengths, tensions,
//! plate poses and loads).

pub mod args;
pub mod cables;
pub mod cast;
pub mod figures;
pub mod levelset;
pub mod options;
pub mod planes;
pub mod reoptimize;
pub mod strings;

pub use args::SupportArgs;
pub use cast::{Cast, Deviation, EquilibriumOnly, Outcome, Reoptimize};
pub use figures::{support_figures, SupportFigures};
pub use options::{Cord, SupportOptions};
pub use reoptimize::{DesignReoptimizer, ReoptimizeStats};

use nalgebra::{Point3, Unit, Vector3};
use serde::Serialize;

use crate::design::optimize::{OptimizeError, OptimizeOptions};
use crate::mesh::{Bvh, MeshError, Topology};
use crate::model::Design;
use crate::physics::PhysicsError;
use crate::solve::SolveError;

/// Why placement could not run.
#[derive(Debug, thiserror::Error)]
pub enum SupportError {
    /// An option out of range.
    #[error("support option {name} = {value} is out of range")]
    Option {
        /// Option name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The target does not match the model vertex for vertex.
    #[error("the target has {target} vertices (or other faces) but the model {model}")]
    TargetMismatch {
        /// Model vertices.
        model: usize,
        /// Target vertices.
        target: usize,
    },
    /// The target is not a closed oriented manifold.
    #[error("target: {0}")]
    Mesh(#[from] MeshError),
    /// A support was rejected by the physics.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
    /// A forward solve could not run.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The design could not be re-optimized.
    #[error("re-optimization: {0}")]
    Optimize(#[from] OptimizeError),
}

/// Kind of support.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A plate.
    Plane,
    /// A string from the frame.
    String,
    /// A cable loop.
    Cable,
}

/// One attempt of placement: what was tried and what it did to the deviation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Attempt {
    /// Support type.
    pub kind: Kind,
    /// Where: a vertex (string), the first loop vertex (cable) or the region's
    /// first vertex (plane).
    pub at_vertex: usize,
    /// Kept or dropped.
    pub kept: bool,
    /// Whether the re-optimized equilibrium converged.
    pub converged: bool,
    /// RMS deviation of what the support had to beat (the configuration
    /// before it, re-optimized once more without it), m.
    pub rms_before_m: f64,
    /// RMS deviation after, m.
    pub rms_after_m: f64,
}

/// The result of placement.
#[derive(Clone, Debug)]
pub struct Placement {
    /// The design without supports (re-optimized once by [`place_supports`];
    /// as often as the supported one by [`place_and_optimize`]).
    pub unsupported: Outcome,
    /// The design with the kept supports.
    pub supported: Outcome,
    /// Every attempt in order.
    pub attempts: Vec<Attempt>,
    /// Re-optimization runs on the way from `unsupported` to `supported` (each
    /// run whose result became the current configuration).
    pub chain_runs: usize,
}

impl Placement {
    /// The support figures of the supported design.
    pub fn figures(&self, cast: &Cast) -> SupportFigures {
        support_figures(
            &self.supported.model,
            &self.supported.equilibrium.positions,
            &cast.target.positions,
            &self.unsupported.deviation,
            &self.supported.deviation,
        )
    }
}

/// Whether `after` is worth keeping over `before`.
fn improves(before: &Outcome, after: &Outcome, min_improvement: f64) -> bool {
    after.equilibrium.converged
        && (!before.equilibrium.converged
            || after.deviation.sum_sq_m2 <= (1.0 - min_improvement) * before.deviation.sum_sq_m2)
}

struct Placer<'a> {
    cast: &'a Cast,
    reopt: &'a mut dyn Reoptimize,
    current: Outcome,
    /// `current` re-optimized once more without a new support, once computed.
    continued: Option<Outcome>,
    attempts: Vec<Attempt>,
    chain_runs: usize,
}

impl Placer<'_> {
    /// What an attempt from `current` must beat: `current` itself when the
    /// re-optimization only solves, else `current` re-optimized once more
    /// without the support, so that a support is credited with what it does and
    /// not with the iterations its re-optimization adds.
    fn reference(&mut self) -> Result<Outcome, SupportError> {
        if !self.reopt.moves_design() {
            return Ok(self.current.clone());
        }
        if let Some(c) = &self.continued {
            return Ok(c.clone());
        }
        let previous = self.current.equilibrium.positions.clone();
        let c = self
            .cast
            .run(self.current.model.clone(), &previous, self.reopt)?;
        self.continued = Some(c.clone());
        Ok(c)
    }

    /// Runs `model` (`current` with one more support); keeps it as current when
    /// it improves on [`Placer::reference`] by `min_improvement`. A rejected
    /// support still leaves the reference as current when that is better.
    fn attempt(
        &mut self,
        kind: Kind,
        at_vertex: usize,
        model: crate::physics::Model,
        min_improvement: f64,
    ) -> Result<bool, SupportError> {
        let reference = self.reference()?;
        let previous = self.current.equilibrium.positions.clone();
        let after = self.cast.run(model, &previous, self.reopt)?;
        let kept = improves(&reference, &after, min_improvement);
        self.attempts.push(Attempt {
            kind,
            at_vertex,
            kept,
            converged: after.equilibrium.converged,
            rms_before_m: reference.deviation.rms_m,
            rms_after_m: after.deviation.rms_m,
        });
        tracing::info!(
            ?kind,
            at_vertex,
            kept,
            rms_mm = after.deviation.rms_m * 1e3,
            "support tried"
        );
        if kept {
            self.advance(after);
        } else if self.reopt.moves_design() && improves(&self.current, &reference, 0.0) {
            self.advance(reference);
        }
        Ok(kept)
    }

    fn advance(&mut self, to: Outcome) {
        self.current = to;
        self.continued = None;
        self.chain_runs += 1;
    }

    /// One plate at a time, worst region first, each kept when it lowers M_d by
    /// `plane_min_improvement`; the candidates are re-ranked on the new shape.
    fn planes(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let topo = Topology::new(&self.cast.target)?;
        let regions = planes::planar_regions(&self.cast.target, &topo, opts);
        let mut tried: Vec<usize> = Vec::new();
        while self.current.model.planes.len() < opts.max_planes {
            let open = regions
                .iter()
                .enumerate()
                .filter(|(i, _)| !tried.contains(i))
                .map(|(_, r)| r.clone())
                .collect();
            let found = planes::plane_candidates(self.cast, open, &self.current.residuals, opts);
            let Some(best) = found.into_iter().next() else {
                break;
            };
            let index = regions
                .iter()
                .position(|r| *r == best.region)
                .unwrap_or(usize::MAX);
            tried.push(index);
            let mut model = self.current.model.clone();
            model.add_plane(planes::plane_support(
                &best.region,
                opts.plane_stiffness_n_per_m,
            ))?;
            self.attempt(
                Kind::Plane,
                best.region.vertices[0],
                model,
                opts.plane_min_improvement,
            )?;
        }
        Ok(())
    }

    fn strings(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let bvh = Bvh::new(&self.cast.target);
        let mut taken: Vec<usize> = self
            .current
            .model
            .strings
            .iter()
            .map(|s| s.attachment[0].0)
            .collect();
        while self.current.model.strings.len() < opts.max_strings {
            let errors = strings::heuristic_errors(self.cast, &self.current.equilibrium.positions);
            let candidates = strings::string_candidates(self.cast, &bvh, &taken, opts);
            let Some(v) = strings::best_attachment(&errors, &candidates) else {
                break;
            };
            let mut model = self.current.model.clone();
            model.add_string(strings::string_at(self.cast, v, &opts.string_cord))?;
            taken.push(v);
            if !self.attempt(Kind::String, v, model, opts.string_min_improvement)? {
                break;
            }
        }
        self.drop_slack_strings()
    }

    /// Later strings can lift an earlier one's attachment until its cord goes
    /// slack; a slack string does nothing at full fill, so it is removed.
    fn drop_slack_strings(&mut self) -> Result<(), SupportError> {
        let x = &self.current.equilibrium.positions;
        let taut: Vec<_> = self
            .current
            .model
            .strings
            .iter()
            .filter(|s| s.tension(x) > 0.0)
            .cloned()
            .collect();
        if taut.len() == self.current.model.strings.len() {
            return Ok(());
        }
        let mut model = self.current.model.clone();
        model.strings = taut;
        let previous = self.current.equilibrium.positions.clone();
        let after = self.cast.run(model, &previous, self.reopt)?;
        if after.equilibrium.converged {
            self.advance(after);
        }
        Ok(())
    }

    fn cables(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let candidates = cables::neck_candidates(&self.cast.target, opts);
        let ranked = cables::ranked_cables(
            self.cast,
            &candidates,
            &self.current.equilibrium.positions,
            opts,
        );
        for (_, c) in ranked.into_iter().take(opts.max_cables + 2) {
            if self.current.model.cables.len() >= opts.max_cables {
                break;
            }
            let mut model = self.current.model.clone();
            model.add_cable(cables::cable_of(&c, &opts.cable_cord))?;
            self.attempt(
                Kind::Cable,
                c.vertices[0],
                model,
                opts.cable_min_improvement,
            )?;
        }
        Ok(())
    }
}

/// Places supports on `cast` (planes, then strings, then cables), re-optimizing
/// with `reopt` after each, and returns the unsupported and supported designs.
pub fn place_supports(
    cast: &Cast,
    opts: &SupportOptions,
    reopt: &mut dyn Reoptimize,
) -> Result<Placement, SupportError> {
    if let Some((name, value)) = opts.invalid() {
        return Err(SupportError::Option { name, value });
    }
    let unsupported = cast.run(cast.model.clone(), &cast.start, reopt)?;
    let mut p = Placer {
        cast,
        reopt,
        current: unsupported.clone(),
        continued: None,
        attempts: Vec::new(),
        chain_runs: 0,
    };
    if opts.planes && opts.max_planes > 0 {
        p.planes(opts)?;
    }
    if opts.strings {
        p.strings(opts)?;
    }
    if opts.cables && opts.max_cables > 0 {
        p.cables(opts)?;
    }
    Ok(Placement {
        unsupported,
        supported: p.current,
        attempts: p.attempts,
        chain_runs: p.chain_runs,
    })
}

/// A design with supports placed and re-optimized.
#[derive(Clone, Debug)]
pub struct Supported {
    /// The cast placement ran on (the design as given).
    pub cast: Cast,
    /// What placement did.
    pub placement: Placement,
    /// The supported design (panels, supports and their lengths as re-optimized).
    pub design: Design,
    /// The unsupported design re-optimized as often as the supported one was on
    /// its way ([`Placement::chain_runs`] more runs of the same budget), so the
    /// comparison credits the supports and not the extra iterations.
    pub unsupported_design: Design,
    /// What the re-optimizations cost.
    pub stats: ReoptimizeStats,
}

/// Places supports on `design` hung along `up` ([`place_supports`] with a
/// [`DesignReoptimizer`]: each support followed by a bounded local optimization
/// of the panels and the support variables with `optimize`'s physics and weights).
/// `start` (m per vertex) is the design's equilibrium if known — the optimizer's
/// last — so that placement continues on its branch; else the target.
pub fn place_and_optimize(
    design: &Design,
    up: Unit<Vector3<f64>>,
    start: Option<&[Point3<f64>]>,
    optimize: &OptimizeOptions,
    opts: &SupportOptions,
) -> Result<Supported, SupportError> {
    let mut reopt = DesignReoptimizer::new(design, up, optimize, opts)?;
    let mut cast = reopt.cast()?;
    if let Some(x) = start.filter(|x| x.len() == cast.target.positions.len()) {
        cast.start = x.to_vec();
    }
    let mut placement = place_supports(&cast, opts, &mut reopt)?;
    for _ in 0..placement.chain_runs {
        let u = &placement.unsupported;
        let after = cast.run(
            u.model.clone(),
            &u.equilibrium.positions.clone(),
            &mut reopt,
        )?;
        if !after.equilibrium.converged {
            break;
        }
        placement.unsupported = after;
    }
    Ok(Supported {
        design: reopt.design_of(&placement.supported.model),
        unsupported_design: reopt.design_of(&placement.unsupported.model),
        stats: reopt.stats,
        cast,
        placement,
    })
}
