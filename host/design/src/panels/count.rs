//! Reaching the panel count asked for.
//!
//! The segmentation makes the count asked for, but the hard rules of a cuttable
//! panel — a topological disk, no flipped triangle, a simple outline — can raise
//! it (a region that is not a disk is cut into disks, a region whose flattening
//! flips or overlaps is cut in two), and the merge of fragments ([`super::merge`])
//! can lower it. The count is then brought back one step at a time:
//!
//! * **Above the target**, the pair of neighbouring panels whose union is a disk
//!   that flattens within the hard rules is merged, choosing the union with the
//!   smallest stretch score s = max(σ₁, 1/σ₂) (the stretch is a preference, not a
//!   rule: strain compensation and the optimizer take out what a panel starts
//!   with), ties by the longer shared seam. When no pair qualifies, every union of
//!   two neighbours is not a disk (an annulus around a handle or a limb) or its
//!   flattening flips or overlaps: no single merge can lower the count further.
//! * **Below the target**, the panel with the largest stretch score among those
//!   of at least twice the fragment area is cut along its bisector
//!   ([`super::disk::split_region`]); the most stretched panel gains most from a
//!   cut.

use super::disk::{region_topology, RegionTopology};
use super::merge::{neighbours, Merge};
use formwork_mesh::{Topology, TriMesh};

/// Stretch score s = max(σ₁, 1/σ₂) of a flattening with principal stretches in
/// [`min_stretch`, `max_stretch`] (1 for an isometry; dimensionless).
pub fn stretch_score(min_stretch: f64, max_stretch: f64) -> f64 {
    max_stretch.max(1.0 / min_stretch)
}

/// The union of regions `from` and `into` of `labels` (the regions `tops`).
pub fn union_of(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    tops: &[RegionTopology],
    from: usize,
    into: usize,
) -> RegionTopology {
    let mut merged = labels.to_vec();
    for &f in &tops[from].faces {
        merged[f] = into;
    }
    let mut faces: Vec<usize> = tops[from]
        .faces
        .iter()
        .chain(&tops[into].faces)
        .copied()
        .collect();
    faces.sort_unstable();
    region_topology(mesh, topo, &merged, faces)
}

/// The merge of two neighbouring regions of the module doc: among every pair
/// whose union is a disk for which `score` gives a stretch score (`score`
/// flattens the union and returns None when it breaks a hard rule), the smallest
/// score, ties by the longer shared seam and then by the labels. None when no
/// pair qualifies.
pub fn best_merge(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    tops: &[RegionTopology],
    mut score: impl FnMut(&RegionTopology) -> Option<f64>,
) -> Option<Merge> {
    let mut best: Option<(f64, f64, Merge)> = None;
    for (a, top) in tops.iter().enumerate() {
        for (b, shared) in neighbours(mesh, top) {
            if b <= a {
                continue;
            }
            // The smaller region's label goes away; the larger keeps its own.
            let (from, into) = if tops[a].faces.len() < tops[b].faces.len() {
                (a, b)
            } else {
                (b, a)
            };
            let union = union_of(mesh, topo, labels, tops, from, into);
            if !union.is_disk() {
                continue;
            }
            let Some(s) = score(&union) else { continue };
            let better = match &best {
                None => true,
                Some((bs, bl, _)) => s < *bs || (s == *bs && shared > *bl),
            };
            if better {
                best = Some((
                    s,
                    shared,
                    Merge {
                        from,
                        into,
                        faces: union.faces,
                    },
                ));
            }
        }
    }
    best.map(|(_, _, m)| m)
}

