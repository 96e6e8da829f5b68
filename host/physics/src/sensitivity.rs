//! Mixed derivatives of the equilibrium residual g = ∂Π/∂x̄ with respect to the
//! design variables, for the adjoint method (docs/architecture.md §4): with H·λ = ∂O/∂x̄,
//! dO/dθ = ∂O/∂θ − λᵀ·∂g/∂θ.
//!
//! * ∂g/∂X — X the rest corners of every triangle (6 per triangle, m): only the
//!   membrane depends on them. With P = [∂W/∂x̄₂, ∂W/∂x̄₃] = V·F·S̃·Bᵀ (B = Dm⁻¹,
//!   V = h·A, S̃ = σ(E) the law's stress as a 2×2 matrix, D = ∂σ/∂ε its tangent:
//!   C for StVK, the relaxed tangent for the tension field) and
//!   ∂W/∂x̄₁ = −(∂W/∂x̄₂ + ∂W/∂x̄₃), a rest perturbation dDm gives
//!   dB = −B·dDm·B, dF = −F·dDm·B, dV = V·tr(B·dDm), dE = sym(Fᵀ dF), and
//!   dP = dV·F S̃ Bᵀ + V·dF S̃ Bᵀ + V·F (D:dE) Bᵀ + V·F S̃ dBᵀ.
//! * ∂g/∂d and ∂g/∂h₀ — the hydrostatic up vector (as a free 3-vector; the
//!   caller chains its own parametrization) and the fill level, from
//!   differentiating the gradient in [`super::hydrostatic`] (the wet integral Q̃
//!   of the depths φⱼ = h₀ − x̄ⱼ·d) with ∂φⱼ/∂d = −x̄ⱼ, ∂φⱼ/∂h₀ = 1.
//! * ∂g/∂ρ — the liquid density: the fill's gradient is c·(…) with c = ρg/24
//!   and nothing else depends on ρ, so ∂g/∂ρ = g_fill/ρ (the fill's own share
//!   of g, not the membrane's or the supports').
//! * ∂g/∂ℓ — string and cable rest lengths, κ = EA/ℓ included (in
//!   [`super::supports`]).
//! * ∂g/∂δ — a plane moved by δ along its normal n (origin o + δn): the
//!   penetration of a touching vertex is depth = δ − (x̄ − o)·n, its force
//!   −κ·depth·n, so ∂gᵥ/∂δ = −κn where depth > 0 and 0 elsewhere (the same
//!   one-sided switch as the energy).

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Point3, SMatrix, Vector2, Vector3};

use super::hydrostatic::{wet_integral, Hydrostatic};
use super::membrane::{MembraneElement, Vec9};
use super::model::{Load, Model};
use super::tension_field::Law;
use super::PhysicsError;

/// ∂g/∂X of one triangle: rows the 9 force components (x̄₁, x̄₂, x̄₃), columns
/// the 6 rest coordinates (X₁, X₂, X₃), N/m.
pub type Mat9x6 = SMatrix<f64, 9, 6>;
/// ∂g/∂d of one triangle: 9 force components × the 3 components of d, N.
pub type Mat9x3 = SMatrix<f64, 9, 3>;

fn voigt_to_matrix(v: &Vector3<f64>) -> Matrix2<f64> {
    Matrix2::new(v.x, v.z, v.z, v.y)
}

fn strain_voigt(e: &Matrix2<f64>) -> Vector3<f64> {
    Vector3::new(e[(0, 0)], e[(1, 1)], 2.0 * e[(0, 1)])
}

