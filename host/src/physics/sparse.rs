//! The sparse symmetric Hessian: lower triangle in compressed sparse columns,
//! its pattern built once per model and element-to-slot tables for assembly.

/// Marks an element-matrix entry that is not stored (upper triangle or a
/// fixed degree of freedom).
pub const NO_SLOT: u32 = u32::MAX;

/// A symmetric matrix stored as its lower triangle (row ≥ column) in CSC.
/// Units are those of the Hessian it holds (N/m).
#[derive(Clone, Debug)]
pub struct SymmetricCsc {
    /// Dimension.
    pub n: usize,
    /// Column pointers, length n + 1.
    pub col_ptr: Vec<usize>,
    /// Row index of each stored entry (sorted within a column).
    pub row_idx: Vec<usize>,
    /// Stored values, aligned with `row_idx`.
    pub values: Vec<f64>,
    /// Slot of each diagonal entry.
    pub diag: Vec<usize>,
}

impl SymmetricCsc {
    /// An all-zero matrix over `blocks` 3×3 vertex blocks (dofs 3k..3k+2 belong
    /// to block k) whose lower triangle holds every coupled block pair in
    /// `pairs` (either order) and the full diagonal blocks.
    pub fn from_block_pattern(blocks: usize, pairs: &mut Vec<(usize, usize)>) -> Self {
        for p in pairs.iter_mut() {
            if p.0 < p.1 {
                *p = (p.1, p.0);
            }
        }
        pairs.extend((0..blocks).map(|k| (k, k)));
        pairs.sort_unstable_by_key(|&(r, c)| (c, r));
        pairs.dedup();
        let n = 3 * blocks;
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(9 * pairs.len());
        let mut diag = Vec::with_capacity(n);
        col_ptr.push(0);
        let mut start = 0;
        for b in 0..blocks {
            let mut end = start;
            while end < pairs.len() && pairs[end].1 == b {
                end += 1;
            }
            for q in 0..3 {
                diag.push(row_idx.len());
                for &(a, _) in &pairs[start..end] {
                    let first = if a == b { q } else { 0 };
                    row_idx.extend((first..3).map(|p| 3 * a + p));
                }
                col_ptr.push(row_idx.len());
            }
            start = end;
        }
        let nnz = row_idx.len();
        Self {
            n,
            col_ptr,
            row_idx,
            values: vec![0.0; nnz],
            diag,
        }
    }

    /// Slot of entry (r, c) with r ≥ c, if stored.
    pub fn slot(&self, r: usize, c: usize) -> Option<usize> {
        let (lo, hi) = (self.col_ptr[c], self.col_ptr[c + 1]);
        self.row_idx[lo..hi].binary_search(&r).ok().map(|k| lo + k)
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// y = (A + shift·I)·x using both triangles.
    pub fn mul_vec(&self, x: &[f64], shift: f64) -> Vec<f64> {
        lower_mul_vec(&self.col_ptr, &self.row_idx, &self.values, x, shift)
    }

    /// Mean absolute diagonal entry (0 for an empty matrix).
    pub fn mean_abs_diagonal(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        self.diag.iter().map(|&k| self.values[k].abs()).sum::<f64>() / self.n as f64
    }

    /// The dense symmetric matrix (both triangles), for tests and small problems.
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let mut m = nalgebra::DMatrix::zeros(self.n, self.n);
        for c in 0..self.n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                m[(self.row_idx[k], c)] = self.values[k];
                m[(c, self.row_idx[k])] = self.values[k];
            }
        }
        m
    }
}

/// y = (A + shift·I)·x for the symmetric A whose lower triangle is `values` on
/// the CSC pattern (`col_ptr`, `row_idx`), using both triangles; A's
/// dimension is `x.len()`.
pub fn lower_mul_vec(
    col_ptr: &[usize],
    row_idx: &[usize],
    values: &[f64],
    x: &[f64],
    shift: f64,
) -> Vec<f64> {
    let mut y: Vec<f64> = x.iter().map(|v| v * shift).collect();
    for c in 0..x.len() {
        for k in col_ptr[c]..col_ptr[c + 1] {
            let r = row_idx[k];
            let v = values[k];
            y[r] += v * x[c];
            if r != c {
                y[c] += v * x[r];
            }
        }
    }
    y
}

/// Slot table of one element over its vertices: entry (a·3+p, b·3+q) of the
/// element matrix goes to `slots[(a·3+p)·3n + b·3+q]`, or nowhere.
pub fn element_slots(h: &SymmetricCsc, block: &[Option<usize>], vertices: &[usize]) -> Vec<u32> {
    let m = 3 * vertices.len();
    let mut slots = vec![NO_SLOT; m * m];
    for (a, &va) in vertices.iter().enumerate() {
        for (b, &vb) in vertices.iter().enumerate() {
            let (Some(ka), Some(kb)) = (block[va], block[vb]) else {
                continue;
            };
            let (da, db) = (3 * ka, 3 * kb);
            for p in 0..3 {
                for q in 0..3 {
                    let (r, c) = (da + p, db + q);
                    if r >= c {
                        let s = h.slot(r, c).expect("pattern holds every element pair");
                        slots[(3 * a + p) * m + 3 * b + q] = s as u32;
                    }
                }
            }
        }
    }
    slots
}

/// Every pair of free vertex blocks an element couples.
pub fn element_pairs(block: &[Option<usize>], vertices: &[usize], out: &mut Vec<(usize, usize)>) {
    for (i, &va) in vertices.iter().enumerate() {
        for &vb in &vertices[i + 1..] {
            if let (Some(a), Some(b)) = (block[va], block[vb]) {
                out.push((a, b));
            }
        }
    }
}

/// Adds a dense element matrix (row-major, m×m) into `values` through `slots`.
pub fn scatter(values: &mut [f64], slots: &[u32], local: impl Fn(usize, usize) -> f64, m: usize) {
    for i in 0..m {
        for j in 0..m {
            let s = slots[i * m + j];
            if s != NO_SLOT {
                values[s as usize] += local(i, j);
            }
        }
    }
}
