//! One panel cut in two where the deviation of a design is:
//! the step between two panel counts that keeps every other panel as it is.
//!
//! **Which panel.** With dᵥ the distance of sewn vertex v's predicted position
//! from the target surface, panel k carries the squared deviation
//! Dₖ = Σ_{f∈k} (A_f/3) Σ_{v∈f} dᵥ² (m⁴, A_f the target area of face f), and
//! its share Dₖ / Σⱼ Dⱼ is the part of the deviation term of the objective
//! (a sum of dᵥ²) that lies on it, measured on the surface rather than per
//! vertex so that a remeshed, finer panel does not count for more. The panel
//! with the largest share is cut. The share, not the per-panel maximum: the
//! vertex of the largest deviation often lies on a seam shared by two or three
//! panels, which the maximum cannot tell apart, while the share says where
//! most of the error is; squared, a concentrated peak counts more than the
//! same deviation spread thin.
//!
//! **Where the cut goes.** A straight line in the panel's flat coordinates X
//! through the deviation centre c = Σ_f Σ_{v∈f} A_f dᵥ² Xᵥ / Σ_f Σ_{v∈f} A_f dᵥ²
//! (the area centroid when the panel does not deviate): a face goes to the
//! side its flat centroid lies on. Lines at `directions` angles evenly spread
//! over 180° are tried; a line is kept when both sides are topological disks
//! on the sewn surface ([`super::disk`]), each has at least `min_part_share`
//! of the panel's area and [`super::PanelParams::min_panel_area_rel`] of the
//! surface's, and each part's flat outline keeps the hard rules (no flipped
//! triangle, no self-overlapping outline, no slit). Of the kept lines the one
//! with the shortest cut (the new seam's length on the sewn surface, the
//! sewing it costs) wins, ties by the first angle. A straight line in the
//! pattern is a smooth curve on the surface, and the seam passes through the
//! error, where its new freedom is needed.
//!
//! **The new design.** Both parts keep the panel's own flat coordinates (the
//! optimized ones): cut from one planar embedding with no flipped triangle and
//! a simple outline, each part is embedded too, and sewn back together along
//! the cut the two parts are the uncut panel, so the split design starts at
//! the parent's equilibrium and an optimizer started from it continues from
//! where the parent ended, with the cut's freedom added. A fresh flattening
//! of the parts would throw the optimized shape of the panel away. Only the
//! cut's own vertices (those not on the panel's outline) move, in the flat
//! frame and in both parts alike: each onto the cut line, or as far toward
//! it as leaves every triangle beside it a quarter of its signed area, so the
//! new sew line is the straight line of the cut, not a stair-step along mesh
//! edges (the 3-D seam, the sewn vertices, is unchanged); that moves the
//! start off the parent's equilibrium by the stair-step's teeth. When the
//! moved parts would break a hard rule, the cut is left as it was. The first part
//! keeps the panel's id, the second is appended as the last panel; every
//! other panel, its faces and flat coordinates, and every seam between two
//! other panels are kept; the seams of the cut panel are rebuilt from the new
//! labelling ([`super::seams::extract_seams`]) and all seams renumbered in
//! their usual order (by panels, then first sewn vertex).
//!
//! **Too wide for the roll.** The same cut, made by [`split_widest`] for a
//! panel whose extent across the warp is wider than the fabric roll: through
//! the middle of that extent, along the warp or within 30° of it, the line
//! whose wider part is narrowest winning.

use super::disk::{region_topology, RegionTopology};
use super::flatten::Patch;
use super::metrics::{measure, FlatMetrics};
use super::seams::extract_seams;
use crate::model::{Design, ModelError, Panel, Seam};
use formwork_mesh::{Bvh, MeshError, Topology, TriMesh};
use nalgebra::{Point3, Vector2};
use serde::Serialize;
use std::collections::HashMap;
use std::f64::consts::PI;

