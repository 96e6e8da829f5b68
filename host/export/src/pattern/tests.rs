//! The pattern on a two-panel pillow: matched seams, outward notches, free-edge runs,
//! and malformed seams or marks refused by name.

use super::*;
use formwork_mesh::polygon::perimeter;

/// Two 0.2 m × 0.15 m panels sewn edge to edge all round (a pillow); the
/// second is the mirror image of the first, so its outline runs clockwise.
pub(crate) fn pillow() -> PatternInput {
    let front = vec![
        Point2::new(0.0, 0.0),
        Point2::new(0.2, 0.0),
        Point2::new(0.2, 0.15),
        Point2::new(0.0, 0.15),
    ];
    let back: Vec<Point2<f64>> = front.iter().map(|p| Point2::new(-p.x, p.y)).collect();
    let seams = (0..4)
        .map(|i| SeamInput {
            sides: [
                SeamSide {
                    panel: 0,
                    vertices: vec![i, (i + 1) % 4],
                },
                SeamSide {
                    panel: 1,
                    vertices: vec![i, (i + 1) % 4],
                },
            ],
        })
        .collect();
    PatternInput {
        panels: vec![
            PanelOutline {
                label: "P1".into(),
                outline: front,
            },
            PanelOutline {
                label: "P2".into(),
                outline: back,
            },
        ],
        seams,
        attachments: vec![AttachmentInput {
            label: "S1".into(),
            panel: 0,
            position: Point2::new(0.1, 0.12),
        }],
        cables: vec![CableInput {
            label: "C1".into(),
            panel: 1,
            path: vec![Point2::new(-0.19, 0.05), Point2::new(-0.01, 0.05)],
        }],
    }
}

#[test]
fn pillow_seams_match_and_notches_point_out() {
    let pat = build_pattern(&pillow(), &PatternParams::default()).unwrap();
    assert_eq!(pat.seams.len(), 4);
    for s in &pat.seams {
        assert!((s.lengths[0] - s.lengths[1]).abs() < 1e-12);
    }
    assert_eq!(
        pat.seams[0].notches, 5,
        "0.2 m at 50 mm: 4 intervals, both ends"
    );
    assert_eq!(pat.seams[1].notches, 4, "0.15 m at 50 mm: 3 intervals");
    for piece in &pat.pieces {
        assert_eq!(piece.notches.len(), 2 * 5 + 2 * 4);
        for n in &piece.notches {
            let probe = n.mark.at + n.mark.outward * 1e-3;
            assert!(
                !contains(&piece.sew, &probe),
                "notch normal points into {}",
                piece.label
            );
            assert!(contains(&piece.cut, &probe));
        }
        let run_length: f64 = piece.runs.iter().map(|r| polyline_length(&r.points)).sum();
        assert!((run_length - perimeter(&piece.sew)).abs() < 1e-12);
        assert_eq!(piece.runs.len(), 4);
        assert!(piece.runs.iter().all(|r| r.label.is_some()));
        assert!((signed_area(&piece.cut) - 0.22 * 0.17).abs() < 1e-12);
        assert!(piece.grain[0].y == piece.grain[1].y && piece.grain[0].x < piece.grain[1].x);
    }
    let texts: Vec<&str> = pat.pieces[1]
        .labels
        .iter()
        .map(|l| l.text.as_str())
        .collect();
    assert_eq!(texts, ["P2", "A2", "B2", "C2", "D2", "C1"]);
    assert_eq!(pat.pieces[0].attachments.len(), 1);
}

#[test]
fn free_edges_form_their_own_runs() {
    let mut input = pillow();
    input.seams.truncate(3);
    let pat = build_pattern(&input, &PatternParams::default()).unwrap();
    let free: Vec<_> = pat.pieces[0]
        .runs
        .iter()
        .filter(|r| r.label.is_none())
        .collect();
    assert_eq!(free.len(), 1);
    assert!((polyline_length(&free[0].points) - 0.15).abs() < 1e-12);
}

#[test]
fn malformed_seams_and_marks_are_refused_by_name() {
    let mut input = pillow();
    input.seams[2].sides[1].vertices = vec![0, 2];
    let err = build_pattern(&input, &PatternParams::default()).unwrap_err();
    assert!(err.to_string().starts_with("seam C side 2:"), "{err}");

    let mut input = pillow();
    input.seams[1].sides[0].vertices = vec![0, 1];
    let err = build_pattern(&input, &PatternParams::default()).unwrap_err();
    assert!(err.to_string().contains("already on seam side A1"), "{err}");

    let mut input = pillow();
    input.attachments[0].panel = 7;
    let err = build_pattern(&input, &PatternParams::default()).unwrap_err();
    assert!(
        matches!(err, PatternError::NoSuchPanel { panel: 7, .. }),
        "{err}"
    );
}

#[test]
fn interior_point_of_a_c_shape_is_inside() {
    let c = vec![
        Point2::new(0.0, 0.0),
        Point2::new(1.0, 0.0),
        Point2::new(1.0, 0.2),
        Point2::new(0.2, 0.2),
        Point2::new(0.2, 0.8),
        Point2::new(1.0, 0.8),
        Point2::new(1.0, 1.0),
        Point2::new(0.0, 1.0),
    ];
    assert!(!contains(&c, &centroid(&c)));
    assert!(contains(&c, &interior_point(&c)));
}
