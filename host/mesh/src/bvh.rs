//! Bounding-volume hierarchy over the faces of a [`TriMesh`]: closest point on the
//! surface and segment intersection.
//!
//! Axis-aligned boxes, split at the median face centroid along the box's longest
//! axis, at most [`LEAF_SIZE`] faces per leaf. The tree stores face indices only; every
//! query takes the mesh it was built from (positions must not have moved since).

use super::TriMesh;
use nalgebra::{Point3, Vector3};

/// Largest number of faces in a leaf.
pub const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Point3<f64>,
    hi: Point3<f64>,
    /// Leaf: first index into `order`; inner: index of the left child (right = left + 1).
    start: u32,
    /// Faces in a leaf; 0 for an inner node.
    count: u32,
}

/// The closest surface point to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    /// Face that holds the point.
    pub face: usize,
    /// The point on the surface, m.
    pub point: Point3<f64>,
    /// Its barycentric coordinates on `face` (sum to 1, each in [0, 1]).
    pub bary: [f64; 3],
    /// Euclidean distance from the query point, m.
    pub distance: f64,
}

/// A BVH over the faces of one mesh.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

impl Bvh {
    /// Build the hierarchy over all faces of `mesh` (O(F log F)).
    pub fn new(mesh: &TriMesh) -> Self {
        let nf = mesh.faces.len();
        let mut order: Vec<u32> = (0..nf as u32).collect();
        let centroids: Vec<Point3<f64>> = (0..nf)
            .map(|f| {
                let [a, b, c] = mesh.corners(f);
                Point3::from((a.coords + b.coords + c.coords) / 3.0)
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * nf / LEAF_SIZE + 1);
        nodes.push(Node {
            lo: Point3::origin(),
            hi: Point3::origin(),
            start: 0,
            count: 0,
        });
        if nf > 0 {
            build(mesh, &centroids, &mut order, 0, nf, 0, &mut nodes);
        }
        Self { nodes, order }
    }

    /// The point of `mesh` nearest to `p`. Returns `None` only for a mesh without faces.
    pub fn closest_point(&self, mesh: &TriMesh, p: &Point3<f64>) -> Option<Closest> {
        if self.order.is_empty() {
            return None;
        }
        let mut best = f64::INFINITY;
        let mut found = (0usize, *p, [1.0, 0.0, 0.0]);
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if box_distance2(node, p) >= best {
                continue;
            }
            if node.count > 0 {
                for &f in &self.order[node.start as usize..(node.start + node.count) as usize] {
                    let [a, b, c] = mesh.corners(f as usize);
                    let (q, bary) = closest_on_triangle(p, &a, &b, &c);
                    let d2 = (q - p).norm_squared();
                    if d2 < best {
                        best = d2;
                        found = (f as usize, q, bary);
                    }
                }
                continue;
            }
            let (l, r) = (node.start, node.start + 1);
            let dl = box_distance2(&self.nodes[l as usize], p);
            let dr = box_distance2(&self.nodes[r as usize], p);
            // Visit the nearer child first: push it last.
            if dl < dr {
                stack.extend([r, l]);
            } else {
                stack.extend([l, r]);
            }
        }
        Some(Closest {
            face: found.0,
            point: found.1,
            bary: found.2,
            distance: best.sqrt(),
        })
    }

    /// True when the closed segment from `a` to `b` touches any face of `mesh`.
    pub fn intersects_segment(&self, mesh: &TriMesh, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        self.first_hit_segment(mesh, a, b).is_some()
    }

