//! Shape deviation (paper Eq. 4): M_d = Σ_i |x̄_i − x̂_c(x̄_i)|², m².
//!
//! x̂_c(x̄_i) is the closest point of the target surface (through the BVH), unless it is
//! farther than the target's mean edge length ℓ̄: then it is the corresponding target
//! vertex x̂_i (the paper's guard against closest points on the wrong part of the model
//! while the shapes are still far apart).
//!
//! Gradient: where the closest point is used, |x − c(x)|² is the squared distance to
//! the surface, whose gradient is 2 (x − c(x)) (the closest point moves only along the
//! surface, orthogonally to x − c); where the fallback is used, c is fixed. Both give
//! ∂M_d/∂x̄_i = 2 (x̄_i − x̂_c). M_d jumps where a vertex crosses the ℓ̄ threshold.
//!
//! **Power.** Eq. 4 sums squares, so it ranks a design by its root mean square
//! distance, while a cast is judged by its worst. The power mean of the
//! distances rᵢ = |x̄ᵢ − x̂_c| with exponent p ≥ 2, squared and times the count,
//!
//!   M_d,p = N · ((1/N) Σᵢ rᵢᵖ)^(2/p),
//!
//! is Eq. 4 at p = 2, tends to N · maxᵢ rᵢ² as p grows, and is of degree 2 in
//! the distances for every p, so the weight w_d keeps its meaning (at a
//! uniform distance M_d,p = M_d). With m = maxᵢ rᵢ and S = (1/N) Σᵢ (rᵢ/m)ᵖ
//! (evaluated so, nothing under- or overflows), M_d,p = N m² S^(2/p) and
//! ∂M_d,p/∂x̄ᵢ = 2 S^(2/p − 1) (rᵢ/m)^(p − 2) (x̄ᵢ − x̂_c).

use formwork_mesh::{Bvh, TriMesh};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

/// The target surface with its BVH and the fallback threshold.
#[derive(Clone, Debug)]
pub struct DeviationTarget {
    mesh: TriMesh,
    bvh: Bvh,
    threshold: f64,
}

impl DeviationTarget {
    /// Prepares `mesh` (the target; vertex i corresponds to x̄_i) with the fallback
    /// threshold at its mean edge length.
    pub fn new(mesh: TriMesh) -> Self {
        let bvh = Bvh::new(&mesh);
        let threshold = mesh.mean_edge_length();
        Self {
            mesh,
            bvh,
            threshold,
        }
    }

    /// The target mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The fallback threshold ℓ̄, m.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// The corresponding target point x̂_c of the deformed vertex `i` at `x`, m.
    pub fn corresponding(&self, i: usize, x: &Point3<f64>) -> Point3<f64> {
        match self.bvh.closest_point(&self.mesh, x) {
            Some(c) if c.distance <= self.threshold => c.point,
            _ => self.mesh.positions[i],
        }
    }

