//! Hydrostatic fill as a potential, and uniform pressure.
//!
//! **Hydrostatic.** The pressure p(x) = ρg·max(0, h₀ − x·d) is fixed in space
//! (d = unit up, h₀ = fill level along d, m). Its potential is Π_p = −∫_V p dV;
//! with the field F = −½ρg·max(0, h₀ − x·d)²·d (div F = p, F = 0 at the fill
//! level, so an open pour hole contributes nothing) the divergence theorem turns
//! it into a sum over the outward-oriented triangles:
//!
//!   Π_p = Σ_t c·(d·a_t)·Q̃_t,  c = ρg/24,  a_t = (x̄₂−x̄₁)×(x̄₃−x̄₁),
//!   Q̃_t = (12/|a_t|)·∫_t φ₊² dA,  φ = h₀ − x·d (m, linear on the triangle).
//!
//! The integral is exact, also on a triangle the liquid surface cuts. By
//! Hermite–Genocchi, ∫_t h(φ) dA = |a_t|·H[φ₁, φ₂, φ₃] for H″ = h, the bracket
//! the second divided difference; with h = s₊², H = s₊⁴/12:
//!
//! * all corners wet (φᵢ ≥ 0): Q̃ = Q = φ₁²+φ₂²+φ₃²+φ₁φ₂+φ₂φ₃+φ₃φ₁;
//! * one wet corner w (the wet part is the corner triangle cut off at the
//!   surface): Q̃ = R(φ_w; φ_j, φ_l) = φ_w⁴ / ((φ_w − φ_j)(φ_w − φ_l));
//! * one dry corner k: Q̃ = Q(φ) − R(−φ_k; −φ_j, −φ_l) (the whole triangle's
//!   ∫φ² less the dry corner's);
//! * all dry: Q̃ = 0.
//!
//! Every denominator is a wet minus a dry value, so no cancellation occurs.
//! Q̃ is C² in φ (s₊⁴ is C³): the force on a corner does not jump as it crosses
//! the liquid surface. (Clamping φ at the corners instead, Q(φ₊), makes the
//! force jump by a strip's pressure there, and an equilibrium with a corner
//! at the waterline does not exist: Newton chatters around it at partial
//! fills.) With aᵢ = ∂(d·a)/∂x̄ᵢ = (x̄ᵢ₊₁ − x̄ᵢ₊₂)×d, ∂φᵢ/∂x̄ᵢ = −d, and Q̃ᵢ, Q̃ᵢⱼ
//! the derivatives of Q̃ in φ:
//!
//!   ∂Π/∂x̄ᵢ = c·(Q̃ aᵢ − (d·a) Q̃ᵢ d),
//!   ∂²Π/∂x̄ᵢ∂x̄ⱼ = c·(Q̃ Dᵢⱼ − Q̃ⱼ aᵢdᵀ − Q̃ᵢ d aⱼᵀ + (d·a) Q̃ᵢⱼ ddᵀ),
//!
//! where Dᵢ,ᵢ₊₁ = −\[d\]×, Dᵢ,ᵢ₊₂ = \[d\]×, Dᵢᵢ = 0. On a fully wet triangle the
//! gradient is the consistent nodal pressure load (the paper's ⅓-area lumping
//! is its low-order version).
//!
//! **Uniform pressure.** Π = −p·V with V = Σ_t x̄₁·(x̄₂×x̄₃)/6 (m³), so the
//! membrane bulges towards its outward (counter-clockwise) normal for p > 0.
//! On an open mesh V is the cone volume to the origin; with the rim fixed its
//! change is the swept volume, which is all the potential needs.

use nalgebra::{Matrix3, Vector3};

use super::membrane::{Mat9, Vec9};

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// A liquid fill: density ρ (kg/m³), gravity g (m/s²), unit up vector d and fill
/// level h₀ (m along d).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hydrostatic {
    /// Liquid density, kg/m³.
    pub density: f64,
    /// Gravitational acceleration, m/s².
    pub gravity: f64,
    /// Unit vector opposite gravity (the design frame's up).
    pub up: Vector3<f64>,
    /// Fill level: height of the free surface along `up`, m.
    pub fill_level: f64,
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    v.cross_matrix()
}

