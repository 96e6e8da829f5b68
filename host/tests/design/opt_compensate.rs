//! Strain compensation, the equilibrium predictor and the gradient smoother on a
//! small lopsided egg: a uniformly stretched equilibrium shrinks every panel's area
//! by exactly 1/s² (closed form, relative to the pass on the unstretched state), an
//! equilibrium on the target is a fixed point, the first-order predictor of the
//! equilibrium after a panel change is second-order accurate, and the Sobolev
//! smoother keeps each panel's mean (the translation gauge) while spreading a spike;
//! a line-search trial's solve is capped at full load.

use crate::support::design::{egg_in_four_panels, newton, problem};
use formwork::design::optimize::compensate::{compensated_panels, CompensateOptions};
use formwork::design::optimize::evaluate::Evaluator;
use formwork::design::optimize::{Params, Problem};
use nalgebra::{Point2, Point3, Unit, Vector2, Vector3};

fn up() -> Unit<Vector3<f64>> {
    Unit::new_normalize(Vector3::new(0.1, -0.05, 1.0))
}

/// Rest area of every panel, m².
fn panel_areas(problem: &Problem, panel: &[Point2<f64>]) -> Vec<f64> {
    let params = Params {
        panel: panel.to_vec(),
        up: up(),
        rest_lengths: vec![],
        cable_rest_lengths: vec![],
        plane_offsets: vec![],
    };
    let mut areas = vec![0.0; problem.panel_ranges.len()];
    for (fr, r) in problem.face_rest.iter().zip(problem.rest(&params)) {
        let p = problem
            .panel_ranges
            .iter()
            .position(|range| range.contains(&fr[0]))
            .unwrap();
        let (a, b) = (r[1] - r[0], r[2] - r[0]);
        areas[p] += 0.5 * (a.x * b.y - a.y * b.x);
    }
    areas
}

#[test]
fn uniform_stretch_shrinks_every_panel_by_the_stretch() {
    let design = egg_in_four_panels(true);
    let problem = problem(&design);
    let params = problem.params_of(&design, up());
    let s = 1.03;
    let c = problem
        .target
        .positions
        .iter()
        .map(|p| p.coords)
        .sum::<Vector3<f64>>()
        / problem.target.positions.len() as f64;
    let x: Vec<Point3<f64>> = problem
        .target
        .positions
        .iter()
        .map(|p| Point3::from(c + s * (p.coords - c)))
        .collect();
    let out = compensated_panels(&problem, &params, &x, &CompensateOptions::default())
        .expect("compensate");
    // Against the pass on an unstretched equilibrium, which only evens out the seams.
    let fixed = compensated_panels(
        &problem,
        &params,
        &problem.target.positions,
        &CompensateOptions::default(),
    )
    .expect("compensate");
    let before = panel_areas(&problem, &fixed);
    let after = panel_areas(&problem, &out);
    for (p, (a, b)) in after.iter().zip(&before).enumerate() {
        let ratio = a / b;
        eprintln!(
            "panel {p}: area ratio {ratio:.6} (expected {:.6})",
            1.0 / (s * s)
        );
        assert!(
            (ratio * s * s - 1.0).abs() < 1e-6,
            "panel {p}: area ratio {ratio}"
        );
    }
    // The rigid fit keeps each panel where it was and its grain where it was.
    for range in &problem.panel_ranges {
        let mean =
            |v: &[Point2<f64>]| v.iter().map(|q| q.coords).sum::<Vector2<f64>>() / v.len() as f64;
        let (m0, m1) = (
            mean(&params.panel[range.clone()]),
            mean(&out[range.clone()]),
        );
        assert!(
            (m0 - m1).norm() < 1e-9,
            "panel moved by {:e} m",
            (m0 - m1).norm()
        );
    }
}

#[test]
fn equilibrium_on_the_target_is_a_fixed_point() {
    let design = egg_in_four_panels(true);
    let problem = problem(&design);
    let params = problem.params_of(&design, up());
    let out = compensated_panels(
        &problem,
        &params,
        &problem.target.positions,
        &CompensateOptions::default(),
    )
    .expect("compensate");
    let moved = out
        .iter()
        .zip(&params.panel)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "largest move {:.3e} m of diagonal {:.3} m",
        moved,
        problem.diag()
    );
    assert!(moved < 2e-3 * problem.diag(), "moved {moved:e} m");
}

