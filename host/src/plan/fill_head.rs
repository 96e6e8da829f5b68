//! The fill head a plan pours through when it chooses one
//! ([`FillHead::Choose`]): proposed by the statics, kept only when the
//! optimized design is better for it.
//!
//! **Proposal.** The statics of the sewn target at the orientation the search
//! starts from ([`choose_fill_head`]) gives the smallest head within the bound
//! that leaves less than [`HEAD_AREA_THRESHOLD`] of the surface unbalanced,
//! else the one that leaves the least. It sees what a head is for — the upper
//! part, whose pressure would fall to zero, held in tension — but not what it
//! costs: the higher pressure everywhere else stretches the fabric more and
//! can push a part hung sideways further from the target, and the unbalanced
//! area does not rank designs whose figures differ by a point or two.
//!
//! **Check.** So a proposed head H > 0 is kept only when the best design of
//! the orientation search run under it is better than the one without a head
//! on both counts a cast is judged by: it outranks it by the search's own rule
//! ([`SearchResult::outranks`]: robustness group, then final objective, the
//! mean-square deviation from the same target at either head), and its largest
//! deviation is no larger. A head that trades a smaller mean for a larger
//! worst point is not kept: the supports placed afterwards aim at the worst
//! points, and a higher pressure everywhere makes a string or plate pull
//! against more load. Otherwise the plan pours without a standpipe, which is
//! simpler to build and loads the fabric less. The two searches are the same
//! search but for the load, so the check costs one more search.
//!
//! **Decisive proposals.** A head that leaves at most a share of the area
//! unbalanced without one (`decisive_share`, default [`DECISIVE_SHARE`]) is kept without the check: it holds most of
//! what falls in — the case of the sphere hung from its top, whose unbalanced
//! cap a head removes entirely (docs/statics.md) — and the deviation that load
//! causes is the one no panel shape can undo, so the search without it cannot
//! win. The check is for proposals the statics cannot tell apart from no head.

use super::error::PlanError;
use super::options::{FillHead, PlanOptions};
use super::progress::{in_stage, Progress, Stage};
use crate::design::optimize::search::SearchResult;
use crate::design::optimize::OptimizeOptions;
use crate::design::stability_map::StabilityMap;
use crate::design::statics::{choose_fill_head, first_start_on, HeadChoice};
use crate::mesh::TriMesh;
use crate::physics::StaticsParams;

/// The unbalanced area fraction the statics' proposal aims below.
pub const HEAD_AREA_THRESHOLD: f64 = 0.1;

/// The default share of the area unbalanced without a head at or below which
/// a proposed head is kept without comparing searches (module doc).
pub const DECISIVE_SHARE: f64 = 0.5;

/// Whether the statics' proposal is decisive (module doc): a head > 0 whose
/// unbalanced area fraction is at most `share` of the one at no head.
pub fn decisive(proposal: &HeadChoice, share: f64) -> bool {
    let area_at = |h: f64| {
        proposal
            .tried
            .iter()
            .find(|f| f.fill_head_m == h)
            .map(|f| f.unbalanced_area_fraction)
    };
    match (area_at(0.0), area_at(proposal.fill_head_m)) {
        (Some(none), Some(at)) => proposal.fill_head_m > 0.0 && at <= share * none,
        _ => false,
    }
}

/// The fill head a plan chose, and why.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FillHeadChoice {
    /// The head the plan pours through, m above the top of the held band.
    pub fill_head_m: f64,
    /// The statics' proposal: every head tried with its figures, and the one
    /// proposed (`statics.fill_head_m`).
    pub statics: HeadChoice,
    /// The searches with and without the proposed head; None when the statics
    /// proposed no head (nothing to compare) or a decisive one (kept as
    /// proposed, [`decisive()`]).
    pub compared: Option<HeadComparison>,
}

/// The orientation searches with the proposed head and without one.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HeadComparison {
    /// The proposed head, m.
    pub head_m: f64,
    /// The best design's final objective under the head (infinite when that
    /// search failed).
    pub objective_with_head: f64,
    /// The best design's final objective without a head (infinite when that
    /// search failed).
    pub objective_without_head: f64,
    /// Max deviation of the best optimized design under the head, share of the
    /// diagonal (None when that search failed).
    pub max_rel_with_head: Option<f64>,
    /// Max deviation of the best optimized design without a head, share of
    /// the diagonal (None when that search failed).
    pub max_rel_without_head: Option<f64>,
    /// Whether the head was kept.
    pub kept: bool,
}

/// With [`FillHead::Choose`], the statics' proposal on `sewn` at the first
/// start `map` suggests; None with a given head.
pub(super) fn propose(
    plan: &PlanOptions,
    sewn: &TriMesh,
    map: &StabilityMap,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<Option<HeadChoice>, PlanError> {
    let FillHead::Choose { max_m, .. } = plan.fill_head else {
        return Ok(None);
    };
    // An open-top target is poured through its opening, which is the liquid's
    // free surface: nothing can stand above it.
    if map.opening().is_some() {
        return Ok(None);
    }
    in_stage(progress, Stage::FillHead, || {
        let up = first_start_on(map);
        let p = &options.physical;
        choose_fill_head(
            sewn,
            &up,
            p.epsilon_rel,
            p.density,
            max_m,
            4,
            HEAD_AREA_THRESHOLD,
            &StaticsParams::default(),
        )
        .map(Some)
        .map_err(|source| PlanError::FillHead {
            file: file.to_string(),
            source,
        })
    })
}

/// The search to keep of `with_head` (run under `proposal.fill_head_m` > 0)
/// and `without_head` (run with no head), by the rule of the module doc, and
/// the choice recorded; `options` is left at the head kept. When one search
/// failed the other is kept; when both failed, the error of the one with the
/// head.
pub(super) fn keep(
    proposal: HeadChoice,
    with_head: Result<SearchResult, PlanError>,
    without_head: Result<SearchResult, PlanError>,
    options: &mut OptimizeOptions,
) -> Result<(SearchResult, FillHeadChoice), PlanError> {
    let head_m = proposal.fill_head_m;
    let objective = |r: &Result<SearchResult, PlanError>| {
        r.as_ref().map_or(f64::INFINITY, |s| s.best.final_objective)
    };
    let max_rel = |r: &Result<SearchResult, PlanError>| {
        r.as_ref().ok().map(|s| s.best.deviation.max_rel_diag)
    };
    let objective_with_head = objective(&with_head);
    let objective_without_head = objective(&without_head);
    let max_rel_with_head = max_rel(&with_head);
    let max_rel_without_head = max_rel(&without_head);
    let (found, kept) = match (with_head, without_head) {
        (Ok(a), Ok(b)) => {
            if a.outranks(&b) && a.best.deviation.max_m <= b.best.deviation.max_m {
                (a, true)
            } else {
                (b, false)
            }
        }
        (Ok(a), Err(_)) => (a, true),
        (Err(_), Ok(b)) => (b, false),
        (Err(e), Err(_)) => return Err(e),
    };
    let fill_head_m = if kept { head_m } else { 0.0 };
    options.physical.fill_head_m = fill_head_m;
    Ok((
        found,
        FillHeadChoice {
            fill_head_m,
            statics: proposal,
            compared: Some(HeadComparison {
                head_m,
                objective_with_head,
                objective_without_head,
                max_rel_with_head,
                max_rel_without_head,
                kept,
            }),
        },
    ))
}
