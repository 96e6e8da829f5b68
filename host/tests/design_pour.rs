//! The pour check of a finished design (design::pour) on the paper's calibration
//! cylinder (coarse: 24 segments, 12 wall rings), hung from its rim: a single
//! branch, so filling it level by level from its rest shape ends on the
//! equilibrium solved at full fill directly, whatever the number of levels; and
//! the errors and warnings.

mod physics_support;

use formwork::design::optimize::figures::Deviation;
use formwork::design::pour::{pour, Level, Pour, PourError, PourOptions, Poured};
use formwork::mesh::TriMesh;
use formwork::physics::{Load, Model, Pressure};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::Point3;
use physics_support::filled_calibration_cylinder;

/// The cylinder filled to its rim and its rest (target) shape.
fn cylinder() -> (Model, Vec<Point3<f64>>, TriMesh) {
    let (m, x0, faces) = filled_calibration_cylinder();
    let target = TriMesh::new(x0.clone(), faces);
    (m, x0, target)
}

#[test]
fn a_single_branch_is_reached_by_any_pour() {
    let (m, x0, target) = cylinder();
    let newton = NewtonParams::default();
    let full = Solver::new(&m).unwrap().solve(&m, &x0, &newton).unwrap();
    assert!(full.converged && full.residual_rel <= newton.tolerance);
    let bottom = x0.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    for steps in [1, 4, 8] {
        let mut solver = Solver::new(&m).unwrap();
        let options = PourOptions {
            steps,
            ..PourOptions::default()
        };
        let p = pour(
            &m,
            &full.positions,
            &x0,
            &target,
            &mut solver,
            &newton,
            &options,
        )
        .unwrap();
        assert_eq!(p.levels.len(), steps);
        for (k, l) in p.levels.iter().enumerate() {
            let expected = bottom + (0.21 - bottom) * (k + 1) as f64 / steps as f64;
            assert!((l.fill_level_m - expected).abs() < 1e-12, "{l:?}");
            assert!(l.converged && l.residual_rel <= newton.tolerance, "{l:?}");
        }
        let e = p.poured.as_ref().expect("every level converged");
        eprintln!(
            "{steps} levels: {:?} Newton iterations, ends {:.2e} m from the direct solve, deviation {:.2} mm",
            p.levels.iter().map(|l| l.newton_iterations).collect::<Vec<_>>(),
            e.max_departure_m,
            e.deviation.max_m * 1e3
        );
        assert!(e.max_departure_m < 1e-6, "{steps} levels: {e:?}");
        assert!(!p.departs);
        assert!(p.warning(&e.deviation).is_none());
        // The filled cylinder bulges: it leaves its rest shape.
        assert!(e.deviation.max_m > 1e-4, "{e:?}");
    }
}

/// A level below the full one that does not converge hands its state on: with
/// 8 Newton iterations per solve, the first of four levels from the rest shape
/// (which needs 9) stops short, and the pour still ends on the direct solve's
/// equilibrium.
#[test]
fn an_unconverged_lower_level_hands_its_state_on() {
    let (m, x0, target) = cylinder();
    let full = Solver::new(&m)
        .unwrap()
        .solve(&m, &x0, &NewtonParams::default())
        .unwrap();
    let newton = NewtonParams {
        max_iterations: 8,
        ..NewtonParams::default()
    };
    let mut solver = Solver::new(&m).unwrap();
    let p = pour(
        &m,
        &full.positions,
        &x0,
        &target,
        &mut solver,
        &newton,
        &PourOptions::default(),
    )
    .unwrap();
    let tried: Vec<(bool, usize)> = p
        .levels
        .iter()
        .map(|l| (l.converged, l.newton_iterations))
        .collect();
    eprintln!("levels: {tried:?}");
    assert_eq!(p.levels.len(), 4);
    assert!(!p.levels[0].converged, "{tried:?}");
    assert!(p.levels[3].converged, "{tried:?}");
    let e = p.poured.expect("the full level converged");
    assert!(e.max_departure_m < 1e-6, "{e:?}");
}

#[test]
fn bad_requests_are_refused() {
    let (m, x0, target) = cylinder();
    let mut solver = Solver::new(&m).unwrap();
    let newton = NewtonParams::default();
    let none = PourOptions {
        steps: 0,
        ..PourOptions::default()
    };
    let e = pour(&m, &x0, &x0, &target, &mut solver, &newton, &none).unwrap_err();
    assert!(matches!(e, PourError::NoSteps), "{e}");
    let short = &x0[..x0.len() - 1];
    let e = pour(
        &m,
        short,
        &x0,
        &target,
        &mut solver,
        &newton,
        &PourOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            PourError::Positions {
                what: "predicted",
                ..
            }
        ),
        "{e}"
    );
    let mut pressed = m.clone();
    pressed
        .set_load(Load::Pressure(Pressure { pressure_pa: 100.0 }))
        .unwrap();
    let e = pour(
        &pressed,
        &x0,
        &x0,
        &target,
        &mut solver,
        &newton,
        &PourOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, PourError::NoFill), "{e}");
}

#[test]
fn warnings_name_the_departure_and_the_failed_level() {
    let level = |converged| Level {
        fill_level_m: 0.12,
        converged,
        newton_iterations: 40,
        residual_rel: if converged { 1e-9 } else { 3e-2 },
    };
    let deviation = |max_rel_diag| Deviation {
        max_m: max_rel_diag * 0.7,
        mean_m: 0.001,
        rms_m: 0.001,
        max_rel_diag,
        mean_rel_diag: 0.003,
    };
    let departed = Pour {
        levels: vec![level(true); 4],
        poured: Some(Poured {
            max_departure_m: 0.0127,
            vertex: 1200,
            height_fraction: 0.53,
            mean_departure_m: 0.0016,
            deviation: deviation(0.0194),
        }),
        departs: true,
    };
    let w = departed.warning(&deviation(0.0192)).expect("a warning");
    eprintln!("{w}");
    for part in [
        "4 steps",
        "12.7 mm",
        "vertex 1200",
        "53 %",
        "1.94 %",
        "1.92 %",
    ] {
        assert!(w.contains(part), "{part} missing from: {w}");
    }
    let failed = Pour {
        levels: vec![level(true), level(false)],
        poured: None,
        departs: false,
    };
    let w = failed.warning(&deviation(0.0192)).expect("a warning");
    assert!(
        w.contains("full fill level 0.120 m") && w.contains("level 2"),
        "{w}"
    );
}
