use super::*;
use clarabel::solver::IPSolver;

/// The nearest tension-only resultant to `m` in the Frobenius norm, through the
/// module's cone rows: minimize (a − m₁₁)² + (b − m₂₂)² + 2(c − m₁₂)².
fn nearest_tension(m: &Matrix2<f64>) -> (Matrix2<f64>, f64) {
    let p = CscMatrix::new_from_triplets(3, 3, vec![0, 1, 2], vec![0, 1, 2], vec![2.0, 2.0, 4.0]);
    let q = [-2.0 * m[(0, 0)], -2.0 * m[(1, 1)], -4.0 * m[(0, 1)]];
    let rows = tension_cone_rows(0, 0);
    let a = CscMatrix::new_from_triplets(
        3,
        3,
        rows.iter().map(|r| r.0).collect(),
        rows.iter().map(|r| r.1).collect(),
        rows.iter().map(|r| r.2).collect(),
    );
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let cones = [SupportedConeT::SecondOrderConeT(3)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &[0.0; 3], &cones, settings).unwrap();
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let x = &solver.solution.x;
    (Matrix2::new(x[0], x[2], x[2], x[1]), solver.solution.r_prim)
}

/// The cone rows encode N ⪰ 0: the projection of a symmetric matrix onto the
/// tension-only set is its eigen-decomposition with the negative eigenvalue set to 0.
#[test]
fn cone_rows_project_onto_psd_matrices() {
    for (l1, l2, angle) in [
        (3.0, -1.0, 0.3),
        (2.0, 0.5, 1.1),
        (-1.0, -2.0, -0.7),
        (1.5, -4.0, 2.0),
    ] {
        let (c, s) = (f64::cos(angle), f64::sin(angle));
        let q = Matrix2::new(c, -s, s, c);
        let m = q * Matrix2::new(l1, 0.0, 0.0, l2) * q.transpose();
        let expected =
            q * Matrix2::new(f64::max(l1, 0.0), 0.0, 0.0, f64::max(l2, 0.0)) * q.transpose();
        let (n, r_prim) = nearest_tension(&m);
        assert!(r_prim < 1e-7, "primal residual {r_prim}");
        assert!(
            (n - expected).norm() < 1e-6,
            "{m} → {n}, expected {expected}"
        );
        assert!(principal(&n)[1] > -1e-7);
    }
}

/// The corner forces of a uniform tension T·I pull each corner inwards with T times
/// half the opposite edge, and sum to zero.
#[test]
fn uniform_tension_pulls_corners_by_half_the_opposite_edge() {
    let x = [
        Point3::new(0.1, 0.0, 0.2),
        Point3::new(0.7, 0.1, 0.0),
        Point3::new(0.2, 0.5, 0.4),
    ];
    let t = 30.0;
    let f = corner_forces(&x, &Matrix2::new(t, 0.0, 0.0, t));
    let sum: Vector3<f64> = f.iter().sum();
    assert!(sum.norm() < 1e-12);
    for k in 0..3 {
        let edge = x[(k + 2) % 3] - x[(k + 1) % 3];
        assert!((f[k].norm() - 0.5 * t * edge.norm()).abs() < 1e-12);
        // Inwards: towards the opposite edge's midpoint side.
        let mid = nalgebra::center(&x[(k + 1) % 3], &x[(k + 2) % 3]);
        assert!(f[k].dot(&(mid - x[k])) > 0.0);
    }
}

/// Corner forces are the negative gradient of the membrane's virtual work:
/// Fₖ·δu = −A·N:δε, checked against a finite difference of the strain of a
/// displaced corner.
#[test]
fn corner_forces_match_the_virtual_work_of_the_strain() {
    let x = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(0.6, 0.05, 0.1),
        Point3::new(0.1, 0.4, -0.05),
    ];
    let n = Matrix2::new(12.0, -3.0, -3.0, 5.0);
    let f = corner_forces(&x, &n);
    let ([e1, e2], p, area) = tangent_frame(&x);
    // Green strain of the face in its own frame after moving corner k by h·δ.
    let strain = |y: &[Point3<f64>; 3]| {
        let dx = nalgebra::Matrix3x2::from_columns(&[y[1] - y[0], y[2] - y[0]]);
        let dp = Matrix2::from_columns(&[p[1] - p[0], p[2] - p[0]]);
        let fgrad = dx * dp.try_inverse().unwrap();
        0.5 * (fgrad.transpose() * fgrad - Matrix2::identity())
    };
    let h = 1e-7;
    for k in 0..3 {
        for delta in [e1, e2, e1.cross(&e2), Vector3::new(0.3, -0.2, 0.9)] {
            let mut y = x;
            y[k] += delta * h;
            let mut z = x;
            z[k] -= delta * h;
            let de = (strain(&y) - strain(&z)) / (2.0 * h);
            let work = area * (n.component_mul(&de)).sum();
            assert!(
                (f[k].dot(&delta) + work).abs() < 1e-6,
                "corner {k}: {} vs {}",
                f[k].dot(&delta),
                -work
            );
        }
    }
}

#[test]
fn bad_parameters_are_named() {
    let p = StaticsParams {
        regularization: f64::NAN,
        ..StaticsParams::default()
    };
    assert!(matches!(
        p.validate(),
        Err(StaticsError::Parameter {
            what: "regularization",
            ..
        })
    ));
}
