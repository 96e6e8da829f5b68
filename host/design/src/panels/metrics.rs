//! Quality of a flattening: principal stretches, flips, boundary self-overlap.
//!
//! The principal stretches of a triangle are the singular values σ₁ ≥ σ₂ of the
//! Jacobian J = [[a, b], [c, d]] from its 3-D rest frame to the panel plane (σ = 1 is
//! length-preserving): with w₁ = (a+d, c−b) (the rotation part) and w₂ = (a−d, c+b) (the
//! reflection part), σ₁ = (|w₁| + |w₂|)/2 and σ₂ = ||w₁| − |w₂||/2. A triangle is flipped when
//! det J ≤ 0. A disk map with no flipped triangle and a simple boundary polygon is
//! injective, so these two checks together prove the panel does not overlap itself.

use super::flatten::{jacobian, rest_triangle, Patch};
use nalgebra::Vector2;
use serde::Serialize;

/// Distortion figures of one flattened panel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlatMetrics {
    /// Surface area of the 3-D patch, m².
    pub area_3d_m2: f64,
    /// Area of the flat panel, m².
    pub area_2d_m2: f64,
    /// Largest principal stretch σ₁ over the triangles (1 = no stretch).
    pub max_stretch: f64,
    /// Smallest principal stretch σ₂ over the triangles.
    pub min_stretch: f64,
    /// Largest per-triangle area distortion |σ₁σ₂ − 1|.
    pub max_area_distortion: f64,
    /// (flat boundary length − 3-D boundary length) / 3-D boundary length.
    pub boundary_length_error_rel: f64,
    /// Number of triangles with det J ≤ 0.
    pub flipped_triangles: usize,
    /// True when two non-adjacent boundary segments of the flat panel intersect.
    pub boundary_overlap: bool,
    /// Outline vertices closer to another part of the outline than
    /// [`super::slits::MIN_CLEARANCE`] of their edge length: a slit, the outline
    /// running into a corner and back along itself ([`super::slits`]).
    pub slit_vertices: usize,
}

/// Principal stretches (σ₁, σ₂) and det of a 2×2 Jacobian.
pub fn principal_stretches(j: &nalgebra::Matrix2<f64>) -> (f64, f64, f64) {
    let (a, b, c, d) = (j[(0, 0)], j[(0, 1)], j[(1, 0)], j[(1, 1)]);
    let w1 = (a + d).hypot(c - b);
    let w2 = (a - d).hypot(c + b);
    (0.5 * (w1 + w2), 0.5 * (w1 - w2).abs(), a * d - b * c)
}

/// Measures a flattening `uv` of `patch`.
pub fn measure(patch: &Patch, uv: &[Vector2<f64>]) -> FlatMetrics {
    let mut m = FlatMetrics {
        area_3d_m2: 0.0,
        area_2d_m2: 0.0,
        max_stretch: 0.0,
        min_stretch: f64::INFINITY,
        max_area_distortion: 0.0,
        boundary_length_error_rel: 0.0,
        flipped_triangles: 0,
        boundary_overlap: false,
        slit_vertices: 0,
    };
    for f in &patch.faces {
        let p = &patch.positions;
        let Some(rest) = rest_triangle(&p[f[0]], &p[f[1]], &p[f[2]]) else {
            m.flipped_triangles += 1;
            continue;
        };
        let j = jacobian(&rest, f.map(|v| uv[v]));
        let (s1, s2, det) = principal_stretches(&j);
        m.area_3d_m2 += rest.area;
        m.area_2d_m2 += rest.area * det;
        if det <= 0.0 {
            m.flipped_triangles += 1;
        }
        m.max_stretch = m.max_stretch.max(s1);
        m.min_stretch = m.min_stretch.min(s2);
        m.max_area_distortion = m.max_area_distortion.max((s1 * s2 - 1.0).abs());
    }
    let b = &patch.boundary;
    let (mut l3, mut l2) = (0.0, 0.0);
    for i in 0..b.len() {
        let (a, c) = (b[i], b[(i + 1) % b.len()]);
        l3 += (patch.positions[c] - patch.positions[a]).norm();
        l2 += (uv[c] - uv[a]).norm();
    }
    m.boundary_length_error_rel = if l3 > 0.0 { (l2 - l3) / l3 } else { 0.0 };
    let polygon: Vec<Vector2<f64>> = b.iter().map(|&v| uv[v]).collect();
    m.boundary_overlap = !is_simple_ccw_polygon(&polygon);
    let outline: Vec<[f64; 2]> = polygon.iter().map(|p| [p.x, p.y]).collect();
    m.slit_vertices = super::slits::slit_vertices(&outline)
        .into_iter()
        .filter(|&s| s)
        .count();
    m
}

