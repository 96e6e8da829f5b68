//! The robustness check of a finished design (design::robustness) on the paper's
//! calibration cylinder (coarse: 24 segments, 12 wall rings), hung from its rim and
//! filled to it: a smooth branch, so the responses to ±2 % density and a 1 % lower
//! fill agree with their first-order predictions, and nothing is flagged, with or
//! without the optimizer's iteration cap (a cap too short to settle flags); and a
//! shallow bowl pressed on its convex side 1 % below its critical load, where 2 %
//! denser plaster leaves the stable branch, is flagged.

use crate::support::physics::filled_calibration_cylinder;
use formwork::design::robustness::{check, Robustness, RobustnessError, RobustnessOptions};
use formwork::physics::rest::rest_from_surface_field;
use formwork::physics::{Hydrostatic, Load, Material, Model, STANDARD_GRAVITY};
use formwork::solve::{Equilibrium, NewtonParams, Solver};
use nalgebra::Vector3;

/// The filled cylinder (hoop warp on the wall), its solver and its equilibrium.
fn filled_cylinder() -> (Model, Solver, Equilibrium) {
    let (m, x0, _) = filled_calibration_cylinder();
    let mut solver = Solver::new(&m).unwrap();
    let eq = solver.solve(&m, &x0, &NewtonParams::default()).unwrap();
    assert!(
        eq.converged && eq.residual_rel <= 1e-8,
        "{}",
        eq.residual_rel
    );
    assert!(eq.factor.is_some(), "the hung cylinder is strictly stable");
    (m, solver, eq)
}

#[test]
fn smooth_branch_responds_as_predicted() {
    let (m, mut solver, eq) = filled_cylinder();
    let newton = NewtonParams::default();
    let r = check(&m, &eq, &mut solver, &newton, &RobustnessOptions::default()).unwrap();
    let names: Vec<&str> = r.cases.iter().map(|c| c.load.as_str()).collect();
    assert_eq!(names, ["density+2%", "density-2%", "level-1%"]);
    for c in &r.cases {
        let m = c.response.as_ref().expect("solved");
        let (moved, linear) = (m.max_move_m, c.linear_move_m.unwrap());
        let nonlinear = m.nonlinear_move_m.unwrap();
        eprintln!(
            "{}: moved {:.4} mm (vertex {:?} at {:.0} % of the height), linear {:.4} mm, nonlinear part {:.2e} mm, {} Newton iterations, residual {:.1e}",
            c.load,
            moved * 1e3,
            m.vertex,
            100.0 * m.height_fraction,
            linear * 1e3,
            nonlinear * 1e3,
            c.newton_iterations,
            c.residual_rel
        );
        assert!(c.converged && c.residual_rel <= newton.tolerance, "{c:?}");
        assert!(c.error.is_none() && !c.near_fold && m.stable, "{c:?}");
        assert!(moved > 0.0, "{}: the fabric moves", c.load);
        assert!(
            (moved / linear - 1.0).abs() < 0.05,
            "{}: moved {moved:e} m, linear {linear:e} m",
            c.load
        );
        // The second-order remainder of a 2 % change: a few % of the move.
        assert!(nonlinear < 0.05 * linear, "{}: {nonlinear:e} m", c.load);
        let h = m.height_fraction;
        assert!((0.0..=1.0).contains(&h));
    }
    // Denser and lighter plaster move the fabric by nearly the same amount.
    let moved = |k: usize| r.cases[k].response.as_ref().unwrap().max_move_m;
    let (up, down) = (moved(0), moved(1));
    assert!((up / down - 1.0).abs() < 0.05, "{up:e} vs {down:e}");
    assert!(
        !r.near_fold && r.warnings().is_empty(),
        "{:?}",
        r.warnings()
    );
}

