//! Smoothing of region boundaries, which become seams that someone sews: first the
//! labels (no single-triangle teeth), then the seam vertices themselves slide along
//! the surface so a seam follows a smooth curve instead of a staircase of triangle
//! edges.
//!
//! Sliding is a discrete curve-shortening flow restricted to the surface: a vertex v
//! inside a seam (exactly two regions around it, two seam edges) moves a fraction λ
//! toward the midpoint of its two seam neighbours, then is projected onto the
//! original triangles around v, so the surface itself does not move. Vertices on a
//! sharp crease (dihedral above 30°) stay put: a seam on a crease is already where it
//! belongs, and moving across one would cut the crease. A move is refused if it would
//! tilt an incident triangle by more than 45° or shrink it below a quarter of its area.

use formwork_mesh::bvh::closest_on_triangle;
use formwork_mesh::{Topology, TriMesh};
use nalgebra::Point3;

/// Tunables of the smoothing.
#[derive(Clone, Debug)]
pub struct SmoothParams {
    /// Passes of label clean-up (default 8).
    pub label_passes: usize,
    /// Sliding iterations (default 12).
    pub slide_iterations: usize,
    /// Fraction of the way to the neighbours' midpoint per iteration (default 0.5).
    pub slide_step: f64,
    /// Cut the mesh along smooth region boundaries ([`super::recut`]) instead of
    /// sliding seam vertices; None slides (default).
    pub recut: Option<super::recut::RecutParams>,
}

impl Default for SmoothParams {
    fn default() -> Self {
        Self {
            label_passes: 8,
            slide_iterations: 12,
            slide_step: 0.5,
            recut: None,
        }
    }
}

/// Moves faces with two or three neighbours in one other region into that region,
/// never emptying a region. Returns the number of faces moved.
pub fn smooth_labels(topo: &Topology, labels: &mut [usize], count: usize, passes: usize) -> usize {
    let mut size = vec![0usize; count];
    for &l in labels.iter() {
        size[l] += 1;
    }
    let mut moved = 0;
    for _ in 0..passes {
        let mut changed = false;
        for f in 0..labels.len() {
            let n: Vec<usize> = (0..3)
                .filter_map(|i| topo.face_neighbor(f, i))
                .map(|g| labels[g])
                .collect();
            let own = labels[f];
            let other = n
                .iter()
                .copied()
                .find(|&m| m != own && n.iter().filter(|&&x| x == m).count() >= 2);
            if let Some(m) = other {
                if size[own] > 1 {
                    size[own] -= 1;
                    size[m] += 1;
                    labels[f] = m;
                    changed = true;
                    moved += 1;
                }
            }
        }
        if !changed {
            break;
        }
    }
    moved
}

/// The two seam neighbours of `v` if it lies inside a seam between exactly two
/// regions away from creases and open boundaries.
fn seam_neighbours(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    v: usize,
) -> Option<[usize; 2]> {
    if topo.is_boundary_vertex(v) {
        return None;
    }
    let fan = topo.vertex_faces(v);
    let mut regions: Vec<usize> = fan.iter().map(|&f| labels[f]).collect();
    regions.sort_unstable();
    regions.dedup();
    if regions.len() != 2 {
        return None;
    }
    let crease = 30f64.to_radians().cos();
    let mut ends = Vec::with_capacity(2);
    for &f in fan {
        let face = mesh.faces[f];
        for i in 0..3 {
            if face[i] != v {
                continue;
            }
            // The half-edge leaving v in f; its twin face lies across the edge.
            let g = topo.face_neighbor(f, i)?;
            if mesh.face_normal(f).dot(&mesh.face_normal(g)) < crease {
                return None;
            }
            if labels[g] != labels[f] {
                ends.push(face[(i + 1) % 3]);
            }
        }
    }
    (ends.len() == 2).then(|| [ends[0], ends[1]])
}

/// True when moving `v` to `p` keeps every incident triangle within 45° of its
/// original normal and at least a quarter of its original area.
fn move_is_valid(
    mesh: &TriMesh,
    original: &TriMesh,
    topo: &Topology,
    v: usize,
    p: &Point3<f64>,
) -> bool {
    topo.vertex_faces(v).iter().all(|&f| {
        let c = mesh.faces[f].map(|k| if k == v { *p } else { mesh.positions[k] });
        let cross = (c[1] - c[0]).cross(&(c[2] - c[0]));
        let old = original.face_cross(f);
        cross.dot(&old) > 0.0
            && cross.norm() >= 0.25 * old.norm()
            && cross.dot(&old) >= 45f64.to_radians().cos() * cross.norm() * old.norm()
    })
}

/// Slides the seam vertices of `mesh` along its surface (see the module doc) and
/// returns the smoothed mesh; faces and labels are unchanged.
pub fn straighten_seams(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    params: &SmoothParams,
) -> TriMesh {
    let seam: Vec<(usize, [usize; 2])> = (0..mesh.positions.len())
        .filter_map(|v| seam_neighbours(mesh, topo, labels, v).map(|n| (v, n)))
        .collect();
    let mut out = mesh.clone();
    for _ in 0..params.slide_iterations {
        let mut next = out.positions.clone();
        for &(v, [a, b]) in &seam {
            let p = out.positions[v];
            let mid = Point3::from((out.positions[a].coords + out.positions[b].coords) * 0.5);
            let target = p + (mid - p) * params.slide_step;
            let projected = topo
                .vertex_faces(v)
                .iter()
                .map(|&f| {
                    let [x, y, z] = mesh.corners(f);
                    closest_on_triangle(&target, &x, &y, &z).0
                })
                .min_by(|x, y| {
                    (x - target)
                        .norm_squared()
                        .total_cmp(&(y - target).norm_squared())
                })
                .unwrap_or(p);
            if move_is_valid(&out, mesh, topo, v, &projected) {
                next[v] = projected;
            }
        }
        out.positions = next;
    }
    out
}

/// Mean absolute turning angle (rad) of the seam polylines at their interior vertices,
/// measured in the tangent plane: 0 for straight seams, about 1 for a staircase.
pub fn mean_seam_turning(mesh: &TriMesh, topo: &Topology, labels: &[usize]) -> f64 {
    let normals = mesh.vertex_normals();
    let (mut sum, mut n) = (0.0, 0usize);
    for (v, nv) in normals.iter().enumerate() {
        let fan = topo.vertex_faces(v);
        if fan.is_empty() || fan.iter().all(|&f| labels[f] == labels[fan[0]]) {
            continue;
        }
        let mut ends = Vec::new();
        for &f in fan {
            let face = mesh.faces[f];
            for i in 0..3 {
                if face[i] == v {
                    if let Some(g) = topo.face_neighbor(f, i) {
                        if labels[g] != labels[f] {
                            ends.push(face[(i + 1) % 3]);
                        }
                    }
                }
            }
        }
        if ends.len() != 2 {
            continue;
        }
        let tangent = |w: usize| {
            let d = mesh.positions[w] - mesh.positions[v];
            d - nv * d.dot(nv)
        };
        let (d1, d2) = (tangent(ends[0]), tangent(ends[1]));
        let cos = (-d1.dot(&d2) / (d1.norm() * d2.norm())).clamp(-1.0, 1.0);
        sum += cos.acos();
        n += 1;
    }
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}
