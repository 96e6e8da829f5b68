//! Helpers shared by the bench binaries: the process's CPU time, the test
//! meshes' folder, whole plans and plan's first stages through the library
//! ([`formwork::plan`]), the orientation they start from, and the predicted
//! shape a plan wrote.

use std::path::{Path, PathBuf};

use formwork::design::optimize::settle::{settle, Settled};
use formwork::design::optimize::OptimizeOptions;
use formwork::design::stability_map::StabilityMap;
use formwork::mesh::intake::{self, LoadOptions, Loaded, Units};
use formwork::model::Design;
use formwork::physics::MembraneModel;
use formwork::plan::{plan, start, PlanOptions, Quiet};
use nalgebra::{Point3, Unit, Vector3};

/// The numeric fields of /proc/self/stat after the parenthesized command name
/// (field 3 of proc(5) first).
fn stat_fields() -> Vec<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    rest.split_whitespace()
        .map(|x| x.parse().unwrap_or(f64::NAN))
        .collect()
}

/// User + system CPU seconds of this process so far (utime and stime, fields 14
/// and 15 of /proc/self/stat, in clock ticks of 1/100 s).
#[allow(dead_code)]
pub fn process_cpu_seconds() -> f64 {
    let f = stat_fields();
    (f[11] + f[12]) / 100.0
}

/// User + system CPU seconds of this process's children that it has waited for
/// (cutime and cstime, fields 16 and 17).
#[allow(dead_code)]
pub fn children_cpu_seconds() -> f64 {
    let f = stat_fields();
    (f[13] + f[14]) / 100.0
}

/// The vertices of the predicted.obj in the plan output `dir`, m.
#[allow(dead_code)]
pub fn predicted(dir: &Path) -> Vec<Point3<f64>> {
    std::fs::read_to_string(dir.join("predicted.obj"))
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f64> = l.split_whitespace().map(|c| c.parse().unwrap()).collect();
            Point3::new(c[0], c[1], c[2])
        })
        .collect()
}

/// Plans each of `models` (file in ../shared/meshes, its units) scaled to
/// 0.5 m with `options` through [`formwork::plan::plan`], writes its outputs
/// into ROOT/MESH and returns the output folders; None (after a `SKIP`) when a
/// mesh is missing.
#[allow(dead_code)]
pub fn plan_models(
    root: &Path,
    models: &[(&str, Units)],
    options: &PlanOptions,
) -> Option<Vec<PathBuf>> {
    let mut dirs = Vec::new();
    for &(file, units) in models {
        let mesh = meshes().join(file);
        if !mesh.exists() {
            eprintln!("SKIP: {} is missing", mesh.display());
            return None;
        }
        let dir = root.join(file);
        let options = PlanOptions {
            source_units: units,
            ..options.clone()
        };
        let outcome = plan(&load_scaled(&mesh, units), &options, &Quiet)
            .unwrap_or_else(|e| panic!("plan {file}: {e}"));
        outcome
            .write(&dir, &Quiet)
            .unwrap_or_else(|e| panic!("plan {file}: {e}"));
        dirs.push(dir);
    }
    Some(dirs)
}

/// The design a plan wrote into `dir` (design.json), settled under `membrane`
/// from its predicted shape, and the options it was settled with.
#[allow(dead_code)]
pub fn settled_plan(dir: &Path, membrane: MembraneModel) -> (Design, Settled, OptimizeOptions) {
    let design = Design::load(&dir.join("design.json")).unwrap();
    let up = design
        .orientation
        .as_ref()
        .expect("plan writes the orientation")
        .up;
    let up = Unit::new_normalize(Vector3::from(up));
    let mut options = OptimizeOptions::compensated();
    options.physical.membrane = membrane;
    let settled = settle(&design, up, &predicted(dir), &options).unwrap();
    (design, settled, options)
}

/// Seconds of one cold full-fill forward solve of `settled`'s model from the
/// target shape of `design` (as the optimizer's first solve starts), with
/// `options`' Newton parameters: the unit the benches express plan costs in.
#[allow(dead_code)]
pub fn cold_solve_seconds(design: &Design, settled: &Settled, options: &OptimizeOptions) -> f64 {
    let target: Vec<Point3<f64>> = design
        .mesh
        .positions
        .iter()
        .map(|&p| Point3::from(p))
        .collect();
    let mut solver = formwork::solve::Solver::new(&settled.model).unwrap();
    let c0 = process_cpu_seconds();
    let cold = solver
        .solve(&settled.model, &target, &options.newton)
        .unwrap();
    let seconds = process_cpu_seconds() - c0;
    assert!(
        cold.converged,
        "cold solve residual {:.2e}",
        cold.residual_rel
    );
    seconds
}

/// `FORMWORK_MESHES`, else `<workspace>/../shared/meshes`.
pub fn meshes() -> PathBuf {
    std::env::var_os("FORMWORK_MESHES").map_or_else(
        || PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/meshes")),
        PathBuf::from,
    )
}

/// The mesh at `path` in `units`, scaled so its longest side is 0.5 m.
fn load_scaled(path: &Path, units: Units) -> Loaded {
    intake::load(
        path,
        &LoadOptions {
            units,
            size: Some(0.5),
            open_top: false,
        },
    )
    .unwrap()
}

/// `formwork plan`'s first stages ([`formwork::plan::start`], default options)
/// on the mesh at `path` in `units` scaled to 0.5 m: the naive design in 8
/// panels and the stability map of its sewn target.
#[allow(dead_code)]
pub fn plan_design(path: &Path, units: Units) -> (Design, StabilityMap) {
    let s = start(&load_scaled(path, units), &PlanOptions::default(), &Quiet).unwrap();
    (s.design, s.map)
}

/// The map's highest peak of Φ̂ as an up vector (the orientation plan's first
/// start hangs from).
#[allow(dead_code)]
pub fn peak_up(map: &StabilityMap) -> Unit<Vector3<f64>> {
    let phi_hat = map.phi_hat();
    let peak = map
        .peaks()
        .into_iter()
        .max_by(|&a, &b| phi_hat[a].total_cmp(&phi_hat[b]))
        .unwrap();
    Unit::new_normalize(map.sphere().directions()[peak])
}
