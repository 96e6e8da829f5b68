//! What every solver's iteration shares once it has a direction: the cap on how
//! far one vertex may move in a step, the rounding of an energy evaluation, and
//! the backtracking (Armijo) line search.

use nalgebra::Point3;

use super::newton::{dot, Solver};
use crate::{EnergyTerms, Model};

/// Scales the step `dx` (free degrees of freedom, m, three per free vertex) so
/// that no vertex moves more than `max_step` m; returns the factor applied (1
/// when the step was short enough).
pub(super) fn cap_step(dx: &mut [f64], max_step: f64) -> f64 {
    let biggest = dx
        .chunks(3)
        .map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt())
        .fold(0.0, f64::max);
    if biggest > max_step {
        let t = max_step / biggest;
        dx.iter_mut().for_each(|v| *v *= t);
        t
    } else {
        1.0
    }
}

/// The rounding of an energy evaluation, J: 10⁻¹² of the magnitudes of its
/// terms. Energy differences below it are noise (near an equilibrium a true
/// decrease is smaller than the rounding of the sum).
pub(super) fn energy_noise(terms: &EnergyTerms) -> f64 {
    1e-12 * (terms.membrane.abs() + terms.load.abs() + terms.strings + terms.cables + terms.planes)
}

impl Solver {
    /// Backtracking line search from `x` (energy `terms` at load factor `load`)
    /// along the descent direction `dx` for gradient `g`: the first α = 1, ½, ¼, …
    /// (at most `backtracks` halvings) with a finite energy and
    /// Π(x + α·dx) − Π(x) ≤ c·α·gᵀdx + noise (c = `armijo`, noise
    /// [`energy_noise`]); returns the new state and α, or `None` when none passes.
    /// `angles` receives the tension angles of the state returned
    /// ([`crate::Assembler::energy_recording`]), for its assembly.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn backtrack(
        &self,
        model: &Model,
        x: &[Point3<f64>],
        terms: &EnergyTerms,
        g: &[f64],
        dx: &[f64],
        load: f64,
        armijo: f64,
        backtracks: usize,
        angles: &mut Vec<Option<f64>>,
    ) -> Option<(Vec<Point3<f64>>, f64)> {
        let slope = dot(g, dx);
        let e0 = terms.total();
        let noise = energy_noise(terms);
        let mut alpha = 1.0;
        for _ in 0..=backtracks {
            let xt = self.assembler.step(x, dx, alpha);
            let e = self
                .assembler
                .energy_recording(model, &xt, load, angles)
                .total();
            if e.is_finite() && e - e0 <= armijo * alpha * slope + noise {
                return Some((xt, alpha));
            }
            alpha *= 0.5;
        }
        None
    }
}
