//! String supports (paper §7.0.2): where a vertical cord from the frame helps most.
//!
//! Heuristic error of vertex i on the unsupported (or less supported) shape:
//!
//!   eᵢ = hᵢ · max(0, (x̂ᵢ − x̄ᵢ)·d)²,
//!
//! with hᵢ = (x̂ᵢ − x̂_low)·d its target height above the lowest target point (m)
//! and (x̂ᵢ − x̄ᵢ)·d its sag along d (m; the corresponding vertex x̂ᵢ, not the
//! closest point, since a string holds a material point and a sag along a wall
//! is invisible to the closest point). Only sag counts: a string can only pull up.
//! The paper scales by h because a string corrects the sag at and below its
//! attachment, so higher attachments correct more.
//!
//! Candidates are the vertices whose vertical line up to the frame is clear of
//! the model (the paper's external-strings restriction), that are not
//! suspended, lie at least `string_min_length`·D below the frame and keep
//! `string_min_spacing`·D from existing attachments. The anchor is the
//! attachment's target point lifted to the frame plane (the highest target
//! point along d); the unloaded length starts at the target distance, the
//! design variable the re-optimization adjusts.

use nalgebra::{Point3, Vector3};

use super::cast::Cast;
use super::options::{Cord, SupportOptions};
use formwork_mesh::Bvh;
use formwork_physics::StringSupport;

/// Vertices that may take a string, given attachments already `taken`.
pub fn string_candidates(
    cast: &Cast,
    bvh: &Bvh,
    taken: &[usize],
    opts: &SupportOptions,
) -> Vec<usize> {
    let d = cast.up.into_inner();
    let diag = cast.diagonal();
    let top = cast.frame_height();
    let normals = cast.target.vertex_normals();
    let lift = 1e-3 * diag;
    let spacing = opts.string_min_spacing * diag;
    let x = &cast.target.positions;
    (0..x.len())
        .filter(|&i| !cast.model.fixed[i])
        .filter(|&i| top - x[i].coords.dot(&d) >= opts.string_min_length * diag)
        .filter(|&i| taken.iter().all(|&j| (x[i] - x[j]).norm() >= spacing))
        .filter(|&i| {
            // Start just outside the surface and above it: the cord leaves an
            // upward or sideways facing point freely, a downward facing one not.
            let a = x[i] + (d + normals[i]) * lift;
            let b = anchor_of(&x[i], &d, top + lift);
            !bvh.intersects_segment(&cast.target, &a, &Point3::from(b))
        })
        .collect()
}

fn anchor_of(p: &Point3<f64>, d: &Vector3<f64>, height: f64) -> Vector3<f64> {
    p.coords + d * (height - p.coords.dot(d))
}

/// The heuristic error eᵢ (m³) of every vertex at deformed positions `x`.
pub fn heuristic_errors(cast: &Cast, x: &[Point3<f64>]) -> Vec<f64> {
    let d = cast.up.into_inner();
    let t = &cast.target.positions;
    let low = t
        .iter()
        .map(|p| p.coords.dot(&d))
        .fold(f64::INFINITY, f64::min);
    t.iter()
        .zip(x)
        .map(|(ti, xi)| {
            let sag = (ti - xi).dot(&d).max(0.0);
            (ti.coords.dot(&d) - low) * sag * sag
        })
        .collect()
}

/// The candidate with the largest heuristic error, if it is positive.
pub fn best_attachment(errors: &[f64], candidates: &[usize]) -> Option<usize> {
    candidates
        .iter()
        .copied()
        .filter(|&i| errors[i] > 0.0)
        .max_by(|&a, &b| errors[a].total_cmp(&errors[b]).then(b.cmp(&a)))
}

/// A string from the frame straight above target vertex `v`, at its target length.
pub fn string_at(cast: &Cast, v: usize, cord: &Cord) -> StringSupport {
    let d = cast.up.into_inner();
    let p = cast.target.positions[v];
    let anchor = anchor_of(&p, &d, cast.frame_height());
    StringSupport {
        anchor,
        attachment: vec![(v, 1.0)],
        rest_length_m: (anchor - p.coords).norm(),
        ea_n: cord.ea_n(),
    }
}
