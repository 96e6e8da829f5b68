//! The pour check of a finished design (design::pour) on the paper's calibration
//! cylinder (coarse: 24 segments, 12 wall rings), hung from its rim: a single
//! branch, so filling it level by level from its rest shape ends on the
//! equilibrium solved at full fill directly, whatever the number of levels; and
//! the errors and warnings.

use crate::support::physics::{filled_calibration_cylinder, residual};
use formwork::design::optimize::figures::Deviation;
use formwork::design::pour::{pour, Level, Pour, PourError, PourOptions, Poured};
use formwork::mesh::TriMesh;
use formwork::physics::{Hydrostatic, Load, Model, Pressure};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::Point3;

/// The cylinder filled to its rim and its rest (target) shape.
fn cylinder() -> (Model, Vec<Point3<f64>>, TriMesh) {
    let (m, x0, faces) = filled_calibration_cylinder();
    let target = TriMesh::new(x0.clone(), faces);
    (m, x0, target)
}

/// The cylinder `m` poured from its rest shape `x0` with `newton` and
/// `options`, against `direct` (its full-fill equilibrium, m).
fn pour_cylinder(
    (m, x0, target): &(Model, Vec<Point3<f64>>, TriMesh),
    direct: &[Point3<f64>],
    newton: &NewtonParams,
    options: &PourOptions,
) -> Pour {
    let mut solver = Solver::new(m).unwrap();
    pour(m, direct, x0, target, &mut solver, newton, options).unwrap()
}

/// The cylinder's full-fill equilibrium solved directly from its rest shape
/// with the default Newton parameters, m.
fn direct((m, x0, _): &(Model, Vec<Point3<f64>>, TriMesh)) -> Vec<Point3<f64>> {
    let newton = NewtonParams::default();
    let full = Solver::new(m).unwrap().solve(m, x0, &newton).unwrap();
    assert!(full.converged && full.residual_rel <= newton.tolerance);
    full.positions
}

