//! The local optimizer as `formwork plan` runs it (strain-compensated start,
//! predicted warm starts) on a small hung egg: the objective decreases across accepted
//! steps (compensation passes included), the shape moves towards the target, trials
//! that move the suspension set are retried with the orientation held, and two runs
//! agree bit for bit.

use crate::support::design::{egg_in_four_panels, egg_in_panels};
use formwork::design::optimize::{optimize, OptimizeOptions, StopReason};
use nalgebra::{Unit, Vector3};

fn options() -> OptimizeOptions {
    let mut o = OptimizeOptions {
        max_iterations: 12,
        target_max_rel: None,
        ..OptimizeOptions::compensated()
    };
    o.physical.epsilon_rel = 0.06;
    o
}

#[test]
fn objective_decreases_and_shape_improves_deterministically() {
    // Five panels: the count whose first steps from this tilted start cross the
    // suspension band's edge (in four the optimizer's path stays clear of it).
    let design = egg_in_panels(true, 5);
    let up = Unit::new_normalize(Vector3::new(0.1, -0.05, 1.0));
    let a = optimize(&design, up, &options()).expect("optimize");
    eprintln!(
        "O {:.4e} -> {:.4e} in {} iterations, {} forward solves ({:?}), {} orientation holds; deviation max {:.3e} -> {:.3e} m, mean {:.3e} -> {:.3e} m",
        a.initial_objective,
        a.final_objective,
        a.iterations,
        a.forward_solves,
        a.stop,
        a.orientation_holds,
        a.naive_deviation.max_m,
        a.deviation.max_m,
        a.naive_deviation.mean_m,
        a.deviation.mean_m
    );
    assert!(
        a.iterations >= 3,
        "stopped after {} iterations: {:?}",
        a.iterations,
        a.stop
    );
    assert_ne!(a.stop, StopReason::LineSearchFailed);
    // The first orientation steps of this tilted start move vertices across the
    // suspension band's edge; the trials that failed for it went on with d held.
    assert!(
        a.orientation_holds > 0,
        "no line search held the orientation"
    );
    let o = options();
    assert!(
        a.residual_rel <= o.newton.tolerance,
        "result not in equilibrium: residual {:e}",
        a.residual_rel
    );
    for w in a.history.windows(2) {
        assert!(w[1] < w[0], "objective rose: {:?}", a.history);
    }
    assert!(a.final_objective < 0.8 * a.initial_objective);
    // The compensation passes kept are part of the history and never worsen it.
    assert!(a.compensation.passes.iter().filter(|p| p.accepted).count() == a.compensation.accepted);
    assert!(a.compensated_deviation.mean_m <= a.naive_deviation.mean_m);
    assert!(a.deviation.mean_m < a.naive_deviation.mean_m);
    a.design.validate().expect("optimized design stays valid");
    let b = optimize(&design, up, &options()).expect("optimize again");
    assert_eq!(a.history, b.history);
    assert_eq!(a.params, b.params);
}

/// The line search's outline check: the egg's flattened panels pass, and a
/// panel whose outline is folded over itself in the plane (one boundary vertex
/// pulled across to beyond the opposite side) does not.
#[test]
fn an_outline_folded_over_itself_is_caught() {
    let design = egg_in_four_panels(true);
    let problem = crate::support::design::problem(&design);
    let mut params = problem.params_of(&design, Unit::new_normalize(Vector3::z()));
    assert!(problem.outlines_simple(&params));
    let outline = &problem.boundaries[0];
    assert!(outline.len() >= 4, "panel 0 has an outline");
    let (a, b) = (outline[0], outline[outline.len() / 2]);
    let (pa, pb) = (params.panel[a], params.panel[b]);
    params.panel[a] = pb + (pb - pa) * 0.5;
    assert!(!problem.outlines_simple(&params));
}