#[test]
fn disabled_cases_and_bad_inputs() {
    let (mut m, mut solver, eq) = filled_cylinder();
    let newton = NewtonParams::default();
    let only_level = RobustnessOptions {
        density_rel: 0.0,
        ..RobustnessOptions::default()
    };
    let r = check(&m, &eq, &mut solver, &newton, &only_level).unwrap();
    assert_eq!(r.cases.len(), 1);
    assert_eq!(r.cases[0].load, "level-1%");
    let bad = RobustnessOptions {
        level_rel: 0.5,
        ..RobustnessOptions::default()
    };
    assert!(matches!(
        check(&m, &eq, &mut solver, &newton, &bad),
        Err(RobustnessError::BadOption {
            what: "level_rel",
            ..
        })
    ));
    let zero = RobustnessOptions {
        iteration_cap: Some(0),
        ..RobustnessOptions::default()
    };
    assert_eq!(
        check(&m, &eq, &mut solver, &newton, &zero),
        Err(RobustnessError::ZeroIterationCap)
    );
    m.set_load(Load::None).unwrap();
    assert_eq!(
        check(&m, &eq, &mut solver, &newton, &RobustnessOptions::default()),
        Err(RobustnessError::NoFill)
    );
}

#[test]
fn capped_solves_settle_on_a_smooth_branch_and_flag_what_does_not() {
    let (m, _, eq) = filled_cylinder();
    let newton = formwork::design::optimize::forward_defaults();
    let run = |cap: Option<usize>| {
        let o = RobustnessOptions {
            iteration_cap: cap,
            ..RobustnessOptions::default()
        };
        check(&m, &eq, &mut Solver::new(&m).unwrap(), &newton, &o).unwrap()
    };
    let full = run(None);
    let most = full
        .cases
        .iter()
        .map(|c| c.newton_iterations)
        .max()
        .unwrap();
    let cap = formwork::design::optimize::SCREEN_ITERATIONS;
    assert!(most < cap && !full.near_fold, "{full:?}");
    // Under the optimizer's cap the smooth responses settle on the same path:
    // the same figures, marked as capped.
    let screened = run(Some(cap));
    assert!(!screened.near_fold && screened.warnings().is_empty());
    for (s, f) in screened.cases.iter().zip(&full.cases) {
        assert_eq!((s.iteration_cap, s.unsettled), (Some(cap), false), "{s:?}");
        assert_eq!(f.iteration_cap, None);
        assert_eq!(
            (&s.response, s.newton_iterations, s.residual_rel),
            (&f.response, f.newton_iterations, f.residual_rel)
        );
    }
    // A cap one iteration short of every case: each counts as a snap, its
    // move unknown rather than zero, and says so.
    let least = full
        .cases
        .iter()
        .map(|c| c.newton_iterations)
        .min()
        .unwrap();
    assert!(least >= 2, "{full:?}");
    let short = run(Some(least - 1));
    assert!(short.near_fold);
    for c in &short.cases {
        assert!(c.unsettled && c.near_fold && !c.converged, "{c:?}");
        assert!(c.response.is_none() && c.error.is_none(), "{c:?}");
        assert_eq!(c.newton_iterations, least - 1);
        assert!(c.residual_rel > newton.tolerance, "{c:?}");
    }
    let warnings = short.warnings();
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    let within = format!("did not settle within {} Newton iteration", least - 1);
    assert!(
        warnings[0].contains("2 % denser plaster")
            && warnings[0].contains(&within)
            && warnings[0].contains("how far it moves was not solved"),
        "{warnings:?}"
    );
}

/// A shallow bowl: a clamped square of 0.2 m sagging 5 mm at its centre, with
/// the cotton's plate bending stiffness frozen at that shape, filled from its
/// convex side (below, normals +z) to 50 mm above its rim. Pressing a shallow
/// shell on its convex side is the classic snap-through: past a critical load
/// the sagging branch loses its stability and the bowl jumps to the inverted,
/// inflated one (centre at +5 mm). Solved with the trust region, which also
/// converges onto the sagging branch's unstable continuation past the
/// critical load (where the line search stalls).
struct Bowl {
    model: Model,
    solver: Solver,
    x0: Vec<nalgebra::Point3<f64>>,
    newton: NewtonParams,
}

impl Bowl {
    fn new() -> Self {
        let g = formwork::mesh::primitives::grid_square(0.2, 16);
        let bump = |t: f64| (std::f64::consts::PI * (t / 0.2 + 0.5)).sin();
        let x0: Vec<_> = (g.positions.iter())
            .map(|p| nalgebra::Point3::new(p.x, p.y, -0.005 * bump(p.x) * bump(p.y)))
            .collect();
        let rest = rest_from_surface_field(&x0, &g.faces, |_| Vector3::x());
        let border = formwork::physics::boundary_vertices(x0.len(), &g.faces);
        let material = Material::cotton();
        let mut model = Model::new(&x0, g.faces.clone(), rest, &material, &border).unwrap();
        let d = formwork::physics::plate_stiffness(&material);
        model.set_bending(&x0, Some(d)).unwrap();
        let solver = Solver::new(&model).unwrap();
        let newton = NewtonParams {
            method: formwork::solve::Method::TrustRegion,
            ..formwork::design::optimize::forward_defaults()
        };
        Self {
            model,
            solver,
            x0,
            newton,
        }
    }