impl Hydrostatic {
    /// c = ρg/24 scaled by `load`, Pa/m (shared by the energy, its derivatives
    /// and ∂g/∂d, ∂g/∂h₀).
    pub(crate) fn coefficient(&self, load: f64) -> f64 {
        load * self.density * self.gravity / 24.0
    }

    /// Π_p of one triangle, J, scaled by `load` (the continuation factor).
    pub fn energy(&self, x: &[Vector3<f64>; 3], load: f64) -> f64 {
        let d = self.up;
        let (q, _, _) = wet_integral(x.map(|xi| self.fill_level - xi.dot(&d)));
        let a = (x[1] - x[0]).cross(&(x[2] - x[0]));
        self.coefficient(load) * d.dot(&a) * q
    }

    /// Energy (J), gradient (N) and Hessian (N/m) of one triangle.
    pub fn energy_gradient_hessian(&self, x: &[Vector3<f64>; 3], load: f64) -> (f64, Vec9, Mat9) {
        let d = self.up;
        let c = self.coefficient(load);
        let (q, dq, ddq) = wet_integral(x.map(|xi| self.fill_level - xi.dot(&d)));
        let da = d.dot(&(x[1] - x[0]).cross(&(x[2] - x[0])));
        let ai: [Vector3<f64>; 3] =
            std::array::from_fn(|i| (x[(i + 1) % 3] - x[(i + 2) % 3]).cross(&d));
        // ∂Q̃/∂x̄ᵢ = −Q̃ᵢ·d.
        let qi: [Vector3<f64>; 3] = std::array::from_fn(|i| -d * dq[i]);
        let mut grad = Vec9::zeros();
        for i in 0..3 {
            grad.fixed_rows_mut::<3>(3 * i)
                .copy_from(&((ai[i] * q + qi[i] * da) * c));
        }
        let dd = d * d.transpose();
        let sk = skew(&d);
        // D_ij·q per block: −[d]×q, [d]×q, or 0·q on the diagonal.
        let skq = [(-sk) * q, sk * q, Matrix3::zeros() * q];
        let mut hess = Mat9::zeros();
        for j in 0..3 {
            for i in 0..3 {
                let dij_q = &skq[if j == (i + 1) % 3 {
                    0
                } else if j == (i + 2) % 3 {
                    1
                } else {
                    2
                }];
                let s = da * ddq[(i, j)];
                for col in 0..3 {
                    for row in 0..3 {
                        let v = dij_q[(row, col)]
                            + ai[i][row] * qi[j][col]
                            + qi[i][row] * ai[j][col]
                            + dd[(row, col)] * s;
                        hess[(3 * i + row, 3 * j + col)] = v * c;
                    }
                }
            }
        }
        (c * da * q, grad, hess)
    }

    /// The vertical (along `up`) force resultant of the fill on the fabric: the
    /// weight of liquid below the fill level, ρ·g·V, N.
    pub fn fluid_weight(&self, volume_below_fill: f64) -> f64 {
        self.density * self.gravity * volume_below_fill
    }
}

/// Q̃ = (12/|a_t|)·∫_t φ₊² dA of a triangle with corner depths `phi` (m), its
/// gradient and Hessian in φ (module doc). A corner at exactly φ = 0 counts
/// as dry; both sides agree there.
pub(crate) fn wet_integral(phi: [f64; 3]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let wet = phi.map(|p| p > 0.0);
    match wet.iter().filter(|&&w| w).count() {
        0 => (0.0, Vector3::zeros(), Matrix3::zeros()),
        1 => corner_term(phi, (0..3).find(|&i| wet[i]).unwrap_or(0)),
        2 => {
            let k = (0..3).find(|&i| !wet[i]).unwrap_or(0);
            let (q, g, h) = full_term(phi);
            let (r, rg, rh) = corner_term(phi.map(|p| -p), k);
            // S(φ) = R(−φ): ∂S/∂φ = −∇R(−φ), ∂²S/∂φ² = ∇²R(−φ).
            (q - r, g + rg, h - rh)
        }
        _ => full_term(phi),
    }
}

