//! Suspension stability of one hanging orientation (paper §5.2, §6.2, Eq. 10).
//!
//! For an orientation `d` (up during the cast) the *suspension set* Ψ(d) is every
//! vertex within ε of the top, {i : x_i·d > h_max − ε}, h_max = max_i x_i·d. Projected
//! on the suspension plane (⟂ d, spanned by [`tangent_frame`]), Ψ's convex hull is the
//! *suspension polygon* P and the whole model's projected convex hull is H; c is the
//! projection of the solid's centre of mass.
//!
//! Eq. 10 is Φ(d) = min_θ D_in(θ)/D_out(θ). We take D along θ as the signed distance
//! from c to the supporting line with outward normal u(θ), i.e. the support functions
//! D_in(θ) = h_P(u) − c·u and D_out(θ) = h_H(u) − c·u: the lever arm about the edge the
//! model would swing over, negative when c lies outside P (the paper's sign rule), and
//! defined for every θ even then. Between two consecutive edge normals of P or H both
//! support functions have one active vertex, D_in = a·u, D_out = b·u, and
//! d/dθ (a·u)/(b·u) = (a₂b₁ − a₁b₂)/(b·u)² has a constant sign, so the minimum over θ is
//! attained at an edge normal: Φ is computed exactly from |P| + |H| directions.
//!
//! ε is scale-free: ε = `epsilon_rel` × the bounding-box diagonal (default 2 %: 10 mm
//! on a 0.5 m model), so the map of a model does not depend on its units or size.

use super::centroid::solid_centroid;
use super::hull2d::{area_perimeter, convex_hull, edge_normals, hull_candidates, support};
use super::sphere::tangent_frame;
use crate::mesh::TriMesh;
use nalgebra::{Point2, Point3, Unit, Vector3};
use std::f64::consts::PI;

/// Why a mesh cannot be given a stability map.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StabilityError {
    /// The mesh has no vertices or no faces.
    #[error("the mesh is empty ({vertices} vertices, {faces} faces)")]
    Empty {
        /// Vertex count.
        vertices: usize,
        /// Face count.
        faces: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {0} has a non-finite coordinate")]
    NonFinite(usize),
    /// The surface encloses no positive volume (open, inverted or flat).
    #[error("the surface encloses no positive volume (is it closed and outward-oriented?)")]
    NoVolume,
    /// A parameter is outside its documented range.
    #[error("parameter {name} = {value} is out of range ({range})")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        range: &'static str,
    },
}

/// The stability of one orientation, with what it was computed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    /// Φ(d) of Eq. 10, dimensionless: > 0 when the projected centre of mass lies inside
    /// the suspension polygon (1 would be: the polygon is the whole silhouette).
    pub phi: f64,
    /// Number of suspension vertices |Ψ(d)|.
    pub suspended: usize,
    /// Area of the suspension polygon, m².
    pub polygon_area: f64,
    /// Compactness of the suspended surface region: L²/(4πA) of the faces whose three
    /// corners are suspended (1 for a disk, larger for elongated or branched regions;
    /// 1 when no face is fully suspended: point or ridge contact).
    pub compactness: f64,
    /// Unit vector in the suspension plane along which the model is least stable
    /// (the minimizing θ of Eq. 10).
    pub weakest: Vector3<f64>,
}

/// A model prepared for stability evaluation: positions, faces, centre of mass and ε.
#[derive(Clone, Debug)]
pub struct StabilityModel<'a> {
    mesh: &'a TriMesh,
    centroid: Point3<f64>,
    epsilon: f64,
}

impl<'a> StabilityModel<'a> {
    /// Prepares `mesh` (closed, outward, metres) with ε = `epsilon_rel` × bbox diagonal.
    pub fn new(mesh: &'a TriMesh, epsilon_rel: f64) -> Result<Self, StabilityError> {
        if mesh.positions.is_empty() || mesh.faces.is_empty() {
            return Err(StabilityError::Empty {
                vertices: mesh.positions.len(),
                faces: mesh.faces.len(),
            });
        }
        if let Some(i) = mesh.positions.iter().position(|p| !p.coords.iter().all(|c| c.is_finite())) {
            return Err(StabilityError::NonFinite(i));
        }
        if !(epsilon_rel > 0.0 && epsilon_rel < 1.0) {
            return Err(StabilityError::Parameter {
                name: "epsilon_rel",
                value: epsilon_rel,
                range: "0 < ε_rel < 1",
            });
        }
        let centroid = solid_centroid(&mesh.positions, &mesh.faces).ok_or(StabilityError::NoVolume)?;
        Ok(Self {
            mesh,
            centroid,
            epsilon: epsilon_rel * bbox_diagonal(&mesh.positions),
        })
    }

