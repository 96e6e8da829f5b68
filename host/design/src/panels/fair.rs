//! Seam fairing: sew lines a pattern maker can follow.
//!
//! A seam side is a polyline of panel vertices in the panel's flat frame (m). Its
//! fairness error at an interior vertex pᵢ is the distance from pᵢ to the local
//! least-squares quadratic through the vertices within `window` steps of it:
//! with tⱼ the signed arc length from pᵢ along the side, x(t) = a + b·t + c·t²
//! (and y alike) minimizes Σⱼ ‖pⱼ − x(tⱼ)‖², and the error is ‖pᵢ − x(0)‖ = ‖pᵢ − a‖.
//! A quadratic reproduces a smooth curve to third order in the spacing, so a
//! smooth seam — straight or curved — scores near 0, while a stair-step along
//! mesh edges scores about half its tooth height. The error of a design is the
//! largest over every seam, both sides, every vertex with at least four vertices
//! in its window (fewer fit a quadratic exactly). The open ends of a seam, where
//! three panels meet, are fixed and are not scored.
//!
//! Fairing moves every scored vertex onto its own fit, one after the other, and
//! repeats until the error is within `tolerance_m`: each pass removes the part
//! of the polyline no local quadratic follows, which is the stair-step, and
//! leaves the curve's own shape. A move that would leave a triangle with less than
//! `min_area_ratio` of its area before fairing (in particular flip it) is
//! halved, and dropped after four halvings, and no vertex ends farther than
//! `max_move_m` from where it started; a panel whose outline would then
//! touch itself keeps its outline as it was. Where a stair-step's tooth is a
//! vertex with one or two thin triangles behind it, that bound holds it short
//! of the curve: fairing lowers the error there but does not reach the
//! tolerance. Only sew lines move, in their panels' flat frames:
//! the 3-D seam (the sewn vertices) is unchanged, and seam equalization
//! ([`super::equalize`]) runs after fairing.

use super::disk::panel_topology;
use super::metrics::is_simple_ccw_polygon;
use crate::model::Design;
use nalgebra::Vector2;
use serde::Serialize;

/// Tunables of [`fair_seams`].
#[derive(Clone, Debug)]
pub struct FairParams {
    /// Vertices on each side of a vertex in its fit (default 3: seven in all).
    pub window: usize,
    /// Fairness error at which fairing stops, m (default 1e-4).
    pub tolerance_m: f64,
    /// Passes at most (default 60).
    pub max_iterations: usize,
    /// Smallest fraction of its area before fairing a triangle may keep
    /// (default 0.25).
    pub min_area_ratio: f64,
    /// Farthest a vertex may end from where it started, m (default 3e-3: the
    /// half-tooth of a stair-step on 6 mm edges; repeated projection onto local
    /// fits otherwise drifts along a curve of varying curvature).
    pub max_move_m: f64,
}

impl Default for FairParams {
    fn default() -> Self {
        Self {
            window: 3,
            tolerance_m: 1e-4,
            max_iterations: 60,
            min_area_ratio: 0.25,
            max_move_m: 3e-3,
        }
    }
}

/// What [`fair_seams`] did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FairReport {
    /// Fairness error before fairing, m.
    pub max_error_before_m: f64,
    /// Fairness error after fairing, m.
    pub max_error_after_m: f64,
    /// Largest flat move of a sew-line vertex, m.
    pub max_move_m: f64,
    /// Passes run.
    pub iterations: usize,
    /// Panels whose outline would have touched itself, left as they were.
    pub panels_kept: usize,
}

/// One seam side: its panel, its vertices in order, and whether it closes.
struct Side<'a> {
    panel: usize,
    vertices: &'a [usize],
    closed: bool,
}

fn sides(design: &Design) -> Vec<Side<'_>> {
    design
        .seams
        .iter()
        .flat_map(|s| {
            (0..2).map(move |k| Side {
                panel: s.panels[k],
                vertices: &s.sides[k],
                closed: s.closed,
            })
        })
        .collect()
}

