//! `report.html`: one self-contained page (no external resources, opens
//! offline): an interactive 3-D view of the target and predicted shapes
//! ([`viewer`]: WebGL, inline script) with the static renders beside it as the
//! page without JavaScript shows them, the metrics, every panel at a readable
//! scale in the 3-D view's colours ([`panels`]), the marker, the rig drawn
//! from its plan ([`rig`]), the stability map, a deviation histogram and the
//! deviation by height ([`height`]), all drawn by this crate as inline SVG.

pub mod axes;
pub mod height;
pub mod panels;
pub mod rig;
pub mod study;
pub mod viewer;

use super::drawing::{draw_pattern, Primitive, MM_PER_M};
use super::frame::ShapeFrame;
use super::pattern::Pattern;
use super::render::{render_mesh_svg, View};
use super::svg::{pieces_fragment, xml_escape};
use formwork_design::render::ramp;
use formwork_design::stability_map::StabilityMap;
use formwork_mesh::TriMesh;
use formwork_rig::plan::RigPlan;
use std::fmt::Write;
use viewer::{viewer_data, viewer_html, Field, Per, SeamLine, Which};

/// Panel colours, by panel index (cycled): the panel figures' fills and the
/// 3-D view's panel colouring.
pub const PANEL_COLOURS: [&str; 12] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac", "#86bcb6", "#d37295",
];

/// Seam (and string) colours, by index (cycled): the panel figures' sew
/// lines, the 3-D view's seam lines and the rig drawing's cords.
pub const SEAM_COLOURS: [&str; 10] = [
    "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22",
    "#ff7f0e", "#393b79",
];

/// The colour of panel `i`.
pub fn panel_colour(i: usize) -> &'static str {
    PANEL_COLOURS[i % PANEL_COLOURS.len()]
}

/// The colour of seam (or string) `k`.
pub fn seam_colour(k: usize) -> &'static str {
    SEAM_COLOURS[k % SEAM_COLOURS.len()]
}

/// One row of the metrics table.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    /// What is measured.
    pub name: String,
    /// The value, formatted with its unit.
    pub value: String,
}

impl Metric {
    /// A row from a name and a formatted value.
    pub fn new(name: impl Into<String>, value: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value: value.into(),
        }
    }
}

/// One sample of the suspension stability map Φ̂(d).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilitySample {
    /// Unit direction d, design frame.
    pub direction: [f64; 3],
    /// Normalised stability Φ̂ ∈ [0, 1].
    pub value: f64,
}

/// The samples of a computed stability map, Φ̂ per direction.
pub fn stability_samples(map: &StabilityMap) -> Vec<StabilitySample> {
    map.samples()
        .iter()
        .map(|s| StabilitySample {
            direction: [s.direction.x, s.direction.y, s.direction.z],
            value: s.phi_hat,
        })
        .collect()
}

/// A shape with a per-vertex deviation, m.
#[derive(Clone, Copy, Debug)]
pub struct ColouredShape<'a> {
    /// The mesh, m.
    pub mesh: &'a TriMesh,
    /// Distance of each vertex to the other shape, m.
    pub deviation: &'a [f64],
}

/// Everything the report shows.
#[derive(Clone, Copy, Debug)]
pub struct ReportInput<'a> {
    /// Page title (the model name).
    pub title: &'a str,
    /// Metrics rows, in order.
    pub metrics: &'a [Metric],
    /// The cutting pattern.
    pub pattern: &'a Pattern,
    /// Stability map samples (empty when not computed).
    pub stability: &'a [StabilitySample],
    /// The chosen hanging direction, if any.
    pub up: Option<[f64; 3]>,
    /// The target shape, with its deviation from the prediction when known.
    pub target: &'a TriMesh,
    /// Deviation of the target's vertices from the predicted surface, m.
    pub target_deviation: Option<&'a [f64]>,
    /// The predicted shape, if a forward solve was run.
    pub predicted: Option<ColouredShape<'a>>,
    /// The rig frame (z = d) the 3-D view, the height plot and the rig
    /// drawing are in.
    pub frame: ShapeFrame,
    /// The 3-D view's colourings besides the deviation, which the report
    /// adds itself (panels, wrinkle-prone faces, principal tension, statics …).
    pub fields: &'a [Field],
    /// Seams drawn in the 3-D view.
    pub seams: &'a [SeamLine],
    /// The rig plan, drawn when given.
    pub plan: Option<&'a RigPlan>,
    /// The panel-count study's rows (empty: none was run).
    pub panel_study: &'a [study::StudyRow],
}

