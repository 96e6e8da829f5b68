//! The panels of a [`Design`] as the objective sees them: one flat array X of all panel
//! vertices (panel after panel, m) and the seams as index polylines into it.
//!
//! Panel p's local vertex k is X[offset(p) + k]. The seams keep the design's
//! correspondence: side 0 of a seam lies in its first panel, side 1 in its second, and
//! `a[i]` is sewn to `b[i]`.

use super::seams::Seam;
use crate::model::Design;
use nalgebra::{Point2, Vector2};

/// Where each panel's vertices start in the flat array X.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PanelLayout {
    offsets: Vec<usize>,
    total: usize,
}

impl PanelLayout {
    /// The layout of `design`'s panels (assumed valid, see [`Design::validate`]).
    pub fn of(design: &Design) -> Self {
        let mut offsets = Vec::with_capacity(design.panels.len());
        let mut total = 0;
        for p in &design.panels {
            offsets.push(total);
            total += p.vertices_2d.len();
        }
        Self { offsets, total }
    }

    /// Number of panel vertices over all panels.
    pub fn len(&self) -> usize {
        self.total
    }

    /// Whether there are no panel vertices.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// Index in X of panel `panel`'s local vertex `k`.
    pub fn index(&self, panel: usize, k: usize) -> usize {
        self.offsets[panel] + k
    }

    /// X: every panel vertex, m (x = warp, y = weft).
    pub fn coordinates(&self, design: &Design) -> Vec<Point2<f64>> {
        design
            .panels
            .iter()
            .flat_map(|p| p.vertices_2d.iter().map(|&[x, y]| Point2::new(x, y)))
            .collect()
    }

    /// The seams as polylines into X.
    pub fn seams(&self, design: &Design) -> Vec<Seam> {
        design
            .seams
            .iter()
            .map(|s| {
                let side = |k: usize| {
                    s.sides[k]
                        .iter()
                        .map(|&v| self.index(s.panels[k], v))
                        .collect()
                };
                Seam {
                    a: side(0),
                    b: side(1),
                    closed: s.closed,
                }
            })
            .collect()
    }

    /// Writes X back into `design`'s panels (the inverse of [`Self::coordinates`]).
    pub fn store(&self, x: &[Point2<f64>], design: &mut Design) {
        for (p, panel) in design.panels.iter_mut().enumerate() {
            for (k, v) in panel.vertices_2d.iter_mut().enumerate() {
                let q = x[self.index(p, k)];
                *v = [q.x, q.y];
            }
        }
    }

    /// Splits a gradient over X into one list per panel.
    pub fn per_panel(&self, grad: &[Vector2<f64>]) -> Vec<Vec<Vector2<f64>>> {
        self.offsets
            .iter()
            .enumerate()
            .map(|(p, &start)| {
                let end = self.offsets.get(p + 1).copied().unwrap_or(self.total);
                grad[start..end].to_vec()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Panel, Seam as ModelSeam};

    fn two_triangles() -> Design {
        let panel = |id: usize, shift: f64, sewn: Vec<usize>, face: usize| Panel {
            id,
            vertices_2d: vec![[shift, 0.0], [shift + 1.0, 0.0], [shift, 1.0]],
            triangles: vec![[0, 1, 2]],
            sewn_vertices: sewn,
            sewn_faces: vec![face],
        };
        Design {
            panels: vec![
                panel(0, 0.0, vec![0, 1, 2], 0),
                panel(1, 5.0, vec![1, 0, 3], 1),
            ],
            seams: vec![ModelSeam {
                id: 0,
                panels: [0, 1],
                sides: [vec![0, 1], vec![1, 0]],
                sewn_vertices: vec![0, 1],
                closed: false,
            }],
            ..Design::default()
        }
    }

    #[test]
    fn layout_flattens_and_restores_the_panels() {
        let mut design = two_triangles();
        let layout = PanelLayout::of(&design);
        assert_eq!(layout.len(), 6);
        let x = layout.coordinates(&design);
        assert_eq!(x[4], Point2::new(6.0, 0.0));
        let seams = layout.seams(&design);
        assert_eq!(seams[0].a, vec![0, 1]);
        assert_eq!(seams[0].b, vec![4, 3]);
        let moved: Vec<Point2<f64>> = x.iter().map(|p| p + Vector2::new(0.5, -0.25)).collect();
        layout.store(&moved, &mut design);
        assert_eq!(design.panels[1].vertices_2d[2], [5.5, 0.75]);
        let grad: Vec<Vector2<f64>> = (0..6).map(|i| Vector2::new(i as f64, 0.0)).collect();
        let split = layout.per_panel(&grad);
        assert_eq!(split[1][0], Vector2::new(3.0, 0.0));
        assert_eq!(split[0].len(), 3);
    }
}
