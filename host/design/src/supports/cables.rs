//! Cable supports (paper §7.0.3): tension-only loops around the necks of the target.
//!
//! Candidates: the height function along each principal axis of the target
//! (the paper's Reeb graph of the height function, independent of the hanging
//! orientation; three axes so that a neck is found whichever way the model
//! lies) is cut at `cable_levels` evenly spaced levels; the loops are tracked
//! from level to level into arcs, and an arc's local minima of loop length are
//! the necks (Kwok et al.'s "stretched rope" rings). Each neck is snapped to a
//! closed mesh-edge loop, since a cable is sewn along the fabric.
//!
//! Score on the unsupported shape — mean positive stretch along the loop,
//!
//!   s(C) = Σ_{e∈C} (|ē| − |ê|)⁺ / |C|,
//!
//! with ē the deformed and ê the target edge and |C| the target loop length:
//! a cable restores stiffness where the fabric stretched. The cable's rest
//! length starts at |C|.

use nalgebra::{Point3, SymmetricEigen, Vector3};

use super::cast::Cast;
use super::levelset::{level_loops, necks, snap_to_edges, track_arcs};
use super::options::{Cord, SupportOptions};
use formwork_mesh::TriMesh;
use formwork_physics::Cable;

/// A candidate loop of mesh vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopCandidate {
    /// The loop (the last vertex joins the first).
    pub vertices: Vec<usize>,
    /// Its length on the target, m.
    pub target_length_m: f64,
    /// The height direction it was found along.
    pub axis: Vector3<f64>,
}

/// Length of the closed vertex loop `vs` at positions `x`, m.
pub fn loop_length(vs: &[usize], x: &[Point3<f64>]) -> f64 {
    let n = vs.len();
    (0..n).map(|i| (x[vs[(i + 1) % n]] - x[vs[i]]).norm()).sum()
}

/// The principal axes of the target's vertices (eigenvectors of their covariance).
pub fn principal_axes(mesh: &TriMesh) -> [Vector3<f64>; 3] {
    let n = mesh.positions.len().max(1) as f64;
    let c = mesh
        .positions
        .iter()
        .map(|p| p.coords)
        .sum::<Vector3<f64>>()
        / n;
    let cov = mesh
        .positions
        .iter()
        .map(|p| (p.coords - c) * (p.coords - c).transpose())
        .sum::<nalgebra::Matrix3<f64>>()
        / n;
    let e = SymmetricEigen::new(cov);
    [0, 1, 2].map(|k| e.eigenvectors.column(k).into_owned())
}

/// Neck loops of the target along its principal axes, snapped to edge loops,
/// without duplicates (two loops sharing half their vertices count as one).
pub fn neck_candidates(target: &TriMesh, opts: &SupportOptions) -> Vec<LoopCandidate> {
    let mut out: Vec<LoopCandidate> = Vec::new();
    for axis in principal_axes(target) {
        let h: Vec<f64> = target
            .positions
            .iter()
            .map(|p| p.coords.dot(&axis))
            .collect();
        let lo = h.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let n = opts.cable_levels;
        let levels: Vec<f64> = (0..n)
            .map(|k| lo + (hi - lo) * (k as f64 + 0.5) / n as f64)
            .collect();
        let loops = levels.iter().map(|&c| level_loops(target, &h, c)).collect();
        for arc in track_arcs(loops) {
            for l in necks(&arc, opts.cable_neck_depth) {
                let level = l
                    .edges
                    .iter()
                    .map(|&(a, b)| 0.5 * (h[a] + h[b]))
                    .sum::<f64>()
                    / l.edges.len() as f64;
                let level = levels
                    .iter()
                    .copied()
                    .min_by(|a, b| (a - level).abs().total_cmp(&(b - level).abs()))
                    .unwrap_or(level);
                let vertices = snap_to_edges(l, &h, level);
                if vertices.len() < 3 || out.iter().any(|c| overlaps(&c.vertices, &vertices)) {
                    continue;
                }
                out.push(LoopCandidate {
                    target_length_m: loop_length(&vertices, &target.positions),
                    vertices,
                    axis,
                });
            }
        }
    }
    out
}

fn overlaps(a: &[usize], b: &[usize]) -> bool {
    let shared = b.iter().filter(|v| a.contains(v)).count();
    2 * shared >= a.len().min(b.len())
}

/// Mean positive stretch s(C) of a loop at deformed positions `x` (dimensionless).
pub fn stretch_score(c: &LoopCandidate, target: &[Point3<f64>], x: &[Point3<f64>]) -> f64 {
    let vs = &c.vertices;
    let n = vs.len();
    let positive: f64 = (0..n)
        .map(|i| {
            let (a, b) = (vs[i], vs[(i + 1) % n]);
            ((x[b] - x[a]).norm() - (target[b] - target[a]).norm()).max(0.0)
        })
        .sum();
    positive / c.target_length_m
}

/// Candidates ranked by score on `x`, best first, those under the threshold dropped.
pub fn ranked_cables(
    cast: &Cast,
    candidates: &[LoopCandidate],
    x: &[Point3<f64>],
    opts: &SupportOptions,
) -> Vec<(f64, LoopCandidate)> {
    let mut out: Vec<(f64, LoopCandidate)> = candidates
        .iter()
        .filter(|c| c.vertices.iter().any(|&v| !cast.model.fixed[v]))
        .map(|c| (stretch_score(c, &cast.target.positions, x), c.clone()))
        .filter(|(s, _)| *s >= opts.cable_min_stretch)
        .collect();
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    out
}

/// The physics cable of a candidate, at its target length.
pub fn cable_of(c: &LoopCandidate, cord: &Cord) -> Cable {
    Cable {
        vertices: c.vertices.clone(),
        rest_length_m: c.target_length_m,
        ea_n: cord.ea_n(),
    }
}
