//! The stages of `formwork plan` that make the design, in the order it runs
//! them: panels on the working mesh, the stability map of the sewn target, the
//! orientation search and the supports. Each runs under its own spinner and is
//! timed by the caller; the stages on the design that is written are
//! [`super::written`].

use super::Args;
use crate::cli::exit::{Exit, Failure};
use crate::cli::progress::spinner;
use formwork::design::optimize::search::{search, SearchResult};
use formwork::design::optimize::{OptimizeOptions, Optimized};
use formwork::design::stability_map::{MapParams, StabilityMap};
use formwork::design::statics::{choose_fill_head, first_start_on, hang_statics, HeadChoice};
use formwork::mesh::TriMesh;
use formwork::model::Design;
use formwork::panels::{make_panels, vsa::Target, PanelParams, PanelReport};
use formwork::physics::{StaticsFigures, StaticsParams};
use formwork::supports::{place_and_optimize, SupportError, Supported};
use nalgebra::Point3;

/// What the stages here produced, as the stages after them and the report read it.
pub(super) struct Designed {
    /// The panelled target as sewn: the stability map's and every deviation's
    /// target.
    pub sewn: TriMesh,
    /// The stability map of `sewn`, which the search sampled its starts from.
    pub map: StabilityMap,
    /// The orientation search: the best local optimum and every run.
    pub found: SearchResult,
    /// The supports placed on the search's best design and re-optimized; None
    /// with `--no-supports`.
    pub supported: Option<Supported>,
    /// The panel stage's figures: the count asked for and made, and why they
    /// differ.
    pub panel_report: PanelReport,
    /// The fill head `--max-fill-head` chose; None without it.
    pub fill_head: Option<HeadChoice>,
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

/// The panels of the working mesh (`--panels` of them, more only where the hard
/// rules of a cuttable panel need more; the report says why): the design every
/// later stage starts from, and the panel stage's report.
pub(super) fn panels(
    args: &Args,
    working: &TriMesh,
    file: &str,
) -> Result<(Design, PanelReport), Failure> {
    let spin = spinner("panels");
    let mut pp = PanelParams::default();
    pp.vsa.target = Target::Count(args.panels as usize);
    let made = make_panels(working, &pp).map_err(|e| Failure::new(Exit::Invalid, file, e))?;
    spin.finish_and_clear();
    Ok(made)
}

/// The sewn target of `design` and its stability map (at the optimizer's
/// contact tolerance): the orientations the search samples its starts from.
pub(super) fn stability_map(
    design: &Design,
    options: &OptimizeOptions,
    file: &str,
) -> Result<(TriMesh, StabilityMap), Failure> {
    let spin = spinner("stability map");
    let map_params = MapParams {
        epsilon_rel: options.physical.epsilon_rel,
        ..MapParams::default()
    };
    let sewn = design.mesh.to_trimesh();
    let map = StabilityMap::compute(&sewn, &map_params)
        .map_err(|e| Failure::new(Exit::Invalid, file, e))?;
    spin.finish_and_clear();
    Ok((sewn, map))
}

/// The unbalanced area fraction `--max-fill-head` aims below.
pub(super) const HEAD_AREA_THRESHOLD: f64 = 0.1;

/// With `--max-fill-head M`, the fill head chosen from the statics of `sewn` at
/// the first start `map` suggests (see [`choose_fill_head`]), set into `options`;
/// None without it.
pub(super) fn fill_head(
    args: &Args,
    sewn: &TriMesh,
    map: &StabilityMap,
    options: &mut OptimizeOptions,
    file: &str,
) -> Result<Option<HeadChoice>, Failure> {
    let Some(max) = args.max_fill_head else {
        return Ok(None);
    };
    let spin = spinner("choosing the fill head");
    let up = first_start_on(map);
    let p = &options.physical;
    let choice = choose_fill_head(
        sewn,
        &up,
        p.epsilon_rel,
        p.density,
        max,
        4,
        HEAD_AREA_THRESHOLD,
        &StaticsParams::default(),
    )
    .map_err(|e| Failure::new(Exit::NotConverged, file, e))?;
    spin.finish_and_clear();
    options.physical.fill_head_m = choice.fill_head_m;
    Ok(Some(choice))
}

/// The statics of the written target `sewn` hung along `up` at the plan's band,
/// density and fill head: the figures `formwork statics` prints for it.
pub(super) fn written_statics(
    sewn: &TriMesh,
    up: &[f64; 3],
    options: &OptimizeOptions,
    file: &str,
) -> Result<StaticsFigures, Failure> {
    let spin = spinner("statics");
    let up = nalgebra::Unit::new_normalize(nalgebra::Vector3::from(*up));
    let p = &options.physical;
    let params = StaticsParams::default();
    let s = hang_statics(sewn, &up, p.epsilon_rel, p.density, p.fill_head_m, &params)
        .map_err(|e| Failure::new(Exit::NotConverged, file, e))?;
    spin.finish_and_clear();
    Ok(s.figures(&params))
}

/// The orientation search: `design` optimized from the starts `map` suggests,
/// the best local optimum and every run.
pub(super) fn search_orientation(
    args: &Args,
    design: &Design,
    map: &StabilityMap,
    options: &OptimizeOptions,
    file: &str,
) -> Result<SearchResult, Failure> {
    let spin = spinner("optimizing panels and orientation");
    let found = search(design, map, &args.sampling(), options)
        .map_err(|e| Failure::new(Exit::NotConverged, file, e))?;
    spin.finish_and_clear();
    Ok(found)
}

/// The supports placed on the optimizer's result `best` (warm started from its
/// predicted shape), each followed by re-optimization; None with
/// `--no-supports`.
pub(super) fn supports(
    args: &Args,
    best: &Optimized,
    options: &OptimizeOptions,
    file: &str,
) -> Result<Option<Supported>, Failure> {
    if args.supports.no_supports {
        return Ok(None);
    }
    let spin = spinner("placing supports");
    let s = place_and_optimize(
        &best.design,
        best.params.up,
        Some(&best.predicted),
        options,
        &args.supports.options(),
    )
    .map_err(|e| support_failure(file, e))?;
    spin.finish_and_clear();
    Ok(Some(s))
}

/// A placement failure: a support option out of range is a usage error, a
/// target that is not a closed manifold invalid input, the rest a solver failure.
fn support_failure(file: &str, e: SupportError) -> Failure {
    let exit = match e {
        SupportError::Option { .. } => Exit::Usage,
        SupportError::TargetMismatch { .. } | SupportError::Mesh(_) => Exit::Invalid,
        SupportError::Physics(_) | SupportError::Solve(_) | SupportError::Optimize(_) => {
            Exit::NotConverged
        }
    };
    Failure::new(exit, format!("supports for {file}"), e)
}
