//! The symbolic half of the sparse Cholesky, done once per Hessian pattern:
//! faer's fill-reducing ordering (AMD) and symbolic factorization, and the
//! permutation applied to the pattern once, so that each numeric factorization
//! only gathers the values into the permuted pattern and runs faer's
//! supernodal (or simplicial) kernel on storage kept between factorizations.
//!
//! With P the ordering (faer's `perm_fwd`, `fwd[i]` = original index of
//! permuted index i; `perm_inv` its inverse), the factorized matrix is
//! M = P(A + σI)Pᵀ, M(i, j) = A(`fwd[i]`, `fwd[j]`) + σδᵢⱼ, and A's stored entry
//! (r, c) lands at (`inv[r]`, `inv[c]`). faer's high-level `Llt` builds M by
//! permuting the whole matrix and allocates the factor and its workspace on
//! every call; this is the same arithmetic on the same kernel, so the factor
//! is the same to the last bit.

use std::sync::{Arc, Mutex};

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, simplicial, supernodal, CholeskySymbolicParams, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Par, Side};

use super::factor::{Factor, FactorError};
use crate::sparse::SymmetricCsc;

/// How many factor value buffers a pattern keeps for reuse: one for the
/// attempt in flight and one held by the last factor (a Newton step drops its
/// factor before the next one; the trust region holds its preconditioner).
const POOLED_FACTORS: usize = 2;

/// Everything fixed by the pattern, shared by a [`SymbolicFactor`] and all the
/// [`Factor`]s it produces.
#[derive(Debug)]
pub(super) struct Analysis {
    /// Dimension.
    pub(super) n: usize,
    /// A's lower-triangle pattern (original order), for residual products.
    pub(super) col_ptr: Vec<usize>,
    /// Row indices of A's pattern.
    pub(super) row_idx: Vec<usize>,
    /// faer's symbolic factorization of P·A·Pᵀ (it holds P).
    pub(super) symbolic: SymbolicCholesky<usize>,
    /// `fwd[i]`: original index of permuted index i.
    pub(super) fwd: Vec<usize>,
    /// `inv[r]`: permuted index of original index r.
    pub(super) inv: Vec<usize>,
    /// M's pattern in the triangle faer's kernel reads (lower for supernodal,
    /// upper for simplicial).
    pattern: SymbolicSparseColMat<usize>,
    /// `source[k]`: A's slot of M's slot k.
    source: Vec<usize>,
    /// M's diagonal slots.
    diagonal: Vec<usize>,
    /// Workspace of one numeric factorization.
    factor_req: StackReq,
    /// Workspace of one solve with one right-hand side.
    pub(super) solve_req: StackReq,
}

/// Storage reused across numeric factorizations of one pattern.
#[derive(Default)]
pub(super) struct Pool {
    /// Factor value buffers of failed attempts and dropped factors.
    values: Mutex<Vec<Vec<f64>>>,
    /// M's values and the factorization workspace.
    workspace: Mutex<Option<Workspace>>,
}

struct Workspace {
    values: Vec<f64>,
    mem: MemBuffer,
}

impl std::fmt::Debug for Pool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pool").finish_non_exhaustive()
    }
}

impl Pool {
    /// Hands a factor value buffer back for the next factorization.
    pub(super) fn give(&self, values: Vec<f64>) {
        if let Ok(mut held) = self.values.lock() {
            if held.len() < POOLED_FACTORS {
                held.push(values);
            }
        }
    }

    fn take(&self, len: usize) -> Vec<f64> {
        let reused = self.values.lock().ok().and_then(|mut held| held.pop());
        match reused {
            Some(v) if v.len() == len => v,
            _ => vec![0.0; len],
        }
    }
}

/// Symbolic Cholesky of one pattern, reused for every numeric factorization.
/// Clones share the analysis and the reused storage (a clone used on another
/// thread at the same time allocates its own workspace instead of waiting).
#[derive(Clone, Debug)]
pub struct SymbolicFactor {
    analysis: Arc<Analysis>,
    pool: Arc<Pool>,
}

fn faer_error(e: impl std::fmt::Debug) -> FactorError {
    FactorError::Faer(format!("{e:?}"))
}

