//! Remeshing flat panels keeps every boundary vertex, so seams stay paired exactly.

use crate::support::panels::check_invariants;
use formwork::mesh::primitives;
use formwork::model::Design;
use formwork::panels::remesh::{max_aspect, remesh_where_needed, RemeshParams};
use formwork::panels::{make_panels, PanelParams, SeamSummary};

/// A capped cylinder with one band of tall slivers on its side (aspect ≈ 44).
fn sliver_design() -> Design {
    let mesh = primitives::cylinder(0.1, 0.5, 64, 1, true);
    let (design, report) = make_panels(&mesh, &PanelParams::default()).unwrap();
    check_invariants(&design, &report);
    design
}

#[test]
fn slivers_are_remeshed_and_seams_stay_paired_exactly() {
    let before = sliver_design();
    let worst_before = before.panels.iter().map(max_aspect).fold(0.0, f64::max);
    let limit = RemeshParams::default().max_aspect;
    assert!(
        worst_before > limit,
        "fixture has no sliver: {worst_before}"
    );
    let (after, transfer, remeshed) =
        remesh_where_needed(&before, &RemeshParams::default()).unwrap();
    assert!(!remeshed.is_empty());
    after.validate().unwrap();
    let worst_after = after.panels.iter().map(max_aspect).fold(0.0, f64::max);
    eprintln!("remeshed {remeshed:?}: aspect {worst_before:.1} -> {worst_after:.1}");
    assert!(worst_after <= limit, "aspect after remeshing {worst_after}");

    // Every seam keeps its old points, in order and with identical flat coordinates;
    // points added on a split edge come from exactly two old seam points, and sit at
    // the same parameter in both panels.
    assert_eq!(after.seams.len(), before.seams.len());
    for (a, b) in after.seams.iter().zip(&before.seams) {
        assert_eq!(a.panels, b.panels);
        let kept: Vec<(usize, usize)> = a
            .sewn_vertices
            .iter()
            .enumerate()
            .filter(|(_, &v)| transfer.sources[v].len() == 1)
            .map(|(i, &v)| (i, transfer.sources[v][0].0))
            .collect();
        let back: Vec<usize> = kept.iter().map(|k| k.1).collect();
        assert_eq!(back, b.sewn_vertices, "seam {}", a.id);
        for side in 0..2 {
            let pa = &after.panels[a.panels[side]];
            let pb = &before.panels[b.panels[side]];
            for (&(i, _), kb) in kept.iter().zip(&b.sides[side]) {
                assert_eq!(
                    pa.vertices_2d[a.sides[side][i]], pb.vertices_2d[*kb],
                    "seam {} side {side}",
                    a.id
                );
            }
        }
        for (i, &v) in a.sewn_vertices.iter().enumerate() {
            let src = &transfer.sources[v];
            if src.len() == 2 {
                let s = src[1].1;
                let at = |side: usize| after.panels[a.panels[side]].vertices_2d[a.sides[side][i]];
                let end = |side: usize, k: usize| {
                    let p = &before.panels[a.panels[side]];
                    let local = p.sewn_vertices.iter().position(|&x| x == src[k].0).unwrap();
                    p.vertices_2d[local]
                };
                for side in 0..2 {
                    let (q0, q1) = (end(side, 0), end(side, 1));
                    let want = [q0[0] + s * (q1[0] - q0[0]), q0[1] + s * (q1[1] - q0[1])];
                    let got = at(side);
                    assert!(
                        (got[0] - want[0]).hypot(got[1] - want[1]) < 1e-12,
                        "seam {} point {i}",
                        a.id
                    );
                }
            }
        }
    }
    let (sa, sb) = (SeamSummary::of(&after), SeamSummary::of(&before));
    assert!(sa.all_paired);
    assert!((sa.max_length_mismatch_m - sb.max_length_mismatch_m).abs() < 1e-12);

    // Panel areas are unchanged and new vertices lie on the old facets of the side.
    for (a, b) in after.panels.iter().zip(&before.panels) {
        let area = |p: &formwork::model::Panel| -> f64 {
            p.triangles
                .iter()
                .map(|t| {
                    let [x, y, z] = t.map(|k| p.vertices_2d[k]);
                    0.5 * ((y[0] - x[0]) * (z[1] - x[1]) - (y[1] - x[1]) * (z[0] - x[0]))
                })
                .sum()
        };
        assert!(
            (area(a) - area(b)).abs() < 1e-12 * area(b).max(1e-9),
            "panel {}",
            a.id
        );
    }
    let r_min = 0.1 * (std::f64::consts::PI / 64.0).cos() - 1e-12;
    for (v, p) in after.mesh.positions.iter().enumerate() {
        if transfer.sources[v].len() > 2 {
            let r = p[0].hypot(p[1]);
            let on_side = r >= r_min && r <= 0.1 + 1e-12 && p[2].abs() <= 0.25 + 1e-12;
            let on_cap = (p[2].abs() - 0.25).abs() < 1e-12 && r <= 0.1 + 1e-12;
            assert!(
                on_side || on_cap,
                "new vertex {v} at {p:?} is off the old surface"
            );
        }
    }
    let carried = transfer.apply(&before.mesh.positions);
    for (c, p) in carried.iter().zip(&after.mesh.positions) {
        assert!(
            (0..3).all(|k| (c[k] - p[k]).abs() < 1e-15),
            "{c:?} vs {p:?}"
        );
    }
}

