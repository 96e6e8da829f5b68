//! Flattening of a disk patch: least-squares conformal start, then ARAP.
//!
//! Every triangle t gets a local isometric frame in which its rest corners are
//! p₁ = (0,0), p₂ = (|e₁|,0), p₃; with D = [p₂−p₁, p₃−p₁] the Jacobian of the flat map
//! is J = [u₂−u₁, u₃−u₁]·D⁻¹ = Σₖ uₖ gₖᵀ, where g₂, g₃ are the rows of D⁻¹ and
//! g₁ = −g₂−g₃ (gradients of the barycentric hat functions).
//!
//! * LSCM: minimize Σₜ Aₜ·½[(J₁₁−J₂₂)² + (J₁₂+J₂₁)²] (distance from a similarity)
//!   with two boundary vertices pinned at their 3-D distance; a sum of squares of
//!   linear forms, so one SPD solve.
//! * ARAP: minimize Σₜ Aₜ‖Jₜ − Rₜ‖²_F alternating the local step (Rₜ the rotation
//!   closest to Jₜ: angle atan2(J₂₁−J₁₂, J₁₁+J₂₂)) and the global step
//!   K·u = b, K_kl = Σₜ Aₜ gₖ·g_l (the cotangent Laplacian), b_k = Σₜ Aₜ Rₜ gₖ,
//!   factorized once. ARAP preserves lengths where the patch is developable and
//!   spreads the unavoidable stretch otherwise, which keeps boundary lengths close.

use super::spd::{SpdError, SpdSolver};
use nalgebra::{Matrix2, Point3, Vector2};

/// A patch of the working mesh with its own vertex numbering.
#[derive(Clone, Debug)]
pub struct Patch {
    /// Vertex positions, m.
    pub positions: Vec<Point3<f64>>,
    /// Triangles as local vertex indices, counter-clockwise seen from outside.
    pub faces: Vec<[usize; 3]>,
    /// The boundary loop as local vertex indices, in the direction of the faces' edges
    /// (counter-clockwise around the patch seen from outside).
    pub boundary: Vec<usize>,
}

/// Tunables of the flattening.
#[derive(Clone, Debug)]
pub struct FlattenParams {
    /// Maximum ARAP local/global iterations (default 200).
    pub max_iterations: usize,
    /// Stop when the relative ARAP energy decrease falls below this (default 1e-9).
    pub tolerance: f64,
    /// Weight w of the boundary-length term, relative to one triangle's ARAP
    /// stiffness (dimensionless, default 10; 0 gives plain ARAP).
    pub boundary_weight: f64,
}

impl Default for FlattenParams {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            tolerance: 1e-9,
            boundary_weight: 10.0,
        }
    }
}

/// Why a patch could not be flattened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlattenError {
    /// The patch has a triangle of zero area.
    #[error("degenerate triangle {0}")]
    Degenerate(usize),
    /// The patch has fewer than three boundary vertices.
    #[error("patch boundary has fewer than 3 vertices")]
    NoBoundary,
    /// A linear solve failed.
    #[error("{0}")]
    Solve(#[from] SpdError),
}

/// Per-triangle rest data: area (m²) and barycentric gradients g₁, g₂, g₃ (1/m).
pub(crate) struct RestTriangle {
    pub area: f64,
    pub grad: [Vector2<f64>; 3],
}

