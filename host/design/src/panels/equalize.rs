//! Seam-length equalization: the last touch on a finished design's flat panels, so
//! that the two sides of every seam have the same length and sew without easing.
//!
//! Flattening (and the optimizer after it) shapes each panel on its own, so the two
//! flat sides of a seam can differ by a fraction of a millimetre. This step moves the
//! sew-line vertices — every panel vertex on a seam side, in its panel's flat frame,
//! m — by the smallest amount that makes every seam's sides equal.
//!
//! Unknowns u: the stacked flat positions of the sew-line vertices (a corner vertex
//! that lies on two seams of its panel is one unknown). One constraint per seam s,
//!
//!   c_s(u) = L(side 0) − L(side 1),   L = Σ_edges ‖p_j − p_i‖,
//!
//! whose gradient puts, for each edge (i → j) of a side with unit direction
//! t = (p_j − p_i)/‖p_j − p_i‖, +t on p_j and −t on p_i (negated on side 1). The
//! Gauss–Newton projection is the minimum-norm step onto the linearized constraints,
//!
//!   Δu = Jᵀ (J Jᵀ)⁻¹ (−c),
//!
//! solved for all seams at once (J Jᵀ couples seams that share a corner vertex), and
//! iterated until max |c_s| ≤ tolerance. A step that would leave any triangle with
//! less than `min_area_ratio` of its area before equalization (in particular flip it)
//! is halved. A step that would make a panel outline that was simple cross itself
//! (two parts of the outline that touch — the optimizer stops a panel's outline
//! where it would cross, so it can end touching itself — pushed past each other)
//! first holds the sew-line vertices near the touch: those within twice the
//! step's largest move of another part of the outline (vertex to edge, or edge to
//! vertex) lose their columns of J, and the step is projected again with the others;
//! a step that still crosses with no vertex left to hold is halved.
//!
//! The target is the equality itself, not a prescribed length (the 3-D seam length
//! or the mean of the sides): one constraint per seam instead of two, so the move is
//! the smallest that sews. Each side moves in proportion to ‖∇L‖² of its side, so
//! the common length lands near the mean of the two sides (exactly the mean when the
//! sides are congruent polylines); the 3-D length is not a target because the flat
//! lengths are deliberately what the flattening and the optimizer made them.

use super::metrics::is_simple_ccw_polygon;
use super::remesh::boundary_loop;
use super::spd::{SpdError, SpdSolver};
use crate::model::Design;
use formwork_mesh::polygon::distance_to_segment;
use serde::Serialize;
use std::collections::HashMap;

/// Tunables of [`equalize_seams`].
#[derive(Clone, Debug)]
pub struct EqualizeParams {
    /// Largest accepted |side 0 − side 1| after equalization, m (default 1e-7 m).
    pub tolerance_m: f64,
    /// Gauss–Newton iterations at most (default 30).
    pub max_iterations: usize,
    /// Smallest fraction of its starting flat area a triangle may keep (default 0.5).
    pub min_area_ratio: f64,
    /// Step halvings per iteration at most before giving up (default 30).
    pub max_halvings: usize,
}

impl Default for EqualizeParams {
    fn default() -> Self {
        Self {
            tolerance_m: 1e-7,
            max_iterations: 30,
            min_area_ratio: 0.5,
            max_halvings: 30,
        }
    }
}

/// What equalization did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EqualizeReport {
    /// Seams constrained.
    pub seams: usize,
    /// Sew-line vertices free to move.
    pub vertices: usize,
    /// Gauss–Newton iterations taken.
    pub iterations: usize,
    /// Largest |side 0 − side 1| before, m.
    pub mismatch_before_m: f64,
    /// Largest |side 0 − side 1| after, m.
    pub mismatch_after_m: f64,
    /// Largest distance any vertex moved, m.
    pub max_move_m: f64,
    /// Root-mean-square move over the sew-line vertices, m.
    pub rms_move_m: f64,
    /// Sew-line vertices held where they were, at a near touch of their outline.
    pub held: usize,
}

