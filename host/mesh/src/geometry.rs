//! Geometric measures of a [`TriMesh`]: normals, vertex areas, enclosed volume, solid
//! centroid, bounding box, edge statistics.
//!
//! All lengths are metres, areas m², volumes m³.

use super::TriMesh;
use nalgebra::{Point3, Vector3};

impl TriMesh {
    /// Unit vertex normals, area-weighted: n_v = normalize(Σ_{f∋v} (x₂−x₁)×(x₃−x₁)).
    ///
    /// A vertex with no incident face (or only degenerate ones) gets the zero vector.
    pub fn vertex_normals(&self) -> Vec<Vector3<f64>> {
        let mut n = vec![Vector3::zeros(); self.positions.len()];
        for (f, face) in self.faces.iter().enumerate() {
            let c = self.face_cross(f);
            for &v in face {
                n[v] += c;
            }
        }
        n.into_iter()
            .map(|v| v.try_normalize(0.0).unwrap_or_else(Vector3::zeros))
            .collect()
    }

    /// Vertex areas by the ⅓ rule: A_v = Σ_{f∋v} A_f / 3, m². They sum to [`TriMesh::area`].
    pub fn vertex_areas(&self) -> Vec<f64> {
        let mut a = vec![0.0; self.positions.len()];
        for (f, face) in self.faces.iter().enumerate() {
            let third = self.face_area(f) / 3.0;
            for &v in face {
                a[v] += third;
            }
        }
        a
    }

    /// A reference point near the mesh (bounding-box centre), used to keep the
    /// divergence-theorem sums well conditioned far from the origin.
    fn reference_point(&self) -> Point3<f64> {
        let (lo, hi) = self.bbox();
        nalgebra::center(&lo, &hi)
    }

