//! Shared set-up of the design tests: an egg in four panels, its problem, the tight
//! forward solve, and central differences of solve-then-evaluate with the suspension
//! Ψ pinned.
#![allow(dead_code)]

use formwork::design::objective::Weights;
use formwork::design::optimize::evaluate::Evaluator;
use formwork::design::optimize::{Params, Physical, Problem};
use formwork::mesh::primitives;
use formwork::model::Design;
use formwork::panels::{make_panels, vsa::Target, PanelParams};
use formwork::solve::NewtonParams;

/// An icosphere of radius 0.1 m stretched 1.2× along z (and, when `lopsided`, bulging
/// on its +x side by the factor 1 + 2x), cut into four panels.
pub fn egg_in_four_panels(lopsided: bool) -> Design {
    egg_in_panels(lopsided, 4)
}

/// The egg of [`egg_in_four_panels`] cut into `count` panels.
pub fn egg_in_panels(lopsided: bool, count: usize) -> Design {
    let mut mesh = primitives::icosphere(0.1, 2);
    for p in &mut mesh.positions {
        if lopsided && p.x > 0.0 {
            p.x *= 1.0 + 2.0 * p.x;
        }
        p.z *= 1.2;
    }
    let mut params = PanelParams::default();
    params.vsa.target = Target::Count(count);
    make_panels(&mesh, &params).expect("panels").0
}

/// The lopsided egg with panel 0's flat coordinates sheared by x += k·y about
/// its centroid (k = 4: worst aspect ratio 39.4, so an optimizer at the default
/// limit of 40 may go to 1.25 × that, 49, and remeshes on the way).
pub fn sheared_egg(k: f64) -> Design {
    shear_panel_0(egg_in_four_panels(true), k)
}

/// `design` with panel 0's flat coordinates sheared by x += k·y about its centroid.
pub fn shear_panel_0(mut design: Design, k: f64) -> Design {
    let panel = &mut design.panels[0];
    let n = panel.vertices_2d.len() as f64;
    let cy = panel.vertices_2d.iter().map(|q| q[1]).sum::<f64>() / n;
    for q in &mut panel.vertices_2d {
        q[0] += k * (q[1] - cy);
    }
    design
}

/// The forward solve of the adjoint tests: relative residual 1e-12.
pub fn newton() -> NewtonParams {
    NewtonParams {
        tolerance: 1e-12,
        ..NewtonParams::default()
    }
}

/// The problem of `design` with a suspension band ε of 6 % of the diagonal (wide
/// enough to hold the egg) and default weights.
pub fn problem(design: &Design) -> Problem {
    let physical = Physical {
        epsilon_rel: 0.06,
        ..Physical::default()
    };
    Problem::new(design, physical, Weights::default())
}

/// O(params) with Ψ pinned to `suspended` (the piece the gradient is taken on).
pub fn objective(problem: &Problem, params: &Params, suspended: &[usize]) -> f64 {
    let mut ev = Evaluator::new(problem, newton());
    ev.point(params, None, Some(suspended))
        .expect("solve")
        .eval
        .value
}

/// (O(at(h)) − O(at(−h))) / 2h with Ψ pinned to `suspended`: the derivative of O
/// along the variables' path `at` (at(0) the base point).
pub fn central_difference(
    problem: &Problem,
    at: impl Fn(f64) -> Params,
    h: f64,
    suspended: &[usize],
) -> f64 {
    (objective(problem, &at(h), suspended) - objective(problem, &at(-h), suspended)) / (2.0 * h)
}

/// Asserts |fd − analytic| ≤ 1e-5 · max(|fd|, |analytic|) + `floor`, printing both.
pub fn assert_agrees(what: &str, fd: f64, analytic: f64, floor: f64) {
    eprintln!("{what}: fd {fd:e} adjoint {analytic:e}");
    assert!(
        (fd - analytic).abs() <= 1e-5 * fd.abs().max(analytic.abs()) + floor,
        "{what}: fd {fd} vs adjoint {analytic}"
    );
}
