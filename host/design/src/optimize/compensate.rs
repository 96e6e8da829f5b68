//! Strain compensation of the panels: the start the L-BFGS refines.
//!
//! Filled fabric stretches, so panels cut to the target's own metric come out too
//! big. The classic cutting-pattern remedy shrinks each piece by the stretch it will
//! carry. One pass here:
//!
//! 1. Solve the current design; per sewn triangle take the deformation gradient F
//!    from its rest triangle (2-D, panel frame) to the equilibrium, and G to the
//!    target (both 3×2, F = [x₁−x₀, x₂−x₀]·[r₁−r₀, r₂−r₀]⁻¹), with right stretches
//!    U_F = √(FᵀF), U_G = √(GᵀG) in the panel frame.
//! 2. The compensated reference triangle is r′ = A·r with A = U_F⁻¹·U_G: if the
//!    fabric keeps its stretch U_F, the new rest triangle deforms to U_G·r — the
//!    target's metric. At equilibrium on target (F = G) A = I, so the target is a
//!    fixed point; A's singular values are clamped to [1/(1+c), 1+c] (c =
//!    `max_correction`) so one bad triangle cannot tear the pattern. U is taken in
//!    the panel frame, so a warp/weft difference in stretch is compensated along
//!    the right direction of the orthotropic cloth.
//! 3. The references of one panel do not fit together; ARAP (the flattening's, with
//!    its boundary-length term) finds the panel closest to them. Both sides of a seam
//!    get the mean of their reference lengths as boundary targets, so the seams stay
//!    sewable. The new panel is fitted back onto the old one by a rigid motion
//!    (Procrustes), which keeps its grain and place.
//!
//! Each pass's forward solve starts from the first-order prediction of its
//! equilibrium. A pass is kept only when it lowers the objective; the passes stop at the first
//! that does not (or fails to solve, or re-flattens a panel whose outline overlaps
//! itself in the plane: [`super::Problem::outlines_simple`]), so the result is never
//! worse than the naive panels.

use std::collections::HashMap;

use nalgebra::{Matrix2, Matrix3x2, Point2, Point3, Vector2};
use serde::Serialize;

use super::evaluate::{Evaluator, Point};
use super::figures::Deviation;
use super::problem::{Params, Problem};
use crate::panels::flatten::{arap_to, rest_triangle, FlattenError, FlattenParams, RestTriangle};
use formwork_mesh::Bvh;

/// Tunables of the compensation.
#[derive(Clone, Debug)]
pub struct CompensateOptions {
    /// Passes at most (0 turns compensation off). Default 3.
    pub passes: usize,
    /// Largest relative change of a triangle's size per pass (dimensionless).
    /// Default 0.15.
    pub max_correction: f64,
    /// ARAP iterations per panel and pass. Default 40.
    pub arap_iterations: usize,
    /// Weight of the boundary-length term in ARAP (as in the flattening). Default 10.
    pub boundary_weight: f64,
}

impl Default for CompensateOptions {
    fn default() -> Self {
        Self {
            passes: 3,
            max_correction: 0.15,
            arap_iterations: 40,
            boundary_weight: 10.0,
        }
    }
}

/// Figures of one compensation pass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pass {
    /// Objective after the pass (infinite when its forward solve failed).
    pub objective: f64,
    /// Deviation after the pass.
    pub deviation: Deviation,
    /// Whether the pass was kept.
    pub accepted: bool,
}

/// What the compensation did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Compensation {
    /// Passes kept.
    pub accepted: usize,
    /// Every pass tried, in order.
    pub passes: Vec<Pass>,
    /// Forward solves used.
    pub forward_solves: usize,
    /// Wall time, s.
    pub seconds: f64,
}

