//! Seams: the shared boundary between two panels, cut into maximal polylines that
//! border the same neighbour.
//!
//! Walking the (single) boundary loop of disk region A, each boundary half-edge names
//! the region across it. A seam is a maximal run of consecutive half-edges with the
//! same neighbour B; it ends at corner vertices where the neighbour changes (three or
//! more panels meet). The run is recorded once, from the side with the smaller id, in
//! that panel's counter-clockwise order; region B holds the same vertices in reverse
//! order along its own loop. A loop with a single neighbour throughout is one closed
//! seam. Half-edges on an open boundary of the mesh (a pour opening) are not seams.

use super::disk::{BoundaryEdge, RegionTopology};
use crate::model::{Design, Seam};

/// Panel-local index of global vertex `v` in region `top` (its sorted vertex list).
pub fn local_index(top: &RegionTopology, v: usize) -> usize {
    top.vertices
        .binary_search(&v)
        .expect("a boundary vertex belongs to both regions it separates")
}

/// All seams of a labelling whose regions are disks, ordered by (panels, first sewn
/// vertex) and numbered in that order.
pub fn extract_seams(tops: &[RegionTopology]) -> Vec<Seam> {
    let mut seams = Vec::new();
    for (a, top) in tops.iter().enumerate() {
        for lp in &top.loops {
            for (run, closed) in runs(lp) {
                let Some(b) = run[0].across else {
                    continue;
                };
                if b < a {
                    continue;
                }
                let mut sewn: Vec<usize> = run.iter().map(|e| e.from).collect();
                if !closed {
                    sewn.push(run[run.len() - 1].to);
                }
                seams.push(Seam {
                    id: 0,
                    panels: [a, b],
                    sides: [
                        sewn.iter().map(|&v| local_index(top, v)).collect(),
                        sewn.iter().map(|&v| local_index(&tops[b], v)).collect(),
                    ],
                    sewn_vertices: sewn,
                    closed,
                });
            }
        }
    }
    seams.sort_by(|x, y| (x.panels, x.sewn_vertices[0]).cmp(&(y.panels, y.sewn_vertices[0])));
    for (i, s) in seams.iter_mut().enumerate() {
        s.id = i;
    }
    seams
}

/// Splits a boundary loop into maximal runs with one neighbour each; a loop with a
/// single neighbour is one closed run starting at its smallest vertex.
fn runs(lp: &[BoundaryEdge]) -> Vec<(Vec<BoundaryEdge>, bool)> {
    let n = lp.len();
    let change = (0..n).find(|&i| lp[i].across != lp[(i + n - 1) % n].across);
    let Some(start) = change else {
        let first = (0..n).min_by_key(|&i| lp[i].from).unwrap_or(0);
        let run: Vec<BoundaryEdge> = (0..n).map(|k| lp[(first + k) % n]).collect();
        return vec![(run, true)];
    };
    let mut out: Vec<(Vec<BoundaryEdge>, bool)> = Vec::new();
    for k in 0..n {
        let e = lp[(start + k) % n];
        match out.last_mut() {
            Some((run, _)) if run[0].across == e.across => run.push(e),
            _ => out.push((vec![e], false)),
        }
    }
    out
}

/// Length of a seam side in its panel's flat coordinates, m.
pub fn side_length_2d(vertices_2d: &[[f64; 2]], side: &[usize], closed: bool) -> f64 {
    let d = |i: usize, j: usize| {
        let (p, q) = (vertices_2d[side[i]], vertices_2d[side[j]]);
        (p[0] - q[0]).hypot(p[1] - q[1])
    };
    let mut l: f64 = (1..side.len()).map(|i| d(i - 1, i)).sum();
    if closed && side.len() > 1 {
        l += d(side.len() - 1, 0);
    }
    l
}

/// |flat length of side 0 − flat length of side 1| of `seam`, a seam of `design`, m.
pub fn length_mismatch(design: &Design, seam: &Seam) -> f64 {
    let side = |k: usize| {
        side_length_2d(
            &design.panels[seam.panels[k]].vertices_2d,
            &seam.sides[k],
            seam.closed,
        )
    };
    (side(0) - side(1)).abs()
}

/// Largest [`length_mismatch`] over `design`'s seams (0 without seams), m.
pub fn max_length_mismatch(design: &Design) -> f64 {
    design
        .seams
        .iter()
        .map(|s| length_mismatch(design, s))
        .fold(0.0, f64::max)
}
