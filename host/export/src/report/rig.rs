//! The rig as a crew builds it: a side view (rig x across, z up) and a top
//! view (x across, y up the page) of the plan at one scale — the frame from
//! its base to the highest anchor, the suspension region, the fabric's
//! outline at full fill, every winch at its anchor with its cord to the sewn
//! point (labelled with the string and, in the top view, the unloaded length
//! the winch pays out and the tension expected at full fill), every plane
//! support's plate on its actuator, every cable loop — and a table of the
//! strings' figures.

use super::super::svg::xml_escape;
use super::seam_colour;
use formwork_design::hull2d::convex_hull;
use formwork_rig::plan::RigPlan;
use nalgebra::Point2;
use std::fmt::Write;

/// Drawing width of each view, px (the height follows the scale).
const VIEW_PX: f64 = 520.0;
/// Margin inside each view, px.
const PAD: f64 = 28.0;

/// Axis-aligned bounds of the points (a, b), px-independent.
fn extent(points: &[[f64; 2]]) -> [f64; 4] {
    points.iter().fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, p| {
            [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ]
        },
    )
}

/// Text height and width of one character at the drawing's 11 px font, px
/// (an estimate: the labels need not fit exactly, only not overlap).
const LINE_PX: f64 = 13.0;
const CHAR_PX: f64 = 6.3;

/// The labels placed so far in one view, as boxes (x₀, y₀, x₁, y₁), px.
#[derive(Default)]
struct Labels(Vec<[f64; 4]>);

impl Labels {
    /// Where a label of `chars` characters goes beside the point (x, y): to
    /// its right, or ending at its left when it would leave the view, moved
    /// down a line at a time until it overlaps no label placed before.
    /// Returns the text position and its `text-anchor`.
    fn place(&mut self, x: f64, y: f64, chars: usize) -> (f64, f64, &'static str) {
        let w = chars as f64 * CHAR_PX;
        let (x0, tx, anchor) = if x + 9.0 + w <= VIEW_PX {
            (x + 9.0, x + 9.0, "start")
        } else {
            (x - 9.0 - w, x - 9.0, "end")
        };
        let mut y = y;
        while self
            .0
            .iter()
            .any(|b| x0 < b[2] && x0 + w > b[0] && y - LINE_PX < b[3] && y > b[1])
        {
            y += LINE_PX;
        }
        self.0.push([x0, y - LINE_PX, x0 + w, y]);
        (tx, y, anchor)
    }
}

/// One view: what to draw, projected to its two axes (m).
struct View {
    /// Axis indices of the rig frame across and up the page.
    axes: [usize; 2],
    name: &'static str,
}

