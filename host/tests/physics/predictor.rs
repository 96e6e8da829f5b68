//! The first-order equilibrium predictor (`Equilibrium::predict`): on a clamped
//! cotton square under pressure, the prediction for a pressure change Δp,
//! Δx = −H⁻¹·∂g/∂p·Δp from the stored factorization, matches the re-solved
//! equilibrium to second order in Δp, and a wrongly sized input is refused.

use formwork::mesh::primitives::grid_square;
use formwork::physics::rest::rest_from_flat;
use formwork::physics::{boundary_vertices, Assembler, Load, Material, Model, Pressure};
use formwork::solve::{Equilibrium, NewtonParams, SolveError, Solver};
use nalgebra::{Point3, Vector3};

const P: f64 = 2000.0;

fn square() -> (Model, Vec<Point3<f64>>) {
    let g = grid_square(0.5, 12);
    let rest = rest_from_flat(&g.positions, &g.faces).unwrap();
    let border = boundary_vertices(g.positions.len(), &g.faces);
    let m = Model::new(&g.positions, g.faces, rest, &Material::cotton(), &border).unwrap();
    (m, g.positions)
}

fn solve(m: &mut Model, p: f64, x0: &[Point3<f64>]) -> Equilibrium {
    m.set_load(Load::Pressure(Pressure { pressure_pa: p }))
        .unwrap();
    let eq = Solver::new(m)
        .unwrap()
        .solve(m, x0, &NewtonParams::default())
        .unwrap();
    assert!(
        eq.converged && eq.residual_rel <= 1e-8,
        "residual {}",
        eq.residual_rel
    );
    eq
}

fn distance(a: &[Point3<f64>], b: &[Point3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm_squared())
        .sum::<f64>()
        .sqrt()
}

#[test]
fn prediction_is_second_order_accurate() {
    let (mut m, x0) = square();
    let eq = solve(&mut m, P, &x0);
    // g is linear in p: ∂g/∂p·Δp = g(x*; p + Δp) − g(x*; p).
    let gradient = |m: &mut Model, p: f64| {
        m.set_load(Load::Pressure(Pressure { pressure_pa: p }))
            .unwrap();
        Assembler::new(m)
            .evaluate(m, &eq.positions, 1.0, None)
            .gradient
    };
    let g0 = gradient(&mut m, P);
    let mut errors = Vec::new();
    for dp in [0.04 * P, 0.02 * P] {
        let g1 = gradient(&mut m, P + dp);
        let dg: Vec<Vector3<f64>> = g1.iter().zip(&g0).map(|(a, b)| a - b).collect();
        let (predicted, residual) = eq.predict(&dg, 1e-10).unwrap();
        assert!(residual <= 1e-10, "linear solve residual {residual}");
        let truth = solve(&mut m, P + dp, &eq.positions);
        let moved = distance(&truth.positions, &eq.positions);
        let error = distance(&predicted, &truth.positions);
        eprintln!("Δp {dp} Pa: equilibrium moves {moved:.3e} m, prediction off by {error:.3e} m");
        assert!(error < 0.05 * moved, "{error} vs {moved}");
        errors.push(error);
    }
    // Second order: halving Δp divides the error by about four.
    assert!(
        errors[1] < 0.35 * errors[0],
        "errors {errors:?} do not shrink quadratically"
    );
    assert!(matches!(
        eq.predict(&g0[1..], 1e-10),
        Err(SolveError::Factor(_))
    ));
}
