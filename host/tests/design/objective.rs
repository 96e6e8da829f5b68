//! The design objective as a whole: its gradient against central differences, and
//! the scale-free weights (the same problem at 0.3 m and 3 m has the same objective).

use formwork::design::objective::{Objective, Orientation, Seam, Weights};
use formwork::mesh::{primitives, TriMesh};
use nalgebra::{Point2, Point3, Unit, Vector3};

/// One inverse-design situation: target, deformed shape, panels, seams, orientation.
struct Problem {
    target: TriMesh,
    x: Vec<Point3<f64>>,
    panel: Vec<Point2<f64>>,
    seams: Vec<Seam>,
    up: Unit<Vector3<f64>>,
}

/// A lopsided target (a stretched, bent icosphere), a deformed shape near it, two
/// seams on a strip of panel vertices, and an orientation that is not the stable one;
/// every length multiplied by `scale`.
fn problem(scale: f64) -> Problem {
    let mut target = primitives::icosphere(0.15, 2);
    for p in &mut target.positions {
        let bulge = if p.x > 0.0 { 1.0 + 3.0 * p.x } else { 1.0 };
        *p = Point3::new(p.x * bulge, 0.8 * p.y, p.z + p.x * p.x);
    }
    target.translate(&Vector3::new(0.3, 0.1, -0.2));
    let l = target.mean_edge_length();
    let x = target
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let t = i as f64;
            let wobble =
                Vector3::new((1.3 * t).sin(), (0.7 * t).cos(), (2.1 * t).sin()) * (0.3 * l);
            // Every third vertex sags far below (beyond ℓ̄: the fallback correspondence).
            let sag = if i % 3 == 0 {
                Vector3::new(0.0, 0.0, 3.0 * l)
            } else {
                Vector3::zeros()
            };
            Point3::from((p + wobble - sag).coords * scale)
        })
        .collect();
    let panel = (0..12)
        .map(|i| {
            let t = i as f64;
            Point2::new(0.05 * t + 0.01 * (3.0 * t).sin(), 0.02 * (t * 0.9).cos()) * scale
        })
        .collect();
    let seams = vec![
        Seam {
            a: vec![0, 1, 2, 3],
            b: vec![9, 8, 7, 6],
            closed: false,
        },
        Seam {
            a: vec![4, 5, 10],
            b: vec![11, 3, 2],
            closed: true,
        },
    ];
    target.scale(scale);
    Problem {
        target,
        x,
        panel,
        seams,
        up: Unit::new_normalize(Vector3::new(0.3, -0.2, 1.0)),
    }
}

fn objective(scale: f64) -> (Objective, Vec<Point3<f64>>, Vec<Point2<f64>>) {
    let p = problem(scale);
    let orientation = Orientation::from_target(&p.target, p.up, 0.05);
    let o = Objective::new(p.target, p.seams, Weights::default(), orientation).unwrap();
    (o, p.x, p.panel)
}

/// Every term contributes, so the scale test and the gradient test see them all.
#[test]
fn all_five_terms_are_active() {
    let (o, x, panel) = objective(1.0);
    let e = o.evaluate(&x, &panel).unwrap();
    let t = e.terms;
    for (name, v) in [
        ("M_d", t.deviation),
        ("M_p", t.stability),
        ("M_l", t.seam_length),
        ("M_s", t.seam_smoothness),
        ("M_e", t.span),
    ] {
        assert!(v > 0.0, "{name} is {v}");
    }
    assert!(o.orientation().suspended.len() >= 3);
}

