//! A sparse symmetric positive-definite solve (faer Cholesky) whose every solve is
//! checked by its residual, because faer may factorize a singular matrix "Ok".

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

/// Why a sparse solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpdError {
    /// The matrix could not be built or factorized (not positive definite).
    #[error("factorization failed: {0}")]
    Factor(String),
    /// The solve's relative residual ‖Ax − b‖/‖b‖ exceeded the tolerance.
    #[error("solve residual {0:.3e} too large (matrix singular or ill-conditioned)")]
    Residual(f64),
}

/// Relative residual a solve must reach to be trusted.
const RESIDUAL_TOL: f64 = 1e-8;

/// A factorized SPD matrix, kept for repeated solves (ARAP's global step).
pub struct SpdSolver {
    entries: Vec<(usize, usize, f64)>,
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl SpdSolver {
    /// Factorizes the n×n matrix given by `entries` (row, col, value); duplicates are
    /// summed; both triangles must be present (the matrix is used for the residual).
    pub fn new(n: usize, entries: &[(usize, usize, f64)]) -> Result<Self, SpdError> {
        let triplets: Vec<Triplet<usize, usize, f64>> = entries
            .iter()
            .map(|&(r, c, v)| Triplet::new(r, c, v))
            .collect();
        let matrix = SparseColMat::try_new_from_triplets(n, n, &triplets)
            .map_err(|e| SpdError::Factor(format!("{e:?}")))?;
        let llt = matrix
            .sp_cholesky(Side::Lower)
            .map_err(|e| SpdError::Factor(format!("{e:?}")))?;
        Ok(Self {
            entries: entries.to_vec(),
            llt,
        })
    }

    /// Solves A·x = b and checks the residual.
    pub fn solve(&self, b: &[f64]) -> Result<Vec<f64>, SpdError> {
        let n = b.len();
        let rhs = Mat::from_fn(n, 1, |i, _| b[i]);
        let x = self.llt.solve(&rhs);
        let mut ax = vec![0.0; n];
        for &(r, c, v) in &self.entries {
            ax[r] += v * x[(c, 0)];
        }
        let (mut r2, mut b2) = (0.0, 0.0);
        for i in 0..n {
            r2 += (ax[i] - b[i]).powi(2);
            b2 += b[i] * b[i];
        }
        let rel = if b2 > 0.0 {
            (r2 / b2).sqrt()
        } else {
            r2.sqrt()
        };
        if !rel.is_finite() || rel > RESIDUAL_TOL {
            return Err(SpdError::Residual(rel));
        }
        Ok((0..n).map(|i| x[(i, 0)]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_spd_system_with_summed_duplicates() {
        let entries = [
            (0, 0, 2.0),
            (0, 0, 2.0),
            (0, 1, 1.0),
            (1, 0, 1.0),
            (1, 1, 3.0),
        ];
        let s = SpdSolver::new(2, &entries).unwrap();
        let x = s.solve(&[1.0, 2.0]).unwrap();
        assert!((4.0 * x[0] + x[1] - 1.0).abs() < 1e-12);
        assert!((x[0] + 3.0 * x[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn singular_matrix_is_caught() {
        let entries = [(0, 0, 1.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, 1.0)];
        let result = SpdSolver::new(2, &entries).and_then(|s| s.solve(&[1.0, 0.0]));
        assert!(result.is_err());
    }
}
