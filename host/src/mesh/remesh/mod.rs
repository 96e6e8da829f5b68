//! Isotropic remeshing to a working resolution, keeping sharp features.
//!
//! The incremental scheme of Botsch & Kobbelt (2004), each iteration:
//! 1. split every edge longer than 4/3·L at its midpoint;
//! 2. collapse every edge shorter than 4/5·L unless that would create an edge longer
//!    than 4/3·L, break the link condition, fold a face or move a feature;
//! 3. flip edges where that brings the valences closer to 6 (4 on the boundary);
//! 4. smooth tangentially (each vertex moves half-way to its neighbours' centroid
//!    within its tangent plane; feature-line vertices along the line; corners stay);
//! 5. project back: free vertices onto the input surface (BVH closest point),
//!    feature-line vertices onto the input's feature lines.
//!
//! A final pass flips edges where that raises the smaller angle of the two faces
//! (on nearly flat pairs only) and smooths once more. Feature edges are input edges
//! whose dihedral angle exceeds `feature_angle_deg`, plus every boundary edge; they
//! are never flipped and only split or collapsed along themselves, so the sharp
//! edges of a CAD part survive and an open mesh keeps its boundary loops.

mod features;
mod work;

use super::error::{MeshError, IN_MEMORY};
use super::hausdorff::hausdorff;
use super::{Bvh, Topology, TriMesh};
use features::Segments;
use nalgebra::Vector3;
use work::{Kind, Work};

/// Default working resolution, vertices.
pub const DEFAULT_VERTICES: usize = 3000;

/// Remeshing parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RemeshOptions {
    /// Target vertex count (used when `target_edge` is `None`; default 3000).
    pub target_vertices: Option<usize>,
    /// Target edge length, m (wins over `target_vertices`).
    pub target_edge: Option<f64>,
    /// Split–collapse–flip–smooth iterations (default 10).
    pub iterations: usize,
    /// Dihedral angle above which an input edge is a sharp feature, degrees (default 40).
    pub feature_angle_deg: f64,
}

impl Default for RemeshOptions {
    fn default() -> Self {
        Self {
            target_vertices: None,
            target_edge: None,
            iterations: 10,
            feature_angle_deg: 40.0,
        }
    }
}

/// A working mesh and how it relates to its input.
#[derive(Clone, Debug)]
pub struct Remeshed {
    /// The remeshed surface, m (closed and manifold when the input was; same genus
    /// and boundary-loop count).
    pub mesh: TriMesh,
    /// Target edge length used, m.
    pub target_edge: f64,
    /// Two-sided sampled Hausdorff distance to the input, m.
    pub hausdorff: f64,
    /// Feature edges detected on the input.
    pub feature_edges: usize,
    /// Feature corners kept fixed.
    pub corners: usize,
}

/// The target edge length L that gives about `n` vertices on a surface of area
/// `area` (m²), m: F ≈ 2V equilateral triangles of area √3/4·L² give
/// L₀ = √(2·area / (√3·n)). Edges settle between 4/5·L and 4/3·L, mostly below L,
/// and feature lines add vertices, so L₀ gives about 20 % too many vertices
/// (measured on the letters, the knot and the mushroom); the factor 1.1 = √1.2
/// corrects for that.
pub fn edge_for_vertices(area: f64, n: usize) -> f64 {
    1.1 * (2.0 * area / (3f64.sqrt() * n as f64)).sqrt()
}

