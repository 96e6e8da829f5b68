//! The panel stage on generated shapes: boxes, a torus, a sphere.

use formwork::mesh::{primitives, Topology, TriMesh};
use formwork::model::Design;
use formwork::panels::vsa::Target;
use formwork::panels::{make_panels, PanelParams, PanelReport};
use nalgebra::{Point3, Vector3};
use std::collections::BTreeMap;

fn params(target: Target) -> PanelParams {
    let mut p = PanelParams::default();
    p.vsa.target = target;
    p
}

/// Checks the invariants every design must hold: it validates (so its panels partition
/// the sewn faces), every panel is a disk (χ = 1, one boundary loop) without flips or
/// overlap, and every seam edge is a boundary edge of exactly its two panels.
fn check_invariants(design: &Design, report: &PanelReport) {
    design.validate().unwrap();
    assert!(report.seams.all_paired, "seams not paired");
    for (p, info) in design.panels.iter().zip(&report.panels) {
        assert!(info.is_disk, "panel {} not a disk", p.id);
        assert_eq!(info.flipped_triangles, 0, "panel {}", p.id);
        assert!(!info.boundary_overlap, "panel {}", p.id);
        let lifted = TriMesh::new(
            p.vertices_2d
                .iter()
                .map(|q| Point3::new(q[0], q[1], 0.0))
                .collect(),
            p.triangles.clone(),
        );
        let topo = Topology::new(&lifted).unwrap();
        assert_eq!(topo.euler_characteristic(), 1, "panel {}", p.id);
        assert_eq!(topo.boundary_loops().len(), 1, "panel {}", p.id);
    }
    let mut users: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for p in &design.panels {
        for t in &p.triangles {
            for i in 0..3 {
                let (a, b) = (p.sewn_vertices[t[i]], p.sewn_vertices[t[(i + 1) % 3]]);
                users.entry((a.min(b), a.max(b))).or_default().push(p.id);
            }
        }
    }
    for s in &design.seams {
        let v = &s.sewn_vertices;
        let n = if s.closed { v.len() } else { v.len() - 1 };
        for i in 0..n {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let mut u = users[&(a.min(b), a.max(b))].clone();
            u.sort_unstable();
            assert_eq!(u, s.panels.to_vec(), "seam {} edge {a}-{b}", s.id);
        }
    }
}

fn check_box(mesh: &TriMesh, target: Target) {
    let (design, report) = make_panels(mesh, &params(target)).unwrap();
    check_invariants(&design, &report);
    assert_eq!(design.panels.len(), 6);
    assert_eq!(design.seams.len(), 12);
    for info in &report.panels {
        assert!((info.max_stretch - 1.0).abs() < 1e-9, "{info:?}");
        assert!((info.min_stretch - 1.0).abs() < 1e-9, "{info:?}");
        assert!(info.boundary_length_error_rel.abs() < 1e-9, "{info:?}");
    }
    assert!(report.seams.max_length_mismatch_m < 1e-9);
}

#[test]
fn cad_cube_of_twelve_triangles_gives_six_flat_panels_and_twelve_seams() {
    check_box(
        &primitives::cuboid(Vector3::new(0.5, 0.5, 0.5)),
        Target::Count(6),
    );
}

#[test]
fn subdivided_box_gives_six_flat_panels_and_twelve_seams_by_error_bound() {
    let mesh = primitives::cuboid_subdivided(Vector3::new(0.5, 0.4, 0.3), 8);
    check_box(&mesh, Target::Error(1e-6));
}

#[test]
fn torus_in_one_panel_is_raised_to_disks_with_a_note() {
    let mesh = primitives::torus(0.2, 0.07, 32, 16);
    let (design, report) = make_panels(&mesh, &params(Target::Count(1))).unwrap();
    check_invariants(&design, &report);
    assert!(design.panels.len() > 1);
    assert!(
        report
            .notes
            .iter()
            .any(|n| n.contains("requested 1 panels; raised to")),
        "{:?}",
        report.notes
    );
}

#[test]
fn sphere_in_eight_panels_has_bounded_stretch_and_smooth_seams() {
    let mesh = primitives::icosphere(0.25, 4);
    let (design, report) = make_panels(&mesh, &params(Target::Count(8))).unwrap();
    check_invariants(&design, &report);
    eprintln!("{}", serde_json::to_string_pretty(&report.panels).unwrap());
    eprintln!(
        "panels {} turning {:.3} -> {:.3} rad",
        design.panels.len(),
        report.seam_turning_before_rad,
        report.seam_turning_after_rad
    );
    assert_eq!(design.panels.len(), 8);
    for info in &report.panels {
        assert!(
            info.max_stretch < 1.2 && info.min_stretch > 1.0 / 1.2,
            "{info:?}"
        );
    }
    assert!(report.seam_turning_after_rad < 0.5 * report.seam_turning_before_rad);
}

#[test]
fn segmentation_is_deterministic() {
    let mesh = primitives::torus(0.2, 0.08, 24, 12);
    let a = make_panels(&mesh, &params(Target::Count(5))).unwrap();
    let b = make_panels(&mesh, &params(Target::Count(5))).unwrap();
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
}
