//! The summary figures of a mesh that `formwork inspect` prints.

use super::error::MeshError;
use super::{Topology, TriMesh};
use serde::Serialize;

/// Counts, topology and measures of one mesh. Lengths m, volume m³.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshFigures {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Number of boundary loops (0 for a closed surface).
    pub boundary_loops: usize,
    /// Number of edge-connected components.
    pub components: usize,
    /// Total genus.
    pub genus: usize,
    /// True when there is no boundary edge.
    pub closed: bool,
    /// Signed enclosed volume, m³ (positive for outward faces).
    pub volume_m3: f64,
    /// Solid centroid, m.
    pub centroid_m: [f64; 3],
    /// Bounding box as [min corner, max corner], m.
    pub bbox_m: [[f64; 3]; 2],
    /// Bounding-box diagonal, m.
    pub diag_m: f64,
    /// Mean edge length, m.
    pub mean_edge_m: f64,
    /// Smallest triangle angle, degrees.
    pub min_angle_deg: f64,
}

impl MeshFigures {
    /// Figures of `mesh` (fails only where [`Topology::new`] does).
    pub fn of(mesh: &TriMesh) -> Result<Self, MeshError> {
        let t = Topology::new(mesh)?;
        let (lo, hi) = mesh.bbox();
        Ok(Self {
            vertices: mesh.positions.len(),
            faces: mesh.faces.len(),
            boundary_loops: t.boundary_loops().len(),
            components: t.components(),
            genus: t.genus(),
            closed: t.is_closed(),
            volume_m3: mesh.volume(),
            centroid_m: mesh.centroid().coords.into(),
            bbox_m: [lo.coords.into(), hi.coords.into()],
            diag_m: mesh.diag(),
            mean_edge_m: mesh.mean_edge_length(),
            min_angle_deg: mesh.min_angle().to_degrees(),
        })
    }
}
