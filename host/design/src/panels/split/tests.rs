use super::*;
use crate::panels::disk::region_topology;
use crate::panels::{make_panels, vsa::Target, PanelParams};
use formwork_mesh::primitives::icosphere;

/// An egg (an icosphere stretched along z) in four panels.
fn egg() -> Design {
    let mut mesh = icosphere(0.15, 3);
    for p in &mut mesh.positions {
        p.z *= 1.4;
    }
    let mut params = PanelParams::default();
    params.vsa.target = Target::Count(4);
    make_panels(&mesh, &params).unwrap().0
}

/// The target positions with the vertices inside panel `k` (on no seam)
/// pushed out along their position vector by a bump peaking at the one
/// nearest its centroid (m).
fn bumped(design: &Design, k: usize) -> Vec<Point3<f64>> {
    let mesh = design.mesh.to_trimesh();
    let inside: Vec<usize> = (design.panels[k].sewn_vertices.iter().copied())
        .filter(|v| (design.panels.iter()).all(|p| p.id == k || !p.sewn_vertices.contains(v)))
        .collect();
    let n = inside.len() as f64;
    let centroid = inside.iter().fold(nalgebra::Vector3::zeros(), |s, &v| {
        s + mesh.positions[v].coords
    }) / n;
    let peak = inside
        .iter()
        .map(|&v| mesh.positions[v])
        .min_by(|a, b| {
            (a.coords - centroid)
                .norm()
                .total_cmp(&(b.coords - centroid).norm())
        })
        .unwrap();
    let mut x = mesh.positions.clone();
    for &v in &inside {
        let r = (mesh.positions[v] - peak).norm();
        x[v] += mesh.positions[v].coords.normalize() * 0.01 * (-(r / 0.05).powi(2)).exp();
    }
    x
}

#[test]
fn the_panel_with_the_deviation_is_cut_into_two_disks_and_the_rest_is_kept() {
    let design = egg();
    let n = design.panels.len();
    let k = 2;
    let split = split_worst(&design, &bumped(&design, k), &SplitParams::default()).unwrap();
    assert_eq!(split.panel, k);
    assert_eq!(split.new_panel, n);
    let out = &split.design;
    assert_eq!(out.panels.len(), n + 1);
    // The cut panel carries the whole deviation: its share is all of it.
    assert!(
        split.shares[k].deviation_share > 0.999,
        "{:?}",
        split.shares
    );
    // Every other panel is kept as it was, and so is every seam between two
    // of them (up to its number).
    for j in (0..n).filter(|&j| j != k) {
        assert_eq!(out.panels[j], design.panels[j], "panel {j}");
    }
    let others = |seams: &[Seam]| -> Vec<Seam> {
        seams
            .iter()
            .filter(|s| !s.panels.contains(&k) && !s.panels.contains(&n))
            .map(|s| Seam { id: 0, ..s.clone() })
            .collect()
    };
    assert_eq!(others(&out.seams), others(&design.seams));
    // The two parts: disks on the sewn surface that together are the panel,
    // with its own flat coordinates, no flipped triangle and a simple outline.
    let mesh = out.mesh.to_trimesh();
    let topo = Topology::new(&mesh).unwrap();
    let mut labels = vec![0; mesh.faces.len()];
    for p in &out.panels {
        for &f in &p.sewn_faces {
            labels[f] = p.id;
        }
    }
    let parent = &design.panels[k];
    let on_cut: Vec<usize> = (out.seams.iter())
        .filter(|s| s.panels == [k, n])
        .flat_map(|s| s.sewn_vertices.clone())
        .collect();
    let centre = split.cut_centre;
    let mut moved = 0;
    let mut faces = Vec::new();
    for (i, id) in [k, n].into_iter().enumerate() {
        let part = &out.panels[id];
        let mut fs = part.sewn_faces.clone();
        fs.sort_unstable();
        assert!(
            region_topology(&mesh, &topo, &labels, fs).is_disk(),
            "part {id}"
        );
        assert_eq!(split.parts[i].flipped_triangles, 0);
        assert!(!split.parts[i].boundary_overlap);
        // Its flat coordinates are the panel's but on the cut, where they
        // come nearer the cut line.
        let line = Vector2::new(-split.cut_angle_rad.sin(), split.cut_angle_rad.cos());
        for (q, &v) in part.sewn_vertices.iter().enumerate() {
            let at = parent.sewn_vertices.iter().position(|&w| w == v).unwrap();
            if on_cut.contains(&v) {
                let was = Vector2::from(parent.vertices_2d[at]);
                let now = Vector2::from(part.vertices_2d[q]);
                let off = |x: Vector2<f64>| line.dot(&(x - centre)).abs();
                assert!(off(now) <= off(was) + 1e-15, "cut vertex {v}");
                moved += usize::from(now != was);
            } else {
                assert_eq!(part.vertices_2d[q], parent.vertices_2d[at], "vertex {v}");
            }
        }
        faces.extend(part.sewn_faces.iter().copied());
    }
    assert!(moved > 0, "the stair-step of the cut is straightened");
    faces.sort_unstable();
    let mut whole = parent.sewn_faces.clone();
    whole.sort_unstable();
    assert_eq!(faces, whole);
    // The parts are sewn to each other along the cut, whose length is the
    // seam's on the sewn surface.
    let cut: f64 = out
        .seams
        .iter()
        .filter(|s| s.panels == [k, n])
        .map(|s| {
            let p = &s.sewn_vertices;
            let mut l: f64 = p
                .windows(2)
                .map(|w| (mesh.positions[w[1]] - mesh.positions[w[0]]).norm())
                .sum();
            if s.closed {
                l += (mesh.positions[p[0]] - mesh.positions[p[p.len() - 1]]).norm();
            }
            l
        })
        .sum();
    assert!(cut > 0.0);
    assert!(
        (cut - split.cut_length_m).abs() < 1e-12,
        "{cut} {}",
        split.cut_length_m
    );
    // Every seam's sides name its sewn vertices in their panels.
    for s in &out.seams {
        for i in 0..2 {
            let p = &out.panels[s.panels[i]];
            let sewn: Vec<usize> = s.sides[i].iter().map(|&q| p.sewn_vertices[q]).collect();
            assert_eq!(sewn, s.sewn_vertices, "seam {}", s.id);
        }
    }
}

