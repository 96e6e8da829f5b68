//! Remeshing of flat panels (paper §6.5): when a triangle's aspect ratio is too large,
//! the panel is re-triangulated by a constrained Delaunay triangulation (spade) of its
//! boundary polygon, refined to a 25° minimum angle, dropping the old interior
//! vertices. Each new interior vertex takes its 3-D position by barycentric
//! interpolation in the old panel triangle that contains its flat position.
//!
//! Every boundary vertex is kept. A boundary edge longer than the target spacing
//! h = √(4A_max/√3) (the side of an equilateral triangle of the largest allowed area)
//! is first split into equal parts — in both panels that share it, at the same
//! parameters, and in the sewn mesh on the straight 3-D edge — so the seam stays paired
//! point for point; the partner panel is then re-triangulated as well. Without that
//! split, a strip one triangle wide could not lose its slivers: spade is told to keep
//! constraint edges, and cannot split them itself without breaking the pairing.
//! Where such seam points would leave the partner thinner than it was, the partner's
//! longest boundary edge is split too (module `split`).
//!
//! The aspect ratio of a triangle is [`aspect_ratio`]: the longest edge over the height
//! onto it, normalized so that an equilateral triangle has 1 (unbounded for a sliver).

mod retriangulate;
mod split;

use super::disk::panel_topology;
use super::metrics::aspect_ratio;
use crate::model::{Design, Panel};
use retriangulate::{retriangulate, Boundary, Retriangulation};
use std::collections::HashSet;

/// Tunables of the remeshing.
#[derive(Clone, Debug)]
pub struct RemeshParams {
    /// Remesh a panel when one of its triangles exceeds this aspect ratio
    /// ([`aspect_ratio`]; default 20√3 ≈ 34.6, a longest edge 40 times the height
    /// onto it).
    pub max_aspect: f64,
    /// Minimum angle the refinement aims for, degrees (default 25; spade may not
    /// terminate above 30).
    pub min_angle_deg: f64,
    /// Largest triangle area after refinement, m²; `None`: the panel's mean triangle
    /// area before remeshing.
    pub max_area: Option<f64>,
}

impl Default for RemeshParams {
    fn default() -> Self {
        Self {
            max_aspect: 20.0 * 3f64.sqrt(),
            min_angle_deg: 25.0,
            max_area: None,
        }
    }
}

/// Why a panel could not be remeshed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RemeshError {
    /// The panel's triangles do not form a disk.
    #[error("panel {0} is not a disk (its triangles have {1} boundary loops)")]
    NotADisk(usize, usize),
    /// Two boundary vertices share a position, or boundary edges cross.
    #[error("panel {0}: the boundary polygon is not simple")]
    BadBoundary(usize),
    /// A new vertex fell outside every old triangle.
    #[error("panel {0}: a new vertex lies outside the old panel")]
    Outside(usize),
}

/// For every sewn vertex of a remeshed design, where it comes from: up to three old
/// sewn vertices with barycentric weights summing to 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Transfer {
    /// `(old sewn vertex, weight)` triples; a kept vertex has one weight 1.
    pub sources: Vec<Vec<(usize, f64)>>,
}

impl Transfer {
    /// Carries a per-vertex field (for example the deformed positions, m) from the old
    /// sewn vertices to the new ones.
    pub fn apply(&self, old: &[[f64; 3]]) -> Vec<[f64; 3]> {
        self.sources.iter().map(|src| combine(src, old)).collect()
    }
}

/// Σ wᵢ·`old[vᵢ]` over the weighted sources `(vᵢ, wᵢ)`.
fn combine(src: &[(usize, f64)], old: &[[f64; 3]]) -> [f64; 3] {
    src.iter().fold([0.0; 3], |p, &(v, w)| {
        [
            p[0] + w * old[v][0],
            p[1] + w * old[v][1],
            p[2] + w * old[v][2],
        ]
    })
}

/// Largest aspect ratio ([`aspect_ratio`]) over a panel's triangles.
pub fn max_aspect(panel: &Panel) -> f64 {
    panel
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|k| panel.vertices_2d[k]);
            aspect_ratio(a, b, c)
        })
        .fold(0.0, f64::max)
}

/// The boundary loop of a panel (local indices, counter-clockwise).
pub fn boundary_loop(panel: &Panel) -> Result<Vec<usize>, RemeshError> {
    let topo = panel_topology(panel).map_err(|_| RemeshError::NotADisk(panel.id, 0))?;
    match topo.boundary_loops() {
        [one] => Ok(one.clone()),
        loops => Err(RemeshError::NotADisk(panel.id, loops.len())),
    }
}

