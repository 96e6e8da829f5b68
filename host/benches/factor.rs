//! Numeric factorization + solve of the forward solve's Hessians, the solver's
//! path ([`SymbolicFactor`]: the ordering applied once, storage reused) against
//! faer's high-level `Llt::try_new_with_symbolic` as the solver called it
//! before (values copied and shifted, the matrix permuted, factor and
//! workspace allocated per call, the matrix cloned into the factor), measured
//! in the same run on the same matrices, alternating.
//!
//! Matrices: the naive design of S.stl (or the mesh named by the first
//! argument; ../shared/meshes, mm, scaled to 0.5 m,
//! default working mesh, 8 panels, StVK, no supports) hung along its most
//! stable direction — the projected Hessian at the target (the first Newton
//! step), the exact one at the equilibrium, and the exact one at the target,
//! which is indefinite (the failed first try at shift 0 of every step).
//! Prints, per matrix, factorizations (+ one solve) per CPU second with both
//! paths, their ratio and the largest difference of the two solutions
//! (0 = identical to the last bit); then what the parts of one Newton
//! iteration cost at the equilibrium (assembly with and without a Hessian,
//! the energy of a line-search trial, a factorization, a checked solve).
//!
//! `cargo bench -p formwork --bench factor [-- G_round.stl]`. Prints `SKIP`
//! when the mesh is missing.

mod support;

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Mat, Side};
use formwork::design::optimize::{OptimizeOptions, Problem};
use formwork::mesh::intake::Units;
use formwork::physics::sparse::SymmetricCsc;
use formwork::physics::{HessianKind, Load};
use formwork::solve::{Solver, SymbolicFactor};
use support::{meshes, peak_up, plan_design, process_cpu_seconds};

/// CPU time of the calling thread, s (nanosecond resolution).
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// The solver's factorization before: faer's high-level LLT per call.
struct Baseline {
    pattern: SymbolicSparseColMat<usize>,
    symbolic: SymbolicLlt<usize>,
}

impl Baseline {
    fn new(a: &SymmetricCsc) -> Self {
        let pattern =
            SymbolicSparseColMat::new_checked(a.n, a.n, a.col_ptr.clone(), None, a.row_idx.clone());
        let symbolic = SymbolicLlt::try_new(pattern.as_ref(), Side::Lower).unwrap();
        Self { pattern, symbolic }
    }

    /// Factorizes a + shift·I and solves for `b` with the residual checked, as
    /// the solver did; None on a non-positive pivot.
    fn factor_solve(&self, a: &SymmetricCsc, shift: f64, b: &[f64]) -> Option<(Vec<f64>, f64)> {
        let mut values = a.values.clone();
        for &k in &a.diag {
            values[k] += shift;
        }
        let mat = SparseColMatRef::new(self.pattern.as_ref(), &values);
        let llt = Llt::try_new_with_symbolic(self.symbolic.clone(), mat, Side::Lower).ok()?;
        let kept = a.clone();
        let rhs = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
        let sol = llt.solve(&rhs);
        let x: Vec<f64> = (0..b.len()).map(|i| sol[(i, 0)]).collect();
        let r: f64 = kept
            .mul_vec(&x, shift)
            .iter()
            .zip(b)
            .map(|(ax, bi)| (ax - bi).powi(2))
            .sum();
        Some((x, r.sqrt()))
    }
}

/// Runs both paths on a + shift·I in 5 alternating rounds of at least
/// `round_s` CPU seconds each; returns (baseline per s, new per s, largest
/// solution difference, whether it factorized).
fn compare(a: &SymmetricCsc, shift: f64, round_s: f64) -> (f64, f64, f64, bool) {
    let b: Vec<f64> = (0..a.n).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect();
    let old = Baseline::new(a);
    let new = SymbolicFactor::new(a).unwrap();
    let mut totals = [(0.0, 0usize); 2];
    let mut x = [None, None];
    for _ in 0..5 {
        for (k, total) in totals.iter_mut().enumerate() {
            let c = thread_cpu_seconds();
            loop {
                x[k] = if k == 0 {
                    old.factor_solve(a, shift, &b)
                } else {
                    new.factor(a, shift)
                        .ok()
                        .and_then(|f| f.solve(&b, f64::INFINITY).ok())
                };
                total.1 += 1;
                let t = thread_cpu_seconds() - c;
                if t >= round_s {
                    total.0 += t;
                    break;
                }
            }
        }
    }
    let (diff, ok) = match &x {
        [Some((xo, _)), Some((xn, _))] => (
            xo.iter()
                .zip(xn)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max),
            true,
        ),
        [None, None] => (0.0, false),
        _ => (f64::INFINITY, true),
    };
    let rate = |(t, n): (f64, usize)| n as f64 / t;
    (rate(totals[0]), rate(totals[1]), diff, ok)
}

