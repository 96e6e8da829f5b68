//! The Newton direction: the Hessian plus the smallest diagonal shift σ for which
//! the sparse Cholesky succeeds, its solve passes and the result descends.

use super::factor::{Factor, FactorError};
use super::newton::dot;
use super::params::{NewtonParams, SolveStats};
use super::Solver;

impl Solver {
    /// Newton direction −(H + σI)⁻¹g, raising σ until the Cholesky succeeds,
    /// the solve's residual passes and the direction descends.
    ///
    /// σ starts at a tenth of the last step's shift (or 0), and after a failure
    /// jumps to the last shift that worked (at least 10⁻⁴ of the mean diagonal:
    /// the out-of-plane stiffness an unstressed membrane lacks is of the order
    /// of the load's own stiffness, far below the in-plane one), then grows ×10.
    pub(super) fn direction(
        &mut self,
        g: &[f64],
        p: &NewtonParams,
        stats: &mut SolveStats,
    ) -> Option<Vec<f64>> {
        let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
        self.shifted_solve(false, g, &rhs, p, stats)
            .map(|(dx, _)| dx)
    }

    /// Factorizes the Hessian (`projected`: [`crate::Assembler::projected`], else
    /// [`crate::Assembler::hessian`]) plus the smallest shift of the schedule
    /// ([`Solver::direction`]) for which the solve of `rhs` passes and its
    /// result x satisfies xᵀg < 0 (a descent direction for gradient g);
    /// returns x and the factorization.
    pub(super) fn shifted_solve(
        &mut self,
        projected: bool,
        g: &[f64],
        rhs: &[f64],
        p: &NewtonParams,
        stats: &mut SolveStats,
    ) -> Option<(Vec<f64>, Factor)> {
        let h = if projected {
            &self.assembler.projected
        } else {
            &self.assembler.hessian
        };
        let base = 1e-4 * h.mean_abs_diagonal().max(f64::MIN_POSITIVE);
        let mut shift = if self.last_shift > 10.0 * base {
            0.1 * self.last_shift
        } else {
            0.0
        };
        for _ in 0..p.max_shifts {
            stats.factorizations += 1;
            let ok = self
                .symbolic
                .factor(h, shift)
                .and_then(|f| f.solve(rhs, p.step_solve_tolerance).map(|s| (f, s)))
                .and_then(|(f, (dx, _))| {
                    if dot(&dx, g) < 0.0 {
                        Ok((dx, f))
                    } else {
                        Err(FactorError::NotPositiveDefinite { shift })
                    }
                });
            match ok {
                Ok(found) => {
                    self.last_shift = shift;
                    if shift > 0.0 {
                        self.remembered_shift = shift;
                    }
                    stats.max_shift = stats.max_shift.max(shift);
                    return Some(found);
                }
                Err(e) => {
                    stats.failed_factorizations += 1;
                    tracing::debug!(%e, "newton step rejected, raising the diagonal shift");
                    shift = if shift == 0.0 {
                        base.max(self.remembered_shift)
                    } else {
                        10.0 * shift
                    };
                }
            }
        }
        None
    }
}