#[test]
fn well_shaped_panels_are_left_alone() {
    let mesh = primitives::icosphere(0.25, 3);
    let (design, _) = make_panels(&mesh, &PanelParams::default()).unwrap();
    let (after, _, remeshed) = remesh_where_needed(&design, &RemeshParams::default()).unwrap();
    assert!(remeshed.is_empty());
    assert_eq!(after, design);
}

/// A flat design (z = 0, flat coordinates = positions, m) of three panels meeting at
/// A = (0, 0): panel 0, a strip 12 mm wide of two slivers (aspect ≈ 43) along A–Y,
/// Y = (0.6, 0.03); panel 1, the single thin triangle A B Y (aspect ≈ 29, below the
/// limit), B = (1, 0), whose longest side A–B is not the side it shares with panel 0;
/// panel 2, a well-shaped triangle under A–B.
fn thin_partner_design() -> Design {
    let p = [
        [0.0, 0.0],
        [1.0, 0.0],
        [0.6, 0.03],
        [0.6, 0.042],
        [0.0, 0.012],
        [0.5, -0.3],
    ];
    let panel = |id: usize, sewn: Vec<usize>, triangles: Vec<[usize; 3]>, faces: Vec<usize>| {
        formwork::model::Panel {
            id,
            vertices_2d: sewn.iter().map(|&v| p[v]).collect(),
            triangles,
            sewn_vertices: sewn,
            sewn_faces: faces,
        }
    };
    let seam = |id: usize, panels: [usize; 2], sides: [Vec<usize>; 2], sewn: Vec<usize>| {
        formwork::model::Seam {
            id,
            panels,
            sides,
            sewn_vertices: sewn,
            closed: false,
        }
    };
    Design {
        mesh: formwork::model::SewnMesh {
            positions: p.iter().map(|q| [q[0], q[1], 0.0]).collect(),
            faces: vec![[0, 2, 3], [0, 3, 4], [0, 1, 2], [0, 5, 1]],
        },
        panels: vec![
            panel(0, vec![0, 2, 3, 4], vec![[0, 1, 2], [0, 2, 3]], vec![0, 1]),
            panel(1, vec![0, 1, 2], vec![[0, 1, 2]], vec![2]),
            panel(2, vec![0, 5, 1], vec![[0, 1, 2]], vec![3]),
        ],
        seams: vec![
            seam(0, [0, 1], [vec![0, 1], vec![0, 2]], vec![0, 2]),
            seam(1, [1, 2], [vec![0, 1], vec![0, 2]], vec![0, 1]),
        ],
        ..Design::default()
    }
}

/// Splitting the sliver strip's long side puts seam points on the thin partner's
/// short side; re-triangulated with its longest side kept whole, the partner would
/// need a triangle on that side with its apex at a seam point, closer to it than Y:
/// thinner than before. The remesher splits the partner's longest side as well (so
/// panel 2 across it is re-triangulated too) and no panel ends worse than it was.
#[test]
fn a_thin_partner_is_not_made_thinner_by_seam_points() {
    let before = thin_partner_design();
    let old: Vec<f64> = before.panels.iter().map(max_aspect).collect();
    let limit = RemeshParams::default().max_aspect;
    assert!(
        old[0] > limit && old[1] > 0.75 * limit && old[1] < limit,
        "fixture: {old:?}"
    );
    let (after, _, remeshed) = remesh_where_needed(&before, &RemeshParams::default()).unwrap();
    let new: Vec<f64> = after.panels.iter().map(max_aspect).collect();
    eprintln!("aspect per panel {old:.1?} -> {new:.1?}");
    let goal = 3f64.sqrt() / 25f64.to_radians().tan();
    for p in 0..3 {
        assert!(
            new[p] <= old[p].max(goal) * (1.0 + 1e-9),
            "panel {p}: {} -> {}",
            old[p],
            new[p]
        );
    }
    assert_eq!(remeshed, vec![0, 1, 2]);
    assert!(new[0] < 8.7, "the strip's slivers stay: {}", new[0]);
    assert!(SeamSummary::of(&after).all_paired);
    assert!(after.seams[1].sewn_vertices.len() > 2, "A–B is not split");
}
