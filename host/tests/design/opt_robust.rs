//! The walk-back of the local optimizer ([`formwork::design::optimize::robust`])
//! on the hung egg of `design_opt_lbfgs`, run as `formwork plan` runs it. With
//! the default criterion nothing on the egg is near a fold, so the check is made
//! to bite: a 20 % heavier fill, and a nonlinear-response ratio 1 % below the
//! one the last iterate shows. The last iterate is then flagged and the
//! optimizer returns the newest earlier one below the ratio; the returned
//! design, solved again from scratch, passes the same check, its figures are
//! its own, and the objective decreases along the history up to it. Every
//! check looks at the iterate as plan writes it (seams equalized, solved
//! again), and the written form of the returned one passes with the very
//! figures the walk-back recorded.

use crate::support::design::egg_in_four_panels;
use formwork::design::optimize::robust::{staged_check, Seams};
use formwork::design::optimize::settle::{settle, Settled};
use formwork::design::optimize::{optimize, OptimizeOptions, Optimized};
use formwork::design::robustness::{check, Robustness, RobustnessOptions};
use formwork::model::Design;
use formwork::panels::equalize::{equalize_seams, EqualizeParams};
use formwork::solve::Solver;
use nalgebra::{Unit, Vector3};

fn options(robustness: RobustnessOptions, walk_back: usize) -> OptimizeOptions {
    let mut o = OptimizeOptions {
        max_iterations: 12,
        target_max_rel: None,
        robustness: Some(robustness),
        walk_back,
        ..OptimizeOptions::compensated()
    };
    o.physical.epsilon_rel = 0.06;
    o
}

/// Only the heavier fill, with no floor on the nonlinear part.
fn heavier(nonlinear_ratio: f64) -> RobustnessOptions {
    RobustnessOptions {
        density_rel: 0.2,
        level_rel: 0.0,
        nonlinear_ratio,
        min_rel_diag: 0.0,
        iteration_cap: None,
    }
}

/// The nonlinear part of the response over the linear move.
fn ratio(r: &Robustness) -> f64 {
    let c = &r.cases[0];
    let m = c.response.as_ref().expect("solved");
    m.nonlinear_move_m.expect("a linear prediction") / c.linear_move_m.expect("a prediction")
}

/// `o`'s design as plan writes it: seams equalized, solved again from its
/// prediction.
fn written(o: &Optimized, options: &OptimizeOptions) -> Settled {
    let mut d = o.design.clone();
    equalize_seams(&mut d, &EqualizeParams::default()).expect("equalize");
    settle(&d, o.params.up, &o.predicted, options).expect("settle")
}

fn run(design: &Design, up: Unit<Vector3<f64>>, o: &OptimizeOptions) -> Optimized {
    optimize(design, up, o).expect("optimize")
}

