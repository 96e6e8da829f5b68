//! The adjoint gradient of solve-then-evaluate against central finite differences of
//! the whole chain (re-solve the equilibrium, re-evaluate the objective), along
//! directions in the panel coordinates, the orientation and a string's rest length.

use crate::support::design::{
    assert_agrees, central_difference, egg_in_four_panels, newton, problem,
};
use formwork::design::adjoint::chart;
use formwork::design::optimize::evaluate::Evaluator;
use formwork::design::optimize::Params;
use formwork::model::{Design, StringSupport};
use nalgebra::{Unit, Vector3};

/// The lopsided egg in four panels, hung from a tilted top band, with one taut string
/// pulling a side vertex outwards.
fn design() -> (Design, Unit<Vector3<f64>>) {
    let mut design = egg_in_four_panels(true);
    let v = (0..design.mesh.positions.len())
        .max_by(|&a, &b| design.mesh.positions[a][0].total_cmp(&design.mesh.positions[b][0]))
        .unwrap();
    let p = design.mesh.positions[v];
    let rest = 0.03;
    design.supports.strings.push(StringSupport {
        anchor: [p[0] + 0.05, p[1], p[2] + 0.003],
        vertex: v,
        rest_length: rest,
        stiffness: 30.0 / rest,
    });
    (design, Unit::new_normalize(Vector3::new(0.15, -0.08, 1.0)))
}

#[test]
fn total_derivative_matches_central_differences() {
    let (design, up) = design();
    let problem = problem(&design);
    let params = problem.params_of(&design, up);
    let mut ev = Evaluator::new(&problem, newton());
    let point = ev.point(&params, None, None).expect("forward solve");
    assert!(
        point.equilibrium.residual_rel <= 1e-12,
        "forward residual {}",
        point.equilibrium.residual_rel
    );
    assert!(
        point.equilibrium.factor.is_some(),
        "exact Hessian at equilibrium should be positive definite"
    );
    let s0 = &point.model.strings[0];
    let tension = s0.tension(&point.equilibrium.positions);
    assert!(
        tension > 0.0,
        "the string must be taut for its derivative to be tested"
    );
    let grad = ev.gradient(&point, 1e-10).expect("adjoint");
    assert!(grad.adjoint_residual <= 1e-10);
    let sus = point.suspended.clone();
    let diag = problem.diag();

    // Panel coordinates along a deterministic pseudo-random direction.
    let dir: Vec<nalgebra::Vector2<f64>> = (0..params.panel.len())
        .map(|i| {
            let t = i as f64;
            nalgebra::Vector2::new((1.7 * t).sin(), (2.3 * t + 0.4).cos())
        })
        .collect();
    let analytic: f64 = grad.panel.iter().zip(&dir).map(|(g, d)| g.dot(d)).sum();
    let h = 1e-6 * diag;
    let shifted = |s: f64| Params {
        panel: params
            .panel
            .iter()
            .zip(&dir)
            .map(|(p, d)| p + d * s)
            .collect(),
        ..params.clone()
    };
    let fd = central_difference(&problem, shifted, h, &sus);
    assert_agrees("panel", fd, analytic, 0.0);
    assert!(analytic.abs() > 0.0);

    // Orientation along both chart axes.
    for axis in 0..2 {
        let h = 1e-6;
        let at = |s: f64| {
            let (a, b) = if axis == 0 { (s, 0.0) } else { (0.0, s) };
            Params {
                up: chart(&params.up, a, b).0,
                ..params.clone()
            }
        };
        let (_, jac) = chart(&params.up, 0.0, 0.0);
        let analytic = grad.up.dot(&jac[axis]);
        let fd = central_difference(&problem, at, h, &sus);
        assert_agrees(&format!("orientation axis {axis}"), fd, analytic, 1e-12);
    }

    // The string's rest length.
    let h = 1e-7;
    let at = |s: f64| Params {
        rest_lengths: vec![params.rest_lengths[0] + s],
        ..params.clone()
    };
    let fd = central_difference(&problem, at, h, &sus);
    assert_agrees("rest length", fd, grad.rest_lengths[0], 0.0);

    // Translating a panel is a gauge freedom: the gradient has no component along it.
    for r in &problem.panel_ranges {
        let sum: nalgebra::Vector2<f64> = grad.panel[r.clone()].iter().sum();
        let scale: f64 = grad.panel[r.clone()].iter().map(|g| g.norm()).sum();
        assert!(sum.norm() <= 1e-9 * scale.max(1e-300));
    }
}

/// Where the exact Hessian's solve cannot reach the asked residual (here: none at
/// all), the gradient comes from the projected Hessian instead of failing, is
/// counted, and still points downhill.
#[test]
fn an_exact_adjoint_short_of_its_tolerance_falls_back_to_the_projected_hessian() {
    let (design, up) = design();
    let problem = problem(&design);
    let params = problem.params_of(&design, up);
    let mut ev = Evaluator::new(&problem, newton());
    let point = ev.point(&params, None, None).expect("forward solve");
    assert!(point.equilibrium.factor.is_some());
    let exact = ev.gradient(&point, 1e-10).expect("exact adjoint");
    assert_eq!(ev.projected_adjoints, 0);
    let fallback = ev.gradient(&point, 0.0).expect("projected adjoint");
    assert_eq!(ev.projected_adjoints, 1);
    assert!(
        fallback.adjoint_residual <= 1e-6,
        "projected adjoint residual {:e}",
        fallback.adjoint_residual
    );
    let along: f64 = exact
        .panel
        .iter()
        .zip(&fallback.panel)
        .map(|(a, b)| a.dot(b))
        .sum();
    let norm =
        |g: &[nalgebra::Vector2<f64>]| g.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
    let cosine = along / (norm(&exact.panel) * norm(&fallback.panel));
    eprintln!("cosine between the exact and the fallback panel gradients: {cosine:.6}");
    assert!(
        cosine > 0.5,
        "fallback gradient is no descent direction: cosine {cosine}"
    );
}