/// ∂g/∂X of one membrane triangle with rest corners `rest` (m), law `law`,
/// thickness `h` (m), at deformed corners `x` (m).
pub fn membrane_rest_derivative(
    x: &[Vector3<f64>; 3],
    rest: &[Vector2<f64>; 3],
    law: &Law,
    h: f64,
) -> Mat9x6 {
    let dm = Matrix2::from_columns(&[rest[1] - rest[0], rest[2] - rest[0]]);
    let b = dm.try_inverse().unwrap_or_else(Matrix2::zeros);
    let vol = 0.5 * dm.determinant() * h;
    let ds = Matrix3x2::from_columns(&[x[1] - x[0], x[2] - x[0]]);
    let f = ds * b;
    let e = (f.transpose() * f - Matrix2::identity()) * 0.5;
    let density = law.density(&strain_voigt(&e));
    let s = voigt_to_matrix(&density.stress);
    let mut out = Mat9x6::zeros();
    for corner in 0..3 {
        for axis in 0..2 {
            let mut ddm = Matrix2::zeros();
            match corner {
                0 => {
                    ddm[(axis, 0)] = -1.0;
                    ddm[(axis, 1)] = -1.0;
                }
                k => ddm[(axis, k - 1)] = 1.0,
            }
            let db = -b * ddm * b;
            let df = -f * ddm * b;
            let dvol = vol * (b * ddm).trace();
            let fd = f.transpose() * df;
            let de = (fd + fd.transpose()) * 0.5;
            let ds_ = voigt_to_matrix(&(density.tangent * strain_voigt(&de)));
            let dp = f * s * b.transpose() * dvol
                + df * s * b.transpose() * vol
                + f * ds_ * b.transpose() * vol
                + f * s * db.transpose() * vol;
            let col = 2 * corner + axis;
            let (p2, p3) = (dp.column(0).into_owned(), dp.column(1).into_owned());
            out.fixed_view_mut::<3, 1>(0, col).copy_from(&(-p2 - p3));
            out.fixed_view_mut::<3, 1>(3, col).copy_from(&p2);
            out.fixed_view_mut::<3, 1>(6, col).copy_from(&p3);
        }
    }
    out
}

impl Hydrostatic {
    /// ∂g/∂d (N, per unit change of each component of d, h₀ fixed) and ∂g/∂h₀
    /// (N/m) of one triangle at load factor `load`.
    pub fn direction_derivatives(&self, x: &[Vector3<f64>; 3], load: f64) -> (Mat9x3, Vec9) {
        let d = self.up;
        let c = self.coefficient(load);
        let (q, dq, ddq) = wet_integral(x.map(|xi| self.fill_level - xi.dot(&d)));
        let area = (x[1] - x[0]).cross(&(x[2] - x[0]));
        let da = d.dot(&area);
        // ∂φⱼ/∂d = −x̄ⱼ, ∂φⱼ/∂h₀ = 1, so ∂Q̃/∂d = −Σⱼ Q̃ⱼ x̄ⱼ and ∂Q̃/∂h₀ = Σⱼ Q̃ⱼ.
        let dq_d: Vector3<f64> = (0..3).map(|j| -x[j] * dq[j]).sum();
        let dq_h: f64 = dq.sum();
        let mut gd = Mat9x3::zeros();
        let mut gh = Vec9::zeros();
        for i in 0..3 {
            let e = x[(i + 1) % 3] - x[(i + 2) % 3];
            let ai = e.cross(&d);
            let qi = -d * dq[i];
            // ∂Q̃ᵢ/∂d = −Σⱼ Q̃ᵢⱼ x̄ⱼ, ∂Q̃ᵢ/∂h₀ = Σⱼ Q̃ᵢⱼ.
            let dqi_dd: Vector3<f64> = (0..3).map(|j| -x[j] * ddq[(i, j)]).sum();
            let dqi_dh: f64 = (0..3).map(|j| ddq[(i, j)]).sum();
            // ∂qᵢ/∂d = −(Q̃ᵢ·I + d ⊗ ∂Q̃ᵢ/∂d).
            let dqi_d = -(Matrix3::identity() * dq[i] + d * dqi_dd.transpose());
            let dqi_h = -d * dqi_dh;
            let blk =
                ai * dq_d.transpose() + e.cross_matrix() * q + qi * area.transpose() + dqi_d * da;
            gd.fixed_view_mut::<3, 3>(3 * i, 0).copy_from(&(blk * c));
            gh.fixed_rows_mut::<3>(3 * i)
                .copy_from(&((ai * dq_h + dqi_h * da) * c));
        }
        (gd, gh)
    }

