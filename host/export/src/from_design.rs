//! From a [`Design`] to what the pattern writers draw: each panel's boundary
//! loop as its sew line, the seams as runs of those loops, and the string and
//! cable supports as marks on the panels they are sewn to.
//!
//! Panel `i` is labelled `P{i+1}`, seam `j` gets letter [`seam_letter`]`(j)`,
//! string `k` is `S{k+1}` and cable `k` is `C{k+1}`.

use super::notches::seam_letter;
use super::pattern::{
    AttachmentInput, CableInput, PanelOutline, PatternInput, SeamInput, SeamSide,
};
use formwork_design::model::{Design, Panel};
use nalgebra::Point2;
use std::collections::HashMap;

/// A design whose panels or seams cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignShapeError {
    /// A panel's boundary is not one simple loop (the panel is not a disk).
    #[error("panel {panel} (P{}): {reason}", panel + 1)]
    Boundary {
        /// Panel id.
        panel: usize,
        /// What is wrong.
        reason: String,
    },
    /// A seam side runs through a vertex that is not on its panel's boundary.
    #[error("seam {} side {}: panel vertex {vertex} is not on the boundary of P{}", seam_letter(*seam), side + 1, panel + 1)]
    SeamOffBoundary {
        /// Seam id.
        seam: usize,
        /// 0 or 1.
        side: usize,
        /// Panel id.
        panel: usize,
        /// The vertex.
        vertex: usize,
    },
    /// A support refers to a sewn vertex that no panel contains.
    #[error("{what} is attached to sewn vertex {vertex}, which is in no panel")]
    Unattached {
        /// The support's label.
        what: String,
        /// The sewn vertex.
        vertex: usize,
    },
}

/// The label of panel `id`.
pub fn panel_label(id: usize) -> String {
    format!("P{}", id + 1)
}

/// The boundary of a disk panel as panel-vertex indices, counter-clockwise
/// (interior on the left), starting at its smallest vertex index.
pub fn boundary_loop(panel: &Panel) -> Result<Vec<usize>, DesignShapeError> {
    let err = |reason: String| DesignShapeError::Boundary {
        panel: panel.id,
        reason,
    };
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    for t in &panel.triangles {
        for i in 0..3 {
            *directed.entry((t[i], t[(i + 1) % 3])).or_default() += 1;
        }
    }
    let mut next: HashMap<usize, usize> = HashMap::new();
    for (&(a, b), &count) in &directed {
        if count > 1 {
            return Err(err(format!(
                "edge {a}→{b} is used by {count} triangles the same way"
            )));
        }
        if !directed.contains_key(&(b, a)) && next.insert(a, b).is_some() {
            return Err(err(format!("boundary branches at vertex {a}")));
        }
    }
    let start = *next
        .keys()
        .min()
        .ok_or_else(|| err("has no boundary".into()))?;
    let mut lp = vec![start];
    let mut v = next[&start];
    while v != start {
        if lp.len() > next.len() {
            return Err(err("boundary does not close".into()));
        }
        lp.push(v);
        v = *next
            .get(&v)
            .ok_or_else(|| err(format!("boundary stops at vertex {v}")))?;
    }
    if lp.len() != next.len() {
        return Err(err(format!(
            "boundary has more than one loop ({} boundary edges, the first loop has {})",
            next.len(),
            lp.len()
        )));
    }
    Ok(lp)
}

/// The first panel (lowest id) holding sewn vertex `v`, and its 2-D position there.
pub fn locate(design: &Design, v: usize) -> Option<(usize, Point2<f64>)> {
    design.panels.iter().find_map(|p| {
        p.sewn_vertices
            .iter()
            .position(|&s| s == v)
            .map(|k| (p.id, Point2::from(p.vertices_2d[k])))
    })
}

/// The pattern input of a (validated) design.
pub fn pattern_input(design: &Design) -> Result<PatternInput, DesignShapeError> {
    let mut panels = Vec::with_capacity(design.panels.len());
    let mut position_in_loop: Vec<HashMap<usize, usize>> = Vec::with_capacity(design.panels.len());
    for p in &design.panels {
        let lp = boundary_loop(p)?;
        position_in_loop.push(lp.iter().enumerate().map(|(i, &v)| (v, i)).collect());
        panels.push(PanelOutline {
            label: panel_label(p.id),
            outline: lp.iter().map(|&v| Point2::from(p.vertices_2d[v])).collect(),
        });
    }
    let mut seams = Vec::with_capacity(design.seams.len());
    for s in &design.seams {
        let side = |k: usize| -> Result<SeamSide, DesignShapeError> {
            let panel = s.panels[k];
            let mut vertices = s.sides[k]
                .iter()
                .map(|&v| {
                    position_in_loop[panel].get(&v).copied().ok_or(
                        DesignShapeError::SeamOffBoundary {
                            seam: s.id,
                            side: k,
                            panel,
                            vertex: v,
                        },
                    )
                })
                .collect::<Result<Vec<usize>, _>>()?;
            if s.closed {
                if let Some(&first) = vertices.first() {
                    vertices.push(first);
                }
            }
            Ok(SeamSide { panel, vertices })
        };
        seams.push(SeamInput {
            sides: [side(0)?, side(1)?],
        });
    }
    let mut attachments = Vec::with_capacity(design.supports.strings.len());
    for (k, st) in design.supports.strings.iter().enumerate() {
        let label = format!("S{}", k + 1);
        let (panel, position) =
            locate(design, st.vertex).ok_or_else(|| DesignShapeError::Unattached {
                what: format!("string {label}"),
                vertex: st.vertex,
            })?;
        attachments.push(AttachmentInput {
            label,
            panel,
            position,
        });
    }
    let mut cables = Vec::new();
    for (k, c) in design.supports.cables.iter().enumerate() {
        let label = format!("C{}", k + 1);
        let mut closed = c.vertices.clone();
        if let Some(&first) = c.vertices.first() {
            closed.push(first);
        }
        for p in &design.panels {
            let local: HashMap<usize, usize> = p
                .sewn_vertices
                .iter()
                .enumerate()
                .map(|(k, &s)| (s, k))
                .collect();
            let mut run: Vec<Point2<f64>> = Vec::new();
            for v in &closed {
                match local.get(v) {
                    Some(&k) => run.push(Point2::from(p.vertices_2d[k])),
                    None => {
                        if run.len() >= 2 {
                            cables.push(CableInput {
                                label: label.clone(),
                                panel: p.id,
                                path: std::mem::take(&mut run),
                            });
                        }
                        run.clear();
                    }
                }
            }
            if run.len() >= 2 {
                cables.push(CableInput {
                    label: label.clone(),
                    panel: p.id,
                    path: run,
                });
            }
        }
        if !c.vertices.iter().all(|&v| locate(design, v).is_some()) {
            return Err(DesignShapeError::Unattached {
                what: format!("cable {label}"),
                vertex: c
                    .vertices
                    .iter()
                    .copied()
                    .find(|&v| locate(design, v).is_none())
                    .unwrap_or(0),
            });
        }
    }
    Ok(PatternInput {
        panels,
        seams,
        attachments,
        cables,
    })
}
