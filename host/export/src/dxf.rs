//! The cutting pattern as an AutoCAD R12 (AC1009) ASCII DXF in millimetres, the
//! dialect cutting plotters and pattern CAD read most widely.
//!
//! Structure, in the AAMA / ASTM D6673 spirit: every piece is a BLOCK named by
//! its panel label, drawn relative to the lower-left corner of its cut line and
//! INSERTed at that corner on the marker; layers CUT (piece boundary), SEW,
//! NOTCH, GRAIN, TEXT and MARK (string and cable attachment). Each sew-line run
//! and notch carries extended data (application FORMWORK) naming its seam side,
//! e.g. "A1", or "free" for an unsewn run, so a reader can re-measure every seam.

use super::drawing::{draw_pattern, Layer, PieceDrawing, Primitive, MM_PER_M};
use super::pattern::Pattern;
use nalgebra::Point2;
use std::fmt::Write;

/// Registered application name of the extended data.
pub const APP_ID: &str = "FORMWORK";

fn color(layer: Layer) -> i32 {
    match layer {
        Layer::Cut => 7,
        Layer::Sew => 5,
        Layer::Notch => 1,
        Layer::Grain => 3,
        Layer::Text => 7,
        Layer::Mark => 6,
    }
}

/// Appends group-code/value pairs, one per line each.
struct Dxf(String);

impl Dxf {
    fn pair(&mut self, code: i32, value: impl std::fmt::Display) {
        let _ = write!(self.0, "{code:>3}\n{value}\n");
    }
    fn point(&mut self, base: i32, p: &Point2<f64>) {
        self.pair(base, format!("{:.4}", p.x));
        self.pair(base + 10, format!("{:.4}", p.y));
        self.pair(base + 20, "0.0");
    }
    fn xdata(&mut self, tag: Option<&str>, layer: Layer) {
        if layer == Layer::Sew || tag.is_some() {
            self.pair(1001, APP_ID);
            self.pair(1000, tag.unwrap_or("free"));
        }
    }
    fn table(&mut self, name: &str, entries: usize) {
        self.pair(0, "TABLE");
        self.pair(2, name);
        self.pair(70, entries);
    }
}

fn entities(out: &mut Dxf, drawing: &PieceDrawing) {
    let local = |p: &Point2<f64>| Point2::from(p - drawing.origin);
    for sh in &drawing.shapes {
        let layer = sh.layer.name();
        match &sh.primitive {
            Primitive::Polyline { points, closed } => {
                out.pair(0, "POLYLINE");
                out.pair(8, layer);
                out.pair(66, 1);
                out.point(10, &Point2::origin());
                out.pair(70, if *closed { 1 } else { 0 });
                out.xdata(sh.tag.as_deref(), sh.layer);
                for p in points {
                    out.pair(0, "VERTEX");
                    out.pair(8, layer);
                    out.point(10, &local(p));
                }
                out.pair(0, "SEQEND");
                out.pair(8, layer);
            }
            Primitive::Line(a, b) => {
                out.pair(0, "LINE");
                out.pair(8, layer);
                out.point(10, &local(a));
                out.point(11, &local(b));
                out.xdata(sh.tag.as_deref(), sh.layer);
            }
            Primitive::Circle(c, r) => {
                out.pair(0, "CIRCLE");
                out.pair(8, layer);
                out.point(10, &local(c));
                out.pair(40, format!("{r:.4}"));
                out.xdata(sh.tag.as_deref(), sh.layer);
            }
            Primitive::Text { at, height, text } => {
                // Centred text: alignment 72 = 1 (centre), 73 = 2 (middle); the
                // alignment point (11) is what counts, 10 is required anyway.
                let p = local(at);
                out.pair(0, "TEXT");
                out.pair(8, layer);
                out.point(10, &p);
                out.pair(40, format!("{height:.4}"));
                out.pair(1, text.replace(['\n', '\r'], " "));
                out.pair(72, 1);
                out.point(11, &p);
                out.pair(73, 2);
            }
        }
    }
}

