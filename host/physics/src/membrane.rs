//! Orthotropic St. Venant–Kirchhoff membrane on constant-strain triangles.
//!
//! Per triangle with rest corners X₁, X₂, X₃ in its panel (m, x = warp) and
//! deformed corners x̄₁, x̄₂, x̄₃ (m):
//!
//! * Dm = [X₂−X₁, X₃−X₁], F = [x̄₂−x̄₁, x̄₃−x̄₁]·Dm⁻¹ = Σᵢ x̄ᵢ gᵢᵀ, where gᵢ are the
//!   corner shape gradients (g₂, g₃ the rows of Dm⁻¹, g₁ = −g₂−g₃), 1/m;
//! * E = ½(FᵀF − I), ε = [E₁₁, E₂₂, 2E₁₂];
//! * W = h·A·½ εᵀ C ε (J), with A the rest area and C the plane-stress stiffness;
//! * S = ∂W/∂E (second Piola–Kirchhoff force resultant times area, N·m);
//! * ∂W/∂x̄ᵢ = F S gᵢ;
//! * ∂²W/∂x̄ᵢ∂x̄ⱼ = h·A·BᵢᵀCBⱼ + (gᵢᵀ S gⱼ)·I₃, with Bⱼ the 3×3 strain derivative
//!   rows [gⱼ₁f₁ᵀ; gⱼ₂f₂ᵀ; gⱼ₂f₁ᵀ + gⱼ₁f₂ᵀ] and f₁, f₂ the columns of F.
//!
//! The membrane follows a [`Law`]: σ = ∂ψ/∂ε and its tangent D = ∂σ/∂ε take
//! the place of Cε and C above (S = h·A·σ as a 2×2 matrix, the material term
//! h·A·BᵢᵀDBⱼ).
//!
//! * St. Venant–Kirchhoff (D = C): the first Hessian term is positive
//!   semi-definite; the second (geometric) one is indefinite exactly when a
//!   principal stress is compressive. The projected Hessian used for Newton
//!   steps replaces S by its positive part S₊ in the geometric term — a
//!   membrane carries no compression, so that is the stiffness it really has,
//!   and the result is positive semi-definite by construction without a 9×9
//!   eigen-decomposition.
//! * Tension field ([`super::tension_field`]): D ⪰ 0 and S ⪰ 0 in every
//!   regime, so the exact Hessian is already positive semi-definite and the
//!   projected one is the exact one.

use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};

use super::tension_field::{Law, MembraneModel, Regime};
use super::PhysicsError;

/// 9×9 element matrix over (x̄₁, x̄₂, x̄₃).
pub type Mat9 = SMatrix<f64, 9, 9>;
/// 9-vector over (x̄₁, x̄₂, x̄₃).
pub type Vec9 = SVector<f64, 9>;

/// The rest data of one membrane triangle.
#[derive(Clone, Debug)]
pub struct MembraneElement {
    /// Corner shape gradients gᵢ, 1/m.
    pub grads: [Vector2<f64>; 3],
    /// h·A: thickness times rest area, m³.
    pub volume: f64,
    /// Constitutive law (model, stiffness and compliance).
    pub law: Law,
}

/// Strain state of one triangle at a deformed configuration.
struct Kinematics {
    f1: Vector3<f64>,
    f2: Vector3<f64>,
    eps: Vector3<f64>,
}

