//! Sobolev preconditioning of the panel gradient.
//!
//! The adjoint gradient dO/dX is a per-vertex field: where one vertex of the target
//! is off, the gradient pulls that one panel vertex, and a step along it distorts a
//! few rest triangles by far more than the fabric's strain, so the forward solve
//! starts far from equilibrium and the step gains little. Measuring steps in the H¹
//! metric ‖u‖² + s‖∇u‖² instead of ℓ² turns the gradient into the smooth field
//! P·g, P = (I + s·L)⁻¹ with L the graph Laplacian of each panel's triangulation
//! (uniform weights, one block per panel, applied to the x and y components alike);
//! s = (k·ℓ̄)²/ℓ̄² = k² for a smoothing length of k mean edges. P is symmetric
//! positive definite, so it serves as the initial inverse Hessian of L-BFGS (the
//! two-loop recursion stays a descent method), and L·1 = 0 keeps each panel's
//! mean — the translation gauge — untouched.

use std::collections::BTreeSet;
use std::ops::Range;

use crate::panels::spd::{SpdError, SpdSolver};

use super::problem::Problem;

/// P = (I + s·L)⁻¹ per panel, factorized once per problem.
pub struct Smoother {
    blocks: Vec<(Range<usize>, SpdSolver)>,
}

impl Smoother {
    /// The smoother of `problem`'s panels with smoothing length `edges` mean edge
    /// lengths (> 0).
    pub fn new(problem: &Problem, edges: f64) -> Result<Self, SpdError> {
        let s = edges * edges;
        let mut blocks = Vec::with_capacity(problem.panel_ranges.len());
        for range in &problem.panel_ranges {
            let mut links = BTreeSet::new();
            for f in &problem.face_rest {
                if !range.contains(&f[0]) {
                    continue;
                }
                for k in 0..3 {
                    let (a, b) = (f[k] - range.start, f[(k + 1) % 3] - range.start);
                    links.insert((a.min(b), a.max(b)));
                }
            }
            let n = range.len();
            let mut entries: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, 1.0)).collect();
            for &(a, b) in &links {
                entries.extend([(a, a, s), (b, b, s), (a, b, -s), (b, a, -s)]);
            }
            blocks.push((range.clone(), SpdSolver::new(n, &entries)?));
        }
        Ok(Self { blocks })
    }

    /// Applies P in place to the panel part of `z`-space vector `v` (panel vertex i
    /// at entries 2i, 2i+1); the rest of `v` is left as it is, and so is a block
    /// whose solve fails its residual check (P is then the identity there, still
    /// positive definite).
    pub fn apply(&self, v: &mut [f64]) {
        for (range, solver) in &self.blocks {
            for c in 0..2 {
                let b: Vec<f64> = range.clone().map(|i| v[2 * i + c]).collect();
                match solver.solve(&b) {
                    Ok(x) => {
                        for (i, xi) in range.clone().zip(x) {
                            v[2 * i + c] = xi;
                        }
                    }
                    Err(e) => tracing::debug!(%e, "smoother solve failed; block left as is"),
                }
            }
        }
    }
}
