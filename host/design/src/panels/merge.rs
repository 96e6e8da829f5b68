//! Merging of panels too small to cut and sew.
//!
//! The split cascade of the panel stage cuts a region that fails its flattening
//! checks along a bisector, and the disk enforcement cuts a region at a pinch or
//! into its components; on strongly curved models that leaves fragments of a few
//! triangles beside panels of hundreds: pieces a few centimetres across that
//! nobody would cut, and each a seam loop to sew. A panel whose area is below a fraction of the surface area is merged into
//! a neighbour when their union is still a disk that passes the same flattening
//! checks as every panel; neighbours are tried by the length of the seam they
//! share, longest first (the union's boundary is then shortest). Regions are
//! visited smallest first, one merge at a time, so the result does not depend on
//! the order of the labels. A fragment that no neighbour can take stays.

use super::count::union_of;
use super::disk::RegionTopology;
use formwork_mesh::{Topology, TriMesh};

/// Region `from` merged into region `into`; their union has faces `faces`.
#[derive(Clone, Debug, PartialEq)]
pub struct Merge {
    /// The small region, whose label goes away.
    pub from: usize,
    /// The neighbour that takes its faces.
    pub into: usize,
    /// Faces of the union, ascending.
    pub faces: Vec<usize>,
}

/// Surface area of a region's faces, m².
fn area(mesh: &TriMesh, top: &RegionTopology) -> f64 {
    top.faces.iter().map(|&f| mesh.face_area(f)).sum()
}

/// The neighbours of a region with the length of seam each shares with it (m),
/// longest first, ties by label.
pub fn neighbours(mesh: &TriMesh, top: &RegionTopology) -> Vec<(usize, f64)> {
    let mut shared: Vec<(usize, f64)> = Vec::new();
    for e in top.loops.iter().flatten() {
        let Some(n) = e.across else { continue };
        let len = (mesh.positions[e.to] - mesh.positions[e.from]).norm();
        match shared.iter_mut().find(|(m, _)| *m == n) {
            Some((_, l)) => *l += len,
            None => shared.push((n, len)),
        }
    }
    shared.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    shared
}

/// The first merge of the module doc's order among the regions `tops` of
/// `labels`: a region of area below `min_area` (m²) and a neighbour whose union
/// is a disk for which `fits` holds (`fits` flattens and checks it). None when
/// no small region can be merged.
pub fn find_merge(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    tops: &[RegionTopology],
    min_area: f64,
    mut fits: impl FnMut(&RegionTopology) -> bool,
) -> Option<Merge> {
    let mut small: Vec<(f64, usize)> = tops
        .iter()
        .enumerate()
        .map(|(r, t)| (area(mesh, t), r))
        .filter(|&(a, _)| a < min_area)
        .collect();
    small.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (_, from) in small {
        for (into, _) in neighbours(mesh, &tops[from]) {
            let union = union_of(mesh, topo, labels, tops, from, into);
            if union.is_disk() && fits(&union) {
                return Some(Merge {
                    from,
                    into,
                    faces: union.faces,
                });
            }
        }
    }
    None
}

/// Applies `m` to `labels` of `count` regions: `from`'s faces join `into`, and
/// the last label takes `from`'s place so labels stay `0..count − 1`. Returns
/// the new count.
pub fn apply(labels: &mut [usize], m: &Merge, count: usize) -> usize {
    let last = count - 1;
    for l in labels.iter_mut() {
        if *l == m.from {
            *l = m.into;
        }
    }
    if m.from != last {
        for l in labels.iter_mut() {
            if *l == last {
                *l = m.from;
            }
        }
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panels::disk::region_topologies;
    use formwork_mesh::primitives;

    /// A flat grid labelled in two halves, with one corner triangle of the left
    /// half given a third label.
    fn grid_with_fragment() -> (TriMesh, Topology, Vec<usize>) {
        let mesh = primitives::grid_square(1.0, 8);
        let topo = Topology::new(&mesh).unwrap();
        let mut labels: Vec<usize> = (0..mesh.faces.len())
            .map(|f| {
                let x = mesh.corners(f).iter().map(|p| p.x).sum::<f64>() / 3.0;
                usize::from(x > 0.0)
            })
            .collect();
        let corner = (0..mesh.faces.len())
            .min_by(|&a, &b| {
                let key = |f: usize| {
                    let c = mesh.corners(f);
                    c.iter().map(|p| p.x + p.y).sum::<f64>()
                };
                key(a).total_cmp(&key(b))
            })
            .unwrap();
        labels[corner] = 2;
        (mesh, topo, labels)
    }

    #[test]
    fn a_fragment_joins_the_neighbour_it_shares_most_seam_with() {
        let (mesh, topo, mut labels) = grid_with_fragment();
        let tops = region_topologies(&mesh, &topo, &labels, 3);
        let fragment = tops[2].faces.clone();
        let min_area = 0.01 * mesh.area();
        let m = find_merge(&mesh, &topo, &labels, &tops, min_area, |_| true).unwrap();
        assert_eq!((m.from, m.into), (2, 0));
        assert_eq!(m.faces.len(), tops[0].faces.len() + 1);
        let count = apply(&mut labels, &m, 3);
        assert_eq!(count, 2);
        assert!(fragment.iter().all(|&f| labels[f] == 0));
        let after = region_topologies(&mesh, &topo, &labels, count);
        assert!(after.iter().all(RegionTopology::is_disk));
        assert!(find_merge(&mesh, &topo, &labels, &after, min_area, |_| true).is_none());
    }

    #[test]
    fn a_fragment_no_neighbour_can_take_stays() {
        let (mesh, topo, labels) = grid_with_fragment();
        let tops = region_topologies(&mesh, &topo, &labels, 3);
        let mut tried = 0;
        let m = find_merge(&mesh, &topo, &labels, &tops, 0.01 * mesh.area(), |_| {
            tried += 1;
            false
        });
        assert!(m.is_none());
        assert_eq!(tried, 1, "the corner triangle borders the left half alone");
    }

    #[test]
    fn regions_above_the_bound_are_left_alone() {
        let (mesh, topo, labels) = grid_with_fragment();
        let tops = region_topologies(&mesh, &topo, &labels, 3);
        let tiny = 0.1 * mesh.face_area(tops[2].faces[0]);
        assert!(find_merge(&mesh, &topo, &labels, &tops, tiny, |_| true).is_none());
    }

    #[test]
    fn the_last_label_fills_the_gap() {
        let mut labels = vec![0, 1, 2, 3, 3, 1];
        let m = Merge {
            from: 1,
            into: 0,
            faces: vec![0, 1, 5],
        };
        assert_eq!(apply(&mut labels, &m, 4), 3);
        assert_eq!(labels, [0, 0, 2, 1, 1, 0]);
    }
}