/// Why equalization failed; the design is left unchanged.
#[derive(Debug, thiserror::Error)]
pub enum EqualizeError {
    /// A seam side has a zero-length edge, whose direction (the gradient) is undefined.
    #[error("seam {seam}: side {side} has a zero-length edge at panel vertex {vertex}")]
    Degenerate {
        /// Seam id.
        seam: usize,
        /// 0 or 1.
        side: usize,
        /// Panel-local vertex index.
        vertex: usize,
    },
    /// The projection system J Jᵀ could not be solved (dependent seam constraints).
    #[error("seam constraints are dependent: {0}")]
    Singular(#[from] SpdError),
    /// Even a tiny step would collapse or flip a triangle.
    #[error("panel {panel}: triangle {triangle} would collapse or flip")]
    Flip {
        /// Panel id.
        panel: usize,
        /// Panel-local triangle index.
        triangle: usize,
    },
    /// Even a tiny step would make a panel's outline cross itself (two sew-line
    /// stretches of a narrow notch pushed across each other), a pattern the
    /// export refuses, with no vertex left to hold at the touch, or a seam is
    /// held at every vertex.
    #[error("panel {panel}: its outline would cross itself")]
    Crossing {
        /// Panel id.
        panel: usize,
    },
    /// The iteration limit was reached before the tolerance.
    #[error("{iterations} iterations left a seam mismatch of {mismatch_m:.3e} m")]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Largest remaining |side 0 − side 1|, m.
        mismatch_m: f64,
    },
}

/// One sew-line vertex: (panel, panel-local vertex).
type Var = (usize, usize);

/// The seams' sides as unknown indices, and the unknowns' panel vertices.
struct Unknowns {
    vars: Vec<Var>,
    /// Per seam, per side, the unknown index of each side vertex.
    sides: Vec<[Vec<usize>; 2]>,
    closed: Vec<bool>,
}

impl Unknowns {
    fn of(design: &Design) -> Self {
        let mut index: HashMap<Var, usize> = HashMap::new();
        let mut vars = Vec::new();
        let mut sides = Vec::with_capacity(design.seams.len());
        for s in &design.seams {
            let side = |k: usize, index: &mut HashMap<Var, usize>, vars: &mut Vec<Var>| {
                s.sides[k]
                    .iter()
                    .map(|&v| {
                        *index.entry((s.panels[k], v)).or_insert_with(|| {
                            vars.push((s.panels[k], v));
                            vars.len() - 1
                        })
                    })
                    .collect::<Vec<usize>>()
            };
            let a = side(0, &mut index, &mut vars);
            let b = side(1, &mut index, &mut vars);
            sides.push([a, b]);
        }
        Self {
            vars,
            sides,
            closed: design.seams.iter().map(|s| s.closed).collect(),
        }
    }

    /// Edges of side `k` of seam `s` as pairs of unknown indices.
    fn edges(&self, s: usize, k: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let side = &self.sides[s][k];
        let n = side.len();
        let count = if self.closed[s] && n > 1 {
            n
        } else {
            n.saturating_sub(1)
        };
        (0..count).map(move |i| (side[i], side[(i + 1) % n]))
    }
}

/// Constraint values c_s = L(side 0) − L(side 1), m.
fn residuals(u: &[[f64; 2]], unk: &Unknowns) -> Vec<f64> {
    (0..unk.sides.len())
        .map(|s| {
            let len = |k| {
                unk.edges(s, k)
                    .map(|(i, j)| (u[j][0] - u[i][0]).hypot(u[j][1] - u[i][1]))
                    .sum::<f64>()
            };
            len(0) - len(1)
        })
        .collect()
}

/// A sparse row of J: (unknown, ∂c_s/∂u of that unknown), sorted by unknown.
type Row = Vec<(usize, [f64; 2])>;