#[test]
fn a_single_branch_is_reached_by_any_pour() {
    let c = cylinder();
    let newton = NewtonParams::default();
    let full = direct(&c);
    let bottom = c.1.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    for steps in [1, 4, 8] {
        let options = PourOptions {
            steps,
            ..PourOptions::default()
        };
        let p = pour_cylinder(&c, &full, &newton, &options);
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
/// 8 Newton iterations per solve and waypoints solved as the full level, the
/// first of four levels from the rest shape (which needs 9) stops short, and
/// the pour still ends on the direct solve's equilibrium.
#[test]
fn an_unconverged_lower_level_hands_its_state_on() {
    let c = cylinder();
    let newton = NewtonParams {
        max_iterations: 8,
        ..NewtonParams::default()
    };
    let options = PourOptions {
        waypoint_iterations: None,
        ..PourOptions::default()
    };
    let p = pour_cylinder(&c, &direct(&c), &newton, &options);
    assert!(
        p.levels.iter().all(|l| l.tolerance_rel == newton.tolerance),
        "{:?}",
        p.levels
    );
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

/// A waypoint is held to the full load's force bound: its relative tolerance
/// is the Newton tolerance times F_full / F_level (external forces, N; the
/// first level's measured here on the rest shape it starts from), and with a
/// tolerance of 1e-4 the first of four levels, whose load is 1/11 of the full
/// one, stops an iteration earlier than its own load's criterion allows (at a
/// relative residual of 5e-4 instead of 1e-7). The full level still meets the
/// Newton tolerance and ends on the direct solve's equilibrium.
#[test]
fn waypoints_are_held_to_the_full_loads_force_bound() {
    let c = cylinder();
    let (m, x0, _) = &c;
    let newton = NewtonParams {
        tolerance: 1e-4,
        ..NewtonParams::default()
    };
    let full = direct(&c);
    let p = pour_cylinder(&c, &full, &newton, &PourOptions::default());
    let mut solver = Solver::new(m).unwrap();
    let mut force = |model: &Model, x: &[Point3<f64>]| {
        solver
            .assembler
            .evaluate(model, x, 1.0, None)
            .external_force
    };
    let full_force = force(m, &full);
    let Load::Hydrostatic(fill) = m.load else {
        panic!("the cylinder is filled")
    };
    let mut first = m.clone();
    first
        .set_load(Load::Hydrostatic(Hydrostatic {
            fill_level: p.levels[0].fill_level_m,
            ..fill
        }))
        .unwrap();
    let ratio = full_force / force(&first, x0);
    eprintln!("F_full / F_1 = {ratio:.2}; levels {:?}", p.levels);
    assert!(ratio > 5.0, "{ratio}");
    let l = &p.levels[0];
    assert!(
        (l.tolerance_rel - newton.tolerance * ratio).abs() <= 1e-9 * l.tolerance_rel,
        "{l:?}"
    );
    assert!(l.converged && l.residual_rel <= l.tolerance_rel, "{l:?}");
    assert!(l.residual_rel > newton.tolerance, "{l:?}");
    for l in &p.levels[1..3] {
        assert!(l.tolerance_rel > newton.tolerance, "{l:?}");
        assert!(l.converged && l.residual_rel <= l.tolerance_rel, "{l:?}");
    }
    let last = &p.levels[3];
    assert_eq!(last.tolerance_rel, newton.tolerance);
    assert!(
        last.converged && last.residual_rel <= newton.tolerance,
        "{last:?}"
    );
    let e = p.poured.expect("the full level converged");
    assert!(e.max_departure_m < 1e-6, "{e:?}");
}

/// A waypoint stops at its Newton budget, in one stage at its own load (no
/// continuation): with 3 iterations the three lower levels from the rest shape
/// (which need 8) stop there, their slack fabric barely moved and its relative
/// residual a little above the rest shape's 1, so each hands on the state it
/// started from, the closer one; the full level, with the whole budget,
/// converges from it to the direct solve.
#[test]
fn waypoints_stop_at_their_budget() {
    let c = cylinder();
    let newton = NewtonParams::default();
    let options = PourOptions {
        waypoint_iterations: Some(3),
        ..PourOptions::default()
    };
    let p = pour_cylinder(&c, &direct(&c), &newton, &options);
    eprintln!("levels {:?}", p.levels);
    for l in &p.levels[..3] {
        assert!(!l.converged && l.newton_iterations == 3, "{l:?}");
        // The rest shape, handed on: only the load acts on it.
        assert!((l.residual_rel - 1.0).abs() < 1e-6, "{l:?}");
    }
    let last = &p.levels[3];
    assert!(
        last.converged && last.residual_rel <= newton.tolerance,
        "{last:?}"
    );
    assert!(last.newton_iterations > 3, "{last:?}");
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
    let no_budget = PourOptions {
        waypoint_iterations: Some(0),
        ..PourOptions::default()
    };
    let e = pour(&m, &x0, &x0, &target, &mut solver, &newton, &no_budget).unwrap_err();
    assert!(matches!(e, PourError::NoWaypointIterations), "{e}");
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
        tolerance_rel: 1e-6,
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
        waypoint_iterations: Some(150),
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
        waypoint_iterations: Some(150),
    };
    let w = failed.warning(&deviation(0.0192)).expect("a warning");
    assert!(
        w.contains("full fill level 0.120 m") && w.contains("level 2"),
        "{w}"
    );
}

/// A waypoint cut short by its budget hands on the state its stage stopped on
/// when that is closer to the level's equilibrium than its start: with 6
/// iterations the first of four levels stops at a relative residual far below
/// its rest-shape start's, and the second level, from there, converges within
/// its 6, which from the rest shape it does not.
#[test]
fn a_capped_waypoint_hands_on_its_progress() {
    let c = cylinder();
    let (m, x0, _) = &c;
    let newton = NewtonParams::default();
    let budget = 6;
    let options = PourOptions {
        waypoint_iterations: Some(budget),
        ..PourOptions::default()
    };
    let p = pour_cylinder(&c, &direct(&c), &newton, &options);
    eprintln!("levels {:?}", p.levels);
    let Load::Hydrostatic(fill) = m.load else {
        panic!("the cylinder is filled")
    };
    let level = |k: usize| {
        let mut filled = m.clone();
        filled
            .set_load(Load::Hydrostatic(Hydrostatic {
                fill_level: p.levels[k].fill_level_m,
                ..fill
            }))
            .unwrap();
        filled
    };
    let first = &p.levels[0];
    let start = residual(&level(0), x0);
    assert!((start - 1.0).abs() < 1e-9, "start residual {start}");
    assert!(
        !first.converged && first.newton_iterations == budget,
        "{first:?}"
    );
    assert!(first.residual_rel < 0.1 * start, "{first:?}, start {start}");
    let second = &p.levels[1];
    assert!(
        second.converged && second.residual_rel <= second.tolerance_rel,
        "{second:?}"
    );
    let capped = NewtonParams {
        tolerance: second.tolerance_rel,
        max_iterations: budget,
        stage_iterations: budget,
        ..newton.clone()
    };
    let second_model = level(1);
    let cold = Solver::new(&second_model)
        .unwrap()
        .solve(&second_model, x0, &capped)
        .unwrap();
    assert!(
        !cold.converged && cold.residual_rel > second.tolerance_rel,
        "from the rest shape: residual {}",
        cold.residual_rel
    );
    let last = &p.levels[3];
    assert!(
        last.converged && last.residual_rel <= newton.tolerance,
        "{last:?}"
    );
    let e = p.poured.expect("the full level converged");
    assert!(e.max_departure_m < 1e-6, "{e:?}");
}
