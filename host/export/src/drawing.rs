//! The pattern as drawing primitives on the fabric, in millimetres: what the SVG
//! and DXF writers both draw, so the two files always show the same thing.
//!
//! Fabric frame: x along the roll (warp) from the start of the marker, y across
//! the roll from its lower edge, both mm, y up (the SVG writer flips it).

use super::layout::Placement;
use super::pattern::{Pattern, Piece};
use nalgebra::{Point2, Vector2};

/// Millimetres per metre: the only unit conversion of the pattern writers.
pub const MM_PER_M: f64 = 1000.0;

/// Drawing layers (the DXF layer names; AAMA/ASTM D6673-style roles).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Layer {
    /// Cut line (the piece boundary).
    Cut,
    /// Sew line.
    Sew,
    /// Seam notches.
    Notch,
    /// Grain line (warp direction).
    Grain,
    /// Labels.
    Text,
    /// Attachment marks for strings and cables.
    Mark,
}

impl Layer {
    /// Every layer, in drawing order.
    pub const ALL: [Layer; 6] = [
        Layer::Cut,
        Layer::Sew,
        Layer::Notch,
        Layer::Grain,
        Layer::Text,
        Layer::Mark,
    ];

    /// The layer's name in the DXF and the SVG class.
    pub fn name(self) -> &'static str {
        match self {
            Layer::Cut => "CUT",
            Layer::Sew => "SEW",
            Layer::Notch => "NOTCH",
            Layer::Grain => "GRAIN",
            Layer::Text => "TEXT",
            Layer::Mark => "MARK",
        }
    }
}

/// A drawing primitive, mm.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// A polyline, closed or open.
    Polyline {
        /// Vertices, mm.
        points: Vec<Point2<f64>>,
        /// Whether the last vertex joins the first.
        closed: bool,
    },
    /// A straight segment, mm.
    Line(Point2<f64>, Point2<f64>),
    /// A circle: centre and radius, mm.
    Circle(Point2<f64>, f64),
    /// A text centred on a point, cap height in mm.
    Text {
        /// Centre, mm.
        at: Point2<f64>,
        /// Cap height, mm.
        height: f64,
        /// The text.
        text: String,
    },
}

/// A primitive on a layer, with the seam side or mark it belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// Layer.
    pub layer: Layer,
    /// E.g. "A1" for a seam side's sew run and notches, "S1" for a mark.
    pub tag: Option<String>,
    /// The geometry.
    pub primitive: Primitive,
}

/// One piece drawn on the fabric.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceDrawing {
    /// Panel label.
    pub label: String,
    /// Lower-left corner of the piece's cut-line bounds on the fabric, mm.
    pub origin: Point2<f64>,
    /// Whether the piece is turned by 180°.
    pub rotated: bool,
    /// Its shapes, fabric frame, mm.
    pub shapes: Vec<Shape>,
}

/// Notch depth into the allowance, from the cut line towards the sew line, as a
/// fraction of the allowance: deep enough to see, never reaching the seam.
const NOTCH_DEPTH: f64 = 0.5;
/// Grain arrow head length, mm.
const ARROW_MM: f64 = 6.0;
/// Attachment mark radius, mm.
const MARK_MM: f64 = 4.0;

fn shape(layer: Layer, tag: Option<&str>, primitive: Primitive) -> Shape {
    Shape {
        layer,
        tag: tag.map(str::to_owned),
        primitive,
    }
}

/// Draws one piece at its placement.
pub fn draw_piece(piece: &Piece, place: &Placement, allowance: f64) -> PieceDrawing {
    let mm = |p: &Point2<f64>| Point2::from(place.apply(p).coords * MM_PER_M);
    let turn = |v: &Vector2<f64>| if place.rotated { -v } else { *v };
    let mut shapes = Vec::new();
    let cut: Vec<Point2<f64>> = piece.cut.iter().map(mm).collect();
    let origin = cut
        .iter()
        .fold(Point2::new(f64::INFINITY, f64::INFINITY), |lo, p| {
            Point2::new(lo.x.min(p.x), lo.y.min(p.y))
        });
    shapes.push(shape(
        Layer::Cut,
        None,
        Primitive::Polyline {
            points: cut,
            closed: true,
        },
    ));
    for run in &piece.runs {
        shapes.push(shape(
            Layer::Sew,
            run.label.as_deref(),
            Primitive::Polyline {
                points: run.points.iter().map(mm).collect(),
                closed: false,
            },
        ));
    }
    for n in &piece.notches {
        let out = turn(&n.mark.outward) * (allowance * MM_PER_M);
        let at = mm(&n.mark.at);
        shapes.push(shape(
            Layer::Notch,
            Some(&n.seam),
            Primitive::Line(at + out, at + out * (1.0 - NOTCH_DEPTH)),
        ));
    }
    let [g0, g1] = [mm(&piece.grain[0]), mm(&piece.grain[1])];
    shapes.push(shape(Layer::Grain, None, Primitive::Line(g0, g1)));
    let dir = (g1 - g0).try_normalize(0.0).unwrap_or_else(Vector2::x);
    let side = Vector2::new(-dir.y, dir.x);
    for (tip, back) in [(g1, -dir), (g0, dir)] {
        for s in [1.0, -1.0] {
            let head = tip + (back + side * (0.5 * s)) * ARROW_MM;
            shapes.push(shape(Layer::Grain, None, Primitive::Line(tip, head)));
        }
    }
    for label in &piece.labels {
        shapes.push(shape(
            Layer::Text,
            None,
            Primitive::Text {
                at: mm(&label.at),
                height: label.height * MM_PER_M,
                text: label.text.clone(),
            },
        ));
    }
    for (name, at) in &piece.attachments {
        let c = mm(at);
        shapes.push(shape(
            Layer::Mark,
            Some(name),
            Primitive::Circle(c, MARK_MM),
        ));
        for d in [Vector2::x(), Vector2::y()] {
            shapes.push(shape(
                Layer::Mark,
                Some(name),
                Primitive::Line(c - d * (1.5 * MARK_MM), c + d * (1.5 * MARK_MM)),
            ));
        }
    }
    for (name, path) in &piece.cables {
        shapes.push(shape(
            Layer::Mark,
            Some(name),
            Primitive::Polyline {
                points: path.iter().map(mm).collect(),
                closed: false,
            },
        ));
    }
    PieceDrawing {
        label: piece.label.clone(),
        origin,
        rotated: place.rotated,
        shapes,
    }
}

/// Every piece of the pattern drawn at its placement.
pub fn draw_pattern(pattern: &Pattern) -> Vec<PieceDrawing> {
    pattern
        .pieces
        .iter()
        .zip(&pattern.layout.placements)
        .map(|(piece, place)| draw_piece(piece, place, pattern.params.seam_allowance))
        .collect()
}
