//! Implicit solids: signed fields f(x) < 0 inside, f > 0 outside, in metres.
//!
//! The primitives are exact or near-exact signed distances (Quílez's forms), so
//! |∇f| ≈ 1 near the surface and the polygonizer's root finding along a grid edge
//! converges in a few steps. Combinations:
//! - union min(a, b), intersection max(a, b), difference max(a, −b);
//! - smooth union smin_k(a, b) = min(a, b) − h²k/4 with h = max(k − |a − b|, 0)/k,
//!   which blends the two surfaces over a band of width about k and keeps f
//!   continuous with a continuous gradient (the blobs' "sums of ellipsoids");
//! - smooth difference −smin_k(−a, b).

use nalgebra::{Point3, Vector2, Vector3};

/// A signed field of a point, m.
pub type Field = Box<dyn Fn(&Point3<f64>) -> f64 + Send + Sync>;

/// Sphere of radius `r` (m) about `c`.
pub fn sphere(c: Point3<f64>, r: f64) -> Field {
    Box::new(move |p| (p - c).norm() - r)
}

/// Ellipsoid with semi-axes `r` (m) along the columns of the rotation `axes`, about
/// `c`: the first-order distance k₀(k₀ − 1)/k₁ with k₀ = |q/r|, k₁ = |q/r²| (exact on
/// the surface, its sign everywhere).
pub fn ellipsoid(c: Point3<f64>, r: Vector3<f64>, axes: nalgebra::Rotation3<f64>) -> Field {
    Box::new(move |p| {
        let q = axes.inverse() * (p - c);
        let k0 = q.component_div(&r).norm();
        let k1 = q.component_div(&r.component_mul(&r)).norm();
        if k1 == 0.0 {
            -r.min()
        } else {
            k0 * (k0 - 1.0) / k1
        }
    })
}

/// Torus of tube radius `r` about a circle of radius `big` (m) centred at `c` in the
/// plane normal to `axis` (unit).
pub fn torus(c: Point3<f64>, axis: Vector3<f64>, big: f64, r: f64) -> Field {
    Box::new(move |p| {
        let q = p - c;
        let h = q.dot(&axis);
        let radial = (q - axis * h).norm();
        Vector2::new(radial - big, h).norm() - r
    })
}

/// Capsule: points within a radius of segment ab that tapers linearly from `ra` at a
/// to `rb` at b (m); the distance to the round cone is approximated by the distance to
/// the segment minus the interpolated radius, exact for ra = rb.
pub fn capsule(a: Point3<f64>, b: Point3<f64>, ra: f64, rb: f64) -> Field {
    Box::new(move |p| {
        let ab = b - a;
        let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        (p - (a + ab * t)).norm() - (ra + (rb - ra) * t)
    })
}

/// Box of half sides `h` (m) about `c`, edges rounded by radius `r` (< min h).
pub fn rounded_box(c: Point3<f64>, h: Vector3<f64>, r: f64) -> Field {
    Box::new(move |p| {
        let q = (p - c).abs() - h + Vector3::repeat(r);
        q.sup(&Vector3::zeros()).norm() + q.max().min(0.0) - r
    })
}

/// Union of fields.
pub fn union(fields: Vec<Field>) -> Field {
    Box::new(move |p| fields.iter().map(|f| f(p)).fold(f64::INFINITY, f64::min))
}

/// Smooth union of fields blended over about `k` metres (the polynomial smooth
/// minimum of the module documentation, applied left to right).
pub fn smooth_union(fields: Vec<Field>, k: f64) -> Field {
    Box::new(move |p| {
        fields
            .iter()
            .map(|f| f(p))
            .reduce(|a, b| smin(a, b, k))
            .unwrap_or(f64::INFINITY)
    })
}

/// `a` with `b` removed, the cut blended over about `k` metres (k = 0: sharp).
pub fn difference(a: Field, b: Field, k: f64) -> Field {
    Box::new(move |p| {
        let (fa, fb) = (a(p), b(p));
        if k > 0.0 {
            -smin(-fa, fb, k)
        } else {
            fa.max(-fb)
        }
    })
}

/// Polynomial smooth minimum: min(a, b) − h²k/4, h = max(k − |a − b|, 0)/k.
pub fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// A planar region bounded by closed loops (even–odd rule), in the xy plane, m.
#[derive(Clone, Debug)]
pub struct Region {
    /// Closed polylines; the first is the outline, the others holes.
    pub loops: Vec<Vec<[f64; 2]>>,
}

impl Region {
    /// Signed distance in the plane: distance to the nearest loop edge, negative
    /// inside (an odd number of loop crossings of the ray towards +x).
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        let mut d2 = f64::INFINITY;
        let mut inside = false;
        for lp in &self.loops {
            for i in 0..lp.len() {
                let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                let (wx, wy) = (x - a[0], y - a[1]);
                let t = ((wx * ex + wy * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
                let (dx, dy) = (wx - ex * t, wy - ey * t);
                d2 = d2.min(dx * dx + dy * dy);
                if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) / (b[1] - a[1]) * ex {
                    inside = !inside;
                }
            }
        }
        if inside {
            -d2.sqrt()
        } else {
            d2.sqrt()
        }
    }
}

/// The region extruded from z = −h/2 to h/2 with every edge rounded by `r` (m): the
/// region shrunk by r, extruded to h − 2r, then offset by r.
pub fn rounded_extrusion(region: Region, h: f64, r: f64) -> Field {
    Box::new(move |p| {
        let w = Vector2::new(region.distance(p.x, p.y) + r, p.z.abs() - 0.5 * h + r);
        w.sup(&Vector2::zeros()).norm() + w.max().min(0.0) - r
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_are_distances_near_their_surfaces() {
        let o = Point3::origin();
        let s = sphere(o, 0.5);
        assert!((s(&Point3::new(0.7, 0.0, 0.0)) - 0.2).abs() < 1e-12);
        let e = ellipsoid(
            o,
            Vector3::new(0.5, 0.3, 0.2),
            nalgebra::Rotation3::identity(),
        );
        assert!(e(&Point3::new(0.5, 0.0, 0.0)).abs() < 1e-12);
        assert!((e(&Point3::new(0.0, 0.0, 0.25)) - 0.05).abs() < 1e-3);
        let t = torus(o, Vector3::z(), 0.4, 0.1);
        assert!((t(&Point3::new(0.4, 0.0, 0.0)) + 0.1).abs() < 1e-12);
        let c = capsule(o, Point3::new(1.0, 0.0, 0.0), 0.1, 0.1);
        assert!((c(&Point3::new(0.5, 0.3, 0.0)) - 0.2).abs() < 1e-12);
        let b = rounded_box(o, Vector3::new(0.5, 0.4, 0.3), 0.05);
        assert!((b(&Point3::new(0.6, 0.0, 0.0)) - 0.1).abs() < 1e-12);
        let sq = Region {
            loops: vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]],
        };
        assert!((sq.distance(0.5, 0.25) + 0.25).abs() < 1e-12);
        assert!((sq.distance(1.5, 0.5) - 0.5).abs() < 1e-12);
        let x = rounded_extrusion(sq, 0.2, 0.02);
        assert!((x(&Point3::new(0.5, 0.5, 0.15)) - 0.05).abs() < 1e-12);
    }

    #[test]
    fn smooth_minimum_blends_only_within_its_band() {
        assert_eq!(smin(0.0, 1.0, 0.5), 0.0);
        assert!((smin(0.2, 0.2, 0.4) - (0.2 - 0.1)).abs() < 1e-12);
    }
}
