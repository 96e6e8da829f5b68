//! Hydrostatic fill as a potential, and uniform pressure.
//!
//! **Hydrostatic.** The pressure p(x) = ρg·max(0, h₀ − x·d) is fixed in space
//! (d = unit up, h₀ = fill level along d, m). Its potential is Π_p = −∫_V p dV;
//! with the field F = −½ρg·max(0, h₀ − x·d)²·d (div F = p, F = 0 at the fill
//! level, so an open pour hole contributes nothing) the divergence theorem turns
//! it into a sum over the outward-oriented triangles:
//!
//!   Π_p = Σ_t c·(d·a_t)·Q_t,  c = ρg/24,  a_t = (x̄₂−x̄₁)×(x̄₃−x̄₁),
//!   Q_t = f₁²+f₂²+f₃²+f₁f₂+f₂f₃+f₃f₁,  fᵢ = max(0, h₀ − x̄ᵢ·d)  (m).
//!
//! With aᵢ = ∂(d·a)/∂x̄ᵢ = (x̄ᵢ₊₁ − x̄ᵢ₊₂)×d and qᵢ = ∂Q/∂x̄ᵢ = −χᵢ(fᵢ + Σf)·d
//! (χᵢ = 1 where h₀ − x̄ᵢ·d ≥ 0):
//!
//!   ∂Π/∂x̄ᵢ = c·(Q aᵢ + (d·a) qᵢ),
//!   ∂²Π/∂x̄ᵢ∂x̄ⱼ = c·(Q Dᵢⱼ + aᵢqⱼᵀ + qᵢaⱼᵀ + (d·a)(1+δᵢⱼ)χᵢχⱼ ddᵀ),
//!
//! where Dᵢ,ᵢ₊₁ = −[d]×, Dᵢ,ᵢ₊₂ = [d]×, Dᵢᵢ = 0. The gradient is the consistent
//! nodal pressure load (the paper's ⅓-area lumping is its low-order version).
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

/// How deep a triangle's corners lie below the fill level: the terms of Π_p that
/// its energy and every derivative share (module doc).
pub(crate) struct Wetting {
    /// Depths fᵢ = max(0, h₀ − x̄ᵢ·d), m.
    pub f: [f64; 3],
    /// χᵢ: 1 where h₀ − x̄ᵢ·d ≥ 0, else 0. A vertex exactly at the fill level (the
    /// fixed rim) takes the wetted side's derivative, so the rim's reaction carries
    /// its full share.
    pub chi: [f64; 3],
    /// Σf, m.
    pub sum: f64,
    /// Q = f₁²+f₂²+f₃²+f₁f₂+f₂f₃+f₃f₁, m².
    pub q: f64,
}

impl Hydrostatic {
    /// c = ρg/24 scaled by `load`, Pa/m.
    pub(crate) fn coefficient(&self, load: f64) -> f64 {
        load * self.density * self.gravity / 24.0
    }

    /// The depths of the corners `x` (m) below the fill level.
    pub(crate) fn wetting(&self, x: &[Vector3<f64>; 3]) -> Wetting {
        let raw = x.map(|xi| self.fill_level - xi.dot(&self.up));
        let f = raw.map(|r| r.max(0.0));
        let chi = raw.map(|r| if r >= 0.0 { 1.0 } else { 0.0 });
        let sum = f.iter().sum();
        let q = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] + f[0] * f[1] + f[1] * f[2] + f[2] * f[0];
        Wetting { f, chi, sum, q }
    }

    /// Π_p of one triangle, J, scaled by `load` (the continuation factor).
    pub fn energy(&self, x: &[Vector3<f64>; 3], load: f64) -> f64 {
        let a = (x[1] - x[0]).cross(&(x[2] - x[0]));
        self.coefficient(load) * self.up.dot(&a) * self.wetting(x).q
    }

    /// Energy (J), gradient (N) and Hessian (N/m) of one triangle.
    pub fn energy_gradient_hessian(&self, x: &[Vector3<f64>; 3], load: f64) -> (f64, Vec9, Mat9) {
        let d = self.up;
        let c = self.coefficient(load);
        let Wetting { f, chi, sum, q } = self.wetting(x);
        let da = d.dot(&(x[1] - x[0]).cross(&(x[2] - x[0])));
        let ai: [Vector3<f64>; 3] =
            std::array::from_fn(|i| (x[(i + 1) % 3] - x[(i + 2) % 3]).cross(&d));
        let qi: [Vector3<f64>; 3] = std::array::from_fn(|i| -d * (chi[i] * (f[i] + sum)));
        let mut grad = Vec9::zeros();
        for i in 0..3 {
            grad.fixed_rows_mut::<3>(3 * i)
                .copy_from(&((ai[i] * q + qi[i] * da) * c));
        }
        let dd = d * d.transpose();
        let sk = skew(&d);
        let mut hess = Mat9::zeros();
        for i in 0..3 {
            for j in 0..3 {
                let dij = if j == (i + 1) % 3 {
                    -sk
                } else if j == (i + 2) % 3 {
                    sk
                } else {
                    Matrix3::zeros()
                };
                let kron = if i == j { 2.0 } else { 1.0 };
                let blk = dij * q
                    + ai[i] * qi[j].transpose()
                    + qi[i] * ai[j].transpose()
                    + dd * (da * kron * chi[i] * chi[j]);
                hess.fixed_view_mut::<3, 3>(3 * i, 3 * j)
                    .copy_from(&(blk * c));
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