/// The marker as an R12 ASCII DXF, mm.
pub fn pattern_dxf(pattern: &Pattern) -> String {
    let drawings = draw_pattern(pattern);
    let width = pattern.layout.length * MM_PER_M;
    let height = pattern.layout.fabric_width * MM_PER_M;
    let mut d = Dxf(String::new());
    d.pair(999, "formwork cutting pattern, millimetres");
    d.pair(0, "SECTION");
    d.pair(2, "HEADER");
    d.pair(9, "$ACADVER");
    d.pair(1, "AC1009");
    d.pair(9, "$INSUNITS");
    d.pair(70, 4);
    d.pair(9, "$MEASUREMENT");
    d.pair(70, 1);
    d.pair(9, "$EXTMIN");
    d.point(10, &Point2::origin());
    d.pair(9, "$EXTMAX");
    d.point(10, &Point2::new(width, height));
    d.pair(0, "ENDSEC");

    d.pair(0, "SECTION");
    d.pair(2, "TABLES");
    d.table("LTYPE", 1);
    d.pair(0, "LTYPE");
    d.pair(2, "CONTINUOUS");
    d.pair(70, 0);
    d.pair(3, "Solid line");
    d.pair(72, 65);
    d.pair(73, 0);
    d.pair(40, "0.0");
    d.pair(0, "ENDTAB");
    d.table("LAYER", Layer::ALL.len() + 1);
    for (name, col) in
        std::iter::once(("0", 7)).chain(Layer::ALL.iter().map(|l| (l.name(), color(*l))))
    {
        d.pair(0, "LAYER");
        d.pair(2, name);
        d.pair(70, 0);
        d.pair(62, col);
        d.pair(6, "CONTINUOUS");
    }
    d.pair(0, "ENDTAB");
    d.table("STYLE", 1);
    d.pair(0, "STYLE");
    d.pair(2, "STANDARD");
    d.pair(70, 0);
    d.pair(40, "0.0");
    d.pair(41, "1.0");
    d.pair(50, "0.0");
    d.pair(71, 0);
    d.pair(42, "2.5");
    d.pair(3, "txt");
    d.pair(4, "");
    d.pair(0, "ENDTAB");
    d.table("APPID", 2);
    for app in ["ACAD", APP_ID] {
        d.pair(0, "APPID");
        d.pair(2, app);
        d.pair(70, 0);
    }
    d.pair(0, "ENDTAB");
    d.pair(0, "ENDSEC");

    d.pair(0, "SECTION");
    d.pair(2, "BLOCKS");
    for drawing in &drawings {
        d.pair(0, "BLOCK");
        d.pair(8, "0");
        d.pair(2, &drawing.label);
        d.pair(70, 0);
        d.point(10, &Point2::origin());
        d.pair(3, &drawing.label);
        entities(&mut d, drawing);
        d.pair(0, "ENDBLK");
        d.pair(8, "0");
    }
    d.pair(0, "ENDSEC");

    d.pair(0, "SECTION");
    d.pair(2, "ENTITIES");
    for drawing in &drawings {
        d.pair(0, "INSERT");
        d.pair(8, "0");
        d.pair(2, &drawing.label);
        d.point(10, &drawing.origin);
    }
    d.pair(0, "ENDSEC");
    d.pair(0, "EOF");
    d.0
}

#[cfg(test)]
mod tests {
    use super::super::pattern::{build_pattern, tests::pillow, PatternParams};
    use super::*;

    /// The file is a well-formed sequence of (group code, value) pairs whose
    /// sections open and close, with one block and insert per panel.
    #[test]
    fn pillow_dxf_is_well_formed_r12() {
        let pat = build_pattern(&pillow(), &PatternParams::default()).unwrap();
        let dxf = pattern_dxf(&pat);
        let lines: Vec<&str> = dxf.lines().collect();
        assert_eq!(lines.len() % 2, 0);
        let pairs: Vec<(i32, &str)> = lines
            .chunks(2)
            .map(|c| (c[0].trim().parse::<i32>().expect("group code"), c[1]))
            .collect();
        let count = |v: &str| pairs.iter().filter(|p| p.0 == 0 && p.1 == v).count();
        assert_eq!(count("SECTION"), 4);
        assert_eq!(count("ENDSEC"), 4);
        assert_eq!(count("BLOCK"), 2);
        assert_eq!(count("INSERT"), 2);
        assert_eq!(count("POLYLINE"), count("SEQEND"));
        assert_eq!(pairs.last(), Some(&(0, "EOF")));
        assert!(dxf.contains("AC1009"));
        let tagged = pairs.iter().filter(|p| p.0 == 1000 && p.1 == "B2").count();
        assert_eq!(tagged, 1 + 4, "B2's sew run and its four notches");
    }
}