/// Runs the compensation passes from `start` (a point `ev` produced); returns the
/// best point and the figures.
pub fn compensate(
    ev: &mut Evaluator<'_>,
    start: Point,
    bvh: &Bvh,
    options: &CompensateOptions,
) -> (Point, Compensation) {
    let t = std::time::Instant::now();
    let problem = ev.problem();
    let solves0 = ev.forward_solves;
    let mut cur = start;
    let mut report = Compensation::default();
    for _ in 0..options.passes {
        let panel =
            match compensated_panels(problem, &cur.params, &cur.equilibrium.positions, options) {
                Ok(p) => p,
                Err(e) => {
                    tracing::debug!(%e, "compensation: re-flattening failed");
                    break;
                }
            };
        let params = Params {
            panel,
            ..cur.params.clone()
        };
        if !problem.outlines_simple(&params) {
            tracing::debug!("compensation: a re-flattened outline overlaps itself");
            break;
        }
        let warm: Vec<Point3<f64>> = match ev.predict(&cur, &params) {
            Some(dx) => cur
                .equilibrium
                .positions
                .iter()
                .zip(&dx)
                .map(|(x, d)| x + d)
                .collect(),
            None => cur.equilibrium.positions.clone(),
        };
        let trial = ev.point(&params, Some(&warm), None);
        let (objective, deviation, ok) = match &trial {
            Ok(p) => (
                p.eval.value,
                Deviation::measure(&problem.target, bvh, &p.equilibrium.positions),
                p.eval.value < cur.eval.value,
            ),
            Err(e) => {
                tracing::debug!(%e, "compensation: forward solve failed");
                (f64::INFINITY, Deviation::default(), false)
            }
        };
        report.passes.push(Pass {
            objective,
            deviation,
            accepted: ok,
        });
        tracing::debug!(
            objective,
            max_rel = deviation.max_rel_diag,
            mean_rel = deviation.mean_rel_diag,
            ok,
            "compensation pass"
        );
        match trial {
            Ok(p) if ok => {
                cur = p;
                report.accepted += 1;
            }
            _ => break,
        }
    }
    report.forward_solves = ev.forward_solves - solves0;
    report.seconds = t.elapsed().as_secs_f64();
    (cur, report)
}

/// Right stretch √(FᵀF) of a 3×2 map.
fn right_stretch(f: &Matrix3x2<f64>) -> Matrix2<f64> {
    let eig = (f.transpose() * f).symmetric_eigen();
    let s = eig.eigenvalues.map(|l| l.max(0.0).sqrt());
    eig.eigenvectors * Matrix2::from_diagonal(&s) * eig.eigenvectors.transpose()
}

/// Map from the rest triangle `r` to the 3-D triangle `x`.
fn deformation(r: &[Vector2<f64>; 3], x: [Point3<f64>; 3]) -> Option<Matrix3x2<f64>> {
    let dr = Matrix2::from_columns(&[r[1] - r[0], r[2] - r[0]]);
    let dx = Matrix3x2::from_columns(&[x[1] - x[0], x[2] - x[0]]);
    Some(dx * dr.try_inverse()?)
}

/// A = U_F⁻¹·U_G with its singular values clamped to [1/(1+c), 1+c].
fn correction(f: &Matrix3x2<f64>, g: &Matrix3x2<f64>, c: f64) -> Option<Matrix2<f64>> {
    let a = right_stretch(f).try_inverse()? * right_stretch(g);
    let mut svd = a.svd(true, true);
    svd.singular_values = svd
        .singular_values
        .map(|s| s.clamp(1.0 / (1.0 + c), 1.0 + c));
    svd.recompose().ok()
}

/// Why a panel could not be re-flattened.
#[derive(Debug, thiserror::Error)]
pub enum CompensateError {
    /// A rest, equilibrium or target triangle is degenerate.
    #[error("degenerate triangle at sewn face {0}")]
    Degenerate(usize),
    /// ARAP failed.
    #[error("panel {panel}: {source}")]
    Flatten {
        /// Panel index.
        panel: usize,
        /// The flattening error.
        source: FlattenError,
    },
}

