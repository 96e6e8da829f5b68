//! Re-cutting the working mesh along smooth region boundaries, so that a seam is a
//! smooth curve on the surface before any panel is flattened.
//!
//! A segmentation labels faces, so its boundaries follow mesh edges: a boundary
//! that crosses the mesh diagonally is a staircase with teeth about an edge long.
//! Moving vertices to straighten it would move the surface (the target of every
//! deviation); here the surface stays and the triangles are cut instead.
//!
//! * Smooth indicators. For every region r, the indicator χᵣ of its faces is
//!   smoothed by one implicit heat step on the surface,
//!   (M + t·K)·uᵣ = bᵣ, with K the P1 stiffness matrix (the cotangent Laplacian:
//!   K_kl = Σ_T A_T ∇φₖ·∇φ_l), M the lumped mass (a third of every incident
//!   triangle's area per vertex) and bᵣ(v) = Σ_{T ∋ v, T ∈ r} A_T/3 the load of χᵣ.
//!   The kernel of (1 + t·Δ)⁻¹ has length ℓ = √t (`smoothing_edges` mean edges):
//!   a tooth of wavelength λ along a boundary is damped by 1/(1 + t·(2π/λ)²),
//!   while a boundary of geodesic curvature κ moves by about t·κ (the implicit
//!   step is one step of threshold dynamics, a curvature flow), so ℓ of about an
//!   edge removes the staircase and leaves regions much larger than ℓ in place.
//! * Labels. Every vertex takes the region of its largest uᵣ among the regions
//!   of its faces (a region that does not reach a vertex starts no island
//!   there). The new boundary is where two such functions are equal: on an edge
//!   (v, w) with regions A at v and B at w, d = u_A − u_B is linear along the
//!   edge, d(v) ≥ 0 ≥ d(w) where both regions reach both ends, and the boundary
//!   crosses at s = d(v) / (d(v) − d(w)) of the way from v (midway where the
//!   signs do not bracket a zero). A vertex no neighbour shares a region with
//!   takes its neighbours' region of the largest u (it would be an island). A crossing
//!   within `snap` of an end is moved onto that vertex, which keeps the pieces'
//!   aspect ratio below about (1 − snap)/snap times the triangle's own. A
//!   vertex can be pinned: every crossing on its edges moves onto it (the caller
//!   pins the corners of pieces too small to flatten without a flip).
//! * Cutting. Inside a triangle every u is linear, so the boundary is straight
//!   between two crossings; the triangle's outline — corners and crossings — is a
//!   cycle of segments, each in the region of the vertex at its end of the edge,
//!   and the region changes at two points (a chord: both sides are convex
//!   polygons, triangulated with the diagonal of the smaller aspect ratio) or
//!   three (a junction: the point where the three functions are equal, kept at
//!   least a tenth of the way in from every side, joined to the three
//!   crossings). Every new vertex lies on an edge or in a triangle of the old
//!   mesh and every piece in its triangle's plane, so the surface — every point
//!   of it — is the same, and a crossing is one vertex for both triangles of its
//!   edge, so the cut mesh is conforming.
//!
//! The old vertices keep their indices; crossings and junctions follow them.

use super::metrics::aspect_ratio;
use super::spd::{SpdError, SpdSolver};
use formwork_mesh::{Topology, TriMesh};
use nalgebra::{Point3, Vector3};
use std::collections::{BTreeSet, HashMap};

/// Tunables of [`recut`].
#[derive(Clone, Debug)]
pub struct RecutParams {
    /// Smoothing length ℓ = √t of the heat step, in mean edge lengths (default 1).
    pub smoothing_edges: f64,
    /// A crossing closer than this fraction of its edge to an end moves onto that
    /// end (default 0.1).
    pub snap: f64,
}

impl Default for RecutParams {
    fn default() -> Self {
        Self {
            smoothing_edges: 1.0,
            snap: 0.1,
        }
    }
}

/// A labelled mesh cut along smooth region boundaries.
#[derive(Clone, Debug)]
pub struct Recut {
    /// The cut mesh: the old vertices first, in their order, then the new ones, m.
    pub mesh: TriMesh,
    /// Region of every face of `mesh`, numbered 0..`count` without gaps.
    pub labels: Vec<usize>,
    /// Number of regions (a region no vertex chose is dropped).
    pub count: usize,
    /// The face of the old mesh every face of `mesh` lies in.
    pub parent: Vec<usize>,
    /// The old label of every region.
    pub region_of: Vec<usize>,
}

