//! Remesh and restart ([`formwork::design::optimize::driver`]): an egg with one
//! panel sheared so that its triangles start near the aspect limit. Held at the
//! limit, the optimizer remeshes and goes on; the design stays valid, the
//! objective decreases strictly between baselines, the result is in equilibrium,
//! and two runs agree bit for bit.

use crate::support::design::{egg_in_panels, shear_panel_0, sheared_egg};
use formwork::design::optimize::problem::aspect;
use formwork::design::optimize::{optimize, OptimizeOptions, Optimized};
use formwork::model::Design;
use nalgebra::{Unit, Vector2, Vector3};

/// The plain defaults (no strain compensation, which would undo the shear).
fn options(max_remeshes: usize) -> OptimizeOptions {
    options_for(max_remeshes, 12)
}

fn options_for(max_remeshes: usize, max_iterations: usize) -> OptimizeOptions {
    let mut o = OptimizeOptions {
        max_iterations,
        target_max_rel: None,
        max_remeshes,
        ..OptimizeOptions::default()
    };
    o.physical.epsilon_rel = 0.06;
    o
}

fn worst_aspect(design: &Design) -> f64 {
    design
        .panels
        .iter()
        .flat_map(|p| {
            p.triangles
                .iter()
                .map(|t| aspect(&t.map(|k| Vector2::from(p.vertices_2d[k]))))
        })
        .fold(1.0, f64::max)
}

fn run(design: &Design, max_remeshes: usize) -> Optimized {
    run_for(design, max_remeshes, 12)
}

fn run_for(design: &Design, max_remeshes: usize, max_iterations: usize) -> Optimized {
    let up = Unit::new_normalize(Vector3::new(0.1, -0.05, 1.0));
    optimize(design, up, &options_for(max_remeshes, max_iterations)).expect("optimize")
}

#[test]
fn sheared_panel_is_remeshed_and_the_optimization_goes_on() {
    let design = sheared_egg(4.0);
    let start_aspect = worst_aspect(&design);
    let held = run(&design, 0);
    let a = run(&design, 2);
    eprintln!(
        "start aspect {start_aspect:.1}; without remeshing O {:.4e} -> {:.4e} ({:?}, {} iterations, aspect {:.1}); \
         with: O -> {:.4e} ({:?}, {} iterations, {} forward solves, aspect {:.1}), remeshes {:?}",
        held.initial_objective,
        held.final_objective,
        held.stop,
        held.iterations,
        worst_aspect(&held.design),
        a.final_objective,
        a.stop,
        a.iterations,
        a.forward_solves,
        worst_aspect(&a.design),
        a.remeshes
    );
    assert!(held.remeshes.is_empty());
    assert!(!a.remeshes.is_empty(), "no remesh: {:?}", a.stop);
    let r = &a.remeshes[0];
    assert!(r.panels.contains(&0), "sheared panel not remeshed: {r:?}");
    assert!(r.aspect_after < 0.5 * r.aspect_before, "{r:?}");
    assert!(r.vertices_after > r.vertices_before);

    a.design.validate().expect("remeshed design stays valid");
    assert_eq!(a.design.mesh.positions.len(), a.predicted.len());
    assert!(
        a.residual_rel <= options(2).newton.tolerance,
        "result not in equilibrium: residual {:e}",
        a.residual_rel
    );
    // Accepted steps lower O strictly; a remesh entry is a new baseline.
    let baselines: Vec<usize> = a.remeshes.iter().map(|r| r.history_index).collect();
    for i in 1..a.history.len() {
        if !baselines.contains(&i) {
            assert!(
                a.history[i] < a.history[i - 1],
                "objective rose: {:?}",
                a.history
            );
        }
    }
    assert_eq!(a.history.len(), 1 + a.iterations + a.remeshes.len());
    // The returned design is the leg end that deviates least.
    for r in &a.remeshes {
        assert!(a.deviation.max_m <= r.deviation_before.max_m, "{r:?}");
        assert!(a.deviation.max_m <= r.deviation_after.max_m, "{r:?}");
    }
    let kept = a.remeshes.iter().filter(|r| r.kept).count();
    assert!(a.remeshes[..kept].iter().all(|r| r.kept));
    let vertices = match kept {
        0 => a.remeshes[0].vertices_before,
        k => a.remeshes[k - 1].vertices_after,
    };
    assert_eq!(a.design.mesh.positions.len(), vertices);
    assert_eq!(a.final_objective, a.history[a.history_index]);
    eprintln!(
        "held deviation {:?}; returned {:?}",
        held.deviation, a.deviation
    );

    let b = run(&design, 2);
    assert_eq!(a.history, b.history);
    assert_eq!(a.params, b.params);
    assert_eq!(a.design, b.design);
}

/// A remeshed leg that ends worse than the design handed over to the remesh
/// (one accepted step after it: the sheared panel's remesh moves the shape
/// away from the target at first) returns that earlier design, bit for bit the
/// one an optimization stopped just before the remesh returns, while the record
/// still says a remesh was tried.
#[test]
fn a_remeshed_leg_that_ends_worse_returns_the_design_before_it() {
    // Five panels: in four the remesh's first step already moves the shape closer.
    let design = shear_panel_0(egg_in_panels(true, 5), 4.0);
    let full = run(&design, 2);
    // Accepted iterations before the first remesh (no compensation passes: the
    // history starts with the start alone).
    let before = full.remeshes[0].history_index - 1;
    let stopped = run_for(&design, 2, before);
    assert!(stopped.remeshes.is_empty(), "{:?}", stopped.remeshes);
    let a = run_for(&design, 2, before + 1);
    eprintln!(
        "stopped before the remesh: {:?}; one step after: {:?}",
        stopped.deviation, a.remeshes
    );
    let [r] = &a.remeshes[..] else {
        panic!("one remesh expected: {:?}", a.remeshes);
    };
    assert_eq!(r.history_index, before + 1);
    assert_eq!(a.history.len(), before + 3, "{:?}", a.history);
    assert!(
        r.deviation_after.max_m > r.deviation_before.max_m,
        "the remeshed leg did not end worse: {r:?}"
    );
    assert!(!r.kept);
    assert_eq!(r.deviation_before, stopped.deviation);
    assert_eq!(a.deviation, stopped.deviation);
    assert_eq!(a.params, stopped.params);
    assert_eq!(a.design, stopped.design);
    assert_eq!(a.predicted, stopped.predicted);
    assert_eq!(a.design.mesh.positions.len(), r.vertices_before);
    assert_eq!(a.history_index, before);
    assert_eq!(a.final_objective, stopped.final_objective);
    assert_eq!(a.final_objective, a.history[a.history_index]);
    assert_eq!(a.final_terms, stopped.final_terms);
    assert_eq!(a.residual_rel, stopped.residual_rel);
}