/// The panel coordinates of one compensation pass for equilibrium `x` of `params`.
pub fn compensated_panels(
    problem: &Problem,
    params: &Params,
    x: &[Point3<f64>],
    options: &CompensateOptions,
) -> Result<Vec<Point2<f64>>, CompensateError> {
    let target = &problem.target;
    let rest = problem.rest(params);
    // Reference triangle of every sewn face, in panel coordinates relative to corner 0.
    let mut refs = Vec::with_capacity(rest.len());
    for (f, (face, r)) in target.faces.iter().zip(&rest).enumerate() {
        let corners = |p: &[Point3<f64>]| face.map(|v| p[v]);
        let fx = deformation(r, corners(x)).ok_or(CompensateError::Degenerate(f))?;
        let fg =
            deformation(r, corners(&target.positions)).ok_or(CompensateError::Degenerate(f))?;
        let a =
            correction(&fx, &fg, options.max_correction).ok_or(CompensateError::Degenerate(f))?;
        refs.push(r.map(|c| a * (c - r[0])));
    }
    // Reference length of every directed panel edge (of the face that owns it).
    let mut edge_len: HashMap<(usize, usize), f64> = HashMap::new();
    for (fr, re) in problem.face_rest.iter().zip(&refs) {
        for k in 0..3 {
            let (a, b) = (fr[k], fr[(k + 1) % 3]);
            edge_len.insert((a, b), (re[(k + 1) % 3] - re[k]).norm());
        }
    }
    let len = |a: usize, b: usize| {
        edge_len
            .get(&(a, b))
            .or_else(|| edge_len.get(&(b, a)))
            .copied()
    };
    // Seam edges: both sides get the mean of their two reference lengths.
    let mut boundary_target: HashMap<(usize, usize), f64> = HashMap::new();
    for seam in &problem.seams {
        let n = seam.a.len().min(seam.b.len());
        let m = if seam.closed { n } else { n.saturating_sub(1) };
        for i in 0..m {
            let j = (i + 1) % n;
            let (ea, eb) = ((seam.a[i], seam.a[j]), (seam.b[i], seam.b[j]));
            if let (Some(la), Some(lb)) = (len(ea.0, ea.1), len(eb.0, eb.1)) {
                let mean = 0.5 * (la + lb);
                for e in [ea, eb] {
                    boundary_target.insert((e.0.min(e.1), e.0.max(e.1)), mean);
                }
            }
        }
    }
    let flatten = FlattenParams {
        max_iterations: options.arap_iterations,
        tolerance: 1e-9,
        boundary_weight: options.boundary_weight,
    };
    let mut out = params.panel.clone();
    for (p, range) in problem.panel_ranges.iter().enumerate() {
        let faces: Vec<usize> = (0..problem.face_rest.len())
            .filter(|&f| range.contains(&problem.face_rest[f][0]))
            .collect();
        let local = |k: usize| k - range.start;
        let local_faces: Vec<[usize; 3]> = faces
            .iter()
            .map(|&f| problem.face_rest[f].map(local))
            .collect();
        let rest_data: Vec<RestTriangle> = faces
            .iter()
            .map(|&f| {
                let r = refs[f].map(|c| Point3::new(c.x, c.y, 0.0));
                rest_triangle(&r[0], &r[1], &r[2]).ok_or(CompensateError::Degenerate(f))
            })
            .collect::<Result<_, _>>()?;
        let edges = boundary_edges(&local_faces)
            .into_iter()
            .map(|(a, b)| {
                let (ga, gb) = (a + range.start, b + range.start);
                let l = boundary_target
                    .get(&(ga.min(gb), ga.max(gb)))
                    .copied()
                    .or_else(|| len(ga, gb))
                    .unwrap_or_else(|| (params.panel[gb] - params.panel[ga]).norm());
                (a, b, l)
            })
            .collect::<Vec<_>>();
        let start: Vec<Vector2<f64>> = params.panel[range.clone()]
            .iter()
            .map(|q| q.coords)
            .collect();
        let uv = arap_to(&local_faces, &rest_data, &edges, start.clone(), &flatten)
            .map_err(|source| CompensateError::Flatten { panel: p, source })?;
        for (o, q) in out[range.clone()].iter_mut().zip(fit_rigid(&uv, &start)) {
            *o = Point2::from(q);
        }
    }
    Ok(out)
}

/// Directed boundary edges of a triangle set (edges whose reverse is absent).
fn boundary_edges(faces: &[[usize; 3]]) -> Vec<(usize, usize)> {
    let mut directed = std::collections::HashSet::new();
    for f in faces {
        for k in 0..3 {
            directed.insert((f[k], f[(k + 1) % 3]));
        }
    }
    let mut out: Vec<(usize, usize)> = directed
        .iter()
        .copied()
        .filter(|&(a, b)| !directed.contains(&(b, a)))
        .collect();
    out.sort_unstable();
    out
}

/// `uv` moved by the rotation and translation that best fit it onto `old` (least
/// squares over the vertices, 2-D Procrustes).
fn fit_rigid(uv: &[Vector2<f64>], old: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let n = uv.len().max(1) as f64;
    let cu = uv.iter().sum::<Vector2<f64>>() / n;
    let co = old.iter().sum::<Vector2<f64>>() / n;
    let (mut s_cos, mut s_sin) = (0.0, 0.0);
    for (u, o) in uv.iter().zip(old) {
        let (p, q) = (u - cu, o - co);
        s_cos += p.dot(&q);
        s_sin += p.x * q.y - p.y * q.x;
    }
    let theta = s_sin.atan2(s_cos);
    let (s, c) = theta.sin_cos();
    let rot = Matrix2::new(c, -s, s, c);
    uv.iter().map(|u| co + rot * (u - cu)).collect()
}
