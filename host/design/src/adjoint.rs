//! The adjoint gradient of solve-then-evaluate (docs/architecture.md §4).
//!
//! With the equilibrium g(x̄; p) = ∂Π/∂x̄ = 0 over the free vertices, x̄ = x̄(p), and
//! O(x̄, p) the objective,
//!
//!   dO/dp = ∂O/∂p − λᵀ ∂g/∂p,   H λ = ∂O/∂x̄  (H = ∂g/∂x̄, free block),
//!
//! because dx̄/dp = −H⁻¹ ∂g/∂p. H is factorized by the last Newton solve, so λ costs
//! one pair of triangular solves. The mixed derivatives ∂g/∂p come in closed form
//! from [`formwork_physics::sensitivity`] (membrane ↔ rest corners X, fill ↔ up d and
//! fill level h₀, strings ↔ ℓ, cables ↔ L⁰, planes ↔ offset δ along the normal),
//! contracted with λ here. The objective does not see the support variables
//! directly (∂O/∂ℓ = 0), so their total derivative is −λᵀ ∂g/∂θ alone.
//!
//! **Orientation.** Ψ (the suspension set) changes only when a vertex enters or leaves
//! the top band: it is piecewise constant in d and is held fixed here, so the gradient
//! is that of the current piece. Within a piece the fill level h₀ = x̂_r·d (r the
//! highest rim vertex) moves with d, adding ∂h₀/∂d = x̂_r; the suspended vertices
//! stay at their target positions, which do not depend on d. The result is a free
//! 3-vector projected onto the tangent plane at d.
//!
//! **Translation gauge.** Translating a panel in its plane changes nothing (membrane
//! and seam terms see only differences of X), so each panel's X-gradient sums to
//! zero up to round-off; [`remove_translation`] makes that exact.

use nalgebra::{Point3, Unit, Vector2, Vector3};

use super::objective::Evaluation;
use super::optimize::problem::{Params, Problem};
use formwork_physics::solve::{Equilibrium, Factor, FactorError};
use formwork_physics::Model;

/// dO/dp: the total derivative of the objective with respect to the variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradient {
    /// dO/dX per panel vertex, 1/m.
    pub panel: Vec<Vector2<f64>>,
    /// dO/dd, tangent to the sphere at d (per unit of d).
    pub up: Vector3<f64>,
    /// dO/dℓ per string, 1/m.
    pub rest_lengths: Vec<f64>,
    /// dO/dL⁰ per cable, 1/m.
    pub cable_rest_lengths: Vec<f64>,
    /// dO/dδ per plane, 1/m.
    pub plane_offsets: Vec<f64>,
    /// Relative residual of the adjoint solve.
    pub adjoint_residual: f64,
}

impl Gradient {
    /// The support components laid out as [`Params::support_values`].
    pub fn support_values(&self) -> Vec<f64> {
        let mut v = self.rest_lengths.clone();
        v.extend(&self.cable_rest_lengths);
        v.extend(&self.plane_offsets);
        v
    }
}

/// −λᵀ·∂g/∂θ for a derivative given as (vertex, ∂g/∂θ) pairs.
fn contract(lam: &[Vector3<f64>], dg: &[(usize, Vector3<f64>)]) -> f64 {
    -dg.iter().map(|(v, g)| lam[*v].dot(g)).sum::<f64>()
}

/// Computes dO/dp at the equilibrium `eq` of `model` (built from `params` by
/// `problem`), with `eval` the objective evaluated at `eq.positions` and `factor` a
/// factorization of the Hessian there (the exact one that `eq` holds, or an
/// approximation — a projected Hessian gives a Gauss–Newton-like descent direction
/// rather than the exact gradient).
pub fn gradient(
    problem: &Problem,
    params: &Params,
    model: &Model,
    eq: &Equilibrium,
    eval: &Evaluation,
    factor: &Factor,
    tolerance: f64,
) -> Result<Gradient, FactorError> {
    let rhs = eq.gather(&eval.grad_x);
    let (lam_free, residual) = factor.solve(&rhs, tolerance)?;
    let lam = eq.scatter(&lam_free);
    let x = &eq.positions;

    let mut panel = eval.grad_panel.clone();
    for (vjp, corners) in model.rest_vjp(x, &lam).iter().zip(&problem.face_rest) {
        for (c, k) in corners.iter().enumerate() {
            panel[*k] -= Vector2::new(vjp[2 * c], vjp[2 * c + 1]);
        }
    }
    let mut up = eval.grad_d;
    if let Some((g_up, g_fill)) = model.hydrostatic_derivatives(x, 1.0) {
        let suspended: Vec<usize> = (0..model.n_vertices).filter(|&v| model.fixed[v]).collect();
        let rim = problem.rim_vertex(&params.up, &suspended);
        let d_fill: f64 = lam.iter().zip(&g_fill).map(|(l, g)| l.dot(g)).sum();
        let d_up: Vector3<f64> = lam.iter().zip(&g_up).map(|(l, g)| g.transpose() * l).sum();
        up -= d_up + problem.target.positions[rim].coords * d_fill;
    }
    let d = params.up.into_inner();
    up -= d * d.dot(&up);

    let rest_lengths = (0..model.strings.len())
        .map(|j| contract(&lam, &model.string_rest_length_derivative(j, x)))
        .collect();
    let cable_rest_lengths = (0..model.cables.len())
        .map(|k| contract(&lam, &model.cable_rest_length_derivative(k, x)))
        .collect();
    let plane_offsets = (0..model.planes.len())
        .map(|k| contract(&lam, &model.plane_offset_derivative(k, x)))
        .collect();
    remove_translation(problem, &mut panel);
    Ok(Gradient {
        panel,
        up,
        rest_lengths,
        cable_rest_lengths,
        plane_offsets,
        adjoint_residual: residual,
    })
}

