//! Numeric sparse Cholesky factors of the shifted Hessian (made by
//! [`super::SymbolicFactor`]) and their solves, every solve's residual checked
//! (faer returns Ok on singular matrices).

use std::sync::{Arc, Weak};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{simplicial, supernodal, SymbolicCholeskyRaw};
use faer::{Conj, MatMut, Par};

use super::symbolic::{Analysis, Pool};
use crate::sparse::lower_mul_vec;

/// Why a factorization or solve failed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum FactorError {
    /// The shifted matrix is not positive definite.
    #[error("Cholesky met a non-positive pivot (diagonal shift {shift:e} N/m)")]
    NotPositiveDefinite {
        /// The diagonal shift that was tried, N/m.
        shift: f64,
    },
    /// faer refused the pattern or ran out of memory.
    #[error("sparse factorization: {0}")]
    Faer(String),
    /// A solve whose residual is too large (singular or ill-conditioned matrix).
    #[error("solve residual {residual:e} exceeds {tolerance:e} (relative to the right-hand side)")]
    Residual {
        /// ‖(A + σI)x − b‖ / ‖b‖.
        residual: f64,
        /// The accepted bound.
        tolerance: f64,
    },
    /// A right-hand side of the wrong length or with NaN.
    #[error("right-hand side: {0}")]
    BadRhs(String),
}

/// A numeric factorization of A + σI, with A's values kept for residual checks.
#[derive(Clone, Debug)]
pub struct Factor {
    analysis: Arc<Analysis>,
    /// Where the factor values go when this factor is dropped.
    pool: Weak<Pool>,
    /// faer's factor values of P(A + σI)Pᵀ.
    l: Vec<f64>,
    /// A's lower triangle on the analysed pattern (without the shift).
    values: Vec<f64>,
    /// The diagonal shift σ the factorization holds, N/m.
    pub shift: f64,
}

impl Drop for Factor {
    fn drop(&mut self) {
        if let Some(pool) = self.pool.upgrade() {
            pool.give(std::mem::take(&mut self.l));
        }
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl Factor {
    pub(super) fn new(
        analysis: Arc<Analysis>,
        pool: Weak<Pool>,
        l: Vec<f64>,
        values: Vec<f64>,
        shift: f64,
    ) -> Self {
        Self {
            analysis,
            pool,
            l,
            values,
            shift,
        }
    }

    /// Solves (A + σI)·x = b (refined once when the first residual is above
    /// `tolerance`), and returns x with its relative
    /// residual ‖(A + σI)x − b‖/‖b‖; errors when that exceeds `tolerance`.
    pub fn solve(&self, b: &[f64], tolerance: f64) -> Result<(Vec<f64>, f64), FactorError> {
        let n = self.analysis.n;
        if b.len() != n {
            return Err(FactorError::BadRhs(format!(
                "length {} for a {n}×{n} system",
                b.len()
            )));
        }
        if b.iter().any(|v| !v.is_finite()) {
            return Err(FactorError::BadRhs("not finite".into()));
        }
        let bn = norm(b);
        if bn == 0.0 {
            return Ok((vec![0.0; n], 0.0));
        }
        let mut x = self.raw_solve(b);
        let r = self.residual(&x, b);
        let mut rel = norm(&r) / bn;
        if rel > tolerance {
            let dx = self.raw_solve(&r);
            let refined: Vec<f64> = x.iter().zip(&dx).map(|(a, d)| a - d).collect();
            let rel2 = norm(&self.residual(&refined, b)) / bn;
            if rel2 < rel {
                (x, rel) = (refined, rel2);
            }
        }
        if rel.is_nan() || rel > tolerance {
            return Err(FactorError::Residual {
                residual: rel,
                tolerance,
            });
        }
        Ok((x, rel))
    }

    /// (A + σI)⁻¹·b without the residual check, for preconditioning (where an
    /// inaccurate solve costs iterations, not correctness). `b` must have the
    /// matrix's dimension.
    pub fn apply_inverse(&self, b: &[f64]) -> Vec<f64> {
        self.raw_solve(b)
    }

    /// x = Pᵀ·(L·Lᴴ)⁻¹·P·b.
    fn raw_solve(&self, b: &[f64]) -> Vec<f64> {
        let an = &self.analysis;
        let mut x: Vec<f64> = an.fwd.iter().map(|&i| b[i]).collect();
        let mut mem = MemBuffer::new(an.solve_req);
        let stack = MemStack::new(&mut mem);
        let rhs = MatMut::from_column_major_slice_mut(&mut x, an.n, 1);
        match an.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => simplicial::SimplicialLltRef::new(s, &self.l)
                .solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack),
            SymbolicCholeskyRaw::Supernodal(s) => supernodal::SupernodalLltRef::new(s, &self.l)
                .solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack),
        }
        an.inv.iter().map(|&i| x[i]).collect()
    }

    /// (A + σI)x − b.
    fn residual(&self, x: &[f64], b: &[f64]) -> Vec<f64> {
        let an = &self.analysis;
        let mut ax = lower_mul_vec(&an.col_ptr, &an.row_idx, &self.values, x, self.shift);
        for (a, bi) in ax.iter_mut().zip(b) {
            *a -= bi;
        }
        ax
    }
}
