//! Does fabric bending (physics::bending) remove the nearby equilibria of a
//! compressed StVK membrane? For S_round (mm) and bunny of ../shared/meshes
//! scaled to 0.5 m (default working mesh, 8 panels, orientation at the map's
//! peak, no supports), the panels are optimized once (one start, plan's
//! budgets) with bending off and once with the cotton plate stiffness; each
//! optimized design is then solved with bending off and on, from two warm
//! starts — the target and the optimizer's own equilibrium — and after a
//! random panel perturbation of total norm 1e-4 m (from the optimizer's
//! equilibrium). Prints CPU seconds, the objective of each solve, the largest
//! vertex distance between the two warm starts' equilibria and the largest
//! vertex move the perturbation causes.
//!
//! `cargo bench -p formwork --bench bending_branches [-- --mesh S_round.stl]
//! [--stiffness D]` (D in N·m instead of the material's plate stiffness).
//! Times are the process's CPU seconds (the machine may be shared). Prints
//! `SKIP` when the meshes are missing.

mod support;

use formwork::design::optimize::evaluate::Evaluator;
use formwork::design::optimize::search::search;
use formwork::design::optimize::{OptimizeOptions, Problem};
use formwork::design::sampling::SamplingParams;
use formwork::mesh::intake::Units;
use formwork::physics::BendingStiffness;
use nalgebra::Point3;
use support::{meshes, plan_design, process_cpu_seconds};

fn largest_distance(a: &[Point3<f64>], b: &[Point3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

fn name(b: BendingStiffness) -> &'static str {
    if b == BendingStiffness::Off {
        "off"
    } else {
        "on"
    }
}

fn run(file: &str, units: Units, on: BendingStiffness) {
    let base = OptimizeOptions {
        max_iterations: 20,
        max_forward_solves: 40,
        target_max_rel: Some(0.015),
        ..OptimizeOptions::compensated()
    };
    let (design, map) = plan_design(&meshes().join(file), units);
    let sampling = SamplingParams {
        max_runs: 1,
        ..SamplingParams::default()
    };
    let settings = [BendingStiffness::Off, on];
    for optimized_with in settings {
        let mut options = base.clone();
        options.physical.bending = optimized_with;
        let c = process_cpu_seconds();
        let found = search(&design, &map, &sampling, &options).unwrap();
        let best = &found.best;
        println!(
            "{file}: optimized with bending {}: {:.1} CPU s, objective {:.4e}, max {:.3} %, mean {:.3} %, {} iterations, {} solves",
            name(optimized_with),
            process_cpu_seconds() - c,
            best.final_objective,
            100.0 * best.deviation.max_rel_diag,
            100.0 * best.deviation.mean_rel_diag,
            best.iterations,
            best.forward_solves,
        );
        for solved_with in settings {
            let mut physical = options.physical.clone();
            physical.bending = solved_with;
            let problem = Problem::new(&best.design, physical, options.weights);
            let params = problem.params_of(&best.design, best.params.up);
            let mut ev = Evaluator::new(&problem, options.newton.clone());
            let c = process_cpu_seconds();
            let from_target = ev.point(&params, None, None);
            let from_own = ev.point(&params, Some(&best.predicted), None);
            let seconds = process_cpu_seconds() - c;
            let (Ok(a), Ok(b)) = (from_target, from_own) else {
                println!(
                    "  solved with bending {}: a solve failed",
                    name(solved_with)
                );
                continue;
            };
            let mut rng = 0x2545_F491_4F6C_DD1Du64;
            let mut unit = || {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let mut moved = params.clone();
            let dirs: Vec<_> = moved
                .panel
                .iter()
                .map(|_| nalgebra::Vector2::new(unit(), unit()))
                .collect();
            let norm = dirs.iter().map(|d| d.norm_squared()).sum::<f64>().sqrt();
            for (x, d) in moved.panel.iter_mut().zip(&dirs) {
                *x += d * (1e-4 / norm);
            }
            let jump = ev
                .point(&moved, Some(&best.predicted), None)
                .map(|p| largest_distance(&p.equilibrium.positions, &b.equilibrium.positions));
            println!(
                "  solved with bending {}: objective from target {:.5e}, from own equilibrium {:.5e}, equilibria {:.3e} m apart; perturbation 1e-4 m moves a vertex {}; 2 solves {:.1} CPU s",
                name(solved_with),
                a.eval.value,
                b.eval.value,
                largest_distance(&a.equilibrium.positions, &b.equilibrium.positions),
                jump.map_or_else(|e| format!("(failed: {e})"), |d| format!("{d:.3e} m")),
                seconds,
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let only = args
        .iter()
        .position(|a| a == "--mesh")
        .map(|i| args[i + 1].clone());
    // `--stiffness D` (N·m) replaces the material's plate stiffness.
    let on = args
        .iter()
        .position(|a| a == "--stiffness")
        .map_or(BendingStiffness::Material, |i| {
            BendingStiffness::parse(&args[i + 1]).unwrap()
        });
    let dir = meshes();
    if !dir.join("S_round.stl").exists() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "bending_branches bench: no meshes at {}",
            dir.display()
        );
        eprintln!(
            "SKIP: bending_branches bench: no meshes at {}",
            dir.display()
        );
        return;
    }
    println!("bending branches, release build; times are process CPU seconds");
    for (file, units) in [("S_round.stl", Units::Mm), ("bunny.off", Units::M)] {
        if only.as_ref().is_none_or(|o| o == file) {
            run(file, units, on);
        }
    }
}
