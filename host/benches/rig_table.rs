//! The rig plan's table of string tensions through the pour
//! ([`formwork::export::plan::tension_by_fill`]) with its partial fill levels
//! held to several relative residuals in the same run, on the same settled
//! design: CPU seconds, their ratio to the first setting's and to one cold
//! full-fill forward solve of the same model measured in the same run (from the
//! target shape, as the optimizer's first solve starts: a machine-independent
//! unit), and the largest relative difference of any tension from the first
//! setting's (also in units of the rig monitor's alarm band around it,
//! max(ALARM_FRACTION·T, ALARM_FLOOR_N)) and from the table the plan wrote
//! into DIR/plan.json.
//!
//! `cargo bench -p formwork --bench rig_table -- [TOLERANCE...] DIR...` with
//! DIRs written by `formwork plan MODEL --out DIR` (default options: supports
//! placed, tension field; design.json and predicted.obj are read; a design
//! without strings has no table). The default settings are 1e-6 (the Newton
//! tolerance) and plan's [`PlanParams::level_tolerance`]. Without DIRs it
//! first plans S and bunny of ../shared/meshes at 0.5 m into a temporary
//! folder (several minutes). Prints `SKIP` when the meshes are missing.

mod support;

use std::path::PathBuf;

use formwork::export::plan::{tension_by_fill, PlanParams};
use formwork::mesh::intake::Units;
use formwork::physics::MembraneModel;
use formwork::plan::PlanOptions;
use formwork::rig::monitor::{ALARM_FLOOR_N, ALARM_FRACTION};
use formwork::solve::Solver;
use support::{cold_solve_seconds, plan_models, process_cpu_seconds, settled_plan};

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let (settings, args): (Vec<String>, Vec<String>) = args
        .into_iter()
        .partition(|a| a.parse::<f64>().is_ok_and(|t| t > 0.0));
    let settings: Vec<f64> = if settings.is_empty() {
        vec![1e-6, PlanParams::default().level_tolerance]
    } else {
        settings.iter().map(|a| a.parse().unwrap()).collect()
    };
    let scratch = tempfile::tempdir().unwrap();
    let dirs = if args.is_empty() {
        match plan_models(
            scratch.path(),
            &[("S.stl", Units::Mm), ("bunny.off", Units::M)],
            &PlanOptions::default(),
        ) {
            Some(d) => d,
            None => return,
        }
    } else {
        args.into_iter().map(PathBuf::from).collect()
    };
    println!(
        "level tolerances {settings:?}; CPU s (ratio to the first); largest tension difference from the first's"
    );
    for dir in dirs {
        let (design, settled, options) = settled_plan(&dir, MembraneModel::TensionField);
        // Read as plain JSON, so that a plan of an older schema compares too.
        let plan: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
        let written: Vec<Vec<Option<f64>>> = plan["strings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                s["tension_by_fill_n"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(serde_json::Value::as_f64)
                    .collect()
            })
            .collect();
        let cold_seconds = cold_solve_seconds(&design, &settled, &options);
        println!(
            "{}: {} strings; one cold forward solve {cold_seconds:.2} CPU s",
            dir.display(),
            settled.model.strings.len()
        );
        let mut first: Option<(f64, Vec<[Option<f64>; 10]>)> = None;
        for &level_tolerance in &settings {
            let mut solver = Solver::new(&settled.model).unwrap();
            let params = PlanParams {
                level_tolerance,
                ..PlanParams::default()
            };
            let c0 = process_cpu_seconds();
            let table = tension_by_fill(
                &settled.model,
                &settled.equilibrium.positions,
                &mut solver,
                &options.newton,
                &params,
            )
            .unwrap();
            let seconds = process_cpu_seconds() - c0;
            let (base, reference) = first.get_or_insert_with(|| (seconds, table.clone()));
            let differs = table
                .iter()
                .flatten()
                .zip(reference.iter().flatten())
                .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).abs() / b.as_ref()?.abs()))
                .fold(0.0, f64::max);
            let from_plan = table
                .iter()
                .zip(&written)
                .flat_map(|(a, b)| a.iter().zip(b))
                .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).abs() / b.as_ref()?.abs()))
                .fold(0.0, f64::max);
            // In units of the rig monitor's alarm band around the first setting's.
            let of_band = table
                .iter()
                .flatten()
                .zip(reference.iter().flatten())
                .filter_map(|(a, b)| {
                    let (a, b) = (a.as_ref()?, b.as_ref()?);
                    Some((a - b).abs() / (ALARM_FRACTION * b.abs()).max(ALARM_FLOOR_N))
                })
                .fold(0.0, f64::max);
            let missing = table.iter().flatten().filter(|t| t.is_none()).count();
            println!(
                "  {level_tolerance:>8.0e}: {seconds:7.2} s ({:.2}; {:.1} cold solves) tensions within {:.3} % of the first's ({:.4} of the alarm band), {:.3} % of plan.json's ({missing} not computed)",
                seconds / *base,
                seconds / cold_seconds,
                100.0 * differs,
                of_band,
                100.0 * from_plan
            );
        }
    }
}