impl MembraneElement {
    /// Precomputes an element from its rest corners (m, panel frame), its law
    /// and thickness (m). Errors on a degenerate or clockwise rest triangle.
    pub fn new(
        triangle: usize,
        rest: [Vector2<f64>; 3],
        law: Law,
        thickness_m: f64,
    ) -> Result<Self, PhysicsError> {
        let dm = Matrix2::from_columns(&[rest[1] - rest[0], rest[2] - rest[0]]);
        let det = dm.determinant();
        let scale = (rest[1] - rest[0]).norm_squared() + (rest[2] - rest[0]).norm_squared();
        if !(det.is_finite() && det > 1e-12 * scale) {
            return Err(PhysicsError::DegenerateRest {
                triangle,
                twice_area: det,
            });
        }
        let inv = dm.try_inverse().ok_or(PhysicsError::DegenerateRest {
            triangle,
            twice_area: det,
        })?;
        let g2 = Vector2::new(inv[(0, 0)], inv[(0, 1)]);
        let g3 = Vector2::new(inv[(1, 0)], inv[(1, 1)]);
        Ok(Self {
            grads: [-g2 - g3, g2, g3],
            volume: 0.5 * det * thickness_m,
            law,
        })
    }

    fn kinematics(&self, x: &[Vector3<f64>; 3]) -> Kinematics {
        let mut f1 = Vector3::zeros();
        let mut f2 = Vector3::zeros();
        for (xi, g) in x.iter().zip(&self.grads) {
            f1 += xi * g.x;
            f2 += xi * g.y;
        }
        let eps = Vector3::new(
            0.5 * (f1.dot(&f1) - 1.0),
            0.5 * (f2.dot(&f2) - 1.0),
            f1.dot(&f2),
        );
        Kinematics { f1, f2, eps }
    }

    /// Elastic energy W, J.
    pub fn energy(&self, x: &[Vector3<f64>; 3]) -> f64 {
        self.energy_and_angle(x).0
    }

    /// Elastic energy W (J) and the tension angle of a wrinkled triangle (rad,
    /// [`Law::energy_and_angle`]), for [`MembraneElement::energy_gradient_hessian_at`]
    /// at the same corners.
    pub fn energy_and_angle(&self, x: &[Vector3<f64>; 3]) -> (f64, Option<f64>) {
        let k = self.kinematics(x);
        let (w, angle) = self.law.energy_and_angle(&k.eps);
        (self.volume * w, angle)
    }

    /// Energy (J), gradient (N) and Hessian (N/m); `projected` selects the
    /// positive semi-definite Newton Hessian (see the module doc).
    pub fn energy_gradient_hessian(
        &self,
        x: &[Vector3<f64>; 3],
        projected: bool,
    ) -> (f64, Vec9, Mat9) {
        let (energy, grad, mut hess, compressive) = self.energy_gradient_hessian_split(x);
        if let (true, Some(g)) = (projected, compressive) {
            subtract_geometric(&mut hess, &g);
        }
        (energy, grad, hess)
    }

    /// Energy (J), gradient (N), the exact Hessian (N/m) and, where the
    /// projected Hessian differs from it (StVK under compression), the
    /// compressive part of the geometric stiffness G₋ᵢⱼ = gᵢᵀ S₋ gⱼ (N/m, S₋ =
    /// S − S₊ the negative part of the stress resultant): the projected
    /// Hessian is the exact one minus G₋ ⊗ I₃ (see [`subtract_geometric`]).
    pub fn energy_gradient_hessian_split(
        &self,
        x: &[Vector3<f64>; 3],
    ) -> (f64, Vec9, Mat9, Option<Matrix3<f64>>) {
        self.energy_gradient_hessian_at(x, None)
    }