/// Sparse rows of J, one per seam, duplicates summed.
fn jacobian(u: &[[f64; 2]], unk: &Unknowns, design: &Design) -> Result<Vec<Row>, EqualizeError> {
    let mut rows = Vec::with_capacity(unk.sides.len());
    for s in 0..unk.sides.len() {
        let mut row: HashMap<usize, [f64; 2]> = HashMap::new();
        for k in 0..2 {
            let sign = if k == 0 { 1.0 } else { -1.0 };
            for (i, j) in unk.edges(s, k) {
                let (dx, dy) = (u[j][0] - u[i][0], u[j][1] - u[i][1]);
                let l = dx.hypot(dy);
                if l <= 0.0 || !l.is_finite() {
                    return Err(EqualizeError::Degenerate {
                        seam: design.seams[s].id,
                        side: k,
                        vertex: unk.vars[i].1,
                    });
                }
                let t = [sign * dx / l, sign * dy / l];
                let gj = row.entry(j).or_insert([0.0; 2]);
                gj[0] += t[0];
                gj[1] += t[1];
                let gi = row.entry(i).or_insert([0.0; 2]);
                gi[0] -= t[0];
                gi[1] -= t[1];
            }
        }
        let mut row: Row = row.into_iter().collect();
        row.sort_unstable_by_key(|e| e.0);
        rows.push(row);
    }
    Ok(rows)
}

/// The minimum-norm step Δu = Jᵀ (J Jᵀ)⁻¹ (−c).
fn projection_step(rows: &[Row], c: &[f64], n_vars: usize) -> Result<Vec<[f64; 2]>, EqualizeError> {
    let mut by_var: Vec<Row> = vec![Vec::new(); n_vars];
    for (s, row) in rows.iter().enumerate() {
        for &(v, g) in row {
            by_var[v].push((s, g));
        }
    }
    let mut entries = Vec::new();
    for col in &by_var {
        for &(s, gs) in col {
            for &(t, gt) in col {
                entries.push((s, t, gs[0] * gt[0] + gs[1] * gt[1]));
            }
        }
    }
    let rhs: Vec<f64> = c.iter().map(|x| -x).collect();
    let lambda = SpdSolver::new(rows.len(), &entries)?.solve(&rhs)?;
    let mut du = vec![[0.0; 2]; n_vars];
    for (s, row) in rows.iter().enumerate() {
        for &(v, g) in row {
            du[v][0] += g[0] * lambda[s];
            du[v][1] += g[1] * lambda[s];
        }
    }
    Ok(du)
}

/// Whether panel `p`'s outline `outline` (panel-local vertices) is a simple
/// counter-clockwise polygon with the sew-line vertices at `u`.
fn outline_simple(
    design: &Design,
    at: &HashMap<Var, usize>,
    u: &[[f64; 2]],
    p: usize,
    outline: &[usize],
) -> bool {
    let panel = &design.panels[p];
    let poly: Vec<nalgebra::Vector2<f64>> = outline
        .iter()
        .map(|&v| match at.get(&(p, v)) {
            Some(&i) => u[i].into(),
            None => panel.vertices_2d[v].into(),
        })
        .collect();
    is_simple_ccw_polygon(&poly)
}

/// The rows of J without the columns of `held` unknowns: the projection then
/// moves only the others.
fn free_rows(rows: &[Row], held: &[bool]) -> Vec<Row> {
    rows.iter()
        .map(|row| row.iter().filter(|e| !held[e.0]).copied().collect())
        .collect()
}

