//! The cutting pattern as SVG at 1:1: width and height in millimetres with a
//! matching viewBox, so one user unit is one millimetre when printed or plotted.
//! The fabric y axis points up; SVG's points down, so y is flipped against the
//! fabric width here and nowhere else.

use super::drawing::{draw_pattern, Layer, PieceDrawing, Primitive, MM_PER_M};
use super::pattern::Pattern;
use nalgebra::Point2;
use std::fmt::Write;

/// Escapes text for XML content and attribute values.
pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn style(layer: Layer) -> &'static str {
    match layer {
        Layer::Cut => "fill:none;stroke:#000;stroke-width:0.5",
        Layer::Sew => "fill:none;stroke:#1f5fbf;stroke-width:0.3;stroke-dasharray:3 1.5",
        Layer::Notch => "fill:none;stroke:#c00;stroke-width:0.5",
        Layer::Grain => "fill:none;stroke:#080;stroke-width:0.4",
        Layer::Text => "fill:#000;stroke:none;font-family:sans-serif",
        Layer::Mark => "fill:none;stroke:#a0a;stroke-width:0.4",
    }
}

/// Draws the pieces into an SVG fragment (no `<svg>` element), fabric frame
/// flipped at height `height_mm`.
pub fn pieces_fragment(drawings: &[PieceDrawing], height_mm: f64) -> String {
    let mut s = String::new();
    let flip = |p: &Point2<f64>| (p.x, height_mm - p.y);
    for d in drawings {
        let _ = writeln!(
            s,
            r#"<g id="{0}" class="panel" data-panel="{0}" data-rotated="{1}">"#,
            xml_escape(&d.label),
            d.rotated
        );
        for sh in &d.shapes {
            let tag = sh
                .tag
                .as_deref()
                .map(|t| format!(r#" data-tag="{}""#, xml_escape(t)))
                .unwrap_or_default();
            let class = sh.layer.name();
            let st = style(sh.layer);
            match &sh.primitive {
                Primitive::Polyline { points, closed } => {
                    let el = if *closed { "polygon" } else { "polyline" };
                    let pts: Vec<String> = points
                        .iter()
                        .map(|p| {
                            let (x, y) = flip(p);
                            format!("{x:.3},{y:.3}")
                        })
                        .collect();
                    let _ = writeln!(
                        s,
                        r#"<{el} class="{class}"{tag} style="{st}" points="{}"/>"#,
                        pts.join(" ")
                    );
                }
                Primitive::Line(a, b) => {
                    let ((x1, y1), (x2, y2)) = (flip(a), flip(b));
                    let _ = writeln!(
                        s,
                        r#"<line class="{class}"{tag} style="{st}" x1="{x1:.3}" y1="{y1:.3}" x2="{x2:.3}" y2="{y2:.3}"/>"#
                    );
                }
                Primitive::Circle(c, r) => {
                    let (x, y) = flip(c);
                    let _ = writeln!(
                        s,
                        r#"<circle class="{class}"{tag} style="{st}" cx="{x:.3}" cy="{y:.3}" r="{r:.3}"/>"#
                    );
                }
                Primitive::Text { at, height, text } => {
                    let (x, y) = flip(at);
                    let _ = writeln!(
                        s,
                        r#"<text class="{class}" style="{st};font-size:{height:.3}px" x="{x:.3}" y="{:.3}" text-anchor="middle">{}</text>"#,
                        y + 0.5 * height,
                        xml_escape(text)
                    );
                }
            }
        }
        s.push_str("</g>\n");
    }
    s
}

/// The whole marker as a standalone SVG document, 1:1 in millimetres.
pub fn pattern_svg(pattern: &Pattern) -> String {
    let width = pattern.layout.length * MM_PER_M;
    let height = pattern.layout.fabric_width * MM_PER_M;
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{width:.3}mm" height="{height:.3}mm" viewBox="0 0 {width:.3} {height:.3}">"#
    );
    let _ = writeln!(
        s,
        "<title>formwork cutting pattern: {} panels, fabric {height:.0} mm wide, {width:.1} mm used</title>",
        pattern.pieces.len()
    );
    let _ = writeln!(
        s,
        r#"<rect class="FABRIC" x="0" y="0" width="{width:.3}" height="{height:.3}" style="fill:none;stroke:#bbb;stroke-width:0.3"/>"#
    );
    s.push_str(&pieces_fragment(&draw_pattern(pattern), height));
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::super::pattern::{build_pattern, tests::pillow, PatternParams};
    use super::*;

    #[test]
    fn pillow_svg_is_in_millimetres_with_every_seam_side() {
        let pat = build_pattern(&pillow(), &PatternParams::default()).unwrap();
        let svg = pattern_svg(&pat);
        let w = pat.layout.length * 1e3;
        assert!(svg.contains(&format!(
            r#"width="{w:.3}mm" height="1500.000mm" viewBox="0 0 {w:.3} 1500.000""#
        )));
        for side in ["A1", "A2", "D1", "D2"] {
            assert!(
                svg.contains(&format!(r#"class="SEW" data-tag="{side}""#)),
                "{side}"
            );
        }
        assert_eq!(svg.matches(r#"class="NOTCH""#).count(), 36);
        assert_eq!(svg.matches("<g ").count(), 2);
        assert_eq!(svg.matches("<g ").count(), svg.matches("</g>").count());
        assert!(xml_escape("a<b&\"c\"") == "a&lt;b&amp;&quot;c&quot;");
    }
}