/// Remesh `input` (an oriented manifold, closed or with boundary) isotropically.
pub fn remesh(input: &TriMesh, opts: &RemeshOptions) -> Result<Remeshed, MeshError> {
    let fail = |message: String| MeshError::Remesh {
        file: IN_MEMORY.to_string(),
        message,
    };
    let topo = Topology::new(input)?;
    let target_edge = match (opts.target_edge, opts.target_vertices) {
        (Some(l), _) => {
            if !(l.is_finite() && l > 0.0) {
                return Err(option_error(
                    "--edge",
                    format!("{l} is not a positive length in metres"),
                ));
            }
            l
        }
        (None, n) => {
            let n = n.unwrap_or(DEFAULT_VERTICES);
            if n < 8 {
                return Err(option_error(
                    "--resolution",
                    format!("{n} vertices is too few (at least 8)"),
                ));
            }
            edge_for_vertices(input.area(), n)
        }
    };
    // Bound the work: a target edge below 1/2000 of the diagonal means millions of faces.
    if target_edge < input.diag() / 2000.0 {
        return Err(option_error(
            "--edge",
            format!(
                "{target_edge:.3e} m is too fine for a {:.3} m model (at least diagonal/2000)",
                input.diag()
            ),
        ));
    }
    let feats = features::detect(input, &topo, opts.feature_angle_deg.to_radians());
    let corners = feats.kinds.iter().filter(|&&k| k == Kind::Corner).count();
    let feature_edges = feats.edges.len();
    let bvh = Bvh::new(input);
    let segs = Segments::new(input, &feats.edges, target_edge);
    let mut w = Work::new(
        input.positions.clone(),
        &input.faces,
        feats.kinds,
        feats.edges,
    );

    let (lo, hi) = (0.8 * target_edge, 4.0 / 3.0 * target_edge);
    for it in 0..opts.iterations.max(1) {
        let splits = split_long(&mut w, hi);
        let collapses = collapse_short(&mut w, lo, hi);
        let flips = equalize_valences(&mut w);
        smooth_and_project(&mut w, input, &bvh, &segs, 0.5);
        tracing::debug!(
            it,
            splits,
            collapses,
            flips,
            vertices = w.vertex_count(),
            "remesh iteration"
        );
    }
    for _ in 0..4 {
        improve_angles(&mut w);
        relocate_for_angles(&mut w, input, &bvh, &segs);
        collapse_slivers(&mut w, 1.5 * hi, QUALITY_ANGLE);
    }
    improve_angles(&mut w);
    relocate_for_angles(&mut w, input, &bvh, &segs);

    let (pos, faces, _) = w.compact();
    let mesh = TriMesh::new(pos, faces);
    let out =
        Topology::new(&mesh).map_err(|e| fail(format!("the result is not a manifold: {e}")))?;
    if out.genus() != topo.genus()
        || out.boundary_loops().len() != topo.boundary_loops().len()
        || out.components() != topo.components()
    {
        return Err(fail(format!(
            "topology changed: genus {} → {}, boundary loops {} → {}, components {} → {}",
            topo.genus(),
            out.genus(),
            topo.boundary_loops().len(),
            out.boundary_loops().len(),
            topo.components(),
            out.components()
        )));
    }
    let hausdorff = hausdorff(input, &mesh);
    Ok(Remeshed {
        mesh,
        target_edge,
        hausdorff,
        feature_edges,
        corners,
    })
}

fn option_error(option: &'static str, message: String) -> MeshError {
    MeshError::Option {
        file: IN_MEMORY.to_string(),
        option,
        message,
    }
}

/// Split edges longer than `hi` at their midpoints until none is left (bounded).
fn split_long(w: &mut Work, hi: f64) -> usize {
    let mut total = 0;
    for _ in 0..64 {
        let mut n = 0;
        for (a, b) in w.edges() {
            if w.has_edge(a, b) && w.len(a, b) > hi {
                let m = nalgebra::center(&w.pos[a as usize], &w.pos[b as usize]);
                w.split(a, b, m);
                n += 1;
            }
        }
        total += n;
        if n == 0 {
            break;
        }
    }
    total
}

/// Collapse edges shorter than `lo` where allowed, never creating edges over `hi`.
fn collapse_short(w: &mut Work, lo: f64, hi: f64) -> usize {
    let mut total = 0;
    for _ in 0..16 {
        let mut n = 0;
        for (a, b) in w.edges() {
            if !w.has_edge(a, b) || w.len(a, b) >= lo {
                continue;
            }
            // Remove the less constrained end; if equal, try both directions.
            let (ka, kb) = (w.kind[a as usize], w.kind[b as usize]);
            let order = if ka < kb {
                [(a, b), (b, a)]
            } else if kb < ka {
                [(b, a), (a, b)]
            } else {
                [(a, b), (b, a)]
            };
            for (x, y) in order {
                if w.can_collapse(x, y, hi) {
                    if w.kind[x as usize] == w.kind[y as usize] {
                        // Equal constraints: meet in the middle.
                        let m = nalgebra::center(&w.pos[x as usize], &w.pos[y as usize]);
                        let keep = w.pos[y as usize];
                        w.pos[y as usize] = m;
                        if !w.can_collapse(x, y, hi) {
                            w.pos[y as usize] = keep;
                        }
                    }
                    w.collapse(x, y);
                    n += 1;
                    break;
                }
            }
        }
        total += n;
        if n == 0 {
            break;
        }
    }
    total
}

fn target_valence(w: &Work, v: u32) -> i64 {
    if w.is_boundary_vertex(v) {
        4
    } else {
        6
    }
}

