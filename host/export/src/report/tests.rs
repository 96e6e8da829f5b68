//! The HTML report has every section and no external reference.

use super::super::pattern::{build_pattern, tests::pillow, PatternParams};
use super::*;
use crate::frame::ShapeFrame;
use formwork_mesh::primitives::icosphere;

#[test]
fn report_has_every_section_and_no_external_reference() {
    let pat = build_pattern(&pillow(), &PatternParams::default()).unwrap();
    let target = icosphere(0.1, 2);
    let mut predicted = target.clone();
    for p in &mut predicted.positions {
        p.z *= 0.95;
    }
    let dev = super::super::shape::surface_deviation(&predicted, &target);
    let tdev = super::super::shape::surface_deviation(&target, &predicted);
    let samples: Vec<StabilitySample> = (0..200)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / 200.0;
            let t = k as f64 * 2.399_963;
            let r = (1.0 - z * z).sqrt();
            StabilitySample {
                direction: [r * t.cos(), r * t.sin(), z],
                value: 0.5 * (1.0 + z),
            }
        })
        .collect();
    let plan = formwork_rig::fixtures::with_cable(formwork_rig::fixtures::with_plane(
        formwork_rig::fixtures::ring_plan(3),
    ));
    let html = report_html(&ReportInput {
        title: "sphere <test>",
        metrics: &[Metric::new("objective", "1.0e-3")],
        pattern: &pat,
        stability: &samples,
        up: Some([0.0, 0.0, 1.0]),
        target: &target,
        target_deviation: Some(&tdev),
        predicted: Some(ColouredShape {
            mesh: &predicted,
            deviation: &dev,
        }),
        frame: ShapeFrame::design(),
        panel_study: &[],
        fields: &[Field {
            key: "statics".into(),
            label: "unbalanced load".into(),
            unit: "N".into(),
            scale: 1.0,
            shape: Which::Predicted,
            per: Per::Vertex,
            categorical: false,
            values: vec![0.5; predicted.positions.len()],
        }],
        seams: &[],
        plan: Some(&plan),
    });
    for needle in [
        "<h2>Metrics</h2>",
        "<h2>Panels</h2>",
        "<h2>Stability map</h2>",
        "<h2>Deviation</h2>",
        "<h2>Shape</h2>",
        "<h2>Rig</h2>",
        "<h3>By height</h3>",
        "chosen d",
        "objective",
        // The rig drawing labels each string with its length and tension.
        "S3 380.0 mm, 30.0 N",
        "side view",
        "top view",
        // An extra field joins the 3-D view's colourings as data.
        "\"key\":\"statics\"",
        "\"key\":\"deviation\"",
        "id=\"fw-canvas\"",
    ] {
        assert!(html.contains(needle), "{needle}");
    }
    assert!(html.contains("sphere &lt;test&gt;"));
    // Six static renders (the page without JavaScript), a figure per panel
    // and the rig's two views.
    assert_eq!(html.matches("<figure>").count(), 6 + pat.pieces.len() + 2);
    assert_eq!(
        html.matches("http://").count(),
        html.matches("http://www.w3.org/2000/svg").count(),
        "no external reference"
    );
    assert!(!html.contains("https://") && !html.contains(" src="));
    // The viewer's block is hidden until its script finds WebGL.
    assert!(html.contains("<div id=\"fw-viewer\" hidden>"));
}
