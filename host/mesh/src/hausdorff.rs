//! Sampled Hausdorff distance between two surfaces, through the BVH.
//!
//! d_H(A, B) = max( sup_{a∈A} d(a, B), sup_{b∈B} d(b, A) ). Each supremum is taken
//! over samples of the surface: every vertex and a barycentric grid on every face
//! fine enough that no sample is more than `spacing` from the next, so the result
//! underestimates the true distance by at most about `spacing`.

use super::{Bvh, TriMesh};
use rayon::prelude::*;

/// Most subdivisions of one face edge when sampling (caps the work on slivers).
pub const MAX_FACE_SAMPLES: usize = 64;

/// Two-sided sampled Hausdorff distance between `a` and `b`, m. The sample spacing is
/// a quarter of the smaller mean edge length of the two.
pub fn hausdorff(a: &TriMesh, b: &TriMesh) -> f64 {
    let spacing = 0.25 * a.mean_edge_length().min(b.mean_edge_length());
    let (ba, bb) = (Bvh::new(a), Bvh::new(b));
    one_sided(a, b, &bb, spacing).max(one_sided(b, a, &ba, spacing))
}

/// sup over samples s of `from` of the distance from s to `to` (whose BVH is
/// `to_bvh`), m; samples at most `spacing` m apart on each face.
pub fn one_sided(from: &TriMesh, to: &TriMesh, to_bvh: &Bvh, spacing: f64) -> f64 {
    let dist = |p: &nalgebra::Point3<f64>| to_bvh.closest_point(to, p).map_or(0.0, |c| c.distance);
    let vertices = from.positions.par_iter().map(dist).reduce(|| 0.0, f64::max);
    let faces = (0..from.faces.len())
        .into_par_iter()
        .map(|f| {
            let [p, q, r] = from.corners(f);
            let longest = (q - p).norm().max((r - q).norm()).max((p - r).norm());
            let k = if spacing > 0.0 {
                ((longest / spacing).ceil() as usize).clamp(2, MAX_FACE_SAMPLES)
            } else {
                2
            };
            let mut worst = 0.0f64;
            for i in 0..=k {
                for j in 0..=k - i {
                    let (u, v) = (i as f64 / k as f64, j as f64 / k as f64);
                    let s = p + (q - p) * u + (r - p) * v;
                    worst = worst.max(dist(&s));
                }
            }
            worst
        })
        .reduce(|| 0.0, f64::max);
    vertices.max(faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{cuboid_subdivided, icosphere};
    use nalgebra::Vector3;

    #[test]
    fn distance_to_a_translated_copy_is_the_offset() {
        let a = cuboid_subdivided(Vector3::new(1.0, 1.0, 1.0), 4);
        let mut b = a.clone();
        b.translate(&Vector3::new(0.0, 0.0, 0.1));
        let d = hausdorff(&a, &b);
        assert!((d - 0.1).abs() < 1e-9, "{d}");
        assert!(hausdorff(&a, &a) < 1e-15);
    }

    #[test]
    fn concentric_spheres_are_their_radius_gap_apart() {
        let (a, b) = (icosphere(1.0, 4), icosphere(1.2, 4));
        let d = hausdorff(&a, &b);
        assert!((d - 0.2).abs() < 0.01, "{d}");
    }
}
