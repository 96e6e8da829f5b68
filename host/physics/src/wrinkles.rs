//! Wrinkle prediction (paper §8.6) from the principal stretches of the membrane.
//!
//! With λ₁ ≥ λ₂ the principal stretches of a triangle (square roots of the
//! eigenvalues of FᵀF, from [`crate::Model::principal_stretches`]), a
//! fabric taut along λ₁ but with too much material across it wrinkles:
//!
//!   wrinkled ⇔ λ₁ ≥ 1 and λ₂ < 1/√λ₁,
//!
//! the tension-field bound: an area-preserving sheet stretched by λ₁ narrows to
//! 1/√λ₁ by itself, so a smaller λ₂ is compression the membrane cannot carry.

use nalgebra::Point3;
use serde::Serialize;

use super::Model;

/// Per-face wrinkle flags and the wrinkled share of the surface.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WrinkleMap {
    /// One flag per face of the model.
    pub wrinkled: Vec<bool>,
    /// Wrinkled area over total area, both on the deformed surface (dimensionless).
    pub area_fraction: f64,
}

/// Whether principal stretches (λ₁ ≥ λ₂) predict wrinkles.
pub fn is_wrinkled(stretches: [f64; 2]) -> bool {
    let [l1, l2] = stretches;
    l1 >= 1.0 && l2 < 1.0 / l1.sqrt()
}

/// The wrinkle map of `model` at deformed positions `x` (m).
pub fn predict_wrinkles(model: &Model, x: &[Point3<f64>]) -> WrinkleMap {
    let wrinkled: Vec<bool> = model
        .principal_stretches(x)
        .into_iter()
        .map(is_wrinkled)
        .collect();
    let (mut all, mut hit) = (0.0, 0.0);
    for (f, w) in model.faces.iter().zip(&wrinkled) {
        let a = 0.5 * (x[f[1]] - x[f[0]]).cross(&(x[f[2]] - x[f[0]])).norm();
        all += a;
        if *w {
            hit += a;
        }
    }
    WrinkleMap {
        wrinkled,
        area_fraction: if all > 0.0 { hit / all } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rest::rest_from_flat;
    use crate::Material;
    use nalgebra::Point3;

    #[test]
    fn criterion_matches_the_paper_on_its_boundary_cases() {
        assert!(!is_wrinkled([1.0, 1.0]), "unstrained");
        assert!(
            !is_wrinkled([0.99, 0.5]),
            "slack in every direction is not a wrinkle"
        );
        assert!(
            !is_wrinkled([1.21, 1.0 / 1.1 + 1e-9]),
            "at the natural width"
        );
        assert!(
            is_wrinkled([1.21, 1.0 / 1.1 - 1e-6]),
            "narrower than the natural width"
        );
        assert!(is_wrinkled([1.0, 0.9]), "taut and compressed across");
    }

    #[test]
    fn a_sheet_pulled_along_x_and_squeezed_along_y_is_wrinkled_all_over() {
        // Two triangles of a unit square, pulled along x by 10 % and squeezed along
        // y by 20 % (λ₂ = 0.8 < 1/√1.1 ≈ 0.953); at rest nothing is flagged.
        let rest_pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let faces = vec![[0, 1, 2], [0, 2, 3]];
        let rest = rest_from_flat(&rest_pts, &faces).unwrap();
        let m = Model::new(&rest_pts, faces, rest, &Material::cotton(), &[0, 1, 3]).unwrap();
        let mut x = rest_pts.to_vec();
        x[2] = Point3::new(1.1, 0.8, 0.0);
        x[1] = Point3::new(1.1, 0.0, 0.0);
        x[3] = Point3::new(0.0, 0.8, 0.0);
        let map = predict_wrinkles(&m, &x);
        assert_eq!(map.wrinkled, vec![true, true]);
        assert!((map.area_fraction - 1.0).abs() < 1e-12);
        let map = predict_wrinkles(&m, &rest_pts);
        assert_eq!(map.wrinkled, vec![false, false]);
        assert_eq!(map.area_fraction, 0.0);
    }
}
