//! The plan's checks: the walk-back, the seams fallback and a closer start, each
//! reported and warned about only when it applies.

use super::*;

fn run(max: f64, objective: f64) -> RunSummary {
    RunSummary {
        start: [0.0, 0.0, 1.0],
        end: [0.0, 0.0, 1.0],
        start_phi_hat: 1.0,
        objective,
        stop: Some(crate::design::optimize::StopReason::MaxIterations),
        deviation: Some(Deviation {
            max_rel_diag: max,
            mean_rel_diag: max / 5.0,
            ..Deviation::default()
        }),
        error: None,
        robust: Some(true),
        walked_back: 0,
        robustness_checks: 1,
        seams_fallback: false,
    }
}

fn checked(near_fold: bool) -> crate::design::robustness::Robustness {
    use crate::design::robustness::{Case, Response, Robustness};
    let moved = if near_fold { 0.0058 } else { 0.0004 };
    Robustness {
        cases: vec![Case {
            load: "density+2%".into(),
            description: "2 % denser plaster".into(),
            density_kg_m3: 1152.6,
            fill_level_m: 0.4,
            converged: true,
            residual_rel: 1e-7,
            newton_iterations: 6,
            linear_move_m: Some(0.00041),
            response: Some(Response {
                max_move_m: moved,
                max_move_rel_diag: moved / 0.5,
                nonlinear_move_m: Some(moved - 0.00041),
                vertex: 380,
                position_m: [0.0; 3],
                height_fraction: 0.3,
                stable: true,
            }),
            near_fold,
            iteration_cap: None,
            unsettled: false,
            error: None,
        }],
        near_fold,
    }
}

fn deviation(max_rel: f64, mean_rel: f64) -> Deviation {
    Deviation {
        max_m: 0.5 * max_rel,
        mean_m: 0.5 * mean_rel,
        rms_m: 0.5 * mean_rel,
        max_rel_diag: max_rel,
        mean_rel_diag: mean_rel,
    }
}

#[test]
fn the_walk_back_is_reported_and_warned_about() {
    use crate::design::optimize::robust::Dropped;
    let kept = deviation(0.0352, 0.0068);
    let off = WalkBack::default();
    assert_eq!(
        (walk_back_line(&off), walk_back_warning(&off, &kept)),
        (None, None)
    );
    let passes = WalkBack {
        robustness: Some(checked(false)),
        checked: 1,
        ..WalkBack::default()
    };
    assert_eq!(
        walk_back_line(&passes).as_deref(),
        Some("passes (1 design checked)")
    );
    assert_eq!(walk_back_warning(&passes, &kept), None);
    let walked = WalkBack {
        robustness: Some(checked(false)),
        walked_back: 3,
        checked: 4,
        dropped: Some(Dropped {
            objective: 1e-3,
            deviation: deviation(0.0334, 0.0068),
            robustness: checked(true),
        }),
        ..WalkBack::default()
    };
    let w = walk_back_warning(&walked, &kept).expect("a warning");
    assert!(w.starts_with("the last 3 iterations were dropped: they lie near a snap-through (2 % denser plaster moves it 5.80 mm against 0.41 mm predicted)"), "{w}");
    assert!(
        w.contains("max 3.52 % instead of 3.34 %, mean 0.68 % instead of 0.68 %"),
        "{w}"
    );
    let line = walk_back_line(&walked).expect("a row");
    assert!(
        line.starts_with("passes after the last 3 iterations were dropped (4 designs checked"),
        "{line}"
    );
    let one = WalkBack {
        walked_back: 1,
        ..walked.clone()
    };
    let w = walk_back_warning(&one, &kept).unwrap();
    assert!(
        w.starts_with("the last iteration was dropped: it lies near"),
        "{w}"
    );
    let none = WalkBack {
        robustness: Some(checked(true)),
        checked: 9,
        ..WalkBack::default()
    };
    let w = walk_back_warning(&none, &kept).expect("a warning");
    assert!(
        w.contains("none of the 8 earlier iterates checked passes"),
        "{w}"
    );
    assert!(walk_back_line(&none)
        .unwrap()
        .starts_with("near a snap-through, no earlier iterate passes (9 designs checked)"));
    // A dropped design whose capped solve did not settle: its move is not
    // a number.
    let mut snapped = checked(true);
    let c = &mut snapped.cases[0];
    (c.converged, c.response, c.unsettled) = (false, None, true);
    (c.iteration_cap, c.newton_iterations) = (Some(25), 25);
    let capped = WalkBack {
        dropped: Some(Dropped {
            robustness: snapped,
            ..walked.dropped.clone().unwrap()
        }),
        ..walked.clone()
    };
    let w = walk_back_warning(&capped, &kept).unwrap();
    assert!(w.contains("they lie near a snap-through (2 % denser plaster does not settle within 25 Newton iterations (it snaps; its move was not solved))"), "{w}");
    assert!(!w.contains("0.00 mm"), "{w}");
    let failed = WalkBack {
        error: Some("the model has no hydrostatic fill".into()),
        ..WalkBack::default()
    };
    assert!(walk_back_warning(&failed, &kept)
        .unwrap()
        .contains("could not run (the model has no hydrostatic fill)"));
    assert_eq!(
        walk_back_line(&failed).as_deref(),
        Some("not checked: the model has no hydrostatic fill")
    );
}