/// Barycentric coordinates of `p` in triangle (a, b, c).
fn barycentric(p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> [f64; 3] {
    let det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let l1 = ((b[0] - p[0]) * (c[1] - p[1]) - (b[1] - p[1]) * (c[0] - p[0])) / det;
    let l2 = ((c[0] - p[0]) * (a[1] - p[1]) - (c[1] - p[1]) * (a[0] - p[0])) / det;
    [l1, l2, 1.0 - l1 - l2]
}

/// The old triangle containing `p` (the one whose smallest barycentric coordinate is
/// largest) and the coordinates.
fn locate(panel: &Panel, p: [f64; 2]) -> (usize, [f64; 3]) {
    let mut best = (0, [f64::NEG_INFINITY; 3]);
    for (t, tri) in panel.triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|k| panel.vertices_2d[k]);
        let l = barycentric(p, a, b, c);
        if l.iter().copied().fold(f64::INFINITY, f64::min)
            > best.1.iter().copied().fold(f64::INFINITY, f64::min)
        {
            best = (t, l);
        }
    }
    best
}

/// Undirected sewn edge key.
fn key(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

/// Mean triangle area of a panel, m².
fn mean_area(panel: &Panel) -> f64 {
    let total: f64 = panel
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|k| panel.vertices_2d[k]);
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        })
        .sum();
    total / panel.triangles.len().max(1) as f64
}

