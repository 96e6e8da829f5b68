//! The panels as the report draws them: one figure per panel, all at one
//! scale (the largest panel's longer side 440 px), filled with the panel's
//! colour and with each seam in its own colour — the 3-D view's colours — with
//! the cutting pattern's labels, notches and grain arrow.

use super::super::drawing::{PieceDrawing, Primitive};
use super::super::pattern::Pattern;
use super::super::svg::{pieces_fragment, xml_escape};
use super::{panel_colour, seam_colour};
use std::fmt::Write;

/// Longer side of the largest panel, px.
const LARGEST_PX: f64 = 440.0;
/// Margin around each panel, mm.
const MARGIN_MM: f64 = 12.0;

/// Bounds (x₀, y₀, x₁, y₁) of a piece's drawing, mm, fabric frame.
fn bounds(d: &PieceDrawing) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut add = |x: f64, y: f64| {
        b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    };
    for sh in &d.shapes {
        match &sh.primitive {
            Primitive::Polyline { points, .. } => points.iter().for_each(|p| add(p.x, p.y)),
            Primitive::Line(a, c) => {
                add(a.x, a.y);
                add(c.x, c.y);
            }
            Primitive::Circle(c, r) => {
                add(c.x - r, c.y - r);
                add(c.x + r, c.y + r);
            }
            Primitive::Text { at, .. } => add(at.x, at.y),
        }
    }
    b
}

/// The CSS that colours every panel's fill and every seam's sew runs and
/// notches (both sides) in `pattern`.
pub fn panel_css(pattern: &Pattern) -> String {
    let mut s = String::from(
        "svg.piece .CUT{stroke-width:1.2px!important;vector-effect:non-scaling-stroke;fill-opacity:.3}\
svg.piece .SEW,svg.piece .NOTCH,svg.piece .GRAIN,svg.piece .MARK{vector-effect:non-scaling-stroke}\
svg.piece .SEW{stroke-width:1px!important}svg.piece .GRAIN{stroke-width:1.5px!important}",
    );
    for (i, p) in pattern.pieces.iter().enumerate() {
        let _ = write!(
            s,
            "svg.piece [data-panel=\"{0}\"] .CUT{{fill:{1}!important}}",
            xml_escape(&p.label),
            panel_colour(i)
        );
    }
    for (k, m) in pattern.seams.iter().enumerate() {
        let _ = write!(
            s,
            "svg.piece [data-tag=\"{0}1\"],svg.piece [data-tag=\"{0}2\"]{{stroke:{1}!important;stroke-width:3px!important;stroke-dasharray:none!important}}",
            xml_escape(&m.label),
            seam_colour(k)
        );
    }
    s
}

/// Every panel as its own figure, all at one scale, with a caption giving
/// its size and the seams on it.
pub fn panel_figures(pattern: &Pattern, drawings: &[PieceDrawing]) -> String {
    let all: Vec<[f64; 4]> = drawings.iter().map(bounds).collect();
    let largest = all
        .iter()
        .map(|b| (b[2] - b[0]).max(b[3] - b[1]))
        .fold(1.0, f64::max)
        + 2.0 * MARGIN_MM;
    let px = LARGEST_PX / largest;
    let mut s = String::from("<div class=\"views\">");
    for (d, b) in drawings.iter().zip(&all) {
        // pieces_fragment flips y about 0 (y ↦ −y): SVG y points down.
        let (x0, y0) = (b[0] - MARGIN_MM, -b[3] - MARGIN_MM);
        let (w, h) = (b[2] - b[0] + 2.0 * MARGIN_MM, b[3] - b[1] + 2.0 * MARGIN_MM);
        let seams: Vec<&str> = pattern
            .seams
            .iter()
            .filter(|m| {
                d.shapes.iter().any(|sh| {
                    sh.tag
                        .as_deref()
                        .is_some_and(|t| t.strip_suffix(['1', '2']) == Some(m.label.as_str()))
                })
            })
            .map(|m| m.label.as_str())
            .collect();
        let _ = write!(
            s,
            "<figure><svg class=\"piece\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"{x0:.2} {y0:.2} {w:.2} {h:.2}\">{}</svg>\
<figcaption>{} — {:.0} × {:.0} mm (with allowance){}; grain arrow: warp</figcaption></figure>",
            w * px,
            h * px,
            pieces_fragment(std::slice::from_ref(d), 0.0),
            xml_escape(&d.label),
            b[2] - b[0],
            b[3] - b[1],
            if seams.is_empty() {
                String::new()
            } else {
                format!(", seams {}", seams.join(", "))
            }
        );
    }
    let _ = write!(
        s,
        "</div><p class=\"note\">All panels at one scale: 100 mm = {:.0} px.</p>",
        100.0 * px
    );
    s
}