#[test]
fn the_seams_fallback_is_reported_and_warned_about() {
    use crate::design::optimize::robust::Seams;
    let kept = WalkBack {
        robustness: Some(checked(false)),
        checked: 4,
        seams: Some(Seams::AsOptimized),
        seams_fallback: true,
        equalized_check: Some(checked(true)),
        ..WalkBack::default()
    };
    assert_eq!(
        walk_back_line(&kept).as_deref(),
        Some("passes with the seams as optimized, not equalized (4 designs checked)")
    );
    let w = seams_fallback_warning(&kept, 0.00461);
    assert!(
        w.starts_with("the seams are written as optimized, not equalized: their sides differ by up to 4.61 mm, to be eased in when sewing; with equal seams no iterate checked passes"),
        "{w}"
    );
    assert!(
        w.ends_with("(4 designs checked; the one written, equalized: 2 % denser plaster moves it 5.80 mm against 0.41 mm predicted)"),
        "{w}"
    );
    let unknown = WalkBack {
        equalized_check: None,
        ..kept.clone()
    };
    assert!(
        seams_fallback_warning(&unknown, 0.00461).ends_with("equalized: its check could not run)")
    );
    let walked = WalkBack {
        walked_back: 2,
        dropped: Some(crate::design::optimize::robust::Dropped {
            objective: 1e-3,
            deviation: deviation(0.0334, 0.0068),
            robustness: checked(true),
        }),
        ..kept
    };
    let line = walk_back_line(&walked).unwrap();
    assert!(
        line.starts_with("passes with the seams as optimized, not equalized, after the last 2 iterations were dropped (4 designs checked"),
        "{line}"
    );
}

#[test]
fn a_closer_start_is_named_only_when_it_beats_the_chosen_one() {
    assert_eq!(
        closer_start_warning(&[run(0.03, 1e-3), run(0.04, 2e-3)]),
        None
    );
    assert_eq!(closer_start_warning(&[run(0.03, 1e-3)]), None);
    let mut failed = run(0.0, f64::INFINITY);
    failed.deviation = None;
    failed.error = Some("forward solve".into());
    assert_eq!(closer_start_warning(&[run(0.03, 1e-3), failed]), None);
    let w = closer_start_warning(&[run(0.05, 1e-3), run(0.04, 3e-3), run(0.045, 2e-3)])
        .expect("a closer start");
    assert!(w.contains("max 4.00 %, mean 0.80 %"), "{w}");
    assert!(w.contains("max 5.00 %"), "{w}");
    assert!(w.contains("3.0000e-3 against 1.0000e-3"), "{w}");
    let mut flagged = run(0.04, 0.5e-3);
    flagged.robust = Some(false);
    let w = closer_start_warning(&[run(0.05, 1e-3), flagged]).expect("a closer start");
    assert!(w.contains("near a snap-through and the chosen one does not (objective 5.0000e-4 against 1.0000e-3)"), "{w}");
}
