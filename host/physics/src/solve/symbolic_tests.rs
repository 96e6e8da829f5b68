//! [`SymbolicFactor`] against a dense Cholesky and faer's high-level LLT, on
//! both of faer's kernels (simplicial for a chain of blocks, supernodal for a
//! cubic grid), including reused storage and clones used on two threads at once.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Mat, Side};

use super::{FactorError, SymbolicFactor};
use crate::sparse::SymmetricCsc;

/// Pseudo-random value in [−1, 1) from an index.
fn noise(k: usize) -> f64 {
    let h = (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

/// A symmetric matrix over `blocks` 3×3 blocks coupled by `pairs`, random
/// off-diagonal entries and a diagonal 1 above the absolute row sum (so
/// positive definite), its values varied by `seed`.
fn spd(blocks: usize, mut pairs: Vec<(usize, usize)>, seed: usize) -> SymmetricCsc {
    let mut a = SymmetricCsc::from_block_pattern(blocks, &mut pairs);
    let mut row_sum = vec![0.0; a.n];
    for c in 0..a.n {
        for k in a.col_ptr[c]..a.col_ptr[c + 1] {
            let r = a.row_idx[k];
            if r != c {
                a.values[k] = noise(k + 7919 * seed);
                row_sum[r] += a.values[k].abs();
                row_sum[c] += a.values[k].abs();
            }
        }
    }
    for (c, &k) in a.diag.iter().enumerate() {
        a.values[k] = row_sum[c] + 1.0;
    }
    a
}

/// A chain of `blocks` blocks.
fn chain(blocks: usize, seed: usize) -> SymmetricCsc {
    spd(blocks, (1..blocks).map(|b| (b - 1, b)).collect(), seed)
}

/// A k×k×k grid of blocks, each coupled to its 26 neighbours (enough fill
/// for faer to choose its supernodal kernel from k = 6 on).
fn grid(k: usize, seed: usize) -> SymmetricCsc {
    let id = |i: usize, j: usize, l: usize| (i * k + j) * k + l;
    let mut pairs = Vec::new();
    for (i, j, l) in (0..k * k * k).map(|v| (v / (k * k), v / k % k, v % k)) {
        for (a, b, c) in (0..27).map(|d| (i + d / 9, j + d / 3 % 3, l + d % 3)) {
            if (1..=k).contains(&a) && (1..=k).contains(&b) && (1..=k).contains(&c) {
                let other = id(a - 1, b - 1, c - 1);
                if other != id(i, j, l) {
                    pairs.push((id(i, j, l), other));
                }
            }
        }
    }
    spd(k * k * k, pairs, seed)
}

fn rhs(n: usize) -> Vec<f64> {
    (0..n).map(|i| noise(31 * i + 5)).collect()
}

/// ‖(a + shift·I)x − b‖ / ‖b‖ and max |x − x_dense| for the dense Cholesky's x.
fn check_dense(a: &SymmetricCsc, shift: f64, x: &[f64], b: &[f64]) -> (f64, f64) {
    let mut dense = a.to_dense();
    for i in 0..a.n {
        dense[(i, i)] += shift;
    }
    let bv = nalgebra::DVector::from_column_slice(b);
    let xd = dense
        .clone()
        .cholesky()
        .expect("positive definite")
        .solve(&bv);
    let xv = nalgebra::DVector::from_column_slice(x);
    let residual = (&dense * &xv - &bv).norm() / bv.norm();
    (residual, (xv - xd).amax())
}

#[test]
fn both_kernels_match_a_dense_cholesky_with_and_without_a_shift() {
    for (a, supernodal) in [(chain(40, 1), false), (grid(6, 1), true)] {
        let sym = SymbolicFactor::new(&a).unwrap();
        assert_eq!(sym.is_supernodal(), supernodal, "n = {}", a.n);
        let b = rhs(a.n);
        for shift in [0.0, 2.5] {
            let f = sym.factor(&a, shift).unwrap();
            assert_eq!(f.shift, shift);
            let (x, rel) = f.solve(&b, 1e-12).unwrap();
            let (residual, diff) = check_dense(&a, shift, &x, &b);
            assert!(rel <= 1e-13 && residual <= 1e-13, "{rel:e} {residual:e}");
            assert!(diff <= 1e-12, "n = {}, shift {shift}: {diff:e}", a.n);
            let xi = f.apply_inverse(&b);
            assert!(xi.iter().zip(&x).all(|(p, q)| (p - q).abs() <= 1e-14));
        }
    }
}

#[test]
fn factors_equal_faer_high_level_llt_to_the_last_bit() {
    for a in [chain(30, 2), grid(6, 2)] {
        let pattern =
            SymbolicSparseColMat::new_checked(a.n, a.n, a.col_ptr.clone(), None, a.row_idx.clone());
        let symbolic = SymbolicLlt::try_new(pattern.as_ref(), Side::Lower).unwrap();
        let shift = 0.75;
        let mut values = a.values.clone();
        for &k in &a.diag {
            values[k] += shift;
        }
        let mat = SparseColMatRef::new(pattern.as_ref(), &values);
        let llt = Llt::try_new_with_symbolic(symbolic, mat, Side::Lower).unwrap();
        let b = rhs(a.n);
        let sol = llt.solve(Mat::<f64>::from_fn(a.n, 1, |i, _| b[i]));
        let ours = SymbolicFactor::new(&a)
            .unwrap()
            .factor(&a, shift)
            .unwrap()
            .apply_inverse(&b);
        for (i, x) in ours.iter().enumerate() {
            assert_eq!(x.to_bits(), sol[(i, 0)].to_bits(), "n = {}, entry {i}", a.n);
        }
    }
}

#[test]
fn an_indefinite_matrix_is_not_positive_definite_until_shifted_enough() {
    for mut a in [chain(20, 3), grid(5, 3)] {
        let sym = SymbolicFactor::new(&a).unwrap();
        let k = a.diag[a.n / 2];
        a.values[k] = -4.0;
        assert_eq!(
            sym.factor(&a, 0.0).unwrap_err(),
            FactorError::NotPositiveDefinite { shift: 0.0 }
        );
        // Diagonal dominance comes back once −4 + σ exceeds the row sum.
        let row_sum = (0..a.n)
            .map(|c| a.to_dense().row(c).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let shift = row_sum + 10.0;
        let b = rhs(a.n);
        let (x, rel) = sym.factor(&a, shift).unwrap().solve(&b, 1e-12).unwrap();
        let (residual, diff) = check_dense(&a, shift, &x, &b);
        assert!(rel <= 1e-13 && residual <= 1e-13 && diff <= 1e-12);
    }
}

#[test]
fn reused_storage_and_concurrent_clones_give_the_fresh_result() {
    for (good, mut bad) in [(chain(25, 4), chain(25, 5)), (grid(6, 4), grid(6, 5))] {
        let b = rhs(good.n);
        let fresh = SymbolicFactor::new(&good)
            .unwrap()
            .factor(&good, 0.0)
            .unwrap()
            .apply_inverse(&b);
        let sym = SymbolicFactor::new(&good).unwrap();
        // Leave a failed attempt's partial factor and a dropped factor's values
        // in the reused buffers.
        let k = bad.diag[bad.n - 2];
        bad.values[k] = -1.0;
        assert!(sym.factor(&bad, 0.0).is_err());
        drop(sym.factor(&bad, 1e3).unwrap());
        let same = |x: &[f64]| {
            x.iter()
                .zip(&fresh)
                .all(|(p, q)| p.to_bits() == q.to_bits())
        };
        assert!(same(&sym.factor(&good, 0.0).unwrap().apply_inverse(&b)));
        let threads: Vec<_> = (0..2)
            .map(|_| {
                let (sym, good, b) = (sym.clone(), good.clone(), b.clone());
                std::thread::spawn(move || {
                    (0..20)
                        .map(|_| sym.factor(&good, 0.0).unwrap().apply_inverse(&b))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for t in threads {
            assert!(t.join().unwrap().iter().all(|x| same(x)));
        }
    }
}

#[test]
fn a_matrix_of_another_pattern_is_refused() {
    let sym = SymbolicFactor::new(&chain(10, 6)).unwrap();
    assert!(matches!(
        sym.factor(&grid(2, 6), 0.0),
        Err(FactorError::Faer(_))
    ));
}
