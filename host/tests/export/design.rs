//! The export of a real design: panels made by the panel stage from a mesh,
//! drawn as patterns whose seams pair up exactly.

use formwork::export::from_design::{boundary_loop, pattern_input};
use formwork::export::pattern::{build_pattern, PatternParams};
use formwork::mesh::polygon::{polyline_length, signed_area};
use formwork::mesh::primitives::icosphere;
use formwork::panels::{make_panels, PanelParams};

#[test]
fn sphere_panels_draw_with_matching_seams() {
    let mesh = icosphere(0.15, 3);
    let (design, _) = make_panels(&mesh, &PanelParams::default()).unwrap();
    let input = pattern_input(&design).unwrap();
    let pattern = build_pattern(&input, &PatternParams::default()).unwrap();
    assert_eq!(pattern.pieces.len(), design.panels.len());
    for (panel, piece) in design.panels.iter().zip(&pattern.pieces) {
        let lp = boundary_loop(panel).unwrap();
        let area: f64 = panel
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| panel.vertices_2d[k]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
            })
            .sum();
        assert_eq!(lp.len(), piece.sew.len());
        assert!(
            (signed_area(&piece.sew) - area).abs() < 1e-12 * area.max(1.0),
            "sew line encloses the panel"
        );
        let on_seams: f64 = piece
            .runs
            .iter()
            .filter(|r| r.label.is_some())
            .map(|r| polyline_length(&r.points))
            .sum();
        let all: f64 = piece.runs.iter().map(|r| polyline_length(&r.points)).sum();
        assert!(
            (on_seams - all).abs() < 1e-12,
            "a closed container has no free edge"
        );
    }
    for s in &pattern.seams {
        eprintln!(
            "seam {} lengths {:?} notches {}",
            s.label, s.lengths, s.notches
        );
    }
}
