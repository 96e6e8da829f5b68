//! Mesh kernel speed: BVH closest-point queries against brute force, and the remesher
//! on a coarse model and on a dense scan-sized sphere, against one adjacency + BVH
//! build of the same input (the baseline measured in the same run).
//!
//! Run: `cargo bench -p formwork --bench mesh`.

use formwork::mesh::default_model::bean;
use formwork::mesh::primitives::icosphere;
use formwork::mesh::{bvh::closest_on_triangle, remesh, Bvh, RemeshOptions, Topology, TriMesh};
use nalgebra::Point3;
use std::hint::black_box;
use std::time::Instant;

/// Deterministic query points in the cube [−1.5, 1.5]³ (xorshift).
fn queries(n: usize) -> Vec<Point3<f64>> {
    let mut s = 0x2545f4914f6cdd1du64;
    let mut r = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.5
    };
    (0..n).map(|_| Point3::new(r(), r(), r())).collect()
}

fn brute(mesh: &TriMesh, p: &Point3<f64>) -> f64 {
    (0..mesh.faces.len())
        .map(|f| {
            let [a, b, c] = mesh.corners(f);
            (closest_on_triangle(p, &a, &b, &c).0 - p).norm_squared()
        })
        .fold(f64::INFINITY, f64::min)
}

fn seconds<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t = Instant::now();
    let out = f();
    (t.elapsed().as_secs_f64(), out)
}

fn main() {
    let sphere = icosphere(1.0, 5);
    let (build, bvh) = seconds(|| Bvh::new(&sphere));
    let q = queries(200_000);
    let (t_bvh, _) = seconds(|| {
        for p in &q {
            black_box(bvh.closest_point(&sphere, p));
        }
    });
    let few = &q[..200];
    let (t_brute, _) = seconds(|| {
        for p in few {
            black_box(brute(&sphere, p));
        }
    });
    let per_bvh = t_bvh / q.len() as f64;
    let per_brute = t_brute / few.len() as f64;
    println!(
        "closest point, {} faces: BVH build {:.2} ms, {:.2} µs/query; brute force {:.1} µs/query; speed-up {:.0}×",
        sphere.faces.len(),
        build * 1e3,
        per_bvh * 1e6,
        per_brute * 1e6,
        per_brute / per_bvh
    );

    for (name, mesh) in [
        ("bean (2562 v)", bean()),
        ("dense sphere (163842 v)", icosphere(0.2, 7)),
    ] {
        let (baseline, _) = seconds(|| {
            black_box(Topology::new(&mesh).map(|_| ()).ok());
            black_box(Bvh::new(&mesh));
        });
        let (t, r) = seconds(|| remesh(&mesh, &RemeshOptions::default()));
        match r {
            Ok(r) => println!(
                "remesh {name} → {} v: {:.2} s = {:.1}× one adjacency + BVH build ({:.1} ms)",
                r.mesh.positions.len(),
                t,
                t / baseline,
                baseline * 1e3
            ),
            Err(e) => println!("remesh {name}: failed: {e}"),
        }
    }
}
