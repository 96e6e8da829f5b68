//! Whole plans, stage by stage, in units of one cold forward solve.
//!
//! `cargo bench -p formwork --bench plan [-- NAME…]` runs `formwork plan --json` on
//! the default bean with supports (`bean`), on S_round and on hand of
//! ../shared/meshes at 0.5 m without supports (`S_round`, `hand`), or on the NAMEs
//! given, and prints each plan's wall and CPU seconds per stage (from its `--json`
//! and the child's CPU time) together with the plan's cost in units of one cold
//! forward solve of its own written design, measured in the same run: the full-fill
//! solve from the target shape, as the optimizer's first solve starts. That ratio
//! does not depend on the machine or its load the way seconds do. Prints `SKIP`
//! for a mesh that is missing.

mod support;

use std::process::Command;
use std::time::Instant;

use formwork::physics::MembraneModel;
use support::{children_cpu_seconds, cold_solve_seconds, meshes, settled_plan};

/// A plan of the bench: its name, the model (None: the built-in bean) and extra flags.
const PLANS: [(&str, Option<&str>, &[&str]); 3] = [
    ("bean", None, &[]),
    (
        "S_round",
        Some("S_round.stl"),
        &["--size", "0.5", "--no-supports"],
    ),
    (
        "hand",
        Some("hand.off"),
        &["--size", "0.5", "--no-supports"],
    ),
];

fn main() {
    let names: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let scratch = tempfile::tempdir().unwrap();
    for &(name, file, extra) in &PLANS {
        if !names.is_empty() && !names.iter().any(|n| n == name) {
            continue;
        }
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_formwork"));
        cmd.arg("plan");
        if let Some(file) = file {
            let mesh = meshes().join(file);
            if !mesh.exists() {
                println!("SKIP {name}: {} is missing", mesh.display());
                continue;
            }
            cmd.arg(mesh);
        }
        let dir = scratch.path().join(name);
        cmd.args(extra).arg("--json").arg("--out").arg(&dir);
        let (c0, t0) = (children_cpu_seconds(), Instant::now());
        let out = cmd.output().unwrap();
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), children_cpu_seconds() - c0);
        assert!(out.status.success(), "plan {name}: {:?}", out.status);
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

        let (design, settled, options) = settled_plan(&dir, MembraneModel::TensionField);
        let t1 = Instant::now();
        let unit = cold_solve_seconds(&design, &settled, &options);
        let unit_wall = t1.elapsed().as_secs_f64();
        println!(
            "{name}: {} vertices, {} panels; wall {wall:.1} s, CPU {cpu:.1} s; one cold forward solve {unit:.3} CPU s, {unit_wall:.3} s wall: the plan costs {:.0} of them in CPU, {:.0} in wall time",
            report["vertices"],
            report["panels"],
            cpu / unit,
            wall / unit_wall
        );
        if let Some(stages) = report["seconds"].as_object() {
            for (stage, seconds) in stages {
                let s = seconds.as_f64().unwrap_or(f64::NAN);
                println!(
                    "  {stage:>14}: {s:8.2} s wall  {:8.0} cold solves",
                    s / unit_wall
                );
            }
        }
    }
}
