//! The remesher on the shared meshes: quality, fidelity, topology and features.

use formwork::mesh::intake::{self, LoadOptions, Units};
use formwork::mesh::primitives::cuboid_subdivided;
use formwork::mesh::{remesh, RemeshOptions, Topology, TriMesh};
use nalgebra::Vector3;

use crate::support::meshes::meshes;

fn load(name: &str, opts: LoadOptions) -> Option<TriMesh> {
    let dir = meshes()?;
    Some(
        intake::load(&dir.join(name), &opts)
            .unwrap_or_else(|e| panic!("{e}"))
            .mesh,
    )
}

fn summary(name: &str, input: &TriMesh, r: &formwork::mesh::Remeshed) {
    eprintln!(
        "{name}: {} → {} vertices, min angle {:.1}°, hausdorff {:.3e} m = {:.3} % of diag, features {} corners {}",
        input.positions.len(),
        r.mesh.positions.len(),
        r.mesh.min_angle().to_degrees(),
        r.hausdorff,
        100.0 * r.hausdorff / input.diag(),
        r.feature_edges,
        r.corners
    );
}

#[test]
fn s_letter_slivers_become_well_shaped_and_faithful() {
    let Some(input) = load(
        "S.stl",
        LoadOptions {
            units: Units::Mm,
            ..Default::default()
        },
    ) else {
        return;
    };
    let r = remesh(&input, &RemeshOptions::default()).unwrap();
    summary("S.stl", &input, &r);
    let t = Topology::new(&r.mesh).unwrap();
    assert!(t.is_closed() && t.genus() == 0 && t.components() == 1);
    assert!(r.mesh.min_angle().to_degrees() > 25.0);
    assert!(r.hausdorff < 0.005 * input.diag());
    let n = r.mesh.positions.len();
    assert!((2400..3600).contains(&n), "about 3000 vertices: {n}");
    assert!((r.mesh.volume() - input.volume()).abs() < 0.01 * input.volume());
}

#[test]
fn knot_keeps_genus_one() {
    let Some(input) = load("knot1.off", LoadOptions::default()) else {
        return;
    };
    let r = remesh(
        &input,
        &RemeshOptions {
            target_vertices: Some(2000),
            ..Default::default()
        },
    )
    .unwrap();
    summary("knot1.off", &input, &r);
    let t = Topology::new(&r.mesh).unwrap();
    assert!(t.is_closed());
    assert_eq!(t.genus(), 1);
    assert!(r.hausdorff < 0.01 * input.diag());
}

#[test]
fn open_mushroom_keeps_its_boundary_loop() {
    let Some(input) = load(
        "mushroom.off",
        LoadOptions {
            open_top: true,
            ..Default::default()
        },
    ) else {
        return;
    };
    let r = remesh(&input, &RemeshOptions::default()).unwrap();
    summary("mushroom.off", &input, &r);
    let t = Topology::new(&r.mesh).unwrap();
    assert_eq!(t.boundary_loops().len(), 1);
    assert!(r.hausdorff < 0.01 * input.diag());
}

#[test]
fn cube_corners_and_edges_stay_sharp() {
    let input = cuboid_subdivided(Vector3::new(0.3, 0.2, 0.1), 1);
    let r = remesh(
        &input,
        &RemeshOptions {
            target_edge: Some(0.02),
            ..Default::default()
        },
    )
    .unwrap();
    summary("cube", &input, &r);
    assert_eq!(r.corners, 8);
    // Every vertex stays on the box surface and the eight corners are still there.
    for p in &r.mesh.positions {
        let d = [p.x.abs() - 0.15, p.y.abs() - 0.1, p.z.abs() - 0.05];
        assert!(
            d.iter().cloned().fold(f64::NEG_INFINITY, f64::max).abs() < 1e-12,
            "{p}"
        );
    }
    for sx in [-0.15, 0.15] {
        for sy in [-0.1, 0.1] {
            for sz in [-0.05, 0.05] {
                let c = nalgebra::Point3::new(sx, sy, sz);
                assert!(
                    r.mesh.positions.iter().any(|p| (p - c).norm() < 1e-12),
                    "corner {c}"
                );
            }
        }
    }
    assert!((r.mesh.volume() - 0.006).abs() < 1e-12);
    assert!(r.mesh.min_angle().to_degrees() > 30.0);
}

#[test]
fn bad_resolution_is_an_option_error() {
    let input = cuboid_subdivided(Vector3::new(1.0, 1.0, 1.0), 1);
    assert!(remesh(
        &input,
        &RemeshOptions {
            target_vertices: Some(3),
            ..Default::default()
        }
    )
    .is_err());
    assert!(remesh(
        &input,
        &RemeshOptions {
            target_edge: Some(-1.0),
            ..Default::default()
        }
    )
    .is_err());
    assert!(remesh(
        &input,
        &RemeshOptions {
            target_edge: Some(1e-9),
            ..Default::default()
        }
    )
    .is_err());
}
