//! The trust-region Newton against the line-search Newton it replaced, on
//! problems with one equilibrium: a capped cylinder hung by its top cap and
//! filled with plaster (StVK, taut below the fill), and the naive egg under
//! the tension field; and the one-pass assembly of both Hessians against two
//! separate assemblies on the naive egg's compressed start.

use crate::support::physics::naive::naive_egg;
use formwork::design::objective::Weights;
use formwork::design::optimize::{forward_defaults, forward_method, Physical, Problem};
use formwork::mesh::primitives::cylinder;
use formwork::physics::rest::rest_from_surface;
use formwork::physics::{
    top_vertices, Assembler, HessianKind, Hydrostatic, Load, Material, MembraneModel, Model,
    STANDARD_GRAVITY,
};
use formwork::solve::{Method, NewtonParams, Solver};
use nalgebra::{Point3, Unit, Vector3};

fn both(model: &Model, x0: &[Point3<f64>], tolerance: f64) -> f64 {
    let mut eqs = Vec::new();
    for method in [Method::LineSearch, Method::TrustRegion] {
        let params = NewtonParams {
            method,
            tolerance,
            ..NewtonParams::default()
        };
        let eq = Solver::new(model)
            .unwrap()
            .solve(model, x0, &params)
            .unwrap();
        eprintln!(
            "{method:?}: residual {:.2e}, {} iterations, {} factorizations, {} CG iterations",
            eq.residual_rel, eq.stats.iterations, eq.stats.factorizations, eq.stats.cg_iterations
        );
        assert!(
            eq.converged && eq.residual_rel <= tolerance,
            "{method:?}: residual {}",
            eq.residual_rel
        );
        eqs.push(eq);
    }
    assert!(
        eqs[1].stats.factorizations < eqs[0].stats.factorizations,
        "the trust region reuses its factorization"
    );
    eqs[0]
        .positions
        .iter()
        .zip(&eqs[1].positions)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max)
}

#[test]
fn trust_region_finds_the_line_search_equilibrium() {
    let m = cylinder(0.1, 0.3, 24, 12, true);
    let up = Vector3::z();
    let fixed = top_vertices(&m.positions, &up, 1e-9);
    let rest = rest_from_surface(&m.positions, &m.faces, &up);
    let mut model = Model::new(&m.positions, m.faces, rest, &Material::cotton(), &fixed).unwrap();
    let fill = Hydrostatic {
        density: 1130.0,
        gravity: STANDARD_GRAVITY,
        up,
        fill_level: 0.15,
    };
    model.set_load(Load::Hydrostatic(fill)).unwrap();
    let d = both(&model, &m.positions, 1e-10);
    assert!(d < 1e-7, "cylinder equilibria differ by {d} m");

    let design = naive_egg(2, 6);
    let problem = Problem::new(&design, Physical::default(), Weights::default());
    let up = Unit::new_normalize(Vector3::z());
    let params = problem.params_of(&design, up);
    let mut egg = problem.model(&params, &problem.suspended(&up)).unwrap();
    egg.set_membrane_model(MembraneModel::TensionField);
    let d = both(&egg, &problem.target.positions, 1e-10);
    assert!(d < 1e-7, "egg equilibria differ by {d} m");
}

#[test]
fn one_pass_assembles_the_exact_and_the_projected_hessian() {
    let design = naive_egg(2, 6);
    let problem = Problem::new(&design, Physical::default(), Weights::default());
    let up = Unit::new_normalize(Vector3::z());
    let params = problem.params_of(&design, up);
    let model = problem.model(&params, &problem.suspended(&up)).unwrap();
    let x = &problem.target.positions;
    assert!(model.not_taut_area_fraction(x) > 0.2);
    let mut asm = Assembler::new(&model);
    let pair = asm.evaluate_pair(&model, x, 1.0);
    let (exact, projected) = (asm.hessian.values.clone(), asm.projected.values.clone());
    let e = asm.evaluate(&model, x, 1.0, Some(HessianKind::Exact));
    assert_eq!(pair.gradient, e.gradient);
    let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let close = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
            <= 1e-12 * scale
    };
    assert!(close(&exact, &asm.hessian.values));
    assert!(!close(&exact, &projected), "the start is compressed");
    asm.evaluate(&model, x, 1.0, Some(HessianKind::Projected));
    assert!(close(&projected, &asm.hessian.values));
}

/// The optimizer's forward solves under StVK ([`forward_method`]: the trust
/// region from the start) on the naive egg, whose start is compressed over more
/// than a fifth of its area, cold and then warm after a panel change of the
/// size of an optimizer step: both converge, and factorize at most once per
/// three iterations, where the line search factorizes more than once per
/// iteration (its tries of the exact Hessian fail the Cholesky).
#[test]
fn optimizer_solves_of_a_compressed_membrane_reuse_their_factorization() {
    let design = naive_egg(2, 6);
    let problem = Problem::new(&design, Physical::default(), Weights::default());
    let up = Unit::new_normalize(Vector3::z());
    let params = problem.params_of(&design, up);
    let sus = problem.suspended(&up);
    let model = problem.model(&params, &sus).unwrap();
    let x0 = &problem.target.positions;
    assert!(model.not_taut_area_fraction(x0) > 0.2);
    let mut moved = params.clone();
    for (k, p) in moved.panel.iter_mut().enumerate() {
        *p *= 1.0 + 0.002 * ((k % 7) as f64 - 3.0) / 3.0;
    }
    let warm_model = problem.model(&moved, &sus).unwrap();
    let mut chosen = forward_defaults();
    forward_method(&mut chosen, MembraneModel::StVK);
    for method in [Method::LineSearch, Method::TrustRegion] {
        let newton = NewtonParams {
            method,
            ..chosen.clone()
        };
        let mut solver = Solver::new(&model).unwrap();
        let cold = solver.solve(&model, x0, &newton).unwrap();
        let warm = solver.solve(&warm_model, &cold.positions, &newton).unwrap();
        for (what, eq) in [("cold", &cold), ("warm", &warm)] {
            let s = &eq.stats;
            eprintln!(
                "{method:?} {what}: residual {:.2e}, {} iterations, {} factorizations ({} refused), {} CG iterations",
                eq.residual_rel, s.iterations, s.factorizations, s.failed_factorizations, s.cg_iterations
            );
            assert!(
                eq.converged && eq.residual_rel <= newton.tolerance,
                "{method:?} {what}: residual {}",
                eq.residual_rel
            );
            if method == chosen.method {
                assert!(
                    3 * s.factorizations <= s.iterations,
                    "{what}: {} factorizations in {} iterations",
                    s.factorizations,
                    s.iterations
                );
            } else {
                assert!(s.factorizations > s.iterations && s.failed_factorizations > 0);
            }
        }
    }
}