/// The smoothed indicators u[v][r] (module doc).
fn smoothed_indicators(
    mesh: &TriMesh,
    labels: &[usize],
    count: usize,
    params: &RecutParams,
) -> Result<Vec<Vec<f64>>, SpdError> {
    let n = mesh.positions.len();
    let ell = params.smoothing_edges * mesh.mean_edge_length();
    let t = ell * ell;
    let mut entries = Vec::with_capacity(9 * mesh.faces.len() + n);
    let mut mass = vec![0.0; n];
    let mut load = vec![vec![0.0; n]; count];
    for (f, face) in mesh.faces.iter().enumerate() {
        let p = mesh.corners(f);
        let cross = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let twice = cross.norm();
        if twice <= 0.0 {
            continue;
        }
        let area = 0.5 * twice;
        // ∇φₖ = (N × eₖ)/(2A), eₖ the edge opposite corner k, counter-clockwise.
        let normal = cross / twice;
        let grad: Vec<Vector3<f64>> = (0..3)
            .map(|k| normal.cross(&(p[(k + 2) % 3] - p[(k + 1) % 3])) / twice)
            .collect();
        for k in 0..3 {
            mass[face[k]] += area / 3.0;
            load[labels[f]][face[k]] += area / 3.0;
            for l in 0..3 {
                entries.push((face[k], face[l], t * area * grad[k].dot(&grad[l])));
            }
        }
    }
    for (v, &m) in mass.iter().enumerate() {
        // An isolated vertex keeps a unit diagonal (its u is then 0).
        entries.push((v, v, if m > 0.0 { m } else { 1.0 }));
    }
    let solver = SpdSolver::new(n, &entries)?;
    let mut u = vec![vec![0.0; count]; n];
    for (r, b) in load.iter().enumerate() {
        for (v, x) in solver.solve(b)?.into_iter().enumerate() {
            u[v][r] = x;
        }
    }
    Ok(u)
}

/// Where an edge (lower index first) is cut.
#[derive(Clone, Copy, Debug)]
enum Crossing {
    /// At a new vertex.
    Inside(usize),
    /// On the lower end: the whole edge belongs to the upper end's region.
    AtLow,
    /// On the upper end: the whole edge belongs to the lower end's region.
    AtHigh,
}

/// A corner or crossing on a triangle's outline and the region of the segment
/// that starts there.
#[derive(Clone, Copy)]
struct Stop {
    vertex: usize,
    region: usize,
}

/// The triangles of the convex polygon `poly` (counter-clockwise, possibly with
/// collinear points): a fan from the apex whose worst triangle has the smallest
/// aspect ratio, measured in the plane of `normal`.
fn triangulate(
    poly: &[usize],
    positions: &[Point3<f64>],
    normal: &Vector3<f64>,
) -> Vec<[usize; 3]> {
    let m = poly.len();
    if m == 3 {
        return vec![[poly[0], poly[1], poly[2]]];
    }
    // Plane coordinates for the aspect ratio.
    let e1 = (positions[poly[1]] - positions[poly[0]]).normalize();
    let e2 = normal.cross(&e1);
    let flat = |v: usize| {
        let d = positions[v] - positions[poly[0]];
        [d.dot(&e1), d.dot(&e2)]
    };
    let fan = |apex: usize| -> Vec<[usize; 3]> {
        (1..m - 1)
            .map(|k| [poly[apex], poly[(apex + k) % m], poly[(apex + k + 1) % m]])
            .collect()
    };
    let worst = |tris: &[[usize; 3]]| {
        tris.iter()
            .map(|t| aspect_ratio(flat(t[0]), flat(t[1]), flat(t[2])))
            .fold(0.0, f64::max)
    };
    (0..m)
        .map(fan)
        .min_by(|a, b| worst(a).total_cmp(&worst(b)))
        .unwrap_or_default()
}

/// The junction of regions `r` (three of them) in triangle `corners` with the
/// smoothed indicators `u` at its corners: the point where the three are equal
/// (barycentric λ with λ·(u_A − u_B) = λ·(u_B − u_C) = 0, Σλ = 1), each λ kept at
/// least 0.1 so the pieces around it keep an aspect ratio.
fn junction(p: [Point3<f64>; 3], u: [[f64; 3]; 3]) -> Point3<f64> {
    // Rows: λ·(u_A − u_B) = 0, λ·(u_B − u_C) = 0, Σλ = 1; u[k][j] is region j at corner k.
    let m = nalgebra::Matrix3::from_fn(|row, k| match row {
        0 => u[k][0] - u[k][1],
        1 => u[k][1] - u[k][2],
        _ => 1.0,
    });
    let lambda = m
        .lu()
        .solve(&Vector3::new(0.0, 0.0, 1.0))
        .filter(|l| l.iter().all(|x| x.is_finite()))
        .unwrap_or(Vector3::repeat(1.0 / 3.0));
    let clamped = lambda.map(|x| x.max(0.1));
    let l = clamped / clamped.sum();
    Point3::from(p[0].coords * l[0] + p[1].coords * l[1] + p[2].coords * l[2])
}