/// Removes each panel's mean from its X-gradient (the translation gauge).
pub fn remove_translation(problem: &Problem, panel: &mut [Vector2<f64>]) {
    for r in &problem.panel_ranges {
        let part = &mut panel[r.clone()];
        if part.is_empty() {
            continue;
        }
        let mean = part.iter().sum::<Vector2<f64>>() / part.len() as f64;
        part.iter_mut().for_each(|g| *g -= mean);
    }
}

/// The tangent-plane chart of orientations around `d0`: d(a, b) =
/// normalize(d0 + a·t₁ + b·t₂) with (t₁, t₂) the tangent frame at d0 (a, b in
/// radians to first order). Returns d and ∂d/∂a, ∂d/∂b.
pub fn chart(d0: &Unit<Vector3<f64>>, a: f64, b: f64) -> (Unit<Vector3<f64>>, [Vector3<f64>; 2]) {
    let (t1, t2) = super::sphere::tangent_frame(d0);
    let v = d0.into_inner() + t1 * a + t2 * b;
    let len = v.norm();
    let d = Unit::new_unchecked(v / len);
    let proj = |t: Vector3<f64>| (t - d.into_inner() * d.dot(&t)) / len;
    (d, [proj(t1), proj(t2)])
}

/// ∂g/∂p·Δp per vertex, N: the change of the equilibrium residual g at `x` (the
/// equilibrium of `model`, built from `params`) when the variables move to `next`,
///
///   ∂g/∂X·ΔX + ∂g/∂d·Δd + ∂g/∂h₀·Δh₀ + ∂g/∂ℓ·Δℓ + ∂g/∂L⁰·ΔL⁰ + ∂g/∂δ·Δδ,
///
/// Ψ held fixed (so Δh₀ = x̂_r·Δd for the rim vertex r). With it,
/// [`Equilibrium::predict_step`] gives the first-order change of the equilibrium
/// Δx̄ = −H⁻¹·∂g/∂p·Δp, the warm start of the next forward solve: a panel step
/// changes rest lengths by far more than the fabric's strain, so the old
/// equilibrium alone starts Newton at a residual of the order of the load.
pub fn residual_change(
    problem: &Problem,
    params: &Params,
    model: &Model,
    x: &[Point3<f64>],
    next: &Params,
) -> Vec<Vector3<f64>> {
    let mut dg = vec![Vector3::zeros(); model.n_vertices];
    for ((m, corners), face) in model
        .rest_derivative(x)
        .iter()
        .zip(&problem.face_rest)
        .zip(&model.faces)
    {
        let mut dx = nalgebra::SVector::<f64, 6>::zeros();
        for (c, &k) in corners.iter().enumerate() {
            let d = next.panel[k] - params.panel[k];
            dx[2 * c] = d.x;
            dx[2 * c + 1] = d.y;
        }
        let out = m * dx;
        for (i, &v) in face.iter().enumerate() {
            dg[v] += out.fixed_rows::<3>(3 * i);
        }
    }
    let d_up = next.up.into_inner() - params.up.into_inner();
    if d_up.norm_squared() > 0.0 {
        if let Some((g_up, g_fill)) = model.hydrostatic_derivatives(x, 1.0) {
            let suspended: Vec<usize> = (0..model.n_vertices).filter(|&v| model.fixed[v]).collect();
            let rim = problem.rim_vertex(&params.up, &suspended);
            let d_fill = problem.target.positions[rim].coords.dot(&d_up);
            for ((g, gu), gf) in dg.iter_mut().zip(&g_up).zip(&g_fill) {
                *g += gu * d_up + gf * d_fill;
            }
        }
    }
    let mut add = |delta: f64, pairs: &dyn Fn() -> Vec<(usize, Vector3<f64>)>| {
        if delta != 0.0 {
            for (v, g) in pairs() {
                dg[v] += g * delta;
            }
        }
    };
    for (j, (a, b)) in next
        .rest_lengths
        .iter()
        .zip(&params.rest_lengths)
        .enumerate()
    {
        add(a - b, &|| model.string_rest_length_derivative(j, x));
    }
    for (k, (a, b)) in next
        .cable_rest_lengths
        .iter()
        .zip(&params.cable_rest_lengths)
        .enumerate()
    {
        add(a - b, &|| model.cable_rest_length_derivative(k, x));
    }
    for (k, (a, b)) in next
        .plane_offsets
        .iter()
        .zip(&params.plane_offsets)
        .enumerate()
    {
        add(a - b, &|| model.plane_offset_derivative(k, x));
    }
    dg
}
