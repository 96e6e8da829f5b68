//! A panel's sew line along its seams: each seam side checked against the outline
//! (consecutive vertices, one direction), and the outline loop split into runs at
//! the seam sides.

use super::{SeamSide, SewRun};
use nalgebra::Point2;

/// Checks a seam side and returns its direction along the loop (+1 forward).
pub(super) fn side_direction(side: &SeamSide, n: usize) -> Result<i64, String> {
    if side.vertices.len() < 2 {
        return Err(format!(
            "has {} vertices, needs at least 2",
            side.vertices.len()
        ));
    }
    if let Some(v) = side.vertices.iter().find(|&&v| v >= n) {
        return Err(format!("vertex {v} is beyond the outline's {n} vertices"));
    }
    let step = |a: usize, b: usize| -> Option<i64> {
        if (a + 1) % n == b {
            Some(1)
        } else if (b + 1) % n == a {
            Some(-1)
        } else {
            None
        }
    };
    let dir = step(side.vertices[0], side.vertices[1])
        .ok_or_else(|| "vertices are not consecutive along the outline".to_owned())?;
    for w in side.vertices.windows(2) {
        if step(w[0], w[1]) != Some(dir) {
            return Err(format!(
                "vertices {} → {} do not continue along the outline",
                w[0], w[1]
            ));
        }
    }
    if side.vertices.len() > n + 1 {
        return Err("runs more than once around the outline".to_owned());
    }
    Ok(dir)
}

/// Splits the outline loop into runs at the seam sides; `owner[e]` is the seam
/// side label of outline edge e → e+1, if any.
pub(super) fn sew_runs(outline: &[Point2<f64>], owner: &[Option<String>]) -> Vec<SewRun> {
    let n = outline.len();
    // Start at an edge whose owner differs from its predecessor's, so no run wraps.
    let start = (0..n)
        .find(|&e| owner[e] != owner[(e + n - 1) % n])
        .unwrap_or(0);
    let mut runs: Vec<SewRun> = Vec::new();
    for k in 0..n {
        let e = (start + k) % n;
        let (a, b) = (outline[e], outline[(e + 1) % n]);
        match runs.last_mut() {
            Some(run) if k > 0 && run.label == owner[e] => run.points.push(b),
            _ => runs.push(SewRun {
                label: owner[e].clone(),
                points: vec![a, b],
            }),
        }
    }
    runs
}
