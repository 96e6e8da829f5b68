//! The orientation search of paper §6.3 with the real local optimization: the
//! sampling loop of [`crate::sampling`] picks starts from the stability map,
//! each start runs [`super::optimize`] (runs of a batch in parallel through rayon,
//! each forward solve sequential inside, the robustness check of
//! [`super::robust`] too; a walk-back's later checks share helper threads),
//! and the smallest final objective wins — among the
//! starts whose returned design passes the robustness check when any does: a
//! design near a snap-through is ranked after every one that is not (then
//! those whose check did not run, then failed starts), each group by objective.
//! A design that passes only with its seams left as optimized (the walk-back's
//! fallback) ranks after those that pass with them equalized. While every
//! finished start is near a snap-through or failed, the sampling may run
//! [`SamplingParams::rescue_runs`] more starts. A start the race stopped
//! ([`crate::race`], [`StopReason::Outpaced`]) is not checked and ranks
//! after the flagged ones: it is far behind a start of its batch, and is
//! written only when every other start failed; it does not end the loop
//! either, so while the others are flagged rescue starts still run.
//!
//! **Twins.** When a symmetry of the target (a mirror, a half turn or the
//! inversion about its centroid, [`formwork_mesh::symmetry`]) maps an earlier
//! start onto a new one, the two problems are the same up to that map — the
//! target, its suspension band and its fill level map over — except for the
//! panels, which are cut before the search and need not be symmetric. The
//! sampling skips such a start ([`crate::sampling`], twins), so a
//! batch explores distinct orientations: H at 0.5 m used to run its two
//! sideways starts (mirror images, objectives 0.00210 and 0.00214 after
//! optimization), both flagged by the robustness check, before the upright
//! ones. A design with supports has no twins (its supports are not mapped).
//! The symmetry must hold to [`TWIN_TOLERANCE_REL`]; a twin still runs when
//! the next distinct start is much less stable ([`SamplingParams::twin_ratio`]).

use nalgebra::{Matrix3, Unit, Vector3};

use super::descent::StopReason;
use super::driver::{self, OptimizeError, Optimized};
use super::figures::Deviation;
use super::options::OptimizeOptions;
use crate::model::{Design, Orientation};
use crate::race::Lane;
use crate::sampling::{sample, LocalRun, LocalSearch, SamplingParams};
use crate::stability_map::{MapSample, StabilityMap};
use formwork_mesh::symmetry::{symmetry_between, Surface, Tolerance};

/// How far the vertices may land from the target surface under a symmetry
/// for two starts to count as twins, shares of the bounding-box diagonal: 1 %
/// at most and 0.3 % in root mean square. The letters' own asymmetries are
/// larger (H's crossbar sits 2.3 % off its middle, the S is 4 % from a half
/// turn). A distance counts only beyond the sag of the chords there
/// ([`formwork_mesh::symmetry`]; 4 mm on an ellipsoid of 300 working vertices).
pub const TWIN_TOLERANCE_REL: Tolerance = Tolerance {
    max_m: 1e-2,
    rms_m: 3e-3,
};

/// One run of the search, for reports.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RunSummary {
    /// Start orientation (unit vector).
    pub start: [f64; 3],
    /// Final orientation.
    pub end: [f64; 3],
    /// Φ̂ of the start.
    pub start_phi_hat: f64,
    /// Final objective (infinite when the run failed).
    pub objective: f64,
    /// Why the run's optimization stopped (None when it failed).
    pub stop: Option<StopReason>,
    /// Deviation of the run's optimized shape from the target (None when the run
    /// failed): the figure the objective's ranking trades against stability.
    pub deviation: Option<Deviation>,
    /// Why the run failed, if it did.
    pub error: Option<String>,
    /// Whether the run's design passes the robustness check (None: not
    /// checked, or the run failed).
    pub robust: Option<bool>,
    /// Accepted iterations the walk-back dropped ([`super::robust`]).
    pub walked_back: usize,
    /// Designs the robustness check looked at.
    pub robustness_checks: usize,
    /// Whether the run's design passes only with its seams as optimized
    /// ([`super::robust::WalkBack::seams_fallback`]).
    pub seams_fallback: bool,
}

/// What the search returns.
#[derive(Debug)]
pub struct SearchResult {
    /// The best local optimum.
    pub best: Optimized,
    /// The map sample nearest its final orientation d: Φ(d), Φ̂(d) and whether the
    /// compactness filter removed it (then Φ̂ = 0 however stable d is).
    pub stability: MapSample,
    /// Every run, best first.
    pub runs: Vec<RunSummary>,
    /// The starts skipped as twins of a run (module doc).
    pub twins: Vec<TwinSummary>,
}

