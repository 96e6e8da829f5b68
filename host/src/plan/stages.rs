//! The stages of a plan that make the design, in the order it runs them:
//! panels on the working mesh, the stability map of the sewn target, the
//! orientation search and the supports. Each is one [`Stage`] of the caller's
//! progress and is timed by the caller; the stages on the design that is
//! written are [`super::written`].

use super::error::PlanError;
use super::fallback::{Best, BestDesign};
use super::fill_head::{self, FillHeadChoice};
use super::options::PlanOptions;
use super::progress::{in_stage, Progress, Stage};
use crate::design::optimize::search::{search, SearchResult};
use crate::design::optimize::{OptimizeOptions, Optimized};
use crate::design::stability_map::{MapParams, StabilityMap};
use crate::design::statics::hang_statics;
use crate::export::layout::LayoutParams;
use crate::mesh::TriMesh;
use crate::model::Design;
use crate::panels::report::PanelInfo;
use crate::panels::split::{split_widest, warp_width, SplitParams};
use crate::panels::{make_panels, recut::RecutParams, vsa::Target, PanelParams, PanelReport};
use crate::physics::{StaticsFigures, StaticsParams};
use crate::supports::{place_and_optimize, Supported};
use nalgebra::Point3;

/// What the stages here produced, as the stages after them and the report read it.
pub struct Designed {
    /// The panelled target as sewn: the stability map's and every deviation's
    /// target.
    pub sewn: TriMesh,
    /// The stability map of `sewn`, which the search sampled its starts from.
    pub map: StabilityMap,
    /// The orientation search: the best local optimum and every run.
    pub found: SearchResult,
    /// The supports placed on the search's best design and re-optimized; None
    /// without supports.
    pub supported: Option<Supported>,
    /// The panel stage's figures: the count asked for and made, and why they
    /// differ.
    pub panel_report: PanelReport,
    /// The fill head the plan chose ([`super::FillHead::Choose`]); None with
    /// a given one.
    pub fill_head: Option<FillHeadChoice>,
}

impl Designed {
    /// The last design before seam equalization and its equilibrium (m): the
    /// supports' re-optimization, or the optimizer's result without supports.
    pub fn last(&self) -> (&Design, &[Point3<f64>]) {
        match &self.supported {
            Some(s) => (&s.design, &s.placement.supported.equilibrium.positions),
            None => (&self.found.best.design, &self.found.best.predicted),
        }
    }
}

/// The design stages after the start — the fill head, the orientation search
/// and the supports — on the naive `design` and the stability map `map` of its
/// sewn target `sewn`, handing the best design reached to `best` as each
/// finishes; with their wall seconds (fill head, optimization, supports).
#[allow(clippy::too_many_arguments)]
pub(super) fn design(
    plan: &PlanOptions,
    design: Design,
    panel_report: PanelReport,
    sewn: TriMesh,
    map: StabilityMap,
    options: &mut OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
    best: &mut Best,
) -> Result<(Designed, [f64; 3]), PlanError> {
    let t = std::time::Instant::now();
    let proposal = fill_head::propose(plan, &sewn, &map, options, file, progress)?;
    let head_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let (found, fill_head) = match proposal {
        Some(proposal)
            if proposal.fill_head_m > 0.0
                && !fill_head::decisive(&proposal, plan.decisive_share()) =>
        {
            let mut headed = options.clone();
            headed.physical.fill_head_m = proposal.fill_head_m;
            let with_head = search_orientation(plan, &design, &map, &headed, file, progress);
            options.physical.fill_head_m = 0.0;
            let without_head = search_orientation(plan, &design, &map, options, file, progress);
            let (found, choice) = fill_head::keep(proposal, with_head, without_head, options)?;
            (found, Some(choice))
        }
        proposal => {
            if let Some(p) = &proposal {
                options.physical.fill_head_m = p.fill_head_m;
            }
            let found = search_orientation(plan, &design, &map, options, file, progress)?;
            let choice = proposal.map(|statics| FillHeadChoice {
                fill_head_m: statics.fill_head_m,
                statics,
                compared: None,
            });
            (found, choice)
        }
    };
    let optimization_s = t.elapsed().as_secs_f64();
    *best = Best::Solved {
        which: BestDesign::Optimized,
        design: Box::new(found.best.design.clone()),
        up: found.best.params.up,
        deviation: found.best.deviation,
    };
    let t = std::time::Instant::now();
    let supported = supports(plan, &found.best, options, file, progress)?;
    let supports_s = t.elapsed().as_secs_f64();
    if let Some(s) = &supported {
        let bvh = crate::mesh::Bvh::new(&sewn);
        *best = Best::Solved {
            which: BestDesign::Supported,
            design: Box::new(s.design.clone()),
            up: found.best.params.up,
            deviation: crate::design::optimize::figures::Deviation::measure(
                &sewn,
                &bvh,
                &s.placement.supported.equilibrium.positions,
            ),
        };
    }
    let designed = Designed {
        sewn,
        map,
        found,
        supported,
        panel_report,
        fill_head,
    };
    Ok((designed, [head_s, optimization_s, supports_s]))
}

