//! Plane-geometry primitives on panel outlines: signed area, arc length,
//! point-in-polygon and segment intersection.
//!
//! Coordinates are in whatever length unit the caller uses (metres inside the
//! library, millimetres at the writers); a polygon is a closed loop of points
//! with the closing edge implied.

use nalgebra::{Point2, Vector2};

/// The z-component of the cross product a × b.
pub fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Signed area of a closed polygon by the shoelace formula,
/// A = ½ Σ (xᵢ yᵢ₊₁ − xᵢ₊₁ yᵢ); positive when counter-clockwise. Unit²
/// of the input.
pub fn signed_area(poly: &[Point2<f64>]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        * 0.5
}

/// Length of a closed polygon's boundary (including the closing edge).
pub fn perimeter(poly: &[Point2<f64>]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| (poly[(i + 1) % n] - poly[i]).norm()).sum()
}

/// Length of an open polyline.
pub fn polyline_length(line: &[Point2<f64>]) -> f64 {
    line.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Cumulative arc length at each vertex of an open polyline: s₀ = 0,
/// sᵢ₊₁ = sᵢ + |pᵢ₊₁ − pᵢ|.
pub fn cumulative_length(line: &[Point2<f64>]) -> Vec<f64> {
    let mut s = Vec::with_capacity(line.len());
    let mut acc = 0.0;
    for (i, p) in line.iter().enumerate() {
        if i > 0 {
            acc += (p - line[i - 1]).norm();
        }
        s.push(acc);
    }
    s
}

/// The point at arc length `s` along an open polyline with cumulative lengths
/// `cum` (from [`cumulative_length`]), and the unit tangent there. `s` is
/// clamped to the polyline.
pub fn point_at_length(line: &[Point2<f64>], cum: &[f64], s: f64) -> (Point2<f64>, Vector2<f64>) {
    let total = *cum.last().unwrap_or(&0.0);
    let s = s.clamp(0.0, total);
    let mut i = cum.partition_point(|&c| c <= s).saturating_sub(1);
    // Skip zero-length edges so the tangent is always defined.
    while i + 1 < line.len() && (line[i + 1] - line[i]).norm() == 0.0 {
        i += 1;
    }
    if i + 1 >= line.len() {
        i = line.len().saturating_sub(2);
    }
    let (a, b) = (line[i], line[(i + 1).min(line.len() - 1)]);
    let len = (b - a).norm();
    let t = if len > 0.0 {
        ((s - cum[i]) / len).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let tangent = (b - a).try_normalize(0.0).unwrap_or_else(Vector2::x);
    (a + (b - a) * t, tangent)
}

/// Whether `p` lies inside the closed polygon (even–odd rule; points exactly on
/// the boundary may go either way).
pub fn contains(poly: &[Point2<f64>], p: &Point2<f64>) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Parameters (t, u) where segment a→b meets segment c→d, a + t(b−a) = c + u(d−c),
/// both in [0, 1]; `None` when they do not meet or are parallel.
pub fn segment_intersection(
    a: &Point2<f64>,
    b: &Point2<f64>,
    c: &Point2<f64>,
    d: &Point2<f64>,
) -> Option<(f64, f64)> {
    let r = b - a;
    let s = d - c;
    let den = cross(&r, &s);
    if den == 0.0 {
        return None;
    }
    let q = c - a;
    let t = cross(&q, &s) / den;
    let u = cross(&q, &r) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some((t, u))
}

/// Distance from `p` to the segment a→b.
pub fn distance_to_segment(p: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// Distance from `p` to the boundary of a closed polygon.
pub fn distance_to_boundary(poly: &[Point2<f64>], p: &Point2<f64>) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| distance_to_segment(p, &poly[i], &poly[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether a closed polygon is simple: no two non-adjacent edges meet.
pub fn is_simple(poly: &[Point2<f64>]) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let (c, d) = (poly[j], poly[(j + 1) % n]);
            if segment_intersection(&a, &b, &c, &d).is_some() {
                return false;
            }
        }
    }
    true
}

/// Axis-aligned bounds (min, max) of a point set; `None` when empty.
pub fn bounds(points: &[Point2<f64>]) -> Option<(Point2<f64>, Point2<f64>)> {
    let first = *points.first()?;
    Some(points.iter().fold((first, first), |(lo, hi), p| {
        (
            Point2::new(lo.x.min(p.x), lo.y.min(p.y)),
            Point2::new(hi.x.max(p.x), hi.y.max(p.y)),
        )
    }))
}

/// Area centroid of a closed polygon (falls back to the vertex mean for a
/// degenerate one).
pub fn centroid(poly: &[Point2<f64>]) -> Point2<f64> {
    let n = poly.len();
    let a = signed_area(poly);
    if a.abs() < 1e-300 || n < 3 {
        let sum = poly.iter().fold(Vector2::zeros(), |s, p| s + p.coords);
        return Point2::from(sum / n.max(1) as f64);
    }
    let mut c = Vector2::zeros();
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let w = p.x * q.y - q.x * p.y;
        c += (p.coords + q.coords) * w;
    }
    Point2::from(c / (6.0 * a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Point2<f64>> {
        vec![
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 0.0),
            Point2::new(2.0, 2.0),
            Point2::new(0.0, 2.0),
        ]
    }

    #[test]
    fn square_area_perimeter_centroid() {
        let sq = square();
        assert_eq!(signed_area(&sq), 4.0);
        assert_eq!(perimeter(&sq), 8.0);
        assert!((centroid(&sq) - Point2::new(1.0, 1.0)).norm() < 1e-12);
        let mut cw = sq.clone();
        cw.reverse();
        assert_eq!(signed_area(&cw), -4.0);
    }

    #[test]
    fn point_at_length_walks_the_polyline() {
        let line = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
        ];
        let cum = cumulative_length(&line);
        let (p, t) = point_at_length(&line, &cum, 1.5);
        assert!((p - Point2::new(1.0, 0.5)).norm() < 1e-12);
        assert!((t - Vector2::y()).norm() < 1e-12);
        let (end, _) = point_at_length(&line, &cum, 5.0);
        assert!((end - line[2]).norm() < 1e-12);
    }

    #[test]
    fn containment_and_simplicity() {
        let sq = square();
        assert!(contains(&sq, &Point2::new(1.0, 1.0)));
        assert!(!contains(&sq, &Point2::new(3.0, 1.0)));
        assert!(is_simple(&sq));
        let bow = vec![
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(1.0, 0.0),
            Point2::new(0.0, 1.0),
        ];
        assert!(!is_simple(&bow));
        assert!((distance_to_boundary(&sq, &Point2::new(1.0, 0.5)) - 0.5).abs() < 1e-12);
    }
}
