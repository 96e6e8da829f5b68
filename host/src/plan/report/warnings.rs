//! The warnings of a plan, read off its report in the order they are given:
//! the panel count when it differs from the one asked for, the orientation's
//! stability, the optimizer's robustness check and its
//! walk-back, a closer start, the written design's deviation, then the written
//! design's robustness and pour checks.

use super::super::checks::{closer_start_warning, seams_fallback_warning, walk_back_warning};
use super::{worst_spot, PlanReport};
use crate::mesh::TriMesh;

/// Every warning `r`'s figures call for; `sewn` is the target and `predicted`
/// (m) the written design's equilibrium, for where the deviation is worst.
pub fn warnings(
    r: &PlanReport,
    sewn: &TriMesh,
    predicted: &[nalgebra::Point3<f64>],
) -> Vec<String> {
    let mut warnings = Vec::new();
    warnings.extend(r.panel_count.reason.clone());
    if !r.stability.any_stable_orientation {
        warnings.push(format!(
            "no stable orientation passes the compactness filter: the centre of mass hangs outside the suspension polygon of every orientation whose suspension region has compactness ≤ {:.2}; supports are needed",
            r.stability.max_compactness
        ));
    }
    warnings.extend(r.stability.filtered_warning());
    warnings.extend(walk_back_warning(&r.walk_back, &r.deviation.optimized));
    if r.equalization.fallback {
        warnings.push(seams_fallback_warning(&r.walk_back, r.seam_mismatch_max_m));
    }
    if let Some(why) = &r.equalization.failed {
        warnings.push(format!(
            "the seam lengths could not be equalized ({why}): the seams are written as optimized, the two sides of one differing by up to {:.2} mm; ease them when sewing",
            r.seam_mismatch_max_m * 1e3
        ));
    }
    warnings.extend(closer_start_warning(&r.runs));
    let last = &r.deviation.final_;
    if last.max_rel_diag > 0.015 || last.mean_rel_diag > 0.003 {
        let supported = r.supports.is_some();
        let remedy = if supported {
            "more supports or a finer panel set are needed"
        } else {
            "supports are needed"
        };
        warnings.push(format!(
            "the {} shape misses the target by up to {:.1} mm ({:.2} % of the diagonal, mean {:.2} %): {}; {remedy}",
            if supported { "supported" } else { "optimized" },
            last.max_m * 1e3,
            100.0 * last.max_rel_diag,
            100.0 * last.mean_rel_diag,
            worst_spot(sewn, predicted, &r.orientation.up)
        ));
    }
    warnings.extend(r.robustness.warnings());
    warnings.extend(r.pour.as_ref().and_then(|p| p.warning(last)));
    warnings
}
