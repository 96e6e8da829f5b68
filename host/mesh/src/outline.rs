//! The cut line: the sew line offset outward by the seam allowance.
//!
//! Each edge of the (counter-clockwise) sew polygon is moved outward along its
//! right-hand normal n = (e_y, −e_x) by the allowance a. At a convex corner with
//! turning angle θ the two offset edges meet at the mitre point
//! v + a·b/cos(θ/2) (b the unit bisector of the two normals); when that point is
//! farther than `miter_limit`·a from v the mitre is clipped by the line
//! (p − v)·b = `miter_limit`·a, leaving a short straight corner instead of a
//! spike. At a concave corner the raw offset is v + a·n₁, v, v + a·n₂: a small
//! inverted loop that the clean-up removes — this stays correct when the edges
//! are shorter than the allowance, where intersecting neighbouring offset lines
//! would not.
//!
//! Clean-up: the raw offset curve may cross itself (concave corners, short
//! edges, narrow slots closing up). The cut line is the outer boundary of the
//! region the raw curve winds around, traced from its leftmost vertex and, at
//! every crossing, leaving along the branch that turns most to the right (the
//! exterior stays on the right of a counter-clockwise walk). The curve is split
//! wherever a segment crosses another, ends on it or overlaps it collinearly,
//! and all nodes within a rounding tolerance of one point are one meeting of
//! branches: on axis-aligned outlines (voxel panels) several branches meet at
//! one point and offset edges coincide, which pairwise crossings miss. A cavity that the
//! offset closes off (a C-shape with a mouth narrower than 2a) is therefore
//! left inside the cut line.

use super::polygon::{contains, cross, is_simple, segment_intersection, signed_area};
use nalgebra::{Point2, Vector2};