/// Holds the sew-line vertices of panel `p` near a touch of its outline
/// `outline` when the step from `u` to `trial` would make it cross: every one
/// whose clearance — the distance from it to the nearest outline edge not at
/// it, or from its two edges to the nearest outline vertex not on them — is at
/// most twice the largest move of the panel's vertices in the step. Two parts of
/// the outline farther apart than that cannot be pushed across each other by
/// the step. True when it holds a vertex that was not held.
fn hold_near_touch(
    design: &Design,
    at: &HashMap<Var, usize>,
    u: &[[f64; 2]],
    trial: &[[f64; 2]],
    p: usize,
    outline: &[usize],
    held: &mut [bool],
) -> bool {
    let panel = &design.panels[p];
    let unknown: Vec<Option<usize>> = outline.iter().map(|&v| at.get(&(p, v)).copied()).collect();
    let reach = 2.0
        * unknown
            .iter()
            .flatten()
            .map(|&i| (trial[i][0] - u[i][0]).hypot(trial[i][1] - u[i][1]))
            .fold(0.0, f64::max);
    let poly: Vec<nalgebra::Point2<f64>> = outline
        .iter()
        .zip(&unknown)
        .map(|(&v, i)| i.map_or(panel.vertices_2d[v], |i| u[i]).into())
        .collect();
    let n = poly.len();
    let mut vertex = vec![f64::INFINITY; n];
    let mut edge = vec![f64::INFINITY; n];
    for (i, q) in poly.iter().enumerate() {
        for j in (0..n).filter(|&j| j != i && (j + 1) % n != i) {
            let d = distance_to_segment(q, &poly[j], &poly[(j + 1) % n]);
            vertex[i] = vertex[i].min(d);
            edge[j] = edge[j].min(d);
        }
    }
    let mut more = false;
    for (k, i) in unknown.iter().enumerate() {
        let clearance = vertex[k].min(edge[k]).min(edge[(k + n - 1) % n]);
        if let Some(&i) = i.as_ref().filter(|&&i| !held[i] && clearance <= reach) {
            held[i] = true;
            more = true;
        }
    }
    more
}

/// Signed flat area of triangle `t` of panel `p` with the unknowns `u` substituted, m².
fn signed_area(
    design: &Design,
    at: &HashMap<Var, usize>,
    u: &[[f64; 2]],
    p: usize,
    t: usize,
) -> f64 {
    let panel = &design.panels[p];
    let q = panel.triangles[t].map(|v| match at.get(&(p, v)) {
        Some(&i) => u[i],
        None => panel.vertices_2d[v],
    });
    0.5 * ((q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]))
}