/// Twice the signed area of triangle (a, b, c).
fn orient(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>) -> f64 {
    (b - a).perp(&(c - a))
}

/// True when closed segments [a, b] and [c, d] share a point.
fn segments_touch(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>, d: &Vector2<f64>) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on = |p: &Vector2<f64>, q: &Vector2<f64>, r: &Vector2<f64>, o: f64| {
        o == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(a, b, c, o1) || on(a, b, d, o2) || on(c, d, a, o3) || on(c, d, b, o4)
}

/// Aspect ratio of a flat triangle `abc` (m): its longest edge ℓ over the height h onto
/// it, ℓ/h = ℓ²/(2A), divided by the equilateral triangle's 2/√3 so that an equilateral
/// triangle has 1 and a sliver grows without bound. Infinite when the triangle is
/// degenerate or clockwise (flipped). Every aspect limit in formwork is in this unit.
pub fn aspect_ratio(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let (ab, ac) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
    let twice_area = ab[0] * ac[1] - ab[1] * ac[0];
    if twice_area <= 0.0 {
        return f64::INFINITY;
    }
    let norm2 =
        |p: [f64; 2], q: [f64; 2]| (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]);
    let longest = norm2(a, b).max(norm2(b, c)).max(norm2(c, a));
    longest / twice_area * (3f64.sqrt() / 2.0)
}

/// True when the closed polygon is simple (no two non-adjacent edges touch, no
/// repeated vertex) and counter-clockwise. Edges are sorted by their x-extent so only
/// overlapping extents are tested.
pub fn is_simple_ccw_polygon(poly: &[Vector2<f64>]) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let area: f64 = (0..n).map(|i| poly[i].perp(&poly[(i + 1) % n])).sum();
    if area <= 0.0 {
        return false;
    }
    let mut order: Vec<usize> = (0..n).collect();
    let xmin = |i: usize| poly[i].x.min(poly[(i + 1) % n].x);
    let xmax = |i: usize| poly[i].x.max(poly[(i + 1) % n].x);
    order.sort_by(|&a, &b| xmin(a).total_cmp(&xmin(b)));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if xmin(j) > xmax(i) {
                break;
            }
            let adjacent = (i + 1) % n == j || (j + 1) % n == i;
            let (a, b) = (&poly[i], &poly[(i + 1) % n]);
            let (c, d) = (&poly[j], &poly[(j + 1) % n]);
            if adjacent {
                // Adjacent edges share one vertex; they overlap only when collinear and
                // folding back onto each other.
                let (p, q, r) = if (i + 1) % n == j {
                    (a, b, d)
                } else {
                    (c, d, b)
                };
                if orient(p, q, r) == 0.0 && (r - q).dot(&(p - q)) > 0.0 {
                    return false;
                }
            } else if segments_touch(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    #[test]
    fn square_is_simple_and_bowtie_is_not() {
        let square = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)];
        assert!(is_simple_ccw_polygon(&square));
        let bowtie = [v(0.0, 0.0), v(1.0, 1.0), v(1.0, 0.0), v(0.0, 1.0)];
        assert!(!is_simple_ccw_polygon(&bowtie));
        let clockwise: Vec<_> = square.iter().rev().copied().collect();
        assert!(!is_simple_ccw_polygon(&clockwise));
    }

    #[test]
    fn polygon_touching_itself_at_a_vertex_is_not_simple() {
        let p = [
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(1.0, 1.0),
            v(2.0, 2.0),
            v(0.0, 2.0),
            v(1.0, 1.0),
        ];
        assert!(!is_simple_ccw_polygon(&p));
    }

    #[test]
    fn stretches_of_a_scaled_shear() {
        let j = nalgebra::Matrix2::new(2.0, 0.0, 0.0, 0.5);
        let (s1, s2, det) = principal_stretches(&j);
        assert!((s1 - 2.0).abs() < 1e-12 && (s2 - 0.5).abs() < 1e-12 && (det - 1.0).abs() < 1e-12);
    }
}