/// CPU milliseconds per call of `f`, over at least `total_s` CPU seconds.
fn per_call_ms(total_s: f64, mut f: impl FnMut()) -> f64 {
    let c = thread_cpu_seconds();
    let mut n = 0;
    loop {
        f();
        n += 1;
        let t = thread_cpu_seconds() - c;
        if t >= total_s {
            return 1e3 * t / n as f64;
        }
    }
}

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    let name = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .unwrap_or_else(|| "S.stl".into());
    let mesh = meshes().join(&name);
    if !mesh.exists() {
        eprintln!("SKIP: {} missing", mesh.display());
        return;
    }
    let options = OptimizeOptions::compensated();
    let (design, map) = plan_design(&mesh, Units::Mm);
    let up = peak_up(&map);
    let problem = Problem::new(&design, options.physical.clone(), options.weights);
    let params = problem.params_of(&design, up);
    let model = problem.model(&params, &problem.suspended(&up)).unwrap();
    let mut solver = Solver::new(&model).unwrap();
    let x0 = problem.target.positions.clone();
    let eq = solver.solve(&model, &x0, &options.newton).unwrap();
    assert!(eq.converged);
    let asm = &mut solver.assembler;
    let mut hessian = |x: &[nalgebra::Point3<f64>], kind| {
        asm.evaluate(&model, x, 1.0, Some(kind));
        asm.hessian.clone()
    };
    let projected = hessian(&x0, HessianKind::Projected);
    let base = 1e-4 * projected.mean_abs_diagonal();
    let cases = [
        ("projected Hessian at the target", projected.clone(), 0.0),
        ("the same + the solver's first shift", projected, base),
        (
            "exact Hessian at equilibrium",
            hessian(&eq.positions, HessianKind::Exact),
            0.0,
        ),
        (
            "exact Hessian at the target (indefinite)",
            hessian(&x0, HessianKind::Exact),
            0.0,
        ),
    ];
    println!(
        "numeric Cholesky + solve, {name} naive design ({} vertices, {} dofs), one core, CPU time",
        model.n_vertices, cases[0].1.n
    );
    println!(
        "{:<42} {:>9} {:>10} {:>10} {:>7} {:>10}",
        "matrix", "nnz(A)", "before /s", "after /s", "ratio", "max |Δx|"
    );
    let c0 = process_cpu_seconds();
    for (name, a, shift) in &cases {
        let (old, new, diff, ok) = compare(a, *shift, 0.3);
        println!(
            "{:<42} {:>9} {:>10.1} {:>10.1} {:>6.2}x {:>10}",
            name,
            a.nnz(),
            old,
            new,
            new / old,
            if ok {
                format!("{diff:.1e}")
            } else {
                "(fails)".into()
            }
        );
    }
    println!("comparison CPU time {:.1} s", process_cpu_seconds() - c0);
    let x = &eq.positions;
    let exact = &cases[2].1;
    let sym = SymbolicFactor::new(exact).unwrap();
    let factor = sym.factor(exact, 0.0).unwrap();
    let g = vec![1.0; exact.n];
    let corners: Vec<[nalgebra::Vector3<f64>; 3]> =
        model.faces.iter().map(|f| f.map(|v| x[v].coords)).collect();
    let hydrostatic = match &model.load {
        Load::Hydrostatic(h) => *h,
        _ => unreachable!("plan models are filled"),
    };
    let asm = &mut solver.assembler;
    let parts = [
        (
            "membrane element terms, all triangles",
            per_call_ms(0.5, || {
                for (e, c) in model.membrane.iter().zip(&corners) {
                    std::hint::black_box(e.energy_gradient_hessian_split(c));
                }
            }),
        ),
        (
            "hydrostatic element terms, all triangles",
            per_call_ms(0.5, || {
                for c in &corners {
                    std::hint::black_box(hydrostatic.energy_gradient_hessian(c, 1.0));
                }
            }),
        ),
        (
            "evaluate, exact Hessian",
            per_call_ms(0.5, || {
                asm.evaluate(&model, x, 1.0, Some(HessianKind::Exact));
            }),
        ),
        (
            "evaluate, projected Hessian",
            per_call_ms(0.5, || {
                asm.evaluate(&model, x, 1.0, Some(HessianKind::Projected));
            }),
        ),
        (
            "evaluate, gradient only",
            per_call_ms(0.5, || {
                asm.evaluate(&model, x, 1.0, None);
            }),
        ),
        (
            "energy only",
            per_call_ms(0.5, || {
                asm.energy(&model, x, 1.0);
            }),
        ),
        (
            "numeric factorization",
            per_call_ms(0.5, || {
                sym.factor(exact, 0.0).unwrap();
            }),
        ),
        (
            "solve + residual check",
            per_call_ms(0.5, || {
                factor.solve(&g, 1e-8).unwrap();
            }),
        ),
    ];
    println!("one Newton iteration's parts at the equilibrium, CPU ms per call:");
    for (name, ms) in parts {
        println!("  {name:<40} {ms:>8.3}");
    }
}
