//! Marker layout: the panels' cut outlines placed without overlap on a strip of
//! fabric of fixed width, rotated only by 0° or 180° so the warp (panel x) stays
//! along the length of the roll (x); the width runs along y.
//!
//! Method (a profile skyline, bottom-left fill): the strip is divided into bins
//! of height `bin` along y; the skyline holds, per bin, the largest x any placed
//! cut line reaches in that bin. A panel is summarised by its left and right
//! profiles — the smallest and largest x of its outline within each bin (x is
//! linear in y along an edge, so the extremes of an edge clipped to a bin sit at
//! the clipped ends), dilated by the gap in y. Placed with its bottom at bin j,
//! the smallest admissible shift is `dx = max_i (sky[j+i] + gap − left[i])`; the
//! panel takes the (rotation, j) with the smallest dx. Within each bin the new
//! outline lies strictly right of everything placed before, so no two cut lines
//! overlap whatever their shapes; the profiles let a 180°-turned panel nest
//! against a slanted neighbour, which bounding boxes would not.

use formwork_mesh::polygon::{bounds, signed_area};
use nalgebra::{Point2, Vector2};

/// Layout tunables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayoutParams {
    /// Usable fabric width, m (default 1.5).
    pub fabric_width: f64,
    /// Smallest clearance between two cut lines, m (default 0.01).
    pub gap: f64,
    /// Height of a skyline bin, m (default 0.005).
    pub bin: f64,
}

impl Default for LayoutParams {
    fn default() -> Self {
        Self {
            fabric_width: 1.5,
            gap: 0.01,
            bin: 0.005,
        }
    }
}

/// Why a layout is impossible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    /// A panel is taller (across the roll) than the fabric is wide.
    #[error("panel {panel} is {extent_mm:.1} mm across the warp but the fabric is {width_mm:.1} mm wide")]
    PanelWiderThanFabric {
        /// Index of the panel.
        panel: usize,
        /// Its extent along y, mm.
        extent_mm: f64,
        /// The fabric width, mm.
        width_mm: f64,
    },
    /// Bad parameters or outline.
    #[error("invalid layout input: {0}")]
    Invalid(String),
}

/// Where one panel goes: p ↦ R·p + offset with R = identity or a 180° turn, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Turned by 180° (warp reversed, still along x).
    pub rotated: bool,
    /// Translation after the turn, m.
    pub offset: Vector2<f64>,
}

impl Placement {
    /// Maps a point of the panel (panel coordinates, m) onto the fabric (m).
    pub fn apply(&self, p: &Point2<f64>) -> Point2<f64> {
        let q = if self.rotated { -p.coords } else { p.coords };
        Point2::from(q + self.offset)
    }
}

/// A complete marker.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// One placement per input outline, in input order.
    pub placements: Vec<Placement>,
    /// Fabric width, m.
    pub fabric_width: f64,
    /// Length of fabric used along the roll, m.
    pub length: f64,
    /// Total area inside the cut lines, m².
    pub fabric_area: f64,
}

impl Layout {
    /// Fraction of the used fabric (length × width) inside cut lines.
    pub fn utilisation(&self) -> f64 {
        self.fabric_area / (self.length * self.fabric_width)
    }
}

/// Left/right x profile of a normalised outline (min corner at the origin).
struct Profile {
    left: Vec<f64>,
    right: Vec<f64>,
    width: f64,
}

fn profile(poly: &[Point2<f64>], bins: usize, bin: f64, dilate: usize) -> Profile {
    let mut left = vec![f64::INFINITY; bins];
    let mut right = vec![f64::NEG_INFINITY; bins];
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let (lo, hi) = if a.y <= b.y { (a, b) } else { (b, a) };
        let first = ((lo.y / bin).floor().max(0.0) as usize).min(bins - 1);
        let last = ((hi.y / bin).floor().max(0.0) as usize).min(bins - 1);
        for i in first..=last {
            let (y0, y1) = (i as f64 * bin, (i + 1) as f64 * bin);
            let ends = if hi.y > lo.y {
                let x_at =
                    |y: f64| lo.x + (hi.x - lo.x) * ((y - lo.y) / (hi.y - lo.y)).clamp(0.0, 1.0);
                [x_at(y0.max(lo.y)), x_at(y1.min(hi.y))]
            } else {
                [lo.x, hi.x]
            };
            for x in ends {
                left[i] = left[i].min(x);
                right[i] = right[i].max(x);
            }
        }
    }
    let total = bins + 2 * dilate;
    let mut dl = vec![f64::INFINITY; total];
    let mut dr = vec![f64::NEG_INFINITY; total];
    for i in 0..bins {
        for slot in i..=i + 2 * dilate {
            dl[slot] = dl[slot].min(left[i]);
            dr[slot] = dr[slot].max(right[i]);
        }
    }
    let width = right.iter().cloned().fold(0.0, f64::max);
    Profile {
        left: dl,
        right: dr,
        width,
    }
}

