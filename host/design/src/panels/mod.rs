//! Panel initialization (paper §6.4–6.5, docs/architecture.md §4): segmentation of the working
//! mesh into near-planar disk patches, their flattening, the seams between them, and
//! the remeshing of flat panels.
//!
//! [`make_panels`] runs the whole stage: VSA ([`vsa`]) to a count or an error bound,
//! label clean-up and disk enforcement ([`disk`]), seam straightening ([`smooth`]),
//! flattening ([`flatten`]) with every panel checked for flips and boundary overlap
//! and its stretch measured ([`metrics`]) — a panel that flips or overlaps is split
//! and flattened again, a fragment too small to cut is merged into a neighbour that
//! can take it ([`merge`]), and the count is brought to the one asked for
//! ([`count`]) — and seam extraction ([`seams`]). The result is a [`Design`] and a
//! [`PanelReport`].
//! [`equalize`] is applied where a design is finished (after optimization), not here,
//! and so is [`split`], which cuts one panel of a finished design where its deviation is.

pub mod count;
pub mod disk;
pub mod equalize;
pub mod fair;
pub mod flatten;
pub mod merge;
pub mod metrics;
pub mod recut;
pub mod remesh;
pub mod report;
pub mod seams;
pub mod slits;
pub mod smooth;
pub mod spd;
pub mod split;
pub mod svg;
pub mod vsa;

use crate::model::{Design, Panel, SewnMesh};
use disk::{enforce_disks, region_topologies, split_region, RegionTopology};
use flatten::{FlattenError, FlattenParams, Patch};
use formwork_mesh::{MeshError, Topology, TriMesh};
use metrics::FlatMetrics;
pub use report::{PanelInfo, PanelReport, SeamSummary};
use smooth::SmoothParams;
use std::collections::HashMap;
use vsa::{Target, VsaParams};

/// Every tunable of the panel stage.
#[derive(Clone, Debug)]
pub struct PanelParams {
    /// Segmentation target and VSA iterations.
    pub vsa: VsaParams,
    /// Flattening iterations.
    pub flatten: FlattenParams,
    /// Boundary smoothing.
    pub smooth: SmoothParams,
    /// The stretch s a flattening should stay within ([1/s, s] for its principal
    /// stretches; default 1.2): a preference and a reported figure, never a reason
    /// to add panels — merges toward a count prefer the least stretched union, and
    /// the report counts the panels outside it.
    pub max_stretch: f64,
    /// A panel smaller than this fraction of the surface area is merged into a
    /// neighbour where the union passes the checks ([`merge`]; default 0.005, a
    /// few centimetres across on a half-metre cast). Dimensionless; 0 merges nothing.
    pub min_panel_area_rel: f64,
}

impl Default for PanelParams {
    fn default() -> Self {
        Self {
            vsa: VsaParams::default(),
            flatten: FlattenParams::default(),
            smooth: SmoothParams::default(),
            max_stretch: 1.2,
            min_panel_area_rel: 0.005,
        }
    }
}