/// Tunables of the split.
#[derive(Clone, Debug)]
pub struct SplitParams {
    /// Cut directions tried, evenly spread over 180° (default 12: every 15°).
    pub directions: usize,
    /// Smallest share of the panel's area either part may have
    /// (dimensionless, default 0.2).
    pub min_part_share: f64,
    /// Smallest share of the surface's area either part may have
    /// (dimensionless, default 0.005, the panel stage's fragment bound).
    pub min_part_area_rel: f64,
}

impl Default for SplitParams {
    fn default() -> Self {
        Self {
            directions: 12,
            min_part_share: 0.2,
            min_part_area_rel: 0.005,
        }
    }
}

/// Why no panel could be split.
#[derive(Debug, thiserror::Error)]
pub enum SplitError {
    /// The design's sewn mesh is not an oriented 2-manifold.
    #[error("{0}")]
    Mesh(#[from] MeshError),
    /// The predicted positions do not match the sewn vertices.
    #[error("{got} predicted positions for {expected} sewn vertices")]
    Positions {
        /// Positions given.
        got: usize,
        /// Sewn vertices of the design.
        expected: usize,
    },
    /// A panel holds one sewn vertex twice (a panel sewn to itself), which the
    /// split does not cut.
    #[error("panel {panel} holds sewn vertex {vertex} twice")]
    SewnToItself {
        /// The panel.
        panel: usize,
        /// The sewn vertex.
        vertex: usize,
    },
    /// No straight cut of the panel leaves two parts within the rules of the
    /// module doc.
    #[error("panel {panel} has no straight cut through its deviation into two disks of at least {min_share} of its area each that keep the hard rules ({directions} directions tried)")]
    Uncuttable {
        /// The panel.
        panel: usize,
        /// Directions tried.
        directions: usize,
        /// The smallest area share of a part.
        min_share: f64,
    },
    /// The split design failed its own validation.
    #[error("split design: {0}")]
    Invalid(#[from] ModelError),
}

/// How much of the deviation one panel carries.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PanelShare {
    /// Its share of the squared deviation Σ Dₖ (module doc; 0 when nothing
    /// deviates), dimensionless.
    pub deviation_share: f64,
    /// Its share of the surface area, dimensionless.
    pub area_share: f64,
    /// Largest deviation of one of its vertices, m.
    pub max_m: f64,
}

/// What [`split_worst`] did.
#[derive(Clone, Debug)]
pub struct Split {
    /// The design with the panel cut in two.
    pub design: Design,
    /// The panel that was cut (its first part keeps this id).
    pub panel: usize,
    /// The id of its second part (the last panel).
    pub new_panel: usize,
    /// Every panel's share of the deviation before the cut, by id.
    pub shares: Vec<PanelShare>,
    /// Length of the cut on the sewn surface, m.
    pub cut_length_m: f64,
    /// Direction of the cut line in the panel's flat coordinates, rad from x
    /// (the warp).
    pub cut_angle_rad: f64,
    /// The point of the panel's flat coordinates the cut line passes through
    /// (its deviation centre), m.
    pub cut_centre: Vector2<f64>,
    /// The two parts' flat figures (measured against the target).
    pub parts: [FlatMetrics; 2],
}

/// Per vertex of `design`'s sewn mesh, the distance of `predicted` (m) from
/// its target surface, m.
fn distances(target: &TriMesh, predicted: &[Point3<f64>]) -> Vec<f64> {
    let bvh = Bvh::new(target);
    predicted
        .iter()
        .map(|p| bvh.closest_point(target, p).map_or(0.0, |c| c.distance))
        .collect()
}

/// Every panel's share of the squared deviation and of the area (module doc)
/// for per-sewn-vertex distances `d` (m).
pub fn shares(design: &Design, target: &TriMesh, d: &[f64]) -> Vec<PanelShare> {
    let mut dev = vec![0.0; design.panels.len()];
    let mut area = vec![0.0; design.panels.len()];
    let mut max_m = vec![0.0_f64; design.panels.len()];
    for (k, p) in design.panels.iter().enumerate() {
        for &f in &p.sewn_faces {
            let a = target.face_area(f);
            area[k] += a;
            for v in target.faces[f] {
                dev[k] += a / 3.0 * d[v] * d[v];
                max_m[k] = max_m[k].max(d[v]);
            }
        }
    }
    let (dt, at): (f64, f64) = (dev.iter().sum(), area.iter().sum());
    (0..design.panels.len())
        .map(|k| PanelShare {
            deviation_share: if dt > 0.0 { dev[k] / dt } else { 0.0 },
            area_share: area[k] / at,
            max_m: max_m[k],
        })
        .collect()
}

/// The panels of at least two faces by decreasing deviation share, ties by
/// the lower id.
fn by_share(design: &Design, shares: &[PanelShare]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..shares.len())
        .filter(|&k| design.panels[k].sewn_faces.len() >= 2)
        .collect();
    order.sort_by(|&a, &b| {
        shares[b]
            .deviation_share
            .total_cmp(&shares[a].deviation_share)
            .then(a.cmp(&b))
    });
    order
}

