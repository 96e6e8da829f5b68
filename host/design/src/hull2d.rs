//! Planar convex hulls and the polygon quantities the stability measures need:
//! support functions, outward edge normals, area and area centroid.
//!
//! Points are 2-D coordinates in a plane (m); polygons are counter-clockwise.

use nalgebra::{Point2, Vector2};

/// Indices of the convex hull of `points`, counter-clockwise, without collinear
/// points (Andrew's monotone chain, O(n log n)).
///
/// Degenerate input gives a degenerate hull: one index for coincident points, the two
/// extreme indices for collinear points, none for no points. Ties are broken by index,
/// so the result is deterministic.
pub fn convex_hull(points: &[Point2<f64>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    // The index tie-break makes the order total, so the unstable sort is deterministic.
    order.sort_unstable_by(|&a, &b| {
        let (p, q) = (points[a], points[b]);
        p.x.total_cmp(&q.x)
            .then(p.y.total_cmp(&q.y))
            .then(a.cmp(&b))
    });
    order.dedup_by(|a, b| points[*a] == points[*b]);
    if order.len() <= 2 {
        return order;
    }
    let cross =
        |o: usize, a: usize, b: usize| (points[a] - points[o]).perp(&(points[b] - points[o]));
    let mut hull: Vec<usize> = Vec::with_capacity(2 * order.len());
    for &i in &order {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0 {
            hull.pop();
        }
        hull.push(i);
    }
    let lower = hull.len() + 1;
    for &i in order.iter().rev().skip(1) {
        while hull.len() >= lower && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0 {
            hull.pop();
        }
        hull.push(i);
    }
    hull.pop();
    if hull.len() < 3 {
        // All points collinear: the chain degenerates to its two ends.
        hull.truncate(2);
    }
    hull
}

/// The indices of `points` that can lie on their convex hull, found by the
/// Akl–Toussaint filter: points strictly inside the polygon of the eight extremes
/// along x, y and the two diagonals are dropped. Exact (never drops a hull vertex),
/// and on dense projections of a 3-D mesh it removes almost everything, which keeps
/// [`convex_hull`] cheap inside the 10 000-direction stability map.
pub fn hull_candidates(points: &[Point2<f64>]) -> Vec<usize> {
    if points.len() <= 8 {
        return (0..points.len()).collect();
    }
    let keys: [fn(&Point2<f64>) -> f64; 4] = [|p| p.x, |p| p.x + p.y, |p| p.y, |p| p.y - p.x];
    let mut extremes = Vec::with_capacity(8);
    for key in keys {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in points.iter().enumerate() {
            if key(p) < key(&points[lo]) {
                lo = i;
            }
            if key(p) > key(&points[hi]) {
                hi = i;
            }
        }
        extremes.push(lo);
        extremes.push(hi);
    }
    let octagon: Vec<Point2<f64>> = {
        let pts: Vec<Point2<f64>> = extremes.iter().map(|&i| points[i]).collect();
        convex_hull(&pts).into_iter().map(|k| pts[k]).collect()
    };
    if octagon.len() < 3 {
        return (0..points.len()).collect();
    }
    let strictly_inside = |p: &Point2<f64>| {
        (0..octagon.len()).all(|k| {
            let a = octagon[k];
            let b = octagon[(k + 1) % octagon.len()];
            (b - a).perp(&(p - a)) > 0.0
        })
    };
    (0..points.len())
        .filter(|&i| !strictly_inside(&points[i]))
        .collect()
}

/// A convex polygon (counter-clockwise, as [`convex_hull`] returns it) prepared for
/// support-function queries in O(log n).
///
/// Edge k runs from vertex k to vertex k+1 and has outward normal angle α_k; the
/// α_k increase (cyclically) around the polygon, and vertex k+1 is the support point
/// for every direction between α_k and α_{k+1}.
#[derive(Clone, Debug)]
pub struct ConvexPolygon {
    vertices: Vec<Point2<f64>>,
    normals: Vec<Vector2<f64>>,
    /// α_k − α_0 wrapped into [0, 2π), increasing.
    offsets: Vec<f64>,
}

impl ConvexPolygon {
    /// Wraps the counter-clockwise convex `vertices` (a point or a segment allowed).
    pub fn new(vertices: Vec<Point2<f64>>) -> Self {
        let normals = edge_normals(&vertices);
        let offsets = if vertices.len() >= 3 && normals.len() == vertices.len() {
            let a0 = normals[0].y.atan2(normals[0].x);
            normals
                .iter()
                .map(|n| (n.y.atan2(n.x) - a0).rem_euclid(std::f64::consts::TAU))
                .collect()
        } else {
            Vec::new()
        };
        Self {
            vertices,
            normals,
            offsets,
        }
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Point2<f64>] {
        &self.vertices
    }

    /// Outward unit edge normals (both normals for a segment, none for a point).
    pub fn normals(&self) -> &[Vector2<f64>] {
        &self.normals
    }

    /// Support function about `c` along the unit vector `u`: max over the vertices p
    /// of (p − c)·u, m; −∞ for an empty polygon.
    pub fn support(&self, c: &Point2<f64>, u: &Vector2<f64>) -> f64 {
        if self.offsets.is_empty() || self.vertices.len() <= 8 {
            return support(&self.vertices, c, u);
        }
        let a0 = self.normals[0].y.atan2(self.normals[0].x);
        let b = (u.y.atan2(u.x) - a0).rem_euclid(std::f64::consts::TAU);
        let k = self.offsets.partition_point(|&a| a <= b).saturating_sub(1);
        let n = self.vertices.len();
        // Rounding in the angles can put u on the wrong side of a vertex's cone edge:
        // looking at the neighbours as well makes the answer exact.
        [k, k + 1, k + 2]
            .iter()
            .map(|&i| (self.vertices[i % n] - c).dot(u))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Support function of a point set about `c` along the unit vector `u`:
/// max over the points p of (p − c)·u, m. Its sign says on which side of the set's
/// supporting line with outward normal u the point c lies.
pub fn support(points: &[Point2<f64>], c: &Point2<f64>, u: &Vector2<f64>) -> f64 {
    points
        .iter()
        .map(|p| (p - c).dot(u))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Outward unit normals of a counter-clockwise polygon's edges. A two-point
/// polygon (a segment) has both normals of the segment; a single point has none.
pub fn edge_normals(polygon: &[Point2<f64>]) -> Vec<Vector2<f64>> {
    let n = polygon.len();
    if n < 2 {
        return Vec::new();
    }
    let edges = if n == 2 { 1 } else { n };
    let mut normals = Vec::with_capacity(2 * edges);
    for k in 0..edges {
        let e = polygon[(k + 1) % n] - polygon[k];
        if let Some(t) = e.try_normalize(0.0) {
            let outward = Vector2::new(t.y, -t.x);
            normals.push(outward);
            if n == 2 {
                normals.push(-outward);
            }
        }
    }
    normals
}

/// Area (m²) and perimeter (m) of a counter-clockwise polygon.
pub fn area_perimeter(polygon: &[Point2<f64>]) -> (f64, f64) {
    let n = polygon.len();
    let mut area = 0.0;
    let mut perimeter = 0.0;
    for k in 0..n {
        let (a, b) = (polygon[k], polygon[(k + 1) % n]);
        area += 0.5 * a.coords.perp(&b.coords);
        if n > 1 {
            perimeter += (b - a).norm();
        }
    }
    if n == 2 {
        perimeter *= 0.5;
    }
    (area, perimeter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_square_with_interior_and_collinear_points() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(0.5, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.3, 0.4),
            Point2::new(0.0, 1.0),
        ];
        assert_eq!(convex_hull(&pts), vec![0, 1, 3, 5]);
        let poly: Vec<_> = convex_hull(&pts).iter().map(|&i| pts[i]).collect();
        assert_eq!(area_perimeter(&poly), (1.0, 4.0));
        assert_eq!(edge_normals(&poly)[0], Vector2::new(0.0, -1.0));
    }

    #[test]
    fn degenerate_hulls() {
        let p = Point2::new(0.2, 0.3);
        assert_eq!(convex_hull(&[p, p]), vec![0]);
        let line = [
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 2.0),
            Point2::new(1.0, 1.0),
        ];
        assert_eq!(convex_hull(&line), vec![0, 1]);
        assert_eq!(edge_normals(&[line[0], line[1]]).len(), 2);
        assert!(convex_hull(&[]).is_empty());
    }

    #[test]
    fn fast_support_matches_brute_force() {
        let ring: Vec<Point2<f64>> = (0..40)
            .map(|i| {
                let t = i as f64 / 40.0 * std::f64::consts::TAU;
                Point2::new(2.0 * t.cos() + 0.3, t.sin() - 0.1)
            })
            .collect();
        let poly = ConvexPolygon::new(convex_hull(&ring).iter().map(|&i| ring[i]).collect());
        assert_eq!(poly.vertices().len(), 40);
        let c = Point2::new(0.1, 0.2);
        for k in 0..720 {
            let t = k as f64 / 720.0 * std::f64::consts::TAU;
            let u = Vector2::new(t.cos(), t.sin());
            assert_eq!(
                poly.support(&c, &u),
                support(poly.vertices(), &c, &u),
                "direction {k}"
            );
        }
        for &n in poly.normals() {
            assert_eq!(poly.support(&c, &n), support(poly.vertices(), &c, &n));
        }
    }

    #[test]
    fn filter_keeps_every_hull_vertex() {
        // A deterministic cloud: points on a spiral plus a dense interior.
        let pts: Vec<Point2<f64>> = (0..500)
            .map(|i| {
                let t = i as f64 * 2.399_963;
                let r = ((i * 7919) % 500) as f64 / 500.0;
                Point2::new(r * t.cos(), 0.6 * r * t.sin())
            })
            .collect();
        let full = convex_hull(&pts);
        let cand = hull_candidates(&pts);
        assert!(
            cand.len() < pts.len() / 2,
            "filter dropped too little: {}",
            cand.len()
        );
        let sub: Vec<Point2<f64>> = cand.iter().map(|&i| pts[i]).collect();
        let mut via: Vec<usize> = convex_hull(&sub).into_iter().map(|k| cand[k]).collect();
        let mut expect = full.clone();
        via.sort();
        expect.sort();
        assert_eq!(via, expect);
    }
}
