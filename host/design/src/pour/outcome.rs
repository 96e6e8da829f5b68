//! What a pour reports: each fill level's solve, where the pour ended against the
//! prediction and the target, and the warning due.

use serde::Serialize;

use crate::optimize::figures::Deviation;
/// One fill level of the pour.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Level {
    /// Height of the free surface along up, m.
    pub fill_level_m: f64,
    /// Whether its solve converged (to `tolerance_rel`).
    pub converged: bool,
    /// Newton iterations it took.
    pub newton_iterations: usize,
    /// Relative force residual reached (against the level's own load).
    pub residual_rel: f64,
    /// The relative residual it was held to: the Newton tolerance at h₀ (and
    /// at every level without a waypoint budget); at a waypoint the same force
    /// bound in newtons as at h₀, tolerance · F_full / F_level.
    pub tolerance_rel: f64,
}

/// Where the pour ended, against the prediction and the target.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Poured {
    /// Largest vertex distance from the predicted shape, m.
    pub max_departure_m: f64,
    /// Its vertex.
    pub vertex: usize,
    /// Its height above the prediction's lowest point, fraction of the height.
    pub height_fraction: f64,
    /// Mean vertex distance from the predicted shape, m.
    pub mean_departure_m: f64,
    /// The poured shape's point-to-surface deviation from the target.
    pub deviation: Deviation,
}

/// The outcome of a pour.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pour {
    /// Every level, lowest first, the last at h₀. A level below h₀ (a
    /// waypoint, [module doc](super)) that does not converge hands the next one the
    /// state nearest equilibrium it reached (its `residual_rel`).
    pub levels: Vec<Level>,
    /// The end state, when the level at h₀ converged.
    pub poured: Option<Poured>,
    /// Whether the end state lies farther from the prediction than the criterion allows.
    pub departs: bool,
    /// Newton iterations a waypoint level could take ([`PourOptions::waypoint_iterations`](super::PourOptions::waypoint_iterations),
    /// at most the Newton budget); None: waypoints were solved as the full level.
    pub waypoint_iterations: Option<usize>,
}

impl Pour {
    /// The warning due: the pour ends on another equilibrium (`predicted` is the
    /// prediction's deviation from the target), or a level did not converge.
    pub fn warning(&self, predicted: &Deviation) -> Option<String> {
        match &self.poured {
            Some(p) if self.departs => Some(format!(
                "filled in {} steps from the target shape, the fabric settles on another equilibrium: up to {:.1} mm from the predicted shape at vertex {} ({:.0} % of the height), mean {:.1} mm; that shape misses the target by up to {:.2} % of the diagonal (mean {:.2} %) against the prediction's {:.2} % ({:.2} %); a cast may take either",
                self.levels.len(),
                p.max_departure_m * 1e3,
                p.vertex,
                100.0 * p.height_fraction,
                p.mean_departure_m * 1e3,
                100.0 * p.deviation.max_rel_diag,
                100.0 * p.deviation.mean_rel_diag,
                100.0 * predicted.max_rel_diag,
                100.0 * predicted.mean_rel_diag,
            )),
            Some(_) => None,
            None => {
                let last = self.levels.last()?;
                Some(format!(
                    "the pour check could not solve the full fill level {:.3} m (level {} of the pour; relative residual {:.1e}): which equilibrium a cast reaches is unknown",
                    last.fill_level_m,
                    self.levels.len(),
                    last.residual_rel
                ))
            }
        }
    }
}
