//! Figures of a predicted shape: deviation from the target, seam length mismatch and
//! the wrinkle-prone area (paper §8.6).

use nalgebra::{Point3, Vector2};
use serde::Serialize;

use super::problem::{Params, Problem};
use crate::mesh::{Bvh, TriMesh};
use crate::physics::Model;

/// Point-to-surface distance of the deformed vertices from the target.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Deviation {
    /// Largest distance, m.
    pub max_m: f64,
    /// Mean distance, m.
    pub mean_m: f64,
    /// Root-mean-square distance, m.
    pub rms_m: f64,
    /// `max_m` over the target's bounding-box diagonal (dimensionless).
    pub max_rel_diag: f64,
    /// `mean_m` over the diagonal (dimensionless).
    pub mean_rel_diag: f64,
}

impl Deviation {
    /// Distances of `x` (m) to the surface of `target` (through `bvh`).
    pub fn measure(target: &TriMesh, bvh: &Bvh, x: &[Point3<f64>]) -> Self {
        let d: Vec<f64> = x
            .iter()
            .map(|p| bvh.closest_point(target, p).map_or(0.0, |c| c.distance))
            .collect();
        let n = d.len().max(1) as f64;
        let max_m = d.iter().copied().fold(0.0, f64::max);
        let mean_m = d.iter().sum::<f64>() / n;
        let rms_m = (d.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        let diag = target.diag();
        Self {
            max_m,
            mean_m,
            rms_m,
            max_rel_diag: max_m / diag,
            mean_rel_diag: mean_m / diag,
        }
    }
}

/// Largest |length of side a − length of side b| over all seams, m.
pub fn seam_mismatch_max(problem: &Problem, params: &Params) -> f64 {
    let len = |side: &[usize], closed: bool| {
        let p = |i: usize| params.panel[side[i]].coords;
        let mut l: f64 = (1..side.len()).map(|i| (p(i) - p(i - 1)).norm()).sum();
        if closed && side.len() > 1 {
            l += (p(side.len() - 1) - p(0)).norm();
        }
        l
    };
    problem
        .seams
        .iter()
        .map(|s| (len(&s.a, s.closed) - len(&s.b, s.closed)).abs())
        .fold(0.0, f64::max)
}

/// Fraction of the rest area where the paper's wrinkling criterion holds: the larger
/// principal stretch λ₁ ≥ 1 and the smaller λ₂ < 1/√λ₁ (dimensionless, 0–1).
pub fn wrinkle_area_fraction(model: &Model, x: &[Point3<f64>]) -> f64 {
    let stretches = model.principal_stretches(x);
    let area = |r: &[Vector2<f64>; 3]| {
        let (a, b) = (r[1] - r[0], r[2] - r[0]);
        0.5 * (a.x * b.y - a.y * b.x).abs()
    };
    let (mut wrinkled, mut total) = (0.0, 0.0);
    for (s, r) in stretches.iter().zip(&model.rest) {
        let a = area(r);
        total += a;
        if s[0] >= 1.0 && s[1] < 1.0 / s[0].sqrt() {
            wrinkled += a;
        }
    }
    if total > 0.0 {
        wrinkled / total
    } else {
        0.0
    }
}
