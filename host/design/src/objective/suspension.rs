//! Suspension stability (paper Eq. 5): M_p = |(c_m − c_s)/|c_m − c_s| × d|², the squared
//! sine of the angle between the vertical d and the line from the suspension polygon's
//! centre c_s to the centre of mass c_m of the filled shape. Dimensionless.
//!
//! The suspension set Ψ is fixed for a given orientation (its vertices are held by the
//! frame); the polygon is the convex hull of Ψ projected on the plane ⟂ d, c_s its area
//! centroid lifted to the mean height m·d of Ψ (m = mean of Ψ). With w = c_m − c_s split
//! into w_⊥ = P_d w (P_d = I − d dᵀ) and w_∥ = w·d,
//!
//!   M_p = a / (a + b),  a = |w_⊥|²,  b = w_∥² = ((c_m − m)·d)².
//!
//! The projected polygon's centroid needs no in-plane frame: for hull vertices x_k
//! (counter-clockwise about d) let s_k = d·(x_k × x_{k+1}) (twice the signed area of
//! the fan triangle, the same for x_k or its projection) and
//! G = Σ_k (x_k + x_{k+1}) s_k / (3 Σ_k s_k); then P_d G is the area centroid and
//! w_⊥ = P_d (c_m − G). All points are taken relative to a fixed reference point o
//! (which changes no value) for conditioning. A one-point polygon has G = x_0, a
//! segment G = (x_0 + x_1)/2.
//!
//! Derivatives: ∂M/∂a = b/(a+b)², ∂M/∂b = −a/(a+b)²; ∂a/∂c_m = 2 w_⊥ = −∂a/∂G;
//! ∂b/∂c_m = 2 w_∥ d = −∂b/∂m; and for g = ∂M/∂G,
//! g·dG = Σ_k s_k g·(dx_k + dx_{k+1})/(3S) + α_k ds_k with α_k = g·(x_k + x_{k+1})/(3S) − g·G/S,
//! ds_k = dx_k·(x_{k+1} × d) + dx_{k+1}·(d × x_k) + dd·(x_k × x_{k+1}). c_m's gradient
//! comes from [`centroid_vjp`]. The hull's vertex choice is held fixed (M_p is piecewise
//! smooth in x̄).

use crate::centroid::{centroid_vjp, volume_moment};
use crate::hull2d::convex_hull;
use crate::sphere::tangent_frame;
use formwork_mesh::TriMesh;
use nalgebra::{Point2, Point3, Unit, Vector3};

/// M_p and its gradients.
#[derive(Clone, Debug, PartialEq)]
pub struct SuspensionTerm {
    /// M_p, dimensionless.
    pub value: f64,
    /// ∂M_p/∂d projected on the tangent plane of the unit sphere at d (the part a change
    /// of the two spherical angles can see).
    pub grad_d: Vector3<f64>,
}

/// The suspension polygon's vertices (indices into `x`, a subset of `suspended`),
/// counter-clockwise about `d`.
pub fn suspension_polygon(
    x: &[Point3<f64>],
    suspended: &[usize],
    d: &Unit<Vector3<f64>>,
) -> Vec<usize> {
    let (e1, e2) = tangent_frame(d);
    let projected: Vec<Point2<f64>> = suspended
        .iter()
        .map(|&i| Point2::new(x[i].coords.dot(&e1), x[i].coords.dot(&e2)))
        .collect();
    convex_hull(&projected)
        .into_iter()
        .map(|k| suspended[k])
        .collect()
}

