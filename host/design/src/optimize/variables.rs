//! The variable vector of the local optimization and its mapping to
//! [`Params`].
//!
//! z = [X / D, a, b, s / D] (s the support variables): lengths in units of the target diagonal
//! D so that one step size fits every model size; (a, b) are the tangent-plane chart
//! of orientations around the start d₀ (radians to first order). Panel rotation is
//! part of X (the membrane is orthotropic, so turning a panel turns its grain);
//! panel translation is a gauge freedom, removed from every gradient and so from
//! every step.

use nalgebra::{Point2, Unit, Vector3};

use super::problem::{Params, Problem};
use super::OptimizeOptions;
use crate::adjoint::{chart, Gradient};

/// The variable vector of the optimizer and its mapping to [`Params`].
pub(super) struct Layout {
    n_panel: usize,
    orientation: bool,
    rest: bool,
    n_supports: usize,
    /// Largest panel-triangle aspect ratio a step may create: `max_aspect`, or a
    /// quarter above the start's worst when that is above it already (the
    /// remesher's slivers), since any step makes a sliver a little worse.
    pub(super) max_aspect: f64,
    diag: f64,
    d0: Unit<Vector3<f64>>,
    base: Params,
}

impl Layout {
    /// The layout of `problem` with variables starting at `base`.
    pub(super) fn new(problem: &Problem, base: &Params, options: &OptimizeOptions) -> Self {
        Self {
            n_panel: base.panel.len(),
            orientation: options.optimize_orientation,
            rest: options.optimize_rest_lengths && !base.support_values().is_empty(),
            n_supports: base.support_values().len(),
            max_aspect: options.max_aspect.max(1.25 * problem.worst_aspect(base)),
            diag: problem.diag(),
            d0: base.up,
            base: base.clone(),
        }
    }

    fn len(&self) -> usize {
        2 * self.n_panel
            + if self.orientation { 2 } else { 0 }
            + if self.rest { self.n_supports } else { 0 }
    }

    pub(super) fn encode(&self, p: &Params) -> Vec<f64> {
        let mut z = Vec::with_capacity(self.len());
        for v in &p.panel {
            z.push(v.x / self.diag);
            z.push(v.y / self.diag);
        }
        if self.orientation {
            // The chart is centred on d₀ and the start is d₀.
            z.extend([0.0, 0.0]);
        }
        if self.rest {
            z.extend(p.support_values().iter().map(|l| l / self.diag));
        }
        z
    }

    pub(super) fn decode(&self, z: &[f64]) -> Params {
        let panel = (0..self.n_panel)
            .map(|i| Point2::new(z[2 * i] * self.diag, z[2 * i + 1] * self.diag))
            .collect();
        let mut k = 2 * self.n_panel;
        let up = if self.orientation {
            k += 2;
            chart(&self.d0, z[k - 2], z[k - 1]).0
        } else {
            self.base.up
        };
        let mut params = Params {
            panel,
            up,
            ..self.base.clone()
        };
        if self.rest {
            let s: Vec<f64> = z[k..k + self.n_supports]
                .iter()
                .map(|l| l * self.diag)
                .collect();
            params.set_support_values(&s);
        }
        params
    }

    pub(super) fn gradient(&self, z: &[f64], g: &Gradient) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len());
        for v in &g.panel {
            out.push(v.x * self.diag);
            out.push(v.y * self.diag);
        }
        let mut k = 2 * self.n_panel;
        if self.orientation {
            let (_, j) = chart(&self.d0, z[k], z[k + 1]);
            out.push(g.up.dot(&j[0]));
            out.push(g.up.dot(&j[1]));
            k += 2;
        }
        if self.rest {
            out.extend(g.support_values().iter().map(|v| v * self.diag));
        }
        debug_assert_eq!(k + if self.rest { self.n_supports } else { 0 }, out.len());
        out
    }

    /// The slots of the orientation chart (a, b) in the variable vector, if d is a
    /// variable.
    pub(super) fn orientation_slots(&self) -> Option<std::ops::Range<usize>> {
        self.orientation
            .then(|| 2 * self.n_panel..2 * self.n_panel + 2)
    }

    /// Largest panel-vertex move of step `dz`, in units of D.
    pub(super) fn panel_move(&self, dz: &[f64]) -> f64 {
        (0..self.n_panel)
            .map(|i| dz[2 * i].hypot(dz[2 * i + 1]))
            .fold(0.0, f64::max)
    }
}
