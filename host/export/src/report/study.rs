//! The panel-count study (`plan --panel-study N,M,…`): per count asked for,
//! the written design's panels, seams, total seam length, seam fairness,
//! deviation and wrinkle-prone area — the trade-off between the cost of
//! cutting and sewing (panels, seam length) and the accuracy of the cast —
//! as a table and a plot of deviation (% of the bounding-box diagonal) against
//! the number of panels. A row is a fresh segmentation at its count, or the
//! design one count below with its worst panel split and re-optimized
//! ([`Origin::Split`]); the plot's lines join the fresh rows, the split rows
//! are marked on their own.

use super::axes::{Frame, Labels};
use formwork_design::optimize::figures::Deviation;
use serde::Serialize;
use std::fmt::Write;

/// How a study row's design was made.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Origin {
    /// The plan's design stages at the row's count: the design
    /// `formwork plan --panels N` writes.
    Fresh,
    /// The written design of the study's row at `from` panels asked for, its
    /// panel `panel` (the one carrying the largest share of its deviation) cut
    /// in two and the design re-optimized from there.
    Split {
        /// The count asked for of the row it was split from.
        from: usize,
        /// The panel cut, by its id in that row's design.
        panel: usize,
        /// That panel's share of the squared deviation (dimensionless).
        deviation_share: f64,
        /// Its share of the surface area (dimensionless).
        area_share: f64,
        /// Length of the cut on the sewn surface, m.
        cut_length_m: f64,
    },
}

impl Origin {
    /// The table's words for it.
    fn label(&self) -> String {
        match self {
            Self::Fresh => "fresh".to_string(),
            Self::Split {
                from,
                panel,
                deviation_share,
                ..
            } => format!(
                "split of P{panel} ({:.0} % of the deviation) from {from}",
                100.0 * deviation_share
            ),
        }
    }
}

/// One row of the study: the figures of a written design, fresh at its count
/// (the design `formwork plan --panels N` writes) or split from the count
/// below ([`Origin`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StudyRow {
    /// How the design was made.
    pub origin: Origin,
    /// The count asked for (`--panels`; a split row: one more than the row it
    /// was split from asked for).
    pub requested: usize,
    /// Panels of the written design.
    pub panels: usize,
    /// Why `panels` differs from `requested` (null when it does not).
    pub reason: Option<String>,
    /// Seams of the written design.
    pub seams: usize,
    /// Total seam length on the sewn surface, m.
    pub seam_length_m: f64,
    /// Largest distance of a sew-line vertex from a smooth curve, m.
    pub max_fairness_error_m: f64,
    /// Deviation of the written design's predicted shape from the target.
    pub deviation: Deviation,
    /// Wrinkle-prone share of the written design's deformed area (§8.6).
    pub wrinkle_area_fraction: f64,
    /// Wall time of the count's stages, s.
    pub seconds: f64,
}

/// The report's section on `rows` (empty: a note that no study was run);
/// `chosen` is the written design's panel count, marked in the table and the
/// plot.
pub fn study_section(rows: &[StudyRow], chosen: Option<usize>) -> String {
    let mut s = String::from("<h2>Panel count</h2>\n");
    if rows.is_empty() {
        s.push_str("<p class=\"note\">No panel-count study in this run (`formwork plan --panel-study 4,6,8,12,16` runs one).</p>\n");
        return s;
    }
    s.push_str("<p>The plan's design stages run once per count: fewer panels cost less cutting and sewing, more follow the target closer.</p>\n");
    s.push_str(&study_plot(rows, chosen));
    s.push_str("<table><tr><th>asked</th><th>origin</th><th>panels</th><th>seams</th><th>seam length (m)</th><th>max deviation (% diag)</th><th>mean deviation (% diag)</th><th>max deviation (mm)</th><th>wrinkle-prone area (%)</th><th>seam fairness (mm)</th><th>seconds</th><th>note</th></tr>\n");
    for r in rows {
        let mark = if Some(r.panels) == chosen && r.origin == Origin::Fresh {
            " style=\"font-weight:bold\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "<tr{mark}><td class=\"n\">{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{:.2}</td><td class=\"n\">{:.2}</td><td class=\"n\">{:.2}</td><td class=\"n\">{:.1}</td><td class=\"n\">{:.0}</td><td class=\"n\">{:.2}</td><td class=\"n\">{:.0}</td><td>{}</td></tr>",
            r.requested,
            r.origin.label(),
            r.panels,
            r.seams,
            r.seam_length_m,
            100.0 * r.deviation.max_rel_diag,
            100.0 * r.deviation.mean_rel_diag,
            1e3 * r.deviation.max_m,
            100.0 * r.wrinkle_area_fraction,
            1e3 * r.max_fairness_error_m,
            r.seconds,
            crate::svg::xml_escape(r.reason.as_deref().unwrap_or("")),
        );
    }
    s.push_str("</table>\n");
    s
}