/// The rig drawing and its table; `fabric` holds the predicted full-fill
/// shape's vertices in the rig frame, m.
pub fn rig_drawing(plan: &RigPlan, fabric: &[[f64; 3]]) -> String {
    let views = [
        View {
            axes: [0, 2],
            name: "side view (looking along +y)",
        },
        View {
            axes: [0, 1],
            name: "top view (looking down −z)",
        },
    ];
    let top_z = plan
        .strings
        .iter()
        .map(|s| s.anchor_m[2])
        .fold(0.0, f64::max);
    let mut s = String::from("<div class=\"views\">");
    // One scale for both views: the larger of the two extents fits VIEW_PX.
    let mut all: Vec<[f64; 3]> = fabric.to_vec();
    all.extend(plan.strings.iter().map(|st| st.anchor_m));
    all.extend(plan.suspension.points_m.iter().copied());
    all.extend(plan.planes.iter().map(|p| p.origin_m));
    all.push([0.0, 0.0, plan.frame.base_z_m]);
    all.push([0.0, 0.0, top_z]);
    let spans: Vec<f64> = (0..3)
        .map(|k| {
            let (lo, hi) = all
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p[k]), b.max(p[k]))
                });
            (hi - lo).max(1e-3)
        })
        .collect();
    let scale = (VIEW_PX - 2.0 * PAD) / spans.iter().copied().fold(1e-3, f64::max);
    for v in &views {
        let proj = |p: &[f64; 3]| [p[v.axes[0]], p[v.axes[1]]];
        let flat: Vec<[f64; 2]> = all.iter().map(proj).collect();
        let b = extent(&flat);
        let height = (b[3] - b[1]) * scale + 2.0 * PAD + 20.0;
        let px = |p: [f64; 2]| {
            (
                PAD + (p[0] - b[0]) * scale,
                PAD + 14.0 + (b[3] - p[1]) * scale,
            )
        };
        let _ = write!(
            s,
            "<figure><svg class=\"rig\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{VIEW_PX:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {VIEW_PX:.0} {height:.0}\" font-size=\"11\"><rect width=\"{VIEW_PX:.0}\" height=\"{height:.0}\" fill=\"#fbfbfb\" stroke=\"#ccc\"/>"
        );
        // The fabric's outline: the convex hull of its projected vertices.
        let pts: Vec<Point2<f64>> = fabric
            .iter()
            .map(|p| {
                let q = proj(p);
                Point2::new(q[0], q[1])
            })
            .collect();
        let hull: Vec<String> = convex_hull(&pts)
            .into_iter()
            .map(|i| {
                let (x, y) = px([pts[i].x, pts[i].y]);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        if hull.len() >= 3 {
            let _ = write!(
                s,
                "<polygon points=\"{}\" fill=\"#d9e4f0\" stroke=\"#7f9bb8\"><title>fabric at full fill</title></polygon>",
                hull.join(" ")
            );
        }
        if v.axes[1] == 2 {
            // Side view: the base, the posts at the drawing's ends and the top bar.
            let (x0, x1) = (b[0], b[2]);
            let (bx0, by) = px([x0, plan.frame.base_z_m]);
            let (bx1, ty) = (px([x1, top_z]).0, px([x0, top_z]).1);
            let _ = write!(
                s,
                "<path d=\"M{bx0:.1},{by:.1}H{bx1:.1}M{bx0:.1},{by:.1}V{ty:.1}H{bx1:.1}V{by:.1}\" fill=\"none\" stroke=\"#555\" stroke-width=\"3\"/>\
<text x=\"{:.1}\" y=\"{:.1}\">frame base z = {:.0} mm</text>",
                bx0 + 4.0,
                by - 4.0,
                plan.frame.base_z_m * 1e3
            );
            let zs: Vec<f64> = plan.suspension.points_m.iter().map(|p| p[0]).collect();
            let (lo, hi) = zs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &x| {
                    (a.min(x), c.max(x))
                });
            if lo.is_finite() {
                let ((a, y), (c, _)) = (px([lo, 0.0]), px([hi, 0.0]));
                let _ = write!(
                    s,
                    "<line x1=\"{a:.1}\" y1=\"{y:.1}\" x2=\"{c:.1}\" y2=\"{y:.1}\" stroke=\"#b5651d\" stroke-width=\"5\"><title>suspension (held rim), z = 0</title></line>"
                );
            }
        } else {
            let poly: Vec<String> = plan
                .suspension
                .polygon_m
                .iter()
                .map(|p| {
                    let (x, y) = px(*p);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let _ = write!(
                s,
                "<polygon points=\"{}\" fill=\"#b5651d\" fill-opacity=\".35\" stroke=\"#b5651d\" stroke-width=\"2\"><title>suspension region</title></polygon>",
                poly.join(" ")
            );
        }
        for c in &plan.cables {
            let loop_pts: Vec<String> = c
                .loop_points
                .iter()
                .map(|a| {
                    let (x, y) = px(proj(&a.point_m));
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let _ = write!(
                s,
                "<polygon points=\"{}\" fill=\"none\" stroke=\"#6a3d9a\" stroke-dasharray=\"4 3\" stroke-width=\"2\"><title>cable {}: {:.1} mm loop, {:.1} N</title></polygon>",
                loop_pts.join(" "),
                xml_escape(&c.id),
                c.rest_length_m * 1e3,
                c.tension_full_n
            );
        }
        for p in &plan.planes {
            let (u, n) = (p.u_axis, p.normal);
            let vv = [
                n[1] * u[2] - n[2] * u[1],
                n[2] * u[0] - n[0] * u[2],
                n[0] * u[1] - n[1] * u[0],
            ];
            let corners: Vec<String> = p
                .extent_m
                .iter()
                .map(|e| {
                    let q: [f64; 3] =
                        std::array::from_fn(|k| p.origin_m[k] + e[0] * u[k] + e[1] * vv[k]);
                    let (x, y) = px(proj(&q));
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let (ox, oy) = px(proj(&p.origin_m));
            let _ = write!(
                s,
                "<polygon points=\"{}\" fill=\"#999\" fill-opacity=\".5\" stroke=\"#333\" stroke-width=\"2\"/>",
                corners.join(" ")
            );
            if v.axes[1] == 2 {
                let (_, by) = px([p.origin_m[0], plan.frame.base_z_m]);
                let _ = write!(
                    s,
                    "<rect x=\"{:.1}\" y=\"{oy:.1}\" width=\"10\" height=\"{:.1}\" fill=\"#666\"/>",
                    ox - 5.0,
                    (by - oy).max(0.0)
                );
            }
            let _ = write!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\">{} {:.1} mm, {:.1} N</text>",
                ox + 8.0,
                oy - 6.0,
                xml_escape(&p.id),
                p.height_above_base_m * 1e3,
                p.load_full_n
            );
        }
        // The winches' boxes first, so no label covers one.
        let mut labels = Labels(
            plan.strings
                .iter()
                .map(|st| {
                    let (ax, ay) = px(proj(&st.anchor_m));
                    [ax - 6.0, ay - 6.0, ax + 6.0, ay + 6.0]
                })
                .collect(),
        );
        for (k, st) in plan.strings.iter().enumerate() {
            let (ax, ay) = px(proj(&st.anchor_m));
            let (sx, sy) = px(proj(&st.attachment.point_m));
            let colour = seam_colour(k);
            // The side view names the string (anchors crowd its top edge);
            // the top view, where they spread out, gives its figures too.
            let text = if v.axes[1] == 2 {
                st.id.clone()
            } else {
                format!(
                    "{} {:.1} mm, {:.1} N",
                    st.id,
                    st.unloaded_length_m * 1e3,
                    st.tension_full_n
                )
            };
            let (tx, ty, anchor) = labels.place(ax, ay - 7.0, text.chars().count());
            let _ = write!(
                s,
                "<g class=\"string\"><line x1=\"{ax:.1}\" y1=\"{ay:.1}\" x2=\"{sx:.1}\" y2=\"{sy:.1}\" stroke=\"{colour}\" stroke-width=\"2\"/>\
<rect x=\"{:.1}\" y=\"{:.1}\" width=\"12\" height=\"12\" fill=\"#333\"><title>winch for {id}</title></rect>\
<circle cx=\"{sx:.1}\" cy=\"{sy:.1}\" r=\"4\" fill=\"{colour}\"><title>{id} sewn on panel P{}</title></circle>\
<text x=\"{tx:.1}\" y=\"{ty:.1}\" text-anchor=\"{anchor}\" fill=\"{colour}\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\">{}</text></g>",
                ax - 6.0,
                ay - 6.0,
                st.attachment.panel + 1,
                xml_escape(&text),
                id = xml_escape(&st.id),
            );
        }
        // A 100 mm scale bar.
        let bar = 0.1 * scale;
        let _ = write!(
            s,
            "<path d=\"M{PAD},{y:.1}h{bar:.1}\" stroke=\"#000\" stroke-width=\"2\"/><text x=\"{PAD}\" y=\"{ty:.1}\">100 mm</text>\
<text x=\"{PAD}\" y=\"16\" font-weight=\"bold\">{}</text></svg></figure>",
            v.name,
            y = height - 10.0,
            ty = height - 14.0,
        );
    }
    s.push_str("</div>\n");
    if !plan.strings.is_empty() {
        s.push_str(
            "<table><tr><th>string</th><th>winch at (x, y, z)</th><th>sewn on</th><th>unloaded length</th><th>tension at full fill</th></tr>\n",
        );
        for st in &plan.strings {
            let a = st.anchor_m;
            let _ = writeln!(
                s,
                "<tr><td>{}</td><td class=\"n\">({:.1}, {:.1}, {:.1}) mm</td><td>P{} at ({:.1}, {:.1}) mm</td><td class=\"n\">{:.1} mm</td><td class=\"n\">{:.1} N</td></tr>",
                xml_escape(&st.id),
                a[0] * 1e3,
                a[1] * 1e3,
                a[2] * 1e3,
                st.attachment.panel + 1,
                st.attachment.panel_point_m[0] * 1e3,
                st.attachment.panel_point_m[1] * 1e3,
                st.unloaded_length_m * 1e3,
                st.tension_full_n
            );
        }
        s.push_str("</table>\n");
    }
    s
}
