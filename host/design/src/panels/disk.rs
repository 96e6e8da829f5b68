//! Topology of the regions of a face labelling, and splitting of the regions that are
//! not topological disks.
//!
//! A region's boundary half-edges are those whose twin lies in another region (or that
//! have no twin, on an open mesh). With F faces, B boundary half-edges and V distinct
//! vertices, the region has E = (3F + B)/2 edges and Euler characteristic
//! χ = V − E + F = 2 − 2g − b. It is a disk when it is edge-connected, χ = 1, it has
//! one boundary loop, and no vertex starts two boundary half-edges (the region would
//! touch itself there, a pinch that no flat panel can have).

use crate::model::Panel;
use formwork_mesh::{MeshError, Topology, TriMesh};
use nalgebra::Point3;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};

/// The topology of a flat panel's own triangulation (its 2-D coordinates lifted to
/// z = 0): its boundary loops in local indices and its Euler characteristic.
pub fn panel_topology(panel: &Panel) -> Result<Topology, MeshError> {
    let lifted = TriMesh::new(
        panel
            .vertices_2d
            .iter()
            .map(|q| Point3::new(q[0], q[1], 0.0))
            .collect(),
        panel.triangles.clone(),
    );
    Topology::new(&lifted)
}

/// A boundary half-edge of a region: from `from` to `to`, with the region across it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoundaryEdge {
    /// Start vertex (global index).
    pub from: usize,
    /// End vertex (global index).
    pub to: usize,
    /// Region on the other side; `None` on an open boundary of the mesh.
    pub across: Option<usize>,
}

/// The topology of one region.
#[derive(Clone, Debug)]
pub struct RegionTopology {
    /// Faces of the region, ascending.
    pub faces: Vec<usize>,
    /// Distinct vertices, ascending.
    pub vertices: Vec<usize>,
    /// Boundary loops, each a cycle of boundary half-edges in face-edge order
    /// (counter-clockwise around the region, seen from outside). Empty when the
    /// boundary is not a set of simple loops (see `pinched`).
    pub loops: Vec<Vec<BoundaryEdge>>,
    /// True when some vertex starts more than one boundary half-edge.
    pub pinched: bool,
    /// Number of edge-connected components.
    pub components: usize,
    /// Euler characteristic V − E + F.
    pub euler: i64,
}

impl RegionTopology {
    /// True for a topological disk (see the module doc).
    pub fn is_disk(&self) -> bool {
        self.components == 1 && !self.pinched && self.loops.len() == 1 && self.euler == 1
    }
}

/// Topology of every region `0..count` of `labels`.
pub fn region_topologies(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    count: usize,
) -> Vec<RegionTopology> {
    let mut faces = vec![Vec::new(); count];
    for (f, &r) in labels.iter().enumerate() {
        faces[r].push(f);
    }
    faces
        .into_iter()
        .map(|fs| region_topology(mesh, topo, labels, fs))
        .collect()
}

/// Topology of the region made of `faces` (ascending) under `labels`.
pub fn region_topology(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    faces: Vec<usize>,
) -> RegionTopology {
    let mut vertices: Vec<usize> = faces.iter().flat_map(|&f| mesh.faces[f]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    let mut outgoing: BTreeMap<usize, Vec<BoundaryEdge>> = BTreeMap::new();
    let mut boundary = 0usize;
    for &f in &faces {
        for i in 0..3 {
            let g = topo.face_neighbor(f, i);
            let across = g.map(|g| labels[g]);
            if across == Some(labels[f]) {
                continue;
            }
            boundary += 1;
            let face = mesh.faces[f];
            let e = BoundaryEdge {
                from: face[i],
                to: face[(i + 1) % 3],
                across,
            };
            outgoing.entry(e.from).or_default().push(e);
        }
    }
    let pinched = outgoing.values().any(|v| v.len() > 1);
    let mut loops = Vec::new();
    if !pinched {
        let mut used = BTreeMap::new();
        for &start in outgoing.keys() {
            if used.contains_key(&start) {
                continue;
            }
            let mut lp = Vec::new();
            let mut v = start;
            while used.insert(v, ()).is_none() {
                let e = outgoing[&v][0];
                lp.push(e);
                v = e.to;
            }
            loops.push(lp);
        }
    }
    let euler =
        vertices.len() as i64 - ((3 * faces.len() + boundary) / 2) as i64 + faces.len() as i64;
    let components = count_components(topo, labels, &faces);
    RegionTopology {
        faces,
        vertices,
        loops,
        pinched,
        components,
        euler,
    }
}

fn count_components(topo: &Topology, labels: &[usize], faces: &[usize]) -> usize {
    let mut seen = std::collections::BTreeSet::new();
    let mut components = 0;
    for &f0 in faces {
        if !seen.insert(f0) {
            continue;
        }
        components += 1;
        let mut stack = vec![f0];
        while let Some(f) = stack.pop() {
            for i in 0..3 {
                if let Some(g) = topo.face_neighbor(f, i) {
                    if labels[g] == labels[f0] && seen.insert(g) {
                        stack.push(g);
                    }
                }
            }
        }
    }
    components
}

/// Geodesic-ish distance between face centroids inside one region, from `sources`
/// (Dijkstra over face adjacency with centroid-to-centroid lengths, m). Returns the
/// distance and the source index that reached each face (`usize::MAX`: unreached).
fn region_distances(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    region: usize,
    sources: &[usize],
) -> (Vec<f64>, Vec<usize>) {
    let nf = mesh.faces.len();
    let centroid = |f: usize| {
        let [a, b, c] = mesh.corners(f);
        (a.coords + b.coords + c.coords) / 3.0
    };
    let mut dist = vec![f64::INFINITY; nf];
    let mut owner = vec![usize::MAX; nf];
    let mut heap = BinaryHeap::new();
    for (k, &s) in sources.iter().enumerate() {
        dist[s] = 0.0;
        owner[s] = k;
        heap.push(Reverse((0u64, s, k)));
    }
    while let Some(Reverse((d, f, k))) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[f] || owner[f] != k {
            continue;
        }
        for i in 0..3 {
            let Some(g) = topo.face_neighbor(f, i) else {
                continue;
            };
            if labels[g] != region {
                continue;
            }
            let nd = d + (centroid(g) - centroid(f)).norm();
            if nd < dist[g] {
                dist[g] = nd;
                owner[g] = k;
                // Non-negative f64 bit patterns order like the values.
                heap.push(Reverse((nd.to_bits(), g, k)));
            }
        }
    }
    (dist, owner)
}

