//! The cutting pattern: every panel's sew line, cut line, notches, labels, grain
//! line and attachment marks, laid out on the fabric. Geometry here is in metres
//! and panel coordinates (x = warp); the SVG and DXF writers convert to mm.

mod runs;

use super::layout::{layout, Layout, LayoutError, LayoutParams};
use super::notches::{interval_count, notches_along, seam_letter, NotchMark};
use formwork_mesh::outline::{offset_outward, OutlineError};
use formwork_mesh::polygon::{centroid, contains, polyline_length, signed_area};
use nalgebra::Point2;
use runs::{sew_runs, side_direction};

/// One panel as the pattern needs it.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelOutline {
    /// Label printed on the panel, e.g. "P3".
    pub label: String,
    /// The sew line as a closed loop of panel coordinates, m (x = warp).
    pub outline: Vec<Point2<f64>>,
}

/// One side of a seam: consecutive vertices of a panel's outline loop, listed
/// from the seam end that corresponds to the other side's first vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct SeamSide {
    /// Index of the panel.
    pub panel: usize,
    /// Indices into that panel's outline, consecutive along the loop (either way).
    pub vertices: Vec<usize>,
}

/// A seam joins two boundary runs.
#[derive(Clone, Debug, PartialEq)]
pub struct SeamInput {
    /// Its two sides.
    pub sides: [SeamSide; 2],
}

/// A point on a panel where a string or other support is sewn on.
#[derive(Clone, Debug, PartialEq)]
pub struct AttachmentInput {
    /// Label, e.g. "S1".
    pub label: String,
    /// Index of the panel.
    pub panel: usize,
    /// Position in panel coordinates, m.
    pub position: Point2<f64>,
}

/// Where a cable loop runs across a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct CableInput {
    /// Label, e.g. "C1".
    pub label: String,
    /// Index of the panel.
    pub panel: usize,
    /// The cable's path on the panel, panel coordinates, m.
    pub path: Vec<Point2<f64>>,
}

/// Everything the pattern is drawn from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PatternInput {
    /// The panels.
    pub panels: Vec<PanelOutline>,
    /// The seams.
    pub seams: Vec<SeamInput>,
    /// String attachment points.
    pub attachments: Vec<AttachmentInput>,
    /// Cable paths.
    pub cables: Vec<CableInput>,
}

/// Pattern tunables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternParams {
    /// Seam allowance between sew and cut line, m (default 0.010).
    pub seam_allowance: f64,
    /// Mitres longer than this multiple of the allowance are clipped (default 2).
    pub miter_limit: f64,
    /// Target distance between notches along a seam, m (default 0.050).
    pub notch_spacing: f64,
    /// Marker layout on the fabric.
    pub layout: LayoutParams,
}

impl Default for PatternParams {
    fn default() -> Self {
        Self {
            seam_allowance: 0.010,
            miter_limit: 2.0,
            notch_spacing: 0.050,
            layout: LayoutParams::default(),
        }
    }
}

/// Why a pattern could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatternError {
    /// A panel's outline could not be offset.
    #[error("panel {panel}: {source}")]
    Outline {
        /// Panel label.
        panel: String,
        /// Cause.
        source: OutlineError,
    },
    /// A seam side does not describe a run of its panel's outline.
    #[error("seam {seam} side {side}: {reason}")]
    BadSeam {
        /// Seam label (A, B, …).
        seam: String,
        /// 1 or 2.
        side: usize,
        /// What is wrong.
        reason: String,
    },
    /// A mark names a panel that does not exist.
    #[error("{what} refers to panel {panel}, but there are {count} panels")]
    NoSuchPanel {
        /// The mark's label.
        what: String,
        /// The index given.
        panel: usize,
        /// How many panels there are.
        count: usize,
    },
    /// The panels do not fit on the fabric.
    #[error(transparent)]
    Layout(#[from] LayoutError),
}

/// One run of a panel's sew line: a seam side or a free (unsewn) edge run.
#[derive(Clone, Debug, PartialEq)]
pub struct SewRun {
    /// Seam side label ("A1"), `None` for a free edge.
    pub label: Option<String>,
    /// Points in the outline's own order, m.
    pub points: Vec<Point2<f64>>,
}

