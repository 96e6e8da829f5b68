//! The supports' checks: vertex references and every kind of unusable number.

use super::*;
use crate::model::tests::two_panel_square;
use crate::model::{CableSupport, PlaneSupport, StringSupport, Supports};
use std::path::Path;

/// The square with one support of each kind, all on existing vertices.
fn supported_square() -> Design {
    let mut d = two_panel_square();
    d.supports = Supports {
        strings: vec![StringSupport {
            anchor: [0.5, 0.5, 1.0],
            vertex: 2,
            rest_length: 0.9,
            stiffness: 1e4,
        }],
        cables: vec![CableSupport {
            vertices: vec![0, 1, 2, 3],
            rest_length: 3.8,
            stiffness: 1e4,
        }],
        planes: vec![PlaneSupport {
            point: [0.0, 0.0, -0.1],
            normal: [0.0, 0.0, 1.0],
            stiffness: 1e5,
            contact: vec![0, 1],
        }],
    };
    d
}

#[test]
fn supports_on_existing_vertices_are_valid_and_round_trip() {
    let d = supported_square();
    d.validate().unwrap();
    let back = Design::from_json(&d.to_json(), Path::new("mem")).unwrap();
    assert_eq!(back, d);
}

#[test]
fn string_attached_past_the_mesh_is_rejected_naming_it() {
    let mut d = supported_square();
    d.supports.strings[0].vertex = 4;
    let err = d.validate().unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::SupportVertex {
                support: SupportRef::String { string: 0 },
                vertex: 4,
                vertices: 4
            }
        ),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "invalid design: string 0 (its attachment) refers to sewn vertex 4, but the mesh has 4 vertices"
    );
}

#[test]
fn cable_point_past_the_mesh_is_rejected_naming_it() {
    let mut d = supported_square();
    d.supports.cables[0].vertices[2] = 17;
    let err = d.validate().unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::SupportVertex {
                support: SupportRef::Cable { cable: 0, point: 2 },
                vertex: 17,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("cable 0 (point 2"), "{err}");
}

#[test]
fn cable_of_two_vertices_is_rejected() {
    let mut d = supported_square();
    d.supports.cables[0].vertices.truncate(2);
    let err = d.validate().unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::ShortCable {
                cable: 0,
                points: 2
            }
        ),
        "{err:?}"
    );
}

#[test]
fn plane_contact_past_the_mesh_is_rejected_naming_it() {
    let mut d = supported_square();
    d.supports.planes[0].contact.push(9);
    let err = d.validate().unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::SupportVertex {
                support: SupportRef::Plane { plane: 0, entry: 2 },
                vertex: 9,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn design_file_with_a_bad_support_does_not_load() {
    let mut d = supported_square();
    d.supports.strings[0].vertex = 40;
    let err = Design::from_json(&d.to_json(), Path::new("d.json")).unwrap_err();
    assert!(
        matches!(err, ModelError::SupportVertex { vertex: 40, .. }),
        "{err:?}"
    );
}

/// A change to the supported square and the error it must give.
type Case = (fn(&mut Supports), SupportId, SupportField, ValueProblem);

/// Every number a support holds, broken each way it can be broken.
const BROKEN: [Case; 16] = [
    (
        |s| s.strings[0].anchor[1] = f64::NAN,
        SupportId::String(0),
        SupportField::Anchor,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.strings[0].anchor[2] = f64::INFINITY,
        SupportId::String(0),
        SupportField::Anchor,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.strings[0].rest_length = 0.0,
        SupportId::String(0),
        SupportField::RestLength,
        ValueProblem::NotPositive { value: 0.0 },
    ),
    (
        |s| s.strings[0].rest_length = -0.5,
        SupportId::String(0),
        SupportField::RestLength,
        ValueProblem::NotPositive { value: -0.5 },
    ),
    (
        |s| s.strings[0].rest_length = f64::NAN,
        SupportId::String(0),
        SupportField::RestLength,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.strings[0].stiffness = -1e4,
        SupportId::String(0),
        SupportField::Stiffness,
        ValueProblem::NotPositive { value: -1e4 },
    ),
    (
        |s| s.strings[0].stiffness = f64::INFINITY,
        SupportId::String(0),
        SupportField::Stiffness,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.cables[0].rest_length = -3.8,
        SupportId::Cable(0),
        SupportField::RestLength,
        ValueProblem::NotPositive { value: -3.8 },
    ),
    (
        |s| s.cables[0].rest_length = f64::INFINITY,
        SupportId::Cable(0),
        SupportField::RestLength,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.cables[0].stiffness = 0.0,
        SupportId::Cable(0),
        SupportField::Stiffness,
        ValueProblem::NotPositive { value: 0.0 },
    ),
    (
        |s| s.cables[0].stiffness = f64::NAN,
        SupportId::Cable(0),
        SupportField::Stiffness,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.planes[0].point[0] = f64::NEG_INFINITY,
        SupportId::Plane(0),
        SupportField::Point,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.planes[0].normal = [0.0, 0.0, 2.0],
        SupportId::Plane(0),
        SupportField::Normal,
        ValueProblem::NotUnit { length: 2.0 },
    ),
    (
        |s| s.planes[0].normal = [0.0; 3],
        SupportId::Plane(0),
        SupportField::Normal,
        ValueProblem::NotUnit { length: 0.0 },
    ),
    (
        |s| s.planes[0].normal[0] = f64::NAN,
        SupportId::Plane(0),
        SupportField::Normal,
        ValueProblem::NotFinite,
    ),
    (
        |s| s.planes[0].stiffness = -1e5,
        SupportId::Plane(0),
        SupportField::Stiffness,
        ValueProblem::NotPositive { value: -1e5 },
    ),
];

#[test]
fn every_unusable_support_number_is_rejected_naming_support_and_field() {
    for (k, (spoil, support, field, problem)) in BROKEN.into_iter().enumerate() {
        let mut d = supported_square();
        spoil(&mut d.supports);
        let err = d.validate().unwrap_err();
        match err {
            ModelError::SupportValue {
                support: s,
                field: f,
                problem: p,
            } => assert_eq!((s, f, p), (support, field, problem), "case {k}"),
            other => panic!("case {k}: {other:?}"),
        }
    }
}

#[test]
fn a_support_value_error_reads_kind_index_field_and_cause() {
    let mut d = supported_square();
    d.supports.cables.push(d.supports.cables[0].clone());
    d.supports.cables[1].rest_length = -3.8;
    assert_eq!(
        d.validate().unwrap_err().to_string(),
        "invalid design: cable 1 rest_length is -3.8, it must be positive"
    );
    let mut d = supported_square();
    d.supports.planes[0].normal = [0.0, 0.6, 0.6];
    let msg = d.validate().unwrap_err().to_string();
    assert!(
        msg.starts_with("invalid design: plane 0 normal has length 0.84")
            && msg.ends_with("it must be a unit vector"),
        "{msg}"
    );
}

#[test]
fn a_normal_off_unit_length_by_rounding_only_is_accepted() {
    let mut d = supported_square();
    let c = std::f64::consts::FRAC_1_SQRT_2;
    d.supports.planes[0].normal = [c, 0.0, c];
    d.validate().unwrap();
}

#[test]
fn a_design_file_with_a_negative_stiffness_does_not_load() {
    let mut d = supported_square();
    d.supports.planes[0].stiffness = -1.0;
    let err = Design::from_json(&d.to_json(), Path::new("d.json")).unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::SupportValue {
                support: SupportId::Plane(0),
                field: SupportField::Stiffness,
                ..
            }
        ),
        "{err:?}"
    );
}
