//! Viscous relaxation ([`Solver::relax`]) where Newton stalls: an open-top
//! mushroom — a narrow stem under a wide, overhanging cap, hung by its rim, a
//! string holding the cap's underside — filled to the plan's partial levels,
//! where the empty cap is slack or compressed above the liquid. Every level
//! must reach the same residual bound as a Newton solve, and where both
//! converge they must agree.

use formwork::export::fill::{level_for_volume, volume_below};
use formwork::export::plan::{tension_by_fill, PlanParams};
use formwork::physics::rest::rest_from_surface_field;
use formwork::physics::{
    top_vertices, Hydrostatic, Load, Material, MembraneModel, Model, StringSupport,
    STANDARD_GRAVITY,
};
use formwork::rig::plan::FILL_FRACTIONS;
use formwork::solve::{NewtonParams, RelaxParams, Solver};
use nalgebra::{Point3, Vector3};

const TOL: f64 = 1e-8;

/// The profile (radius, height) from the stem's foot to the open rim, m.
const PROFILE: [(f64, f64); 12] = [
    (0.03, -0.20),
    (0.04, -0.17),
    (0.04, -0.12),
    (0.04, -0.07),
    (0.08, -0.05),
    (0.12, -0.04),
    (0.15, -0.025),
    (0.16, 0.0),
    (0.15, 0.025),
    (0.12, 0.045),
    (0.09, 0.055),
    (0.07, 0.06),
];