impl SearchResult {
    /// Whether this search's best design ranks before `other`'s by the rule
    /// the search ranks its own runs by (module doc): first by robustness
    /// group, then by final objective; on a tie neither outranks the other.
    /// Two searches of one target compare this way whatever load they ran
    /// under, because the objective measures the same deviation from it.
    pub fn outranks(&self, other: &SearchResult) -> bool {
        let key = |r: &SearchResult| {
            (
                group::<()>(Ok(Standing::of(&r.best))),
                r.best.final_objective,
            )
        };
        let (a, b) = (key(self), key(other));
        a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
    }
}

/// A start skipped as the twin of a run, for reports.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TwinSummary {
    /// Its orientation (unit vector).
    pub start: [f64; 3],
    /// Φ̂ there.
    pub start_phi_hat: f64,
    /// The start of the run it is the image of (unit vector).
    pub twin_of: [f64; 3],
}

/// Why the search produced nothing.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// Every local optimization failed to start; the first failure is given.
    #[error("no orientation could be simulated ({runs} tried): {first}")]
    AllFailed {
        /// Runs tried.
        runs: usize,
        /// The first run's error.
        first: OptimizeError,
    },
    /// No start was tried: no orientation of the stability map lies above the
    /// sampling's threshold τ.
    #[error("no orientation could be simulated ({runs} tried): no start above τ")]
    NoStart {
        /// Runs tried (0).
        runs: usize,
    },
}

struct Local<'a> {
    design: &'a Design,
    options: &'a OptimizeOptions,
    symmetry: Option<Symmetry>,
}

/// What [`LocalSearch::twin`] tests a map against: the target surface and
/// the tolerance, and how far (rad) the map may carry one start from the
/// other: the map's peak radius, within which two starts would be one peak.
struct Symmetry {
    surface: Surface,
    tolerance: Tolerance,
    max_angle: f64,
}

impl Symmetry {
    /// None for a design with supports, which are not mapped.
    fn of(design: &Design, map: &StabilityMap) -> Option<Self> {
        let s = &design.supports;
        if !(s.strings.is_empty() && s.cables.is_empty() && s.planes.is_empty()) {
            return None;
        }
        let surface = Surface::new(design.mesh.to_trimesh());
        Some(Self {
            tolerance: Tolerance {
                max_m: TWIN_TOLERANCE_REL.max_m * surface.diag(),
                rms_m: TWIN_TOLERANCE_REL.rms_m * surface.diag(),
            },
            max_angle: map.params().peak_radius,
            surface,
        })
    }
}

impl LocalSearch for Local<'_> {
    type Outcome = Result<Optimized, OptimizeError>;

    fn run(&self, start: &Vector3<f64>, lane: &Lane<'_>) -> LocalRun<Self::Outcome> {
        let up = Unit::new_normalize(*start);
        let mut d = self.design.clone();
        d.orientation = Some(Orientation {
            up: [up.x, up.y, up.z],
            stability: None,
            filtered: None,
        });
        match driver::optimize(&d, up, None, Some(lane), self.options) {
            Ok(o) => LocalRun {
                visited: o.visited.clone(),
                objective: o.final_objective,
                outcome: Ok(o),
            },
            Err(e) => LocalRun {
                visited: vec![*start],
                objective: f64::INFINITY,
                outcome: Err(e),
            },
        }
    }

    /// A design that passes the robustness check, or was not checked; not one
    /// near a snap-through, nor one the race stopped, nor a failed run.
    fn acceptable(&self, outcome: &Self::Outcome) -> bool {
        outcome
            .as_ref()
            .is_ok_and(|o| o.walk_back.robust() != Some(false) && o.stop != StopReason::Outpaced)
    }

    fn twin(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
        let s = self.symmetry.as_ref()?;
        symmetry_between(&s.surface, a, b, &s.tolerance, s.max_angle)
    }
}

/// How a finished run stands for the ranking: whether its design passes the
/// robustness check (None: not checked), whether only with its seams as
/// optimized, and whether the race stopped it.
#[derive(Clone, Copy, Debug)]
struct Standing {
    robust: Option<bool>,
    seams_fallback: bool,
    outpaced: bool,
}

impl Standing {
    fn of(o: &Optimized) -> Self {
        Self {
            robust: o.walk_back.robust(),
            seams_fallback: o.walk_back.seams_fallback,
            outpaced: o.stop == StopReason::Outpaced,
        }
    }
}

/// The ranking group of a run (module doc): 0 it passes, 1 it passes with the
/// seams as optimized, 2 it was not checked, 3 it was flagged, 4 the race
/// stopped it, 5 the run failed.
fn group<E>(standing: Result<Standing, E>) -> u8 {
    match standing {
        Ok(s) if s.outpaced => 4,
        Ok(s) => match (s.robust, s.seams_fallback) {
            (Some(true), false) => 0,
            (Some(true), true) => 1,
            (None, _) => 2,
            (Some(false), _) => 3,
        },
        Err(_) => 5,
    }
}