/// The region to split when the count is below the target: the largest stretch
/// score among regions of more than one face and of area at least `min_area`
/// (m²), ties by the larger area. `scores[r]` is region r's stretch score.
pub fn worst_panel(
    mesh: &TriMesh,
    tops: &[RegionTopology],
    scores: &[f64],
    min_area: f64,
) -> Option<usize> {
    let area = |t: &RegionTopology| t.faces.iter().map(|&f| mesh.face_area(f)).sum::<f64>();
    let mut best: Option<(f64, f64, usize)> = None;
    for (r, t) in tops.iter().enumerate() {
        let a = area(t);
        if t.faces.len() < 2 || a < min_area {
            continue;
        }
        let key = (scores[r], a);
        if best.is_none_or(|(s, ba, _)| key.0 > s || (key.0 == s && key.1 > ba)) {
            best = Some((key.0, key.1, r));
        }
    }
    best.map(|(_, _, r)| r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panels::disk::region_topologies;
    use formwork_mesh::primitives;

    /// A flat grid in four vertical strips.
    fn strips() -> (TriMesh, Topology, Vec<usize>) {
        let mesh = primitives::grid_square(1.0, 8);
        let topo = Topology::new(&mesh).unwrap();
        let labels = (0..mesh.faces.len())
            .map(|f| {
                let x = mesh.corners(f).iter().map(|p| p.x).sum::<f64>() / 3.0;
                ((x + 0.5) * 4.0).floor().clamp(0.0, 3.0) as usize
            })
            .collect();
        (mesh, topo, labels)
    }

    #[test]
    fn the_least_stretched_union_of_neighbours_is_merged() {
        let (mesh, topo, labels) = strips();
        let tops = region_topologies(&mesh, &topo, &labels, 4);
        // Score a union by its leftmost face, so the pair (2, 3) scores best.
        let m = best_merge(&mesh, &topo, &labels, &tops, |u| {
            let c = mesh.corners(u.faces[0]);
            Some(-c.iter().map(|p| p.x).sum::<f64>())
        })
        .unwrap();
        let mut pair = [m.from, m.into];
        pair.sort_unstable();
        assert_eq!(pair, [2, 3]);
        assert_eq!(m.faces.len(), tops[2].faces.len() + tops[3].faces.len());
    }

    #[test]
    fn no_merge_when_every_union_breaks_a_rule() {
        let (mesh, topo, labels) = strips();
        let tops = region_topologies(&mesh, &topo, &labels, 4);
        let mut tried = 0;
        assert!(best_merge(&mesh, &topo, &labels, &tops, |_| {
            tried += 1;
            None
        })
        .is_none());
        assert_eq!(tried, 3, "three neighbouring pairs of strips");
    }

    #[test]
    fn an_annulus_union_is_never_offered() {
        // A band around a sphere cut into two halves: their union is a ring.
        let mesh = primitives::uv_sphere(0.25, 24, 12);
        let topo = Topology::new(&mesh).unwrap();
        let labels: Vec<usize> = (0..mesh.faces.len())
            .map(|f| {
                let c = mesh.corners(f);
                let z = c.iter().map(|p| p.z).sum::<f64>() / 3.0;
                let x = c.iter().map(|p| p.x).sum::<f64>();
                if z > 0.08 {
                    0
                } else if z < -0.08 {
                    1
                } else {
                    2 + usize::from(x > 0.0)
                }
            })
            .collect();
        let tops = region_topologies(&mesh, &topo, &labels, 4);
        assert!(tops.iter().all(RegionTopology::is_disk));
        let mut offered = Vec::new();
        best_merge(&mesh, &topo, &labels, &tops, |u| {
            offered.push(u.faces.clone());
            None
        });
        let ring: Vec<usize> = (0..labels.len()).filter(|&f| labels[f] >= 2).collect();
        assert!(!offered.contains(&ring));
        assert!(!offered.is_empty());
    }

    #[test]
    fn the_most_stretched_large_panel_is_split() {
        let (mesh, topo, labels) = strips();
        let tops = region_topologies(&mesh, &topo, &labels, 4);
        let quarter = mesh.area() / 4.0;
        assert_eq!(
            worst_panel(&mesh, &tops, &[1.0, 1.3, 1.1, 1.3], 0.5 * quarter),
            Some(1)
        );
        assert_eq!(worst_panel(&mesh, &tops, &[1.0; 4], 2.0 * quarter), None);
    }

    #[test]
    fn stretch_score_is_symmetric_in_stretch_and_shrink() {
        assert_eq!(stretch_score(1.0, 1.25), 1.25);
        assert_eq!(stretch_score(0.8, 1.1), 1.25);
    }
}
