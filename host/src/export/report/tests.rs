//! The HTML report has every section and no external reference.

use super::super::pattern::{build_pattern, tests::pillow, PatternParams};
use super::*;
use crate::mesh::primitives::icosphere;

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
    });
    for needle in [
        "<h2>Metrics</h2>",
        "<h2>Panels</h2>",
        "<h2>Stability map</h2>",
        "<h2>Deviation</h2>",
        "chosen d",
        "objective",
    ] {
        assert!(html.contains(needle), "{needle}");
    }
    assert!(html.contains("sphere &lt;test&gt;"));
    assert_eq!(html.matches("<figure>").count(), 6);
    assert!(
        !html.contains("http://")
            || html.matches("http://").count()
                == html.matches("http://www.w3.org/2000/svg").count()
    );
    assert!(!html.contains("<script"));
}