/// Makes both sides of every seam of `design` equal in flat length (within
/// `params.tolerance_m`) by the minimum-norm Gauss–Newton projection of the sew-line
/// vertices described in the module doc. Only `vertices_2d` of seam-side vertices
/// change; on error the design is unchanged.
pub fn equalize_seams(
    design: &mut Design,
    params: &EqualizeParams,
) -> Result<EqualizeReport, EqualizeError> {
    let unk = Unknowns::of(design);
    let at: HashMap<Var, usize> = unk.vars.iter().enumerate().map(|(i, &v)| (v, i)).collect();
    let start: Vec<[f64; 2]> = unk
        .vars
        .iter()
        .map(|&(p, v)| design.panels[p].vertices_2d[v])
        .collect();
    // Triangles touching a sew-line vertex, with their starting areas.
    let mut watched: Vec<(usize, usize, f64)> = Vec::new();
    for (p, panel) in design.panels.iter().enumerate() {
        for (t, tri) in panel.triangles.iter().enumerate() {
            if tri.iter().any(|&v| at.contains_key(&(p, v))) {
                watched.push((p, t, signed_area(design, &at, &start, p, t)));
            }
        }
    }
    // Outlines that are simple at the start, which no step may make cross.
    let outlines: Vec<(usize, Vec<usize>)> = (0..design.panels.len())
        .filter_map(|p| Some((p, boundary_loop(&design.panels[p]).ok()?)))
        .filter(|(p, l)| outline_simple(design, &at, &start, *p, l))
        .collect();
    // Sew-line vertices held where they are: those at a near touch of their
    // outline, found when a step would make it cross.
    let mut held = vec![false; unk.vars.len()];
    let worst = |c: &[f64]| c.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut u = start.clone();
    let mut c = residuals(&u, &unk);
    let before = worst(&c);
    let mut iterations = 0;
    while worst(&c) > params.tolerance_m {
        if iterations == params.max_iterations {
            return Err(EqualizeError::NotConverged {
                iterations,
                mismatch_m: worst(&c),
            });
        }
        iterations += 1;
        let rows = jacobian(&u, &unk, design)?;
        let mut du = projection_step(&free_rows(&rows, &held), &c, unk.vars.len())?;
        let mut alpha = 1.0;
        let mut halvings = 0;
        loop {
            let trial: Vec<[f64; 2]> = u
                .iter()
                .zip(&du)
                .map(|(x, d)| [x[0] + alpha * d[0], x[1] + alpha * d[1]])
                .collect();
            let bad = watched.iter().find(|&&(p, t, a0)| {
                let a = signed_area(design, &at, &trial, p, t);
                !(a >= params.min_area_ratio * a0 && a > 0.0)
            });
            let crossing = || {
                outlines
                    .iter()
                    .find(|(p, l)| !outline_simple(design, &at, &trial, *p, l))
            };
            match bad {
                None => match crossing() {
                    None => {
                        u = trial;
                        break;
                    }
                    Some((panel, outline))
                        if hold_near_touch(design, &at, &u, &trial, *panel, outline, &mut held) =>
                    {
                        // A seam held at every vertex cannot be equalized at all.
                        let free = free_rows(&rows, &held);
                        if free.iter().any(Vec::is_empty) {
                            return Err(EqualizeError::Crossing { panel: *panel });
                        }
                        du = projection_step(&free, &c, unk.vars.len())?;
                    }
                    Some((panel, _)) if halvings == params.max_halvings => {
                        return Err(EqualizeError::Crossing { panel: *panel });
                    }
                    Some(_) => {
                        alpha *= 0.5;
                        halvings += 1;
                    }
                },
                Some(&(panel, triangle, _)) if halvings == params.max_halvings => {
                    return Err(EqualizeError::Flip { panel, triangle });
                }
                Some(_) => {
                    alpha *= 0.5;
                    halvings += 1;
                }
            }
        }
        c = residuals(&u, &unk);
    }
    let moves: Vec<f64> = u
        .iter()
        .zip(&start)
        .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
        .collect();
    for (&(p, v), x) in unk.vars.iter().zip(&u) {
        design.panels[p].vertices_2d[v] = *x;
    }
    let n = moves.len().max(1) as f64;
    Ok(EqualizeReport {
        seams: design.seams.len(),
        vertices: unk.vars.len(),
        iterations,
        mismatch_before_m: before,
        mismatch_after_m: worst(&c),
        max_move_m: moves.iter().fold(0.0, |m, &x| m.max(x)),
        rms_move_m: (moves.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
        held: held.iter().filter(|&&h| h).count(),
    })
}

/// The seams of `design` measured as they are, nothing moved: what
/// [`equalize_seams`] would start from (its mismatch before and after both the
/// present one, m).
pub fn measure_seams(design: &Design) -> EqualizeReport {
    let unk = Unknowns::of(design);
    let u: Vec<[f64; 2]> = unk
        .vars
        .iter()
        .map(|&(p, v)| design.panels[p].vertices_2d[v])
        .collect();
    let mismatch = residuals(&u, &unk)
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    EqualizeReport {
        seams: design.seams.len(),
        vertices: unk.vars.len(),
        iterations: 0,
        mismatch_before_m: mismatch,
        mismatch_after_m: mismatch,
        max_move_m: 0.0,
        rms_move_m: 0.0,
        held: 0,
    }
}

#[cfg(test)]
mod tests;