    /// Signed enclosed volume, m³: V = Σ_f (x₁−o)·((x₂−o)×(x₃−o)) / 6, positive when the
    /// faces point outward. Exact for a closed mesh (independent of o); for an open
    /// mesh it is the volume of the cone from the bounding-box centre o.
    pub fn volume(&self) -> f64 {
        let o = self.reference_point();
        self.faces
            .iter()
            .map(|&[a, b, c]| {
                let (a, b, c) = (
                    self.positions[a] - o,
                    self.positions[b] - o,
                    self.positions[c] - o,
                );
                a.dot(&b.cross(&c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Centroid of the enclosed solid, m: Σ_f V_f (o + x₁ + x₂ + x₃)/4 / V with the signed
    /// tetrahedra V_f from the bounding-box centre o.
    ///
    /// When the enclosed volume vanishes (a flat or open sheet), returns the
    /// area-weighted centroid of the surface instead.
    pub fn centroid(&self) -> Point3<f64> {
        let o = self.reference_point();
        let mut vol = 0.0;
        let mut moment = Vector3::zeros();
        for &[a, b, c] in &self.faces {
            let (a, b, c) = (
                self.positions[a] - o,
                self.positions[b] - o,
                self.positions[c] - o,
            );
            let v = a.dot(&b.cross(&c)) / 6.0;
            vol += v;
            moment += v * (a + b + c) / 4.0;
        }
        let scale = self.diag().max(f64::MIN_POSITIVE);
        if vol.abs() > 1e-12 * scale.powi(3) {
            return o + moment / vol;
        }
        self.surface_centroid()
    }

    /// Area-weighted centroid of the surface, m (vertex mean when the area is zero).
    pub fn surface_centroid(&self) -> Point3<f64> {
        let mut area = 0.0;
        let mut moment = Vector3::zeros();
        for f in 0..self.faces.len() {
            let [a, b, c] = self.corners(f);
            let w = self.face_area(f);
            area += w;
            moment += w * (a.coords + b.coords + c.coords) / 3.0;
        }
        if area > 0.0 {
            return Point3::from(moment / area);
        }
        let n = self.positions.len().max(1) as f64;
        Point3::from(
            self.positions
                .iter()
                .map(|p| p.coords)
                .sum::<Vector3<f64>>()
                / n,
        )
    }

    /// Axis-aligned bounding box (min corner, max corner), m. The origin twice for an
    /// empty mesh.
    pub fn bbox(&self) -> (Point3<f64>, Point3<f64>) {
        let Some(first) = self.positions.first() else {
            return (Point3::origin(), Point3::origin());
        };
        self.positions
            .iter()
            .fold((*first, *first), |(lo, hi), p| (lo.inf(p), hi.sup(p)))
    }

    /// Length of the bounding-box diagonal, m.
    pub fn diag(&self) -> f64 {
        let (lo, hi) = self.bbox();
        (hi - lo).norm()
    }

    /// Unique undirected edges as sorted pairs `[lo, hi]`, in lexicographic order.
    pub fn edges(&self) -> Vec<[usize; 2]> {
        let mut e: Vec<[usize; 2]> = self
            .faces
            .iter()
            .flat_map(|&[a, b, c]| [[a, b], [b, c], [c, a]])
            .map(|[a, b]| if a < b { [a, b] } else { [b, a] })
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }

    /// Mean length of the unique edges, m (0 for a mesh without faces).
    pub fn mean_edge_length(&self) -> f64 {
        let e = self.edges();
        if e.is_empty() {
            return 0.0;
        }
        e.iter()
            .map(|&[a, b]| (self.positions[a] - self.positions[b]).norm())
            .sum::<f64>()
            / e.len() as f64
    }

    /// Translate every vertex by `t`, m.
    pub fn translate(&mut self, t: &Vector3<f64>) {
        for p in &mut self.positions {
            *p += t;
        }
    }

    /// Scale every coordinate by `s` about the origin (dimensionless factor).
    pub fn scale(&mut self, s: f64) {
        for p in &mut self.positions {
            p.coords *= s;
        }
    }

    /// Reverse the orientation of every face (normals flip).
    pub fn flip(&mut self) {
        for f in &mut self.faces {
            f.swap(1, 2);
        }
    }

    /// Smallest interior angle over all faces, radians (π/3 for an empty mesh).
    pub fn min_angle(&self) -> f64 {
        (0..self.faces.len())
            .flat_map(|f| {
                let [a, b, c] = self.corners(f);
                [angle(&a, &b, &c), angle(&b, &c, &a), angle(&c, &a, &b)]
            })
            .fold(std::f64::consts::FRAC_PI_3, f64::min)
    }
}

/// Interior angle at `a` of the triangle (a, b, c), radians.
pub fn angle(a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>) -> f64 {
    let (u, v) = (b - a, c - a);
    u.cross(&v).norm().atan2(u.dot(&v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{cuboid, grid_square, icosphere};

    #[test]
    fn unit_cube_measures_are_exact() {
        let m = cuboid(Vector3::new(1.0, 2.0, 3.0));
        assert!((m.volume() - 6.0).abs() < 1e-12);
        assert!((m.area() - 22.0).abs() < 1e-12);
        assert!(m.centroid().coords.norm() < 1e-12);
        assert!((m.diag() - 14f64.sqrt()).abs() < 1e-12);
        let total: f64 = m.vertex_areas().iter().sum();
        assert!((total - 22.0).abs() < 1e-12);
    }

    #[test]
    fn volume_and_centroid_follow_translation_and_flip() {
        let mut m = icosphere(0.5, 3);
        let v0 = m.volume();
        m.translate(&Vector3::new(10.0, -3.0, 2.0));
        assert!((m.volume() - v0).abs() < 1e-9 * v0);
        assert!((m.centroid() - Point3::new(10.0, -3.0, 2.0)).norm() < 1e-9);
        m.flip();
        assert!((m.volume() + v0).abs() < 1e-9 * v0);
    }

    #[test]
    fn sphere_normals_point_radially() {
        let m = icosphere(2.0, 3);
        for (p, n) in m.positions.iter().zip(m.vertex_normals()) {
            assert!((n - p.coords / 2.0).norm() < 0.02);
        }
    }

    #[test]
    fn flat_sheet_centroid_falls_back_to_surface() {
        let mut m = grid_square(1.0, 4);
        m.translate(&Vector3::new(0.0, 0.0, 5.0));
        assert!((m.centroid() - Point3::new(0.0, 0.0, 5.0)).norm() < 1e-12);
    }

    #[test]
    fn edges_are_unique_and_sorted() {
        let m = cuboid(Vector3::new(1.0, 1.0, 1.0));
        let e = m.edges();
        assert_eq!(e.len(), 18);
        assert!(e.windows(2).all(|w| w[0] < w[1]));
        assert!(e.iter().all(|[a, b]| a < b));
    }
}