#[test]
fn predictor_is_second_order_accurate() {
    let design = egg_in_four_panels(true);
    let problem = problem(&design);
    let params = problem.params_of(&design, up());
    let mut ev = Evaluator::new(&problem, newton());
    let start = ev.point(&params, None, None).expect("solve");
    assert!(start.equilibrium.residual_rel <= 1e-12);
    // A smooth change of every panel: shrink along the warp, shear a little.
    let step = |h: f64| Params {
        panel: params
            .panel
            .iter()
            .map(|q| Point2::new(q.x * (1.0 - h), q.y + 0.5 * h * q.x))
            .collect(),
        ..params.clone()
    };
    let mut errors = Vec::new();
    for h in [2e-3, 1e-3] {
        let next = step(h);
        let dx = ev.predict(&start, &next).expect("predictor");
        let solved = ev
            .point(
                &next,
                Some(&start.equilibrium.positions),
                Some(&start.suspended),
            )
            .expect("solve the step");
        assert!(solved.equilibrium.residual_rel <= 1e-12);
        let (mut moved, mut err) = (0.0f64, 0.0f64);
        for ((x1, x0), d) in solved
            .equilibrium
            .positions
            .iter()
            .zip(&start.equilibrium.positions)
            .zip(&dx)
        {
            moved = moved.max((x1 - x0).norm());
            err = err.max((x1 - (x0 + d)).norm());
        }
        eprintln!("h {h:e}: equilibrium moved {moved:.3e} m, predictor error {err:.3e} m");
        assert!(err < 0.1 * moved, "h {h}: error {err:e} of move {moved:e}");
        errors.push(err);
    }
    // Halving the step quarters the error (second order), within slack.
    assert!(errors[1] < 0.35 * errors[0], "errors {errors:?}");
}

/// A line-search trial gets a capped solve at full load: too few iterations fail
/// without falling back to load continuation (no lower load level is reached),
/// and enough give the same equilibrium as the uncapped solve. Each solve gets a
/// fresh evaluator: the solver carries its last diagonal shift from solve to
/// solve, and on compressed fabric another path may end at another equilibrium.
#[test]
fn trial_solve_is_capped_at_full_load() {
    use formwork::design::optimize::evaluate::EvalError;
    let design = egg_in_four_panels(true);
    let problem = problem(&design);
    let params = problem.params_of(&design, up());
    let full = Evaluator::new(&problem, newton())
        .point(&params, None, None)
        .expect("solve");
    let iterations = full.equilibrium.stats.iterations;
    eprintln!(
        "uncapped solve: {iterations} Newton iterations, {} load levels",
        full.equilibrium.stats.load_levels
    );
    assert!(iterations > 2, "the egg needs more than two iterations");
    let target = problem.target.positions.clone();
    match Evaluator::new(&problem, newton()).trial(&params, &target, 2) {
        Err(EvalError::NotConverged { load_factor, .. }) => assert_eq!(load_factor, 0.0),
        other => panic!(
            "a trial with 2 iterations: {:?}",
            other.map(|p| p.eval.value)
        ),
    }
    let trial = Evaluator::new(&problem, newton())
        .trial(&params, &target, iterations + 5)
        .expect("trial with room");
    assert!(trial.equilibrium.residual_rel <= 1e-12);
    let moved = trial
        .equilibrium
        .positions
        .iter()
        .zip(&full.equilibrium.positions)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(moved < 1e-9, "trial and full solve differ by {moved:e} m");
}

#[test]
fn smoother_keeps_panel_means_and_spreads_a_spike() {
    use formwork::design::optimize::smooth::Smoother;
    let design = egg_in_four_panels(true);
    let problem = problem(&design);
    let n = problem.layout.len();
    let smoother = Smoother::new(&problem, 4.0).expect("smoother");
    // A unit spike at one vertex of every panel, in x, minus its panel mean.
    let mut v = vec![0.0; 2 * n + 2];
    for r in &problem.panel_ranges {
        let k = r.start + r.len() / 2;
        for i in r.clone() {
            v[2 * i] = if i == k { 1.0 } else { 0.0 } - 1.0 / r.len() as f64;
        }
    }
    v[2 * n] = 0.7;
    let before = v.clone();
    smoother.apply(&mut v);
    assert_eq!(v[2 * n], 0.7, "non-panel entries untouched");
    let energy: f64 = v.iter().zip(&before).map(|(a, b)| a * b).sum();
    assert!(energy > 0.0, "P is positive definite: vᵀPv = {energy}");
    for r in &problem.panel_ranges {
        let mean: f64 = r.clone().map(|i| v[2 * i]).sum::<f64>() / r.len() as f64;
        assert!(mean.abs() < 1e-12, "panel mean moved to {mean:e}");
        let peak = r.clone().map(|i| v[2 * i].abs()).fold(0.0, f64::max);
        assert!(peak < 0.5, "spike not spread: {peak}");
        assert!(r.clone().all(|i| v[2 * i + 1] == 0.0), "y untouched");
    }
}