/// Remeshes the panels `chosen` of `design` (plus every panel that shares a split
/// boundary edge with one of them); returns the new design, the vertex transfer and
/// the ids of all panels re-triangulated.
///
/// Sewn vertices and faces outside the re-triangulated panels keep their relative
/// order; new seam points, then each panel's new interior vertices and faces follow.
pub fn remesh_panels(
    design: &Design,
    chosen: &[usize],
    params: &RemeshParams,
) -> Result<(Design, Transfer, Vec<usize>), RemeshError> {
    let np = design.panels.len();
    let loops: Vec<Option<Vec<usize>>> = (0..np)
        .map(|p| {
            if chosen.contains(&p) {
                boundary_loop(&design.panels[p]).map(Some)
            } else {
                Ok(None)
            }
        })
        .collect::<Result<_, _>>()?;
    let max_area: Vec<f64> = design
        .panels
        .iter()
        .map(|p| params.max_area.unwrap_or_else(|| mean_area(p)))
        .collect();
    let mut parts = split::initial_parts(design, &loops, &max_area);
    let goal = split::refinement_goal(params.min_angle_deg);
    let mut rounds = 0;
    let layout = loop {
        let layout = split::Layout::new(design, chosen, &parts, &loops)?;
        let mut retris = Vec::new();
        for (&p, b) in layout.affected.iter().zip(&layout.boundaries) {
            retris.push(retriangulate(&design.panels[p], b, max_area[p], params)?);
        }
        let worsened: Vec<(usize, usize)> = (layout.affected.iter())
            .zip(&layout.boundaries)
            .zip(&retris)
            .filter_map(|((&p, b), re)| split::worsened_edge(&design.panels[p], b, re, goal))
            .collect();
        if worsened.is_empty() || rounds == split::MAX_ROUNDS {
            break (layout, retris);
        }
        for e in worsened {
            *parts.entry(e).or_insert(1) *= 2;
        }
        rounds += 1;
    };
    let (
        split::Layout {
            affected,
            seam_points,
            edge_points,
            boundaries,
        },
        retris,
    ) = layout;

    // Sewn vertices: kept old ones, then seam points, then interiors.
    let nv = design.mesh.positions.len();
    let mut keep = vec![true; nv];
    for &p in &affected {
        for &v in &design.panels[p].sewn_vertices {
            keep[v] = false;
        }
    }
    for b in &boundaries {
        for (_, s, _) in b {
            if let Ok(v) = s {
                keep[*v] = true;
            }
        }
    }
    let mut vertex_map = vec![usize::MAX; nv];
    let mut positions = Vec::new();
    let mut sources: Vec<Vec<(usize, f64)>> = Vec::new();
    for v in (0..nv).filter(|&v| keep[v]) {
        vertex_map[v] = positions.len();
        positions.push(design.mesh.positions[v]);
        sources.push(vec![(v, 1.0)]);
    }
    let seam_base = positions.len();
    for &(u, v, s) in &seam_points {
        let (pu, pv) = (design.mesh.positions[u], design.mesh.positions[v]);
        positions.push([0, 1, 2].map(|k| (1.0 - s) * pu[k] + s * pv[k]));
        sources.push(vec![(u, 1.0 - s), (v, s)]);
    }
    let sewn_of = |s: &Result<usize, usize>| match s {
        Ok(v) => vertex_map[*v],
        Err(i) => seam_base + i,
    };

    let mut out = design.clone();
    let in_affected: HashSet<usize> = affected
        .iter()
        .flat_map(|&p| design.panels[p].sewn_faces.iter().copied())
        .collect();
    let mut face_map = vec![usize::MAX; design.mesh.faces.len()];
    let mut faces = Vec::new();
    for (f, face) in design.mesh.faces.iter().enumerate() {
        if !in_affected.contains(&f) {
            face_map[f] = faces.len();
            faces.push(face.map(|v| vertex_map[v]));
        }
    }
    for (p, panel) in out.panels.iter_mut().enumerate() {
        if affected.contains(&p) {
            continue;
        }
        for v in panel.sewn_vertices.iter_mut() {
            *v = vertex_map[*v];
        }
        for f in panel.sewn_faces.iter_mut() {
            *f = face_map[*f];
        }
    }
    for ((&p, b), re) in affected.iter().zip(&boundaries).zip(retris) {
        let old = &design.panels[p];
        let mut vertices_2d: Vec<[f64; 2]> = b.iter().map(|(q, _, _)| *q).collect();
        let mut sewn: Vec<usize> = b.iter().map(|(_, s, _)| sewn_of(s)).collect();
        for &q in &re.interior {
            let (t, l) = locate(old, q);
            if l.iter().any(|&x| x < -1e-9) {
                return Err(RemeshError::Outside(p));
            }
            let corners = old.triangles[t].map(|k| old.sewn_vertices[k]);
            let total: f64 = l.iter().map(|w| w.max(0.0)).sum();
            let src: Vec<(usize, f64)> = corners
                .iter()
                .zip(l)
                .map(|(&v, w)| (v, w.max(0.0) / total))
                .collect();
            let x = combine(&src, &design.mesh.positions);
            sewn.push(positions.len());
            positions.push(x);
            sources.push(src);
            vertices_2d.push(q);
        }
        let first = faces.len();
        faces.extend(re.triangles.iter().map(|t| t.map(|k| sewn[k])));
        out.panels[p] = Panel {
            id: p,
            vertices_2d,
            sewn_vertices: sewn,
            sewn_faces: (first..faces.len()).collect(),
            triangles: re.triangles,
        };
    }
    // Seams: old points renumbered, split edges filled with their new points.
    let local: Vec<std::collections::HashMap<usize, usize>> = out
        .panels
        .iter()
        .map(|p| {
            p.sewn_vertices
                .iter()
                .enumerate()
                .map(|(k, &v)| (v, k))
                .collect()
        })
        .collect();
    for seam in out.seams.iter_mut() {
        let old = &seam.sewn_vertices;
        let n = old.len();
        let edges = if seam.closed { n } else { n - 1 };
        let mut pts = Vec::new();
        for i in 0..n {
            pts.push(vertex_map[old[i]]);
            if i < edges {
                let (a, b) = (old[i], old[(i + 1) % n]);
                if let Some(ids) = edge_points.get(&key(a, b)) {
                    let m = ids.len();
                    for j in 0..m {
                        pts.push(seam_base + if a < b { ids[j] } else { ids[m - 1 - j] });
                    }
                }
            }
        }
        for side in 0..2 {
            let map = &local[seam.panels[side]];
            seam.sides[side] = pts.iter().map(|v| map[v]).collect();
        }
        seam.sewn_vertices = pts;
    }
    out.mesh.positions = positions;
    out.mesh.faces = faces;
    Ok((out, Transfer { sources }, affected))
}

/// Remeshes every panel with a triangle above `params.max_aspect` (and the partners
/// of their split seams); returns the new design, the vertex transfer and the ids of
/// the re-triangulated panels.
pub fn remesh_where_needed(
    design: &Design,
    params: &RemeshParams,
) -> Result<(Design, Transfer, Vec<usize>), RemeshError> {
    let chosen: Vec<usize> = (0..design.panels.len())
        .filter(|&p| max_aspect(&design.panels[p]) > params.max_aspect)
        .collect();
    if chosen.is_empty() {
        let identity = (0..design.mesh.positions.len())
            .map(|v| vec![(v, 1.0)])
            .collect();
        return Ok((design.clone(), Transfer { sources: identity }, chosen));
    }
    remesh_panels(design, &chosen, params)
}
