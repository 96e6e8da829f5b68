//! Seam equalization: the constraint gradient against finite differences, the residual
//! and size of the move, quadratic convergence, a collapsing step refused, vertices at a touch held.

use super::*;
use crate::model::Panel;
use crate::panels::seams::max_length_mismatch;
use crate::panels::{make_panels, PanelParams};
use formwork_mesh::primitives::{cuboid_subdivided, icosphere};
use nalgebra::Vector3;

fn box_design() -> Design {
    make_panels(
        &cuboid_subdivided(Vector3::new(0.3, 0.2, 0.15), 4),
        &PanelParams::default(),
    )
    .unwrap()
    .0
}

/// Scales panel `p`'s flat coordinates about its centroid by `1 + e`.
fn grow(design: &mut Design, p: usize, e: f64) {
    let v = &mut design.panels[p].vertices_2d;
    let n = v.len() as f64;
    let c = v
        .iter()
        .fold([0.0, 0.0], |a, q| [a[0] + q[0] / n, a[1] + q[1] / n]);
    for q in v.iter_mut() {
        *q = [
            c[0] + (1.0 + e) * (q[0] - c[0]),
            c[1] + (1.0 + e) * (q[1] - c[1]),
        ];
    }
}

#[test]
fn constraint_gradient_matches_finite_differences() {
    let mut design = make_panels(&icosphere(0.1, 2), &PanelParams::default())
        .unwrap()
        .0;
    grow(&mut design, 0, 0.01);
    let unk = Unknowns::of(&design);
    let u: Vec<[f64; 2]> = unk
        .vars
        .iter()
        .map(|&(p, v)| design.panels[p].vertices_2d[v])
        .collect();
    let rows = jacobian(&u, &unk, &design).unwrap();
    let h = 1e-7;
    let mut worst: f64 = 0.0;
    for (s, row) in rows.iter().enumerate() {
        for &(v, g) in row {
            for d in 0..2 {
                let mut up = u.clone();
                let mut dn = u.clone();
                up[v][d] += h;
                dn[v][d] -= h;
                let fd = (residuals(&up, &unk)[s] - residuals(&dn, &unk)[s]) / (2.0 * h);
                worst = worst.max((fd - g[d]).abs());
            }
        }
    }
    assert!(worst < 1e-6, "largest gradient error {worst:.3e}");
}

#[test]
fn matching_seams_are_left_alone() {
    let mut design = box_design();
    let before = design.clone();
    let r = equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
    assert_eq!(r.iterations, 0);
    assert_eq!(r.max_move_m, 0.0);
    assert_eq!(design, before);
}

