//! Which boundary edges the remesh splits, and into how many parts.
//!
//! A chosen panel's boundary edges longer than its target spacing are split first
//! ([`initial_parts`]). Each split also lands on the partner panel across the seam,
//! which is re-triangulated from its boundary alone — and a seam point can make that
//! partner worse than it was. A thin triangle (longest edge ℓ, height t) with a point
//! added on a shorter side must join its longest edge to that point, at most t/2 away:
//! its aspect ratio at least doubles, and spade's refinement cannot help, since it may
//! not split the kept constraint edge and every point of the polygon lies within t of
//! it. The cure is the one of longest-edge bisection (Rivara): split that longest edge
//! too. So after each trial re-triangulation, every re-triangulated panel whose worst
//! triangle is worse than the panel's old worst, with its longest edge on the panel
//! boundary, has that boundary edge split into twice as many parts, and the trial is
//! repeated ([`worsened_edge`]). Halving the longest edge halves the forced aspect,
//! down to what the polygon's corners force (a corner of angle α bounds every
//! triangle in it at 1/sin α, which the old triangulation obeyed as well), so a few
//! rounds suffice.

use super::{boundary_loop, key, Boundary, RemeshError, Retriangulation};
use crate::model::{Design, Panel};
use crate::panels::metrics::aspect_ratio;
use std::collections::BTreeMap;

/// Trial re-triangulations after the first one, at most.
pub(super) const MAX_ROUNDS: usize = 6;

/// Relative slack before a panel counts as made worse (rounding of equal shapes).
const WORSE: f64 = 1e-9;

/// The largest aspect ratio ([`aspect_ratio`]) of a triangle whose angles are all at
/// least `min_angle_deg`: the isosceles one with two such angles, h = (ℓ/2)·tan θ, so
/// ℓ/h = 2/tan θ, times √3/2 for the normalization.
pub(super) fn refinement_goal(min_angle_deg: f64) -> f64 {
    3f64.sqrt() / min_angle_deg.to_radians().tan()
}

/// Parts per sewn edge `(smaller, larger sewn vertex)`: the most any chosen panel
/// asks for with its spacing h = √(4A_max/√3), m (only edges split in two or more).
pub(super) fn initial_parts(
    design: &Design,
    loops: &[Option<Vec<usize>>],
    max_area: &[f64],
) -> BTreeMap<(usize, usize), usize> {
    let mut parts = BTreeMap::new();
    for (p, lp) in loops.iter().enumerate() {
        let Some(lp) = lp else { continue };
        let panel = &design.panels[p];
        let h = (4.0 * max_area[p] / 3f64.sqrt()).sqrt();
        for i in 0..lp.len() {
            let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
            let (qa, qb) = (panel.vertices_2d[a], panel.vertices_2d[b]);
            let m = ((qa[0] - qb[0]).hypot(qa[1] - qb[1]) / h).ceil().max(1.0) as usize;
            let e = parts
                .entry(key(panel.sewn_vertices[a], panel.sewn_vertices[b]))
                .or_insert(1);
            *e = (*e).max(m);
        }
    }
    parts.retain(|_, m| *m > 1);
    parts
}

/// The panels to re-triangulate, the new seam points and each panel's boundary.
pub(super) struct Layout {
    /// Chosen panels and every panel with a split edge, ascending.
    pub affected: Vec<usize>,
    /// New seam points `(u, v, s)`: at parameter s from sewn vertex u to v (u < v).
    pub seam_points: Vec<(usize, usize, f64)>,
    /// For each split sewn edge, its seam points from the smaller vertex on.
    pub edge_points: BTreeMap<(usize, usize), Vec<usize>>,
    /// The augmented boundary of each affected panel.
    pub boundaries: Vec<Boundary>,
}

