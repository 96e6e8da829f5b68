//! Figures of the panel stage, as `formwork panels --json` prints them.

use super::disk::panel_topology;
use super::fair::fairness_error;
use super::metrics::FlatMetrics;
use super::seams::max_length_mismatch;
use crate::model::Design;
use serde::Serialize;
use std::collections::BTreeMap;

/// One panel's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PanelInfo {
    /// Panel id.
    pub id: usize,
    /// Number of triangles.
    pub triangles: usize,
    /// 3-D area, m².
    pub area_3d_m2: f64,
    /// Flat area, m².
    pub area_2d_m2: f64,
    /// Largest principal stretch of the flattening.
    pub max_stretch: f64,
    /// Smallest principal stretch.
    pub min_stretch: f64,
    /// Largest per-triangle |σ₁σ₂ − 1|.
    pub max_area_distortion: f64,
    /// Relative boundary length change of the flattening.
    pub boundary_length_error_rel: f64,
    /// True when the 3-D patch is a topological disk.
    pub is_disk: bool,
    /// Triangles with non-positive flat area.
    pub flipped_triangles: usize,
    /// True when the flat boundary intersects itself.
    pub boundary_overlap: bool,
}

/// (smallest σ₂, largest σ₁) over `panels`: the range of their principal stretches
/// (∞, 0 without panels).
pub fn stretch_range(panels: &[PanelInfo]) -> (f64, f64) {
    let least = panels
        .iter()
        .map(|p| p.min_stretch)
        .fold(f64::INFINITY, f64::min);
    let worst = panels.iter().map(|p| p.max_stretch).fold(0.0, f64::max);
    (least, worst)
}

impl PanelInfo {
    /// Figures of panel `id` from its flattening metrics.
    pub fn new(id: usize, triangles: usize, is_disk: bool, m: &FlatMetrics) -> Self {
        Self {
            id,
            triangles,
            area_3d_m2: m.area_3d_m2,
            area_2d_m2: m.area_2d_m2,
            max_stretch: m.max_stretch,
            min_stretch: m.min_stretch,
            max_area_distortion: m.max_area_distortion,
            boundary_length_error_rel: m.boundary_length_error_rel,
            is_disk,
            flipped_triangles: m.flipped_triangles,
            boundary_overlap: m.boundary_overlap,
        }
    }
}

/// Seam figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeamSummary {
    /// Number of seams.
    pub count: usize,
    /// True when every panel boundary edge not on an open mesh boundary lies in
    /// exactly one seam, and every seam edge is a boundary edge of both its panels.
    pub all_paired: bool,
    /// Largest |flat length of side 0 − flat length of side 1| over the seams, m.
    pub max_length_mismatch_m: f64,
    /// Total length of the seams on the sewn surface, m (what is sewn).
    pub total_length_m: f64,
    /// Largest distance of a sew-line vertex from the smooth curve through its
    /// neighbours ([`super::fair::fairness_error`]), m.
    pub max_fairness_error_m: f64,
}

/// Undirected edge key.
fn key(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

/// Boundary edges of one panel as undirected sewn-vertex pairs.
fn panel_boundary(design: &Design, p: usize) -> Option<Vec<(usize, usize)>> {
    let panel = &design.panels[p];
    let topo = panel_topology(panel).ok()?;
    let mut edges = Vec::new();
    for lp in topo.boundary_loops() {
        for i in 0..lp.len() {
            let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
            edges.push(key(panel.sewn_vertices[a], panel.sewn_vertices[b]));
        }
    }
    Some(edges)
}

/// Total 3-D length of `design`'s seams on its sewn mesh, m.
pub fn total_length(design: &Design) -> f64 {
    let p = &design.mesh.positions;
    let d = |a: usize, b: usize| {
        let (x, y) = (p[a], p[b]);
        ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()
    };
    design
        .seams
        .iter()
        .map(|s| {
            let v = &s.sewn_vertices;
            let n = if s.closed { v.len() } else { v.len() - 1 };
            (0..n).map(|i| d(v[i], v[(i + 1) % v.len()])).sum::<f64>()
        })
        .sum()
}

impl SeamSummary {
    /// Checks the pairing of `design`'s seams and measures their length mismatch.
    pub fn of(design: &Design) -> Self {
        let mut seam_edges: BTreeMap<(usize, usize), Vec<[usize; 2]>> = BTreeMap::new();
        for s in &design.seams {
            let v = &s.sewn_vertices;
            let n = if s.closed { v.len() } else { v.len() - 1 };
            for i in 0..n {
                seam_edges
                    .entry(key(v[i], v[(i + 1) % v.len()]))
                    .or_default()
                    .push(s.panels);
            }
        }
        let mut face_count: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        for f in &design.mesh.faces {
            for i in 0..3 {
                *face_count.entry(key(f[i], f[(i + 1) % 3])).or_default() += 1;
            }
        }
        let mut all_paired = seam_edges.values().all(|owners| owners.len() == 1);
        let mut covered: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
        for p in 0..design.panels.len() {
            match panel_boundary(design, p) {
                Some(edges) => {
                    for e in edges {
                        covered.entry(e).or_default().push(p);
                    }
                }
                None => all_paired = false,
            }
        }
        for (e, panels) in &covered {
            let open = face_count.get(e) == Some(&1);
            match seam_edges.get(e) {
                Some(owners) => {
                    let mut want = owners[0].to_vec();
                    let mut have = panels.clone();
                    want.sort_unstable();
                    have.sort_unstable();
                    all_paired &= want == have;
                }
                None => all_paired &= open,
            }
        }
        all_paired &= seam_edges.keys().all(|e| covered.contains_key(e));
        Self {
            count: design.seams.len(),
            all_paired,
            max_length_mismatch_m: max_length_mismatch(design),
            total_length_m: total_length(design),
            max_fairness_error_m: fairness_error(design),
        }
    }
}

/// Everything the panel stage reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PanelReport {
    /// Count asked for (`--panels`), if any.
    pub requested_panels: Option<usize>,
    /// Count the VSA produced before disk enforcement and flattening splits.
    pub segmented_panels: usize,
    /// Normalized L²,¹ error of the VSA partition (dimensionless).
    pub vsa_error: f64,
    /// Mean turning angle of the seams before smoothing, rad.
    pub seam_turning_before_rad: f64,
    /// Mean turning angle of the seams after smoothing, rad.
    pub seam_turning_after_rad: f64,
    /// Per panel figures.
    pub panels: Vec<PanelInfo>,
    /// Seam figures.
    pub seams: SeamSummary,
    /// Genus of the surface (its number of handles).
    pub genus: usize,
    /// The stretch bound s the flattenings should stay within ([1/s, s]; a
    /// preference, see [`super::PanelParams::max_stretch`]).
    pub stretch_preference: f64,
    /// Messages for the user (for example why the count differs from the one asked
    /// for).
    pub notes: Vec<String>,
}

impl PanelReport {
    /// Panels whose principal stretches leave [1/s, s] for the stretch preference s.
    pub fn panels_over_stretch(&self) -> usize {
        let s = self.stretch_preference;
        self.panels
            .iter()
            .filter(|p| p.max_stretch > s || p.min_stretch < 1.0 / s)
            .count()
    }
}