/// Vertices and faces a [`recut`] leaves as they are.
#[derive(Clone, Debug, Default)]
pub struct Held {
    /// Every crossing on an edge of one of these vertices moves onto it, so the
    /// boundary passes through it (where a piece cut off beside it would be too
    /// small to flatten).
    pub vertices: BTreeSet<usize>,
    /// These faces keep their label and are not cut (no crossing on their
    /// edges): a region that fails a hard rule once cut keeps its first outline.
    pub faces: BTreeSet<usize>,
}

/// `region` with every vertex whose region no neighbour shares moved to the
/// neighbours' region of the largest u there (such a vertex would be an
/// island: the tip of a tooth the smoothing cut off), repeated until none is.
fn without_lone_vertices(topo: &Topology, u: &[Vec<f64>], mut region: Vec<usize>) -> Vec<usize> {
    loop {
        let mut changed = false;
        for v in 0..region.len() {
            let around = topo.vertex_neighbors(v);
            if around.is_empty() || around.iter().any(|&w| region[w] == region[v]) {
                continue;
            }
            if let Some(r) = around
                .iter()
                .map(|&w| region[w])
                .max_by(|&a, &b| u[v][a].total_cmp(&u[v][b]).then(b.cmp(&a)))
            {
                region[v] = r;
                changed = true;
            }
        }
        if !changed {
            return region;
        }
    }
}

