//! The frame the report's small plots share: an SVG of `w` × `h` px with the
//! plot area inset by the margins, and the labels of its two axes — the value
//! at each end of each axis and a title along it.

use std::fmt::Write;

/// The SVG and plot-area geometry of one plot, px.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// SVG width.
    pub w: f64,
    /// SVG height.
    pub h: f64,
    /// Margin left of the plot area (the y labels).
    pub left: f64,
    /// Margin below it (the x labels and title).
    pub bottom: f64,
    /// Margin above it.
    pub top: f64,
    /// Margin right of it.
    pub right: f64,
}

/// The labels of both axes: (low end, high end, title) each.
pub struct Labels<'a> {
    /// The x axis, left to right.
    pub x: (&'a str, &'a str, &'a str),
    /// The y axis, bottom to top.
    pub y: (&'a str, &'a str, &'a str),
}

impl Frame {
    /// The plot area's width and height.
    pub fn plot(&self) -> (f64, f64) {
        (
            self.w - self.left - self.right,
            self.h - self.top - self.bottom,
        )
    }

    /// The opening `<svg>` tag (with `class` when given) and the plot area's
    /// background.
    pub fn open(&self, class: Option<&str>) -> String {
        let Self {
            w, h, left, top, ..
        } = *self;
        let (pw, ph) = self.plot();
        let class = class.map_or(String::new(), |c| format!(r#" class="{c}""#));
        format!(
            r##"<svg{class} xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-size="12"><rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="#fafafa" stroke="#ccc"/>"##
        )
    }

    /// Appends the axis labels and the closing tag to `s`.
    pub fn close(&self, s: &mut String, labels: &Labels<'_>) {
        let Self {
            h,
            left,
            bottom,
            top,
            ..
        } = *self;
        let (pw, ph) = self.plot();
        let (x0, x1, xt) = labels.x;
        let (y0, y1, yt) = labels.y;
        let _ = write!(
            s,
            r##"<text x="{left}" y="{:.1}">{x0}</text><text x="{:.1}" y="{:.1}" text-anchor="end">{x1}</text><text x="{:.1}" y="{:.1}" text-anchor="middle">{xt}</text><text x="{:.1}" y="{:.1}" text-anchor="end">{y1}</text><text x="{:.1}" y="{:.1}" text-anchor="end">{y0}</text><text x="12" y="{:.1}" transform="rotate(-90 12 {:.1})" text-anchor="middle">{yt}</text></svg>"##,
            h - bottom + 16.0,
            left + pw,
            h - bottom + 16.0,
            left + 0.5 * pw,
            h - 6.0,
            left - 4.0,
            top + 10.0,
            left - 4.0,
            top + ph,
            top + 0.5 * ph,
            top + 0.5 * ph,
        );
    }
}