const STYLE: &str = "body{font-family:sans-serif;margin:24px;color:#222;max-width:1200px}\
h1{font-size:22px}h2{font-size:17px;margin-top:28px;border-bottom:1px solid #ccc}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}\
td.n{text-align:right;font-variant-numeric:tabular-nums}.views{display:flex;flex-wrap:wrap;gap:12px}\
figure{margin:0}figcaption{font-size:13px;color:#555}.note{color:#777;font-style:italic}\
svg.pattern,svg.piece{border:1px solid #bbb;background:#fff}\
#fw-canvas{border:1px solid #bbb;touch-action:none;max-width:100%;cursor:grab}\
.controls{margin:6px 0;font-size:14px}.controls .hint{color:#777;font-size:12px}\
#fw-legend{font-size:13px;margin:4px 0}#fw-legend .bar{display:inline-block;width:200px;height:12px;vertical-align:middle}\
#fw-legend .swatch{display:inline-block;padding:1px 5px;margin:0 2px;color:#fff;font-size:12px}\
#fw-errors{color:#b00}";

/// Collects script errors into `<pre id="fw-errors">` (read by the tests
/// through the DOM, visible to a reader).
const ERROR_COLLECTOR: &str = "<script>addEventListener('error',function(e){\
var p=document.getElementById('fw-errors');if(!p){p=document.createElement('pre');p.id='fw-errors';\
document.body.appendChild(p);}p.textContent+=(e.message||'script error')+'\\n';});</script>";

/// A horizontal colour ramp legend labelled `lo` … `hi`.
fn colour_bar(lo: &str, hi: &str) -> String {
    let mut s = String::from(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="320" height="34" viewBox="0 0 320 34">"#,
    );
    for i in 0..64 {
        let [r, g, b] = ramp(i as f64 / 63.0);
        let _ = write!(
            s,
            r##"<rect x="{}" y="0" width="5.2" height="14" fill="#{r:02x}{g:02x}{b:02x}"/>"##,
            5 * i
        );
    }
    let _ = write!(
        s,
        r#"<text x="0" y="30" font-size="12">{lo}</text><text x="320" y="30" font-size="12" text-anchor="end">{hi}</text></svg>"#
    );
    s
}

fn histogram(deviation_m: &[f64]) -> String {
    const BINS: usize = 20;
    let (w, h, left, bottom) = (640.0, 240.0, 48.0, 36.0);
    let max = deviation_m.iter().cloned().fold(0.0, f64::max) * MM_PER_M;
    let top = if max > 0.0 { max } else { 1.0 };
    let mut counts = [0usize; BINS];
    for d in deviation_m {
        let k = ((d * MM_PER_M / top) * BINS as f64).floor() as usize;
        counts[k.min(BINS - 1)] += 1;
    }
    let peak = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    );
    let bw = (w - left - 10.0) / BINS as f64;
    for (k, &c) in counts.iter().enumerate() {
        let bh = (h - bottom - 10.0) * c as f64 / peak;
        let [r, g, b] = ramp((k as f64 + 0.5) / BINS as f64);
        let _ = write!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{bh:.1}" fill="#{r:02x}{g:02x}{b:02x}"><title>{:.2}–{:.2} mm: {c}</title></rect>"##,
            left + k as f64 * bw + 1.0,
            h - bottom - bh,
            bw - 2.0,
            top * k as f64 / BINS as f64,
            top * (k + 1) as f64 / BINS as f64
        );
    }
    let _ = write!(
        s,
        r##"<line x1="{left}" y1="{y}" x2="{x2}" y2="{y}" stroke="#000"/><text x="{left}" y="{ty}" font-size="12">0</text><text x="{x2}" y="{ty}" font-size="12" text-anchor="end">{top:.2} mm</text><text x="{mx}" y="{ty}" font-size="12" text-anchor="middle">deviation</text><text x="4" y="20" font-size="12">{peak} vertices</text></svg>"##,
        y = h - bottom,
        x2 = w - 10.0,
        ty = h - bottom + 18.0,
        mx = 0.5 * (w + left),
        peak = peak as usize
    );
    s
}

fn stability_map(samples: &[StabilitySample], up: Option<[f64; 3]>) -> String {
    let (w, h) = (720.0, 360.0);
    let mut s = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}"><rect width="{w}" height="{h}" fill="#eee"/>"##
    );
    let to_px = |d: &[f64; 3]| {
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-300);
        let lon = d[1].atan2(d[0]);
        let lat = (d[2] / n).clamp(-1.0, 1.0).asin();
        (
            (lon + std::f64::consts::PI) / std::f64::consts::TAU * w,
            (std::f64::consts::FRAC_PI_2 - lat) / std::f64::consts::PI * h,
        )
    };
    // Each sample covers about 4π/N steradians: a cell of that angular size.
    let cell = (4.0 * std::f64::consts::PI / samples.len().max(1) as f64).sqrt()
        / std::f64::consts::PI
        * h;
    for smp in samples {
        let (x, y) = to_px(&smp.direction);
        let lat_scale = (1.0 - (smp.direction[2]).powi(2)).sqrt().max(0.05);
        let [r, g, b] = ramp(smp.value);
        let cw = (cell / lat_scale).min(w);
        let _ = write!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#{r:02x}{g:02x}{b:02x}"/>"##,
            x - 0.5 * cw,
            y - 0.5 * cell,
            cw,
            cell
        );
    }
    if let Some(d) = up {
        let (x, y) = to_px(&d);
        let _ = write!(
            s,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="7" fill="none" stroke="#000" stroke-width="2"/><text x="{:.1}" y="{:.1}" font-size="12">chosen d</text>"##,
            x + 9.0,
            y - 6.0
        );
    }
    let _ = write!(
        s,
        r##"<text x="4" y="{}" font-size="11" fill="#333">azimuth −180° … 180° (x: left to right), elevation 90° (top) … −90°</text></svg>"##,
        h - 4.0
    );
    s
}