/// Cuts `mesh` (with face `labels` in 0..`count` and topology `topo`) along the
/// smooth boundaries of its regions (module doc), leaving what `held` holds.
pub fn recut(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    count: usize,
    params: &RecutParams,
    held: &Held,
) -> Result<Recut, SpdError> {
    let pinned = &held.vertices;
    let u = smoothed_indicators(mesh, labels, count, params)?;
    // The region of the largest u among those of the faces around v: a region
    // that does not reach v cannot start an island there.
    let vertex_region: Vec<usize> = (0..mesh.positions.len())
        .map(|v| {
            topo.vertex_faces(v)
                .iter()
                .map(|&f| labels[f])
                .max_by(|&a, &b| u[v][a].total_cmp(&u[v][b]).then(b.cmp(&a)))
                .unwrap_or(0)
        })
        .collect();
    let vertex_region = without_lone_vertices(topo, &u, vertex_region);
    let mut positions = mesh.positions.clone();
    let mut crossings: HashMap<(usize, usize), Crossing> = HashMap::new();
    for face in &mesh.faces {
        for k in 0..3 {
            let (a, b) = (face[k], face[(k + 1) % 3]);
            let (lo, hi) = (a.min(b), a.max(b));
            let (ra, rb) = (vertex_region[lo], vertex_region[hi]);
            if ra == rb || crossings.contains_key(&(lo, hi)) {
                continue;
            }
            let d = |v: usize| u[v][ra] - u[v][rb];
            let (dl, dh) = (d(lo), d(hi));
            let s = if dl - dh > 0.0 {
                (dl / (dl - dh)).clamp(0.0, 1.0)
            } else {
                0.5
            };
            let touches_held = topo
                .vertex_faces(lo)
                .iter()
                .any(|&f| held.faces.contains(&f) && mesh.faces[f].contains(&hi));
            let c = if touches_held {
                if s < 0.5 {
                    Crossing::AtLow
                } else {
                    Crossing::AtHigh
                }
            } else if pinned.contains(&lo) || (s < params.snap && !pinned.contains(&hi)) {
                Crossing::AtLow
            } else if pinned.contains(&hi) || s > 1.0 - params.snap {
                Crossing::AtHigh
            } else {
                positions.push(mesh.positions[lo] + (mesh.positions[hi] - mesh.positions[lo]) * s);
                Crossing::Inside(positions.len() - 1)
            };
            crossings.insert((lo, hi), c);
        }
    }
    let mut faces = Vec::with_capacity(mesh.faces.len());
    let mut face_labels = Vec::with_capacity(mesh.faces.len());
    let mut parent = Vec::with_capacity(mesh.faces.len());
    for (f, face) in mesh.faces.iter().enumerate() {
        if held.faces.contains(&f) {
            faces.push(*face);
            face_labels.push(labels[f]);
            parent.push(f);
            continue;
        }
        // The outline as stops: each corner, then the crossing on the edge after it.
        let mut stops: Vec<Stop> = Vec::with_capacity(6);
        for k in 0..3 {
            let (a, b) = (face[k], face[(k + 1) % 3]);
            let (ra, rb) = (vertex_region[a], vertex_region[b]);
            let key = (a.min(b), a.max(b));
            match crossings.get(&key) {
                None => stops.push(Stop {
                    vertex: a,
                    region: ra,
                }),
                Some(Crossing::Inside(x)) => {
                    stops.push(Stop {
                        vertex: a,
                        region: ra,
                    });
                    stops.push(Stop {
                        vertex: *x,
                        region: rb,
                    });
                }
                Some(c) => {
                    // Snapped onto one end: the whole edge is the other end's.
                    let on_a = matches!(
                        (c, a < b),
                        (Crossing::AtLow, true) | (Crossing::AtHigh, false)
                    );
                    stops.push(Stop {
                        vertex: a,
                        region: if on_a { rb } else { ra },
                    });
                }
            }
        }
        let m = stops.len();
        let changes: Vec<usize> = (0..m)
            .filter(|&i| stops[i].region != stops[(i + m - 1) % m].region)
            .collect();
        let normal = mesh.face_normal(f);
        let chain = |from: usize, to: usize| -> Vec<usize> {
            let mut c = vec![stops[from].vertex];
            let mut i = from;
            while i != to {
                i = (i + 1) % m;
                c.push(stops[i].vertex);
            }
            c
        };
        let mut pieces: Vec<([usize; 3], usize)> = Vec::new();
        match changes.len() {
            0 => {
                let poly: Vec<usize> = stops.iter().map(|s| s.vertex).collect();
                for t in triangulate(&poly, &positions, &normal) {
                    pieces.push((t, stops[0].region));
                }
            }
            2 => {
                for (i, j) in [(changes[0], changes[1]), (changes[1], changes[0])] {
                    let poly = chain(i, j);
                    if poly.len() >= 3 {
                        for t in triangulate(&poly, &positions, &normal) {
                            pieces.push((t, stops[i].region));
                        }
                    }
                }
            }
            _ => {
                let regions = [0, 1, 2].map(|c| stops[changes[c]].region);
                let corner_u = |k: usize| regions.map(|r| u[face[k]][r]);
                positions.push(junction(
                    mesh.corners(f),
                    [corner_u(0), corner_u(1), corner_u(2)],
                ));
                let centre = positions.len() - 1;
                for c in 0..3 {
                    let (i, k) = (changes[c], changes[(c + 1) % 3]);
                    for w in chain(i, k).windows(2) {
                        pieces.push(([centre, w[0], w[1]], stops[i].region));
                    }
                }
            }
        }
        for (t, region) in pieces {
            faces.push(t);
            face_labels.push(region);
            parent.push(f);
        }
    }
    // Regions no vertex chose have no faces: renumber without gaps.
    let mut used = vec![usize::MAX; count];
    let mut region_of = Vec::new();
    for l in face_labels.iter_mut() {
        if used[*l] == usize::MAX {
            used[*l] = region_of.len();
            region_of.push(*l);
        }
        *l = used[*l];
    }
    Ok(Recut {
        mesh: TriMesh::new(positions, faces),
        labels: face_labels,
        count: region_of.len(),
        parent,
        region_of,
    })
}

/// Per-vertex `values` of `old` carried onto `cut`, a mesh of the same surface
/// with `old`'s vertices first (as [`recut`] makes it): an old vertex keeps its
/// value, a new one takes the linear interpolation on the old triangle it lies
/// on (its closest point).
pub fn carry_values(old: &TriMesh, cut: &TriMesh, values: &[f64]) -> Vec<f64> {
    let n = values.len().min(cut.positions.len());
    let mut out = values[..n].to_vec();
    if cut.positions.len() > n {
        let bvh = formwork_mesh::Bvh::new(old);
        out.extend(cut.positions[n..].iter().map(|p| {
            bvh.closest_point(old, p).map_or(0.0, |c| {
                let face = old.faces[c.face];
                (0..3).map(|k| c.bary[k] * values[face[k]]).sum()
            })
        }));
    }
    out
}

#[cfg(test)]
mod tests;
