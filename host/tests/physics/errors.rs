//! Bad models get typed errors naming the problem; a solve that cannot
//! converge says so instead of hanging or pretending, and returns the state
//! nearest equilibrium it reached.

use crate::support::physics::residual;
use formwork::mesh::primitives::grid_square;
use formwork::physics::rest::rest_from_flat;
use formwork::physics::{
    boundary_vertices, Load, Material, MaterialSpec, Model, PhysicsError, Pressure, StringSupport,
};
use formwork::solve::{NewtonParams, SolveError, Solver};
use nalgebra::{Point3, Vector3};

fn square() -> (Vec<Point3<f64>>, Vec<[usize; 3]>) {
    let m = grid_square(1.0, 6);
    (m.positions, m.faces)
}

#[test]
fn bad_models_are_rejected_with_the_reason() {
    let (x, f) = square();
    let rest = rest_from_flat(&x, &f).unwrap();
    let border = boundary_vertices(x.len(), &f);
    let iso = Material::isotropic("iso", 1e9, 0.3, 1e-3).unwrap();

    let thin = MaterialSpec {
        e_warp_pa: 1e9,
        e_weft_pa: None,
        nu_warp_weft: 0.3,
        nu_weft_warp: None,
        g_pa: None,
        thickness_m: -1e-3,
    };
    let e = thin.build("thin").unwrap_err();
    assert!(
        matches!(
            e,
            PhysicsError::BadMaterial {
                field: "thickness_m",
                ..
            }
        ),
        "{e}"
    );

    let e = Model::new(&x, f.clone(), rest.clone(), &iso, &[]).unwrap_err();
    assert!(matches!(e, PhysicsError::RigidMotionFree { fixed: 0 }));
    assert!(e.to_string().contains("rigid motion"), "{e}");
    let e = Model::new(&x, f.clone(), rest.clone(), &iso, &[0, 1, 2]).unwrap_err();
    assert!(
        matches!(e, PhysicsError::RigidMotionFree { fixed: 3 }),
        "collinear fixed vertices hold nothing"
    );

    let mut nan = x.clone();
    nan[7].y = f64::NAN;
    let e = Model::new(&nan, f.clone(), rest.clone(), &iso, &border).unwrap_err();
    assert_eq!(
        e,
        PhysicsError::NonFinite {
            what: "position of vertex 7".into()
        }
    );

    let mut bad_faces = f.clone();
    bad_faces[3][1] = 999;
    let e = Model::new(&x, bad_faces, rest.clone(), &iso, &border).unwrap_err();
    assert!(
        e.to_string().contains("face 3") && e.to_string().contains("999"),
        "{e}"
    );

    let mut flipped = rest.clone();
    flipped[5].swap(1, 2);
    let e = Model::new(&x, f.clone(), flipped, &iso, &border).unwrap_err();
    assert!(
        matches!(e, PhysicsError::DegenerateRest { triangle: 5, .. }),
        "{e}"
    );

    let mut m = Model::new(&x, f, rest, &iso, &border).unwrap();
    assert!(m
        .set_load(Load::Pressure(Pressure {
            pressure_pa: f64::NAN
        }))
        .is_err());
    let s = StringSupport {
        anchor: Vector3::z(),
        attachment: vec![(3, 0.5)],
        rest_length_m: 1.0,
        ea_n: 1e3,
    };
    assert!(m
        .add_string(s)
        .unwrap_err()
        .to_string()
        .contains("string 0"));
    let mut solver = Solver::new(&m).unwrap();
    let e = solver
        .solve(&m, &x[..10], &NewtonParams::default())
        .unwrap_err();
    assert!(matches!(
        e,
        SolveError::Physics(PhysicsError::StateLength {
            expected: 49,
            got: 10
        })
    ));
}

/// The flat square of [`square`], its border held, under 1 kPa: its flat
/// positions (m) and model.
fn pressed_square() -> (Vec<Point3<f64>>, Model) {
    let (x, f) = square();
    let rest = rest_from_flat(&x, &f).unwrap();
    let border = boundary_vertices(x.len(), &f);
    let iso = Material::isotropic("iso", 1e9, 0.3, 1e-3).unwrap();
    let mut m = Model::new(&x, f, rest, &iso, &border).unwrap();
    m.set_load(Load::Pressure(Pressure { pressure_pa: 1e3 }))
        .unwrap();
    (x, m)
}

#[test]
fn a_solve_out_of_iterations_reports_not_converged() {
    let (x, m) = pressed_square();
    let params = NewtonParams {
        max_iterations: 2,
        ..NewtonParams::default()
    };
    let eq = Solver::new(&m).unwrap().solve(&m, &x, &params).unwrap();
    assert!(!eq.converged);
    assert!(
        eq.residual_rel > params.tolerance,
        "residual {}",
        eq.residual_rel
    );
    assert!(eq.stats.iterations <= 2);
    assert!(matches!(
        eq.solve_adjoint(&vec![1.0; 3 * 25], 1e-8),
        Err(SolveError::NoFactorization)
    ));
}

/// A solve cut short at full load (the pressed square needs 7 iterations from
/// flat; 5 are allowed) returns the state its stage stopped on, closer to
/// equilibrium than the start, reports that state's residual and a load
/// factor of 0 (no equilibrium reached), and holds no factorization.
#[test]
fn a_solve_cut_short_returns_the_state_it_reached() {
    let (x, m) = pressed_square();
    let full = Solver::new(&m)
        .unwrap()
        .solve(&m, &x, &NewtonParams::default())
        .unwrap();
    assert!(
        full.converged && full.stats.iterations > 5,
        "{:?}",
        full.stats
    );
    let params = NewtonParams {
        max_iterations: 5,
        ..NewtonParams::default()
    };
    let eq = Solver::new(&m).unwrap().solve(&m, &x, &params).unwrap();
    let start = residual(&m, &x);
    let reached = residual(&m, &eq.positions);
    eprintln!(
        "start residual {start:e}, reached {reached:e} (reported {:e})",
        eq.residual_rel
    );
    assert!(!eq.converged && eq.load_factor == 0.0);
    assert!(
        (reached - eq.residual_rel).abs() <= 1e-12 * reached,
        "{reached}"
    );
    assert!(
        reached < 0.1 * start && reached > params.tolerance,
        "{reached}"
    );
    assert!(eq.factor.is_none());
}