    /// The equilibrium at density `rho` (kg/m³) warm started from `from`;
    /// None unless it converged to a strictly stable state on the sagging
    /// branch: no vertex moved by more than a fifth of the sag (the steps
    /// asked for are small).
    fn solve(&mut self, rho: f64, from: &[nalgebra::Point3<f64>]) -> Option<Equilibrium> {
        self.model
            .set_load(Load::Hydrostatic(Hydrostatic {
                density: rho,
                gravity: STANDARD_GRAVITY,
                up: Vector3::z(),
                fill_level: 0.05,
            }))
            .unwrap();
        let eq = self.solver.solve(&self.model, from, &self.newton).unwrap();
        let moved = (eq.positions.iter().zip(from))
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        (eq.converged && eq.factor.is_some() && moved < 1e-3).then_some(eq)
    }

    /// The robustness check of the stable equilibrium at `rho`, continued from
    /// `from`.
    fn check_at(&mut self, rho: f64, from: &[nalgebra::Point3<f64>]) -> Robustness {
        let eq = self
            .solve(rho, from)
            .expect("stable below the critical load");
        let o = RobustnessOptions::default();
        let r = check(&self.model, &eq, &mut self.solver, &self.newton, &o).unwrap();
        for c in &r.cases {
            eprintln!(
                "rho {rho:.2}: {} moved {:?} mm, linear {:?} mm, stable {:?}, near fold {}",
                c.load,
                c.response.as_ref().map(|m| m.max_move_m * 1e3),
                c.linear_move_m.map(|l| l * 1e3),
                c.response.as_ref().map(|m| m.stable),
                c.near_fold
            );
        }
        r
    }
}

#[test]
fn bowl_near_its_snap_through_is_flagged() {
    let mut bowl = Bowl::new();
    let x0 = bowl.x0.clone();
    // The critical load by bisection on the density, each solve continued
    // from the last stable equilibrium on the sagging branch: 10 kg/m³ holds,
    // 20 snaps.
    let (mut lo, mut hi) = (10.0, 20.0);
    let mut on_branch = bowl.solve(lo, &x0).expect("the bowl holds at 10 kg/m³");
    assert!(
        bowl.solve(hi, &on_branch.positions).is_none(),
        "20 kg/m³ snaps"
    );
    while hi - lo > 1e-3 * lo {
        let mid = 0.5 * (lo + hi);
        match bowl.solve(mid, &on_branch.positions) {
            Some(eq) => (lo, on_branch) = (mid, eq),
            None => hi = mid,
        }
    }
    eprintln!("the sagging bowl loses its stability between {lo:.3} and {hi:.3} kg/m³");
    // 1 % below the critical load, 2 % denser plaster crosses it: the
    // perturbed equilibrium the solver finds is not stable.
    let x = on_branch.positions.clone();
    let near = bowl.check_at(0.99 * lo, &x);
    let (up, down) = (&near.cases[0], &near.cases[1]);
    assert_eq!(up.load, "density+2%");
    assert!(
        up.converged && up.residual_rel <= bowl.newton.tolerance,
        "{up:?}"
    );
    assert!(up.near_fold && near.near_fold, "{up:?}");
    assert!(!up.response.as_ref().unwrap().stable, "{up:?}");
    let warnings = near.warnings();
    assert!(
        warnings.len() == 1
            && warnings[0].contains("2 % denser plaster")
            && warnings[0].contains("not stable"),
        "{warnings:?}"
    );
    // Lighter plaster stays on the stable branch.
    assert!(
        !down.near_fold && down.response.as_ref().unwrap().stable,
        "{down:?}"
    );
    // At half the critical load nothing is near a fold.
    let far = bowl.check_at(0.5 * lo, &x);
    assert!(!far.near_fold && far.warnings().is_empty(), "{far:?}");
}
