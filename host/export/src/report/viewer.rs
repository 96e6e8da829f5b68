//! The report's interactive 3-D view: the shapes and their colourings as one
//! JSON object (meshes as base64 little-endian Float32 / Uint32 arrays, rig
//! frame, m) read by a small hand-written WebGL 1 viewer (`viewer.js`, inline).
//!
//! The colourings are data: every [`Field`] given becomes an entry of the
//! viewer's colouring list, per vertex (interpolated) or per face (flat), on
//! one shape, scalar (the report's colour ramp from the field's minimum to its
//! maximum) or categorical (panel colours). A field a later stage adds (the
//! statics map, for one) shows up without a change to the viewer.

use super::super::frame::ShapeFrame;
use base64::engine::general_purpose::STANDARD as BASE64;
use base64::Engine as _;
use formwork_mesh::TriMesh;
use serde_json::{json, Value};

/// The viewer's script.
const VIEWER_JS: &str = include_str!("viewer.js");

/// Which of the report's shapes a field or seam belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// The target shape.
    Target,
    /// The predicted shape.
    Predicted,
}

impl Which {
    fn index(self) -> usize {
        match self {
            Which::Target => 0,
            Which::Predicted => 1,
        }
    }
}

/// Where a field's values sit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Per {
    /// One value per vertex, interpolated across faces.
    Vertex,
    /// One value per face, drawn flat.
    Face,
}

/// One colouring of the 3-D view.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// Key in the URL hash (`#colour=KEY`) and the list.
    pub key: String,
    /// Label in the list and the legend.
    pub label: String,
    /// Unit the legend prints the values in, after `scale`.
    pub unit: String,
    /// Factor from the values' SI unit to `unit` (1000 for m → mm).
    pub scale: f64,
    /// The shape it colours.
    pub shape: Which,
    /// Per vertex or per face.
    pub per: Per,
    /// Categories (panel indices) instead of a scalar ramp.
    pub categorical: bool,
    /// The values, SI (or category indices).
    pub values: Vec<f64>,
}

/// A seam drawn on a shape: its label, its colour index and its vertices in
/// order.
#[derive(Clone, Debug, PartialEq)]
pub struct SeamLine {
    /// Seam letter.
    pub label: String,
    /// Index into [`super::SEAM_COLOURS`].
    pub colour: usize,
    /// The shape it lies on.
    pub shape: Which,
    /// Vertex indices along the seam.
    pub vertices: Vec<usize>,
    /// Whether the last vertex joins the first.
    pub closed: bool,
}

fn b64_f32(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|v| (v as f32).to_le_bytes())
        .collect();
    BASE64.encode(bytes)
}

fn b64_u32(values: impl IntoIterator<Item = usize>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|v| (v as u32).to_le_bytes())
        .collect();
    BASE64.encode(bytes)
}

/// The viewer's data: shapes (None where absent) in `frame`, fields and seams.
pub fn viewer_data(
    shapes: [Option<&TriMesh>; 2],
    frame: &ShapeFrame,
    fields: &[Field],
    seams: &[SeamLine],
) -> Value {
    let shapes: Vec<Value> = ["target", "predicted"]
        .iter()
        .zip(shapes)
        .map(|(name, mesh)| match mesh {
            Some(m) => json!({
                "name": name,
                "positions": b64_f32(m.positions.iter().flat_map(|p| frame.point(p))),
                "indices": b64_u32(m.faces.iter().flatten().copied()),
            }),
            None => Value::Null,
        })
        .collect();
    let fields: Vec<Value> = fields
        .iter()
        .map(|f| {
            let finite = f.values.iter().copied().filter(|v| v.is_finite());
            let lo = finite.clone().fold(f64::INFINITY, f64::min);
            let hi = finite.fold(f64::NEG_INFINITY, f64::max);
            json!({
                "key": f.key,
                "label": f.label,
                "unit": f.unit,
                "scale": f.scale,
                "shape": f.shape.index(),
                "per": if f.per == Per::Vertex { "vertex" } else { "face" },
                "categorical": f.categorical,
                "min": if lo.is_finite() { lo } else { 0.0 },
                "max": if hi.is_finite() { hi } else { 0.0 },
                "values": b64_f32(f.values.iter().copied()),
            })
        })
        .collect();
    let seams: Vec<Value> = seams
        .iter()
        .map(|s| {
            json!({
                "label": s.label,
                "colour": super::seam_colour(s.colour),
                "shape": s.shape.index(),
                "closed": s.closed,
                "vertices": b64_u32(s.vertices.iter().copied()),
            })
        })
        .collect();
    let ramp: Vec<String> = (0..=8)
        .map(|k| {
            let [r, g, b] = formwork_design::render::ramp(k as f64 / 8.0);
            format!("#{r:02x}{g:02x}{b:02x}")
        })
        .collect();
    json!({
        "shapes": shapes,
        "fields": fields,
        "seams": seams,
        "ramp": ramp,
        "panelColours": super::PANEL_COLOURS,
    })
}

/// The 3-D view's HTML: a hidden block the script reveals (so a page without
/// JavaScript shows only the static renders), the data and the script.
pub fn viewer_html(data: &Value) -> String {
    // "</" cannot appear in the JSON's strings except by an escape: a label
    // with "</script>" must not end the element.
    let text = data.to_string().replace("</", "<\\/");
    format!(
        "<div id=\"fw-viewer\" hidden><div class=\"controls\">\
<label>colouring <select id=\"fw-colour\"></select></label> \
<label><input type=\"checkbox\" id=\"fw-show-target\"> target</label> \
<label><input type=\"checkbox\" id=\"fw-show-predicted\"> predicted</label> \
<label><input type=\"checkbox\" id=\"fw-show-seams\" checked> seams</label> \
<span class=\"hint\">drag to orbit, wheel or pinch to zoom</span></div>\
<canvas id=\"fw-canvas\" width=\"800\" height=\"560\"></canvas>\
<div id=\"fw-legend\"></div></div>\n\
<script type=\"application/json\" id=\"fw-data\">{text}</script>\n<script>{VIEWER_JS}</script>\n"
    )
}