    /// The first face hit walking from `a` to `b`, with its segment parameter
    /// t ∈ [0, 1] (hit point a + t·(b − a)).
    pub fn first_hit_segment(
        &self,
        mesh: &TriMesh,
        a: &Point3<f64>,
        b: &Point3<f64>,
    ) -> Option<(usize, f64)> {
        if self.order.is_empty() {
            return None;
        }
        let d = b - a;
        let inv = Vector3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let mut best: Option<(usize, f64)> = None;
        let mut stack: Vec<u32> = vec![0];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let tmax = best.map_or(1.0, |(_, t)| t);
            if !segment_hits_box(node, a, &inv, tmax) {
                continue;
            }
            if node.count == 0 {
                stack.extend([node.start, node.start + 1]);
                continue;
            }
            for &f in &self.order[node.start as usize..(node.start + node.count) as usize] {
                let [p, q, r] = mesh.corners(f as usize);
                if let Some(t) = segment_triangle(a, &d, &p, &q, &r) {
                    if t <= tmax && best.is_none_or(|(_, bt)| t < bt) {
                        best = Some((f as usize, t));
                    }
                }
            }
        }
        best
    }
}

fn build(
    mesh: &TriMesh,
    centroids: &[Point3<f64>],
    order: &mut [u32],
    start: usize,
    end: usize,
    node: usize,
    nodes: &mut Vec<Node>,
) {
    let mut lo = Point3::from([f64::INFINITY; 3]);
    let mut hi = Point3::from([f64::NEG_INFINITY; 3]);
    let mut clo = lo;
    let mut chi = hi;
    for &f in &order[start..end] {
        for p in mesh.corners(f as usize) {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        let c = centroids[f as usize];
        clo = clo.inf(&c);
        chi = chi.sup(&c);
    }
    nodes[node].lo = lo;
    nodes[node].hi = hi;
    let n = end - start;
    let ext = chi - clo;
    if n <= LEAF_SIZE || ext.max() <= 0.0 {
        nodes[node].start = start as u32;
        nodes[node].count = n as u32;
        return;
    }
    let axis = ext.imax();
    let mid = n / 2;
    order[start..end].select_nth_unstable_by(mid, |&x, &y| {
        centroids[x as usize][axis].total_cmp(&centroids[y as usize][axis])
    });
    let left = nodes.len();
    let blank = nodes[node];
    nodes.push(blank);
    nodes.push(blank);
    nodes[node].start = left as u32;
    nodes[node].count = 0;
    build(mesh, centroids, order, start, start + mid, left, nodes);
    build(mesh, centroids, order, start + mid, end, left + 1, nodes);
}

fn box_distance2(n: &Node, p: &Point3<f64>) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let e = (n.lo[k] - p[k]).max(0.0).max(p[k] - n.hi[k]);
        d2 += e * e;
    }
    d2
}