    /// [`MembraneElement::energy_gradient_hessian_split`] with the tension
    /// angle [`MembraneElement::energy_and_angle`] found at these very corners,
    /// if known (the same result without a second angle search).
    pub fn energy_gradient_hessian_at(
        &self,
        x: &[Vector3<f64>; 3],
        angle: Option<f64>,
    ) -> (f64, Vec9, Mat9, Option<Matrix3<f64>>) {
        let k = self.kinematics(x);
        let density = self.law.density_at(&k.eps, angle);
        let sig = density.stress * self.volume;
        let energy = density.energy * self.volume;
        let s = Matrix2::new(sig.x, sig.z, sig.z, sig.y);
        let mut b = [Matrix3::zeros(); 3];
        let mut grad = Vec9::zeros();
        for (i, g) in self.grads.iter().enumerate() {
            let sg = s * g;
            let fi = k.f1 * sg.x + k.f2 * sg.y;
            grad.fixed_rows_mut::<3>(3 * i).copy_from(&fi);
            b[i] = Matrix3::from_rows(&[
                (k.f1 * g.x).transpose(),
                (k.f2 * g.y).transpose(),
                (k.f1 * g.y + k.f2 * g.x).transpose(),
            ]);
        }
        let cv = density.tangent * self.volume;
        let mut hess = Mat9::zeros();
        for i in 0..3 {
            let cbi = cv * b[i];
            for (j, bj) in b.iter().enumerate().skip(i) {
                let geo = self.grads[i].dot(&(s * self.grads[j]));
                let blk = bj.transpose() * cbi + Matrix3::identity() * geo;
                hess.fixed_view_mut::<3, 3>(3 * j, 3 * i).copy_from(&blk);
                if i != j {
                    hess.fixed_view_mut::<3, 3>(3 * i, 3 * j)
                        .copy_from(&blk.transpose());
                }
            }
        }
        let compressive = if self.law.model == MembraneModel::StVK {
            let s_neg = s - positive_part(&s);
            (s_neg != Matrix2::zeros())
                .then(|| Matrix3::from_fn(|i, j| self.grads[i].dot(&(s_neg * self.grads[j]))))
        } else {
            None
        };
        (energy, grad, hess, compressive)
    }

    /// The tension-field regime at `x` (under StVK: where it is compressed).
    pub fn regime(&self, x: &[Vector3<f64>; 3]) -> Regime {
        self.law.regime(&self.kinematics(x).eps)
    }

    /// The larger principal membrane tension, N/m (force per unit deformed
    /// length): h times the larger eigenvalue of the Cauchy stress
    /// σ = F S Fᵀ / J, J = |f₁ × f₂| the area stretch and S the law's second
    /// Piola–Kirchhoff stress. The nonzero eigenvalues of F S Fᵀ are those of
    /// the 2×2 product S·FᵀF, so λ = t/2 + √(t²/4 − det) with t its trace and
    /// det = det S · det FᵀF; h = volume / rest area, the rest area
    /// 1 / (2 |det Dm⁻¹|) from the shape gradients.
    pub fn principal_tension(&self, x: &[Vector3<f64>; 3]) -> f64 {
        let k = self.kinematics(x);
        let sig = self.law.density(&k.eps).stress;
        let s = Matrix2::new(sig.x, sig.z, sig.z, sig.y);
        let (a, d, b) = (k.f1.dot(&k.f1), k.f2.dot(&k.f2), k.f1.dot(&k.f2));
        let c = Matrix2::new(a, b, b, d);
        let sc = s * c;
        let (t, det) = (sc.trace(), sc.determinant());
        let lambda = 0.5 * t + (0.25 * t * t - det).max(0.0).sqrt();
        let j = k.f1.cross(&k.f2).norm();
        let (g2, g3) = (self.grads[1], self.grads[2]);
        let h = self.volume * 2.0 * (g2.x * g3.y - g2.y * g3.x).abs();
        if j > 0.0 {
            h * lambda / j
        } else {
            0.0
        }
    }

    /// Principal stretches λ₁ ≥ λ₂ (dimensionless): square roots of the
    /// eigenvalues of the right Cauchy–Green tensor FᵀF. Paper §8.6 predicts
    /// wrinkles where λ₁ ≥ 1 and λ₂ < 1/√λ₁.
    pub fn principal_stretches(&self, x: &[Vector3<f64>; 3]) -> [f64; 2] {
        let k = self.kinematics(x);
        let (a, d, b) = (k.f1.dot(&k.f1), k.f2.dot(&k.f2), k.f1.dot(&k.f2));
        let mean = 0.5 * (a + d);
        let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
        [(mean + r).max(0.0).sqrt(), (mean - r).max(0.0).sqrt()]
    }
}