impl Analysis {
    fn new(a: &SymmetricCsc) -> Result<Self, FactorError> {
        let n = a.n;
        let original =
            SymbolicSparseColMat::new_checked(n, n, a.col_ptr.clone(), None, a.row_idx.clone());
        let symbolic = factorize_symbolic_cholesky(
            original.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(faer_error)?;
        let (fwd, inv) = match symbolic.perm() {
            Some(p) => {
                let (fwd, inv) = p.arrays();
                (fwd.to_vec(), inv.to_vec())
            }
            None => ((0..n).collect(), (0..n).collect()),
        };
        let upper = matches!(symbolic.raw(), SymbolicCholeskyRaw::Simplicial(_));
        // (column, A's slot, row) of every entry of M's stored triangle, each
        // column in the order of A's slots: the order faer's own permutation
        // leaves them in, which the simplicial kernel's update order (and so
        // its rounding) follows.
        let mut entries = Vec::with_capacity(a.nnz());
        for c in 0..n {
            for k in a.col_ptr[c]..a.col_ptr[c + 1] {
                let (pr, pc) = (inv[a.row_idx[k]], inv[c]);
                let (lo, hi) = (pr.min(pc), pr.max(pc));
                entries.push(if upper { (hi, k, lo) } else { (lo, k, hi) });
            }
        }
        entries.sort_unstable();
        let mut col_ptr = vec![0; n + 1];
        for &(c, _, _) in &entries {
            col_ptr[c + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let row_idx = entries.iter().map(|e| e.2).collect();
        let source = entries.iter().map(|e| e.1).collect();
        let diagonal = (0..entries.len())
            .filter(|&k| entries[k].0 == entries[k].2)
            .collect();
        let pattern = SymbolicSparseColMat::new_unsorted_checked(n, n, col_ptr, None, row_idx);
        let (factor_req, solve_req) = match symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => (
                simplicial::factorize_simplicial_numeric_llt_scratch::<usize, f64>(n),
                s.solve_in_place_scratch::<f64>(1),
            ),
            SymbolicCholeskyRaw::Supernodal(s) => (
                supernodal::factorize_supernodal_numeric_llt_scratch::<usize, f64>(
                    s,
                    Par::Seq,
                    Default::default(),
                ),
                s.solve_in_place_scratch::<f64>(1, Par::Seq),
            ),
        };
        Ok(Self {
            n,
            col_ptr: a.col_ptr.clone(),
            row_idx: a.row_idx.clone(),
            symbolic,
            fwd,
            inv,
            pattern,
            source,
            diagonal,
            factor_req,
            solve_req,
        })
    }

    /// Factor values of M = P(A + σI)Pᵀ into `l` (`values`: A's lower
    /// triangle; `m`, `mem`: workspace). Err on a non-positive pivot.
    fn numeric(
        &self,
        l: &mut [f64],
        values: &[f64],
        shift: f64,
        m: &mut Vec<f64>,
        mem: &mut MemBuffer,
    ) -> Result<(), ()> {
        m.clear();
        m.extend(self.source.iter().map(|&k| values[k]));
        for &k in &self.diagonal {
            m[k] += shift;
        }
        let mat = SparseColMatRef::new(self.pattern.as_ref(), m);
        let stack = MemStack::new(mem);
        let done = match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                l.fill(0.0);
                simplicial::factorize_simplicial_numeric_llt(l, mat, Default::default(), s, stack)
                    .map(|_| ())
            }
            SymbolicCholeskyRaw::Supernodal(s) => supernodal::factorize_supernodal_numeric_llt(
                l,
                mat,
                Default::default(),
                s,
                Par::Seq,
                stack,
                Default::default(),
            )
            .map(|_| ()),
        };
        done.map_err(|_| ())
    }
}

impl SymbolicFactor {
    /// Analyses `a`'s lower-triangle pattern (fill-reducing ordering included).
    pub fn new(a: &SymmetricCsc) -> Result<Self, FactorError> {
        Ok(Self {
            analysis: Arc::new(Analysis::new(a)?),
            pool: Arc::default(),
        })
    }

    /// Numeric Cholesky of a + shift·I (a must have this pattern; `shift` in
    /// the units of a, N/m). NotPositiveDefinite when a pivot is not positive.
    pub fn factor(&self, a: &SymmetricCsc, shift: f64) -> Result<Factor, FactorError> {
        let an = &self.analysis;
        if a.n != an.n || a.col_ptr != an.col_ptr {
            return Err(FactorError::Faer(format!(
                "a {}×{} matrix with {} entries for a pattern of {}×{} with {}",
                a.n,
                a.n,
                a.nnz(),
                an.n,
                an.n,
                an.row_idx.len()
            )));
        }
        let mut l = self.pool.take(an.symbolic.len_val());
        // A clone busy on another thread: work in a workspace of our own.
        let mut held = self.pool.workspace.try_lock().ok();
        let mut own = None;
        let ws = match held.as_deref_mut() {
            Some(slot) => slot,
            None => &mut own,
        };
        let ws = match ws {
            Some(ws) => ws,
            None => ws.insert(Workspace {
                values: Vec::with_capacity(an.source.len()),
                mem: MemBuffer::try_new(an.factor_req).map_err(faer_error)?,
            }),
        };
        match an.numeric(&mut l, &a.values, shift, &mut ws.values, &mut ws.mem) {
            Ok(()) => Ok(Factor::new(
                Arc::clone(&self.analysis),
                Arc::downgrade(&self.pool),
                l,
                a.values.clone(),
                shift,
            )),
            Err(()) => {
                self.pool.give(l);
                Err(FactorError::NotPositiveDefinite { shift })
            }
        }
    }
}

#[cfg(test)]
impl SymbolicFactor {
    /// Whether faer chose its supernodal kernel for this pattern.
    pub(super) fn is_supernodal(&self) -> bool {
        matches!(
            self.analysis.symbolic.raw(),
            SymbolicCholeskyRaw::Supernodal(_)
        )
    }
}