fn point(design: &Design, panel: usize, v: usize) -> Vector2<f64> {
    Vector2::from(design.panels[panel].vertices_2d[v])
}

/// The local quadratic fit's value at vertex `i` of `side` (module doc), None
/// when fewer than four vertices fall in its window or `i` is an open end.
fn fit_at(design: &Design, side: &Side, i: usize, window: usize) -> Option<Vector2<f64>> {
    let n = side.vertices.len();
    let at = |j: usize| point(design, side.panel, side.vertices[j]);
    // The window as signed offsets from i, clipped at open ends.
    let (lo, hi): (isize, isize) = if side.closed {
        let w = window.min((n.saturating_sub(1)) / 2) as isize;
        (-w, w)
    } else {
        if i == 0 || i + 1 == n {
            return None;
        }
        (-(window.min(i) as isize), window.min(n - 1 - i) as isize)
    };
    if hi - lo + 1 < 4 {
        return None;
    }
    let index = |o: isize| (i as isize + o).rem_euclid(n as isize) as usize;
    // Signed arc length from i, outward both ways.
    let mut t = vec![0.0; (hi - lo + 1) as usize];
    let c = (-lo) as usize;
    for o in 1..=hi {
        let k = c + o as usize;
        t[k] = t[k - 1] + (at(index(o)) - at(index(o - 1))).norm();
    }
    for o in (lo..0).rev() {
        let k = (c as isize + o) as usize;
        t[k] = t[k + 1] - (at(index(o + 1)) - at(index(o))).norm();
    }
    // Normal equations of the quadratic fit in t: M·[a b c] = r for x and y.
    let mut m = nalgebra::Matrix3::zeros();
    let mut rx = nalgebra::Vector3::zeros();
    let mut ry = nalgebra::Vector3::zeros();
    for (k, o) in (lo..=hi).enumerate() {
        let basis = nalgebra::Vector3::new(1.0, t[k], t[k] * t[k]);
        let p = at(index(o));
        m += basis * basis.transpose();
        rx += basis * p.x;
        ry += basis * p.y;
    }
    let lu = m.lu();
    let (cx, cy) = (lu.solve(&rx)?, lu.solve(&ry)?);
    Some(Vector2::new(cx[0], cy[0]))
}

/// The fairness error of `design` (module doc), m; 0 without scored vertices.
pub fn fairness_error(design: &Design) -> f64 {
    fairness_error_with(design, FairParams::default().window)
}

fn fairness_error_with(design: &Design, window: usize) -> f64 {
    let mut worst = 0.0_f64;
    for side in sides(design) {
        for i in 0..side.vertices.len() {
            if let Some(f) = fit_at(design, &side, i, window) {
                let p = point(design, side.panel, side.vertices[i]);
                worst = worst.max((p - f).norm());
            }
        }
    }
    worst
}

/// Twice the signed area of panel triangle `t` under `uv`.
fn area2(uv: &[[f64; 2]], t: &[usize; 3]) -> f64 {
    let [a, b, c] = t.map(|v| Vector2::from(uv[v]));
    (b - a).perp(&(c - a))
}

/// True when panel `p`'s boundary loops under `uv` are simple polygons (either
/// orientation, as the topology lists them).
fn outline_simple(design: &Design, p: usize, uv: &[[f64; 2]]) -> bool {
    let Ok(topo) = panel_topology(&design.panels[p]) else {
        return false;
    };
    topo.boundary_loops().iter().all(|lp| {
        let mut poly: Vec<Vector2<f64>> = lp.iter().map(|&v| Vector2::from(uv[v])).collect();
        if is_simple_ccw_polygon(&poly) {
            return true;
        }
        poly.reverse();
        is_simple_ccw_polygon(&poly)
    })
}

