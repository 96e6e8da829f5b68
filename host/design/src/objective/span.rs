//! Local-span similarity (paper Eq. 8): M_e = Σ_i Σ_{j ∈ N(i)} (|x̄_i − x̄_j| − |x̂_i − x̂_j|)²,
//! m², the squared change of every edge length between the target x̂ and the deformed
//! shape x̄. The double sum visits each edge from both ends, so M_e = 2 Σ_edges (ℓ − ℓ̂)².

use nalgebra::{Point3, Vector3};

/// M_e (m²) over `edges` with target lengths `rest` (m); adds ∂M_e/∂x̄ to `grad`:
/// per edge 4 (ℓ − ℓ̂) (x̄_i − x̄_j)/ℓ on x̄_i and the opposite on x̄_j (nothing for a
/// collapsed edge, whose direction is undefined).
pub fn span(
    x: &[Point3<f64>],
    edges: &[[usize; 2]],
    rest: &[f64],
    grad: &mut [Vector3<f64>],
) -> f64 {
    let mut total = 0.0;
    for (&[i, j], &l0) in edges.iter().zip(rest) {
        let e = x[i] - x[j];
        let l = e.norm();
        let r = l - l0;
        total += 2.0 * r * r;
        if l > 0.0 {
            let g = e * (4.0 * r / l);
            grad[i] += g;
            grad[j] -= g;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::fd::check_gradient;
    use formwork_mesh::primitives;

    #[test]
    fn span_is_zero_on_target_and_matches_differences() {
        let m = primitives::icosphere(0.4, 1);
        let edges = m.edges();
        let rest: Vec<f64> = edges
            .iter()
            .map(|&[i, j]| (m.positions[i] - m.positions[j]).norm())
            .collect();
        let mut g = vec![Vector3::zeros(); m.positions.len()];
        assert!(span(&m.positions, &edges, &rest, &mut g).abs() < 1e-28);
        let x: Vec<Point3<f64>> = m
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| p * (1.0 + 0.05 * ((i * 7) % 5) as f64) + Vector3::new(0.01, 0.0, -0.02))
            .collect();
        check_gradient(&x, |x, g| span(x, &edges, &rest, g), 1e-7);
    }
}
