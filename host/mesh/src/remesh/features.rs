//! Sharp features of the input surface: feature edges (dihedral angle above a
//! threshold, and every boundary edge), the kind of every vertex, and projection of
//! points onto the feature lines.

use super::work::Kind;
use crate::{Topology, TriMesh};
use nalgebra::Point3;
use std::collections::HashMap;

/// The feature edges and vertex kinds of a mesh.
pub struct Features {
    /// Feature edges as (lo, hi) vertex pairs.
    pub edges: Vec<(usize, usize)>,
    /// Kind of every vertex.
    pub kinds: Vec<Kind>,
}

/// Feature edges: the angle between the two face normals exceeds `angle` (radians),
/// or the edge is on the boundary. A vertex with 2 feature edges is on a line, unless
/// the line turns there by more than `angle`; with 1 or ≥ 3 it is a corner.
pub fn detect(mesh: &TriMesh, topo: &Topology, angle: f64) -> Features {
    let cos = angle.cos();
    let normals: Vec<_> = (0..mesh.faces.len()).map(|f| mesh.face_normal(f)).collect();
    let mut edges = Vec::new();
    for (f, face) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (face[i], face[(i + 1) % 3]);
            match topo.face_neighbor(f, i) {
                None => edges.push((a.min(b), a.max(b))),
                Some(g) if a < b && normals[f].dot(&normals[g]) < cos => edges.push((a, b)),
                Some(_) => {}
            }
        }
    }
    edges.sort_unstable();
    let mut incident: Vec<Vec<usize>> = vec![Vec::new(); mesh.positions.len()];
    for &(a, b) in &edges {
        incident[a].push(b);
        incident[b].push(a);
    }
    let kinds = incident
        .iter()
        .enumerate()
        .map(|(v, n)| match n.len() {
            0 => Kind::Free,
            2 => {
                let p = mesh.positions[v];
                let (u, w) = (mesh.positions[n[0]] - p, mesh.positions[n[1]] - p);
                // Straight through is −1; turning by more than `angle` makes a corner.
                if u.dot(&w) <= -cos * u.norm() * w.norm() {
                    Kind::Line
                } else {
                    Kind::Corner
                }
            }
            _ => Kind::Corner,
        })
        .collect();
    Features { edges, kinds }
}

/// Segments of the input's feature lines in a uniform grid, for closest-point queries.
pub struct Segments {
    segs: Vec<(Point3<f64>, Point3<f64>)>,
    cell: f64,
    grid: HashMap<[i64; 3], Vec<u32>>,
}

impl Segments {
    /// Index the feature edges of `mesh` with grid cells of `cell` m.
    pub fn new(mesh: &TriMesh, edges: &[(usize, usize)], cell: f64) -> Self {
        let mut s = Self {
            segs: edges
                .iter()
                .map(|&(a, b)| (mesh.positions[a], mesh.positions[b]))
                .collect(),
            cell,
            grid: HashMap::new(),
        };
        for (i, &(a, b)) in s.segs.iter().enumerate() {
            let (lo, hi) = (s.cell_of(&a.inf(&b)), s.cell_of(&a.sup(&b)));
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        s.grid.entry([x, y, z]).or_default().push(i as u32);
                    }
                }
            }
        }
        s
    }

    fn cell_of(&self, p: &Point3<f64>) -> [i64; 3] {
        [0, 1, 2].map(|k| (p[k] / self.cell).floor() as i64)
    }

    /// The closest point to `p` on any feature segment (`p` itself when there are none).
    pub fn closest(&self, p: &Point3<f64>) -> Point3<f64> {
        if self.segs.is_empty() {
            return *p;
        }
        let c = self.cell_of(p);
        let mut best = (f64::INFINITY, *p);
        // Search growing shells of cells until the shell is farther than the best hit.
        for r in 0i64.. {
            if best.0.is_finite() && (r as f64 - 1.0) * self.cell > best.0 {
                break;
            }
            if r > 64 {
                return self.closest_brute(p);
            }
            for x in -r..=r {
                for y in -r..=r {
                    for z in -r..=r {
                        if x.abs().max(y.abs()).max(z.abs()) != r {
                            continue;
                        }
                        let Some(list) = self.grid.get(&[c[0] + x, c[1] + y, c[2] + z]) else {
                            continue;
                        };
                        for &i in list {
                            let q = closest_on_segment(p, &self.segs[i as usize]);
                            let d = (q - p).norm();
                            if d < best.0 {
                                best = (d, q);
                            }
                        }
                    }
                }
            }
        }
        best.1
    }

    fn closest_brute(&self, p: &Point3<f64>) -> Point3<f64> {
        self.segs
            .iter()
            .map(|s| closest_on_segment(p, s))
            .min_by(|a, b| (a - p).norm_squared().total_cmp(&(b - p).norm_squared()))
            .unwrap_or(*p)
    }
}

/// Closest point to `p` on the segment s.0–s.1.
pub fn closest_on_segment(p: &Point3<f64>, s: &(Point3<f64>, Point3<f64>)) -> Point3<f64> {
    let d = s.1 - s.0;
    let l2 = d.norm_squared();
    if l2 <= 0.0 {
        return s.0;
    }
    let t = ((p - s.0).dot(&d) / l2).clamp(0.0, 1.0);
    s.0 + d * t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{cuboid_subdivided, icosphere};
    use nalgebra::Vector3;

    #[test]
    fn cube_has_twelve_feature_lines_and_eight_corners() {
        let m = cuboid_subdivided(Vector3::new(1.0, 1.0, 1.0), 3);
        let t = Topology::new(&m).unwrap();
        let f = detect(&m, &t, 45f64.to_radians());
        assert_eq!(f.edges.len(), 12 * 3);
        assert_eq!(f.kinds.iter().filter(|&&k| k == Kind::Corner).count(), 8);
        assert_eq!(f.kinds.iter().filter(|&&k| k == Kind::Line).count(), 12 * 2);
        let s = Segments::new(&m, &f.edges, 0.1);
        let q = s.closest(&Point3::new(0.45, 0.6, 0.3));
        assert!((q - Point3::new(0.5, 0.5, 0.3)).norm() < 1e-12);
    }

    #[test]
    fn smooth_sphere_has_no_features() {
        let m = icosphere(1.0, 3);
        let t = Topology::new(&m).unwrap();
        let f = detect(&m, &t, 45f64.to_radians());
        assert!(f.edges.is_empty());
        assert!(f.kinds.iter().all(|&k| k == Kind::Free));
    }
}
