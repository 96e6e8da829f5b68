//! Re-optimization after each support (paper §7): the local optimization of
//! [`mod@crate::optimize`] on a [`Design`], with the panels and the support
//! variables (string and cable rest lengths, plane offsets) free and the
//! orientation held, under a bounded budget so that placement stays a small
//! multiple of one optimization.
//!
//! Placement works on physics [`Model`]s; a model made from a design keeps the
//! design's panels in its rest corners (face f's corner c is panel vertex
//! `face_rest[f][c]`), so the design of any configuration placement tries is
//! the base design with its panel coordinates read back from the model's rest
//! corners and its supports those of the model ([`DesignReoptimizer::design_of`]).
//! The orientation is not a variable here: the strings hang from the frame
//! straight above their attachments and the suspension set would change under
//! them. With d held, the suspension-stability term M_p (Eq. 5) has one lever
//! left — moving the filled shape's centre of mass under the suspension, i.e.
//! away from the target — so its weight is zero here: otherwise the optimizer
//! buys stability with deviation (the RMS deviation grows while O falls), and the
//! supports, which hold the cast in place, are what answers for its stability.

use nalgebra::{Point2, Point3, Unit, Vector3};

use super::cast::{Cast, EquilibriumOnly, Reoptimize};
use super::figures::design_supports;
use super::options::SupportOptions;
use super::SupportError;
use crate::model::{Design, Orientation};
use crate::optimize::compensate::CompensateOptions;
use crate::optimize::evaluate::Evaluator;
use crate::optimize::{optimize_from, OptimizeError, OptimizeOptions, Optimized, Problem};
use formwork_physics::solve::Equilibrium;
use formwork_physics::Model;

/// Totals over the re-optimizations one placement ran.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ReoptimizeStats {
    /// Re-optimizations run.
    pub runs: usize,
    /// Accepted optimizer iterations over all runs.
    pub iterations: usize,
    /// Forward solves over all runs.
    pub forward_solves: usize,
    /// Runs whose starting design did not solve (measured by the forward solve
    /// alone instead).
    pub unsolved_starts: usize,
}

/// [`Reoptimize`] by the local optimization of a design.
#[derive(Clone, Debug)]
pub struct DesignReoptimizer {
    base: Design,
    up: Unit<Vector3<f64>>,
    options: OptimizeOptions,
    problem: Problem,
    /// What the re-optimizations cost so far.
    pub stats: ReoptimizeStats,
}

impl DesignReoptimizer {
    /// Re-optimization of `design` hung along `up`, with `optimize`'s physics and
    /// weights and the budget of `supports` (`reoptimize_iterations`,
    /// `reoptimize_forward_solves`) per support; the design's own supports are
    /// kept in the cast. Errors on an invalid design.
    pub fn new(
        design: &Design,
        up: Unit<Vector3<f64>>,
        optimize: &OptimizeOptions,
        supports: &SupportOptions,
    ) -> Result<Self, SupportError> {
        design.validate().map_err(OptimizeError::from)?;
        let mut base = design.clone();
        base.orientation = Some(Orientation {
            up: [up.x, up.y, up.z],
            stability: design.orientation.as_ref().and_then(|o| o.stability),
            filtered: design.orientation.as_ref().and_then(|o| o.filtered),
        });
        let mut weights = optimize.weights;
        weights.stability = 0.0;
        // The design comes compensated from the inverse design; a support
        // changes the equilibrium locally, which the optimizer's steps follow.
        let compensate = CompensateOptions {
            passes: 0,
            ..optimize.compensate.clone()
        };
        let options = OptimizeOptions {
            weights,
            compensate,
            max_iterations: supports.reoptimize_iterations,
            max_forward_solves: supports.reoptimize_forward_solves,
            optimize_orientation: false,
            optimize_rest_lengths: true,
            // Placement measures each configuration vertex by vertex against the
            // cast's target, and the supports hang on sewn vertices: a remesh
            // would renumber both. A step the aspect limit holds back is shortened.
            max_remeshes: 0,
            // Placement compares the configurations it tries by their deviation
            // after a bounded budget; a walk-back would shift each by a different
            // number of iterations (and cost up to nine checks per support). The
            // written design's own check reports on the final result.
            robustness: None,
            ..optimize.clone()
        };
        let problem = Problem::new(&base, options.physical.clone(), options.weights);
        Ok(Self {
            base,
            up,
            options,
            problem,
            stats: ReoptimizeStats::default(),
        })
    }

