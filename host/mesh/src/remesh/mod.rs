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
mod passes;
mod smooth;
mod work;

use super::error::{MeshError, IN_MEMORY};
use super::hausdorff::hausdorff;
use super::{Bvh, Topology, TriMesh};
use features::Segments;
use passes::{
    collapse_short, collapse_slivers, equalize_valences, improve_angles, split_long, QUALITY_ANGLE,
};
use smooth::{relocate_for_angles, smooth_and_project};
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
/// and feature lines add vertices, so L₀ gives about 20 % too many vertices; the
/// factor 1.1 = √1.2 corrects for that.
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

#[cfg(test)]
mod tests;