fn views(shape: &TriMesh, deviation: Option<&[f64]>, vmax: f64, name: &str) -> String {
    let zeros = vec![0.0; shape.positions.len()];
    let values = deviation.unwrap_or(&zeros);
    let mut s = String::new();
    for (label, view) in [
        (
            "front",
            View {
                azimuth: -std::f64::consts::FRAC_PI_2,
                elevation: 0.35,
            },
        ),
        (
            "side",
            View {
                azimuth: 0.0,
                elevation: 0.35,
            },
        ),
        (
            "from above",
            View {
                azimuth: -0.8,
                elevation: 1.2,
            },
        ),
    ] {
        let _ = write!(
            s,
            "<figure>{}<figcaption>{} — {label}</figcaption></figure>",
            render_mesh_svg(shape, values, vmax, &view, 360.0, 320.0),
            xml_escape(name)
        );
    }
    s
}

/// The 3-D view's deviation fields (mm) on the shapes that have one.
fn deviation_fields(input: &ReportInput) -> Vec<Field> {
    let field = |shape, values: &[f64]| Field {
        key: "deviation".into(),
        label: "deviation from the other shape".into(),
        unit: "mm".into(),
        scale: MM_PER_M,
        shape,
        per: Per::Vertex,
        categorical: false,
        values: values.to_vec(),
    };
    let mut out = Vec::new();
    if let Some(d) = input.target_deviation {
        out.push(field(Which::Target, d));
    }
    if let Some(p) = input.predicted {
        out.push(field(Which::Predicted, p.deviation));
    }
    out
}

