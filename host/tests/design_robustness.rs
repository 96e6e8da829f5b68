//! The robustness check of a finished design (design::robustness) on the paper's
//! calibration cylinder (coarse: 24 segments, 12 wall rings), hung from its rim and
//! filled to it: a smooth branch, so the responses to ±2 % density and a 1 % lower
//! fill agree with their first-order predictions, and nothing is flagged.

mod physics_support;

use formwork::design::robustness::{check, RobustnessError, RobustnessOptions};
use formwork::physics::rest::rest_from_surface_field;
use formwork::physics::{Hydrostatic, Load, Material, Model, STANDARD_GRAVITY};
use formwork::solve::{Equilibrium, NewtonParams, Solver};
use nalgebra::Vector3;
use physics_support::cup;

const R: f64 = 0.042;
const H: f64 = 0.21;

/// The filled cylinder (hoop warp on the wall), its solver and its equilibrium.
fn filled_cylinder() -> (Model, Solver, Equilibrium) {
    let (x0, faces, rim) = cup(R, H, 24, 12, 4);
    let rest = rest_from_surface_field(&x0, &faces, |c| {
        if c.z > 1e-9 {
            Vector3::new(-c.y, c.x, 0.0)
        } else {
            Vector3::x()
        }
    });
    let mut m = Model::new(&x0, faces, rest, &Material::cotton(), &rim).unwrap();
    m.set_load(Load::Hydrostatic(Hydrostatic {
        density: 1130.0,
        gravity: STANDARD_GRAVITY,
        up: Vector3::z(),
        fill_level: H,
    }))
    .unwrap();
    let mut solver = Solver::new(&m).unwrap();
    let eq = solver.solve(&m, &x0, &NewtonParams::default()).unwrap();
    assert!(
        eq.converged && eq.residual_rel <= 1e-8,
        "{}",
        eq.residual_rel
    );
    assert!(eq.factor.is_some(), "the hung cylinder is strictly stable");
    (m, solver, eq)
}

#[test]
fn smooth_branch_responds_as_predicted() {
    let (m, mut solver, eq) = filled_cylinder();
    let newton = NewtonParams::default();
    let r = check(&m, &eq, &mut solver, &newton, &RobustnessOptions::default()).unwrap();
    let names: Vec<&str> = r.cases.iter().map(|c| c.load.as_str()).collect();
    assert_eq!(names, ["density+2%", "density-2%", "level-1%"]);
    for c in &r.cases {
        let m = c.response.as_ref().expect("solved");
        let (moved, linear) = (m.max_move_m, c.linear_move_m.unwrap());
        let nonlinear = m.nonlinear_move_m.unwrap();
        eprintln!(
            "{}: moved {:.4} mm (vertex {:?} at {:.0} % of the height), linear {:.4} mm, nonlinear part {:.2e} mm, {} Newton iterations, residual {:.1e}",
            c.load,
            moved * 1e3,
            m.vertex,
            100.0 * m.height_fraction,
            linear * 1e3,
            nonlinear * 1e3,
            c.newton_iterations,
            c.residual_rel
        );
        assert!(c.converged && c.residual_rel <= newton.tolerance, "{c:?}");
        assert!(c.error.is_none() && !c.near_fold, "{c:?}");
        assert!(moved > 0.0, "{}: the fabric moves", c.load);
        assert!(
            (moved / linear - 1.0).abs() < 0.05,
            "{}: moved {moved:e} m, linear {linear:e} m",
            c.load
        );
        // The second-order remainder of a 2 % change: a few % of the move.
        assert!(nonlinear < 0.05 * linear, "{}: {nonlinear:e} m", c.load);
        let h = m.height_fraction;
        assert!((0.0..=1.0).contains(&h));
    }
    // Denser and lighter plaster move the fabric by nearly the same amount.
    let moved = |k: usize| r.cases[k].response.as_ref().unwrap().max_move_m;
    let (up, down) = (moved(0), moved(1));
    assert!((up / down - 1.0).abs() < 0.05, "{up:e} vs {down:e}");
    assert!(
        !r.near_fold && r.warnings().is_empty(),
        "{:?}",
        r.warnings()
    );
}

#[test]
fn disabled_cases_and_bad_inputs() {
    let (mut m, mut solver, eq) = filled_cylinder();
    let newton = NewtonParams::default();
    let only_level = RobustnessOptions {
        density_rel: 0.0,
        ..RobustnessOptions::default()
    };
    let r = check(&m, &eq, &mut solver, &newton, &only_level).unwrap();
    assert_eq!(r.cases.len(), 1);
    assert_eq!(r.cases[0].load, "level-1%");
    let bad = RobustnessOptions {
        level_rel: 0.5,
        ..RobustnessOptions::default()
    };
    assert!(matches!(
        check(&m, &eq, &mut solver, &newton, &bad),
        Err(RobustnessError::BadOption {
            what: "level_rel",
            ..
        })
    ));
    m.set_load(Load::None).unwrap();
    assert_eq!(
        check(&m, &eq, &mut solver, &newton, &RobustnessOptions::default()),
        Err(RobustnessError::NoFill)
    );
}