/// The weighted objective is invariant under scaling the whole problem (target,
/// deformed shape, panels) from 0.3 m to 3 m; gradients scale as 1/length.
#[test]
fn scaling_the_problem_leaves_the_objective_unchanged() {
    let (small, xs, ps) = objective(0.3);
    let (large, xl, pl) = objective(3.0);
    let a = small.evaluate(&xs, &ps).unwrap();
    let b = large.evaluate(&xl, &pl).unwrap();
    assert!(
        (a.value - b.value).abs() <= 1e-10 * a.value,
        "{} vs {}",
        a.value,
        b.value
    );
    for (u, v) in [
        (a.terms.deviation, b.terms.deviation),
        (a.terms.stability, b.terms.stability),
        (a.terms.seam_length, b.terms.seam_length),
        (a.terms.seam_smoothness, b.terms.seam_smoothness),
        (a.terms.span, b.terms.span),
    ] {
        assert!((u - v).abs() <= 1e-10 * u.abs().max(1e-300), "{u} vs {v}");
    }
    for (g, h) in a.grad_x.iter().zip(&b.grad_x) {
        assert!((g - h * 10.0).norm() <= 1e-8 * (1.0 + g.norm()));
    }
    assert!((a.grad_d - b.grad_d).norm() <= 1e-8 * (1.0 + a.grad_d.norm()));
}

/// ∂O/∂x̄ and ∂O/∂X of the weighted sum against central differences.
#[test]
fn objective_gradient_matches_central_differences() {
    let (o, x, panel) = objective(1.0);
    let e = o.evaluate(&x, &panel).unwrap();
    let h = 1e-7;
    let tol = |fd: f64| 1e-6 * (1.0 + fd.abs());
    let mut y = x.clone();
    for i in 0..x.len() {
        for k in 0..3 {
            y[i][k] = x[i][k] + h;
            let up = o.evaluate(&y, &panel).unwrap().value;
            y[i][k] = x[i][k] - h;
            let down = o.evaluate(&y, &panel).unwrap().value;
            y[i][k] = x[i][k];
            let fd = (up - down) / (2.0 * h);
            assert!(
                (fd - e.grad_x[i][k]).abs() <= tol(fd),
                "x̄[{i}][{k}]: {fd} vs {}",
                e.grad_x[i][k]
            );
        }
    }
    let mut q = panel.clone();
    for j in 0..panel.len() {
        for k in 0..2 {
            q[j][k] = panel[j][k] + h;
            let up = o.evaluate(&x, &q).unwrap().value;
            q[j][k] = panel[j][k] - h;
            let down = o.evaluate(&x, &q).unwrap().value;
            q[j][k] = panel[j][k];
            let fd = (up - down) / (2.0 * h);
            assert!(
                (fd - e.grad_panel[j][k]).abs() <= tol(fd),
                "X[{j}][{k}]: {fd} vs {}",
                e.grad_panel[j][k]
            );
        }
    }
    assert!(e.grad_panel.iter().all(|g| g.iter().all(|c| c.is_finite())));
}

/// Bad input gets a typed error naming what is wrong.
#[test]
fn bad_input_is_rejected() {
    let (o, x, panel) = objective(1.0);
    let err = o.evaluate(&x[1..], &panel).unwrap_err().to_string();
    assert!(err.contains("deformed positions"), "{err}");
    let mut nan = x.clone();
    nan[5].y = f64::NAN;
    assert!(o
        .evaluate(&nan, &panel)
        .unwrap_err()
        .to_string()
        .contains("deformed vertex 5"));
    let err = o.evaluate(&x, &panel[..6]).unwrap_err().to_string();
    assert!(err.contains("seam 0"), "{err}");
    let p = problem(1.0);
    let orientation = Orientation::from_target(&p.target, p.up, 0.05);
    for power in [1.5, f64::NAN, f64::INFINITY] {
        let bad = Weights {
            deviation_power: power,
            ..Weights::default()
        };
        let err = Objective::new(p.target.clone(), p.seams.clone(), bad, orientation.clone())
            .unwrap_err()
            .to_string();
        assert!(err.contains("deviation power"), "{err}");
    }
    let bad = Weights {
        span: -1.0,
        ..Weights::default()
    };
    assert!(Objective::new(p.target, p.seams, bad, orientation).is_err());
}
