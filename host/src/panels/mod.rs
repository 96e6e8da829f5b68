//! Panel initialization (paper §6.4–6.5, docs/architecture.md §4): segmentation of the working
//! mesh into near-planar disk patches, their flattening, the seams between them, and
//! the remeshing of flat panels.
//!
//! [`make_panels`] runs the whole stage: VSA ([`vsa`]) to a count or an error bound,
//! label clean-up and disk enforcement ([`disk`]), seam straightening ([`smooth`]),
//! flattening ([`flatten`]) with every panel checked for flips, boundary overlap and
//! stretch ([`metrics`]) — a panel that fails is split and flattened again, and a
//! fragment too small to cut is merged into a neighbour that can take it
//! ([`merge`]) — and seam extraction ([`seams`]). The result is a [`Design`] and a [`PanelReport`].
//! [`equalize`] is applied where a design is finished (after optimization), not here.

pub mod disk;
pub mod equalize;
pub mod flatten;
pub mod merge;
pub mod metrics;
pub mod remesh;
pub mod report;
pub mod seams;
pub mod smooth;
pub mod spd;
pub mod svg;
pub mod vsa;

use crate::mesh::{MeshError, Topology, TriMesh};
use crate::model::{Design, Panel, SewnMesh};
use disk::{enforce_disks, region_topologies, split_region, RegionTopology};
use flatten::{FlattenError, FlattenParams, Patch};
use metrics::FlatMetrics;
pub use report::{PanelInfo, PanelReport, SeamSummary};
use smooth::SmoothParams;
use std::collections::{HashMap, HashSet};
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
    /// A panel whose principal stretches leave [1/s, s] is split (default 1.2).
    pub max_stretch: f64,
    /// A panel smaller than this fraction of the surface area is merged into a
    /// neighbour where the union passes the checks ([`merge`]; default 0.005:
    /// 28 cm² of the 0.55 m² of the bunny at 0.5 m). Dimensionless; 0 merges nothing.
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

/// True when a flattening is acceptable: no flips, no overlap, stretch in bounds.
fn acceptable(m: &FlatMetrics, max_stretch: f64) -> bool {
    m.flipped_triangles == 0
        && !m.boundary_overlap
        && m.max_stretch <= max_stretch
        && m.min_stretch >= 1.0 / max_stretch
}

/// Flattens every region, splitting those that fail until all pass, then merges
/// fragments ([`merge`]) one at a time while one can be merged. Flattenings are
/// cached by face set, so only the regions a split or a merge touched are redone.
fn flatten_all(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &mut [usize],
    mut count: usize,
    params: &PanelParams,
) -> Result<(usize, Vec<RegionTopology>, Vec<Flat>), PanelError> {
    let mut cache: HashMap<Vec<usize>, Flat> = HashMap::new();
    let mut unmergeable: HashSet<Vec<usize>> = HashSet::new();
    let min_area = params.min_panel_area_rel * mesh.area();
    loop {
        let tops = region_topologies(mesh, topo, labels, count);
        let mut failed = Vec::new();
        for (r, top) in tops.iter().enumerate() {
            if cache.contains_key(&top.faces) {
                continue;
            }
            match flatten_region(mesh, top, params)? {
                Some(flat) => {
                    cache.insert(top.faces.clone(), flat);
                }
                None => failed.push(r),
            }
        }
        if failed.is_empty() {
            let merge = merge::find_merge(mesh, topo, labels, &tops, min_area, |union| {
                if unmergeable.contains(&union.faces) {
                    return false;
                }
                match flatten_region(mesh, union, params) {
                    Ok(Some(flat)) => {
                        cache.insert(union.faces.clone(), flat);
                        true
                    }
                    _ => {
                        unmergeable.insert(union.faces.clone());
                        false
                    }
                }
            });
            if let Some(m) = merge {
                tracing::debug!(from = m.from, into = m.into, "merging a small panel");
                count = merge::apply(labels, &m, count);
                continue;
            }
            let flats = tops.iter().map(|t| cache[&t.faces].clone()).collect();
            return Ok((count, tops, flats));
        }
        for r in failed {
            tracing::debug!(
                region = r,
                "panel fails the flattening checks; splitting it"
            );
            if split_region(mesh, topo, labels, r, count) {
                count += 1;
            }
        }
        count = enforce_disks(mesh, topo, labels, count);
    }
}

