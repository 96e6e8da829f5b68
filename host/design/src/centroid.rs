//! Volume and centre of mass of the solid a closed triangle surface encloses, with
//! the derivatives the suspension-stability objective needs.
//!
//! The filled container's mass is the plaster, uniform in density, so its centre of
//! mass is the solid's centroid c = S / V, where by the divergence theorem, per outward
//! triangle t with corners a, b, c and n_t = (b − a) × (c − a),
//!
//!   V   = Σ_t a · (b × c) / 6                                   (m³)
//!   S_k = Σ_t n_{t,k} (a_k² + b_k² + c_k² + a_k b_k + b_k c_k + c_k a_k) / 24   (m⁴)
//!
//! (S_k is ∫_V x_k dV = ∮ ½ x_k² n̂_k dA with the exact quadratic rule on each triangle.)

use nalgebra::{Point3, Vector3};

/// Volume (m³) and first moment S = ∫ (x − o) dV (m⁴) about the point `o` of a
/// closed, outward-oriented surface.
pub fn volume_moment(
    positions: &[Point3<f64>],
    faces: &[[usize; 3]],
    o: &Point3<f64>,
) -> (f64, Vector3<f64>) {
    let mut volume = 0.0;
    let mut moment = Vector3::zeros();
    for f in faces {
        let [a, b, c] = f.map(|i| positions[i] - o);
        let n = (b - a).cross(&(c - a));
        volume += a.dot(&b.cross(&c)) / 6.0;
        for k in 0..3 {
            let q =
                a[k] * a[k] + b[k] * b[k] + c[k] * c[k] + a[k] * b[k] + b[k] * c[k] + c[k] * a[k];
            moment[k] += n[k] * q / 24.0;
        }
    }
    (volume, moment)
}

/// Adds to `grad` the gradient with respect to every vertex position of g · c(x), the
/// solid centroid c = S/V contracted with a fixed vector `g` (units of g per m):
///
///   ∂(g·c)/∂x = (∂(g·S)/∂x − (g·c) ∂V/∂x) / V.
///
/// Per triangle ∂V/∂a = (b × c)/6 (cyclically), and g·S_t = u · n_t with
/// u_k = g_k q_k / 24, whose derivative through n_t = e₁ × e₂ (e₁ = b − a, e₂ = c − a) is
/// ∂/∂b = e₂ × u, ∂/∂c = u × e₁, ∂/∂a = −(∂/∂b + ∂/∂c), plus the direct term
/// g_k n_{t,k} (2a_k + b_k + c_k)/24 on corner a (cyclically). The sums are taken
/// about the first vertex, which leaves the derivative unchanged (c(x + t) = c(x) + t)
/// and keeps them well conditioned far from the origin.
pub fn centroid_vjp(
    positions: &[Point3<f64>],
    faces: &[[usize; 3]],
    g: &Vector3<f64>,
    grad: &mut [Vector3<f64>],
) {
    let Some(o) = positions.first().copied() else {
        return;
    };
    let (v, s) = volume_moment(positions, faces, &o);
    if v.abs() <= f64::MIN_POSITIVE {
        return;
    }
    let gc = g.dot(&s) / v;
    for f in faces {
        let corners = f.map(|i| positions[i] - o);
        let [a, b, c] = corners;
        let e1 = b - a;
        let e2 = c - a;
        let n = e1.cross(&e2);
        let mut u = Vector3::zeros();
        for k in 0..3 {
            let q =
                a[k] * a[k] + b[k] * b[k] + c[k] * c[k] + a[k] * b[k] + b[k] * c[k] + c[k] * a[k];
            u[k] = g[k] * q / 24.0;
        }
        let db = e2.cross(&u);
        let dc = u.cross(&e1);
        let through_n = [-(db + dc), db, dc];
        let dv = [b.cross(&c) / 6.0, c.cross(&a) / 6.0, a.cross(&b) / 6.0];
        for corner in 0..3 {
            let me = corners[corner];
            let o1 = corners[(corner + 1) % 3];
            let o2 = corners[(corner + 2) % 3];
            let direct =
                Vector3::from_fn(|k, _| g[k] * n[k] * (2.0 * me[k] + o1[k] + o2[k]) / 24.0);
            grad[f[corner]] += (through_n[corner] + direct - dv[corner] * gc) / v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_mesh::{primitives, TriMesh};

    #[test]
    fn box_volume_and_moment() {
        let m = primitives::cuboid(Vector3::new(2.0, 3.0, 0.5));
        let o = Point3::new(-1.0, -1.5, -0.25);
        let (v, s) = volume_moment(&m.positions, &m.faces, &o);
        assert!((v - 3.0).abs() < 1e-12);
        assert!((s / v - Vector3::new(1.0, 1.5, 0.25)).norm() < 1e-12);
    }

    #[test]
    fn centroid_gradient_matches_central_differences() {
        let mut m = primitives::cuboid(Vector3::new(1.0, 0.7, 0.4));
        // Break the symmetry (and move far from the origin) so every term is exercised.
        m.positions[7] += Vector3::new(0.13, -0.05, 0.21);
        m.positions[2] += Vector3::new(-0.04, 0.09, 0.02);
        m.translate(&Vector3::new(30.0, -12.0, 5.0));
        let g = Vector3::new(0.3, -1.1, 0.7);
        let mut grad = vec![Vector3::zeros(); m.positions.len()];
        centroid_vjp(&m.positions, &m.faces, &g, &mut grad);
        let h = 1e-6;
        for (i, gi) in grad.iter().enumerate() {
            for k in 0..3 {
                let mut q: TriMesh = m.clone();
                q.positions[i][k] += h;
                let up = g.dot(&q.centroid().coords);
                q.positions[i][k] -= 2.0 * h;
                let down = g.dot(&q.centroid().coords);
                let fd = (up - down) / (2.0 * h);
                assert!(
                    (fd - gi[k]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "vertex {i} axis {k}: {fd} vs {}",
                    gi[k]
                );
            }
        }
    }
}
