//! The sparse symmetric Hessian: lower triangle in compressed sparse columns,
//! its pattern built once per model and element-to-slot tables for assembly.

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

/// Where one element matrix goes in the Hessian: (i, j, slot) for every entry
/// (i, j) of the element matrix (row a·3+p for corner a's component p) that
/// the lower triangle stores, in row-major order. Entries of the upper
/// triangle and of fixed vertices are left out, so assembly visits only what
/// it adds.
pub type ElementSlots = Vec<(u16, u16, u32)>;

/// The [`ElementSlots`] of one element over `vertices` (`block`: free index of
/// each vertex).
pub fn element_slots(
    h: &SymmetricCsc,
    block: &[Option<usize>],
    vertices: &[usize],
) -> ElementSlots {
    let mut slots = Vec::new();
    for (a, &va) in vertices.iter().enumerate() {
        for p in 0..3 {
            for (b, &vb) in vertices.iter().enumerate() {
                let (Some(ka), Some(kb)) = (block[va], block[vb]) else {
                    continue;
                };
                for q in 0..3 {
                    let (r, c) = (3 * ka + p, 3 * kb + q);
                    if r >= c {
                        let s = h.slot(r, c).expect("pattern holds every element pair");
                        slots.push(((3 * a + p) as u16, (3 * b + q) as u16, s as u32));
                    }
                }
            }
        }
    }
    slots
}

/// The [`ElementSlots`] of a list of elements, in one array.
#[derive(Clone, Debug, Default)]
pub struct SlotTable {
    start: Vec<usize>,
    slots: Vec<(u16, u16, u32)>,
}

impl SlotTable {
    /// The table of `elements`' slots, in order.
    pub fn new(elements: impl IntoIterator<Item = ElementSlots>) -> Self {
        let mut table = Self {
            start: vec![0],
            slots: Vec::new(),
        };
        for e in elements {
            table.slots.extend(e);
            table.start.push(table.slots.len());
        }
        table
    }

    /// Element k's slots.
    pub fn get(&self, k: usize) -> &[(u16, u16, u32)] {
        &self.slots[self.start[k]..self.start[k + 1]]
    }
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

/// Adds an element matrix, entry (i, j) given by `local`, into `values`
/// through its `slots`.
pub fn scatter(values: &mut [f64], slots: &[(u16, u16, u32)], local: impl Fn(usize, usize) -> f64) {
    for &(i, j, s) in slots {
        values[s as usize] += local(i as usize, j as usize);
    }
}
