//! The panel stage on generated shapes: boxes, a torus, a sphere.

use crate::support::panels::check_invariants;
use formwork::mesh::{primitives, TriMesh};
use formwork::panels::vsa::Target;
use formwork::panels::{make_panels, PanelParams};
use nalgebra::Vector3;

fn params(target: Target) -> PanelParams {
    let mut p = PanelParams::default();
    p.vsa.target = target;
    p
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
            .any(|n| n.contains("requested 1 panels; made") && n.contains("genus 1")),
        "{:?}",
        report.notes
    );
}

#[test]
fn sphere_in_eight_panels_has_smooth_seams() {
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

#[test]
fn hemispheres_beyond_the_stretch_preference_stay_two_panels() {
    // Two hemispheres are disks that flatten without a flip, but no flattening
    // keeps a hemisphere within ±20 %: the stretch is reported, not split away.
    let mesh = primitives::icosphere(0.25, 3);
    let (design, report) = make_panels(&mesh, &params(Target::Count(2))).unwrap();
    check_invariants(&design, &report);
    assert_eq!(design.panels.len(), 2);
    assert_eq!(report.panels_over_stretch(), 2, "{:?}", report.panels);
    assert!(report.notes.is_empty(), "{:?}", report.notes);
}