/// Rest data of triangle `(a, b, c)` in its own isometric 2-D frame.
pub(crate) fn rest_triangle(
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> Option<RestTriangle> {
    let e1 = b - a;
    let e2 = c - a;
    let l1 = e1.norm();
    let cross = e1.cross(&e2).norm();
    if l1 <= 0.0 || cross <= 1e-300 {
        return None;
    }
    let d = Matrix2::new(l1, e2.dot(&e1) / l1, 0.0, cross / l1);
    let inv = d.try_inverse()?;
    let g2 = Vector2::new(inv[(0, 0)], inv[(0, 1)]);
    let g3 = Vector2::new(inv[(1, 0)], inv[(1, 1)]);
    Some(RestTriangle {
        area: 0.5 * cross,
        grad: [-g2 - g3, g2, g3],
    })
}

/// Jacobian J = Σₖ uₖ gₖᵀ of the flat map on one triangle.
pub(crate) fn jacobian(rest: &RestTriangle, uv: [Vector2<f64>; 3]) -> Matrix2<f64> {
    uv.iter()
        .zip(&rest.grad)
        .fold(Matrix2::zeros(), |j, (u, g)| j + u * g.transpose())
}

fn rest_data(patch: &Patch) -> Result<Vec<RestTriangle>, FlattenError> {
    patch
        .faces
        .iter()
        .enumerate()
        .map(|(t, f)| {
            let p = &patch.positions;
            rest_triangle(&p[f[0]], &p[f[1]], &p[f[2]]).ok_or(FlattenError::Degenerate(t))
        })
        .collect()
}

/// Two boundary vertices far apart (a double sweep), used as LSCM pins.
fn pins(patch: &Patch) -> (usize, usize) {
    let far_from = |v: usize| {
        let p = patch.positions[v];
        *patch
            .boundary
            .iter()
            .max_by(|&&a, &&b| {
                let da = (patch.positions[a] - p).norm_squared();
                let db = (patch.positions[b] - p).norm_squared();
                da.total_cmp(&db).then(b.cmp(&a))
            })
            .expect("boundary is non-empty")
    };
    let a = far_from(patch.boundary[0]);
    (a, far_from(a))
}

/// Least-squares conformal map with two pinned boundary vertices.
pub fn lscm(patch: &Patch) -> Result<Vec<Vector2<f64>>, FlattenError> {
    if patch.boundary.len() < 3 {
        return Err(FlattenError::NoBoundary);
    }
    let rest = rest_data(patch)?;
    let n = patch.positions.len();
    let (pa, pb) = pins(patch);
    let dist = (patch.positions[pb] - patch.positions[pa]).norm();
    let mut fixed: Vec<Option<f64>> = vec![None; 2 * n];
    fixed[2 * pa] = Some(0.0);
    fixed[2 * pa + 1] = Some(0.0);
    fixed[2 * pb] = Some(dist);
    fixed[2 * pb + 1] = Some(0.0);
    let mut index = vec![usize::MAX; 2 * n];
    let mut nfree = 0;
    for (i, f) in fixed.iter().enumerate() {
        if f.is_none() {
            index[i] = nfree;
            nfree += 1;
        }
    }
    let mut entries = Vec::with_capacity(patch.faces.len() * 72);
    let mut rhs = vec![0.0; nfree];
    for (face, r) in patch.faces.iter().zip(&rest) {
        // r₁ = Σ gₖₓuₖ − gₖᵧvₖ, r₂ = Σ gₖᵧuₖ + gₖₓvₖ over dofs (uₖ, vₖ) = (2k, 2k+1).
        let mut dofs = [0usize; 6];
        let mut a = [0.0; 6];
        let mut b = [0.0; 6];
        for k in 0..3 {
            let g = r.grad[k];
            dofs[2 * k] = 2 * face[k];
            dofs[2 * k + 1] = 2 * face[k] + 1;
            a[2 * k] = g.x;
            a[2 * k + 1] = -g.y;
            b[2 * k] = g.y;
            b[2 * k + 1] = g.x;
        }
        for i in 0..6 {
            let fi = index[dofs[i]];
            if fi == usize::MAX {
                continue;
            }
            for j in 0..6 {
                let h = r.area * (a[i] * a[j] + b[i] * b[j]);
                match fixed[dofs[j]] {
                    Some(value) => rhs[fi] -= h * value,
                    None => entries.push((fi, index[dofs[j]], h)),
                }
            }
        }
    }
    let x = SpdSolver::new(nfree, &entries)?.solve(&rhs)?;
    Ok((0..n)
        .map(|v| {
            let get = |d: usize| fixed[d].unwrap_or_else(|| x[index[d]]);
            Vector2::new(get(2 * v), get(2 * v + 1))
        })
        .collect())
}

/// The rotation closest to J in the Frobenius norm.
fn closest_rotation(j: &Matrix2<f64>) -> Matrix2<f64> {
    let theta = (j[(1, 0)] - j[(0, 1)]).atan2(j[(0, 0)] + j[(1, 1)]);
    let (s, c) = theta.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// Boundary edges (a, b) of the patch with their 3-D rest lengths, m.
fn boundary_edges(patch: &Patch) -> Vec<(usize, usize, f64)> {
    let b = &patch.boundary;
    (0..b.len())
        .map(|i| {
            let (x, y) = (b[i], b[(i + 1) % b.len()]);
            (x, y, (patch.positions[y] - patch.positions[x]).norm())
        })
        .collect()
}

/// Unit direction of `d`, or x when `d` vanishes.
fn direction(d: Vector2<f64>) -> Vector2<f64> {
    d.try_normalize(1e-300).unwrap_or_else(Vector2::x)
}

/// Energy Σₜ Aₜ‖Jₜ − Rₜ‖² + w Σ_∂ (‖u_b − u_a‖ − ℓ_ab)², m².
fn arap_energy(
    faces: &[[usize; 3]],
    rest: &[RestTriangle],
    edges: &[(usize, usize, f64)],
    w: f64,
    uv: &[Vector2<f64>],
) -> f64 {
    let interior: f64 = faces
        .iter()
        .zip(rest)
        .map(|(f, r)| {
            let j = jacobian(r, f.map(|v| uv[v]));
            r.area * (j - closest_rotation(&j)).norm_squared()
        })
        .sum();
    let boundary: f64 = edges
        .iter()
        .map(|&(a, b, l)| ((uv[b] - uv[a]).norm() - l).powi(2))
        .sum();
    interior + w * boundary
}

/// Boundary-weighted ARAP local/global iterations from `start`.
///
/// The energy adds w Σ_∂ (‖u_b − u_a‖ − ℓ_ab)² over the boundary edges to ARAP, which
/// pulls the flat boundary toward its 3-D length (seams then match when sewn) and
/// pushes the unavoidable distortion inside. Its local step takes the direction
/// d_ab of each flat boundary edge; its global step adds w·‖u_b − u_a − ℓ_ab d_ab‖²,
/// a constant graph Laplacian of the boundary loop, to the cotangent system, so the
/// matrix is still factorized once. Vertex 0 stays where it is (the translation
/// gauge).
pub fn arap(
    patch: &Patch,
    start: Vec<Vector2<f64>>,
    params: &FlattenParams,
) -> Result<Vec<Vector2<f64>>, FlattenError> {
    let rest = rest_data(patch)?;
    let edges = boundary_edges(patch);
    arap_to(&patch.faces, &rest, &edges, start, params)
}

/// The iterations of [`arap`] for given per-triangle rest data (each triangle's own
/// reference shape, which need not come from one embedding) and boundary edges
/// `(a, b, ℓ_ab)` with target lengths ℓ (m); `start` has one point per vertex.
pub(crate) fn arap_to(
    faces: &[[usize; 3]],
    rest: &[RestTriangle],
    edges: &[(usize, usize, f64)],
    start: Vec<Vector2<f64>>,
    params: &FlattenParams,
) -> Result<Vec<Vector2<f64>>, FlattenError> {
    let w = params.boundary_weight;
    let n = start.len();
    // Vertex 0 is the gauge; every other vertex v is unknown v − 1.
    let idx = |v: usize| v.checked_sub(1);
    let mut entries = Vec::with_capacity(faces.len() * 9 + edges.len() * 4);
    let mut push = |a: usize, b: usize, value: f64| {
        if let (Some(i), Some(j)) = (idx(a), idx(b)) {
            entries.push((i, j, value));
        }
    };
    for (f, r) in faces.iter().zip(rest) {
        for k in 0..3 {
            for l in 0..3 {
                push(f[k], f[l], r.area * r.grad[k].dot(&r.grad[l]));
            }
        }
    }
    for &(a, b, _) in edges {
        push(a, a, w);
        push(b, b, w);
        push(a, b, -w);
        push(b, a, -w);
    }
    let solver = SpdSolver::new(n - 1, &entries)?;
    let mut uv = start;
    let mut energy = arap_energy(faces, rest, edges, w, &uv);
    for _ in 0..params.max_iterations {
        // Right-hand side: rotated gradients, boundary targets, and the gauge vertex
        // moved over from the left.
        let mut rhs = vec![Vector2::zeros(); n];
        for (f, r) in faces.iter().zip(rest) {
            let rot = closest_rotation(&jacobian(r, f.map(|v| uv[v])));
            for k in 0..3 {
                rhs[f[k]] += r.area * (rot * r.grad[k]);
            }
        }
        for &(a, b, l) in edges {
            let d = l * direction(uv[b] - uv[a]);
            rhs[b] += w * d;
            rhs[a] -= w * d;
        }
        let anchor = uv[0];
        for (f, r) in faces.iter().zip(rest) {
            for (l, &vl) in f.iter().enumerate() {
                if vl == 0 {
                    for k in 0..3 {
                        rhs[f[k]] -= r.area * r.grad[k].dot(&r.grad[l]) * anchor;
                    }
                }
            }
        }
        for &(a, b, _) in edges {
            if a == 0 {
                rhs[b] += w * anchor;
            }
            if b == 0 {
                rhs[a] += w * anchor;
            }
        }
        let x = solver.solve(&rhs[1..].iter().map(|p| p.x).collect::<Vec<_>>())?;
        let y = solver.solve(&rhs[1..].iter().map(|p| p.y).collect::<Vec<_>>())?;
        let next: Vec<Vector2<f64>> = std::iter::once(anchor)
            .chain((1..n).map(|v| Vector2::new(x[v - 1], y[v - 1])))
            .collect();
        let e = arap_energy(faces, rest, edges, w, &next);
        let decrease = energy - e;
        uv = next;
        energy = e;
        if decrease <= params.tolerance * energy.max(1e-300) {
            break;
        }
    }
    Ok(uv)
}

/// Flattens a disk patch: LSCM start, ARAP refinement, then a rigid placement with
/// the panel's centroid at the origin and its longest principal axis along x (warp).
pub fn flatten(patch: &Patch, params: &FlattenParams) -> Result<Vec<Vector2<f64>>, FlattenError> {
    let start = lscm(patch)?;
    let uv = arap(patch, start, params)?;
    Ok(place(&uv))
}

/// Rigid placement: centroid to the origin, principal axis of largest spread along x.
pub fn place(uv: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let n = uv.len().max(1) as f64;
    let c = uv.iter().fold(Vector2::zeros(), |s, p| s + p) / n;
    let mut cov = Matrix2::zeros();
    for p in uv {
        let d = p - c;
        cov += d * d.transpose();
    }
    let theta = 0.5 * (2.0 * cov[(0, 1)]).atan2(cov[(0, 0)] - cov[(1, 1)]);
    let (s, co) = theta.sin_cos();
    let rot = Matrix2::new(co, s, -s, co);
    uv.iter().map(|p| rot * (p - c)).collect()
}