/// The part of `parent` made of its triangles whose sewn face `in_part`
/// says, with the parent's flat coordinates and local order.
fn part_of(parent: &Panel, id: usize, in_part: impl Fn(usize) -> bool) -> Panel {
    let kept: Vec<usize> = (0..parent.triangles.len())
        .filter(|&t| in_part(parent.sewn_faces[t]))
        .collect();
    let mut used = vec![false; parent.vertices_2d.len()];
    for &t in &kept {
        for k in parent.triangles[t] {
            used[k] = true;
        }
    }
    let mut local = vec![usize::MAX; used.len()];
    let mut vertices_2d = Vec::new();
    let mut sewn_vertices = Vec::new();
    for (k, &u) in used.iter().enumerate() {
        if u {
            local[k] = vertices_2d.len();
            vertices_2d.push(parent.vertices_2d[k]);
            sewn_vertices.push(parent.sewn_vertices[k]);
        }
    }
    Panel {
        id,
        vertices_2d,
        triangles: kept
            .iter()
            .map(|&t| parent.triangles[t].map(|k| local[k]))
            .collect(),
        sewn_vertices,
        sewn_faces: kept.iter().map(|&t| parent.sewn_faces[t]).collect(),
    }
}

/// Sewn vertex → local index of `panel`; Err when one appears twice.
fn local_map(panel: &Panel) -> Result<HashMap<usize, usize>, SplitError> {
    let mut m = HashMap::with_capacity(panel.sewn_vertices.len());
    for (k, &v) in panel.sewn_vertices.iter().enumerate() {
        if m.insert(v, k).is_some() {
            return Err(SplitError::SewnToItself {
                panel: panel.id,
                vertex: v,
            });
        }
    }
    Ok(m)
}

/// The flat figures of `part` (a panel whose faces form the disk `top`)
/// against the target `mesh`.
fn part_metrics(mesh: &TriMesh, part: &Panel, top: &RegionTopology) -> FlatMetrics {
    let local: HashMap<usize, usize> = part
        .sewn_vertices
        .iter()
        .enumerate()
        .map(|(k, &v)| (v, k))
        .collect();
    let patch = Patch {
        positions: part
            .sewn_vertices
            .iter()
            .map(|&v| mesh.positions[v])
            .collect(),
        faces: part.triangles.clone(),
        boundary: top.loops[0].iter().map(|e| local[&e.from]).collect(),
    };
    let uv: Vec<Vector2<f64>> = part
        .vertices_2d
        .iter()
        .map(|q| Vector2::new(q[0], q[1]))
        .collect();
    measure(&patch, &uv)
}

/// A cut that keeps the rules: its parts' faces, figures and length.
struct Cut {
    faces: [Vec<usize>; 2],
    tops: [RegionTopology; 2],
    parts: [FlatMetrics; 2],
    length_m: f64,
    angle_rad: f64,
    centre: Vector2<f64>,
}

