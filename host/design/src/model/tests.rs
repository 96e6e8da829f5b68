//! The design file: JSON round trip, schema and format checks, panel and seam
//! consistency, and the atomic save.

use super::*;

/// Two triangles forming a unit square, each its own panel, sewn along the diagonal.
pub(super) fn two_panel_square() -> Design {
    let mesh = SewnMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        faces: vec![[0, 1, 2], [0, 2, 3]],
    };
    let panels = vec![
        Panel {
            id: 0,
            vertices_2d: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            triangles: vec![[0, 1, 2]],
            sewn_vertices: vec![0, 1, 2],
            sewn_faces: vec![0],
        },
        Panel {
            id: 1,
            vertices_2d: vec![[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            triangles: vec![[0, 1, 2]],
            sewn_vertices: vec![0, 2, 3],
            sewn_faces: vec![1],
        },
    ];
    let seams = vec![Seam {
        id: 0,
        panels: [0, 1],
        sides: [vec![2, 0], vec![1, 0]],
        sewn_vertices: vec![2, 0],
        closed: false,
    }];
    Design {
        mesh,
        panels,
        seams,
        orientation: Some(Orientation {
            up: [0.0, 0.0, 1.0],
            stability: None,
            filtered: None,
        }),
        supports: Supports::default(),
    }
}

#[test]
fn json_round_trip_is_identity() {
    let d = two_panel_square();
    d.validate().unwrap();
    let back = Design::from_json(&d.to_json(), Path::new("mem")).unwrap();
    assert_eq!(back, d);
}

#[test]
fn unknown_schema_version_is_rejected_by_name() {
    let text = two_panel_square()
        .to_json()
        .replace("\"schema_version\":1", "\"schema_version\":7");
    let err = Design::from_json(&text, Path::new("d.json")).unwrap_err();
    assert!(matches!(
        err,
        ModelError::UnsupportedVersion { found: 7, .. }
    ));
    assert!(
        err.to_string().contains("version 7 is not supported"),
        "{err}"
    );
}

#[test]
fn file_without_format_tag_is_rejected() {
    let err = Design::from_json("{\"schema_version\":1}", Path::new("x.json")).unwrap_err();
    assert!(matches!(err, ModelError::Parse { .. }), "{err}");
}

#[test]
fn inconsistent_panel_corner_is_rejected() {
    let mut d = two_panel_square();
    d.panels[1].sewn_vertices[2] = 1;
    let err = d.validate().unwrap_err();
    assert!(err.to_string().contains("panel 1"), "{err}");
}

#[test]
fn seam_side_must_map_to_its_sewn_vertex() {
    let mut d = two_panel_square();
    d.seams[0].sides[1] = vec![2, 0];
    assert!(d.validate().unwrap_err().to_string().contains("seam 0"));
}

#[test]
fn rest_triangles_follow_sewn_face_order() {
    let d = two_panel_square();
    let rest = d.rest_triangles();
    assert_eq!(rest[1], [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
}

#[test]
fn save_is_atomic_and_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("design.json");
    let d = two_panel_square();
    d.save(&path).unwrap();
    assert_eq!(Design::load(&path).unwrap(), d);
    let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(leftovers, 1, "temporary file left behind");
}
