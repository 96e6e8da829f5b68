//! Intake of every test mesh in ../shared/meshes against its README, and round trips
//! through every format the readers accept.

use formwork::mesh::intake::{self, Format, LoadOptions, Units};
use formwork::mesh::primitives::{icosphere, torus};
use formwork::mesh::write::{encode, Encoding};
use formwork::mesh::{MeshError, Topology, TriMesh};

use crate::support::meshes::meshes;

/// The shared meshes directory, or `None` (with a visible SKIP) when absent outside CI.
fn load(dir: &std::path::Path, name: &str, opts: LoadOptions) -> Result<intake::Loaded, MeshError> {
    intake::load(&dir.join(name), &opts)
}

#[test]
fn every_shared_mesh_loads_with_the_readme_counts_and_genus() {
    let Some(dir) = meshes() else { return };
    let table: &[(&str, usize, usize, usize)] = &[
        ("S.stl", 196, 388, 0),
        ("G.stl", 140, 276, 0),
        ("H.stl", 24, 44, 0),
        ("S_round.stl", 1002, 2000, 0),
        ("G_round.stl", 768, 1532, 0),
        ("H_round.stl", 216, 428, 0),
        ("star.stl", 20, 36, 0),
        ("star_round.stl", 204, 404, 0),
        ("bunny.off", 1839, 3674, 0),
        ("blobby.off", 2027, 4050, 0),
        ("hand.off", 1197, 2390, 0),
        ("knot1.off", 3200, 6400, 1),
        ("eight.off", 315, 634, 2),
        ("sphere.off", 162, 320, 0),
        ("fandisk.off", 6475, 12946, 0),
    ];
    for &(name, v, f, genus) in table {
        let l = load(&dir, name, LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let t = Topology::new(&l.mesh).unwrap();
        assert_eq!(
            (l.mesh.positions.len(), l.mesh.faces.len()),
            (v, f),
            "{name}"
        );
        assert_eq!(t.genus(), genus, "{name}");
        assert!(t.is_closed(), "{name}");
        assert!(l.mesh.volume() > 0.0, "{name} must face outward");
    }
}

#[test]
fn sphere_off_volume_matches_its_radius() {
    let Some(dir) = meshes() else { return };
    let l = load(&dir, "sphere.off", LoadOptions::default()).unwrap();
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.125;
    // 162 vertices: the inscribed polyhedron loses a few per cent.
    let v = l.mesh.volume();
    assert!(v < exact && v > 0.9 * exact, "{v} vs {exact}");
    assert!(l.mesh.centroid().coords.norm() < 1e-6);
}

#[test]
fn units_and_size_scale_the_letters() {
    let Some(dir) = meshes() else { return };
    let mm = load(
        &dir,
        "S.stl",
        LoadOptions {
            units: Units::Mm,
            ..Default::default()
        },
    )
    .unwrap();
    let (lo, hi) = mm.mesh.bbox();
    assert!(((hi - lo).max() - 0.5).abs() < 0.01, "the S is 500 mm tall");
    let sized = load(
        &dir,
        "S.stl",
        LoadOptions {
            size: Some(0.3),
            ..Default::default()
        },
    )
    .unwrap();
    let (lo, hi) = sized.mesh.bbox();
    assert!(((hi - lo).max() - 0.3).abs() < 1e-12);
    let ratio = sized.mesh.volume() / mm.mesh.volume();
    assert!((ratio - 0.6f64.powi(3)).abs() < 0.01, "{ratio}");
}

#[test]
fn mushroom_needs_open_top_and_then_gives_its_opening() {
    let Some(dir) = meshes() else { return };
    let e = load(&dir, "mushroom.off", LoadOptions::default()).unwrap_err();
    assert!(matches!(e, MeshError::Open { loops: 1, .. }), "{e}");
    assert!(e.to_string().contains("--open-top"));
    let l = load(
        &dir,
        "mushroom.off",
        LoadOptions {
            open_top: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(l.report.pour_openings.len(), 1);
    assert!(l.report.pour_openings[0].len() >= 3);
    assert!(validate_capped_positive(&l.mesh, &l.report.pour_openings));
}

fn validate_capped_positive(m: &TriMesh, loops: &[Vec<usize>]) -> bool {
    intake::validate::capped_volume(m, loops) > 0.0
}

#[test]
fn round_trip_through_every_format() {
    let original = torus(0.3, 0.1, 16, 8);
    let cases = [
        (Encoding::Obj, Format::Obj, "obj"),
        (Encoding::StlAscii, Format::Stl, "stl-ascii"),
        (Encoding::StlBinary, Format::Stl, "stl-binary"),
        (Encoding::PlyAscii, Format::Ply, "ply-ascii"),
        (Encoding::PlyLittle, Format::Ply, "ply-binary-le"),
        (Encoding::PlyBig, Format::Ply, "ply-binary-be"),
        (Encoding::Off, Format::Off, "off"),
    ];
    for (enc, fmt, kind) in cases {
        let bytes = encode(&original, enc);
        let l = intake::load_bytes(&bytes, fmt, kind, &LoadOptions::default()).unwrap();
        assert_eq!(l.report.format, kind);
        assert_eq!(l.mesh.faces.len(), original.faces.len(), "{kind}");
        assert_eq!(l.mesh.positions.len(), original.positions.len(), "{kind}");
        // f32 formats round coordinates.
        let tol = if matches!(enc, Encoding::StlBinary | Encoding::PlyAscii) {
            1e-6
        } else {
            1e-15
        };
        assert!((l.mesh.volume() - original.volume()).abs() < tol, "{kind}");
        assert_eq!(Topology::new(&l.mesh).unwrap().genus(), 1, "{kind}");
        if matches!(fmt, Format::Ply | Format::Off) {
            // These readers keep vertex order (tobj renumbers by first use; STL is a soup).
            assert_eq!(l.mesh.faces, original.faces, "{kind}");
        }
    }
}

#[test]
fn inward_sphere_is_flipped_outward() {
    let mut m = icosphere(0.2, 2);
    m.flip();
    let l = intake::load_bytes(
        &encode(&m, Encoding::Off),
        Format::Off,
        "in.off",
        &LoadOptions::default(),
    )
    .unwrap();
    assert!(l.report.flipped_orientation);
    assert!(l.mesh.volume() > 0.0);
}

#[test]
fn write_atomic_replaces_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.off");
    std::fs::write(&p, b"old").unwrap();
    formwork::atomic::write_atomic(&p, &encode(&icosphere(1.0, 0), Encoding::Off)).unwrap();
    assert!(std::fs::read_to_string(&p).unwrap().starts_with("OFF"));
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temp file left"
    );
}