/// The panels of the working mesh (`panels` of them, more only where the hard
/// rules of a cuttable panel need more; the report says why): the design every
/// later stage starts from, and the panel stage's report.
pub(super) fn panels(
    plan: &PlanOptions,
    working: &TriMesh,
    file: &str,
    progress: &dyn Progress,
) -> Result<(Design, PanelReport), PlanError> {
    in_stage(progress, Stage::Panels, || {
        let mut pp = PanelParams::default();
        pp.vsa.target = Target::Count(plan.panels);
        if plan.recut_seams {
            pp.smooth.recut = Some(RecutParams::default());
        }
        let (design, mut report) =
            make_panels(working, &pp).map_err(|source| PlanError::Panels {
                file: file.to_string(),
                source,
            })?;
        let design = fit_roll(design, &mut report);
        Ok((design, report))
    })
}

/// Share of the roll's usable width a panel may span across the warp at the
/// panel stage: the strain compensation and the optimizer move an outline by a
/// few per cent of the panel's size, and the layout needs the whole panel on
/// the roll.
pub const ROLL_SHARE: f64 = 0.9;

/// `design` with every panel wider across the warp than [`ROLL_SHARE`] of the
/// fabric roll (the export's usable width) cut along the warp
/// ([`crate::panels::split::split_widest`]), each cut a note of `report` and
/// its two parts' figures in place of the panel's; a panel no cut can narrow is
/// left as it is, with a note (the export then names it).
fn fit_roll(mut design: Design, report: &mut PanelReport) -> Design {
    let roll_m = LayoutParams::default().fabric_width;
    let width_m = ROLL_SHARE * roll_m;
    // Each cut leaves the panel in two parts narrower than it; bounded all the
    // same.
    for _ in 0..4 * design.panels.len().max(1) {
        match split_widest(&design, width_m, &SplitParams::default()) {
            Ok(None) => break,
            Ok(Some(s)) => {
                let wide = warp_width(&design.panels[s.panel]);
                report.notes.push(format!(
                    "panel {} was {:.0} mm across the warp, wider than {:.0} % of the {:.0} mm fabric roll: cut in two along the warp (panels {} and {})",
                    s.panel,
                    wide * 1e3,
                    100.0 * ROLL_SHARE,
                    roll_m * 1e3,
                    s.panel,
                    s.new_panel
                ));
                for (id, m) in [s.panel, s.new_panel].into_iter().zip(&s.parts) {
                    let info = PanelInfo::new(id, s.design.panels[id].triangles.len(), true, m);
                    match report.panels.get_mut(id) {
                        Some(slot) => *slot = info,
                        None => report.panels.push(info),
                    }
                }
                design = s.design;
            }
            Err(e) => {
                report.notes.push(format!(
                    "a panel wider than {:.0} % of the fabric roll could not be cut: {e}",
                    100.0 * ROLL_SHARE
                ));
                break;
            }
        }
    }
    design
}

/// The sewn target of `design` and its stability map (at the optimizer's
/// contact tolerance): the orientations the search samples its starts from.
pub(super) fn stability_map(
    design: &Design,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<(TriMesh, StabilityMap), PlanError> {
    in_stage(progress, Stage::StabilityMap, || {
        let map_params = MapParams {
            epsilon_rel: options.physical.epsilon_rel,
            ..MapParams::default()
        };
        let sewn = design.mesh.to_trimesh();
        let map = StabilityMap::compute(&sewn, &map_params).map_err(|source| {
            PlanError::StabilityMap {
                file: file.to_string(),
                source,
            }
        })?;
        Ok((sewn, map))
    })
}

/// The statics of the written target `sewn` hung along `up` at the plan's band,
/// density and fill head: the figures `formwork statics` prints for it, and per
/// vertex its unbalanced load, Pa.
pub(super) fn written_statics(
    sewn: &TriMesh,
    up: &[f64; 3],
    options: &OptimizeOptions,
    progress: &dyn Progress,
) -> Result<(StaticsFigures, Vec<f64>), PlanError> {
    in_stage(progress, Stage::Statics, || {
        let up = nalgebra::Unit::new_normalize(nalgebra::Vector3::from(*up));
        let p = &options.physical;
        let params = StaticsParams::default();
        let s = hang_statics(sewn, &up, p.epsilon_rel, p.density, p.fill_head_m, &params)
            .map_err(PlanError::Statics)?;
        Ok((s.figures(&params), s.unbalanced_pa()))
    })
}

/// The orientation search: `design` optimized from the starts `map` suggests,
/// the best local optimum and every run.
fn search_orientation(
    plan: &PlanOptions,
    design: &Design,
    map: &StabilityMap,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<SearchResult, PlanError> {
    in_stage(progress, Stage::Optimization, || {
        search(design, map, &plan.sampling(), options).map_err(|source| PlanError::Search {
            file: file.to_string(),
            source,
        })
    })
}

/// The supports placed on the optimizer's result `best` (warm started from its
/// predicted shape), each followed by re-optimization; None without supports.
fn supports(
    plan: &PlanOptions,
    best: &Optimized,
    options: &OptimizeOptions,
    file: &str,
    progress: &dyn Progress,
) -> Result<Option<Supported>, PlanError> {
    let Some(support_options) = &plan.supports else {
        return Ok(None);
    };
    in_stage(progress, Stage::Supports, || {
        place_and_optimize(
            &best.design,
            best.params.up,
            Some(&best.predicted),
            options,
            support_options,
        )
        .map(Some)
        .map_err(|source| PlanError::Supports {
            file: file.to_string(),
            source,
        })
    })
}