/// A text placed on a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// The text.
    pub text: String,
    /// Centre of the text, panel coordinates, m.
    pub at: Point2<f64>,
    /// Cap height, m.
    pub height: f64,
}

/// A seam notch with the seam side it belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct Notch {
    /// Seam side label, e.g. "A2".
    pub seam: String,
    /// Position and outward normal.
    pub mark: NotchMark,
}

/// One panel of the pattern, panel coordinates, m.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// Panel label.
    pub label: String,
    /// Sew line, closed, as given.
    pub sew: Vec<Point2<f64>>,
    /// Cut line, closed, counter-clockwise.
    pub cut: Vec<Point2<f64>>,
    /// The sew line split into seam sides and free runs, in outline order.
    pub runs: Vec<SewRun>,
    /// Seam notches.
    pub notches: Vec<Notch>,
    /// Panel, seam and mark labels.
    pub labels: Vec<Label>,
    /// Grain line (warp direction), start and end.
    pub grain: [Point2<f64>; 2],
    /// String attachment points.
    pub attachments: Vec<(String, Point2<f64>)>,
    /// Cable paths.
    pub cables: Vec<(String, Vec<Point2<f64>>)>,
}

/// A seam's two side lengths, m, and its notch count per side.
#[derive(Clone, Debug, PartialEq)]
pub struct SeamSummary {
    /// Seam letter.
    pub label: String,
    /// Sew-line length of side 1 and side 2, m.
    pub lengths: [f64; 2],
    /// Notches on each side.
    pub notches: usize,
}

/// The finished pattern.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// The pieces, in panel order.
    pub pieces: Vec<Piece>,
    /// Their placement on the fabric.
    pub layout: Layout,
    /// Per seam.
    pub seams: Vec<SeamSummary>,
    /// The parameters used.
    pub params: PatternParams,
}

/// A point well inside a polygon: the centroid when inside, else the middle of
/// the widest horizontal chord through the centroid's height.
pub fn interior_point(poly: &[Point2<f64>]) -> Point2<f64> {
    let c = centroid(poly);
    if contains(poly, &c) {
        return c;
    }
    chord(poly, c.y)
        .map(|(a, b)| Point2::new(0.5 * (a + b), c.y))
        .unwrap_or(c)
}

/// The widest inside interval (x₀, x₁) of the horizontal line at height `y`.
fn chord(poly: &[Point2<f64>], y: f64) -> Option<(f64, f64)> {
    let n = poly.len();
    let mut xs: Vec<f64> = (0..n)
        .filter_map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            ((a.y > y) != (b.y > y)).then(|| a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x))
        })
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.chunks_exact(2)
        .map(|w| (w[0], w[1]))
        .max_by(|p, q| (p.1 - p.0).total_cmp(&(q.1 - q.0)))
}

const PANEL_TEXT: f64 = 0.020;
const SEAM_TEXT: f64 = 0.008;
const MARK_TEXT: f64 = 0.006;