    /// The cast of the base design: its model at its own panels, supports and
    /// orientation, towards its sewn mesh.
    pub fn cast(&self) -> Result<Cast, SupportError> {
        let params = self.problem.params_of(&self.base, self.up);
        let model = self
            .problem
            .model(&params, &self.problem.suspended(&self.up))?;
        Cast::new(model, self.problem.target.clone(), self.up)
    }

    /// The design whose model is `model`: panel coordinates from its rest
    /// corners, supports from its supports, the base's mesh, seams and orientation.
    pub fn design_of(&self, model: &Model) -> Design {
        let mut design = self.base.clone();
        let mut panel = self.problem.layout.coordinates(&self.base);
        for (corners, rest) in self.problem.face_rest.iter().zip(&model.rest) {
            for (&k, r) in corners.iter().zip(rest) {
                panel[k] = Point2::from(*r);
            }
        }
        self.problem.layout.store(&panel, &mut design);
        design.supports = design_supports(model);
        design
    }

    /// The model and equilibrium of `design` solved from `warm`, through the
    /// optimizer's own evaluator (same suspension set, load and supports).
    fn solved(
        &self,
        design: &Design,
        warm: &[Point3<f64>],
    ) -> Result<(Model, Equilibrium), SupportError> {
        let problem = Problem::new(design, self.options.physical.clone(), self.options.weights);
        let params = problem.params_of(design, self.up);
        let mut ev = Evaluator::new(&problem, self.options.newton.clone());
        let point = ev
            .point(&params, Some(warm), None)
            .map_err(OptimizeError::from)?;
        Ok((point.model, point.equilibrium))
    }
}

impl DesignReoptimizer {
    /// The bounded optimization of `design`, started from the previous
    /// equilibrium (the branch the design was on), or from the target when a
    /// stiff new support makes that start fail.
    fn optimized(
        &self,
        design: &Design,
        cast: &Cast,
        previous: &[Point3<f64>],
    ) -> Result<Optimized, OptimizeError> {
        match optimize_from(design, self.up, Some(previous), &self.options) {
            Err(OptimizeError::Start(e)) if previous != cast.target.positions.as_slice() => {
                tracing::debug!(%e, "re-optimization from the previous equilibrium failed; from the target");
                optimize_from(design, self.up, None, &self.options)
            }
            other => other,
        }
    }
}

impl Reoptimize for DesignReoptimizer {
    fn reoptimize(
        &mut self,
        cast: &Cast,
        model: Model,
        previous: &[Point3<f64>],
    ) -> Result<(Model, Equilibrium), SupportError> {
        let design = self.design_of(&model);
        self.stats.runs += 1;
        match self.optimized(&design, cast, previous) {
            Ok(done) => {
                self.stats.iterations += done.iterations;
                self.stats.forward_solves += done.forward_solves + 1;
                tracing::debug!(
                    iterations = done.iterations,
                    forward_solves = done.forward_solves,
                    stop = ?done.stop,
                    start_rms_mm = done.naive_deviation.rms_m * 1e3,
                    objective = done.final_objective,
                    rms_mm = done.deviation.rms_m * 1e3,
                    "supports re-optimized"
                );
                self.solved(&done.design, &done.predicted)
            }
            Err(OptimizeError::Start(e)) => {
                // A support that leaves the start unsolvable from the target gets the
                // forward solve's second chance (from the previous equilibrium); if
                // that fails too, placement drops the support as unconverged.
                tracing::debug!(%e, "re-optimization could not start");
                self.stats.unsolved_starts += 1;
                EquilibriumOnly {
                    newton: self.options.newton.clone(),
                }
                .reoptimize(cast, model, previous)
            }
            Err(e) => Err(e.into()),
        }
    }
}