    /// ∂g/∂ρ of one triangle at load factor `load`: its fill gradient over ρ,
    /// N·m³/kg.
    pub fn density_derivative(&self, x: &[Vector3<f64>; 3], load: f64) -> Vec9 {
        let (_, grad, _) = self.energy_gradient_hessian(x, load);
        grad / self.density
    }
}

/// Corner positions of a face as vectors.
pub fn face_corners(x: &[Point3<f64>], f: &[usize; 3]) -> [Vector3<f64>; 3] {
    f.map(|v| x[v].coords)
}

impl Model {
    /// Replaces the rest corners (m, panel frames) and rebuilds the membrane
    /// elements; errors (model unchanged) on a degenerate or wrong-length set.
    pub fn set_rest(&mut self, rest: Vec<[Vector2<f64>; 3]>) -> Result<(), PhysicsError> {
        if rest.len() != self.faces.len() {
            return Err(PhysicsError::RestCount {
                faces: self.faces.len(),
                rest: rest.len(),
            });
        }
        let law = self.law_for(self.membrane_model);
        let h = self.material.thickness_m;
        let membrane = rest
            .iter()
            .enumerate()
            .map(|(t, r)| MembraneElement::new(t, *r, law, h))
            .collect::<Result<Vec<_>, _>>()?;
        self.membrane = membrane;
        self.rest = rest;
        Ok(())
    }

    /// ∂g/∂X per triangle at `x` (see [`membrane_rest_derivative`]), N/m.
    pub fn rest_derivative(&self, x: &[Point3<f64>]) -> Vec<Mat9x6> {
        let law = self.law_for(self.membrane_model);
        let h = self.material.thickness_m;
        self.faces
            .iter()
            .zip(&self.rest)
            .map(|(f, r)| membrane_rest_derivative(&face_corners(x, f), r, &law, h))
            .collect()
    }

    /// λᵀ·∂g/∂X per triangle (6 numbers: X₁, X₂, X₃), for a per-vertex λ
    /// (H·λ = ∂O/∂x̄, so O's unit per newton); the adjoint's dO/dX = ∂O/∂X − this.
    pub fn rest_vjp(&self, x: &[Point3<f64>], lambda: &[Vector3<f64>]) -> Vec<[f64; 6]> {
        let law = self.law_for(self.membrane_model);
        let h = self.material.thickness_m;
        self.faces
            .iter()
            .zip(&self.rest)
            .map(|(f, r)| {
                let m = membrane_rest_derivative(&face_corners(x, f), r, &law, h);
                let mut l = Vec9::zeros();
                for (i, &v) in f.iter().enumerate() {
                    l.fixed_rows_mut::<3>(3 * i).copy_from(&lambda[v]);
                }
                let out = m.transpose() * l;
                std::array::from_fn(|k| out[k])
            })
            .collect()
    }

    /// Per vertex, ∂g/∂d (N, columns = components of d, h₀ fixed) and ∂g/∂h₀
    /// (N/m) of the hydrostatic load at load factor `load`; `None` without one.
    #[allow(clippy::type_complexity)]
    pub fn hydrostatic_derivatives(
        &self,
        x: &[Point3<f64>],
        load: f64,
    ) -> Option<(Vec<Matrix3<f64>>, Vec<Vector3<f64>>)> {
        let Load::Hydrostatic(hy) = &self.load else {
            return None;
        };
        let mut gd = vec![Matrix3::zeros(); self.n_vertices];
        let mut gh = vec![Vector3::zeros(); self.n_vertices];
        for f in &self.faces {
            let (d, h) = hy.direction_derivatives(&face_corners(x, f), load);
            for (i, &v) in f.iter().enumerate() {
                gd[v] += d.fixed_view::<3, 3>(3 * i, 0);
                gh[v] += h.fixed_rows::<3>(3 * i);
            }
        }
        Some((gd, gh))
    }

