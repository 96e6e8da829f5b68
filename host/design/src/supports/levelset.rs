//! Level-set loops of a height function on a closed triangle mesh, their
//! tracking from level to level (the arcs of the Reeb graph), and their
//! snapping to closed mesh-edge loops.
//!
//! With per-vertex heights h and a level c, a face is crossed when its corners
//! lie on both sides (h ≥ c counts as above); it then holds exactly two crossed
//! edges, and the crossed edges chain face to face into closed loops. A loop's
//! point on edge (a, b) is the linear interpolation where h = c.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

use formwork_mesh::TriMesh;

/// One closed loop of a level set.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelLoop {
    /// The crossed edges in order around the loop, each as (below, above).
    pub edges: Vec<(usize, usize)>,
    /// Length of the polygon through the crossing points, m.
    pub length_m: f64,
    /// Mean of the crossing points, m.
    pub centroid: Point3<f64>,
}

fn key(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

/// The loops of the level set h = `level` of `mesh` (heights `h`, one per vertex).
pub fn level_loops(mesh: &TriMesh, h: &[f64], level: f64) -> Vec<LevelLoop> {
    let above = |v: usize| h[v] >= level;
    let mut edge_faces: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    let mut face_edges: HashMap<usize, [(usize, usize); 2]> = HashMap::new();
    for (f, tri) in mesh.faces.iter().enumerate() {
        let crossed: Vec<(usize, usize)> = (0..3)
            .map(|i| (tri[i], tri[(i + 1) % 3]))
            .filter(|&(a, b)| above(a) != above(b))
            .map(|(a, b)| key(a, b))
            .collect();
        if let [e0, e1] = crossed[..] {
            face_edges.insert(f, [e0, e1]);
            edge_faces.entry(e0).or_default().push(f);
            edge_faces.entry(e1).or_default().push(f);
        }
    }
    let point = |(a, b): (usize, usize)| {
        let t = (level - h[a]) / (h[b] - h[a]);
        mesh.positions[a] + (mesh.positions[b] - mesh.positions[a]) * t
    };
    let mut starts: Vec<(usize, usize)> = edge_faces.keys().copied().collect();
    starts.sort_unstable();
    let mut seen: HashMap<(usize, usize), ()> = HashMap::new();
    let mut loops = Vec::new();
    for start in starts {
        if seen.contains_key(&start) {
            continue;
        }
        let mut chain = vec![start];
        seen.insert(start, ());
        let mut prev_face = usize::MAX;
        let mut edge = start;
        let closed = loop {
            let Some(&f) = edge_faces[&edge].iter().find(|&&f| f != prev_face) else {
                break false;
            };
            let [e0, e1] = face_edges[&f];
            let next = if e0 == edge { e1 } else { e0 };
            if next == start {
                break true;
            }
            if seen.insert(next, ()).is_some() {
                break false;
            }
            chain.push(next);
            prev_face = f;
            edge = next;
        };
        if !closed || chain.len() < 3 {
            continue;
        }
        let pts: Vec<Point3<f64>> = chain.iter().map(|&e| point(e)).collect();
        let n = pts.len();
        let length_m = (0..n).map(|i| (pts[(i + 1) % n] - pts[i]).norm()).sum();
        let centroid = Point3::from(pts.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n as f64);
        let edges = chain
            .into_iter()
            .map(|(a, b)| if above(a) { (b, a) } else { (a, b) })
            .collect();
        loops.push(LevelLoop {
            edges,
            length_m,
            centroid,
        });
    }
    loops
}

/// A loop tracked through consecutive levels: (level index, loop) pairs.
pub type Arc = Vec<(usize, LevelLoop)>;

/// Chains the loops of consecutive levels into arcs: a loop continues the loop
/// of the previous level when each is the other's nearest (by centroid).
/// Splits and merges end arcs and start new ones, as in a Reeb graph.
pub fn track_arcs(levels: Vec<Vec<LevelLoop>>) -> Vec<Arc> {
    let mut arcs: Vec<Arc> = Vec::new();
    let mut open: Vec<(usize, usize)> = Vec::new(); // (arc, loop index in the previous level)
    let mut prev: Vec<LevelLoop> = Vec::new();
    for (k, cur) in levels.into_iter().enumerate() {
        let nearest = |from: &LevelLoop, to: &[LevelLoop]| {
            (0..to.len()).min_by(|&a, &b| {
                (to[a].centroid - from.centroid)
                    .norm()
                    .total_cmp(&(to[b].centroid - from.centroid).norm())
            })
        };
        let mut next_open = Vec::new();
        for (j, l) in cur.iter().enumerate() {
            let link = nearest(l, &prev)
                .filter(|&i| nearest(&prev[i], &cur) == Some(j))
                .and_then(|i| open.iter().find(|o| o.1 == i).map(|o| o.0));
            let arc = match link {
                Some(a) => a,
                None => {
                    arcs.push(Vec::new());
                    arcs.len() - 1
                }
            };
            arcs[arc].push((k, l.clone()));
            next_open.push((arc, j));
        }
        open = next_open;
        prev = cur;
    }
    arcs
}

/// The necks of an arc: loops whose length is a local minimum and at least a
/// fraction `depth` below the longest loop on each side of it.
pub fn necks(arc: &Arc, depth: f64) -> Vec<&LevelLoop> {
    let len: Vec<f64> = arc.iter().map(|(_, l)| l.length_m).collect();
    (1..len.len().saturating_sub(1))
        .filter(|&i| len[i] <= len[i - 1] && len[i] < len[i + 1])
        .filter(|&i| {
            let before = len[..i].iter().copied().fold(0.0, f64::max);
            let after = len[i + 1..].iter().copied().fold(0.0, f64::max);
            len[i] <= (1.0 - depth) * before.min(after)
        })
        .map(|i| &arc[i].1)
        .collect()
}

/// The closed mesh-edge loop nearest a level loop: on each crossed edge the
/// endpoint closer to the level, consecutive repeats and back-and-forth steps
/// removed, and every excursion that returns to a vertex cut off, so the result
/// is a simple cycle (consecutive vertices share a face, hence an edge). With
/// repeats merged, the walk starts at a vertex it visits once, so no excursion wraps around its start;
/// empty when there is none (a loop only a few vertices long).
pub fn snap_to_edges(l: &LevelLoop, h: &[f64], level: f64) -> Vec<usize> {
    let mut walk: Vec<usize> = Vec::with_capacity(l.edges.len());
    for &(a, b) in &l.edges {
        let v = if (h[a] - level).abs() <= (h[b] - level).abs() {
            a
        } else {
            b
        };
        if walk.last() != Some(&v) {
            walk.push(v);
        }
    }
    while walk.len() > 1 && walk.first() == walk.last() {
        walk.pop();
    }
    let mut count: HashMap<usize, usize> = HashMap::new();
    for &v in &walk {
        *count.entry(v).or_default() += 1;
    }
    let Some(start) = (0..walk.len()).find(|&i| count[&walk[i]] == 1) else {
        return Vec::new();
    };
    walk.rotate_left(start);
    let mut cycle: Vec<usize> = Vec::with_capacity(walk.len());
    let mut pos: HashMap<usize, usize> = HashMap::new();
    for v in walk {
        if let Some(&p) = pos.get(&v) {
            for u in cycle.drain(p + 1..) {
                pos.remove(&u);
            }
            continue;
        }
        pos.insert(v, cycle.len());
        cycle.push(v);
    }
    cycle
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_mesh::primitives::cylinder;

    #[test]
    fn a_cylinder_cut_across_gives_one_loop_of_its_perimeter() {
        let m = cylinder(0.1, 0.4, 32, 8, true);
        let h: Vec<f64> = m.positions.iter().map(|p| p.z).collect();
        let loops = level_loops(&m, &h, 0.013);
        assert_eq!(loops.len(), 1);
        let polygon = 32.0 * 2.0 * 0.1 * (std::f64::consts::PI / 32.0).sin();
        assert!(
            (loops[0].length_m - polygon).abs() < 1e-9,
            "{}",
            loops[0].length_m
        );
        let cycle = snap_to_edges(&loops[0], &h, 0.013);
        assert_eq!(cycle.len(), 32, "the nearest ring of vertices");
    }

    #[test]
    fn an_hourglass_has_one_neck_at_its_waist() {
        let mut m = cylinder(0.1, 0.4, 32, 24, true);
        for p in &mut m.positions {
            let f = 1.0 - 0.5 * (-(p.z / 0.05).powi(2)).exp();
            p.x *= f;
            p.y *= f;
        }
        let h: Vec<f64> = m.positions.iter().map(|p| p.z).collect();
        let levels: Vec<Vec<LevelLoop>> = (0..40)
            .map(|k| level_loops(&m, &h, -0.2 + 0.4 * (k as f64 + 0.5) / 40.0))
            .collect();
        assert!(levels.iter().all(|l| l.len() == 1));
        let arcs = track_arcs(levels);
        assert_eq!(arcs.len(), 1);
        let found = necks(&arcs[0], 0.05);
        assert_eq!(found.len(), 1);
        assert!(found[0].centroid.z.abs() < 0.011, "{}", found[0].centroid);
        assert!((found[0].length_m - std::f64::consts::TAU * 0.05).abs() < 0.01);
    }
}
