//! Liquid volume below a fill level, and the level that holds a given volume —
//! what the pour monitoring needs to turn "x % of the plaster poured" into a
//! fill level for the partial-fill solves.
//!
//! With the height s(x) = x·d along the up direction d and the field
//! F(x) = d·min(s(x) − h, 0), div F = H(h − s) (1 below the level, 0 above), so by
//! the divergence theorem the wet volume is
//!
//!   V(h) = ∮ min(s − h, 0) (d·n) dA = Σ_t Σ_{pieces of t below h} (d·a)/2 · (s̄ − h),
//!
//! where each triangle is clipped exactly at s = h, a is twice the piece's
//! vector area (outward) and s̄ the mean height of the piece's corners (s is
//! linear on a flat piece). F vanishes on and above the level, so an open pour
//! hole at or above h adds nothing and the formula holds for a container hung
//! open at its top.

use nalgebra::{Point3, Vector3};

/// Clips the triangle (with heights `s`) to s ≤ h: 0, 3 or 4 corners.
fn clip_below(x: [Vector3<f64>; 3], s: [f64; 3], h: f64) -> Vec<(Vector3<f64>, f64)> {
    let mut out = Vec::with_capacity(4);
    for i in 0..3 {
        let j = (i + 1) % 3;
        let (a, b) = ((x[i], s[i]), (x[j], s[j]));
        if a.1 <= h {
            out.push(a);
        }
        if (a.1 <= h) != (b.1 <= h) {
            let t = (h - a.1) / (b.1 - a.1);
            out.push((a.0 + (b.0 - a.0) * t, h));
        }
    }
    out
}

/// Volume of liquid below level `h` (m along `up`) in the closed (or
/// top-open) surface `x`, `faces` outward: m³.
pub fn volume_below(x: &[Point3<f64>], faces: &[[usize; 3]], up: &Vector3<f64>, h: f64) -> f64 {
    let mut v = 0.0;
    for f in faces {
        let p = f.map(|i| x[i].coords);
        let s = p.map(|q| q.dot(up));
        if s.iter().all(|&si| si >= h) {
            continue;
        }
        let poly = clip_below(p, s, h);
        for k in 1..poly.len().saturating_sub(1) {
            let (a, b, c) = (poly[0], poly[k], poly[k + 1]);
            let area2 = up.dot(&(b.0 - a.0).cross(&(c.0 - a.0)));
            v += 0.5 * area2 * ((a.1 + b.1 + c.1) / 3.0 - h);
        }
    }
    v
}

/// The level h (m along `up`) at which `volume_below` equals `target` (m³),
/// by bisection between the lowest point and `top`, to `tolerance` (m³).
pub fn level_for_volume(
    x: &[Point3<f64>],
    faces: &[[usize; 3]],
    up: &Vector3<f64>,
    target: f64,
    top: f64,
    tolerance: f64,
) -> f64 {
    let mut lo = x
        .iter()
        .map(|p| p.coords.dot(up))
        .fold(f64::INFINITY, f64::min);
    let mut hi = top;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let v = volume_below(x, faces, up, mid);
        if (v - target).abs() <= tolerance {
            return mid;
        }
        if v < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_mesh::primitives::{cuboid_subdivided, icosphere};

    #[test]
    fn a_box_fills_linearly_with_height() {
        let m = cuboid_subdivided(Vector3::new(0.3, 0.2, 0.1), 3);
        let z = Vector3::z();
        for (h, want) in [
            (-0.06, 0.0),
            (-0.05, 0.0),
            (-0.02, 0.3 * 0.2 * 0.03),
            (0.0, 0.003),
            (0.05, 0.006),
            (0.2, 0.006),
        ] {
            let v = volume_below(&m.positions, &m.faces, &z, h);
            assert!((v - want).abs() < 1e-15, "h {h}: {v} vs {want}");
        }
        let x = Vector3::x();
        let v = volume_below(&m.positions, &m.faces, &x, 0.05);
        assert!((v - 0.2 * 0.2 * 0.1).abs() < 1e-15, "tilted axis: {v}");
    }

    #[test]
    fn half_a_sphere_holds_half_its_volume_and_the_level_inverts() {
        let m = icosphere(0.1, 3);
        let up = Vector3::new(0.3, -0.2, 0.9).normalize();
        let total = volume_below(&m.positions, &m.faces, &up, 1.0);
        let closed: f64 = m
            .faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| m.positions[i].coords);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        assert!((total - closed).abs() < 1e-15 * 1e3);
        // The icosphere is centrally symmetric: the plane through the centre halves it.
        let half = volume_below(&m.positions, &m.faces, &up, 0.0);
        assert!(
            (half - 0.5 * total).abs() < 1e-12,
            "{half} vs {}",
            0.5 * total
        );
        let h = level_for_volume(&m.positions, &m.faces, &up, 0.3 * total, 0.1, 1e-12);
        assert!((volume_below(&m.positions, &m.faces, &up, h) - 0.3 * total).abs() <= 1e-12);
        assert!(h < 0.0 && h > -0.1);
    }
}
