//! Slits: parts of a flat panel's outline lying on each other.
//!
//! A panel that wraps around a concave corner or edge of a flat-faced part can
//! flatten with two stretches of its outline on one line from either side: the
//! outline runs into the corner and back along itself. A flattening that keeps
//! lengths and angles keeps the 3-D angles of the panel's triangles, and on exact
//! flat faces those add up to exactly a full turn around the points of such a
//! slit (the corner's total angle is more than 2π; the neighbouring panel holds
//! the rest), so the sides are 1e-13 m apart: not crossing, the outline still
//! tests simple. Any change of the rest shape that turns one side toward the
//! other makes them cross, so the optimizer's outline check refuses every step
//! along a direction that does that for one slit, and with a slit or two on a
//! panel that is almost every direction: the optimizer stops before its first
//! iteration.
//!
//! The clearance of outline vertex vᵢ is its distance to the nearest outline
//! segment not ending at it, over the length of the shorter outline edge at vᵢ,
//! c(vᵢ) = min_j dist(vᵢ, [v_j, v_j+1]) / min(|vᵢ − vᵢ₋₁|, |vᵢ₊₁ − vᵢ|). Where the
//! outline turns by a corner angle φ at vᵢ₋₁ the segment before it is at
//! c ≤ |sin φ|, so c < [`MIN_CLEARANCE`] (0.02) is a corner within about 1.1° of
//! folding back (φ near 0 or 2π) or two far parts of the outline within 2 % of an
//! edge of touching. A panel is kept free of such vertices: [`openings`] hands
//! every triangle of the panel that has an outline edge at a slit vertex to the
//! panel across that edge, which moves the outline one triangle inward on both
//! sides of the slit and opens it by about two triangle heights; the panel stage
//! flattens both panels again.

use super::disk::RegionTopology;
use super::seams::local_index;
use formwork_mesh::TriMesh;

/// Smallest clearance c(v) (distance over the local edge length, see the module
/// doc) a flat panel's outline keeps at every vertex; dimensionless.
pub const MIN_CLEARANCE: f64 = 0.02;

/// Distance from `p` to the segment [a, b].
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// For every vertex of the closed outline `poly` (flat, m), whether its clearance
/// (module doc) is below [`MIN_CLEARANCE`].
pub fn slit_vertices(poly: &[[f64; 2]]) -> Vec<bool> {
    let n = poly.len();
    let len = |i: usize| {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        (b[0] - a[0]).hypot(b[1] - a[1])
    };
    (0..n)
        .map(|i| {
            if n < 4 {
                return false;
            }
            let local = len(i).min(len((i + n - 1) % n));
            let prev = (i + n - 1) % n;
            (0..n).filter(|&j| j != i && j != prev).any(|j| {
                segment_distance(poly[i], poly[j], poly[(j + 1) % n]) < MIN_CLEARANCE * local
            })
        })
        .collect()
}

/// Triangles to move out of region `region` (topology `top`, flattening `uv`
/// indexed like `top.vertices`) to open its slits: every face of the region with
/// an outline edge at a slit vertex ([`slit_vertices`]), with the region across
/// that edge (a face with two such edges goes across the first). Outline edges on
/// the open edge of the mesh have no region across and give nothing.
pub fn openings(
    mesh: &TriMesh,
    labels: &[usize],
    region: usize,
    top: &RegionTopology,
    uv: &[[f64; 2]],
) -> Vec<(usize, usize)> {
    let Some(outline) = top.loops.first() else {
        return Vec::new();
    };
    let poly: Vec<[f64; 2]> = outline
        .iter()
        .map(|e| uv[local_index(top, e.from)])
        .collect();
    let slit = slit_vertices(&poly);
    let n = outline.len();
    let mut moves: Vec<(usize, usize)> = Vec::new();
    for (i, e) in outline.iter().enumerate() {
        if !(slit[i] || slit[(i + 1) % n]) {
            continue;
        }
        let Some(q) = e.across else {
            continue;
        };
        let face = top.faces.iter().copied().find(|&f| {
            let t = mesh.faces[f];
            (0..3).any(|k| t[k] == e.from && t[(k + 1) % 3] == e.to)
        });
        if let Some(f) = face {
            debug_assert_eq!(labels[f], region);
            if !moves.iter().any(|m| m.0 == f) {
                moves.push((f, q));
            }
        }
    }
    // Keep the region from emptying: a region that is all slit is left whole.
    if moves.len() >= top.faces.len() {
        moves.clear();
    }
    moves
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_outline_folding_back_on_itself_has_slit_vertices() {
        // A square with a slit cut in from the middle of its top edge: the outline
        // goes down the slit to (0.5, 0.5) and back up the same line.
        let slit = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.5, 1.0],
            [0.5, 0.5],
            [0.5, 1.0 - 1e-13],
            [0.0, 1.0],
        ];
        let marked = slit_vertices(&slit);
        // The mouth vertices, each on the other side's segment; the tip is half an
        // edge from everything else.
        assert!(marked[3] && marked[5], "{marked:?}");
        assert!(!marked[0] && !marked[1], "{marked:?}");
        // The same slit opened to a notch 0.1 wide is clear.
        let notch = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.55, 1.0],
            [0.5, 0.5],
            [0.45, 1.0],
            [0.0, 1.0],
        ];
        assert!(slit_vertices(&notch).iter().all(|m| !m));
    }

    #[test]
    fn a_sharp_convex_corner_is_not_a_slit() {
        // A thin wedge with a 5° tip: clearance sin 5° ≈ 0.087 at its neighbours.
        let t = 5f64.to_radians();
        let wedge = [
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0 * t.cos(), 2.0 * t.sin()],
            [t.cos(), t.sin()],
        ];
        assert!(slit_vertices(&wedge).iter().all(|m| !m));
    }

    #[test]
    fn segment_distances() {
        assert_eq!(segment_distance([0.5, 1.0], [0.0, 0.0], [1.0, 0.0]), 1.0);
        assert_eq!(segment_distance([2.0, 0.0], [0.0, 0.0], [1.0, 0.0]), 1.0);
        assert_eq!(segment_distance([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]), 0.0);
    }
}