/// The surface of revolution of [`PROFILE`] with `segments` around, closed by
/// a pole at the foot, open at the rim; counter-clockwise seen from outside.
fn mushroom(segments: usize) -> (Vec<Point3<f64>>, Vec<[usize; 3]>) {
    let mut x = vec![Point3::new(0.0, 0.0, -0.21)];
    for &(r, z) in &PROFILE {
        for k in 0..segments {
            let a = std::f64::consts::TAU * k as f64 / segments as f64;
            x.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let ring = |i: usize, k: usize| 1 + i * segments + k % segments;
    let mut faces = Vec::new();
    for k in 0..segments {
        faces.push([0, ring(0, k + 1), ring(0, k)]);
    }
    for i in 0..PROFILE.len() - 1 {
        for k in 0..segments {
            faces.push([ring(i, k), ring(i, k + 1), ring(i + 1, k + 1)]);
            faces.push([ring(i, k), ring(i + 1, k + 1), ring(i + 1, k)]);
        }
    }
    (x, faces)
}

/// The mushroom hung by its rim, filled to the rim, a string under the cap.
fn model(membrane: MembraneModel) -> (Model, Vec<Point3<f64>>) {
    let (x, faces) = mushroom(16);
    // Warp around the stem, as a caster would cut it.
    let rest = rest_from_surface_field(&x, &faces, |c| Vector3::new(-c.y, c.x, 0.0));
    let up = Vector3::z();
    let held = top_vertices(&x, &up, 1e-6);
    let mut m = Model::new(&x, faces, rest, &Material::cotton(), &held).unwrap();
    m.set_membrane_model(membrane);
    m.set_load(Load::Hydrostatic(Hydrostatic {
        density: 1800.0,
        gravity: STANDARD_GRAVITY,
        up,
        fill_level: 0.06,
    }))
    .unwrap();
    // The vertex of the cap's underside at (0.12, 0, −0.04), pulled up.
    let v = 1 + 5 * 16;
    let anchor = Vector3::new(0.12, 0.0, 0.3);
    m.add_string(StringSupport {
        anchor,
        attachment: vec![(v, 1.0)],
        rest_length_m: 0.98 * (x[v].coords - anchor).norm(),
        ea_n: 8000.0,
    })
    .unwrap();
    (m, x)
}

fn full_fill(model: &Model, x0: &[Point3<f64>], solver: &mut Solver) -> Vec<Point3<f64>> {
    let eq = solver.solve(model, x0, &NewtonParams::default()).unwrap();
    assert!(
        eq.converged && eq.residual_rel <= TOL,
        "full fill: residual {:.2e}",
        eq.residual_rel
    );
    eq.positions
}

/// The load of filled model `m` at the level where the liquid below it in the
/// full-fill shape `full` holds fraction `f` of the full volume.
fn partial_load(m: &Model, full: &[Point3<f64>], f: f64) -> Load {
    let Load::Hydrostatic(hy) = m.load else {
        unreachable!("the model is filled")
    };
    let v_full = volume_below(full, &m.faces, &hy.up, hy.fill_level);
    let level = level_for_volume(
        full,
        &m.faces,
        &hy.up,
        f * v_full,
        hy.fill_level,
        1e-9 * v_full,
    );
    Load::Hydrostatic(Hydrostatic {
        fill_level: level,
        ..hy
    })
}

/// Newton and relaxation from the same warm starts at each partial level
/// from 90 % down to `lowest` (the relaxed state warm-starts the next);
/// returns per level (Newton converged, Newton tension, relaxed tension), N,
/// after asserting every relaxation's residual.
fn descend(m: &Model, lowest: f64) -> Vec<(bool, f64, f64)> {
    let mut solver = Solver::new(m).unwrap();
    let (_, x0) = model(m.membrane_model);
    let full = full_fill(m, &x0, &mut solver);
    let mut x = full.clone();
    let mut partial = m.clone();
    let mut out = Vec::new();
    for f in FILL_FRACTIONS
        .iter()
        .rev()
        .skip(1)
        .filter(|&&f| f >= lowest)
    {
        partial.load = partial_load(m, &full, *f);
        let newton = solver
            .solve(&partial, &x, &NewtonParams::default())
            .unwrap();
        let relaxed = solver.relax(&partial, &x, &RelaxParams::default()).unwrap();
        eprintln!(
            "{} {:.0} %: newton {} {:.2e} ({} it), relax {} {:.2e} ({} it)",
            m.membrane_model.name(),
            100.0 * f,
            newton.converged,
            newton.residual_rel,
            newton.stats.iterations,
            relaxed.converged,
            relaxed.residual_rel,
            relaxed.stats.iterations,
        );
        assert!(
            relaxed.converged && relaxed.residual_rel <= TOL,
            "{:.0} %: relaxation residual {:.2e}",
            100.0 * f,
            relaxed.residual_rel
        );
        if newton.converged {
            assert!(newton.residual_rel <= TOL, "{}", newton.residual_rel);
        }
        let s = &m.strings[0];
        out.push((
            newton.converged,
            s.tension(&newton.positions),
            s.tension(&relaxed.positions),
        ));
        x = relaxed.positions;
    }
    out
}

/// The regression: under the tension-field law the empty cap is slack at low
/// fills and Newton stalls (as on the mushroom mesh); relaxation converges at
/// every level, to Newton's equilibrium where Newton converges too.
#[test]
fn relaxation_converges_where_newton_stalls_under_a_slack_cap() {
    let (m, _) = model(MembraneModel::TensionField);
    let levels = descend(&m, 0.2);
    assert!(
        levels.iter().any(|l| !l.0),
        "no level needed the relaxation: the test lost its point"
    );
    for (k, &(ok, tn, tr)) in levels.iter().enumerate() {
        if ok {
            assert!(
                (tn - tr).abs() <= 1e-6 * tr.max(1.0),
                "level {k}: {tn} vs {tr}"
            );
        }
    }
    // The string carries less as the pour is lower.
    assert!(levels.windows(2).all(|w| w[1].2 < w[0].2), "{levels:?}");
}

/// Under StVK both solvers converge at every level and agree.
#[test]
fn relaxation_and_newton_agree_where_both_converge() {
    let (m, _) = model(MembraneModel::StVK);
    for (k, &(ok, tn, tr)) in descend(&m, 0.1).iter().enumerate() {
        assert!(ok, "level {k}: Newton did not converge");
        assert!(
            (tn - tr).abs() <= 1e-6 * tr.max(1.0),
            "level {k}: {tn} vs {tr}"
        );
    }
}

/// The plan's table on the mushroom: every level computed, rising with the fill.
#[test]
fn the_plan_table_of_the_mushroom_has_every_level() {
    let (m, x0) = model(MembraneModel::StVK);
    let mut solver = Solver::new(&m).unwrap();
    let full = full_fill(&m, &x0, &mut solver);
    let table = tension_by_fill(
        &m,
        &full,
        &mut solver,
        &NewtonParams::default(),
        &PlanParams::default(),
    )
    .unwrap();
    eprintln!("tension by fill {:?} N", table[0]);
    let t: Vec<f64> = table[0]
        .iter()
        .map(|t| t.expect("every level computed"))
        .collect();
    assert!(t.windows(2).all(|w| w[1] >= w[0]), "{t:?}");
    assert!(t[9] > 0.0 && (t[9] - m.strings[0].tension(&full)).abs() < 1e-12);
}

/// The table's partial levels are held to [`PlanParams::level_tolerance`]
/// (1e-3), looser than the Newton tolerance, and their volumes to
/// [`PlanParams::volume_tolerance`]: on the mushroom under the tension field,
/// whose fabric above the liquid goes slack, every tension agrees with the table
/// held to 1e-6 (the Newton tolerance) within 0.1 %, and with one whose levels
/// also hold their volumes to 1e-5 of the full one within 1 %, far inside the rig
/// monitor's ±25 %.
#[test]
fn the_plan_table_at_its_level_tolerance_agrees_with_a_tight_one() {
    let (m, x0) = model(MembraneModel::TensionField);
    let mut solver = Solver::new(&m).unwrap();
    let full = full_fill(&m, &x0, &mut solver);
    let table = |level_tolerance: f64, volume_tolerance: f64| {
        let params = PlanParams {
            level_tolerance,
            volume_tolerance,
            max_level_corrections: 12,
            ..PlanParams::default()
        };
        let mut solver = Solver::new(&m).unwrap();
        tension_by_fill(&m, &full, &mut solver, &NewtonParams::default(), &params).unwrap()[0]
            .map(|t| t.expect("every level computed"))
    };
    let defaults = PlanParams::default();
    let loose = table(defaults.level_tolerance, defaults.volume_tolerance);
    let tight = table(1e-6, defaults.volume_tolerance);
    let exact = table(1e-6, 1e-5);
    eprintln!(
        "tension by fill at 1e-3 {loose:?} N, at 1e-6 {tight:?} N, exact volumes {exact:?} N"
    );
    assert_eq!(defaults.level_tolerance, 1e-3);
    for ((a, b), c) in loose.iter().zip(&tight).zip(&exact) {
        assert!(
            (a - b).abs() <= 1e-3 * b.abs(),
            "{loose:?} against {tight:?}"
        );
        assert!(
            (a - c).abs() <= 1e-2 * c.abs(),
            "{loose:?} against {exact:?}"
        );
    }
}

/// [`Solver::solve_or_relax`] reaches every partial level from the level above,
/// to Newton's residual bound, including the levels where Newton alone stalls
/// (the forward solve the optimizer's starting design gets).
#[test]
fn newton_hands_over_to_relaxation_where_it_stalls() {
    let (m, x0) = model(MembraneModel::TensionField);
    let mut solver = Solver::new(&m).unwrap();
    let full = full_fill(&m, &x0, &mut solver);
    let (mut x, mut partial, mut stalled) = (full.clone(), m.clone(), 0);
    for &f in FILL_FRACTIONS.iter().rev().skip(1).filter(|&&f| f >= 0.2) {
        partial.load = partial_load(&m, &full, f);
        let newton = solver
            .solve(&partial, &x, &NewtonParams::default())
            .unwrap();
        let eq = solver
            .solve_or_relax(
                &partial,
                &x,
                &NewtonParams::default(),
                &RelaxParams::default(),
            )
            .unwrap();
        eprintln!(
            "{:.0} %: newton {} {:.2e}, solve_or_relax {} {:.2e} ({} iterations)",
            100.0 * f,
            newton.converged,
            newton.residual_rel,
            eq.converged,
            eq.residual_rel,
            eq.stats.iterations
        );
        assert!(
            eq.converged && eq.residual_rel <= TOL,
            "{:.0} %: {:.2e}",
            100.0 * f,
            eq.residual_rel
        );
        stalled += usize::from(!newton.converged);
        x = eq.positions;
    }
    assert!(
        stalled > 0,
        "Newton converged at every level: the test lost its point"
    );
}
