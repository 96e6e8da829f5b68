//! Stability-map benchmark: Φ(d) on 10 000 Fibonacci-sphere orientations (paper §6.2),
//! on all rayon threads and, as the baseline measured in the same run, on one thread.
//!
//! `cargo bench -p formwork --bench orientation` — models: the built-in bean (2562
//! vertices, always) and the shared test meshes scaled to 0.5 m when present
//! (`FORMWORK_MESHES`, else `../shared/meshes`). Prints the best of 3 runs per case.

use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::mesh::default_model::bean;
use formwork::mesh::intake::{self, LoadOptions};
use formwork::mesh::TriMesh;
use std::path::PathBuf;
use std::time::Instant;

fn best_of(runs: usize, mesh: &TriMesh, pool: &rayon::ThreadPool) -> f64 {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            let map =
                pool.install(|| StabilityMap::compute(mesh, &MapParams::default()).expect("map"));
            std::hint::black_box(map.peaks());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let mut models: Vec<(String, TriMesh)> = vec![("bean (built-in)".into(), bean())];
    let dir = std::env::var_os("FORMWORK_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/meshes"))
        });
    let opts = LoadOptions {
        size: Some(0.5),
        ..LoadOptions::default()
    };
    for name in [
        "S_round.stl",
        "G_round.stl",
        "H_round.stl",
        "star_round.stl",
        "bunny.off",
        "blobby.off",
        "hand.off",
    ] {
        match intake::load(&dir.join(name), &opts) {
            Ok(l) => models.push((name.into(), l.mesh)),
            Err(e) => eprintln!("SKIP: {name}: {e}"),
        }
    }
    let all = rayon::ThreadPoolBuilder::new().build().expect("pool");
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    println!("stability map, 10 000 orientations, best of 3");
    println!(
        "{:<18} {:>8} {:>12} {:>12} {:>8}",
        "model",
        "vertices",
        format!("{} threads s", all.current_num_threads()),
        "1 thread s",
        "speedup"
    );
    for (name, mesh) in &models {
        let par = best_of(3, mesh, &all);
        let seq = best_of(3, mesh, &one);
        println!(
            "{:<18} {:>8} {:>12.3} {:>12.3} {:>8.2}",
            name,
            mesh.positions.len(),
            par,
            seq,
            seq / par
        );
    }
}