    /// The absolute suspension band ε, m.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The solid's centre of mass, m.
    pub fn centroid(&self) -> Point3<f64> {
        self.centroid
    }

    /// The suspension set Ψ(d) (vertex indices, increasing).
    pub fn suspension_set(&self, d: &Unit<Vector3<f64>>) -> Vec<usize> {
        suspension_set(&self.mesh.positions, d, self.epsilon)
    }

    /// Φ(d) and the quantities behind it (see the module documentation).
    pub fn evaluate(&self, d: &Unit<Vector3<f64>>) -> Stability {
        let positions = &self.mesh.positions;
        let frame = tangent_frame(d);
        let project = |p: &Point3<f64>| Point2::new(p.coords.dot(&frame.0), p.coords.dot(&frame.1));
        let suspended = self.suspension_set(d);
        let sus_pts: Vec<Point2<f64>> = suspended.iter().map(|&i| project(&positions[i])).collect();
        let polygon: Vec<Point2<f64>> = convex_hull(&sus_pts).into_iter().map(|k| sus_pts[k]).collect();
        let all: Vec<Point2<f64>> = positions.iter().map(project).collect();
        let candidates: Vec<Point2<f64>> = hull_candidates(&all).into_iter().map(|i| all[i]).collect();
        let silhouette: Vec<Point2<f64>> =
            convex_hull(&candidates).into_iter().map(|k| candidates[k]).collect();
        let c = project(&self.centroid);

        let mut phi = f64::INFINITY;
        let mut weakest = nalgebra::Vector2::zeros();
        for u in edge_normals(&polygon).into_iter().chain(edge_normals(&silhouette)) {
            let d_out = support(&silhouette, &c, &u);
            if d_out <= 0.0 {
                continue;
            }
            let ratio = support(&polygon, &c, &u) / d_out;
            if ratio < phi {
                phi = ratio;
                weakest = u;
            }
        }
        if !phi.is_finite() {
            // A silhouette without area (a planar model seen edge-on): nothing resists.
            phi = 0.0;
        }
        Stability {
            phi,
            suspended: suspended.len(),
            polygon_area: area_perimeter(&polygon).0,
            compactness: self.compactness(&suspended),
            weakest: frame.0 * weakest.x + frame.1 * weakest.y,
        }
    }

    /// L²/(4πA) of the surface region made of faces whose corners are all in
    /// `suspended` (sorted); a boundary edge is a region edge whose reverse is not one.
    fn compactness(&self, suspended: &[usize]) -> f64 {
        let inside = |i: usize| suspended.binary_search(&i).is_ok();
        let mut area = 0.0;
        let mut edges = Vec::new();
        for (f, face) in self.mesh.faces.iter().enumerate() {
            if face.iter().all(|&i| inside(i)) {
                area += self.mesh.face_area(f);
                for k in 0..3 {
                    edges.push((face[k], face[(k + 1) % 3]));
                }
            }
        }
        if area <= 0.0 {
            return 1.0;
        }
        edges.sort_unstable();
        let boundary: f64 = edges
            .iter()
            .filter(|&&(a, b)| edges.binary_search(&(b, a)).is_err())
            .map(|&(a, b)| (self.mesh.positions[a] - self.mesh.positions[b]).norm())
            .sum();
        boundary * boundary / (4.0 * PI * area)
    }
}

/// The suspension set {i : x_i·d > h_max − ε}, increasing indices (never empty for a
/// non-empty `positions` and ε > 0).
pub fn suspension_set(positions: &[Point3<f64>], d: &Unit<Vector3<f64>>, epsilon: f64) -> Vec<usize> {
    let h_max = positions
        .iter()
        .map(|p| p.coords.dot(d))
        .fold(f64::NEG_INFINITY, f64::max);
    (0..positions.len())
        .filter(|&i| positions[i].coords.dot(d) > h_max - epsilon)
        .collect()
}