/// Builds the pattern: cut lines, notches, labels and marks, then the layout.
pub fn build_pattern(
    input: &PatternInput,
    params: &PatternParams,
) -> Result<Pattern, PatternError> {
    let count = input.panels.len();
    let mut pieces: Vec<Piece> = Vec::with_capacity(count);
    let mut owners: Vec<Vec<Option<String>>> = Vec::with_capacity(count);
    for panel in &input.panels {
        let cut = offset_outward(&panel.outline, params.seam_allowance, params.miter_limit)
            .map_err(|source| PatternError::Outline {
                panel: panel.label.clone(),
                source,
            })?;
        let at = interior_point(&panel.outline);
        let half = chord(&panel.outline, at.y - 1.5 * PANEL_TEXT)
            .map(|(a, b)| 0.3 * (b - a))
            .unwrap_or(0.0)
            .max(0.02);
        let gy = at.y - 1.5 * PANEL_TEXT;
        let gx = chord(&panel.outline, gy)
            .map(|(a, b)| 0.5 * (a + b))
            .unwrap_or(at.x);
        pieces.push(Piece {
            label: panel.label.clone(),
            sew: panel.outline.clone(),
            cut,
            runs: Vec::new(),
            notches: Vec::new(),
            labels: vec![Label {
                text: panel.label.clone(),
                at,
                height: PANEL_TEXT,
            }],
            grain: [Point2::new(gx - half, gy), Point2::new(gx + half, gy)],
            attachments: Vec::new(),
            cables: Vec::new(),
        });
        owners.push(vec![None; panel.outline.len()]);
    }
    let mut seams = Vec::with_capacity(input.seams.len());
    for (s, seam) in input.seams.iter().enumerate() {
        let letter = seam_letter(s);
        let mut lines: Vec<Vec<Point2<f64>>> = Vec::with_capacity(2);
        let mut signs = Vec::with_capacity(2);
        for (k, side) in seam.sides.iter().enumerate() {
            let bad = |reason: String| PatternError::BadSeam {
                seam: letter.clone(),
                side: k + 1,
                reason,
            };
            let panel = input.panels.get(side.panel).ok_or_else(|| {
                bad(format!(
                    "panel {} does not exist ({count} panels)",
                    side.panel
                ))
            })?;
            let n = panel.outline.len();
            let dir = side_direction(side, n).map_err(&bad)?;
            let name = format!("{letter}{}", k + 1);
            for w in side.vertices.windows(2) {
                let e = if dir > 0 { w[0] } else { w[1] };
                if let Some(other) = &owners[side.panel][e] {
                    return Err(bad(format!("edge {e} is already on seam side {other}")));
                }
                owners[side.panel][e] = Some(name.clone());
            }
            lines.push(side.vertices.iter().map(|&v| panel.outline[v]).collect());
            let ccw = if signed_area(&panel.outline) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            signs.push(ccw * dir as f64);
        }
        let lengths = [polyline_length(&lines[0]), polyline_length(&lines[1])];
        let intervals = interval_count(lengths[0], lengths[1], params.notch_spacing);
        for (k, side) in seam.sides.iter().enumerate() {
            let name = format!("{letter}{}", k + 1);
            let marks = notches_along(&lines[k], intervals, signs[k]);
            let mid = notches_along(&lines[k], 2, signs[k])[1];
            let piece = &mut pieces[side.panel];
            piece.labels.push(Label {
                text: name.clone(),
                at: mid.at - mid.outward * (2.0 * SEAM_TEXT),
                height: SEAM_TEXT,
            });
            piece.notches.extend(marks.into_iter().map(|mark| Notch {
                seam: name.clone(),
                mark,
            }));
        }
        seams.push(SeamSummary {
            label: letter,
            lengths,
            notches: intervals + 1,
        });
    }
    for (piece, owner) in pieces.iter_mut().zip(&owners) {
        piece.runs = sew_runs(&piece.sew, owner);
    }
    for a in &input.attachments {
        let piece = pieces
            .get_mut(a.panel)
            .ok_or_else(|| PatternError::NoSuchPanel {
                what: format!("attachment {}", a.label),
                panel: a.panel,
                count,
            })?;
        piece.attachments.push((a.label.clone(), a.position));
        piece.labels.push(Label {
            text: a.label.clone(),
            at: a.position + nalgebra::Vector2::new(0.0, 2.0 * MARK_TEXT),
            height: MARK_TEXT,
        });
    }
    for c in &input.cables {
        let piece = pieces
            .get_mut(c.panel)
            .ok_or_else(|| PatternError::NoSuchPanel {
                what: format!("cable {}", c.label),
                panel: c.panel,
                count,
            })?;
        piece.cables.push((c.label.clone(), c.path.clone()));
        if let Some(first) = c.path.first() {
            piece.labels.push(Label {
                text: c.label.clone(),
                at: first + nalgebra::Vector2::new(0.0, 1.5 * MARK_TEXT),
                height: MARK_TEXT,
            });
        }
    }
    let cuts: Vec<Vec<Point2<f64>>> = pieces.iter().map(|p| p.cut.clone()).collect();
    let layout = layout(&cuts, &params.layout)?;
    Ok(Pattern {
        pieces,
        layout,
        seams,
        params: *params,
    })
}

#[cfg(test)]
pub(crate) mod tests;
