//! Bending of fabric whose rest state is flat: a quadratic energy built from
//! cotangent-weighted hinges, E_b(x̄) = ½ x̄ᵀ(Q ⊗ I₃)x̄ (J) with Q constant.
//!
//! A membrane alone carries no bending, so where the fabric is compressed it
//! buckles at the scale of the mesh and one panel set has many nearby
//! equilibria. A plate of bending stiffness D (N·m) resists a curvature change
//! with the energy density ½D[(κ₁+κ₂)² − 2(1−ν)κ₁κ₂]; for the near-isometric
//! deformations of a flat sheet the Gaussian term κ₁κ₂ integrates to a boundary
//! term and is dropped, leaving E_b = ½D∫(κ₁+κ₂)² dA. A cylinder of radius R
//! and area A then stores ½DA/R², a sphere 8πD whatever its radius.
//!
//! # One hinge
//! Interior edge x̄₀x̄₁ with x̄₂ opposite it in one triangle and x̄₃ in the other;
//! α₀, α₁ are the corner angles at x̄₀, x̄₁ in the first, β₀, β₁ in the second.
//! The foot of the height from x̄₂ onto the edge (height h) lies at distance
//! h·cot α₀ from x̄₀ and h·cot α₁ from x̄₁, so |e| = h(cot α₀ + cot α₁) and the
//! unit in-plane edge normal m₁ pointing at x̄₂ satisfies
//!   |e|·m₁ = (cot α₀ + cot α₁)x̄₂ − cot α₁·x̄₀ − cot α₀·x̄₁,
//! and likewise |e|·m₂ with the β's and x̄₃. Their sum
//!   b_e = Σᵢ K_{e,i}x̄ᵢ = |e|(m₁ + m₂),
//!   K_e = (−cot α₁ − cot β₁, −cot α₀ − cot β₀, cot α₀ + cot α₁, cot β₀ + cot β₁),
//! vanishes on a flat hinge (m₂ = −m₁); at a dihedral (bend) angle θ it points
//! along the edge's normal, to the convex side, with length 2|e|·sin(θ/2) ≈ θ|e|:
//! the integral of κ₁+κ₂ over the hinge's neighbourhood.
//!
//! # Per triangle, not per edge
//! Summing ½·3/(A₁+A₂)·|b_e|² over the edges (the edge form, each edge owning a
//! third of its two triangles) weighs the normal curvature across each edge
//! direction separately: it is exact on a sphere but converges to 3× the
//! cylinder value on a tube of right triangles and to 1.5× on an equilateral
//! tube (measured on the tubes of `tests/physics_bending.rs`), because it adds squared
//! directional curvatures instead of squaring their sum. Here every triangle T
//! collects half of each of its interior edges' vectors, v_T = ½Σ_{e∈T} b_e ≈
//! ∫_T(κ₁+κ₂)dA·n, and
//!   E_b = ½ D Σ_T |v_T|²/A_T,
//! a discrete ½D∫(κ₁+κ₂)²dA that is exact in the fine limit on spheres and on
//! tubes of either mesh. Its stencil is T's corners and the (up to three)
//! vertices across its edges, so the Hessian couples those six vertices.
//!
//! # Why Q is constant
//! K holds cotangents of the corner angles, which an isometric deformation
//! keeps. The membrane is stiff (strains of a few per cent) and the filled shape
//! stays close to the sewn target, so K and the areas are taken once from a
//! reference geometry (the target mesh) and frozen. The energy is then exactly
//! quadratic: with k_T = √(D/A_T)·½Σ_{e∈T}K_e (√(N/m), per stencil vertex),
//! E_b = ½Σ_T|Σᵢ k_{T,i}x̄ᵢ|², gradient ∂E_b/∂x̄ᵢ = Σ_T k_{T,i}(Σⱼ k_{T,j}x̄ⱼ) and
//! Hessian blocks k_{T,i}k_{T,j}·I₃ (positive semi-definite). It does not
//! depend on the panel coordinates, so the design sensitivities ∂g/∂X are those
//! of the membrane alone. Σᵢ K_{e,i} = 0 and a fixed linear map commutes with
//! K, so E_b is invariant to rigid motions, and any affine image of a flat
//! reference has E_b = 0.
//!
//! # Stiffness of an orthotropic fabric
//! A plate bends along the warp with D_warp = E_warp·h³/(12(1 − ν_xy ν_yx)) and
//! along the weft with D_weft = E_weft·h³/(12(1 − ν_xy ν_yx)); the isotropic
//! hinge uses their geometric mean D = √(D_warp·D_weft) ([`plate_stiffness`]).
//! This is the continuum-plate value of the membrane constants; a woven fabric,
//! whose yarns slide, usually bends more easily.

