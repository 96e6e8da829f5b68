//! Turn a triangle soup into an indexed mesh: weld coincident vertices, drop
//! degenerate and duplicate faces, remove unreferenced vertices.

use super::raw::RawMesh;
use crate::TriMesh;
use nalgebra::Point3;
use std::collections::HashMap;

/// Relative weld tolerance: vertices closer than this times the bounding-box
/// diagonal are one vertex. Far below any real feature, far above f32 round-off of
/// coordinates that were meant to be equal.
pub const WELD_TOLERANCE: f64 = 1e-7;

/// Faces whose doubled area is below this times their longest edge squared are
/// treated as zero-area (collinear corners).
pub const ZERO_AREA: f64 = 1e-12;

/// What welding changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct WeldReport {
    /// Vertices merged into another vertex.
    pub welded_vertices: usize,
    /// Faces dropped because two corners became one vertex or the corners are collinear.
    pub dropped_degenerate: usize,
    /// Faces dropped because another face has the same three vertices.
    pub dropped_duplicate: usize,
    /// Vertices no face uses, removed.
    pub unreferenced_vertices: usize,
}

/// Weld `raw` (coordinates already finite and in metres).
pub fn weld(raw: &RawMesh) -> (TriMesh, WeldReport) {
    let mut report = WeldReport::default();
    let pts: Vec<Point3<f64>> = raw.positions.iter().map(|&p| Point3::from(p)).collect();
    let diag = TriMesh::new(pts.clone(), Vec::new()).diag();
    let tol = (WELD_TOLERANCE * diag).max(f64::MIN_POSITIVE);
    let cell = |p: &Point3<f64>| [0, 1, 2].map(|k| (p[k] / tol).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut map = vec![0usize; pts.len()];
    let mut kept: Vec<Point3<f64>> = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        let c = cell(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        if let Some(&j) = list.iter().find(|&&j| (kept[j] - p).norm() <= tol) {
                            found = Some(j);
                            break 'search;
                        }
                    }
                }
            }
        }
        map[i] = match found {
            Some(j) => {
                report.welded_vertices += 1;
                j
            }
            None => {
                kept.push(*p);
                grid.entry(c).or_default().push(kept.len() - 1);
                kept.len() - 1
            }
        };
    }

    let mut seen: HashMap<[usize; 3], usize> = HashMap::new();
    let mut faces = Vec::with_capacity(raw.faces.len());
    for f in &raw.faces {
        let t = f.map(|v| map[v]);
        if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
            report.dropped_degenerate += 1;
            continue;
        }
        let [a, b, c] = t.map(|v| kept[v]);
        let longest = (b - a)
            .norm_squared()
            .max((c - b).norm_squared())
            .max((a - c).norm_squared());
        if (b - a).cross(&(c - a)).norm() <= ZERO_AREA * longest {
            report.dropped_degenerate += 1;
            continue;
        }
        let mut key = t;
        key.sort_unstable();
        if seen.insert(key, faces.len()).is_some() {
            report.dropped_duplicate += 1;
            continue;
        }
        faces.push(t);
    }

    // Renumber in the original order so an indexed file keeps its vertex numbers.
    let mut used = vec![false; kept.len()];
    for f in &faces {
        for &v in f {
            used[v] = true;
        }
    }
    let mut renumber = vec![usize::MAX; kept.len()];
    let mut positions = Vec::with_capacity(kept.len());
    for (v, p) in kept.iter().enumerate() {
        if used[v] {
            renumber[v] = positions.len();
            positions.push(*p);
        }
    }
    for f in &mut faces {
        *f = f.map(|v| renumber[v]);
    }
    report.unreferenced_vertices = kept.len() - positions.len();
    (TriMesh::new(positions, faces), report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soup_of_two_triangles_welds_to_four_vertices() {
        let raw = RawMesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 0.0, 0.0],
                [1.0, 1.0, 1e-9],
                [0.0, 1.0, 0.0],
                [5.0, 5.0, 5.0],
            ],
            faces: vec![[0, 1, 2], [3, 4, 5], [0, 1, 1], [2, 1, 0], [0, 1, 5]],
        };
        let (m, r) = weld(&raw);
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.faces.len(), 3);
        assert_eq!(
            r,
            WeldReport {
                welded_vertices: 2,
                dropped_degenerate: 1,
                dropped_duplicate: 1,
                unreferenced_vertices: 1
            }
        );
    }
}