#[test]
fn a_flagged_result_walks_back_to_a_robust_iterate() {
    let design = egg_in_four_panels(true);
    let up = Unit::new_normalize(Vector3::new(0.1, -0.05, 1.0));
    // The last iterate's own ratio, with a criterion it passes.
    let probe = run(&design, up, &options(heavier(f64::INFINITY), 0));
    let w = &probe.walk_back;
    assert_eq!((w.robust(), w.checked, w.walked_back), (Some(true), 1, 0));
    let last = ratio(w.robustness.as_ref().unwrap());
    let bar = 0.99 * last;
    eprintln!(
        "last iterate: nonlinear part {last:.4} of the linear move after {} iterations; flagging above {bar:.4}",
        probe.iterations
    );

    let o = options(heavier(bar), 8);
    let a = run(&design, up, &o);
    let w = &a.walk_back;
    eprintln!(
        "walked back {} iterations, {} designs checked, returned ratio {:?}, deviation max {:.3e} m (last {:.3e} m)",
        w.walked_back,
        w.checked,
        w.robustness.as_ref().map(ratio),
        a.deviation.max_m,
        probe.deviation.max_m
    );
    // The path is the probe's: the check does not steer the descent.
    assert_eq!(a.history, probe.history);
    assert_eq!(a.iterations, probe.iterations);
    let dropped = w.dropped.as_ref().expect("the last iterate was dropped");
    assert!(dropped.robustness.near_fold);
    assert_eq!(dropped.objective, probe.final_objective);
    assert_eq!(dropped.deviation, probe.deviation);
    assert_eq!(w.robust(), Some(true));
    assert!(
        w.walked_back >= 1 && w.checked >= 2 && w.checked <= 9,
        "{w:?}"
    );
    assert!(ratio(w.robustness.as_ref().unwrap()) <= bar);

    // The figures describe the returned iterate.
    assert_eq!(a.history_index, probe.history_index - w.walked_back);
    assert_eq!(a.final_objective, a.history[a.history_index]);
    for h in a.history[..=a.history_index].windows(2) {
        assert!(h[1] < h[0], "objective rose: {:?}", a.history);
    }
    assert!(a.final_objective > probe.final_objective);
    assert!(a.residual_rel <= o.newton.tolerance);

    // Solved again (warm started from its prediction), the returned design
    // keeps its shape.
    let again = settle(&a.design, a.params.up, &a.predicted, &o).expect("settle");
    assert!(again.moved_m < 1e-6, "moved {:e} m", again.moved_m);
    assert!((again.objective - a.final_objective).abs() <= 1e-6 * a.final_objective);
    assert!((again.deviation.max_m - a.deviation.max_m).abs() < 1e-6);
    // It was checked as plan writes it, seams equalized; so written, it passes
    // the same check with a fresh solver, with the walk-back's very figures.
    assert_eq!((w.seams, w.seams_fallback), (Some(Seams::Equalized), false));
    let s = written(&a, &o);
    let mut solver = Solver::new(&s.model).unwrap();
    let r = check(
        &s.model,
        &s.equilibrium,
        &mut solver,
        &o.newton,
        &heavier(bar),
    )
    .unwrap();
    assert!(!r.near_fold, "{r:?}");
    assert_eq!(Some(&r), w.robustness.as_ref());

    // The staged check of the last iterate stops at its flagged density cases;
    // of the returned one it solves every case, as the plain check does.
    let level = RobustnessOptions {
        level_rel: 0.01,
        ..heavier(bar)
    };
    for (design, flagged) in [(&probe, true), (&a, false)] {
        let s = written(design, &o);
        let fresh = || Solver::new(&s.model).unwrap();
        let full = check(&s.model, &s.equilibrium, &mut fresh(), &o.newton, &level).unwrap();
        let staged =
            staged_check(&s.model, &s.equilibrium, &mut fresh(), &o.newton, &level).unwrap();
        assert_eq!((full.near_fold, staged.near_fold), (flagged, flagged));
        assert_eq!(full.cases.len(), 3);
        // The density cases run first on a fresh solver either way.
        assert_eq!(staged.cases[..2], full.cases[..2]);
        assert_eq!(staged.cases.len(), if flagged { 2 } else { 3 });
        for (s, f) in staged.cases.iter().zip(&full.cases).skip(2) {
            assert_eq!((&s.load, s.near_fold), (&f.load, f.near_fold));
        }
    }

    // A cap of 0 checks the last iterate alone, equalized and as optimized,
    // and returns it flagged.
    let none = run(&design, up, &options(heavier(bar), 0));
    let w = &none.walk_back;
    assert_eq!((w.robust(), w.checked, w.walked_back), (Some(false), 2, 0));
    assert_eq!((w.seams, w.seams_fallback), (Some(Seams::Equalized), false));
    // Without equalization the check looks at the same iterate as optimized,
    // whose response differs: the equalized one is what was checked.
    let o = OptimizeOptions {
        equalize: None,
        ..options(heavier(f64::INFINITY), 0)
    };
    let raw = run(&design, up, &o);
    let w = &raw.walk_back;
    assert_eq!(
        (w.seams, raw.params.clone()),
        (Some(Seams::AsOptimized), probe.params.clone())
    );
    let as_optimized = ratio(w.robustness.as_ref().unwrap());
    eprintln!("the last iterate as optimized: nonlinear part {as_optimized:.4}");
    assert!(
        (as_optimized - last).abs() > 1e-3 * last,
        "{as_optimized} against {last}"
    );
    assert!(w.dropped.is_none());
    assert_eq!(none.params, probe.params);
    assert_eq!(none.history_index, probe.history_index);
}
