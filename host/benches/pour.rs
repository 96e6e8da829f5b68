//! The pour check of written designs ([`formwork::design::pour`]) under
//! several settings in the same run, on the same settled design: CPU seconds
//! (and their ratio to the first setting's), Newton iterations per level, and
//! where each pour ends (departure from the prediction, deviation from the
//! target). A setting `STEPS:BUDGET` pours in STEPS levels with BUDGET
//! Newton iterations per waypoint, or with `full` its waypoints solved as the
//! full level (load continuation, the whole Newton budget, the relative
//! criterion against their own load); the default settings are `4:full` and
//! plan's default, `4:60` (tension field) or `4:150` (`stvk`).
//!
//! `cargo bench -p formwork --bench pour -- [stvk] [STEPS:BUDGET...] DIR...`
//! with DIRs written by `formwork plan MODEL --out DIR` (default options, or
//! `--membrane stvk` with `stvk`; design.json and predicted.obj are read).
//! Without DIRs it first
//! plans S, bunny, hand and H_round of ../shared/meshes at 0.5 m without
//! supports into a temporary folder (several minutes). Prints `SKIP` when the
//! meshes are missing.

mod support;

use std::path::PathBuf;

use formwork::design::pour::{pour, Pour, PourOptions};
use formwork::mesh::intake::Units;
use formwork::physics::MembraneModel;
use formwork::plan::PlanOptions;
use formwork::solve::Solver;
use support::{plan_models, process_cpu_seconds, settled_plan};

fn describe(p: &Pour) -> String {
    let levels: Vec<String> = p
        .levels
        .iter()
        .map(|l| {
            if l.converged {
                l.newton_iterations.to_string()
            } else {
                format!("{}!@{:.1e}", l.newton_iterations, l.residual_rel)
            }
        })
        .collect();
    let end = p
        .poured
        .as_ref()
        .map_or("did not converge".to_string(), |e| {
            format!(
                "departure max {:.2} mm, mean {:.2} mm; deviation max {:.3} %, mean {:.3} %",
                e.max_departure_m * 1e3,
                e.mean_departure_m * 1e3,
                100.0 * e.deviation.max_rel_diag,
                100.0 * e.deviation.mean_rel_diag
            )
        });
    format!("iterations [{}] ({end})", levels.join(" "))
}

fn main() {
    let mut args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    // plan's default law, or the paper's.
    let membrane = if args.first().is_some_and(|a| a == "stvk") {
        args.remove(0);
        MembraneModel::StVK
    } else {
        MembraneModel::TensionField
    };
    let (settings, args): (Vec<String>, Vec<String>) =
        args.into_iter().partition(|a| setting(a).is_some());
    let settings: Vec<(usize, Option<usize>)> = if settings.is_empty() {
        vec![
            (4, None),
            (4, PourOptions::for_law(membrane).waypoint_iterations),
        ]
    } else {
        settings.iter().filter_map(|a| setting(a)).collect()
    };
    let args: Vec<PathBuf> = args.into_iter().map(PathBuf::from).collect();
    let scratch = tempfile::tempdir().unwrap();
    let dirs = if args.is_empty() {
        match plan_models(
            scratch.path(),
            &[
                ("S.stl", Units::Mm),
                ("bunny.off", Units::M),
                ("hand.off", Units::M),
                ("H_round.stl", Units::Mm),
            ],
            &PlanOptions {
                supports: None,
                membrane,
                ..PlanOptions::default()
            },
        ) {
            Some(d) => d,
            None => return,
        }
    } else {
        args
    };
    let name = |&(steps, budget): &(usize, Option<usize>)| {
        format!(
            "{steps}:{}",
            budget.map_or("full".to_string(), |b| b.to_string())
        )
    };
    println!(
        "{}: settings {} (levels:waypoint budget); CPU s (ratio to the first); N!@r = not converged in N, relative residual r",
        membrane.name(),
        settings.iter().map(name).collect::<Vec<_>>().join(" ")
    );
    for dir in dirs {
        let (design, settled, options) = settled_plan(&dir, membrane);
        let target = design.mesh.to_trimesh();
        let run = |&(steps, waypoint_iterations): &(usize, Option<usize>)| {
            let mut solver = Solver::new(&settled.model).unwrap();
            let c0 = process_cpu_seconds();
            let p = pour(
                &settled.model,
                &settled.equilibrium.positions,
                &target.positions,
                &target,
                &mut solver,
                &options.newton,
                &PourOptions {
                    steps,
                    waypoint_iterations,
                    ..PourOptions::for_law(membrane)
                },
            )
            .unwrap();
            (process_cpu_seconds() - c0, p)
        };
        println!("{}:", dir.display());
        let mut first = None;
        for s in &settings {
            let (seconds, p) = run(s);
            let base = *first.get_or_insert(seconds);
            println!(
                "  {:>8}: {seconds:6.2} s ({:.2}) {}",
                name(s),
                seconds / base,
                describe(&p)
            );
        }
    }
}

/// A setting `STEPS:BUDGET` (module doc): the levels and the waypoint budget
/// (None: `full`).
fn setting(arg: &str) -> Option<(usize, Option<usize>)> {
    let (steps, budget) = arg.split_once(':')?;
    let budget = match budget {
        "full" => None,
        b => Some(b.parse().ok()?),
    };
    Some((steps.parse().ok()?, budget))
}
