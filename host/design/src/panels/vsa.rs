//! Variational shape approximation with the L²,¹ metric (Cohen-Steiner et al. 2004).
//!
//! A proxy is a unit normal Nᵢ; the error of face f against it is
//! E(f, Nᵢ) = a_f·‖n_f − Nᵢ‖² (a_f its area in m², n_f its unit normal), so a region's
//! error is in m² and the normalized total ε = Σ E / Σ a_f is dimensionless, in [0, 4].
//!
//! * Partition: every proxy floods from its seed face; a priority queue holds
//!   (E(f, Nᵢ), f, i) for faces next to region i and always grows the cheapest.
//! * Fitting: Nᵢ = normalize(Σ_{f∈Rᵢ} a_f n_f), the L²,¹ optimum. A region whose
//!   normals cancel (a closed box caught by one proxy) keeps its previous normal,
//!   which is where naive implementations fail on CAD cubes.
//! * Seeds: the face of each region with the smallest error against its proxy.
//! * Insertion: a new proxy is seeded at the worst face of the worst region (of the
//!   worst k/8 regions, once there are k ≥ 16, which keeps the build near-linear).
//! * Teleporting: the adjacent pair whose merge costs least is merged and its proxy
//!   moved to the worst region, kept only if the total error drops.
//!
//! Ties are broken by face index, so the result is deterministic.

mod proxies;

use formwork_mesh::{Topology, TriMesh};
use nalgebra::Vector3;
use proxies::{insert_proxies, teleport};
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// How many regions the segmentation aims for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// Exactly this many regions (before disk enforcement raises it).
    Count(usize),
    /// The fewest regions whose normalized L²,¹ error ε is at most this (dimensionless).
    Error(f64),
}

/// Tunables of the VSA.
#[derive(Clone, Debug)]
pub struct VsaParams {
    /// Count or error target.
    pub target: Target,
    /// Lloyd iterations after each proxy insertion (default 6).
    pub insertion_iterations: usize,
    /// Lloyd iterations once the count is reached, and per teleport (default 30).
    pub lloyd_iterations: usize,
    /// Teleport attempts once the target is reached (default 8).
    pub teleports: usize,
    /// Upper bound on the count in error mode (default 200).
    pub max_regions: usize,
}

impl Default for VsaParams {
    fn default() -> Self {
        Self {
            target: Target::Error(0.05),
            insertion_iterations: 6,
            lloyd_iterations: 30,
            teleports: 8,
            max_regions: 200,
        }
    }
}

/// A partition of the faces into regions with one proxy normal each.
#[derive(Clone, Debug, PartialEq)]
pub struct Partition {
    /// Region of every face.
    pub labels: Vec<usize>,
    /// Proxy unit normal of every region.
    pub proxies: Vec<Vector3<f64>>,
}

/// Face data the metric needs.
pub(crate) struct FaceData {
    pub normals: Vec<Vector3<f64>>,
    pub areas: Vec<f64>,
}

impl FaceData {
    pub fn new(mesh: &TriMesh) -> Self {
        let n = mesh.faces.len();
        Self {
            normals: (0..n).map(|f| mesh.face_normal(f)).collect(),
            areas: (0..n).map(|f| mesh.face_area(f)).collect(),
        }
    }

    /// E(f, N) = a_f ‖n_f − N‖², m².
    pub fn error(&self, f: usize, proxy: &Vector3<f64>) -> f64 {
        self.areas[f] * (self.normals[f] - proxy).norm_squared()
    }
}

/// A totally ordered f64 for the priority queue.
#[derive(Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// Floods every proxy from its seed; faces unreachable from any seed stay `usize::MAX`.
fn flood(
    topo: &Topology,
    data: &FaceData,
    seeds: &[usize],
    proxies: &[Vector3<f64>],
) -> Vec<usize> {
    let nf = data.areas.len();
    let mut labels = vec![usize::MAX; nf];
    let mut heap = BinaryHeap::new();
    for (i, &s) in seeds.iter().enumerate() {
        heap.push(Reverse((Key(f64::NEG_INFINITY), s, i)));
    }
    while let Some(Reverse((_, f, i))) = heap.pop() {
        if labels[f] != usize::MAX {
            continue;
        }
        labels[f] = i;
        for e in 0..3 {
            if let Some(g) = topo.face_neighbor(f, e) {
                if labels[g] == usize::MAX {
                    heap.push(Reverse((Key(data.error(g, &proxies[i])), g, i)));
                }
            }
        }
    }
    labels
}

/// The L²,¹-optimal normal of each region; a region whose normals cancel keeps `old`.
fn fit(data: &FaceData, labels: &[usize], old: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let mut sum = vec![Vector3::zeros(); old.len()];
    let mut area = vec![0.0; old.len()];
    for (f, &r) in labels.iter().enumerate() {
        sum[r] += data.areas[f] * data.normals[f];
        area[r] += data.areas[f];
    }
    sum.iter()
        .zip(&area)
        .zip(old)
        .map(|((s, &a), o)| {
            if s.norm() > 1e-6 * a {
                s.normalize()
            } else {
                *o
            }
        })
        .collect()
}

