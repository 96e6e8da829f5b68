//! The local passes of the remeshing loop (steps 1–3 of [`super`], and the final
//! passes' angle flips and sliver collapses): each walks the working mesh once and
//! returns how many operations it made.

use super::work::Work;

/// Split edges longer than `hi` at their midpoints until none is left (bounded).
pub(super) fn split_long(w: &mut Work, hi: f64) -> usize {
    let mut total = 0;
    for _ in 0..64 {
        let mut n = 0;
        for (a, b) in w.edges() {
            if w.has_edge(a, b) && w.len(a, b) > hi {
                let m = nalgebra::center(&w.pos[a as usize], &w.pos[b as usize]);
                w.split(a, b, m);
                n += 1;
            }
        }
        total += n;
        if n == 0 {
            break;
        }
    }
    total
}

/// Collapse edges shorter than `lo` where allowed, never creating edges over `hi`.
pub(super) fn collapse_short(w: &mut Work, lo: f64, hi: f64) -> usize {
    let mut total = 0;
    for _ in 0..16 {
        let mut n = 0;
        for (a, b) in w.edges() {
            if !w.has_edge(a, b) || w.len(a, b) >= lo {
                continue;
            }
            // Remove the less constrained end; if equal, try both directions.
            let (ka, kb) = (w.kind[a as usize], w.kind[b as usize]);
            let order = if ka < kb {
                [(a, b), (b, a)]
            } else if kb < ka {
                [(b, a), (a, b)]
            } else {
                [(a, b), (b, a)]
            };
            for (x, y) in order {
                if w.can_collapse(x, y, hi) {
                    if w.kind[x as usize] == w.kind[y as usize] {
                        // Equal constraints: meet in the middle.
                        let m = nalgebra::center(&w.pos[x as usize], &w.pos[y as usize]);
                        let keep = w.pos[y as usize];
                        w.pos[y as usize] = m;
                        if !w.can_collapse(x, y, hi) {
                            w.pos[y as usize] = keep;
                        }
                    }
                    w.collapse(x, y);
                    n += 1;
                    break;
                }
            }
        }
        total += n;
        if n == 0 {
            break;
        }
    }
    total
}

pub(super) fn target_valence(w: &Work, v: u32) -> i64 {
    if w.is_boundary_vertex(v) {
        4
    } else {
        6
    }
}

/// Flip interior non-feature edges where the summed valence deviation drops.
pub(super) fn equalize_valences(w: &mut Work) -> usize {
    let mut n = 0;
    for (a, b) in w.edges() {
        if !w.has_edge(a, b) || w.is_boundary_edge(a, b) {
            continue;
        }
        let Some((c, d)) = w.can_flip(a, b, 0.5) else {
            continue;
        };
        let val = |v: u32| w.neighbors(v).len() as i64;
        let (va, vb, vc, vd) = (val(a), val(b), val(c), val(d));
        let (ta, tb, tc, td) = (
            target_valence(w, a),
            target_valence(w, b),
            target_valence(w, c),
            target_valence(w, d),
        );
        let before = (va - ta).abs() + (vb - tb).abs() + (vc - tc).abs() + (vd - td).abs();
        let after =
            (va - 1 - ta).abs() + (vb - 1 - tb).abs() + (vc + 1 - tc).abs() + (vd + 1 - td).abs();
        if after < before {
            w.flip(a, b, c, d);
            n += 1;
        }
    }
    n
}

/// Smallest angle of triangle (a, b, c), radians.
pub(super) fn min_angle(w: &Work, t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|v| w.pos[v as usize]);
    crate::angle(&a, &b, &c)
        .min(crate::angle(&b, &c, &a))
        .min(crate::angle(&c, &a, &b))
}

/// Flip edges of nearly flat face pairs where that raises the smaller of the two
/// faces' minimum angles (a local Delaunay improvement).
pub(super) fn improve_angles(w: &mut Work) -> usize {
    let mut n = 0;
    for _ in 0..4 {
        let mut pass = 0;
        for (a, b) in w.edges() {
            if !w.has_edge(a, b) || w.is_boundary_edge(a, b) {
                continue;
            }
            let Some((c, d)) = w.can_flip(a, b, 0.94) else {
                continue;
            };
            let before = min_angle(w, [a, b, c]).min(min_angle(w, [b, a, d]));
            let after = min_angle(w, [a, d, c]).min(min_angle(w, [b, c, d]));
            if after > before + 1e-9 {
                w.flip(a, b, c, d);
                pass += 1;
            }
        }
        n += pass;
        if pass == 0 {
            break;
        }
    }
    n
}

/// Faces with a smallest angle below this get their shortest edge collapsed in the
/// final passes when that helps, radians (30°).
pub(super) const QUALITY_ANGLE: f64 = std::f64::consts::PI / 6.0;

/// Collapse the shortest edge of each face whose smallest angle is below `bad`, where
/// that is allowed and raises the smallest angle around the merged vertex.
pub(super) fn collapse_slivers(w: &mut Work, hi: f64, bad: f64) -> usize {
    let mut n = 0;
    for f in 0..w.faces.len() {
        if !w.alive[f] || min_angle(w, w.faces[f]) >= bad {
            continue;
        }
        let t = w.faces[f];
        let (x, y) = (0..3)
            .map(|i| (t[i], t[(i + 1) % 3]))
            .min_by(|p, q| w.len(p.0, p.1).total_cmp(&w.len(q.0, q.1)))
            .unwrap_or((t[0], t[1]));
        for (a, b) in [(x, y), (y, x)] {
            if !w.can_collapse(a, b, hi) {
                continue;
            }
            let before = ring_min_angle(w, a).min(ring_min_angle(w, b));
            let old = w.pos[a as usize];
            w.pos[a as usize] = w.pos[b as usize];
            let after = w.vf[a as usize]
                .iter()
                .chain(&w.vf[b as usize])
                .map(|&g| w.faces[g as usize])
                .filter(|g| !(g.contains(&a) && g.contains(&b)))
                .map(|g| min_angle(w, g))
                .fold(std::f64::consts::PI, f64::min);
            w.pos[a as usize] = old;
            if after > before {
                w.collapse(a, b);
                n += 1;
                break;
            }
        }
    }
    n
}

/// Smallest angle over the faces around v, radians.
pub(super) fn ring_min_angle(w: &Work, v: u32) -> f64 {
    w.vf[v as usize]
        .iter()
        .map(|&f| min_angle(w, w.faces[f as usize]))
        .fold(std::f64::consts::PI, f64::min)
}
