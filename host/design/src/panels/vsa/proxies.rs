//! Changing the proxies of a partition: inserting new ones at the worst faces of
//! the worst regions, and teleporting (merging the adjacent pair that costs least
//! and reseeding its proxy in the worst region, kept only if the error drops).

use super::{extreme_faces, fit, lloyd, region_errors, FaceData, Partition};
use formwork_mesh::Topology;
use nalgebra::Vector3;

/// Adds one proxy in each of the `n` worst regions, at the region's worst face, and
/// re-runs Lloyd. A new seed is never an existing seed; among equally bad faces it
/// takes the one whose normal differs most from the region's seed face (on a box, the
/// next side).
pub(super) fn insert_proxies(
    topo: &Topology,
    data: &FaceData,
    p: &Partition,
    n: usize,
    iterations: usize,
) -> Partition {
    let errors = region_errors(data, p);
    let mut order: Vec<usize> = (0..errors.len()).collect();
    order.sort_by(|&a, &b| errors[b].total_cmp(&errors[a]).then(a.cmp(&b)));
    let chosen = &order[..n.min(order.len())];
    let mut seeds = extreme_faces(data, p, true);
    let mut is_seed = vec![false; data.areas.len()];
    for &s in &seeds {
        is_seed[s] = true;
    }
    let mut pick: Vec<Option<(f64, f64, usize)>> = vec![None; errors.len()];
    for (f, &r) in p.labels.iter().enumerate() {
        if is_seed[f] || !chosen.contains(&r) {
            continue;
        }
        let e = data.error(f, &p.proxies[r]);
        let d = (data.normals[f] - data.normals[seeds[r]]).norm_squared();
        let better = match pick[r] {
            None => true,
            Some((be, bd, _)) => e > be * (1.0 + 1e-12) || (e >= be * (1.0 - 1e-12) && d > bd),
        };
        if better {
            pick[r] = Some((e, d, f));
        }
    }
    let mut proxies = p.proxies.clone();
    let mut added = false;
    for &r in chosen {
        if let Some((_, _, face)) = pick[r] {
            seeds.push(face);
            proxies.push(data.normals[face]);
            added = true;
        }
    }
    if !added {
        return p.clone();
    }
    lloyd(topo, data, seeds, proxies, iterations)
}

fn argmax(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, x) in v.iter().enumerate() {
        if *x > v[best] {
            best = i;
        }
    }
    best
}

/// The adjacent region pair (i < j) whose merge increases the error least, and that
/// increase (m²).
fn cheapest_merge(topo: &Topology, data: &FaceData, p: &Partition) -> Option<(usize, usize, f64)> {
    let k = p.proxies.len();
    let mut pairs = std::collections::BTreeSet::new();
    for (f, &r) in p.labels.iter().enumerate() {
        for e in 0..3 {
            if let Some(g) = topo.face_neighbor(f, e) {
                let s = p.labels[g];
                if s != r {
                    pairs.insert((r.min(s), r.max(s)));
                }
            }
        }
    }
    let mut sums = vec![Vector3::zeros(); k];
    for (f, &r) in p.labels.iter().enumerate() {
        sums[r] += data.areas[f] * data.normals[f];
    }
    let errors = region_errors(data, p);
    let mut best: Option<(usize, usize, f64)> = None;
    for (i, j) in pairs {
        let s: Vector3<f64> = sums[i] + sums[j];
        let Some(n) = s.try_normalize(1e-12) else {
            continue;
        };
        let merged: f64 = p
            .labels
            .iter()
            .enumerate()
            .filter(|(_, &r)| r == i || r == j)
            .map(|(f, _)| data.error(f, &n))
            .sum();
        let cost = merged - errors[i] - errors[j];
        if best.is_none_or(|(_, _, c)| cost < c) {
            best = Some((i, j, cost));
        }
    }
    best
}

/// Tries to move the proxy of a cheaply mergeable pair into the worst region.
pub(super) fn teleport(
    topo: &Topology,
    data: &FaceData,
    p: &Partition,
    iterations: usize,
) -> Option<Partition> {
    let (i, j, cost) = cheapest_merge(topo, data, p)?;
    let errors = region_errors(data, p);
    let worst = argmax(&errors);
    if cost >= 0.5 * errors[worst] || worst == i || worst == j {
        return None;
    }
    // Merge j into i, drop proxy j, then seed a new proxy in the worst region.
    let labels: Vec<usize> = p
        .labels
        .iter()
        .map(|&r| {
            let r = if r == j { i } else { r };
            if r > j {
                r - 1
            } else {
                r
            }
        })
        .collect();
    let mut proxies = p.proxies.clone();
    proxies.remove(j);
    let merged = Partition {
        proxies: fit(data, &labels, &proxies),
        labels,
    };
    let merged = lloyd(
        topo,
        data,
        extreme_faces(data, &merged, true),
        merged.proxies.clone(),
        iterations,
    );
    let candidate = insert_proxies(topo, data, &merged, 1, iterations);
    let before: f64 = errors.iter().sum();
    let after: f64 = region_errors(data, &candidate).iter().sum();
    (after < before * (1.0 - 1e-9) && candidate.proxies.len() == p.proxies.len())
        .then_some(candidate)
}