/// The cut of panel `k` along the line through `c` at `angle` (flat
/// coordinates), or None when it breaks a rule of the module doc.
#[allow(clippy::too_many_arguments)]
fn try_cut(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    design: &Design,
    k: usize,
    c: Vector2<f64>,
    angle: f64,
    min_area: f64,
) -> Option<Cut> {
    let p = &design.panels[k];
    let n = Vector2::new(-angle.sin(), angle.cos());
    let new = design.panels.len();
    let mut labels = labels.to_vec();
    let mut faces = [Vec::new(), Vec::new()];
    let mut area = [0.0; 2];
    for (t, tri) in p.triangles.iter().enumerate() {
        let centroid = tri.iter().fold(Vector2::zeros(), |s, &q| {
            s + Vector2::from(p.vertices_2d[q])
        }) / 3.0;
        let side = usize::from(n.dot(&(centroid - c)) < 0.0);
        let f = p.sewn_faces[t];
        faces[side].push(f);
        area[side] += mesh.face_area(f);
        labels[f] = if side == 0 { k } else { new };
    }
    if area[0] < min_area || area[1] < min_area {
        return None;
    }
    for fs in &mut faces {
        fs.sort_unstable();
    }
    let tops = faces
        .clone()
        .map(|fs| region_topology(mesh, topo, &labels, fs));
    if !tops.iter().all(RegionTopology::is_disk) {
        return None;
    }
    let parts = [0, 1].map(|i| {
        let part = part_of(p, k, |f| labels[f] == if i == 0 { k } else { new });
        part_metrics(mesh, &part, &tops[i])
    });
    if parts
        .iter()
        .any(|m| m.flipped_triangles > 0 || m.boundary_overlap || m.slit_vertices > 0)
    {
        return None;
    }
    let length_m = tops[0].loops[0]
        .iter()
        .filter(|e| e.across == Some(new))
        .map(|e| (mesh.positions[e.to] - mesh.positions[e.from]).norm())
        .sum();
    Some(Cut {
        faces,
        tops,
        parts,
        length_m,
        angle_rad: angle,
        centre: c,
    })
}

/// The shortest cut of panel `k` of the module doc for per-sewn-vertex
/// distances `d` (m), None when no direction keeps the rules.
fn best_cut(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    design: &Design,
    k: usize,
    d: &[f64],
    params: &SplitParams,
) -> Option<Cut> {
    let p = &design.panels[k];
    // The deviation centre and the area centroid in flat coordinates.
    let (mut cw, mut w, mut ca, mut a) = (Vector2::zeros(), 0.0, Vector2::zeros(), 0.0);
    for (t, tri) in p.triangles.iter().enumerate() {
        let af = mesh.face_area(p.sewn_faces[t]);
        for &q in tri {
            let x = Vector2::from(p.vertices_2d[q]);
            let dq = d[p.sewn_vertices[q]];
            cw += af * dq * dq * x;
            w += af * dq * dq;
            ca += af * x;
            a += af;
        }
    }
    let c = if w > 0.0 { cw / w } else { ca / a };
    let panel_area = a / 3.0;
    let min_area = (params.min_part_share * panel_area).max(params.min_part_area_rel * mesh.area());
    let m = params.directions.max(1);
    (0..m)
        .filter_map(|i| {
            let angle = PI * i as f64 / m as f64;
            try_cut(mesh, topo, labels, design, k, c, angle, min_area)
        })
        .fold(None::<Cut>, |best, cut| match best {
            Some(b) if b.length_m <= cut.length_m => Some(b),
            _ => Some(cut),
        })
}