/// Plot (SVG) of the max (solid) and mean (dashed) deviation, % of the
/// diagonal, against the panels of each fresh row; x and y are linear from 0,
/// the chosen count circled; the split rows' max deviation as green squares.
fn study_plot(rows: &[StudyRow], chosen: Option<usize>) -> String {
    let frame = Frame {
        w: 480.0,
        h: 260.0,
        left: 56.0,
        bottom: 40.0,
        top: 14.0,
        right: 16.0,
    };
    let (left, top) = (frame.left, frame.top);
    let (pw, ph) = frame.plot();
    let nmax = rows.iter().map(|r| r.panels).max().unwrap_or(1).max(1) as f64;
    let dmax = rows
        .iter()
        .map(|r| 100.0 * r.deviation.max_rel_diag)
        .fold(0.0, f64::max);
    let dtop = if dmax > 0.0 { 1.1 * dmax } else { 1.0 };
    let x = |n: usize| left + pw * n as f64 / nmax;
    let y = |pct: f64| top + ph * (1.0 - pct / dtop);
    let mut order: Vec<&StudyRow> = rows.iter().filter(|r| r.origin == Origin::Fresh).collect();
    order.sort_by_key(|r| r.panels);
    let line = |pct: &dyn Fn(&StudyRow) -> f64| {
        order
            .iter()
            .map(|r| format!("{:.1},{:.1}", x(r.panels), y(pct(r))))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let max_line = line(&|r| 100.0 * r.deviation.max_rel_diag);
    let mean_line = line(&|r| 100.0 * r.deviation.mean_rel_diag);
    let mut s = frame.open(Some("study"));
    let _ = write!(
        s,
        r##"<polyline points="{max_line}" fill="none" stroke="#d62728" stroke-width="2"/><polyline points="{mean_line}" fill="none" stroke="#3b7dbf" stroke-width="2" stroke-dasharray="5 3"/>"##
    );
    for r in &order {
        let (px, py) = (x(r.panels), y(100.0 * r.deviation.max_rel_diag));
        let _ = write!(
            s,
            r##"<circle cx="{px:.1}" cy="{py:.1}" r="3" fill="#d62728"><title>{} panels: max {:.2} %, mean {:.2} % of the diagonal</title></circle><text x="{px:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
            r.panels,
            100.0 * r.deviation.max_rel_diag,
            100.0 * r.deviation.mean_rel_diag,
            py - 7.0,
            r.panels
        );
        if Some(r.panels) == chosen {
            let _ = write!(
                s,
                r##"<circle cx="{px:.1}" cy="{py:.1}" r="7" fill="none" stroke="#222" stroke-width="1.5"/>"##
            );
        }
    }
    for r in rows.iter().filter(|r| r.origin != Origin::Fresh) {
        let (px, py) = (x(r.panels), y(100.0 * r.deviation.max_rel_diag));
        let _ = write!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="7" height="7" fill="#2ca02c"><title>{} panels, {}: max {:.2} %, mean {:.2} % of the diagonal</title></rect>"##,
            px - 3.5,
            py - 3.5,
            r.panels,
            crate::svg::xml_escape(&r.origin.label()),
            100.0 * r.deviation.max_rel_diag,
            100.0 * r.deviation.mean_rel_diag,
        );
    }
    let (nmax, dtop) = (format!("{nmax:.0}"), format!("{dtop:.2} %"));
    frame.close(
        &mut s,
        &Labels {
            x: (
                "0",
                &nmax,
                "panels (red: max deviation, blue dashed: mean; circled: written; green: split)",
            ),
            y: ("0", &dtop, "% of diagonal"),
        },
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(requested: usize, panels: usize, max: f64, mean: f64) -> StudyRow {
        StudyRow {
            origin: Origin::Fresh,
            requested,
            panels,
            reason: (panels != requested).then(|| "a genus-1 surface needs a cut".into()),
            seams: panels + 2,
            seam_length_m: 0.1 * panels as f64,
            max_fairness_error_m: 4e-4,
            deviation: Deviation {
                max_m: max * 0.8,
                mean_m: mean * 0.8,
                rms_m: mean,
                max_rel_diag: max,
                mean_rel_diag: mean,
            },
            wrinkle_area_fraction: 0.3,
            seconds: 12.0,
        }
    }

    #[test]
    fn one_table_row_and_one_plot_point_per_count_with_the_written_one_marked() {
        let rows = [
            row(4, 4, 0.05, 0.01),
            row(8, 8, 0.03, 0.006),
            row(12, 13, 0.028, 0.005),
        ];
        let s = study_section(&rows, Some(8));
        assert_eq!(s.matches("<tr").count(), 1 + rows.len());
        assert_eq!(s.matches("<circle").count(), rows.len() + 1);
        assert_eq!(s.matches("font-weight:bold").count(), 1);
        assert!(s.contains("<td class=\"n\">5.00</td>"), "4 panels' max %");
        assert!(s.contains("a genus-1 surface needs a cut"));
        assert!(s.contains("13 panels: max 2.80 %"));
    }

    #[test]
    fn the_plot_puts_more_deviation_higher_and_more_panels_further_right() {
        let s = study_plot(&[row(4, 4, 0.05, 0.01), row(16, 16, 0.02, 0.004)], None);
        let points: Vec<(f64, f64)> = s
            .split("<circle cx=\"")
            .skip(1)
            .map(|t| {
                let mut it = t.split('"');
                let cx: f64 = it.next().unwrap().parse().unwrap();
                let cy: f64 = it.nth(1).unwrap().parse().unwrap();
                (cx, cy)
            })
            .collect();
        assert_eq!(points.len(), 2);
        assert!(points[1].0 > points[0].0, "16 panels right of 4");
        assert!(points[1].1 > points[0].1, "less deviation lower (larger y)");
    }

    #[test]
    fn a_split_row_is_a_table_row_and_a_square_off_the_lines() {
        let mut split = row(9, 9, 0.025, 0.005);
        split.origin = Origin::Split {
            from: 8,
            panel: 3,
            deviation_share: 0.41,
            area_share: 0.12,
            cut_length_m: 0.2,
        };
        let rows = [row(8, 8, 0.03, 0.006), row(9, 9, 0.028, 0.005), split];
        let s = study_section(&rows, Some(9));
        assert_eq!(s.matches("<tr").count(), 1 + rows.len());
        assert!(s.contains("split of P3 (41 % of the deviation) from 8"));
        assert_eq!(s.matches("fill=\"#2ca02c\"").count(), 1, "one split marker");
        assert_eq!(s.matches("font-weight:bold").count(), 1, "the fresh 9 only");
        let line = s.split("<polyline points=\"").nth(1).unwrap();
        let line = &line[..line.find('"').unwrap()];
        assert_eq!(
            line.split(' ').count(),
            2,
            "the max line joins the fresh rows"
        );
        let json = serde_json::to_value(&rows[2]).unwrap();
        assert_eq!(json["origin"]["kind"], "split");
        assert_eq!(json["origin"]["from"], 8);
        assert_eq!(
            serde_json::to_value(&rows[0]).unwrap()["origin"]["kind"],
            "fresh"
        );
    }

    #[test]
    fn no_study_is_a_note() {
        let s = study_section(&[], Some(8));
        assert!(s.contains("class=\"note\""));
        assert!(!s.contains("<svg"));
    }
}
