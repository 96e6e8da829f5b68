//! Statics benchmark: the tension-only balance of a target at about 3000 vertices
//! ([`formwork::physics::statics`]), against the stability map of the same mesh
//! (10 000 orientations) as the baseline measured in the same run.
//!
//! `cargo bench -p formwork --bench statics` — models: the built-in bean scaled to
//! 0.5 m and remeshed to 3000 vertices, and the 2562-vertex icosphere of radius
//! 0.25 m; hung along +z, no fill head. Prints one run per case.

use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::design::statics::hang_statics;
use formwork::mesh::default_model::bean;
use formwork::mesh::primitives::icosphere;
use formwork::mesh::{remesh, RemeshOptions, TriMesh};
use formwork::physics::StaticsParams;
use nalgebra::{Unit, Vector3};
use std::time::Instant;

fn main() {
    let mut b = bean();
    let (lo, hi) = b.bbox();
    b.scale(0.5 / (hi - lo).max());
    let b = remesh(
        &b,
        &RemeshOptions {
            target_vertices: Some(3000),
            ..RemeshOptions::default()
        },
    )
    .expect("remesh")
    .mesh;
    let models: Vec<(&str, TriMesh)> =
        vec![("bean 0.5 m", b), ("icosphere r 0.25", icosphere(0.25, 4))];
    let up = Unit::new_normalize(Vector3::z());
    println!(
        "{:<18} {:>8} {:>10} {:>6} {:>10} {:>8}",
        "model", "vertices", "statics s", "iters", "map s", "ratio"
    );
    for (name, mesh) in &models {
        let t = Instant::now();
        let s =
            hang_statics(mesh, &up, 0.02, 1800.0, 0.0, &StaticsParams::default()).expect("statics");
        let statics_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let map = StabilityMap::compute(mesh, &MapParams::default()).expect("map");
        std::hint::black_box(map.peaks());
        let map_s = t.elapsed().as_secs_f64();
        println!(
            "{:<18} {:>8} {:>10.2} {:>6} {:>10.2} {:>8.2}",
            name,
            mesh.positions.len(),
            statics_s,
            s.solver.iterations,
            map_s,
            statics_s / map_s
        );
    }
}
