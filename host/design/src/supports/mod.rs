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
//! With [`Aim::Statics`] the statics of the target ([`aim`]) puts
//! first, in each of the three, the candidate where the load no tension can carry
//! points the way that support acts.
//!
//! A support is kept only when the re-optimized equilibrium converges and M_d
//! (Eq. 4) drops by the option's fraction below the reference: the
//! configuration before it re-optimized once more without it (so a support is
//! not credited with the iterations its re-optimization adds; a better
//! reference becomes the current configuration). A support idle at both ends
//! of the reference's run — no force where its own run would start nor where
//! the reference ends — is not run ([`Attempt::idle`]): taken to stay idle
//! between them, it adds no force and no gradient for its own variables, so
//! its run would end at the reference. A
//! configuration whose run gives it back bit for bit ([`Outcome::same_as`]) is
//! not run again. [`reoptimize`] is the re-optimization
//! `formwork plan` runs (the local optimization of the design, supports' lengths
//! and plane offsets free); [`EquilibriumOnly`] measures supports at their
//! target lengths on fixed panels. [`figures`] turns the result into
//! the plain numbers the exporter writes (unloaded string lengths, tensions,
//! plate poses and loads).

pub mod aim;
pub mod cables;
pub mod cast;
pub mod figures;
pub mod levelset;
pub mod options;
mod placement;
pub mod planes;
pub mod reoptimize;
pub mod strings;

pub use cast::{Cast, Deviation, EquilibriumOnly, Outcome, Reoptimize};
pub use figures::{support_figures, SupportFigures};
pub use options::{Aim, Cord, SupportOptions};
pub use placement::place_supports;
pub use reoptimize::{DesignReoptimizer, ReoptimizeStats};

use nalgebra::{Point3, Unit, Vector3};
use serde::Serialize;

use crate::model::Design;
use crate::optimize::{OptimizeError, OptimizeOptions};
use formwork_mesh::MeshError;
use formwork_physics::solve::SolveError;
use formwork_physics::PhysicsError;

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
    /// What proposed it: the statics or the deviation.
    pub aimed_by: options::Aim,
    /// Kept or dropped.
    pub kept: bool,
    /// Not run: the support exerted no force where its run would start nor
    /// where the configuration before it ends when re-optimized without it (a
    /// slack string or cable, a plate nothing touches), so its run could only
    /// end there too; `rms_after_m` is then that configuration's.
    pub idle: bool,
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
    /// `unsupported` re-optimized again, run after run, without supports, as far
    /// as placement computed it (the references of its attempts before the
    /// first kept support): entry k is the configuration after k + 1 more runs.
    /// Only converged runs; a rerun of the same model from the same equilibrium
    /// gives the same configuration, so [`place_and_optimize`] continues from here.
    pub unsupported_chain: Vec<Outcome>,
    /// What the run after the last entry of `unsupported_chain` is known to give.
    pub unsupported_chain_end: ChainEnd,
}

/// How a chain of re-optimization runs goes on after its last computed run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainEnd {
    /// Not known: the next run has not been made.
    Open,
    /// The next run did not converge (the chain stops).
    Diverged,
    /// The next run gave the same configuration ([`Outcome::same_as`]), and so
    /// would every later one.
    Fixed,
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
    let reused = placement.chain_runs.min(placement.unsupported_chain.len());
    if let Some(last) = reused
        .checked_sub(1)
        .and_then(|k| placement.unsupported_chain.get(k))
    {
        placement.unsupported = last.clone();
    }
    let remaining = match placement.unsupported_chain_end {
        ChainEnd::Open => placement.chain_runs - reused,
        ChainEnd::Diverged | ChainEnd::Fixed => 0,
    };
    for _ in 0..remaining {
        let u = &placement.unsupported;
        let after = cast.run(
            u.model.clone(),
            &u.equilibrium.positions.clone(),
            &mut reopt,
        )?;
        if !after.equilibrium.converged {
            break;
        }
        let fixed = after.same_as(u);
        placement.unsupported = after;
        if fixed {
            break;
        }
    }
    Ok(Supported {
        design: reopt.design_of(&placement.supported.model),
        unsupported_design: reopt.design_of(&placement.unsupported.model),
        stats: reopt.stats,
        cast,
        placement,
    })
}