/// Error of every region, m².
pub(crate) fn region_errors(data: &FaceData, p: &Partition) -> Vec<f64> {
    let mut e = vec![0.0; p.proxies.len()];
    for (f, &r) in p.labels.iter().enumerate() {
        e[r] += data.error(f, &p.proxies[r]);
    }
    e
}

/// Normalized total error ε = Σ E / Σ a (dimensionless).
pub fn normalized_error(mesh: &TriMesh, p: &Partition) -> f64 {
    let data = FaceData::new(mesh);
    region_errors(&data, p).iter().sum::<f64>() / data.areas.iter().sum::<f64>()
}

/// Per region, the face with the smallest (`best`) or largest error, ties by index.
fn extreme_faces(data: &FaceData, p: &Partition, best: bool) -> Vec<usize> {
    let mut pick: Vec<Option<(f64, usize)>> = vec![None; p.proxies.len()];
    for (f, &r) in p.labels.iter().enumerate() {
        let e = data.error(f, &p.proxies[r]);
        let better = match pick[r] {
            None => true,
            Some((b, _)) => (best && e < b) || (!best && e > b),
        };
        if better {
            pick[r] = Some((e, f));
        }
    }
    pick.into_iter().map(|x| x.map_or(0, |(_, f)| f)).collect()
}

/// Lloyd iterations from the given seeds and proxies until the partition repeats.
/// Faces no seed can reach (another component) get a proxy of their own.
fn lloyd(
    topo: &Topology,
    data: &FaceData,
    mut seeds: Vec<usize>,
    mut proxies: Vec<Vector3<f64>>,
    iterations: usize,
) -> Partition {
    let mut last: Option<Vec<usize>> = None;
    for _ in 0..iterations.max(1) {
        let mut labels = flood(topo, data, &seeds, &proxies);
        while let Some(f) = labels.iter().position(|&l| l == usize::MAX) {
            seeds.push(f);
            proxies.push(data.normals[f]);
            labels = flood(topo, data, &seeds, &proxies);
        }
        proxies = fit(data, &labels, &proxies);
        let p = drop_empty(Partition {
            labels,
            proxies: proxies.clone(),
        });
        proxies.clone_from(&p.proxies);
        seeds = extreme_faces(data, &p, true);
        if last.as_ref() == Some(&p.labels) {
            return p;
        }
        last = Some(p.labels);
    }
    let labels = flood(topo, data, &seeds, &proxies);
    let proxies = fit(data, &labels, &proxies);
    drop_empty(Partition { labels, proxies })
}

/// Removes regions without faces (a seed taken by another proxy first).
fn drop_empty(p: Partition) -> Partition {
    let mut used = vec![false; p.proxies.len()];
    for &r in &p.labels {
        used[r] = true;
    }
    let mut new_index = vec![usize::MAX; used.len()];
    let mut proxies = Vec::new();
    for (r, &u) in used.iter().enumerate() {
        if u {
            new_index[r] = proxies.len();
            proxies.push(p.proxies[r]);
        }
    }
    Partition {
        labels: p.labels.iter().map(|&r| new_index[r]).collect(),
        proxies,
    }
}

/// Segments `mesh` into near-planar regions (each connected: flooding grows from a
/// seed through face neighbours).
pub fn segment(mesh: &TriMesh, topo: &Topology, params: &VsaParams) -> Partition {
    let data = FaceData::new(mesh);
    let total_area: f64 = data.areas.iter().sum();
    let iters = params.lloyd_iterations;
    let quick = params.insertion_iterations;
    let mut p = lloyd(topo, &data, vec![0], vec![data.normals[0]], quick);
    let done = |p: &Partition| match params.target {
        Target::Count(n) => p.proxies.len() >= n.max(1),
        Target::Error(e) => {
            p.proxies.len() >= params.max_regions
                || region_errors(&data, p).iter().sum::<f64>() <= e * total_area
        }
    };
    while !done(&p) {
        // One proxy at a time while few, then batches of an eighth of the count, never
        // past a requested count.
        let k = p.proxies.len();
        let mut batch = (k / 8).max(1);
        if let Target::Count(n) = params.target {
            batch = batch.min(n - k);
        }
        let next = insert_proxies(topo, &data, &p, batch, quick);
        if next.proxies.len() <= p.proxies.len() {
            break;
        }
        p = next;
    }
    p = lloyd(
        topo,
        &data,
        extreme_faces(&data, &p, true),
        p.proxies,
        iters,
    );
    for _ in 0..params.teleports {
        match teleport(topo, &data, &p, iters) {
            Some(q) => p = q,
            None => break,
        }
    }
    p
}

#[cfg(test)]
mod tests;
