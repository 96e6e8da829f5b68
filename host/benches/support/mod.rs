//! Helpers shared by the bench binaries: the process's CPU time, the test
//! meshes' folder, plan's first stages and the orientation they start from,
//! and the predicted shape a plan wrote.

use std::path::{Path, PathBuf};

use nalgebra::Point3;

/// User + system CPU seconds of this process so far (from /proc/self/stat).
pub fn process_cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesized command name; utime and stime are 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(f64::NAN))
        .collect();
    (f[11] + f[12]) / 100.0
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

/// `FORMWORK_MESHES`, else `<workspace>/../shared/meshes`.
pub fn meshes() -> PathBuf {
    std::env::var_os("FORMWORK_MESHES").map_or_else(
        || PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/meshes")),
        PathBuf::from,
    )
}

/// `formwork plan`'s first stages on the mesh at `path` in `units`: scaled to
/// 0.5 m, the default working mesh, 8 panels, and the stability map of the sewn
/// panels with suspension band `epsilon_rel`.
#[allow(dead_code)]
pub fn plan_design(
    path: &std::path::Path,
    units: formwork::mesh::intake::Units,
    epsilon_rel: f64,
) -> (
    formwork::model::Design,
    formwork::design::stability_map::StabilityMap,
) {
    use formwork::design::stability_map::{MapParams, StabilityMap};
    use formwork::mesh::intake::{self, LoadOptions};
    use formwork::mesh::{remesh, RemeshOptions};
    use formwork::panels::{make_panels, vsa::Target, PanelParams};
    let loaded = intake::load(
        path,
        &LoadOptions {
            units,
            size: Some(0.5),
            open_top: false,
        },
    )
    .unwrap();
    let working = remesh(&loaded.mesh, &RemeshOptions::default())
        .unwrap()
        .mesh;
    let mut pp = PanelParams::default();
    pp.vsa.target = Target::Count(8);
    let (design, _) = make_panels(&working, &pp).unwrap();
    let map = StabilityMap::compute(
        &design.mesh.to_trimesh(),
        &MapParams {
            epsilon_rel,
            ..MapParams::default()
        },
    )
    .unwrap();
    (design, map)
}

/// The map's highest peak of Φ̂ as an up vector (the orientation plan's first
/// start hangs from).
#[allow(dead_code)]
pub fn peak_up(
    map: &formwork::design::stability_map::StabilityMap,
) -> nalgebra::Unit<nalgebra::Vector3<f64>> {
    let phi_hat = map.phi_hat();
    let peak = map
        .peaks()
        .into_iter()
        .max_by(|&a, &b| phi_hat[a].total_cmp(&phi_hat[b]))
        .unwrap();
    nalgebra::Unit::new_normalize(map.sphere().directions()[peak])
}