impl Layout {
    pub(super) fn new(
        design: &Design,
        chosen: &[usize],
        parts: &BTreeMap<(usize, usize), usize>,
        loops: &[Option<Vec<usize>>],
    ) -> Result<Self, RemeshError> {
        let mut affected: Vec<usize> = chosen.to_vec();
        for (p, panel) in design.panels.iter().enumerate() {
            let touches = panel.triangles.iter().any(|t| {
                (0..3).any(|i| {
                    parts.contains_key(&key(
                        panel.sewn_vertices[t[i]],
                        panel.sewn_vertices[t[(i + 1) % 3]],
                    ))
                })
            });
            if touches && !affected.contains(&p) {
                affected.push(p);
            }
        }
        affected.sort_unstable();
        let mut seam_points = Vec::new();
        let mut edge_points = BTreeMap::new();
        for (&(u, v), &m) in parts {
            let ids = (1..m)
                .map(|k| {
                    seam_points.push((u, v, k as f64 / m as f64));
                    seam_points.len() - 1
                })
                .collect();
            edge_points.insert((u, v), ids);
        }
        let mut layout = Self {
            affected,
            seam_points,
            edge_points,
            boundaries: Vec::new(),
        };
        for &p in &layout.affected {
            let lp = match &loops[p] {
                Some(l) => l.clone(),
                None => boundary_loop(&design.panels[p])?,
            };
            let b = layout.boundary(&design.panels[p], &lp);
            layout.boundaries.push(b);
        }
        Ok(layout)
    }

    /// `panel`'s boundary loop `lp` with the seam points inserted.
    fn boundary(&self, panel: &Panel, lp: &[usize]) -> Boundary {
        let mut out = Boundary::new();
        for i in 0..lp.len() {
            let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
            let (sa, sb) = (panel.sewn_vertices[a], panel.sewn_vertices[b]);
            let (qa, qb) = (panel.vertices_2d[a], panel.vertices_2d[b]);
            let edge = key(sa, sb);
            out.push((qa, Ok(sa), edge));
            if let Some(ids) = self.edge_points.get(&edge) {
                let forward = sa < sb;
                let n = ids.len();
                for j in 0..n {
                    let id = if forward { ids[j] } else { ids[n - 1 - j] };
                    let s = self.seam_points[id].2;
                    let t = if forward { s } else { 1.0 - s };
                    out.push((
                        [qa[0] + t * (qb[0] - qa[0]), qa[1] + t * (qb[1] - qa[1])],
                        Err(id),
                        edge,
                    ));
                }
            }
        }
        out
    }
}

/// The old sewn edge to split further when the trial re-triangulation `re` of
/// `panel` (over `boundary`) made it worse — its worst aspect ratio above both the
/// old worst and `goal`, the most a triangle the refinement accepts can have — the
/// edge under the longest side of the new worst triangle, if that side is a
/// boundary segment.
pub(super) fn worsened_edge(
    panel: &Panel,
    boundary: &Boundary,
    re: &Retriangulation,
    goal: f64,
) -> Option<(usize, usize)> {
    let n = boundary.len();
    let point = |k: usize| {
        if k < n {
            boundary[k].0
        } else {
            re.interior[k - n]
        }
    };
    let (worst, aspect) = (re.triangles.iter())
        .map(|t| (t, aspect_ratio(point(t[0]), point(t[1]), point(t[2]))))
        .fold(
            (None, 0.0),
            |w, (t, a)| if a > w.1 { (Some(t), a) } else { w },
        );
    if aspect <= super::max_aspect(panel).max(goal) * (1.0 + WORSE) {
        return None;
    }
    let t = worst?;
    let d2 = |i: usize, j: usize| {
        let (p, q) = (point(i), point(j));
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
    };
    let (a, b) =
        [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]
            .into_iter()
            .fold((t[0], t[1]), |l, e| {
                if d2(e.0, e.1) > d2(l.0, l.1) {
                    e
                } else {
                    l
                }
            });
    let segment = |i: usize, j: usize| i < n && j == (i + 1) % n;
    match (segment(a, b), segment(b, a)) {
        (true, _) => Some(boundary[a].2),
        (_, true) => Some(boundary[b].2),
        _ => None,
    }
}
