//! Remesh and restart ([`formwork::design::optimize::restart`]): an egg with one
//! panel sheared so that its triangles start near the aspect limit. Held at the
//! limit, the optimizer remeshes and goes on; the design stays valid, the
//! objective decreases strictly between baselines, the result is in equilibrium,
//! and two runs agree bit for bit.

mod design_support;

use design_support::egg_in_four_panels;
use formwork::design::optimize::problem::aspect;
use formwork::design::optimize::{optimize, OptimizeOptions, Optimized};
use formwork::model::Design;
use nalgebra::{Unit, Vector2, Vector3};

/// The egg with panel 0's flat coordinates sheared by x += k·y about its centroid
/// (k = 4: worst aspect ratio 39.4, so the limit is 1.25 × that, 49).
fn sheared_egg(k: f64) -> Design {
    let mut design = egg_in_four_panels(true);
    let panel = &mut design.panels[0];
    let n = panel.vertices_2d.len() as f64;
    let cy = panel.vertices_2d.iter().map(|q| q[1]).sum::<f64>() / n;
    for q in &mut panel.vertices_2d {
        q[0] += k * (q[1] - cy);
    }
    design
}

/// The plain defaults (no strain compensation, which would undo the shear).
fn options(max_remeshes: usize) -> OptimizeOptions {
    let mut o = OptimizeOptions {
        max_iterations: 12,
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
    let up = Unit::new_normalize(Vector3::new(0.1, -0.05, 1.0));
    optimize(design, up, &options(max_remeshes)).expect("optimize")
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
    // Remeshing frees the optimizer the aspect limit held.
    assert!(
        a.final_objective < held.final_objective,
        "{} vs held {}",
        a.final_objective,
        held.final_objective
    );

    let b = run(&design, 2);
    assert_eq!(a.history, b.history);
    assert_eq!(a.params, b.params);
    assert_eq!(a.design, b.design);
}
