//! One cast to place supports on: the unsupported physics model, the target it
//! should reach, and how a support configuration is re-optimized and measured.

use nalgebra::{Point3, Unit, Vector3};

use super::SupportError;
use crate::objective::deviation::DeviationTarget;
use formwork_mesh::TriMesh;
use formwork_physics::solve::{Equilibrium, NewtonParams, Solver};
use formwork_physics::Model;

/// The cast before supports: membrane, load and suspension, and the target.
#[derive(Clone, Debug)]
pub struct Cast {
    /// Membrane, load and fixed (suspension) vertices; its own supports, if any,
    /// are kept and new ones are added to them.
    pub model: Model,
    /// The target shape, m; vertex i is where membrane vertex i should end up.
    pub target: TriMesh,
    /// d, up during the cast.
    pub up: Unit<Vector3<f64>>,
    /// Where the first solve of placement starts, m per vertex: the target
    /// unless set (e.g. to the optimizer's last equilibrium, to stay on its branch).
    pub start: Vec<Point3<f64>>,
    deviation: DeviationTarget,
}

/// Shape deviation of an equilibrium from the target (paper Eq. 4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Deviation {
    /// M_d = Σᵢ |x̄ᵢ − x̂_c(x̄ᵢ)|², m².
    pub sum_sq_m2: f64,
    /// RMS of |x̄ᵢ − x̂_c(x̄ᵢ)| over the vertices, m.
    pub rms_m: f64,
    /// Largest |x̄ᵢ − x̂_c(x̄ᵢ)|, m.
    pub max_m: f64,
}

/// A configuration after re-optimization: the model (rest shapes and support
/// rest lengths as the re-optimization left them), its equilibrium and deviation.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The model with its supports.
    pub model: Model,
    /// Its equilibrium under the full load.
    pub equilibrium: Equilibrium,
    /// Per-vertex deviation vectors x̄ᵢ − x̂_c(x̄ᵢ), m.
    pub residuals: Vec<Vector3<f64>>,
    /// Summary of `residuals`.
    pub deviation: Deviation,
}

impl Outcome {
    /// Whether `other` is this very configuration, bit for bit: the same rest
    /// shapes, supports and equilibrium positions. A re-optimization run is a
    /// function of those ([`Reoptimize`]), so a configuration whose run gives
    /// itself back gives itself back on every later run.
    pub fn same_as(&self, other: &Outcome) -> bool {
        let (a, b) = (&self.model, &other.model);
        a.rest == b.rest
            && a.strings == b.strings
            && a.cables == b.cables
            && a.planes == b.planes
            && self.equilibrium.positions == other.equilibrium.positions
    }
}

/// What runs after each support is added (paper §7: "each followed by
/// re-optimization"): adjusts the design variables of `model` — panels, support
/// rest lengths, plane offsets — and returns it with its equilibrium.
///
/// A run must be a deterministic function of the model's rest shapes and
/// supports and of `previous` (placement reuses runs it has made, and stops
/// re-running a configuration that a run gave back unchanged).
pub trait Reoptimize {
    /// Re-optimizes `model` towards `cast`'s target; `previous` is the
    /// equilibrium of the configuration before the last support was added (a
    /// warm start), or [`Cast::start`] for the first run.
    fn reoptimize(
        &mut self,
        cast: &Cast,
        model: Model,
        previous: &[Point3<f64>],
    ) -> Result<(Model, Equilibrium), SupportError>;

    /// Whether a run changes the design (then running the same model again
    /// gives a different, better configuration); true unless it only solves.
    fn moves_design(&self) -> bool {
        true
    }
}

/// Re-optimization that keeps every design variable and only solves the
/// equilibrium (from the target shape with load continuation, and when that
/// fails from the previous equilibrium, where a stiff new support starts out
/// strained instead of the membrane): what placement
/// does until an optimizer is plugged in, and the honest measure of a support
/// placed at its target length.
#[derive(Clone, Debug, Default)]
pub struct EquilibriumOnly {
    /// Newton settings of each forward solve.
    pub newton: NewtonParams,
}

impl Reoptimize for EquilibriumOnly {
    fn moves_design(&self) -> bool {
        false
    }

    fn reoptimize(
        &mut self,
        cast: &Cast,
        model: Model,
        previous: &[Point3<f64>],
    ) -> Result<(Model, Equilibrium), SupportError> {
        let mut solver = Solver::new(&model)?;
        let eq = solver.solve(&model, &cast.target.positions, &self.newton)?;
        if eq.converged || previous == cast.target.positions.as_slice() {
            return Ok((model, eq));
        }
        let warm = solver.solve(&model, previous, &self.newton)?;
        Ok((model, if warm.converged { warm } else { eq }))
    }
}

impl Cast {
    /// A cast of `model` towards `target` (same vertex count) hung along `up`.
    pub fn new(
        model: Model,
        target: TriMesh,
        up: Unit<Vector3<f64>>,
    ) -> Result<Self, SupportError> {
        if target.positions.len() != model.n_vertices || target.faces != model.faces {
            return Err(SupportError::TargetMismatch {
                model: model.n_vertices,
                target: target.positions.len(),
            });
        }
        let deviation = DeviationTarget::new(target.clone());
        Ok(Self {
            model,
            start: target.positions.clone(),
            target,
            up,
            deviation,
        })
    }

    /// Bounding-box diagonal D of the target, m.
    pub fn diagonal(&self) -> f64 {
        self.target.diag()
    }

    /// Height of the frame plane along d: the highest target point, m.
    pub fn frame_height(&self) -> f64 {
        self.target
            .positions
            .iter()
            .map(|p| p.coords.dot(&self.up))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Per-vertex deviation vectors x̄ᵢ − x̂_c(x̄ᵢ) (m) and their summary.
    pub fn measure(&self, x: &[Point3<f64>]) -> (Vec<Vector3<f64>>, Deviation) {
        let r: Vec<Vector3<f64>> = x
            .iter()
            .enumerate()
            .map(|(i, p)| p - self.deviation.corresponding(i, p))
            .collect();
        let sum_sq_m2: f64 = r.iter().map(|v| v.norm_squared()).sum();
        let dev = Deviation {
            sum_sq_m2,
            rms_m: (sum_sq_m2 / r.len().max(1) as f64).sqrt(),
            max_m: r.iter().map(|v| v.norm()).fold(0.0, f64::max),
        };
        (r, dev)
    }

    /// Re-optimizes `model` with `reopt` (warm start `previous`) and measures the result.
    pub fn run(
        &self,
        model: Model,
        previous: &[Point3<f64>],
        reopt: &mut dyn Reoptimize,
    ) -> Result<Outcome, SupportError> {
        let (model, equilibrium) = reopt.reoptimize(self, model, previous)?;
        if equilibrium.positions.len() != self.target.positions.len() {
            return Err(SupportError::TargetMismatch {
                model: equilibrium.positions.len(),
                target: self.target.positions.len(),
            });
        }
        let (residuals, deviation) = self.measure(&equilibrium.positions);
        tracing::debug!(
            strings = model.strings.len(),
            cables = model.cables.len(),
            planes = model.planes.len(),
            converged = equilibrium.converged,
            rms_mm = deviation.rms_m * 1e3,
            "support configuration solved"
        );
        Ok(Outcome {
            model,
            equilibrium,
            residuals,
            deviation,
        })
    }
}