/// Places the cut outlines (panel coordinates, m) on the fabric strip.
pub fn layout(cuts: &[Vec<Point2<f64>>], params: &LayoutParams) -> Result<Layout, LayoutError> {
    let LayoutParams {
        fabric_width,
        gap,
        bin,
    } = *params;
    if !(fabric_width > 0.0 && gap >= 0.0 && bin > 0.0 && fabric_width.is_finite()) {
        return Err(LayoutError::Invalid(format!(
            "fabric width {fabric_width} m, gap {gap} m, bin {bin} m"
        )));
    }
    let strip = (fabric_width / bin).floor() as usize;
    let dilate = (gap / bin).ceil() as usize;
    let mut sky = vec![-gap; strip];
    let mut placements = vec![None; cuts.len()];
    let mut order: Vec<usize> = (0..cuts.len()).collect();
    let mut extents = Vec::with_capacity(cuts.len());
    for (k, cut) in cuts.iter().enumerate() {
        let (lo, hi) = bounds(cut)
            .filter(|_| cut.len() >= 3 && cut.iter().all(|p| p.x.is_finite() && p.y.is_finite()))
            .ok_or_else(|| LayoutError::Invalid(format!("panel {k} has no usable outline")))?;
        if hi.y - lo.y > fabric_width {
            return Err(LayoutError::PanelWiderThanFabric {
                panel: k,
                extent_mm: (hi.y - lo.y) * 1e3,
                width_mm: fabric_width * 1e3,
            });
        }
        extents.push((hi - lo, signed_area(cut).abs()));
    }
    order.sort_by(|&a, &b| extents[b].0.y.total_cmp(&extents[a].0.y).then(a.cmp(&b)));
    let mut length: f64 = 0.0;
    for &k in &order {
        let mut candidates = Vec::with_capacity(2);
        for rotated in [false, true] {
            let turned: Vec<Point2<f64>> = cuts[k]
                .iter()
                .map(|p| if rotated { Point2::from(-p.coords) } else { *p })
                .collect();
            let (lo, hi) = bounds(&turned)
                .ok_or_else(|| LayoutError::Invalid(format!("panel {k} has no outline")))?;
            let norm: Vec<Point2<f64>> = turned.iter().map(|p| p - lo.coords).collect();
            let bins = (((hi.y - lo.y) / bin).ceil() as usize).max(1);
            if bins > strip {
                return Err(LayoutError::PanelWiderThanFabric {
                    panel: k,
                    extent_mm: (hi.y - lo.y) * 1e3,
                    width_mm: fabric_width * 1e3,
                });
            }
            candidates.push((rotated, -lo.coords, bins, profile(&norm, bins, bin, dilate)));
        }
        // (dx, bottom bin, candidate index)
        let mut best: Option<(f64, usize, usize)> = None;
        for (c, (_, _, bins, prof)) in candidates.iter().enumerate() {
            for j in 0..=strip - bins {
                let mut dx: f64 = 0.0;
                for (i, l) in prof.left.iter().enumerate() {
                    let s = j + i;
                    if s >= dilate && s - dilate < strip && l.is_finite() {
                        dx = dx.max(sky[s - dilate] + gap - l);
                    }
                }
                if best.is_none_or(|b| dx < b.0 - 1e-12) {
                    best = Some((dx, j, c));
                }
            }
        }
        let (dx, j, c) =
            best.ok_or_else(|| LayoutError::Invalid(format!("panel {k} does not fit")))?;
        let (rotated, shift, _, prof) = &candidates[c];
        for (i, r) in prof.right.iter().enumerate() {
            let s = j + i;
            if s >= dilate && s - dilate < strip && r.is_finite() {
                sky[s - dilate] = sky[s - dilate].max(dx + r);
            }
        }
        length = length.max(dx + prof.width);
        placements[k] = Some(Placement {
            rotated: *rotated,
            offset: shift + Vector2::new(dx, j as f64 * bin),
        });
    }
    let placements: Option<Vec<Placement>> = placements.into_iter().collect();
    Ok(Layout {
        placements: placements
            .ok_or_else(|| LayoutError::Invalid("a panel was not placed".into()))?,
        fabric_width,
        length,
        fabric_area: extents.iter().map(|e| e.1).sum(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_mesh::polygon::{contains, segment_intersection};

    fn placed(cut: &[Point2<f64>], p: &Placement) -> Vec<Point2<f64>> {
        cut.iter().map(|q| p.apply(q)).collect()
    }

    fn overlap(a: &[Point2<f64>], b: &[Point2<f64>]) -> bool {
        let (na, nb) = (a.len(), b.len());
        for i in 0..na {
            for j in 0..nb {
                if segment_intersection(&a[i], &a[(i + 1) % na], &b[j], &b[(j + 1) % nb]).is_some()
                {
                    return true;
                }
            }
        }
        contains(a, &b[0]) || contains(b, &a[0])
    }

    /// Checks the marker: inside the strip, no two cut lines touch.
    fn check(cuts: &[Vec<Point2<f64>>], lay: &Layout) {
        let shapes: Vec<_> = cuts
            .iter()
            .zip(&lay.placements)
            .map(|(c, p)| placed(c, p))
            .collect();
        for s in &shapes {
            for p in s {
                assert!(
                    p.y >= -1e-12 && p.y <= lay.fabric_width + 1e-12,
                    "{p} off the fabric"
                );
                assert!(
                    p.x >= -1e-12 && p.x <= lay.length + 1e-12,
                    "{p} beyond the used length"
                );
            }
        }
        for i in 0..shapes.len() {
            for j in i + 1..shapes.len() {
                assert!(
                    !overlap(&shapes[i], &shapes[j]),
                    "panels {i} and {j} overlap"
                );
            }
        }
    }

    fn rect(w: f64, h: f64) -> Vec<Point2<f64>> {
        vec![
            Point2::new(0.0, 0.0),
            Point2::new(w, 0.0),
            Point2::new(w, h),
            Point2::new(0.0, h),
        ]
    }

    #[test]
    fn rectangles_stack_across_the_width() {
        let cuts = vec![rect(0.4, 0.7), rect(0.4, 0.7), rect(0.3, 0.5)];
        let lay = layout(&cuts, &LayoutParams::default()).unwrap();
        check(&cuts, &lay);
        // Two 0.7 m panels side by side across 1.5 m, the third beside them.
        assert!(
            lay.length < 0.4 + 0.3 + 0.02 + 1e-9,
            "length {}",
            lay.length
        );
        assert!((lay.fabric_area - (2.0 * 0.28 + 0.15)).abs() < 1e-12);
        assert!(lay.utilisation() > 0.5 && lay.utilisation() <= 1.0);
    }

    #[test]
    fn wedges_nest_by_turning_180_degrees() {
        let wedge = vec![
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(0.0, 1.0),
        ];
        let cuts = vec![wedge.clone(), wedge];
        let lay = layout(
            &cuts,
            &LayoutParams {
                fabric_width: 1.05,
                ..Default::default()
            },
        )
        .unwrap();
        check(&cuts, &lay);
        assert!(lay.placements.iter().any(|p| p.rotated));
        assert!(lay.length < 1.1, "nested length {}", lay.length);
    }

    #[test]
    fn many_irregular_panels_never_overlap() {
        let cuts: Vec<Vec<Point2<f64>>> = (0..12)
            .map(|k| {
                let n = 7 + k % 5;
                (0..n)
                    .map(|i| {
                        let t = std::f64::consts::TAU * i as f64 / n as f64;
                        let r = 0.1 + 0.08 * ((i * 7 + k * 3) % 5) as f64 / 5.0 + 0.02 * k as f64;
                        Point2::new(1.3 * r * t.cos() + k as f64, r * t.sin() - 2.0)
                    })
                    .collect()
            })
            .collect();
        let lay = layout(
            &cuts,
            &LayoutParams {
                fabric_width: 0.9,
                ..Default::default()
            },
        )
        .unwrap();
        check(&cuts, &lay);
    }

    #[test]
    fn panel_wider_than_the_fabric_is_refused() {
        let err = layout(&[rect(0.2, 1.6)], &LayoutParams::default()).unwrap_err();
        assert!(
            matches!(err, LayoutError::PanelWiderThanFabric { panel: 0, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("1600.0 mm"));
    }
}
