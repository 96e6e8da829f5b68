//! Triangle meshes: the indexed representation every later stage reads, and the
//! geometric queries on it.
//!
//! Coordinates are metres once a mesh has passed intake; faces are counter-clockwise
//! seen from outside, so face normals point out of the enclosed solid. [`polygon`]
//! and [`outline`] hold the plane geometry of panel outlines (2-D, any length unit).

#![forbid(unsafe_code)]

pub mod bvh;
pub mod default_model;
pub mod error;
pub mod figures;
mod geometry;
pub mod hausdorff;
pub mod intake;
pub mod outline;
pub mod polygon;
pub mod primitives;
pub mod remesh;
pub mod symmetry;
pub mod topology;
pub mod write;

pub use bvh::{Bvh, Closest};
pub use error::MeshError;
pub use figures::MeshFigures;
pub use geometry::angle;
pub use hausdorff::hausdorff;
pub use remesh::{remesh, RemeshOptions, Remeshed};
pub use topology::Topology;

use nalgebra::{Point3, Vector3};

/// An indexed triangle mesh. Positions in metres; each face lists three vertex
/// indices counter-clockwise seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, m.
    pub positions: Vec<Point3<f64>>,
    /// Triangles as vertex indices into `positions`.
    pub faces: Vec<[usize; 3]>,
}

impl TriMesh {
    /// A mesh from positions (m) and faces; no validation (intake does that).
    pub fn new(positions: Vec<Point3<f64>>, faces: Vec<[usize; 3]>) -> Self {
        Self { positions, faces }
    }

    /// The three corner positions of face `f`, m.
    pub fn corners(&self, f: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.faces[f];
        [self.positions[a], self.positions[b], self.positions[c]]
    }

    /// Twice the vector area of face `f`: (x₂−x₁)×(x₃−x₁), m²; points outward.
    pub fn face_cross(&self, f: usize) -> Vector3<f64> {
        let [a, b, c] = self.corners(f);
        (b - a).cross(&(c - a))
    }

    /// Area of face `f`, m².
    pub fn face_area(&self, f: usize) -> f64 {
        0.5 * self.face_cross(f).norm()
    }

    /// Unit outward normal of face `f` (zero for a degenerate face).
    pub fn face_normal(&self, f: usize) -> Vector3<f64> {
        self.face_cross(f)
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros)
    }

    /// Total surface area, m².
    pub fn area(&self) -> f64 {
        (0..self.faces.len()).map(|f| self.face_area(f)).sum()
    }
}