#[test]
fn predicted_positions_of_another_mesh_are_refused() {
    let design = egg();
    let e = split_worst(&design, &[Point3::origin()], &SplitParams::default()).unwrap_err();
    assert!(matches!(e, SplitError::Positions { got: 1, .. }), "{e}");
}

#[test]
fn a_panel_too_small_to_halve_is_not_cut() {
    let design = egg();
    let params = SplitParams {
        min_part_share: 0.6,
        ..SplitParams::default()
    };
    let e = split_worst(&design, &bumped(&design, 1), &params).unwrap_err();
    assert!(matches!(e, SplitError::Uncuttable { panel: 1, .. }), "{e}");
}

#[test]
fn a_panel_wider_than_the_roll_is_cut_along_the_warp_into_narrower_disks() {
    let design = egg();
    let widths: Vec<f64> = design.panels.iter().map(warp_width).collect();
    let widest = (0..widths.len())
        .max_by(|&a, &b| widths[a].total_cmp(&widths[b]))
        .unwrap();
    // Every panel fits a roll as wide as the widest: nothing to cut.
    let roll = widths[widest];
    assert!(split_widest(&design, roll, &SplitParams::default())
        .unwrap()
        .is_none());
    // A roll a little narrower than the widest panel cuts that panel, and only it.
    let split = split_widest(&design, 0.95 * roll, &SplitParams::default())
        .unwrap()
        .expect("the widest panel is cut");
    assert_eq!(split.panel, widest);
    assert!(split.shares.is_empty());
    assert!(split.cut_angle_rad.abs() <= PI / 6.0 + 1e-12);
    let out = &split.design;
    assert_eq!(out.panels.len(), design.panels.len() + 1);
    for (j, p) in design.panels.iter().enumerate() {
        if j != widest {
            assert_eq!(&out.panels[j], p, "panel {j} changed");
        }
    }
    for id in [split.panel, split.new_panel] {
        let w = warp_width(&out.panels[id]);
        assert!(
            w < roll,
            "part {id} is {w} m across the warp, the panel {roll} m"
        );
    }
    for m in &split.parts {
        assert_eq!(m.flipped_triangles, 0);
        assert!(!m.boundary_overlap);
    }
}