/// Why the panel stage failed.
#[derive(Debug, thiserror::Error)]
pub enum PanelError {
    /// The mesh is not an oriented 2-manifold.
    #[error("{0}")]
    Mesh(#[from] MeshError),
    /// The mesh has no faces.
    #[error("the mesh has no faces")]
    Empty,
    /// The smoothing solve of the boundary re-cut failed.
    #[error("the seams could not be re-cut: {0}")]
    Recut(String),
    /// A single triangle could not be flattened (it is degenerate).
    #[error("face {face} could not be flattened: {cause}")]
    Unflattenable {
        /// A face of the offending patch.
        face: usize,
        /// The flattening error.
        cause: FlattenError,
    },
}

/// A region's flat coordinates (m) and their metrics.
type Flat = (Vec<[f64; 2]>, FlatMetrics);

/// The local patch of a region: its vertices renumbered in ascending global order.
fn patch_of(mesh: &TriMesh, top: &RegionTopology) -> Patch {
    let local = |v: usize| seams::local_index(top, v);
    Patch {
        positions: top.vertices.iter().map(|&v| mesh.positions[v]).collect(),
        faces: top
            .faces
            .iter()
            .map(|&f| mesh.faces[f].map(local))
            .collect(),
        boundary: top.loops[0].iter().map(|e| local(e.from)).collect(),
    }
}

/// True when a flattening keeps the hard rules of a cuttable panel: no flipped
/// triangle and a simple outline. The stretch is measured, not ruled on.
fn acceptable(m: &FlatMetrics) -> bool {
    m.flipped_triangles == 0 && !m.boundary_overlap
}

/// Flattenings by face set: None where the region breaks a hard rule.
type Cache = HashMap<Vec<usize>, Option<Flat>>;

/// The stretch score ([`count::stretch_score`]) of a flattening.
fn score_of(flat: &Flat) -> f64 {
    count::stretch_score(flat.1.min_stretch, flat.1.max_stretch)
}

/// The stretch score of `union`'s flattening (flattened and cached on first use),
/// None when it breaks a hard rule or cannot be flattened.
fn union_score(
    cache: &mut Cache,
    mesh: &TriMesh,
    union: &RegionTopology,
    params: &PanelParams,
) -> Option<f64> {
    cache
        .entry(union.faces.clone())
        .or_insert_with(|| flatten_region(mesh, union, params).ok().flatten())
        .as_ref()
        .filter(|flat| flat.1.slit_vertices == 0)
        .map(score_of)
}

/// The regions after flattening, and how the count ended against a target.
struct Flattened {
    count: usize,
    flats: Vec<Flat>,
    /// True when the splits toward the target used up their budget.
    steps_spent: bool,
}

/// Flattens every region, splitting those that break a hard rule until all keep
/// them, opens slits ([`slits`]: the triangles along a stretch of outline lying
/// on another go to the neighbouring panels; no merge makes a union with a
/// slit), merges fragments ([`merge`]) one at a time while one can be merged, and
/// with a `target` count brings the count to it ([`count`]) with at most
/// 2·target + 8 splits toward it (a split whose half breaks a rule is cut again,
/// which later merges may undo; the bound ends such a cycle, and since merges
/// only lower the count and their unions keep every rule, the loop ends) and as
/// many rounds of slit openings (one panel giving triangles to another may give
/// the other a slit).
/// Flattenings are cached by face set, so only the regions a split or a merge
/// touched are redone.
fn flatten_all(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &mut [usize],
    mut count: usize,
    target: Option<usize>,
    params: &PanelParams,
) -> Result<Flattened, PanelError> {
    let mut cache = Cache::new();
    let min_area = params.min_panel_area_rel * mesh.area();
    let budget = 2 * target.unwrap_or(0) + 8;
    let mut steps = 0;
    let mut openings = 0;
    loop {
        let tops = region_topologies(mesh, topo, labels, count);
        let mut failed = Vec::new();
        for (r, top) in tops.iter().enumerate() {
            if !cache.contains_key(&top.faces) {
                let flat = flatten_region(mesh, top, params)?;
                cache.insert(top.faces.clone(), flat);
            }
            if cache[&top.faces].is_none() {
                failed.push(r);
            }
        }
        if !failed.is_empty() {
            for r in failed {
                tracing::debug!(
                    region = r,
                    "panel flips or overlaps when flattened; splitting it"
                );
                if split_region(mesh, topo, labels, r, count) {
                    count += 1;
                }
            }
            count = enforce_disks(mesh, topo, labels, count);
            continue;
        }
        if openings < budget && open_slits(mesh, labels, &tops, &cache) {
            openings += 1;
            count = enforce_disks(mesh, topo, labels, count);
            continue;
        }
        let fragment = merge::find_merge(mesh, topo, labels, &tops, min_area, |union| {
            union_score(&mut cache, mesh, union, params).is_some()
        });
        if let Some(m) = fragment {
            tracing::debug!(from = m.from, into = m.into, "merging a small panel");
            count = merge::apply(labels, &m, count);
            continue;
        }
        if let Some(n) = target {
            if count > n {
                let m = count::best_merge(mesh, topo, labels, &tops, |union| {
                    union_score(&mut cache, mesh, union, params)
                });
                if let Some(m) = m {
                    tracing::debug!(from = m.from, into = m.into, "merging toward the count");
                    count = merge::apply(labels, &m, count);
                    continue;
                }
            } else if count < n && steps < budget {
                let scores: Vec<f64> = tops
                    .iter()
                    .map(|t| cache[&t.faces].as_ref().map_or(1.0, score_of))
                    .collect();
                if let Some(r) = count::worst_panel(mesh, &tops, &scores, 4.0 * min_area) {
                    if split_region(mesh, topo, labels, r, count) {
                        tracing::debug!(region = r, "splitting toward the count");
                        count = enforce_disks(mesh, topo, labels, count + 1);
                        steps += 1;
                        continue;
                    }
                }
            }
        }
        let flats = tops
            .iter()
            .map(|t| cache[&t.faces].clone().expect("every region passed"))
            .collect();
        return Ok(Flattened {
            count,
            flats,
            steps_spent: steps >= budget && target.is_some_and(|n| count < n),
        });
    }
}

/// Moves the triangles [`slits::openings`] names for every region whose flattening
/// has a slit, one region per neighbourhood in a round (a region giving or taking
/// triangles is not opened again in the same round, since its flattening is then
/// stale); true when any moved.
fn open_slits(
    mesh: &TriMesh,
    labels: &mut [usize],
    tops: &[RegionTopology],
    cache: &Cache,
) -> bool {
    let mut touched = vec![false; tops.len()];
    let mut moved = false;
    for (r, top) in tops.iter().enumerate() {
        let Some((uv, m)) = &cache[&top.faces] else {
            continue;
        };
        if touched[r] || m.slit_vertices == 0 {
            continue;
        }
        let moves = slits::openings(mesh, labels, r, top, uv);
        if moves.iter().any(|&(_, q)| touched[q]) || moves.is_empty() {
            continue;
        }
        tracing::debug!(region = r, faces = moves.len(), "opening a slit");
        touched[r] = true;
        for (f, q) in moves {
            touched[q] = true;
            labels[f] = q;
        }
        moved = true;
    }
    moved
}

/// Flattens one region and checks it: None when it breaks a hard rule (or its
/// flattening fails) and has more than one face, which can be split.
fn flatten_region(
    mesh: &TriMesh,
    top: &RegionTopology,
    params: &PanelParams,
) -> Result<Option<Flat>, PanelError> {
    let patch = patch_of(mesh, top);
    let uv = match flatten::flatten(&patch, &params.flatten) {
        Ok(uv) => uv,
        Err(cause) if top.faces.len() == 1 => {
            return Err(PanelError::Unflattenable {
                face: top.faces[0],
                cause,
            })
        }
        Err(_) => return Ok(None),
    };
    let m = metrics::measure(&patch, &uv);
    let ok = acceptable(&m) || top.faces.len() == 1;
    Ok(ok.then(|| (uv.iter().map(|p| [p.x, p.y]).collect(), m)))
}

/// Renumbers regions by their smallest face, so panel ids do not depend on the order
/// in which splits happened; returns the new label of every old one.
fn canonical_labels(labels: &mut [usize], count: usize) -> Vec<usize> {
    let mut first = vec![usize::MAX; count];
    for (f, &l) in labels.iter().enumerate() {
        first[l] = first[l].min(f);
    }
    let mut order: Vec<usize> = (0..count).collect();
    order.sort_by_key(|&r| first[r]);
    let mut rank = vec![0; count];
    for (i, &r) in order.iter().enumerate() {
        rank[r] = i;
    }
    for l in labels.iter_mut() {
        *l = rank[*l];
    }
    rank
}

/// One run of segmentation, disk enforcement, smoothing and flattening.
struct Built {
    count: usize,
    sewn: TriMesh,
    tops: Vec<RegionTopology>,
    flats: Vec<Flat>,
    segmented: usize,
    vsa_error: f64,
    turning_before: f64,
    turning_after: f64,
    steps_spent: bool,
}

/// Rounds of holding in [`recut_flattenable`] at most.
const HOLD_ROUNDS: usize = 4;

/// The regions of `labels` cut along smooth boundaries ([`recut`]), checked
/// and cut again, for at most [`HOLD_ROUNDS`] rounds, with what broke a hard
/// rule held ([`recut::Held`]): the old corners of every cut piece that flips
/// when its region is flattened are pinned (the boundary then passes through
/// the corner instead of cutting off a sliver beside it), and where no piece
/// flips, a region that is no disk, overlaps itself or flips away from a cut
/// keeps its faces and those around it as they were (its first outline passed
/// the checks); a region in more than one piece is left to the caller's merge
/// of fragments. What
/// is left after the last round is for the caller's checks.
fn recut_flattenable(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    count: usize,
    rp: &recut::RecutParams,
    params: &PanelParams,
) -> Result<recut::Recut, PanelError> {
    let failed = |e: String| PanelError::Recut(e);
    let mut held = recut::Held::default();
    let mut round = 0;
    loop {
        let cut = recut::recut(mesh, topo, labels, count, rp, &held)
            .map_err(|e| failed(e.to_string()))?;
        round += 1;
        if round > HOLD_ROUNDS {
            return Ok(cut);
        }
        let cut_topo = Topology::new(&cut.mesh).map_err(|e| failed(e.to_string()))?;
        let old = mesh.positions.len();
        let (mut pins, mut regions) = (Vec::new(), Vec::new());
        for (r, top) in region_topologies(&cut.mesh, &cut_topo, &cut.labels, cut.count)
            .iter()
            .enumerate()
        {
            if top.components > 1 {
                // A piece cut off beside a snapped crossing: a fragment the
                // caller's merge gives to a neighbour.
                continue;
            }
            let flat = top
                .is_disk()
                .then(|| flatten::flatten(&patch_of(&cut.mesh, top), &params.flatten).ok())
                .flatten();
            let Some(uv) = flat else {
                regions.push(cut.region_of[r]);
                continue;
            };
            let patch = patch_of(&cut.mesh, top);
            let mut away = false;
            for (k, f) in patch.faces.iter().enumerate() {
                let [a, b, c] = f.map(|v| uv[v]);
                let face = cut.mesh.faces[top.faces[k]];
                if (b - a).perp(&(c - a)) <= 0.0 {
                    if face.iter().any(|&v| v >= old) {
                        pins.extend(face.iter().copied().filter(|&v| v < old));
                    } else {
                        away = true;
                    }
                }
            }
            if away || metrics::measure(&patch, &uv).boundary_overlap {
                regions.push(cut.region_of[r]);
            }
        }
        let before = (held.vertices.len(), held.faces.len());
        held.vertices.extend(pins);
        // Pins first: a sliver's flip can make its region's outline overlap.
        if held.vertices.len() > before.0 {
            regions.clear();
        }
        for (f, &l) in labels.iter().enumerate() {
            if regions.contains(&l) {
                for &v in &mesh.faces[f] {
                    held.faces.extend(topo.vertex_faces(v).iter().copied());
                }
            }
        }
        if (held.vertices.len(), held.faces.len()) == before {
            return Ok(cut);
        }
        tracing::debug!(
            vertices = held.vertices.len(),
            faces = held.faces.len(),
            "re-cut regions break a rule; holding"
        );
    }
}

/// How a run of the stage treats the segmentation's boundaries.
#[derive(Clone, Copy, PartialEq)]
enum Seams {
    /// Slide the seam vertices along the surface ([`smooth`]).
    Slide,
    /// Cut the mesh along smooth boundaries ([`recut`]) and flatten again.
    Recut,
    /// Leave them where the segmentation put them.
    Keep,
}

/// One run of the stage with its boundaries treated as `seams` says.
fn build(
    mesh: &TriMesh,
    topo: &Topology,
    params: &PanelParams,
    seams: Seams,
) -> Result<Built, PanelError> {
    let partition = vsa::segment(mesh, topo, &params.vsa);
    let vsa_error = vsa::normalized_error(mesh, &partition);
    let segmented = partition.proxies.len();
    let mut labels = partition.labels;
    let mut count = segmented;
    smooth::smooth_labels(topo, &mut labels, count, params.smooth.label_passes);
    count = enforce_disks(mesh, topo, &mut labels, count);
    let turning_before = smooth::mean_seam_turning(mesh, topo, &labels);
    let sewn = if seams == Seams::Slide {
        smooth::straighten_seams(mesh, topo, &labels, &params.smooth)
    } else {
        mesh.clone()
    };
    let target = match params.vsa.target {
        Target::Count(n) => Some(n),
        Target::Error(_) => None,
    };
    let mut flattened = flatten_all(&sewn, topo, &mut labels, count, target, params)?;
    let (sewn, cut_topo) = match (&params.smooth.recut, seams) {
        (Some(rp), Seams::Recut) => {
            // The final labels, cut along smooth curves; the cut regions are
            // checked and flattened again (a flip or an overlap is split as
            // before, a fragment merged).
            let cut = recut_flattenable(&sewn, topo, &labels, flattened.count, rp, params)?;
            let cut_topo =
                Topology::new(&cut.mesh).map_err(|e| PanelError::Recut(e.to_string()))?;
            labels = cut.labels;
            let count = enforce_disks(&cut.mesh, &cut_topo, &mut labels, cut.count);
            let steps_spent = flattened.steps_spent;
            flattened = flatten_all(&cut.mesh, &cut_topo, &mut labels, count, target, params)?;
            flattened.steps_spent |= steps_spent;
            (cut.mesh, Some(cut_topo))
        }
        _ => (sewn, None),
    };
    let topo = cut_topo.as_ref().unwrap_or(topo);
    let count = flattened.count;
    let rank = canonical_labels(&mut labels, count);
    let mut flats_by_rank = vec![None; count];
    for (r, flat) in flattened.flats.into_iter().enumerate() {
        flats_by_rank[rank[r]] = Some(flat);
    }
    let flats: Vec<Flat> = flats_by_rank.into_iter().flatten().collect();
    let tops = region_topologies(&sewn, topo, &labels, count);
    let turning_after = smooth::mean_seam_turning(&sewn, topo, &labels);
    Ok(Built {
        count,
        sewn,
        tops,
        flats,
        segmented,
        vsa_error,
        turning_before,
        turning_after,
        steps_spent: flattened.steps_spent,
    })
}

/// Why a design has `count` panels where `n` were asked for (None when it has
/// `n`): the hard rule that stopped the merges or the splits.
fn count_reason(
    n: usize,
    count: usize,
    genus: usize,
    closed: bool,
    steps_spent: bool,
    max_stretch: f64,
) -> Option<String> {
    let why = if count == n {
        return None;
    } else if steps_spent {
        "the splits toward the count used up their budget (halves that flip or overlap are cut again, and merging them back undoes the split)".to_string()
    } else if count < n {
        "no panel is large enough to cut in two without leaving a fragment too small to sew"
            .to_string()
    } else {
        let closed = if closed && n == 1 {
            "; a closed surface is never one disk"
        } else {
            ""
        };
        let handles = if genus > 0 {
            format!(
                "; the surface has genus {genus}, so the seams must cut through its {genus} handle{s} and a union that closes around a handle is a ring, not a disk",
                s = if genus == 1 { "" } else { "s" }
            )
        } else {
            String::new()
        };
        format!("every panel must be a topological disk that flattens without a flipped triangle or a self-overlapping outline, and no two neighbouring panels' union is one{closed}{handles}")
    };
    let stretch = if count > n {
        format!(" (the stretch bound {max_stretch} is a preference and raised nothing)")
    } else {
        String::new()
    };
    Some(format!(
        "requested {n} panels; made {count}: {why}{stretch}"
    ))
}

/// Segments, flattens and sews `mesh` (a closed or open oriented 2-manifold, m).
///
/// With [`Target::Count`] the design has that many panels unless the hard rules
/// of a cuttable panel (a disk, no flipped triangle, a simple outline) stop the
/// merges or splits that reach it ([`count`]); the report's notes then say why.
/// The stretch of every flattening is reported, never ruled on.
///
/// The returned design's sewn mesh has the vertices of `mesh` first, in their order.
/// By default its faces are those of `mesh` in the same order, with seam vertices
/// slid along the surface (see [`smooth`]); with [`SmoothParams::recut`] the seam
/// vertices stay and the triangles the smooth boundaries cross are cut, the pieces
/// in their triangles' planes, the new vertices after the old ones ([`recut`]).
pub fn make_panels(
    mesh: &TriMesh,
    params: &PanelParams,
) -> Result<(Design, PanelReport), PanelError> {
    if mesh.faces.is_empty() {
        return Err(PanelError::Empty);
    }
    let topo = Topology::new(mesh)?;
    let Built {
        count,
        sewn,
        tops,
        flats,
        segmented,
        vsa_error,
        turning_before,
        turning_after,
        steps_spent,
    } = {
        let mut tries = if params.smooth.recut.is_some() {
            vec![Seams::Recut, Seams::Slide, Seams::Keep]
        } else {
            vec![Seams::Slide, Seams::Keep]
        }
        .into_iter()
        .peekable();
        loop {
            let seams = tries.next().unwrap_or(Seams::Keep);
            match build(mesh, &topo, params, seams) {
                // A seam slid flat across a triangle that the cascade then cut
                // out on its own, or a re-cut that failed: the triangles of
                // `mesh` itself all have an area, so the stage runs again the
                // next way, last with its seams where the segmentation put them.
                Err(e @ (PanelError::Unflattenable { .. } | PanelError::Recut(_)))
                    if tries.peek().is_some() =>
                {
                    tracing::debug!(%e, "panels again with the seams treated the next way");
                }
                built => break built?,
            }
        }
    };

    let panels: Vec<Panel> = tops
        .iter()
        .zip(&flats)
        .enumerate()
        .map(|(id, (top, (uv, _)))| Panel {
            id,
            vertices_2d: uv.clone(),
            triangles: top
                .faces
                .iter()
                .map(|&f| sewn.faces[f].map(|v| seams::local_index(top, v)))
                .collect(),
            sewn_vertices: top.vertices.clone(),
            sewn_faces: top.faces.clone(),
        })
        .collect();
    let design = Design {
        mesh: SewnMesh {
            positions: sewn.positions.iter().map(|p| [p.x, p.y, p.z]).collect(),
            faces: sewn.faces.clone(),
        },
        panels,
        seams: seams::extract_seams(&tops),
        orientation: None,
        supports: Default::default(),
    };
    let genus = topo.genus();
    let mut notes = Vec::new();
    if let Target::Count(n) = params.vsa.target {
        if let Some(note) = count_reason(
            n,
            count,
            genus,
            topo.is_closed(),
            steps_spent,
            params.max_stretch,
        ) {
            tracing::debug!("{note}");
            notes.push(note);
        }
    }
    let infos = flats
        .iter()
        .zip(&tops)
        .enumerate()
        .map(|(id, ((_, m), t))| PanelInfo::new(id, t.faces.len(), t.is_disk(), m))
        .collect();
    let report = PanelReport {
        requested_panels: match params.vsa.target {
            Target::Count(n) => Some(n),
            Target::Error(_) => None,
        },
        segmented_panels: segmented,
        vsa_error,
        seam_turning_before_rad: turning_before,
        seam_turning_after_rad: turning_after,
        panels: infos,
        seams: SeamSummary::of(&design),
        genus,
        stretch_preference: params.max_stretch,
        notes,
    };
    Ok((design, report))
}