    /// Per vertex, ∂g/∂ρ of the hydrostatic load at load factor `load`,
    /// N·m³/kg (see [`Hydrostatic::density_derivative`]); `None` without one.
    pub fn hydrostatic_density_derivative(
        &self,
        x: &[Point3<f64>],
        load: f64,
    ) -> Option<Vec<Vector3<f64>>> {
        let Load::Hydrostatic(hy) = &self.load else {
            return None;
        };
        let mut g = vec![Vector3::zeros(); self.n_vertices];
        for f in &self.faces {
            let d = hy.density_derivative(&face_corners(x, f), load);
            for (i, &v) in f.iter().enumerate() {
                g[v] += d.fixed_rows::<3>(3 * i);
            }
        }
        Some(g)
    }

    /// ∂g/∂ρ·Δρ + ∂g/∂h₀·Δh₀ per vertex (N) at `x` for the change of the fill
    /// from `from` to `to` (density and fill level; the same up vector).
    pub fn fill_change(
        &self,
        x: &[Point3<f64>],
        from: &Hydrostatic,
        to: &Hydrostatic,
    ) -> Vec<Vector3<f64>> {
        let mut dg = vec![Vector3::zeros(); self.n_vertices];
        let (d_rho, d_h) = (to.density - from.density, to.fill_level - from.fill_level);
        if d_rho != 0.0 {
            let g_rho = self.hydrostatic_density_derivative(x, 1.0);
            for (g, r) in dg.iter_mut().zip(g_rho.unwrap_or_default()) {
                *g += r * d_rho;
            }
        }
        if d_h != 0.0 {
            if let Some((_, gh)) = self.hydrostatic_derivatives(x, 1.0) {
                for (g, h) in dg.iter_mut().zip(gh) {
                    *g += h * d_h;
                }
            }
        }
        dg
    }

    /// ∂g/∂ℓ of string `j` as (vertex, N/m) pairs.
    pub fn string_rest_length_derivative(
        &self,
        j: usize,
        x: &[Point3<f64>],
    ) -> Vec<(usize, Vector3<f64>)> {
        let s = &self.strings[j];
        let (_, dg) = s.evaluate(x);
        s.attachment
            .iter()
            .enumerate()
            .map(|(a, &(v, _))| (v, dg.fixed_rows::<3>(3 * a).into_owned()))
            .collect()
    }

    /// ∂g/∂L⁰ of cable `k` as (vertex, N/m) pairs.
    pub fn cable_rest_length_derivative(
        &self,
        k: usize,
        x: &[Point3<f64>],
    ) -> Vec<(usize, Vector3<f64>)> {
        let c = &self.cables[k];
        let (_, dg) = c.evaluate(x);
        c.vertices
            .iter()
            .enumerate()
            .map(|(a, &v)| (v, dg.fixed_rows::<3>(3 * a).into_owned()))
            .collect()
    }

    /// ∂g/∂δ of plane `k` for a shift δ (m) of its origin along its normal, as
    /// (vertex, N/m) pairs over the touching vertices in contact at `x`.
    pub fn plane_offset_derivative(
        &self,
        k: usize,
        x: &[Point3<f64>],
    ) -> Vec<(usize, Vector3<f64>)> {
        let p = &self.planes[k];
        x.iter()
            .enumerate()
            .filter(|(v, xv)| p.touches(*v) && (xv.coords - p.origin).dot(&p.normal) < 0.0)
            .map(|(v, _)| (v, -p.normal * p.stiffness_n_per_m))
            .collect()
    }
}
