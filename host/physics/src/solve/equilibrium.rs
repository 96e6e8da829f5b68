//! The result of a forward solve: the equilibrium, its residual and counters,
//! and the factorization of its exact Hessian for adjoint solves and
//! first-order predictions of the next equilibrium.

use nalgebra::{Point3, Vector3};

use super::factor::{Factor, FactorError};
use super::newton::SolveStats;
use super::SolveError;
use crate::EnergyTerms;

/// The result of a forward solve. When `converged`, `positions` is an
/// equilibrium and the exact Hessian there is factorized for adjoint solves.
#[derive(Clone, Debug)]
pub struct Equilibrium {
    /// Deformed positions, m: the equilibrium when converged; else the state
    /// closest to it (lowest `residual_rel`) of the equilibrium at
    /// `load_factor` and the last states of the solve's stages at full load.
    pub positions: Vec<Point3<f64>>,
    /// Whether the residual reached the tolerance at full load.
    pub converged: bool,
    /// Relative force residual of `positions` under the full load.
    pub residual_rel: f64,
    /// Highest load factor at which an equilibrium was reached (1 = full load;
    /// 0 when none was).
    pub load_factor: f64,
    /// Energy by term at `positions` under the full load, J.
    pub terms: EnergyTerms,
    /// ∂Π/∂x̄ per vertex at `positions`, N (at fixed vertices: their reaction).
    pub gradient: Vec<Vector3<f64>>,
    /// Counters.
    pub stats: SolveStats,
    /// Free-vertex numbering of the Hessian.
    pub block: Vec<Option<usize>>,
    /// Factorization of the exact Hessian at `positions` (None when it is not
    /// positive definite, i.e. the equilibrium is not strictly stable).
    pub factor: Option<Factor>,
}

impl Equilibrium {
    /// Summed force the suspension exerts on the fabric, Σ_fixed ∂Π/∂x̄ᵥ, N.
    pub fn reaction(&self) -> Vector3<f64> {
        self.block
            .iter()
            .zip(&self.gradient)
            .filter(|(b, _)| b.is_none())
            .map(|(_, g)| *g)
            .sum()
    }

    /// The free components of a per-vertex field, in Hessian order (for
    /// right-hand sides such as ∂O/∂x̄).
    pub fn gather(&self, field: &[Vector3<f64>]) -> Vec<f64> {
        let mut out = vec![0.0; 3 * self.block.iter().flatten().count()];
        for (v, b) in self.block.iter().enumerate() {
            if let Some(b) = b {
                out[3 * b..3 * b + 3].copy_from_slice(field[v].as_slice());
            }
        }
        out
    }

    /// A per-vertex field from free components in Hessian order (zero at the
    /// fixed vertices), e.g. the adjoint λ.
    pub fn scatter(&self, free: &[f64]) -> Vec<Vector3<f64>> {
        self.block
            .iter()
            .map(|b| {
                b.map_or_else(Vector3::zeros, |b| {
                    Vector3::new(free[3 * b], free[3 * b + 1], free[3 * b + 2])
                })
            })
            .collect()
    }

    /// First-order prediction of how the equilibrium moves when a parameter z
    /// changes by Δz: differentiating g(x*(z), z) = 0 gives
    /// Δx = −H⁻¹·(∂g/∂z·Δz), with H the exact Hessian held in
    /// [`Equilibrium::factor`]. `dg` is ∂g/∂z·Δz per vertex (N; the fixed
    /// vertices' entries are ignored); returns the predicted positions
    /// x* + Δx (m), a warm start for the solve at z + Δz, and the relative
    /// residual of the linear solve, which must be ≤ `tolerance`.
    pub fn predict(
        &self,
        dg: &[Vector3<f64>],
        tolerance: f64,
    ) -> Result<(Vec<Point3<f64>>, f64), SolveError> {
        self.check_forces(dg)?;
        let factor = self.factor.as_ref().ok_or(SolveError::NoFactorization)?;
        let (step, residual) = self.predict_step(factor, dg, tolerance)?;
        let x = self
            .positions
            .iter()
            .zip(&step)
            .map(|(p, d)| p + d)
            .collect();
        Ok((x, residual))
    }

    /// The step Δx = −H⁻¹·dg of [`Equilibrium::predict`] with `factor` standing for
    /// H: the exact Hessian's factorization, or a stand-in where that is not positive
    /// definite (e.g. the shifted projected Hessian). Returns Δx per vertex (m, zero
    /// at the fixed vertices) and the relative residual of the linear solve, which
    /// must be ≤ `tolerance`.
    pub fn predict_step(
        &self,
        factor: &Factor,
        dg: &[Vector3<f64>],
        tolerance: f64,
    ) -> Result<(Vec<Vector3<f64>>, f64), SolveError> {
        self.check_forces(dg)?;
        let rhs: Vec<f64> = self.gather(dg).iter().map(|v| -v).collect();
        let (dx, residual) = factor.solve(&rhs, tolerance)?;
        Ok((self.scatter(&dx), residual))
    }

    /// A per-vertex force field must have one entry per vertex.
    fn check_forces(&self, dg: &[Vector3<f64>]) -> Result<(), SolveError> {
        if dg.len() != self.positions.len() {
            return Err(SolveError::Factor(FactorError::BadRhs(format!(
                "{} vertex forces for {} vertices",
                dg.len(),
                self.positions.len()
            ))));
        }
        Ok(())
    }

    /// Solves H·λ = b with the exact Hessian at equilibrium (b over the free
    /// degrees of freedom in Hessian order); returns λ and the relative residual,
    /// which must be ≤ `tolerance`.
    pub fn solve_adjoint(&self, b: &[f64], tolerance: f64) -> Result<(Vec<f64>, f64), SolveError> {
        let f = self.factor.as_ref().ok_or(SolveError::NoFactorization)?;
        Ok(f.solve(b, tolerance)?)
    }
}