/// Fairs every seam of `design` (module doc) in place.
pub fn fair_seams(design: &mut Design, params: &FairParams) -> FairReport {
    let before = fairness_error_with(design, params.window);
    let start: Vec<Vec<[f64; 2]>> = design
        .panels
        .iter()
        .map(|p| p.vertices_2d.clone())
        .collect();
    // Incident triangles of every panel vertex, and their areas before fairing.
    let incident: Vec<Vec<Vec<usize>>> = design
        .panels
        .iter()
        .map(|p| {
            let mut inc = vec![Vec::new(); p.vertices_2d.len()];
            for (t, tri) in p.triangles.iter().enumerate() {
                for &v in tri {
                    inc[v].push(t);
                }
            }
            inc
        })
        .collect();
    let area0: Vec<Vec<f64>> = design
        .panels
        .iter()
        .map(|p| {
            p.triangles
                .iter()
                .map(|t| area2(&p.vertices_2d, t))
                .collect()
        })
        .collect();
    let mut report = FairReport {
        max_error_before_m: before,
        ..FairReport::default()
    };
    let mut error = before;
    while error > params.tolerance_m && report.iterations < params.max_iterations {
        report.iterations += 1;
        let moves: Vec<(usize, usize, Vector2<f64>)> = {
            let sides = sides(design);
            sides
                .iter()
                .flat_map(|side| {
                    let d = &*design;
                    (0..side.vertices.len()).filter_map(move |i| {
                        let f = fit_at(d, side, i, params.window)?;
                        Some((side.panel, side.vertices[i], f))
                    })
                })
                .collect()
        };
        let mut moved = false;
        for (p, v, target) in moves {
            let panel = &mut design.panels[p];
            let from = Vector2::from(panel.vertices_2d[v]);
            let origin = Vector2::from(start[p][v]);
            let reach = target - origin;
            let target = if reach.norm() > params.max_move_m {
                origin + reach * (params.max_move_m / reach.norm())
            } else {
                target
            };
            let mut step = target - from;
            for _ in 0..5 {
                panel.vertices_2d[v] = (from + step).into();
                let ok = incident[p][v].iter().all(|&t| {
                    area2(&panel.vertices_2d, &panel.triangles[t])
                        >= params.min_area_ratio * area0[p][t]
                });
                if ok {
                    moved |= step.norm() > 0.0;
                    break;
                }
                panel.vertices_2d[v] = from.into();
                step *= 0.5;
            }
        }
        if !moved {
            break;
        }
        error = fairness_error_with(design, params.window);
    }
    for (p, uv0) in start.iter().enumerate() {
        let uv = design.panels[p].vertices_2d.clone();
        if !outline_simple(design, p, &uv) && outline_simple(design, p, uv0) {
            design.panels[p].vertices_2d = uv0.clone();
            report.panels_kept += 1;
        }
    }
    for (p, uv0) in start.iter().enumerate() {
        for (a, b) in design.panels[p].vertices_2d.iter().zip(uv0) {
            let d = (Vector2::from(*a) - Vector2::from(*b)).norm();
            report.max_move_m = report.max_move_m.max(d);
        }
    }
    report.max_error_after_m = fairness_error_with(design, params.window);
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Panel, Seam, SewnMesh};

    /// Two strips of a (n+1)×3 grid with spacing h, sewn along the middle row,
    /// whose middle row is displaced by `teeth(i)` across the seam.
    fn strips(n: usize, h: f64, teeth: impl Fn(usize) -> f64) -> Design {
        let row = |y: f64, dy: &dyn Fn(usize) -> f64| -> Vec<[f64; 2]> {
            (0..=n).map(|i| [i as f64 * h, y + dy(i)]).collect()
        };
        let zero = |_: usize| 0.0;
        let mut tri = Vec::new();
        for i in 0..n {
            // Rows: bottom 0..=n, top n+1..=2n+1.
            let (a, b, c, d) = (i, i + 1, n + 2 + i, n + 1 + i);
            tri.push([a, b, c]);
            tri.push([a, c, d]);
        }
        let lower: Vec<[f64; 2]> = [row(0.0, &zero), row(h, &teeth)].concat();
        let upper: Vec<[f64; 2]> = [row(h, &teeth), row(2.0 * h, &zero)].concat();
        let m = n + 1;
        let panel = |id: usize, uv: Vec<[f64; 2]>, offset: usize| Panel {
            id,
            vertices_2d: uv,
            triangles: tri.clone(),
            sewn_vertices: (0..2 * m).map(|v| v + offset).collect(),
            sewn_faces: (0..tri.len()).map(|f| f + id * tri.len()).collect(),
        };
        let positions = (0..3 * m)
            .map(|v| [(v % m) as f64 * h, (v / m) as f64 * h, 0.0])
            .collect();
        Design {
            mesh: SewnMesh {
                positions,
                faces: Vec::new(),
            },
            panels: vec![panel(0, lower, 0), panel(1, upper, m)],
            seams: vec![Seam {
                id: 0,
                panels: [0, 1],
                sides: [(m..2 * m).collect(), (0..m).collect()],
                sewn_vertices: (m..2 * m).collect(),
                closed: false,
            }],
            orientation: None,
            supports: Default::default(),
        }
    }

    #[test]
    fn a_circular_arc_is_already_fair() {
        // A seam bent on a 0.3 m radius at 10 mm spacing.
        let r = 0.3;
        let d = strips(30, 0.01, |i| {
            let x = i as f64 * 0.01 - 0.15;
            r - (r * r - x * x).sqrt()
        });
        let e = fairness_error(&d);
        assert!(e < 1e-5, "{e}");
    }

    #[test]
    fn a_stair_step_is_faired_to_the_tolerance_without_flips() {
        // 4 mm teeth on every other vertex, 10 mm spacing.
        let mut d = strips(30, 0.01, |i| if i % 2 == 1 { 0.004 } else { 0.0 });
        let before = fairness_error(&d);
        assert!(before > 1.5e-3, "{before}");
        let r = fair_seams(&mut d, &FairParams::default());
        assert_eq!(r.max_error_before_m, before);
        assert!(r.max_error_after_m <= 1e-4, "{r:?}");
        assert_eq!(r.max_error_after_m, fairness_error(&d));
        assert!(r.max_move_m <= FairParams::default().max_move_m, "{r:?}");
        for p in &d.panels {
            for t in &p.triangles {
                assert!(area2(&p.vertices_2d, t) > 0.0);
            }
        }
        // The open ends, where three panels would meet, did not move.
        for (k, side) in d.seams[0].sides.iter().enumerate() {
            let p = &d.panels[d.seams[0].panels[k]];
            let (first, last) = (side[0], side[side.len() - 1]);
            assert_eq!(p.vertices_2d[first], [0.0, 0.01]);
            assert_eq!(p.vertices_2d[last][1], 0.01);
        }
    }

    #[test]
    fn a_move_that_would_shrink_a_triangle_too_far_is_held_back() {
        let teeth = |i: usize| if i % 2 == 1 { 0.006 } else { 0.0 };
        let start = strips(30, 0.01, teeth);
        let mut d = start.clone();
        // The full move onto the fit takes a fifth off the triangles below a
        // tooth; a 5 % bound holds it to a fraction of that.
        let params = FairParams {
            min_area_ratio: 0.95,
            ..FairParams::default()
        };
        let r = fair_seams(&mut d, &params);
        let free = fair_seams(&mut start.clone(), &FairParams::default());
        for (panel, panel0) in d.panels.iter().zip(&start.panels) {
            for (tri, tri0) in panel.triangles.iter().zip(&panel0.triangles) {
                let a0 = area2(&panel0.vertices_2d, tri0);
                assert!(area2(&panel.vertices_2d, tri) >= 0.95 * a0 - 1e-15, "{r:?}");
            }
        }
        assert!(r.max_error_after_m < r.max_error_before_m, "{r:?}");
        assert!(
            r.max_error_after_m > free.max_error_after_m,
            "{r:?} {free:?}"
        );
    }
}
