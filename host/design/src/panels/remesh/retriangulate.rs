//! One panel re-triangulated: a constrained Delaunay triangulation (spade) of its
//! augmented boundary polygon, refined to the minimum angle and the largest
//! allowed area, with the boundary points kept in their order.

use super::{RemeshError, RemeshParams};
use crate::model::Panel;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};
use std::collections::HashSet;

/// A panel's augmented boundary: flat points with the sewn vertex each becomes
/// (`Ok(old sewn vertex)` or `Err(index into the new seam points)`) and the old sewn
/// edge the boundary segment from this point to the next lies on.
pub(super) type Boundary = Vec<([f64; 2], Result<usize, usize>, (usize, usize))>;

/// New flat triangulation of a panel over [boundary…, interior…].
pub(super) struct Retriangulation {
    pub(super) interior: Vec<[f64; 2]>,
    pub(super) triangles: Vec<[usize; 3]>,
}

pub(super) fn retriangulate(
    panel: &Panel,
    boundary: &Boundary,
    max_area: f64,
    params: &RemeshParams,
) -> Result<Retriangulation, RemeshError> {
    let bad = || RemeshError::BadBoundary(panel.id);
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::new();
    let mut handles = Vec::with_capacity(boundary.len());
    for (q, _, _) in boundary {
        handles.push(cdt.insert(Point2::new(q[0], q[1])).map_err(|_| bad())?);
    }
    if cdt.num_vertices() != boundary.len() {
        return Err(bad());
    }
    for i in 0..handles.len() {
        let (a, b) = (handles[i], handles[(i + 1) % handles.len()]);
        if !cdt.can_add_constraint(a, b) {
            return Err(bad());
        }
        cdt.add_constraint(a, b);
    }
    let result = cdt.refine(
        RefinementParameters::new()
            .with_angle_limit(AngleLimit::from_deg(params.min_angle_deg))
            .with_max_allowed_area(max_area)
            .keep_constraint_edges()
            .exclude_outer_faces(true)
            .with_max_additional_vertices(10 * panel.vertices_2d.len() + 10 * boundary.len() + 100),
    );
    let excluded: HashSet<_> = result.excluded_faces.into_iter().collect();
    let mut new_index = vec![usize::MAX; cdt.num_vertices()];
    for (i, h) in handles.iter().enumerate() {
        new_index[h.index()] = i;
    }
    let mut interior = Vec::new();
    for v in cdt.vertices() {
        if new_index[v.fix().index()] == usize::MAX {
            new_index[v.fix().index()] = boundary.len() + interior.len();
            let p = v.position();
            interior.push([p.x, p.y]);
        }
    }
    let triangles = cdt
        .inner_faces()
        .filter(|f| !excluded.contains(&f.fix()))
        .map(|f| f.vertices().map(|v| new_index[v.fix().index()]))
        .collect();
    Ok(Retriangulation {
        interior,
        triangles,
    })
}
