//! Sharp-edged prisms: a planar region (outline and holes) extruded along z.
//!
//! The caps are the constrained Delaunay triangulation (spade) of the loops' points
//! with every loop edge a constraint, keeping the triangles whose centroid is inside
//! the region (even–odd); the top cap faces +z and the bottom −z. Each loop edge
//! (p, q) becomes a wall quad (p₀, q₀, q₁, p₁) on the loop's own points, so the caps
//! and walls share their vertices. A wall faces out when the outline runs
//! counter-clockwise and the holes clockwise seen from +z; the loops are reoriented
//! to that by the sign of their area.

use crate::field::Region;
use formwork::mesh::TriMesh;
use nalgebra::Point3;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// The region's prism from z = −h/2 to h/2 (m), sharp at every edge; `None` when the
/// loops cross or repeat a point (spade refuses the constraint).
pub fn prism(region: &Region, h: f64) -> Option<TriMesh> {
    let loops: Vec<Vec<[f64; 2]>> = region
        .loops
        .iter()
        .enumerate()
        .map(|(i, lp)| {
            let mut lp = lp.clone();
            let ccw = signed_area(&lp) > 0.0;
            if ccw != (i == 0) {
                lp.reverse();
            }
            lp
        })
        .collect();
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::new();
    let mut flat = Vec::new();
    let mut handles = Vec::new();
    for lp in &loops {
        let mut hs = Vec::new();
        for q in lp {
            hs.push(cdt.insert(Point2::new(q[0], q[1])).ok()?);
            flat.push(*q);
        }
        handles.push(hs);
    }
    if cdt.num_vertices() != flat.len() {
        return None;
    }
    for hs in &handles {
        for i in 0..hs.len() {
            let (a, b) = (hs[i], hs[(i + 1) % hs.len()]);
            if !cdt.can_add_constraint(a, b) {
                return None;
            }
            cdt.add_constraint(a, b);
        }
    }
    let mut of_handle = vec![0usize; flat.len()];
    for (i, h) in handles.iter().flatten().enumerate() {
        of_handle[h.index()] = i;
    }
    let n = flat.len();
    let mut positions: Vec<Point3<f64>> = flat
        .iter()
        .map(|q| Point3::new(q[0], q[1], -0.5 * h))
        .collect();
    positions.extend(flat.iter().map(|q| Point3::new(q[0], q[1], 0.5 * h)));
    let mut faces = Vec::new();
    for f in cdt.inner_faces() {
        let [a, b, c] = f.vertices().map(|v| of_handle[v.fix().index()]);
        let centroid = [
            (flat[a][0] + flat[b][0] + flat[c][0]) / 3.0,
            (flat[a][1] + flat[b][1] + flat[c][1]) / 3.0,
        ];
        if region.distance(centroid[0], centroid[1]) >= 0.0 {
            continue;
        }
        // spade's faces run counter-clockwise: as they are for the top, reversed below.
        faces.push([a + n, b + n, c + n]);
        faces.push([a, c, b]);
    }
    let mut start = 0;
    for lp in &loops {
        for i in 0..lp.len() {
            let (p, q) = (start + i, start + (i + 1) % lp.len());
            faces.push([p, q, q + n]);
            faces.push([p, q + n, p + n]);
        }
        start += lp.len();
    }
    Some(TriMesh::new(positions, faces))
}

/// Shoelace area of a closed polyline, m², positive counter-clockwise.
pub fn signed_area(lp: &[[f64; 2]]) -> f64 {
    0.5 * (0..lp.len())
        .map(|i| {
            let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork::mesh::Topology;

    #[test]
    fn a_square_ring_prism_is_a_closed_torus_with_its_volume() {
        let outer = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let hole = vec![[0.3, 0.3], [0.7, 0.3], [0.7, 0.7], [0.3, 0.7]];
        let m = prism(
            &Region {
                loops: vec![outer, hole],
            },
            0.2,
        )
        .unwrap();
        let topo = Topology::new(&m).unwrap();
        assert!(topo.is_closed());
        assert_eq!(topo.genus(), 1);
        assert!(
            (m.volume() - 0.2 * (1.0 - 0.16)).abs() < 1e-12,
            "{}",
            m.volume()
        );
    }
}