/// Slab test of the segment a + t·d, t ∈ [0, tmax] against the node's box.
fn segment_hits_box(n: &Node, a: &Point3<f64>, inv: &Vector3<f64>, tmax: f64) -> bool {
    let (mut t0, mut t1) = (0.0f64, tmax);
    for k in 0..3 {
        let (mut near, mut far) = ((n.lo[k] - a[k]) * inv[k], (n.hi[k] - a[k]) * inv[k]);
        if near > far {
            std::mem::swap(&mut near, &mut far);
        }
        // NaN (0 · ∞ for a segment lying in a slab face) must not reject the box.
        if near.is_nan() || far.is_nan() {
            if a[k] < n.lo[k] || a[k] > n.hi[k] {
                return false;
            }
            continue;
        }
        t0 = t0.max(near);
        t1 = t1.min(far);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Möller–Trumbore: the parameter t ∈ [0, 1] where a + t·d crosses triangle (p, q, r).
fn segment_triangle(
    a: &Point3<f64>,
    d: &Vector3<f64>,
    p: &Point3<f64>,
    q: &Point3<f64>,
    r: &Point3<f64>,
) -> Option<f64> {
    let (e1, e2) = (q - p, r - p);
    let h = d.cross(&e2);
    let det = e1.dot(&h);
    let scale = e1.norm() * e2.norm() * d.norm();
    if det.abs() <= 1e-14 * scale {
        return None;
    }
    let s = a - p;
    let u = s.dot(&h) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = s.cross(&e1);
    let v = d.dot(&qv) / det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(&qv) / det;
    (0.0..=1.0).contains(&t).then_some(t)
}

/// Closest point to `p` on triangle (a, b, c) and its barycentric coordinates, by the
/// Voronoi region of p: a vertex, an edge or the interior.
pub fn closest_on_triangle(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> (Point3<f64>, [f64; 3]) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, [1.0, 0.0, 0.0]);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, [1.0 - v, v, 0.0]);
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, [0.0, 1.0 - w, w]);
    }
    let denom = va + vb + vc;
    if denom.abs() < f64::MIN_POSITIVE {
        // Degenerate (zero-area) triangle: fall back to the nearest corner.
        let best = [
            (*a, [1.0, 0.0, 0.0]),
            (*b, [0.0, 1.0, 0.0]),
            (*c, [0.0, 0.0, 1.0]),
        ]
        .into_iter()
        .min_by(|x, y| {
            (x.0 - p)
                .norm_squared()
                .total_cmp(&(y.0 - p).norm_squared())
        });
        return best.unwrap_or((*a, [1.0, 0.0, 0.0]));
    }
    let (v, w) = (vb / denom, vc / denom);
    (a + ab * v + ac * w, [1.0 - v - w, v, w])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{cuboid, icosphere, torus};

    /// A small deterministic generator (xorshift) so the tests need no crate.
    fn rng(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    fn brute(mesh: &TriMesh, p: &Point3<f64>) -> f64 {
        (0..mesh.faces.len())
            .map(|f| {
                let [a, b, c] = mesh.corners(f);
                (closest_on_triangle(p, &a, &b, &c).0 - p).norm()
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn closest_point_matches_brute_force() {
        let mesh = torus(0.4, 0.15, 24, 12);
        let bvh = Bvh::new(&mesh);
        let mut s = 0x9e3779b97f4a7c15;
        for _ in 0..500 {
            let p = Point3::new(rng(&mut s) - 0.5, rng(&mut s) - 0.5, rng(&mut s) - 0.5) * 1.5;
            let c = bvh.closest_point(&mesh, &p).unwrap();
            assert!((c.distance - brute(&mesh, &p)).abs() < 1e-12);
            let [a, b, cc] = mesh.corners(c.face);
            let rebuilt = a.coords * c.bary[0] + b.coords * c.bary[1] + cc.coords * c.bary[2];
            assert!((rebuilt - c.point.coords).norm() < 1e-12);
            assert!(c.bary.iter().all(|&w| (-1e-12..=1.0 + 1e-12).contains(&w)));
        }
    }

    #[test]
    fn closest_point_on_sphere_is_radial() {
        let mesh = icosphere(1.0, 4);
        let bvh = Bvh::new(&mesh);
        let p = Point3::new(3.0, 0.0, 0.0);
        let c = bvh.closest_point(&mesh, &p).unwrap();
        assert!((c.distance - 2.0).abs() < 2e-3);
    }

    #[test]
    fn segment_through_box_hits_and_beside_misses() {
        let mesh = cuboid(Vector3::new(1.0, 1.0, 1.0));
        let bvh = Bvh::new(&mesh);
        let (a, b) = (Point3::new(0.1, 0.2, 2.0), Point3::new(0.1, 0.2, -2.0));
        let (f, t) = bvh.first_hit_segment(&mesh, &a, &b).unwrap();
        assert!((t - 0.375).abs() < 1e-12);
        assert!(mesh.face_normal(f).z > 0.99);
        assert!(!bvh.intersects_segment(
            &mesh,
            &Point3::new(0.7, 0.0, 2.0),
            &Point3::new(0.7, 0.0, -2.0)
        ));
        assert!(!bvh.intersects_segment(&mesh, &a, &Point3::new(0.1, 0.2, 0.6)));
        // A vertical segment (zero x and y components) exercises the slab test's 0·∞ case.
        assert!(bvh.intersects_segment(
            &mesh,
            &Point3::new(0.5, 0.5, 2.0),
            &Point3::new(0.5, 0.5, 0.0)
        ));
    }
}
