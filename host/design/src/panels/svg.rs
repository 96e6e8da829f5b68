//! An SVG sheet of the flat panels, in millimetres, for a first look at the cut.
//!
//! Panels are only translated (never rotated: their x axis is the warp, which the
//! cutting must keep) and packed in shelves sorted by height. Each panel shows its
//! outline, its triangles faintly, its id, and a grain arrow along the warp.

use super::disk::panel_topology;
use crate::model::{Design, Panel};
use std::fmt::Write;

/// Gap between packed panels, mm.
const GAP_MM: f64 = 10.0;

/// Flat bounding box of a panel, mm: (min x, min y, max x, max y).
fn bbox_mm(panel: &Panel) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for q in &panel.vertices_2d {
        b[0] = b[0].min(q[0] * 1e3);
        b[1] = b[1].min(q[1] * 1e3);
        b[2] = b[2].max(q[0] * 1e3);
        b[3] = b[3].max(q[1] * 1e3);
    }
    b
}

/// Offsets (mm) of every panel in a shelf packing about √(Σ area)·1.5 wide.
fn pack(boxes: &[[f64; 4]]) -> ([f64; 2], Vec<[f64; 2]>) {
    let dims: Vec<[f64; 2]> = boxes.iter().map(|b| [b[2] - b[0], b[3] - b[1]]).collect();
    let area: f64 = dims.iter().map(|d| (d[0] + GAP_MM) * (d[1] + GAP_MM)).sum();
    let widest = dims.iter().map(|d| d[0]).fold(0.0, f64::max);
    let width = (1.5 * area.sqrt()).max(widest + 2.0 * GAP_MM);
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by(|&a, &b| dims[b][1].total_cmp(&dims[a][1]).then(a.cmp(&b)));
    let mut offsets = vec![[0.0; 2]; boxes.len()];
    let (mut x, mut y, mut shelf, mut used_w) = (GAP_MM, GAP_MM, 0.0f64, 0.0f64);
    for i in order {
        if x + dims[i][0] + GAP_MM > width && x > GAP_MM {
            x = GAP_MM;
            y += shelf + GAP_MM;
            shelf = 0.0;
        }
        // SVG y grows downward: flip the panel's y so the sheet is not mirrored.
        offsets[i] = [x - boxes[i][0], y + boxes[i][3]];
        x += dims[i][0] + GAP_MM;
        used_w = used_w.max(x);
        shelf = shelf.max(dims[i][1]);
    }
    ([used_w, y + shelf + GAP_MM], offsets)
}

/// The SVG document of `design`'s flat panels.
pub fn panels_svg(design: &Design) -> String {
    let boxes: Vec<[f64; 4]> = design.panels.iter().map(bbox_mm).collect();
    let (size, offsets) = pack(&boxes);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.1}mm\" height=\"{:.1}mm\" viewBox=\"0 0 {:.3} {:.3}\">",
        size[0], size[1], size[0], size[1]
    );
    let _ = writeln!(
        s,
        "<!-- formwork flat panels, mm; x = warp; panels translated only -->"
    );
    for (panel, off) in design.panels.iter().zip(&offsets) {
        let at = |q: [f64; 2]| (off[0] + q[0] * 1e3, off[1] - q[1] * 1e3);
        let _ = writeln!(s, "<g id=\"panel-{}\">", panel.id);
        let mut mesh_path = String::new();
        for t in &panel.triangles {
            let [a, b, c] = t.map(|k| at(panel.vertices_2d[k]));
            let _ = write!(
                mesh_path,
                "M{:.3} {:.3}L{:.3} {:.3}L{:.3} {:.3}Z",
                a.0, a.1, b.0, b.1, c.0, c.1
            );
        }
        let _ = writeln!(
            s,
            "<path d=\"{mesh_path}\" fill=\"none\" stroke=\"#bbb\" stroke-width=\"0.1\"/>"
        );
        if let Ok(topo) = panel_topology(panel) {
            for lp in topo.boundary_loops() {
                let mut d = String::new();
                for (i, &k) in lp.iter().enumerate() {
                    let (x, y) = at(panel.vertices_2d[k]);
                    let _ = write!(d, "{}{x:.3} {y:.3}", if i == 0 { "M" } else { "L" });
                }
                let _ = writeln!(
                    s,
                    "<path d=\"{d}Z\" fill=\"none\" stroke=\"#000\" stroke-width=\"0.5\"/>"
                );
            }
        }
        let b = boxes[panel.id];
        let (cx, cy) = at([(b[0] + b[2]) * 0.5e-3, (b[1] + b[3]) * 0.5e-3]);
        let len = ((b[2] - b[0]) * 0.3).max(5.0);
        let _ = writeln!(
            s,
            "<path d=\"M{:.3} {cy:.3}H{:.3}M{:.3} {:.3}L{:.3} {cy:.3}L{:.3} {:.3}\" fill=\"none\" stroke=\"#06c\" stroke-width=\"0.4\"/>",
            cx - len / 2.0,
            cx + len / 2.0,
            cx + len / 2.0 - 3.0,
            cy - 2.0,
            cx + len / 2.0,
            cx + len / 2.0 - 3.0,
            cy + 2.0
        );
        let _ = writeln!(
            s,
            "<text x=\"{cx:.3}\" y=\"{:.3}\" font-size=\"6\" text-anchor=\"middle\" font-family=\"sans-serif\">{}</text>",
            cy - 4.0,
            panel.id
        );
        let _ = writeln!(s, "</g>");
    }
    let _ = writeln!(s, "</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_panels_do_not_overlap() {
        let boxes = [
            [-50.0, -20.0, 50.0, 20.0],
            [0.0, 0.0, 30.0, 80.0],
            [-10.0, -10.0, 10.0, 10.0],
        ];
        let (size, off) = pack(&boxes);
        let placed: Vec<[f64; 4]> = boxes
            .iter()
            .zip(&off)
            .map(|(b, o)| [b[0] + o[0], o[1] - b[3], b[2] + o[0], o[1] - b[1]])
            .collect();
        for (i, a) in placed.iter().enumerate() {
            assert!(a[0] >= 0.0 && a[1] >= 0.0 && a[2] <= size[0] && a[3] <= size[1]);
            for b in &placed[i + 1..] {
                let apart = a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1];
                assert!(apart, "{a:?} overlaps {b:?}");
            }
        }
    }
}