/// Cuts the panel of `design` that carries the largest share of the deviation
/// of `predicted` (m, one position per sewn vertex) in two, as the module doc
/// says; when no straight cut of it keeps the rules, the panel with the next
/// largest share.
pub fn split_worst(
    design: &Design,
    predicted: &[Point3<f64>],
    params: &SplitParams,
) -> Result<Split, SplitError> {
    let mesh = design.mesh.to_trimesh();
    if predicted.len() != mesh.positions.len() {
        return Err(SplitError::Positions {
            got: predicted.len(),
            expected: mesh.positions.len(),
        });
    }
    let d = distances(&mesh, predicted);
    let shares = shares(design, &mesh, &d);
    let uncuttable = |panel| SplitError::Uncuttable {
        panel,
        directions: params.directions,
        min_share: params.min_part_share,
    };
    let topo = Topology::new(&mesh)?;
    let mut labels = vec![usize::MAX; mesh.faces.len()];
    for (j, p) in design.panels.iter().enumerate() {
        for &f in &p.sewn_faces {
            labels[f] = j;
        }
    }
    let order = by_share(design, &shares);
    let (k, cut) = order
        .iter()
        .find_map(|&k| best_cut(&mesh, &topo, &labels, design, k, &d, params).map(|c| (k, c)))
        .ok_or_else(|| uncuttable(order.first().copied().unwrap_or(0)))?;
    apply_cut(design, &mesh, &topo, labels, k, cut, shares)
}

/// Across-warp extent of panel `p`'s flat coordinates (m): the width of the
/// roll it needs, its grain along the warp (x).
pub fn warp_width(p: &Panel) -> f64 {
    let (lo, hi) = p
        .vertices_2d
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
            (lo.min(q[1]), hi.max(q[1]))
        });
    (hi - lo).max(0.0)
}

/// Cut directions [`split_widest`] tries, rad from the warp: lines within 30°
/// of it narrow a panel across the warp the most.
const WIDE_CUT_ANGLES: [f64; 5] = [0.0, PI / 12.0, -PI / 12.0, PI / 6.0, -PI / 6.0];

/// Cuts the panel of `design` widest across the warp in two when it is wider
/// than `width_m` (m), None when every panel fits. Fabric comes on a roll of
/// fixed width and a panel keeps its grain along the warp (it may turn on the
/// roll by 180° only), so a panel wider across the warp than the roll cannot be
/// cut from it. The cut is a straight line in its flat coordinates through the
/// middle of its across-warp extent, along the warp or within 30° of it; of the
/// lines that keep the rules of the module doc (two disks of at least
/// `params.min_part_share` of its area each, no flip, overlap or slit) the one
/// whose wider part is narrowest across the warp wins, ties by the shorter cut.
/// Both parts keep the panel's flat coordinates, so the parts fit where the
/// narrower bound says. `shares` of the result is empty (no deviation is
/// involved).
pub fn split_widest(
    design: &Design,
    width_m: f64,
    params: &SplitParams,
) -> Result<Option<Split>, SplitError> {
    let Some(k) = (0..design.panels.len())
        .filter(|&k| warp_width(&design.panels[k]) > width_m)
        .max_by(|&a, &b| warp_width(&design.panels[a]).total_cmp(&warp_width(&design.panels[b])))
    else {
        return Ok(None);
    };
    let mesh = design.mesh.to_trimesh();
    let topo = Topology::new(&mesh)?;
    let mut labels = vec![usize::MAX; mesh.faces.len()];
    for (j, p) in design.panels.iter().enumerate() {
        for &f in &p.sewn_faces {
            labels[f] = j;
        }
    }
    let p = &design.panels[k];
    local_map(p)?;
    let (lo, hi) = p.vertices_2d.iter().fold(
        (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), q| {
            let q = Vector2::new(q[0], q[1]);
            (lo.inf(&q), hi.sup(&q))
        },
    );
    let c = 0.5 * (lo + hi);
    let panel_area: f64 = p.sewn_faces.iter().map(|&f| mesh.face_area(f)).sum();
    let min_area = (params.min_part_share * panel_area).max(params.min_part_area_rel * mesh.area());
    let wider_part = |cut: &Cut| {
        cut.faces
            .iter()
            .map(|fs| {
                let (lo, hi) = (p.triangles.iter().zip(&p.sewn_faces))
                    .filter(|(_, f)| fs.binary_search(f).is_ok())
                    .flat_map(|(t, _)| t.iter().map(|&q| p.vertices_2d[q][1]))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
                        (lo.min(y), hi.max(y))
                    });
                hi - lo
            })
            .fold(0.0, f64::max)
    };
    let cut = WIDE_CUT_ANGLES
        .iter()
        .filter_map(|&angle| try_cut(&mesh, &topo, &labels, design, k, c, angle, min_area))
        .map(|cut| (wider_part(&cut), cut))
        .min_by(|(wa, a), (wb, b)| wa.total_cmp(wb).then(a.length_m.total_cmp(&b.length_m)))
        .map(|(_, cut)| cut)
        .ok_or(SplitError::Uncuttable {
            panel: k,
            directions: WIDE_CUT_ANGLES.len(),
            min_share: params.min_part_share,
        })?;
    apply_cut(design, &mesh, &topo, labels, k, cut, Vec::new()).map(Some)
}

