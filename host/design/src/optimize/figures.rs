//! Figures of a predicted shape: deviation from the target and seam length mismatch
//! (the wrinkle-prone area is [`formwork_physics::wrinkles`]'s).

use nalgebra::Point3;
use serde::Serialize;

use super::problem::{Params, Problem};
use crate::objective::seams::polyline_length;
use formwork_mesh::{Bvh, TriMesh};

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

/// Largest |length of side a − length of side b| over all seams, m (the lengths of
/// the seam term M_l, [`polyline_length`]).
pub fn seam_mismatch_max(problem: &Problem, params: &Params) -> f64 {
    let len = |side: &[usize], closed: bool| polyline_length(&params.panel, side, closed);
    problem
        .seams
        .iter()
        .map(|s| (len(&s.a, s.closed) - len(&s.b, s.closed)).abs())
        .fold(0.0, f64::max)
}