use nalgebra::{Point3, Vector3};

use super::material::Material;
use super::PhysicsError;

/// Where a model's bending stiffness comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum BendingStiffness {
    /// No bending energy (a pure membrane).
    #[default]
    Off,
    /// The material's plate stiffness [`plate_stiffness`].
    Material,
    /// A given isotropic bending stiffness D, N·m (≥ 0).
    Value(f64),
}

impl BendingStiffness {
    /// D for `material`, N·m, or `None` when off (or zero).
    pub fn resolve(&self, material: &Material) -> Option<f64> {
        let d = match self {
            Self::Off => return None,
            Self::Material => plate_stiffness(material),
            Self::Value(d) => *d,
        };
        (d != 0.0).then_some(d)
    }

    /// Parses `off`, `on` (the material's plate stiffness) or a stiffness in N·m.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "off" => Ok(Self::Off),
            "on" => Ok(Self::Material),
            _ => match s.parse::<f64>() {
                Ok(d) if d.is_finite() && d >= 0.0 => Ok(Self::Value(d)),
                _ => Err(format!(
                    "expected off, on or a bending stiffness ≥ 0 in N·m, got {s:?}"
                )),
            },
        }
    }
}

/// The isotropic plate bending stiffness √(D_warp·D_weft) of `m`, N·m (module doc).
pub fn plate_stiffness(m: &Material) -> f64 {
    let nu_yx = m.nu_warp_weft * m.e_weft_pa / m.e_warp_pa;
    let h3 = m.thickness_m.powi(3);
    (m.e_warp_pa * m.e_weft_pa).sqrt() * h3 / (12.0 * (1.0 - m.nu_warp_weft * nu_yx))
}

/// One triangle's stencil: its corners and the vertices across its interior
/// edges, with weights k_T (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Stencil {
    /// Distinct vertex indices (3 to 6).
    pub vertices: Vec<usize>,
    /// Weights k_T, √(N/m), aligned with `vertices`; they sum to zero.
    pub weights: Vec<f64>,
}

impl Stencil {
    /// Σᵢ kᵢx̄ᵢ, √(N·m) (its squared length is twice the triangle's energy, J).
    fn bend(&self, x: &[Point3<f64>]) -> Vector3<f64> {
        self.vertices
            .iter()
            .zip(&self.weights)
            .map(|(&v, &k)| x[v].coords * k)
            .sum()
    }

    fn add(&mut self, v: usize, k: f64) {
        match self.vertices.iter().position(|&u| u == v) {
            Some(i) => self.weights[i] += k,
            None => {
                self.vertices.push(v);
                self.weights.push(k);
            }
        }
    }
}

/// The bending energy of a model: one [`Stencil`] per triangle with an interior
/// edge of the reference mesh (edges with one face, or more than two, carry no
/// hinge).
#[derive(Clone, Debug, PartialEq)]
pub struct Bending {
    /// Isotropic bending stiffness D, N·m.
    pub stiffness_n_m: f64,
    /// The triangle stencils.
    pub stencils: Vec<Stencil>,
}

/// cot of the corner angle at `p` in triangle (p, q, r), and twice its area (m²).
fn corner_cot(p: &Vector3<f64>, q: &Vector3<f64>, r: &Vector3<f64>) -> (f64, f64) {
    let (a, b) = (q - p, r - p);
    let twice_area = a.cross(&b).norm();
    (a.dot(&b) / twice_area, twice_area)
}

