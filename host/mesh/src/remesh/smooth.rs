//! Tangential relaxation and projection back onto the input (steps 4–5 of
//! [`super`]), and its quality-driven variant for the final passes.

use super::features::Segments;
use super::passes::ring_min_angle;
use super::work::{Kind, Work};
use crate::{Bvh, TriMesh};
use nalgebra::Vector3;

/// Move each non-corner vertex to its relaxed, projected position only where that
/// raises the smallest angle of its faces without turning any face by more than
/// 30°: a quality-driven variant of the smoothing step for the final passes.
pub(super) fn relocate_for_angles(w: &mut Work, input: &TriMesh, bvh: &Bvh, segs: &Segments) {
    for lambda in [1.0, 0.5, 0.25] {
        for v in 0..w.pos.len() as u32 {
            let vi = v as usize;
            if w.vf[vi].is_empty() || w.kind[vi] == Kind::Corner {
                continue;
            }
            let Some(target) = relaxed(w, v, input, bvh, segs, lambda) else {
                continue;
            };
            let old = w.pos[vi];
            let before = ring_min_angle(w, v);
            let normals: Vec<Vector3<f64>> = w.vf[vi].iter().map(|&f| w.face_cross(f)).collect();
            w.pos[vi] = target;
            let turned = w.vf[vi].iter().zip(&normals).any(|(&f, n)| {
                let m = w.face_cross(f);
                m.dot(n) < 0.866 * m.norm() * n.norm()
            });
            if turned || ring_min_angle(w, v) <= before {
                w.pos[vi] = old;
            }
        }
    }
}

/// The position tangential relaxation by `lambda` gives vertex v, projected back
/// onto the input (surface or feature line); `None` for a corner.
pub(super) fn relaxed(
    w: &Work,
    v: u32,
    input: &TriMesh,
    bvh: &Bvh,
    segs: &Segments,
    lambda: f64,
) -> Option<nalgebra::Point3<f64>> {
    let vi = v as usize;
    let p = w.pos[vi];
    match w.kind[vi] {
        Kind::Corner => None,
        Kind::Line => {
            let fnb = w.feature_neighbors(v);
            if fnb.len() != 2 {
                return None;
            }
            let (u, x) = (w.pos[fnb[0] as usize], w.pos[fnb[1] as usize]);
            let t = (x - u).try_normalize(0.0)?;
            let c = nalgebra::center(&u, &x);
            Some(segs.closest(&(p + t * (t.dot(&(c - p)) * lambda))))
        }
        Kind::Free => {
            // Area-weighted centroid of the surrounding faces' centroids.
            let mut n = Vector3::zeros();
            let mut c = Vector3::zeros();
            let mut area = 0.0;
            for &f in &w.vf[vi] {
                let cross = w.face_cross(f);
                let a = cross.norm();
                let t = w.faces[f as usize];
                c += a
                    * (w.pos[t[0] as usize].coords
                        + w.pos[t[1] as usize].coords
                        + w.pos[t[2] as usize].coords)
                    / 3.0;
                area += a;
                n += cross;
            }
            if area <= 0.0 {
                return None;
            }
            let c = c / area;
            let n = n.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
            let d = c - p.coords;
            let moved = p + (d - n * n.dot(&d)) * lambda;
            Some(bvh.closest_point(input, &moved).map_or(moved, |c| c.point))
        }
    }
}

/// Tangential relaxation by `lambda` ∈ (0, 1], then projection onto the input.
pub(super) fn smooth_and_project(
    w: &mut Work,
    input: &TriMesh,
    bvh: &Bvh,
    segs: &Segments,
    lambda: f64,
) {
    let next: Vec<_> = (0..w.pos.len() as u32)
        .map(|v| {
            if w.vf[v as usize].is_empty() {
                return w.pos[v as usize];
            }
            relaxed(w, v, input, bvh, segs, lambda).unwrap_or(w.pos[v as usize])
        })
        .collect();
    w.pos = next;
}