/// Splits region `region` in two along the bisector of its two mutually farthest faces
/// (a double sweep); the new part gets label `new_label`. Both parts are connected
/// (every face joins its seed through its shortest-path parent, which has its label).
/// Returns false when the region has a single face.
pub fn split_region(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &mut [usize],
    region: usize,
    new_label: usize,
) -> bool {
    let Some(first) = labels.iter().position(|&l| l == region) else {
        return false;
    };
    let farthest = |from: usize, labels: &[usize]| {
        let (d, _) = region_distances(mesh, topo, labels, region, &[from]);
        let mut best = from;
        for (f, &x) in d.iter().enumerate() {
            if x.is_finite() && x > d[best] {
                best = f;
            }
        }
        best
    };
    let a = farthest(first, labels);
    let b = farthest(a, labels);
    if a == b {
        return false;
    }
    let (_, owner) = region_distances(mesh, topo, labels, region, &[a, b]);
    for (f, l) in labels.iter_mut().enumerate() {
        if *l == region && owner[f] == 1 {
            *l = new_label;
        }
    }
    true
}

/// Splits every non-disk region until all regions are disks; returns the new count.
///
/// Each split removes at least one face from a region, so this terminates; a region of
/// one triangle is always a disk.
pub fn enforce_disks(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &mut [usize],
    mut count: usize,
) -> usize {
    loop {
        let tops = region_topologies(mesh, topo, labels, count);
        let bad: Vec<usize> = (0..count).filter(|&r| !tops[r].is_disk()).collect();
        if bad.is_empty() {
            return count;
        }
        for r in bad {
            if tops[r].components > 1 {
                split_components(topo, labels, &tops[r].faces, &mut count);
            } else if split_region(mesh, topo, labels, r, count) {
                count += 1;
            }
        }
    }
}

/// Gives every edge-connected component after the first of a region its own label.
fn split_components(topo: &Topology, labels: &mut [usize], faces: &[usize], count: &mut usize) {
    let region = labels[faces[0]];
    let mut seen = std::collections::BTreeSet::new();
    let mut first = true;
    for &f0 in faces {
        if !seen.insert(f0) {
            continue;
        }
        let label = if first { region } else { *count };
        if !first {
            *count += 1;
        }
        first = false;
        let mut stack = vec![f0];
        while let Some(f) = stack.pop() {
            labels[f] = label;
            for i in 0..3 {
                if let Some(g) = topo.face_neighbor(f, i) {
                    if labels[g] == region && seen.insert(g) {
                        stack.push(g);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_mesh::primitives;

    #[test]
    fn whole_torus_is_not_a_disk_and_splits_into_disks() {
        let mesh = primitives::torus(0.3, 0.1, 24, 12);
        let topo = Topology::new(&mesh).unwrap();
        let mut labels = vec![0; mesh.faces.len()];
        let t = region_topologies(&mesh, &topo, &labels, 1);
        assert_eq!(t[0].euler, 0);
        assert!(!t[0].is_disk());
        let n = enforce_disks(&mesh, &topo, &mut labels, 1);
        assert!(n >= 2);
        for t in region_topologies(&mesh, &topo, &labels, n) {
            assert!(t.is_disk(), "χ = {}, loops = {}", t.euler, t.loops.len());
        }
    }

    #[test]
    fn band_around_a_sphere_is_a_ring_not_a_disk() {
        let mesh = primitives::uv_sphere(0.25, 24, 12);
        let topo = Topology::new(&mesh).unwrap();
        let labels: Vec<usize> = (0..mesh.faces.len())
            .map(|f| {
                let z = mesh.corners(f).iter().map(|p| p.z).sum::<f64>() / 3.0;
                usize::from(z.abs() < 0.08)
            })
            .collect();
        let t = region_topologies(&mesh, &topo, &labels, 2);
        assert_eq!(t[1].loops.len(), 2);
        assert_eq!(t[1].euler, 0);
        assert!(!t[1].is_disk());
    }
}