impl Bending {
    /// The stencils of `faces` with angles and areas frozen at `reference` (m),
    /// stiffness `stiffness_n_m` (N·m, finite, ≥ 0).
    ///
    /// Errors on a non-finite or negative stiffness, an out-of-range vertex, a
    /// non-finite reference position or a reference face of (near) zero area.
    pub fn new(
        reference: &[Point3<f64>],
        faces: &[[usize; 3]],
        stiffness_n_m: f64,
    ) -> Result<Self, PhysicsError> {
        if !(stiffness_n_m.is_finite() && stiffness_n_m >= 0.0) {
            return Err(PhysicsError::BadBending(format!(
                "bending stiffness must be finite and ≥ 0 N·m, got {stiffness_n_m}"
            )));
        }
        let n = reference.len();
        // (edge low, edge high, face, corner opposite the edge in that face)
        let mut edges = Vec::with_capacity(3 * faces.len());
        for (t, f) in faces.iter().enumerate() {
            for i in 0..3 {
                let (a, b, c) = (f[i], f[(i + 1) % 3], f[(i + 2) % 3]);
                if let Some(&v) = [a, b, c].iter().find(|&&v| v >= n) {
                    return Err(PhysicsError::VertexIndex {
                        what: format!("bending reference, face {t}"),
                        index: v,
                        n,
                    });
                }
                edges.push((a.min(b), a.max(b), t, c));
            }
        }
        if let Some(v) = reference
            .iter()
            .position(|p| !p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(PhysicsError::NonFinite {
                what: format!("bending reference position of vertex {v}"),
            });
        }
        let x = |v: usize| reference[v].coords;
        let mut twice_area = Vec::with_capacity(faces.len());
        for (t, f) in faces.iter().enumerate() {
            let (a, b, c) = (x(f[0]), x(f[1]), x(f[2]));
            let twice = (b - a).cross(&(c - a)).norm();
            let scale = [(b - a), (c - b), (a - c)]
                .iter()
                .map(|e| e.norm_squared())
                .fold(0.0, f64::max);
            if twice <= 1e-12 * scale || scale == 0.0 {
                return Err(PhysicsError::BadBending(format!(
                    "bending reference: face {t} has (near) zero area (2·area = {twice:e} m²)"
                )));
            }
            twice_area.push(twice);
        }
        let mut stencils: Vec<Stencil> = faces
            .iter()
            .map(|f| Stencil {
                vertices: f.to_vec(),
                weights: vec![0.0; 3],
            })
            .collect();
        let mut interior = vec![false; faces.len()];
        edges.sort_unstable();
        for group in edges.chunk_by(|p, q| (p.0, p.1) == (q.0, q.1)) {
            let [(v0, v1, t1, v2), (_, _, t2, v3)] = group else {
                continue;
            };
            if v2 == v3 {
                continue;
            }
            let (x0, x1) = (x(*v0), x(*v1));
            let (cot_a0, _) = corner_cot(&x0, &x1, &x(*v2));
            let (cot_a1, _) = corner_cot(&x1, &x0, &x(*v2));
            let (cot_b0, _) = corner_cot(&x0, &x1, &x(*v3));
            let (cot_b1, _) = corner_cot(&x1, &x0, &x(*v3));
            let k = [
                (*v0, -(cot_a1 + cot_b1)),
                (*v1, -(cot_a0 + cot_b0)),
                (*v2, cot_a0 + cot_a1),
                (*v3, cot_b0 + cot_b1),
            ];
            for &t in [t1, t2] {
                let s = 0.5 * (2.0 * stiffness_n_m / twice_area[t]).sqrt();
                for &(v, kv) in &k {
                    stencils[t].add(v, s * kv);
                }
                interior[t] = true;
            }
        }
        let stencils = stencils
            .into_iter()
            .zip(interior)
            .filter_map(|(s, i)| i.then_some(s))
            .collect();
        Ok(Self {
            stiffness_n_m,
            stencils,
        })
    }

    /// E_b(x̄), J.
    pub fn energy(&self, x: &[Point3<f64>]) -> f64 {
        self.stencils
            .iter()
            .map(|s| 0.5 * s.bend(x).norm_squared())
            .sum()
    }

    /// E_b(x̄) (J), adding ∂E_b/∂x̄ (N) into `gradient` (one entry per vertex).
    pub fn add_gradient(&self, x: &[Point3<f64>], gradient: &mut [Vector3<f64>]) -> f64 {
        let mut energy = 0.0;
        for s in &self.stencils {
            let b = s.bend(x);
            energy += 0.5 * b.norm_squared();
            for (&v, &k) in s.vertices.iter().zip(&s.weights) {
                gradient[v] += b * k;
            }
        }
        energy
    }

    /// Entry (3i+p, 3j+q) of `stencil`'s constant element Hessian over its
    /// vertices: the block kᵢkⱼ·I₃, N/m.
    pub fn element_entry(stencil: &Stencil, r: usize, c: usize) -> f64 {
        if r % 3 == c % 3 {
            stencil.weights[r / 3] * stencil.weights[c / 3]
        } else {
            0.0
        }
    }
}
