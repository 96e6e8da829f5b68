//! Local optimization of a design (paper §6.1): L-BFGS on the panel coordinates X,
//! the orientation d and the support variables (string and cable rest lengths,
//! plane offsets; [`Params::support_values`]), with the equilibrium eliminated
//! by the adjoint method ([`crate::adjoint`]).
//!
//! **Driver** ([`driver`]): owns the design, its problem and evaluator, the
//! budget and the candidates, and runs the stages — descend, remesh, resolve,
//! done — ending with the selection of the returned design. The modules below
//! it import nothing from it.
//!
//! **Variables** (`variables`): panel coordinates, orientation chart and support
//! values in one vector scaled by the target diagonal.
//!
//! **Line search** (`line_search`): backtracking Armijo along the L-BFGS
//! direction, trials too long for the solver or the aspect limit shortened; a
//! trial that moves a vertex into or out of the suspension set Ψ and fails is
//! retried at the same length with the orientation held.
//!
//! **Descent** (`descent`): one leg of L-BFGS on one design, until a stop or
//! until the aspect limit holds it back.
//!
//! **Stops.** The relative objective decrease of an iteration below `rel_decrease`
//! twice in a row; the deviation bound met; `max_iterations` or `max_forward_solves`
//! reached; no acceptable step along the direction or along −g; or, in the
//! orientation search, the start is outpaced by another at the race's
//! checkpoint ([`crate::race`]: the result is then not checked for
//! robustness, since it will not be written unless every other start failed).
//!
//! **Remeshing** ([`remesh`], when and why in [`driver`]). A step that would make
//! a panel triangle's aspect ratio exceed `max_aspect` is shortened instead. When
//! that holds the optimizer back, the worn panels are remeshed, the equilibrium is
//! carried over as the warm start and the optimization continues on the new design
//! with the budget left; the history records the remeshed design's objective as a
//! new baseline. The result is the leg end that deviates least from the target,
//! which need not be the remeshed one.
//!
//! **Walk-back** ([`robust`], its order in the private module `selection`): the
//! newest iterate of the returned leg that is not near a snap-through.
//!
//! **The written design** ([`settle`], [`written`]): a finished design's seams
//! equalized (or kept) and its equilibrium solved once more with the same
//! evaluator — the design `formwork plan` writes, which the walk-back checks its
//! candidates as.
//!
//! Everything is sequential and ordered, so a run is deterministic for given input
//! and options.

pub mod compensate;
mod descent;
pub mod driver;
pub mod evaluate;
pub mod figures;
pub mod lbfgs;
mod line_search;
mod options;
pub mod problem;
mod record;
pub mod remesh;
pub mod robust;
pub mod search;
mod selection;
pub mod settle;
pub mod smooth;
mod variables;
pub mod written;

use nalgebra::{Point3, Unit, Vector3};

use crate::model::Design;
use crate::race::Lane;
pub use descent::StopReason;
pub use driver::{OptimizeError, Optimized};
pub use options::{forward_defaults, forward_method, OptimizeOptions, SCREEN_ITERATIONS};
pub use problem::{Params, Physical, Problem};

/// Optimizes `design` from its own panels and orientation (or `start_up` when it has
/// none). Errors only when the starting design cannot be solved; a run that cannot
/// improve returns the start with its figures.
pub fn optimize(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    driver::optimize(design, start_up, None, None, options)
}

/// [`optimize`] as one start of the orientation search: at `lane`'s checkpoint
/// the run asks whether another start is far ahead, and stops there if so
/// ([`StopReason::Outpaced`]).
pub fn optimize_in_race(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    lane: &Lane<'_>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    driver::optimize(design, start_up, None, Some(lane), options)
}

/// [`optimize`] with the first forward solve warm started from `warm` (m, one
/// position per sewn vertex; ignored when the count differs) instead of the
/// target. Fabric that wrinkles has more than one equilibrium, and continuing an
/// optimization (after adding a support, say) must stay on the branch it left.
pub fn optimize_from(
    design: &Design,
    start_up: Unit<Vector3<f64>>,
    warm: Option<&[Point3<f64>]>,
    options: &OptimizeOptions,
) -> Result<Optimized, OptimizeError> {
    driver::optimize(design, start_up, warm, None, options)
}
