//! Developable patches flatten isometrically; a curved cap flattens without flips.

use formwork::panels::flatten::{flatten, FlattenParams, Patch};
use formwork::panels::metrics::measure;
use nalgebra::Point3;

/// A grid patch `rows × cols` quads mapped by `f(s, t)`, s, t ∈ [0, 1]; faces are
/// counter-clockwise for the (s, t) orientation; boundary runs counter-clockwise.
fn grid_patch(rows: usize, cols: usize, f: impl Fn(f64, f64) -> Point3<f64>) -> Patch {
    let id = |i: usize, j: usize| i * (cols + 1) + j;
    let mut positions = Vec::new();
    for i in 0..=rows {
        for j in 0..=cols {
            positions.push(f(j as f64 / cols as f64, i as f64 / rows as f64));
        }
    }
    let mut faces = Vec::new();
    for i in 0..rows {
        for j in 0..cols {
            faces.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    let mut boundary = Vec::new();
    boundary.extend((0..cols).map(|j| id(0, j)));
    boundary.extend((0..rows).map(|i| id(i, cols)));
    boundary.extend((1..=cols).rev().map(|j| id(rows, j)));
    boundary.extend((1..=rows).rev().map(|i| id(i, 0)));
    Patch {
        positions,
        faces,
        boundary,
    }
}

fn assert_isometric(patch: &Patch, what: &str) {
    let uv = flatten(patch, &FlattenParams::default()).unwrap();
    let m = measure(patch, &uv);
    eprintln!("{what}: {m:?}");
    assert_eq!(m.flipped_triangles, 0, "{what}");
    assert!(!m.boundary_overlap, "{what}");
    assert!(
        (m.max_stretch - 1.0).abs() < 1e-3,
        "{what}: max stretch {}",
        m.max_stretch
    );
    assert!(
        (m.min_stretch - 1.0).abs() < 1e-3,
        "{what}: min stretch {}",
        m.min_stretch
    );
    assert!(m.boundary_length_error_rel.abs() < 1e-3, "{what}");
}

/// A 60° × 60° patch (16 × 16 quads) of a sphere of radius 0.25 m.
fn spherical_cap() -> Patch {
    grid_patch(16, 16, |s, t| {
        let (lon, lat) = (
            (s - 0.5) * 60f64.to_radians(),
            (t - 0.5) * 60f64.to_radians(),
        );
        Point3::new(
            0.25 * lat.cos() * lon.cos(),
            0.25 * lat.cos() * lon.sin(),
            0.25 * lat.sin(),
        )
    })
}

#[test]
fn cylinder_patch_flattens_isometrically() {
    // Radius 0.2 m, 150° of arc, 0.3 m high: every quad is planar, so the mesh is
    // exactly developable and the flattening must be an isometry.
    let patch = grid_patch(12, 30, |s, t| {
        let a = s * 150f64.to_radians();
        Point3::new(0.2 * a.cos(), 0.2 * a.sin(), 0.3 * t)
    });
    assert_isometric(&patch, "cylinder");
}

#[test]
fn cone_patch_flattens_isometrically() {
    // A frustum of half-angle 30°, 200° around: developable (its flat form is an
    // annular sector of 100°).
    let patch = grid_patch(10, 40, |s, t| {
        let a = s * 200f64.to_radians();
        let r = 0.1 + 0.2 * t;
        Point3::new(r * a.cos(), r * a.sin(), -r * 3f64.sqrt())
    });
    assert_isometric(&patch, "cone");
}

#[test]
fn spherical_cap_flattens_without_flips_and_bounded_stretch() {
    // A 60° × 60° patch of a 0.25 m sphere cannot flatten isometrically; ARAP must
    // keep it injective with stretch within 10 %.
    let patch = spherical_cap();
    let uv = flatten(&patch, &FlattenParams::default()).unwrap();
    let m = measure(&patch, &uv);
    eprintln!("cap: {m:?}");
    assert_eq!(m.flipped_triangles, 0);
    assert!(!m.boundary_overlap);
    assert!(m.max_stretch < 1.1 && m.min_stretch > 0.9, "{m:?}");
}

#[test]
fn boundary_term_keeps_the_boundary_length_of_a_curved_cap() {
    // Plain ARAP lengthens the boundary of a spherical cap by a few per cent; the
    // boundary-length term must bring that under 1.5 % and below 0.4× plain ARAP.
    let patch = spherical_cap();
    let plain = FlattenParams {
        boundary_weight: 0.0,
        ..FlattenParams::default()
    };
    let e_plain = measure(&patch, &flatten(&patch, &plain).unwrap()).boundary_length_error_rel;
    let m = measure(&patch, &flatten(&patch, &FlattenParams::default()).unwrap());
    eprintln!(
        "boundary length error: plain {e_plain:.4}, weighted {:.4}",
        m.boundary_length_error_rel
    );
    assert!(m.boundary_length_error_rel.abs() < 0.015, "{m:?}");
    assert!(m.boundary_length_error_rel.abs() < 0.4 * e_plain.abs());
    assert_eq!(m.flipped_triangles, 0);
}