    /// M_d,p (m², module doc) at `x` (one point per target vertex) with
    /// exponent `power` (p ≥ 2; 2 is Eq. 4); adds ∂M_d,p/∂x̄ to `grad`.
    pub fn deviation(&self, x: &[Point3<f64>], power: f64, grad: &mut [Vector3<f64>]) -> f64 {
        let residuals: Vec<Vector3<f64>> = x
            .par_iter()
            .enumerate()
            .map(|(i, p)| p - self.corresponding(i, p))
            .collect();
        // Eq. 4 summed as it is written: the general form below equals it at
        // p = 2 only up to rounding, and the default designs stay the paper's.
        if power == 2.0 {
            let mut total = 0.0;
            for (g, r) in grad.iter_mut().zip(&residuals) {
                total += r.norm_squared();
                *g += r * 2.0;
            }
            return total;
        }
        let m = residuals.iter().map(|r| r.norm()).fold(0.0, f64::max);
        if m == 0.0 {
            return 0.0;
        }
        let n = residuals.len() as f64;
        let s = residuals
            .iter()
            .map(|r| (r.norm() / m).powf(power))
            .sum::<f64>()
            / n;
        let scale = 2.0 * s.powf(2.0 / power - 1.0);
        for (g, r) in grad.iter_mut().zip(&residuals) {
            *g += r * (scale * (r.norm() / m).powf(power - 2.0));
        }
        n * m * m * s.powf(2.0 / power)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::fd::check_gradient;
    use formwork_mesh::primitives;

    #[test]
    fn deviation_uses_the_surface_near_and_the_vertex_far() {
        let target = DeviationTarget::new(primitives::icosphere(1.0, 2));
        let l = target.threshold();
        // Pushed out radially by ¼ ℓ̄: the closest point is on the sphere's facets.
        let near: Vec<Point3<f64>> = target
            .mesh()
            .positions
            .iter()
            .map(|p| p * (1.0 + 0.25 * l))
            .collect();
        let mut g = vec![Vector3::zeros(); near.len()];
        let v = target.deviation(&near, 2.0, &mut g);
        let n = near.len() as f64;
        assert!((v - n * (0.25 * l).powi(2)).abs() < 1e-9 * v, "M_d = {v}");
        // Shifted by 3 ℓ̄ sideways: the closest point is farther than ℓ̄ for many
        // vertices, whose residual is then the shift itself.
        let shift = Vector3::new(3.0 * l, 0.0, 0.0);
        let far: Vec<Point3<f64>> = target.mesh().positions.iter().map(|p| p + shift).collect();
        for (i, p) in far.iter().enumerate() {
            let c = target.corresponding(i, p);
            let to_surface = target.bvh.closest_point(target.mesh(), p).unwrap().distance;
            if to_surface > l {
                assert_eq!(c, target.mesh().positions[i]);
            } else {
                assert!((p - c).norm() <= l);
            }
        }
    }

    #[test]
    fn the_power_mean_is_eq_4_at_p_2_and_at_a_uniform_distance_and_tends_to_the_max() {
        let target = DeviationTarget::new(primitives::icosphere(1.0, 2));
        let l = target.threshold();
        // Pushed out radially by ¼ ℓ̄, one vertex by ½ ℓ̄ (all within ℓ̄: the
        // closest point is on the facets below each).
        let radial = |k: f64| -> Vec<Point3<f64>> {
            target
                .mesh()
                .positions
                .iter()
                .enumerate()
                .map(|(i, p)| p * (1.0 + if i == 7 { 2.0 * k } else { k } * l))
                .collect()
        };
        let value = |x: &[Point3<f64>], p: f64| {
            let mut g = vec![Vector3::zeros(); x.len()];
            target.deviation(x, p, &mut g)
        };
        let uniform: Vec<Point3<f64>> = target
            .mesh()
            .positions
            .iter()
            .map(|p| p * (1.0 + 0.25 * l))
            .collect();
        let m2 = value(&uniform, 2.0);
        for p in [3.0, 8.0, 40.0] {
            let mp = value(&uniform, p);
            assert!((mp - m2).abs() <= 1e-9 * m2, "p = {p}: {mp} against {m2}");
        }
        let x = radial(0.25);
        let n = x.len() as f64;
        let (m2, m8, m400) = (value(&x, 2.0), value(&x, 8.0), value(&x, 400.0));
        let max_sq = (0.5 * l).powi(2);
        assert!(m2 < m8 && m8 < m400, "{m2} {m8} {m400}");
        assert!(m400 <= n * max_sq * (1.0 + 1e-9), "{m400} above N·max²");
        // At least the one farthest vertex's share: S ≥ 1/N.
        let floor = n * max_sq * n.powf(-2.0 / 400.0);
        assert!(m400 >= floor * (1.0 - 1e-9), "{m400} below {floor}");
        // Degree 2 in the distances: twice the push, four times the value.
        let m8_twice = value(&radial(0.5), 8.0);
        assert!((m8_twice / m8 - 4.0).abs() < 1e-3, "{}", m8_twice / m8);
    }

    #[test]
    fn deviation_gradient_matches_central_differences() {
        let target = DeviationTarget::new(primitives::icosphere(0.5, 2));
        let l = target.threshold();
        // Half the vertices within ℓ̄ of the surface, half far beyond it (fallback);
        // none near the threshold, where M_d jumps.
        let x: Vec<Point3<f64>> = target
            .mesh()
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let t = i as f64;
                let wobble =
                    Vector3::new((1.3 * t).sin(), (0.7 * t).cos(), (2.1 * t).sin()) * (0.2 * l);
                if i % 2 == 0 {
                    p + wobble
                } else {
                    p * 1.6 + wobble
                }
            })
            .collect();
        check_gradient(&x, |x, g| target.deviation(x, 2.0, g), 1e-6);
        check_gradient(&x, |x, g| target.deviation(x, 8.0, g), 1e-6);
    }
}