/// `design` with panel `k` cut along `cut` (faces labelled by panel in
/// `labels`): the parts' cut vertices straightened where that keeps the hard
/// rules, the seams rebuilt, validated.
fn apply_cut(
    design: &Design,
    mesh: &TriMesh,
    topo: &Topology,
    mut labels: Vec<usize>,
    k: usize,
    cut: Cut,
    shares: Vec<PanelShare>,
) -> Result<Split, SplitError> {
    let p = &design.panels[k];
    let new = design.panels.len();
    for &f in &cut.faces[1] {
        labels[f] = new;
    }
    let outline = region_outline(mesh, topo, design, k);
    let straight = straighten(p, &cut, &outline, new);
    let parts = [k, new].map(|id| part_of(&straight, id, |f| labels[f] == id));
    let metrics = [0, 1].map(|i| part_metrics(mesh, &parts[i], &cut.tops[i]));
    let kept = metrics
        .iter()
        .all(|m| m.flipped_triangles == 0 && !m.boundary_overlap && m.slit_vertices == 0);
    let [a, b] = if kept {
        parts
    } else {
        [k, new].map(|id| part_of(p, id, |f| labels[f] == id))
    };
    let mut out = design.clone();
    out.panels[k] = a;
    out.panels.push(b);
    out.seams = rebuild_seams(mesh, topo, &labels, &out, &design.seams, k, &cut.tops)?;
    out.validate()?;
    Ok(Split {
        design: out,
        panel: k,
        new_panel: new,
        shares,
        cut_length_m: cut.length_m,
        cut_angle_rad: cut.angle_rad,
        cut_centre: cut.centre,
        parts: if kept { metrics } else { cut.parts },
    })
}

/// The sewn vertices on the outline of panel `k` of `design`.
fn region_outline(mesh: &TriMesh, topo: &Topology, design: &Design, k: usize) -> Vec<bool> {
    let mut labels = vec![usize::MAX; mesh.faces.len()];
    for &f in &design.panels[k].sewn_faces {
        labels[f] = k;
    }
    let mut faces = design.panels[k].sewn_faces.clone();
    faces.sort_unstable();
    let top = region_topology(mesh, topo, &labels, faces);
    let mut on = vec![false; mesh.positions.len()];
    for e in top.loops.iter().flatten() {
        on[e.from] = true;
        on[e.to] = true;
    }
    on
}