/// M_p of the deformed shape `x` (faces of `mesh`, whose positions are ignored) hung
/// along `d` from the vertices `suspended`, relative to the reference point `o`; adds
/// ∂M_p/∂x̄ to `grad`. Zero (with no gradient) when Ψ is empty, the deformed surface
/// encloses no volume, or c_m coincides with c_s.
pub fn suspension(
    mesh: &TriMesh,
    x: &[Point3<f64>],
    suspended: &[usize],
    d: &Unit<Vector3<f64>>,
    o: &Point3<f64>,
    grad: &mut [Vector3<f64>],
) -> SuspensionTerm {
    let zero = SuspensionTerm {
        value: 0.0,
        grad_d: Vector3::zeros(),
    };
    if suspended.is_empty() {
        return zero;
    }
    let d = d.into_inner();
    let rel = |i: usize| x[i] - o;
    let (volume, moment) = volume_moment(x, &mesh.faces, &x[suspended[0]]);
    if volume.is_nan() || volume <= 0.0 {
        return zero;
    }
    let cm = (x[suspended[0]] - o) + moment / volume;
    let m = suspended.iter().map(|&i| rel(i)).sum::<Vector3<f64>>() / suspended.len() as f64;

    let hull = suspension_polygon(x, suspended, &Unit::new_unchecked(d));
    let pts: Vec<Vector3<f64>> = hull.iter().map(|&i| rel(i)).collect();
    let n = pts.len();
    let fan: Vec<f64> = (0..n)
        .map(|k| d.dot(&pts[k].cross(&pts[(k + 1) % n])))
        .collect();
    let s_total: f64 = fan.iter().sum();
    let polygon = n >= 3 && s_total > 0.0;
    let g_point = if polygon {
        (0..n)
            .map(|k| (pts[k] + pts[(k + 1) % n]) * fan[k])
            .sum::<Vector3<f64>>()
            / (3.0 * s_total)
    } else {
        pts.iter().sum::<Vector3<f64>>() / n as f64
    };

    let u = cm - g_point;
    let w_perp = u - d * u.dot(&d);
    let w_par = (cm - m).dot(&d);
    let a = w_perp.norm_squared();
    let b = w_par * w_par;
    let scale = x
        .iter()
        .map(|p| (p - o).norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    if a + b <= (1e-12 * scale).powi(2) {
        return zero;
    }
    let value = a / (a + b);
    let dm_da = b / (a + b).powi(2);
    let dm_db = -a / (a + b).powi(2);

    let g_cm = w_perp * (2.0 * dm_da) + d * (2.0 * w_par * dm_db);
    centroid_vjp(x, &mesh.faces, &g_cm, grad);
    let g_mean = -d * (2.0 * w_par * dm_db) / suspended.len() as f64;
    for &i in suspended {
        grad[i] += g_mean;
    }
    let g = -w_perp * (2.0 * dm_da);
    let mut grad_d = -u * (2.0 * dm_da * u.dot(&d)) + (cm - m) * (2.0 * dm_db * w_par);
    if polygon {
        let gg = g.dot(&g_point);
        for k in 0..n {
            let next = (k + 1) % n;
            let alpha = g.dot(&(pts[k] + pts[next])) / (3.0 * s_total) - gg / s_total;
            let along = g * (fan[k] / (3.0 * s_total));
            grad[hull[k]] += along + pts[next].cross(&d) * alpha;
            grad[hull[next]] += along + d.cross(&pts[k]) * alpha;
            grad_d += pts[k].cross(&pts[next]) * alpha;
        }
    } else {
        for &i in &hull {
            grad[i] += g / n as f64;
        }
    }
    SuspensionTerm {
        value,
        grad_d: grad_d - d * grad_d.dot(&d),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::fd::check_gradient;
    use crate::stability::suspension_set;
    use formwork_mesh::primitives;

    /// A lopsided, tilted ellipsoid: its centre of mass is off the top's axis.
    fn lumpy() -> TriMesh {
        let mut m = primitives::icosphere(0.3, 2);
        for p in &mut m.positions {
            let bulge = if p.x > 0.0 { 1.0 + 2.0 * p.x } else { 1.0 };
            *p = Point3::new(p.x * bulge, 0.7 * p.y, p.z + 0.2 * p.x * p.x);
        }
        m.translate(&Vector3::new(2.0, -1.0, 0.5));
        m
    }

    #[test]
    fn centred_box_is_perfectly_stable() {
        let mesh = primitives::cuboid(Vector3::new(0.4, 0.3, 0.2));
        let d = Vector3::z_axis();
        let sus = suspension_set(&mesh.positions, &d, 0.01);
        let mut g = vec![Vector3::zeros(); mesh.positions.len()];
        let t = suspension(&mesh, &mesh.positions, &sus, &d, &mesh.positions[0], &mut g);
        assert!(t.value < 1e-24, "M_p = {}", t.value);
    }

    #[test]
    fn tilt_gives_the_squared_sine() {
        // A box hung from its top face but with d tilted by β: c_m − c_s is along z,
        // so M_p = sin² β.
        let mesh = primitives::cuboid(Vector3::new(0.4, 0.3, 0.2));
        let sus = suspension_set(&mesh.positions, &Vector3::z_axis(), 0.01);
        let beta = 0.2f64;
        let d = Unit::new_normalize(Vector3::new(beta.sin(), 0.0, beta.cos()));
        let mut g = vec![Vector3::zeros(); mesh.positions.len()];
        let t = suspension(&mesh, &mesh.positions, &sus, &d, &mesh.positions[3], &mut g);
        assert!(
            (t.value - beta.sin().powi(2)).abs() < 1e-12,
            "M_p = {}",
            t.value
        );
    }

    #[test]
    fn gradient_in_positions_matches_central_differences() {
        let mesh = lumpy();
        let d = Unit::new_normalize(Vector3::new(0.2, -0.1, 1.0));
        let sus = suspension_set(&mesh.positions, &d, 0.06);
        assert!(suspension_polygon(&mesh.positions, &sus, &d).len() >= 4);
        let o = mesh.positions[sus[0]];
        check_gradient(
            &mesh.positions,
            |x, g| suspension(&mesh, x, &sus, &d, &o, g).value,
            1e-6,
        );
    }

    #[test]
    fn gradient_in_orientation_matches_central_differences() {
        let mesh = lumpy();
        let d0 = Unit::new_normalize(Vector3::new(0.2, -0.1, 1.0));
        let sus = suspension_set(&mesh.positions, &d0, 0.06);
        let o = mesh.positions[sus[0]];
        let mut scratch = vec![Vector3::zeros(); mesh.positions.len()];
        let t = suspension(&mesh, &mesh.positions, &sus, &d0, &o, &mut scratch);
        assert!(
            t.value > 1e-3,
            "test needs a tilted configuration, M_p = {}",
            t.value
        );
        let (e1, e2) = tangent_frame(&d0);
        let h = 1e-6;
        for e in [e1, e2] {
            let mut at = |s: f64| {
                let d = Unit::new_normalize(d0.into_inner() * s.cos() + e * s.sin());
                suspension(&mesh, &mesh.positions, &sus, &d, &o, &mut scratch).value
            };
            let fd = (at(h) - at(-h)) / (2.0 * h);
            assert!(
                (fd - t.grad_d.dot(&e)).abs() < 1e-6 * (1.0 + fd.abs()),
                "{fd} vs {}",
                t.grad_d.dot(&e)
            );
        }
        assert!(t.grad_d.dot(&d0).abs() < 1e-12);
    }
}