/// Why an outline could not be offset.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OutlineError {
    /// Fewer than three distinct vertices.
    #[error("outline has {0} distinct vertices, needs at least 3")]
    TooFewVertices(usize),
    /// The sew line crosses itself.
    #[error("outline crosses itself")]
    NotSimple,
    /// A non-finite coordinate or a non-positive allowance.
    #[error("invalid input: {0}")]
    Invalid(&'static str),
    /// The clean-up walk did not close into a simple loop around the outline.
    #[error("offset clean-up failed: {0}")]
    CleanupFailed(&'static str),
}

/// Drops consecutive duplicate vertices (closer than `tol`), including the
/// closing pair.
pub fn dedup_loop(poly: &[Point2<f64>], tol: f64) -> Vec<Point2<f64>> {
    let mut out: Vec<Point2<f64>> = Vec::with_capacity(poly.len());
    for p in poly {
        if out.last().is_none_or(|q| (p - q).norm() > tol) {
            out.push(*p);
        }
    }
    while out.len() > 1 && (out[0] - out[out.len() - 1]).norm() <= tol {
        out.pop();
    }
    out
}

fn right_normal(e: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(e.y, -e.x)
}

/// The raw (uncleaned) offset of a counter-clockwise loop.
fn raw_offset(poly: &[Point2<f64>], a: f64, miter_limit: f64) -> Vec<Point2<f64>> {
    let n = poly.len();
    let mut out = Vec::with_capacity(3 * n);
    for i in 0..n {
        let v = poly[i];
        let e1 = (v - poly[(i + n - 1) % n]).normalize();
        let e2 = (poly[(i + 1) % n] - v).normalize();
        let (n1, n2) = (right_normal(&e1), right_normal(&e2));
        let c = cross(&e1, &e2);
        let d = e1.dot(&e2);
        if c.abs() < 1e-12 && d > 0.0 {
            out.push(v + n1 * a);
        } else if c > 0.0 || c.abs() < 1e-12 {
            let b = (n1 + n2).try_normalize(1e-9).unwrap_or(e1);
            let cos_half = n1.dot(&b);
            if cos_half * miter_limit > 1.0 {
                out.push(v + b * (a / cos_half));
            } else {
                let clip = miter_limit * a;
                let t1 = (clip - a * n1.dot(&b)) / e1.dot(&b);
                let t2 = (clip - a * n2.dot(&b)) / (-e2.dot(&b));
                out.push(v + n1 * a + e1 * t1);
                out.push(v + n2 * a - e2 * t2);
            }
        } else {
            out.push(v + n1 * a);
            out.push(v);
            out.push(v + n2 * a);
        }
    }
    out
}

/// A vertex of the subdivided raw curve: a raw vertex or a point where another
/// part of the curve crosses, touches or overlaps it.
struct Node {
    p: Point2<f64>,
    next: usize,
}

/// Splits the raw curve wherever another of its segments crosses it or ends on
/// it (collinear overlaps included), so that every meeting of branches is a
/// set of nodes at one position.
fn subdivide(raw: &[Point2<f64>]) -> Vec<Node> {
    let m = raw.len();
    let mut on_segment: Vec<Vec<(f64, Point2<f64>)>> = vec![Vec::new(); m];
    for j in 0..m {
        let (a, b) = (raw[j], raw[(j + 1) % m]);
        for k in j + 2..m {
            if j == 0 && k == m - 1 {
                continue;
            }
            let (c, d) = (raw[k], raw[(k + 1) % m]);
            if let Some((t, u)) = segment_intersection(&a, &b, &c, &d) {
                if t < 1.0 && u < 1.0 {
                    let x = a + (b - a) * t;
                    on_segment[j].push((t, x));
                    on_segment[k].push((u, x));
                }
            } else {
                // Collinear overlap: split each segment where the other ends.
                for (seg, p, q, others) in [(j, a, b, [c, d]), (k, c, d, [a, b])] {
                    let e = q - p;
                    let l2 = e.norm_squared();
                    if l2 == 0.0 {
                        continue;
                    }
                    for o in others {
                        let t = (o - p).dot(&e) / l2;
                        if t > 0.0 && t < 1.0 && cross(&e, &(o - p)).abs() <= 1e-12 * l2 {
                            on_segment[seg].push((t, o));
                        }
                    }
                }
            }
        }
    }
    let mut points = Vec::with_capacity(m);
    for (j, list) in on_segment.iter_mut().enumerate() {
        list.sort_by(|x, y| x.0.total_cmp(&y.0));
        points.push(raw[j]);
        points.extend(list.iter().map(|&(_, x)| x));
    }
    let n = points.len();
    points
        .into_iter()
        .enumerate()
        .map(|(i, p)| Node {
            p,
            next: (i + 1) % n,
        })
        .collect()
}

/// Direction from node `from` to the first later node farther than `tol`.
fn leaving_direction(nodes: &[Node], from: usize, tol: f64) -> Option<Vector2<f64>> {
    let mut k = nodes[from].next;
    for _ in 0..nodes.len() {
        let d = nodes[k].p - nodes[from].p;
        if d.amax() > tol {
            return Some(d);
        }
        k = nodes[k].next;
    }
    None
}

/// Traces the outer boundary of the subdivided curve (see the module doc).
/// Nodes closer than `tol` are one meeting point of the branches through it.
fn outer_boundary(nodes: &[Node], tol: f64) -> Result<Vec<Point2<f64>>, OutlineError> {
    let start = (0..nodes.len())
        .min_by(|&i, &j| {
            (nodes[i].p.x, nodes[i].p.y)
                .partial_cmp(&(nodes[j].p.x, nodes[j].p.y))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .ok_or(OutlineError::CleanupFailed("empty curve"))?;
    let at = |p: &Point2<f64>| -> Vec<usize> {
        (0..nodes.len())
            .filter(|&i| (nodes[i].p - p).amax() <= tol)
            .collect()
    };
    let start_group = at(&nodes[start].p);
    let mut out = vec![nodes[start].p];
    let mut incoming = Vector2::new(0.0, -1.0);
    let mut current = start;
    for step in 0..2 * nodes.len() + 2 {
        if step > 0 && start_group.contains(&current) {
            return Ok(out);
        }
        let node = &nodes[current];
        let turn = |from: usize| {
            leaving_direction(nodes, from, tol)
                .map(|d| {
                    // Turning back (±π, the sign of a zero cross product being
                    // arbitrary) is the leftmost choice, never the rightmost.
                    let t = cross(&incoming, &d).atan2(incoming.dot(&d));
                    if t <= -std::f64::consts::PI + 1e-12 {
                        std::f64::consts::PI
                    } else {
                        t
                    }
                })
                .unwrap_or(f64::INFINITY)
        };
        let choice = at(&node.p)
            .into_iter()
            .min_by(|&i, &j| turn(i).total_cmp(&turn(j)))
            .unwrap_or(current);
        if (node.p - out[out.len() - 1]).amax() > tol {
            out.push(node.p);
        }
        incoming = leaving_direction(nodes, choice, tol)
            .ok_or(OutlineError::CleanupFailed("degenerate curve"))?;
        current = nodes[choice].next;
        while (nodes[current].p - node.p).amax() <= tol && current != choice {
            current = nodes[current].next;
        }
    }
    Err(OutlineError::CleanupFailed(
        "walk did not return to its start",
    ))
}

/// Removes vertices whose two edges are collinear and point the same way.
fn drop_collinear(poly: Vec<Point2<f64>>, tol: f64) -> Vec<Point2<f64>> {
    let n = poly.len();
    if n < 4 {
        return poly;
    }
    let keep: Vec<bool> = (0..n)
        .map(|i| {
            let (p, v, q) = (poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]);
            let (e1, e2) = (v - p, q - v);
            cross(&e1, &e2).abs() > tol * e1.norm().max(e2.norm()) || e1.dot(&e2) < 0.0
        })
        .collect();
    poly.into_iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(p))
        .collect()
}

/// The cut line around the sew polygon `sew` at `allowance` (same unit as the
/// coordinates), with mitres longer than `miter_limit`·allowance clipped.
/// Returns a simple counter-clockwise polygon whatever the orientation of `sew`.
pub fn offset_outward(
    sew: &[Point2<f64>],
    allowance: f64,
    miter_limit: f64,
) -> Result<Vec<Point2<f64>>, OutlineError> {
    if !(allowance > 0.0 && allowance.is_finite()) {
        return Err(OutlineError::Invalid("seam allowance must be positive"));
    }
    if !(miter_limit >= 1.0 && miter_limit.is_finite()) {
        return Err(OutlineError::Invalid("mitre limit must be at least 1"));
    }
    if sew.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return Err(OutlineError::Invalid("non-finite coordinate"));
    }
    let scale = sew
        .iter()
        .map(|p| p.coords.amax())
        .fold(allowance, f64::max);
    let mut poly = dedup_loop(sew, 1e-12 * scale);
    if poly.len() < 3 {
        return Err(OutlineError::TooFewVertices(poly.len()));
    }
    if !is_simple(&poly) {
        return Err(OutlineError::NotSimple);
    }
    if signed_area(&poly) < 0.0 {
        poly.reverse();
    }
    let raw = raw_offset(&poly, allowance, miter_limit);
    let nodes = subdivide(&raw);
    let cut = outer_boundary(&nodes, 1e-12 * scale)?;
    let cut = drop_collinear(dedup_loop(&cut, 1e-12 * scale), 1e-12);
    if cut.len() < 3 || signed_area(&cut) <= signed_area(&poly) {
        return Err(OutlineError::CleanupFailed(
            "result does not enclose the outline",
        ));
    }
    if !poly.iter().all(|p| contains(&cut, p)) {
        return Err(OutlineError::CleanupFailed(
            "outline pokes through the cut line",
        ));
    }
    Ok(cut)
}

#[cfg(test)]
mod tests;
