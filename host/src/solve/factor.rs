//! Sparse Cholesky of the symmetric Hessian with faer: symbolic analysis once
//! per pattern, numeric factorization per Newton step with a diagonal shift,
//! and every solve's residual checked (faer returns Ok on singular matrices).

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Mat, Side};

use crate::physics::sparse::SymmetricCsc;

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

/// Symbolic Cholesky of one pattern, reused for every numeric factorization.
#[derive(Clone, Debug)]
pub struct SymbolicFactor {
    pattern: SymbolicSparseColMat<usize>,
    symbolic: SymbolicLlt<usize>,
}

/// A numeric factorization of A + σI, with A kept for residual checks.
#[derive(Clone, Debug)]
pub struct Factor {
    llt: Llt<usize, f64>,
    matrix: SymmetricCsc,
    /// The diagonal shift σ the factorization holds, N/m.
    pub shift: f64,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl SymbolicFactor {
    /// Analyses `a`'s lower-triangle pattern (fill-reducing ordering included).
    pub fn new(a: &SymmetricCsc) -> Result<Self, FactorError> {
        let pattern =
            SymbolicSparseColMat::new_checked(a.n, a.n, a.col_ptr.clone(), None, a.row_idx.clone());
        let symbolic = SymbolicLlt::try_new(pattern.as_ref(), Side::Lower)
            .map_err(|e| FactorError::Faer(format!("{e:?}")))?;
        Ok(Self { pattern, symbolic })
    }

    /// Numeric Cholesky of a + shift·I (a must have this pattern).
    pub fn factor(&self, a: &SymmetricCsc, shift: f64) -> Result<Factor, FactorError> {
        let mut values = a.values.clone();
        for &k in &a.diag {
            values[k] += shift;
        }
        let mat = SparseColMatRef::new(self.pattern.as_ref(), &values);
        match Llt::try_new_with_symbolic(self.symbolic.clone(), mat, Side::Lower) {
            Ok(llt) => Ok(Factor {
                llt,
                matrix: a.clone(),
                shift,
            }),
            Err(faer::sparse::linalg::LltError::Numeric(_)) => {
                Err(FactorError::NotPositiveDefinite { shift })
            }
            Err(e) => Err(FactorError::Faer(format!("{e:?}"))),
        }
    }
}

impl Factor {
    /// Solves (A + σI)·x = b (refined once when the first residual is above
    /// `tolerance`), and returns x with its relative
    /// residual ‖(A + σI)x − b‖/‖b‖; errors when that exceeds `tolerance`.
    pub fn solve(&self, b: &[f64], tolerance: f64) -> Result<(Vec<f64>, f64), FactorError> {
        let n = self.matrix.n;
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
        let mut rel = norm(&self.residual(&x, b)) / bn;
        if rel > tolerance {
            let dx = self.raw_solve(&self.residual(&x, b));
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

    fn raw_solve(&self, b: &[f64]) -> Vec<f64> {
        let rhs = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
        let sol = self.llt.solve(&rhs);
        (0..b.len()).map(|i| sol[(i, 0)]).collect()
    }

    /// (A + σI)x − b.
    fn residual(&self, x: &[f64], b: &[f64]) -> Vec<f64> {
        let mut ax = self.matrix.mul_vec(x, self.shift);
        for (a, bi) in ax.iter_mut().zip(b) {
            *a -= bi;
        }
        ax
    }

    /// The matrix A this factorization was built from (without the shift).
    pub fn matrix(&self) -> &SymmetricCsc {
        &self.matrix
    }
}