/// H − G ⊗ I₃ for a 9×9 element matrix over three corners and a 3×3 corner
/// coupling G (the projected Hessian from the exact one and G₋).
pub fn subtract_geometric(h: &mut Mat9, g: &Matrix3<f64>) {
    for i in 0..3 {
        for j in 0..3 {
            for d in 0..3 {
                h[(3 * i + d, 3 * j + d)] -= g[(i, j)];
            }
        }
    }
}

/// The positive semi-definite part of a symmetric 2×2 matrix (negative
/// eigenvalues set to zero).
fn positive_part(s: &Matrix2<f64>) -> Matrix2<f64> {
    let (a, d, b) = (s[(0, 0)], s[(1, 1)], s[(0, 1)]);
    let mean = 0.5 * (a + d);
    let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (l1, l2) = (mean + r, mean - r);
    if l2 >= 0.0 {
        return *s;
    }
    if l1 <= 0.0 {
        return Matrix2::zeros();
    }
    // Eigenvector of l1: (b, l1 − a) or (l1 − d, b), whichever is better conditioned.
    let v = if (l1 - a).abs() + b.abs() > (l1 - d).abs() + b.abs() {
        Vector2::new(b, l1 - a)
    } else {
        Vector2::new(l1 - d, b)
    };
    let n = v.norm_squared();
    if n == 0.0 {
        return Matrix2::new(a.max(0.0), 0.0, 0.0, d.max(0.0));
    }
    v * v.transpose() * (l1 / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_part_drops_only_the_negative_eigenvalue() {
        let s = Matrix2::new(1.0, 2.0, 2.0, -1.0);
        let p = positive_part(&s);
        let e = p.symmetric_eigenvalues();
        let l = 5f64.sqrt();
        assert!((e.max() - l).abs() < 1e-12 && e.min().abs() < 1e-12);
        assert_eq!(
            positive_part(&Matrix2::new(-1.0, 0.0, 0.0, -2.0)),
            Matrix2::zeros()
        );
        assert_eq!(
            positive_part(&Matrix2::new(2.0, 0.0, 0.0, -2.0)),
            Matrix2::new(2.0, 0.0, 0.0, 0.0)
        );
    }

    /// Principal tension against the closed forms of an isotropic StVK sheet
    /// (E, ν, thickness h) on a rest right triangle turned in space:
    /// equibiaxial stretch λ gives σ = S = E e / (1 − ν), e = (λ² − 1)/2;
    /// uniaxial stretch λ (no lateral strain) σ₁₁ = λ C₁₁ e with
    /// C₁₁ = E / (1 − ν²).
    #[test]
    fn principal_tension_matches_stvk_closed_forms() {
        let (e_mod, nu, h) = (2.0e8, 0.3, 4.0e-4);
        let c11 = e_mod / (1.0 - nu * nu);
        let c = Matrix3::new(
            c11,
            nu * c11,
            0.0,
            nu * c11,
            c11,
            0.0,
            0.0,
            0.0,
            0.5 * (1.0 - nu) * c11,
        );
        let law = Law::new(MembraneModel::StVK, c);
        let rest = [
            Vector2::new(0.0, 0.0),
            Vector2::new(0.03, 0.0),
            Vector2::new(0.0, 0.02),
        ];
        let el = MembraneElement::new(0, rest, law, h).unwrap();
        let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let place = |sx: f64, sy: f64| {
            rest.map(|r| rot * Vector3::new(sx * r.x, sy * r.y, 0.0) + Vector3::new(1.0, 2.0, 3.0))
        };
        let lam: f64 = 1.02;
        let e = 0.5 * (lam * lam - 1.0);
        let equi = el.principal_tension(&place(lam, lam));
        let want = h * e_mod * e / (1.0 - nu);
        assert!((equi - want).abs() < 1e-9 * want, "{equi} vs {want}");
        let uni = el.principal_tension(&place(lam, 1.0));
        let want = h * lam * c11 * e;
        assert!((uni - want).abs() < 1e-9 * want, "{uni} vs {want}");
    }
}