/// The report as one HTML document.
pub fn report_html(input: &ReportInput) -> String {
    let pattern = input.pattern;
    let mut s = String::new();
    let title = xml_escape(input.title);
    let drawings = draw_pattern(pattern);
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width\"><title>formwork report: {title}</title>\
<link rel=\"icon\" href=\"data:,\"><style>{STYLE}{}</style>{ERROR_COLLECTOR}</head><body>\n<h1>formwork report: {title}</h1>\n",
        panels::panel_css(pattern)
    );

    s.push_str("<h2>Shape</h2>\n");
    let mut fields = deviation_fields(input);
    fields.extend(input.fields.iter().cloned());
    let data = viewer_data(
        [Some(input.target), input.predicted.map(|p| p.mesh)],
        &input.frame,
        &fields,
        input.seams,
    );
    s.push_str(&viewer_html(&data));
    let pred_dev = input.predicted.map(|p| p.deviation);
    let vmax = pred_dev
        .into_iter()
        .chain(input.target_deviation)
        .flat_map(|d| d.iter().copied())
        .fold(0.0, f64::max);
    s.push_str("<div class=\"static\">");
    s.push_str(&colour_bar("0 mm", &format!("{:.1} mm", vmax * MM_PER_M)));
    let _ = writeln!(
        s,
        "<div class=\"views\">{}</div>",
        views(input.target, input.target_deviation, vmax, "target")
    );
    if let Some(p) = input.predicted {
        let _ = writeln!(
            s,
            "<div class=\"views\">{}</div>",
            views(p.mesh, Some(p.deviation), vmax, "predicted")
        );
    }
    s.push_str("</div>\n");

    s.push_str("<h2>Metrics</h2>\n<table><tr><th>metric</th><th>value</th></tr>\n");
    let lay = &pattern.layout;
    let mismatch = pattern
        .seams
        .iter()
        .map(|m| (m.lengths[0] - m.lengths[1]).abs())
        .fold(0.0, f64::max);
    let own = [
        Metric::new("panels", pattern.pieces.len().to_string()),
        Metric::new("seams", pattern.seams.len().to_string()),
        Metric::new(
            "largest seam length mismatch",
            format!("{:.2} mm", mismatch * MM_PER_M),
        ),
        Metric::new(
            "fabric area (inside cut lines)",
            format!("{:.4} m²", lay.fabric_area),
        ),
        Metric::new(
            "fabric used",
            format!(
                "{:.1} mm of a {:.0} mm wide roll",
                lay.length * MM_PER_M,
                lay.fabric_width * MM_PER_M
            ),
        ),
        Metric::new(
            "marker utilisation",
            format!("{:.1} %", 100.0 * lay.utilisation()),
        ),
        Metric::new(
            "seam allowance",
            format!("{:.1} mm", pattern.params.seam_allowance * MM_PER_M),
        ),
    ];
    for m in input.metrics.iter().chain(own.iter()) {
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td class=\"n\">{}</td></tr>",
            xml_escape(&m.name),
            xml_escape(&m.value)
        );
    }
    s.push_str("</table>\n");

    s.push_str("<h2>Panels</h2>\n");
    s.push_str(&panels::panel_figures(pattern, &drawings));
    s.push_str(
        "<table><tr><th>seam</th><th>side 1</th><th>side 2</th><th>notches per side</th></tr>\n",
    );
    for (k, m) in pattern.seams.iter().enumerate() {
        let _ = writeln!(
            s,
            "<tr><td><span style=\"color:{}\">■</span> {}</td><td class=\"n\">{:.1} mm</td><td class=\"n\">{:.1} mm</td><td class=\"n\">{}</td></tr>",
            seam_colour(k),
            m.label,
            m.lengths[0] * MM_PER_M,
            m.lengths[1] * MM_PER_M,
            m.notches
        );
    }
    s.push_str("</table>\n");

    // The marker: the part of the roll in use, scaled to fit the page.
    let width = lay.length * MM_PER_M;
    let height = lay.fabric_width * MM_PER_M;
    let used = drawings
        .iter()
        .flat_map(|d| d.shapes.iter())
        .filter_map(|sh| match &sh.primitive {
            Primitive::Polyline {
                points,
                closed: true,
            } => points.iter().map(|p| p.y).reduce(f64::max),
            _ => None,
        })
        .fold(1.0, f64::max);
    let px = (1100.0 / width).min(520.0 / used);
    let _ = write!(
        s,
        "<h2>Marker</h2>\n<svg class=\"pattern\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 {:.3} {width:.3} {used:.3}\">\n{}</svg>\n",
        width * px,
        used * px,
        height - used,
        pieces_fragment(&drawings, height)
    );

    s.push_str(&study::study_section(
        input.panel_study,
        Some(pattern.pieces.len()),
    ));
    s.push_str("<h2>Rig</h2>\n");
    match input.plan {
        Some(plan) => {
            let fabric: Vec<[f64; 3]> = input
                .predicted
                .map_or(input.target, |p| p.mesh)
                .positions
                .iter()
                .map(|p| input.frame.point(p))
                .collect();
            s.push_str(&rig::rig_drawing(plan, &fabric));
        }
        None => s.push_str(
            "<p class=\"note\">No rig plan in this run (`formwork plan` writes one).</p>\n",
        ),
    }

    s.push_str("<h2>Stability map</h2>\n");
    if input.stability.is_empty() {
        s.push_str("<p class=\"note\">The stability map was not computed for this run.</p>\n");
    } else {
        s.push_str("<div>");
        s.push_str(&stability_map(input.stability, input.up));
        s.push_str("</div><div>");
        s.push_str(&colour_bar("Φ̂ = 0", "1"));
        s.push_str("</div>\n");
    }
    s.push_str("<h2>Deviation</h2>\n");
    match input.predicted {
        Some(p) if !p.deviation.is_empty() => {
            let dev = p.deviation;
            let n = dev.len() as f64;
            let mean = dev.iter().sum::<f64>() / n;
            let rms = (dev.iter().map(|d| d * d).sum::<f64>() / n).sqrt();
            let mut sorted = dev.to_vec();
            sorted.sort_by(f64::total_cmp);
            let p95 = sorted[((0.95 * (n - 1.0)).round() as usize).min(sorted.len() - 1)];
            let heights: Vec<f64> = p
                .mesh
                .positions
                .iter()
                .map(|q| input.frame.point(q)[2])
                .collect();
            let _ = write!(
                s,
                "<p>Predicted surface to target: mean {:.2} mm, RMS {:.2} mm, 95th percentile {:.2} mm, max {:.2} mm over {} vertices.</p>\n{}\n<h3>By height</h3>\n{}",
                mean * MM_PER_M,
                rms * MM_PER_M,
                p95 * MM_PER_M,
                sorted[sorted.len() - 1] * MM_PER_M,
                dev.len(),
                histogram(dev),
                height::height_plot(&heights, dev)
            );
        }
        _ => s.push_str("<p class=\"note\">No predicted shape in this run (no forward solve): no deviation to show.</p>\n"),
    }
    s.push_str("</body></html>\n");
    s
}

#[cfg(test)]
mod tests;