/// Flattens one region and checks it: None when it fails the checks (or its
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
    let ok = acceptable(&m, params.max_stretch) || top.faces.len() == 1;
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
}

fn build(mesh: &TriMesh, topo: &Topology, params: &PanelParams) -> Result<Built, PanelError> {
    let partition = vsa::segment(mesh, topo, &params.vsa);
    let vsa_error = vsa::normalized_error(mesh, &partition);
    let segmented = partition.proxies.len();
    let mut labels = partition.labels;
    let mut count = segmented;
    smooth::smooth_labels(topo, &mut labels, count, params.smooth.label_passes);
    count = enforce_disks(mesh, topo, &mut labels, count);
    let turning_before = smooth::mean_seam_turning(mesh, topo, &labels);
    let sewn = smooth::straighten_seams(mesh, topo, &labels, &params.smooth);
    let (count, _, flats) = flatten_all(&sewn, topo, &mut labels, count, params)?;
    let rank = canonical_labels(&mut labels, count);
    let mut flats_by_rank = vec![None; count];
    for (r, flat) in flats.into_iter().enumerate() {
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
    })
}

/// Segments, flattens and sews `mesh` (a closed or open oriented 2-manifold, m).
///
/// The returned design's sewn mesh has the faces of `mesh` in the same order and its
/// vertices with seam vertices slid along the surface (see [`smooth`]).
pub fn make_panels(
    mesh: &TriMesh,
    params: &PanelParams,
) -> Result<(Design, PanelReport), PanelError> {
    if mesh.faces.is_empty() {
        return Err(PanelError::Empty);
    }
    let topo = Topology::new(mesh)?;
    let mut built = build(mesh, &topo, params)?;
    let mut searched = false;
    if let Target::Count(n) = params.vsa.target {
        // The split cascade is valid but may overshoot; a VSA asked for more panels
        // directly gives flatter ones. Bisect for the smallest count that needs no
        // raise (treating "needs no raise" as monotone in the count), keeping the
        // smallest valid result seen.
        let (mut lo, mut hi) = (n + 1, built.count);
        while lo < hi {
            searched = true;
            let mid = lo + (hi - lo) / 2;
            let mut p = params.clone();
            p.vsa.target = Target::Count(mid);
            // A count whose cascade cuts a region down to one triangle that
            // cannot be flattened (a seam slid flat across it) is one that
            // needs a raise; the result in hand stays valid.
            let trial = match build(mesh, &topo, &p) {
                Ok(trial) => trial,
                Err(e @ PanelError::Unflattenable { .. }) => {
                    tracing::debug!(count = mid, %e, "panel count skipped");
                    lo = mid + 1;
                    continue;
                }
                Err(e) => return Err(e),
            };
            if trial.count <= mid {
                hi = mid;
            } else {
                lo = mid + 1;
            }
            if trial.count < built.count {
                built = trial;
            }
        }
    }
    let Built {
        count,
        sewn,
        tops,
        flats,
        segmented,
        vsa_error,
        turning_before,
        turning_after,
    } = built;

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
    let mut notes = Vec::new();
    if let Target::Count(n) = params.vsa.target {
        if count > n {
            let how = if searched {
                "the smallest count found"
            } else {
                "the count"
            };
            let note = format!(
                "requested {n} panels; raised to {count}, {how} for which every panel is a disk that flattens without flips within stretch {}",
                params.max_stretch
            );
            tracing::warn!("{note}");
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
        notes,
    };
    Ok((design, report))
}