/// Length of the bounding-box diagonal, m (0 for no points).
pub fn bbox_diagonal(positions: &[Point3<f64>]) -> f64 {
    let Some(first) = positions.first() else {
        return 0.0;
    };
    let (lo, hi) = positions.iter().fold((*first, *first), |(lo, hi), p| {
        (lo.inf(p), hi.sup(p))
    });
    (hi - lo).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed box [0,a]×[0,b]×[0,c], outward, 12 triangles.
    fn block(a: f64, b: f64, c: f64) -> TriMesh {
        let p = (0..8)
            .map(|i| {
                Point3::new(
                    if i & 1 == 1 { a } else { 0.0 },
                    if i & 2 == 2 { b } else { 0.0 },
                    if i & 4 == 4 { c } else { 0.0 },
                )
            })
            .collect();
        let f = vec![
            [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
            [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5],
        ];
        TriMesh::new(p, f)
    }

    #[test]
    fn box_hung_from_its_top_face_is_fully_stable() {
        let mesh = block(0.4, 0.2, 0.3);
        let model = StabilityModel::new(&mesh, 0.02).unwrap();
        let s = model.evaluate(&Vector3::z_axis());
        assert_eq!(model.suspension_set(&Vector3::z_axis()), vec![4, 5, 6, 7]);
        assert!((s.phi - 1.0).abs() < 1e-12, "Φ = {}", s.phi);
        assert!((s.polygon_area - 0.08).abs() < 1e-12);
        let expect = (2.0f64 * 0.6).powi(2) / (4.0 * PI * 0.08);
        assert!((s.compactness - expect).abs() < 1e-12);
    }

    #[test]
    fn box_hung_from_one_edge_is_unstable() {
        // Tilted 3° about y: the edge x = a, z = c leads the other top edge by
        // sin 3° = 0.052, more than ε = 2 % of the diagonal = 0.035.
        let mesh = block(1.0, 1.0, 1.0);
        let (s3, c3) = 3f64.to_radians().sin_cos();
        let d = Unit::new_normalize(Vector3::new(s3, 0.0, c3));
        let model = StabilityModel::new(&mesh, 0.02).unwrap();
        assert_eq!(model.suspension_set(&d), vec![5, 7]);
        let s = model.evaluate(&d);
        // Along the tilt axis t = (cos 3°, 0, −sin 3°) the edge sits at cos 3° − sin 3°,
        // the centre of mass at half that, the silhouette's far side at −sin 3°.
        let half = 0.5 * (c3 - s3);
        assert!((s.phi + half / (half + s3)).abs() < 1e-12, "Φ = {}", s.phi);
        assert!(s.weakest.x < -0.9, "weakest direction {}", s.weakest);
        assert_eq!(s.compactness, 1.0);
    }

    #[test]
    fn stability_does_not_depend_on_units_or_position() {
        let mesh = block(0.3, 0.5, 0.2);
        let mut moved = mesh.clone();
        for p in &mut moved.positions {
            *p = Point3::from(p.coords * 1000.0 + Vector3::new(5.0, -2.0, 40.0));
        }
        let d = Unit::new_normalize(Vector3::new(0.3, -0.1, 0.9));
        let a = StabilityModel::new(&mesh, 0.05).unwrap().evaluate(&d);
        let b = StabilityModel::new(&moved, 0.05).unwrap().evaluate(&d);
        assert!((a.phi - b.phi).abs() < 1e-9);
        assert_eq!(a.suspended, b.suspended);
    }

    #[test]
    fn rejects_bad_meshes_and_parameters() {
        let empty = TriMesh::default();
        assert!(matches!(StabilityModel::new(&empty, 0.02), Err(StabilityError::Empty { .. })));
        let mut nan = block(1.0, 1.0, 1.0);
        nan.positions[3].y = f64::NAN;
        assert_eq!(StabilityModel::new(&nan, 0.02).unwrap_err(), StabilityError::NonFinite(3));
        let mut inverted = block(1.0, 1.0, 1.0);
        for f in &mut inverted.faces {
            f.swap(1, 2);
        }
        assert_eq!(StabilityModel::new(&inverted, 0.02).unwrap_err(), StabilityError::NoVolume);
        let good = block(1.0, 1.0, 1.0);
        assert!(matches!(StabilityModel::new(&good, 0.0), Err(StabilityError::Parameter { .. })));
    }
}
