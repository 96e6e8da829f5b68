//! Support variables through the adjoint: the total derivative of
//! solve-then-evaluate with respect to a cable's rest length and a plane's offset
//! along its normal, against central differences of re-solved equilibria, and
//! the partial ∂g/∂δ of a plane against differences of the residual.

use crate::support::design::{assert_agrees, central_difference, egg_in_panels, newton};
use formwork::design::objective::Weights;
use formwork::design::optimize::evaluate::Evaluator;
use formwork::design::optimize::{Physical, Problem};
use formwork::model::{CableSupport, Design, PlaneSupport};
use formwork::physics::assembly::Assembler;
use nalgebra::{Point3, Unit, Vector3};

/// An egg in six panels hung from a tilted top band, with a cable cinched 15 %
/// around its waist and a plate 22 mm above its bottom (the naive panels lift it about 18 mm).
fn design() -> (Design, Unit<Vector3<f64>>) {
    let mut design = egg_in_panels(false, 6);
    let x = &design.mesh.positions;
    let mut waist: Vec<usize> = (0..x.len()).filter(|&v| x[v][2].abs() < 1e-9).collect();
    waist.sort_by(|&a, &b| x[a][1].atan2(x[a][0]).total_cmp(&x[b][1].atan2(x[b][0])));
    let n = waist.len();
    let length: f64 = (0..n)
        .map(|i| {
            let (a, b) = (x[waist[i]], x[waist[(i + 1) % n]]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .sum();
    let rest = 0.85 * length;
    design.supports.cables.push(CableSupport {
        vertices: waist,
        rest_length: rest,
        stiffness: 500.0 / rest,
    });
    let bottom = x.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
    design.supports.planes.push(PlaneSupport {
        point: [0.0, 0.0, bottom + 0.022],
        normal: [0.0, 0.0, 1.0],
        stiffness: 2e4,
        contact: Vec::new(),
    });
    (design, Unit::new_normalize(Vector3::new(0.1, -0.05, 1.0)))
}

#[test]
fn cable_length_and_plane_offset_total_derivatives_match_central_differences() {
    let (design, up) = design();
    let problem = crate::support::design::problem(&design);
    let params = problem.params_of(&design, up);
    assert_eq!(params.support_values().len(), 2);
    let mut ev = Evaluator::new(&problem, newton());
    let point = ev.point(&params, None, None).expect("forward solve");
    let x = &point.equilibrium.positions;
    assert!(point.equilibrium.residual_rel <= 1e-12);
    let cable = &point.model.cables[0];
    assert!(
        cable.tension(x) > 0.0,
        "the cable must be taut: {} m on {} m",
        cable.length(x),
        cable.rest_length_m
    );
    let touching = point.model.plane_offset_derivative(0, x).len();
    let low = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    assert!(
        touching >= 3,
        "the plate must hold the fabric ({touching} vertices, lowest {low} m)"
    );
    let grad = ev.gradient(&point, 1e-10).expect("adjoint");
    assert!(grad.adjoint_residual <= 1e-10);
    assert_eq!(
        grad.support_values(),
        vec![grad.cable_rest_lengths[0], grad.plane_offsets[0]]
    );
    let sus = point.suspended.clone();
    for (what, k) in [("cable rest length", 0), ("plane offset", 1)] {
        let h = 1e-7;
        let at = |s: f64| {
            let mut p = params.clone();
            let mut v = p.support_values();
            v[k] += s;
            p.set_support_values(&v);
            p
        };
        let analytic = grad.support_values()[k];
        assert!(analytic.abs() > 0.0, "{what}");
        assert_agrees(
            what,
            central_difference(&problem, at, h, &sus),
            analytic,
            0.0,
        );
    }
}

#[test]
fn plane_offset_residual_derivative_matches_finite_differences() {
    let (design, up) = design();
    let problem = Problem::new(&design, Physical::default(), Weights::default());
    let params = problem.params_of(&design, up);
    let mut model = problem.model(&params, &problem.suspended(&up)).unwrap();
    // A state pressed into the plate: the target lowered by 2 mm.
    let x: Vec<Point3<f64>> = problem
        .target
        .positions
        .iter()
        .map(|p| p - Vector3::z() * 0.002)
        .collect();
    let mut asm = Assembler::new(&model);
    let mut grad = |m: &formwork::physics::Model| asm.evaluate(m, &x, 1.0, None).gradient;
    let an = model.plane_offset_derivative(0, &x);
    assert!(an.len() >= 3);
    let h = 1e-7;
    let o = model.planes[0].origin;
    let n = model.planes[0].normal;
    model.planes[0].origin = o + n * h;
    let gp = grad(&model);
    model.planes[0].origin = o - n * h;
    let gm = grad(&model);
    let mut dense = vec![Vector3::zeros(); x.len()];
    for (v, g) in an {
        dense[v] += g;
    }
    let worst = (0..x.len())
        .map(|v| ((gp[v] - gm[v]) / (2.0 * h) - dense[v]).norm())
        .fold(0.0, f64::max);
    let scale = dense.iter().map(|g| g.norm()).fold(0.0, f64::max);
    assert!(worst <= 1e-6 * scale, "worst {worst:e} of {scale:e}");
}