/// Q = Σφᵢ² + Σ_{i<j} φᵢφⱼ (the ∫φ² of the whole triangle), its gradient and
/// Hessian.
fn full_term(phi: [f64; 3]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let sum: f64 = phi.iter().sum();
    let q = phi[0] * phi[0]
        + phi[1] * phi[1]
        + phi[2] * phi[2]
        + phi[0] * phi[1]
        + phi[1] * phi[2]
        + phi[2] * phi[0];
    let g = Vector3::from_fn(|i, _| phi[i] + sum);
    let h = Matrix3::from_fn(|i, j| if i == j { 2.0 } else { 1.0 });
    (q, g, h)
}

/// R = φ_w⁴/((φ_w − φ_j)(φ_w − φ_l)) for the corner `w` (φ_w > 0 ≥ φ_j, φ_l),
/// with its gradient and Hessian in φ. With G = ∇ln R,
/// G_w = 4/φ_w − 1/a − 1/b, G_j = 1/a, G_l = 1/b (a = φ_w − φ_j, b = φ_w − φ_l),
/// ∇R = R·G and ∇²R = R·(GGᵀ + ∇G).
fn corner_term(phi: [f64; 3], w: usize) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let (j, l) = ((w + 1) % 3, (w + 2) % 3);
    let p = phi[w];
    let (a, b) = (p - phi[j], p - phi[l]);
    let r = p * p * p * p / (a * b);
    if r == 0.0 {
        return (0.0, Vector3::zeros(), Matrix3::zeros());
    }
    let mut big_g = Vector3::zeros();
    big_g[w] = 4.0 / p - 1.0 / a - 1.0 / b;
    big_g[j] = 1.0 / a;
    big_g[l] = 1.0 / b;
    let (ia2, ib2) = (1.0 / (a * a), 1.0 / (b * b));
    let mut dg = Matrix3::zeros();
    dg[(w, w)] = -4.0 / (p * p) + ia2 + ib2;
    dg[(w, j)] = -ia2;
    dg[(j, w)] = -ia2;
    dg[(w, l)] = -ib2;
    dg[(l, w)] = -ib2;
    dg[(j, j)] = ia2;
    dg[(l, l)] = ib2;
    (r, big_g * r, (big_g * big_g.transpose() + dg) * r)
}

/// Uniform pressure p (Pa) on the outward side: Π = −p·V.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pressure {
    /// Pressure, Pa (positive pushes along the outward normal).
    pub pressure_pa: f64,
}

impl Pressure {
    /// Signed cone volume x̄₁·(x̄₂×x̄₃)/6 of one triangle, m³.
    pub fn cone_volume(x: &[Vector3<f64>; 3]) -> f64 {
        x[0].dot(&x[1].cross(&x[2])) / 6.0
    }

    /// The force of the pressure on each corner of one triangle, p·a_t/6
    /// (a_t = (x̄₂−x̄₁)×(x̄₃−x̄₁)), N, scaled by `load`. Equal to −∂Π/∂x̄ᵢ summed
    /// over any closed fan of triangles, and independent of the origin.
    pub fn nodal_load(&self, x: &[Vector3<f64>; 3], load: f64) -> Vector3<f64> {
        (x[1] - x[0]).cross(&(x[2] - x[0])) * (self.pressure_pa * load / 6.0)
    }

    /// Energy (J), gradient (N) and Hessian (N/m) of one triangle, scaled by `load`.
    pub fn energy_gradient_hessian(&self, x: &[Vector3<f64>; 3], load: f64) -> (f64, Vec9, Mat9) {
        let k = -self.pressure_pa * load / 6.0;
        let mut grad = Vec9::zeros();
        let mut hess = Mat9::zeros();
        for i in 0..3 {
            let (j, l) = ((i + 1) % 3, (i + 2) % 3);
            grad.fixed_rows_mut::<3>(3 * i)
                .copy_from(&(x[j].cross(&x[l]) * k));
            // ∂(x̄ⱼ×x̄ₗ)/∂x̄ⱼ = −[x̄ₗ]×, ∂(x̄ⱼ×x̄ₗ)/∂x̄ₗ = [x̄ⱼ]×.
            hess.fixed_view_mut::<3, 3>(3 * i, 3 * j)
                .copy_from(&(-skew(&x[l]) * k));
            hess.fixed_view_mut::<3, 3>(3 * i, 3 * l)
                .copy_from(&(skew(&x[j]) * k));
        }
        (k * 6.0 * Self::cone_volume(x), grad, hess)
    }
}