/// `panel` with the vertices of `cut` (the edges between its two parts, the
/// second labelled `new`) that are not on its outline moved toward the cut
/// line in its flat coordinates (module doc): each to its projection on the
/// line, or a half, a quarter or an eighth of the way when the whole move
/// would leave a triangle beside it with less than a quarter of its signed
/// area (or flipped); four passes, one vertex after the other.
fn straighten(panel: &Panel, cut: &Cut, outline: &[bool], new: usize) -> Panel {
    let local: HashMap<usize, usize> = (panel.sewn_vertices.iter().enumerate())
        .map(|(q, &v)| (v, q))
        .collect();
    let mut moving: Vec<usize> = cut.tops[0].loops[0]
        .iter()
        .filter(|e| e.across == Some(new))
        .flat_map(|e| [e.from, e.to])
        .filter(|&v| !outline[v])
        .map(|v| local[&v])
        .collect();
    moving.sort_unstable();
    moving.dedup();
    let mut around = vec![Vec::new(); panel.vertices_2d.len()];
    for (t, tri) in panel.triangles.iter().enumerate() {
        for &q in tri {
            around[q].push(t);
        }
    }
    let area2 = |uv: &[[f64; 2]], t: &[usize; 3]| {
        let [a, b, c] = t.map(|q| Vector2::from(uv[q]));
        (b - a).perp(&(c - a))
    };
    let before: Vec<f64> = (panel.triangles.iter())
        .map(|t| area2(&panel.vertices_2d, t))
        .collect();
    let n = Vector2::new(-cut.angle_rad.sin(), cut.angle_rad.cos());
    let mut out = panel.clone();
    for _ in 0..4 {
        for &q in &moving {
            let u = Vector2::from(out.vertices_2d[q]);
            let step = -n.dot(&(u - cut.centre)) * n;
            for share in [1.0, 0.5, 0.25, 0.125] {
                let old = out.vertices_2d[q];
                out.vertices_2d[q] = (u + share * step).into();
                let fine = around[q]
                    .iter()
                    .all(|&t| area2(&out.vertices_2d, &out.triangles[t]) >= 0.25 * before[t]);
                if fine {
                    break;
                }
                out.vertices_2d[q] = old;
            }
        }
    }
    out
}

/// The seams of the split design `out`: those of `old` between two panels
/// other than `k` as they were, and those of `k`'s two parts (`parts`, the
/// parts' topologies under `labels`) rebuilt, in each panel's own local
/// numbering; ordered by (panels, first sewn vertex) and numbered so.
fn rebuild_seams(
    mesh: &TriMesh,
    topo: &Topology,
    labels: &[usize],
    out: &Design,
    old: &[Seam],
    k: usize,
    parts: &[RegionTopology; 2],
) -> Result<Vec<Seam>, SplitError> {
    let new = out.panels.len() - 1;
    let maps = out
        .panels
        .iter()
        .map(local_map)
        .collect::<Result<Vec<_>, _>>()?;
    // Region topologies of the parts and of their neighbours, for
    // extract_seams (which finds the seams of every region it is given).
    let mut tops: Vec<RegionTopology> = Vec::with_capacity(out.panels.len());
    for (j, p) in out.panels.iter().enumerate() {
        tops.push(if j == k {
            parts[0].clone()
        } else if j == new {
            parts[1].clone()
        } else {
            let mut faces = p.sewn_faces.clone();
            faces.sort_unstable();
            region_topology(mesh, topo, labels, faces)
        });
    }
    let mut seams: Vec<Seam> = old
        .iter()
        .filter(|s| !s.panels.contains(&k))
        .cloned()
        .collect();
    for mut s in extract_seams(&tops) {
        if !(s.panels.contains(&k) || s.panels.contains(&new)) {
            continue;
        }
        for i in 0..2 {
            let map = &maps[s.panels[i]];
            s.sides[i] = s.sewn_vertices.iter().map(|v| map[v]).collect();
        }
        seams.push(s);
    }
    seams.sort_by(|x, y| (x.panels, x.sewn_vertices[0]).cmp(&(y.panels, y.sewn_vertices[0])));
    for (i, s) in seams.iter_mut().enumerate() {
        s.id = i;
    }
    Ok(seams)
}

#[cfg(test)]
mod tests;