/// Residual asserted; and the move is no larger than the obvious fix (shrinking
/// the grown panel back), which is feasible but moves only one side of each seam.
#[test]
fn grown_panel_is_equalized_with_less_than_the_undoing_move() {
    let mut design = box_design();
    let exact = design.clone();
    grow(&mut design, 2, 2e-3);
    let grown = design.clone();
    let before = max_length_mismatch(&design);
    assert!(before > 1e-4, "{before}");
    let r = equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
    let after = max_length_mismatch(&design);
    assert!(after <= 1e-7, "residual {after:.3e} m");
    assert!((r.mismatch_after_m - after).abs() < 1e-15);
    assert!((r.mismatch_before_m - before).abs() < 1e-15);
    design.validate().unwrap();
    let unk = Unknowns::of(&design);
    let norm = |a: &Design, b: &Design| {
        unk.vars
            .iter()
            .map(|&(p, v)| {
                let (x, y) = (a.panels[p].vertices_2d[v], b.panels[p].vertices_2d[v]);
                (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2)
            })
            .sum::<f64>()
            .sqrt()
    };
    let ours = norm(&design, &grown);
    let undo = norm(&exact, &grown);
    eprintln!(
        "mismatch {before:.3e} → {after:.3e} m in {} iterations, move ‖Δu‖ {ours:.3e} m vs undoing {undo:.3e} m, max {:.3e} m",
        r.iterations, r.max_move_m
    );
    assert!(ours < undo, "{ours} ≥ {undo}");
    let largest = unk
        .vars
        .iter()
        .map(|&(p, v)| {
            let (x, y) = (
                design.panels[p].vertices_2d[v],
                grown.panels[p].vertices_2d[v],
            );
            (x[0] - y[0]).hypot(x[1] - y[1])
        })
        .fold(0.0, f64::max);
    assert!((r.max_move_m - largest).abs() < 1e-15);
    for (p, q) in design.panels.iter().zip(&grown.panels) {
        for t in &p.triangles {
            let area = |v: &[[f64; 2]]| {
                let [a, b, c] = t.map(|k| v[k]);
                (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
            };
            assert!(area(&p.vertices_2d) > 0.5 * area(&q.vertices_2d));
        }
    }
}

#[test]
fn curved_panels_converge_quadratically() {
    let mut design = make_panels(&icosphere(0.15, 3), &PanelParams::default())
        .unwrap()
        .0;
    let before = max_length_mismatch(&design);
    let r = equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
    eprintln!(
        "sphere: {before:.3e} → {:.3e} m, {r:?}",
        max_length_mismatch(&design)
    );
    assert!(max_length_mismatch(&design) <= 1e-7);
    assert!(r.iterations <= 6, "{r:?}");
}

#[test]
fn a_step_that_would_collapse_triangles_is_refused_and_nothing_changes() {
    let mut design = box_design();
    grow(&mut design, 1, 1e-3);
    let grown = design.clone();
    let params = EqualizeParams {
        min_area_ratio: 1.5,
        ..EqualizeParams::default()
    };
    let e = equalize_seams(&mut design, &params).unwrap_err();
    assert!(matches!(e, EqualizeError::Flip { .. }), "{e}");
    assert!(e.to_string().contains("would collapse or flip"));
    assert_eq!(design, grown);
}

#[test]
fn measured_seams_are_what_equalization_starts_from() {
    let mut design = box_design();
    grow(&mut design, 0, 0.01);
    let m = measure_seams(&design);
    let r = equalize_seams(&mut design.clone(), &EqualizeParams::default()).unwrap();
    assert!(m.mismatch_before_m > 1e-4, "{m:?}");
    assert_eq!(m.mismatch_before_m, r.mismatch_before_m);
    assert_eq!(m.mismatch_after_m, m.mismatch_before_m);
    assert_eq!((m.seams, m.vertices), (r.seams, r.vertices));
    assert_eq!((m.iterations, m.max_move_m, m.rms_move_m), (0, 0.0, 0.0));
}

/// A ring panel open by `gap` m between its two ends (an annular sector of radius
/// 0.1–0.15 m), its outer arc sewn to a straight strip `extra` m longer: the ends
/// of that arc are sew-line vertices whose lengthening moves them along the arc,
/// into the gap.
fn open_ring(gap: f64, extra: f64) -> Design {
    let (r0, r1, n) = (0.1, 0.15, 24);
    let span = 2.0 * std::f64::consts::PI - gap / r1;
    let mut ring = Panel {
        id: 0,
        ..Panel::default()
    };
    for i in 0..=n {
        let a = span * i as f64 / n as f64;
        for r in [r0, r1] {
            ring.vertices_2d.push([r * a.cos(), r * a.sin()]);
        }
    }
    for i in 0..n {
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        ring.triangles.extend([[a, b, d], [a, d, c]]);
    }
    let outer: Vec<usize> = (0..=n).map(|i| 2 * i + 1).collect();
    let arc = r1 * 2.0 * (span / (2.0 * n as f64)).sin() * n as f64;
    let mut strip = Panel {
        id: 1,
        ..Panel::default()
    };
    let step = (arc + extra) / n as f64;
    for i in 0..=n {
        strip.vertices_2d.push([step * i as f64, 0.0]);
        strip.vertices_2d.push([step * i as f64, -0.05]);
    }
    for i in 0..n {
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        strip.triangles.extend([[a, b, d], [a, d, c]]);
    }
    let side: Vec<usize> = (0..=n).map(|i| 2 * i).collect();
    Design {
        panels: vec![ring, strip],
        seams: vec![crate::model::Seam {
            id: 0,
            panels: [0, 1],
            sides: [outer, side],
            sewn_vertices: (0..=n).collect(),
            closed: false,
        }],
        ..Design::default()
    }
}

/// Whether every panel's outline is a simple counter-clockwise polygon.
fn outlines_simple(design: &Design) -> bool {
    design.panels.iter().all(|p| {
        let poly: Vec<nalgebra::Vector2<f64>> = boundary_loop(p)
            .unwrap()
            .into_iter()
            .map(|k| p.vertices_2d[k].into())
            .collect();
        is_simple_ccw_polygon(&poly)
    })
}

/// Two parts of a panel outline closer than the move that equalizes its seam
/// (the ring's ends 10 µm apart, the arc 1 mm short): the full step pushes one
/// end across the other, an outline the export refuses. The ends are held and
/// the rest of the arc lengthens; with room to move nothing is held.
#[test]
fn a_step_that_would_make_an_outline_cross_itself_holds_the_touching_vertices() {
    let mut design = open_ring(1e-5, 1e-3);
    let start = design.clone();
    assert!(outlines_simple(&design));
    assert!(max_length_mismatch(&design) > 9e-4);
    let r = equalize_seams(&mut design, &EqualizeParams::default()).unwrap();
    assert!(outlines_simple(&design), "{r:?}");
    assert!(max_length_mismatch(&design) <= 1e-7, "{r:?}");
    assert!(r.held > 0, "{r:?}");
    let ends = [1, 2 * 24 + 1];
    for v in ends {
        assert_eq!(
            design.panels[0].vertices_2d[v],
            start.panels[0].vertices_2d[v]
        );
    }
    let mut wide = open_ring(0.02, 1e-3);
    let r = equalize_seams(&mut wide, &EqualizeParams::default()).unwrap();
    assert!(outlines_simple(&wide), "{r:?}");
    assert!(max_length_mismatch(&wide) <= 1e-7, "{r:?}");
    assert_eq!(r.held, 0, "{r:?}");
}