/// Flip interior non-feature edges where the summed valence deviation drops.
fn equalize_valences(w: &mut Work) -> usize {
    let mut n = 0;
    for (a, b) in w.edges() {
        if !w.has_edge(a, b) || w.is_boundary_edge(a, b) {
            continue;
        }
        let Some((c, d)) = w.can_flip(a, b, 0.5) else {
            continue;
        };
        let val = |v: u32| w.neighbors(v).len() as i64;
        let (va, vb, vc, vd) = (val(a), val(b), val(c), val(d));
        let (ta, tb, tc, td) = (
            target_valence(w, a),
            target_valence(w, b),
            target_valence(w, c),
            target_valence(w, d),
        );
        let before = (va - ta).abs() + (vb - tb).abs() + (vc - tc).abs() + (vd - td).abs();
        let after =
            (va - 1 - ta).abs() + (vb - 1 - tb).abs() + (vc + 1 - tc).abs() + (vd + 1 - td).abs();
        if after < before {
            w.flip(a, b, c, d);
            n += 1;
        }
    }
    n
}

/// Smallest angle of triangle (a, b, c), radians.
fn min_angle(w: &Work, t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|v| w.pos[v as usize]);
    super::angle(&a, &b, &c)
        .min(super::angle(&b, &c, &a))
        .min(super::angle(&c, &a, &b))
}

/// Flip edges of nearly flat face pairs where that raises the smaller of the two
/// faces' minimum angles (a local Delaunay improvement).
fn improve_angles(w: &mut Work) -> usize {
    let mut n = 0;
    for _ in 0..4 {
        let mut pass = 0;
        for (a, b) in w.edges() {
            if !w.has_edge(a, b) || w.is_boundary_edge(a, b) {
                continue;
            }
            let Some((c, d)) = w.can_flip(a, b, 0.94) else {
                continue;
            };
            let before = min_angle(w, [a, b, c]).min(min_angle(w, [b, a, d]));
            let after = min_angle(w, [a, d, c]).min(min_angle(w, [b, c, d]));
            if after > before + 1e-9 {
                w.flip(a, b, c, d);
                pass += 1;
            }
        }
        n += pass;
        if pass == 0 {
            break;
        }
    }
    n
}

/// Faces with a smallest angle below this get their shortest edge collapsed in the
/// final passes when that helps, radians (30°).
const QUALITY_ANGLE: f64 = std::f64::consts::PI / 6.0;

/// Collapse the shortest edge of each face whose smallest angle is below `bad`, where
/// that is allowed and raises the smallest angle around the merged vertex.
fn collapse_slivers(w: &mut Work, hi: f64, bad: f64) -> usize {
    let mut n = 0;
    for f in 0..w.faces.len() {
        if !w.alive[f] || min_angle(w, w.faces[f]) >= bad {
            continue;
        }
        let t = w.faces[f];
        let (x, y) = (0..3)
            .map(|i| (t[i], t[(i + 1) % 3]))
            .min_by(|p, q| w.len(p.0, p.1).total_cmp(&w.len(q.0, q.1)))
            .unwrap_or((t[0], t[1]));
        for (a, b) in [(x, y), (y, x)] {
            if !w.can_collapse(a, b, hi) {
                continue;
            }
            let before = ring_min_angle(w, a).min(ring_min_angle(w, b));
            let old = w.pos[a as usize];
            w.pos[a as usize] = w.pos[b as usize];
            let after = w.vf[a as usize]
                .iter()
                .chain(&w.vf[b as usize])
                .map(|&g| w.faces[g as usize])
                .filter(|g| !(g.contains(&a) && g.contains(&b)))
                .map(|g| min_angle(w, g))
                .fold(std::f64::consts::PI, f64::min);
            w.pos[a as usize] = old;
            if after > before {
                w.collapse(a, b);
                n += 1;
                break;
            }
        }
    }
    n
}

/// Smallest angle over the faces around v, radians.
fn ring_min_angle(w: &Work, v: u32) -> f64 {
    w.vf[v as usize]
        .iter()
        .map(|&f| min_angle(w, w.faces[f as usize]))
        .fold(std::f64::consts::PI, f64::min)
}

/// Move each non-corner vertex to its relaxed, projected position only where that
/// raises the smallest angle of its faces without turning any face by more than
/// 30°: a quality-driven variant of the smoothing step for the final passes.
fn relocate_for_angles(w: &mut Work, input: &TriMesh, bvh: &Bvh, segs: &Segments) {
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
fn relaxed(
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
fn smooth_and_project(w: &mut Work, input: &TriMesh, bvh: &Bvh, segs: &Segments, lambda: f64) {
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

#[cfg(test)]
mod tests;