/// Runs the sampling loop on `map` with local optimizations of `design`.
pub fn search(
    design: &Design,
    map: &StabilityMap,
    sampling: &SamplingParams,
    options: &OptimizeOptions,
) -> Result<SearchResult, SearchError> {
    let local = Local {
        design,
        options,
        symmetry: sampling
            .skip_twins
            .then(|| Symmetry::of(design, map))
            .flatten(),
    };
    let sampled = sample(map, &local, sampling);
    let mut candidates = sampled.runs;
    // Stable: each group keeps the sampling's order by objective.
    candidates.sort_by_key(|c| group(c.run.outcome.as_ref().map(Standing::of)));
    let samples = map.samples();
    let twins = sampled
        .twins
        .iter()
        .map(|t| TwinSummary {
            start: samples[t.start_index].direction.into(),
            start_phi_hat: samples[t.start_index].phi_hat,
            twin_of: samples[t.of_start_index].direction.into(),
        })
        .collect();
    let mut runs = Vec::with_capacity(candidates.len());
    let mut best = None;
    let mut first_error = None;
    for c in candidates {
        let start = samples[c.start_index].direction;
        let (end, deviation, error, walk, stop) = match &c.run.outcome {
            Ok(o) => (
                o.params.up.into_inner(),
                Some(o.deviation),
                None,
                Some(&o.walk_back),
                Some(o.stop),
            ),
            Err(e) => (start, None, Some(e.to_string()), None, None),
        };
        runs.push(RunSummary {
            start: start.into(),
            end: end.into(),
            start_phi_hat: samples[c.start_index].phi_hat,
            objective: c.run.objective,
            stop,
            deviation,
            error: error.clone(),
            robust: walk.and_then(|w| w.robust()),
            walked_back: walk.map_or(0, |w| w.walked_back),
            robustness_checks: walk.map_or(0, |w| w.checked),
            seams_fallback: walk.is_some_and(|w| w.seams_fallback),
        });
        match c.run.outcome {
            Ok(o) if best.is_none() => best = Some(o),
            Err(e) if first_error.is_none() => first_error = Some(e),
            _ => {}
        }
    }
    let Some(mut best) = best else {
        let runs = runs.len();
        return Err(match first_error {
            Some(first) => SearchError::AllFailed { runs, first },
            None => SearchError::NoStart { runs },
        });
    };
    let s = map.at(&best.params.up).clone();
    if let Some(o) = best.design.orientation.as_mut() {
        o.stability = Some(s.phi_hat);
        o.filtered = Some(s.filtered);
    }
    Ok(SearchResult {
        stability: s,
        best,
        runs,
        twins,
    })
}

#[cfg(test)]
mod tests {
    use super::{group, Standing};

    /// Whether a run's design passes and whether only with its seams as
    /// optimized; Err: the run failed.
    type Checked = Result<(Option<bool>, bool), ()>;

    fn finished(checked: Checked) -> Result<Standing, ()> {
        checked.map(|(robust, seams_fallback)| Standing {
            robust,
            seams_fallback,
            outpaced: false,
        })
    }

    #[test]
    fn a_passing_design_outranks_a_flagged_one_whatever_their_objectives() {
        // (objective, robust), in the sampling's order: by objective.
        let mut runs: Vec<(f64, Checked)> = vec![
            (1.0, Ok((Some(false), false))),
            (2.0, Ok((None, false))),
            (3.0, Ok((Some(true), false))),
            (4.0, Ok((Some(false), false))),
            (5.0, Ok((Some(true), false))),
            (f64::INFINITY, Err(())),
        ];
        runs.sort_by_key(|r| group(finished(r.1)));
        let order: Vec<f64> = runs.iter().map(|r| r.0).collect();
        assert_eq!(order, [3.0, 5.0, 2.0, 1.0, 4.0, f64::INFINITY]);
    }

    #[test]
    fn equal_seams_outrank_the_fallback_and_the_fallback_an_unchecked_design() {
        let mut runs: Vec<(f64, Checked)> = vec![
            (1.0, Ok((None, false))),
            (2.0, Ok((Some(true), true))),
            (3.0, Ok((Some(false), false))),
            (4.0, Ok((Some(true), false))),
        ];
        runs.sort_by_key(|r| group(finished(r.1)));
        let order: Vec<f64> = runs.iter().map(|r| r.0).collect();
        assert_eq!(order, [4.0, 2.0, 1.0, 3.0]);
    }

    #[test]
    fn a_run_the_race_stopped_ranks_after_the_flagged_and_before_the_failed() {
        let outpaced: Result<Standing, ()> = Ok(Standing {
            robust: None,
            seams_fallback: false,
            outpaced: true,
        });
        assert!(group(outpaced) > group(finished(Ok((Some(false), false)))));
        assert!(group(outpaced) < group(finished(Err(()))));
    }
}
