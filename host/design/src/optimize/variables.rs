//! The variable vector of the local optimization and its mapping to
//! [`Params`].
//!
//! z = [X̃ / D, a, b, s / D, φ] (s the support variables): lengths in units of the target
//! diagonal D so that one step size fits every model size; (a, b) are the tangent-plane
//! chart of orientations around the start d₀ (radians to first order), absent on an
//! open-top target (hung from its opening's ring, [`Problem::opening`]). Panel
//! translation is a gauge freedom, removed from every gradient and so from every step.
//!
//! **Grain.** The membrane is orthotropic (warp along panel x), so turning a panel on
//! the roll turns its grain on the cast. A rotation is part of X already, but as the
//! field J(X − c) spread over every vertex of a panel, where the smoothed per-vertex
//! steps rarely build it up. With `optimize_grain` each panel k gets its own angle
//! θₖ: X_v = cₖ + R(θₖ)(X̃_v − cₖ) for its vertices, cₖ the panel's centroid at the
//! start (fixed). The variable is φₖ = θₖ Rₖ / D, Rₖ the panel's largest distance from
//! cₖ, so a unit step in φ moves the panel's farthest vertex as far as a unit step in
//! X̃ moves one vertex. By the chain rule, with gᵥ = dO/dX_v,
//! dO/dX̃_v = R(θₖ)ᵀ gᵥ and dO/dφₖ = (D/Rₖ) Σᵥ gᵥ · R′(θₖ)(X̃_v − cₖ),
//! R′(θ) = dR/dθ = J R(θ), J the quarter turn.

use nalgebra::{Point2, Rotation2, Unit, Vector2, Vector3};
use std::ops::Range;

use super::options::OptimizeOptions;
use super::problem::{Params, Problem};
use crate::adjoint::{chart, Gradient};

/// The variable vector of the optimizer and its mapping to [`Params`].
pub(super) struct Layout {
    n_panel: usize,
    orientation: bool,
    rest: bool,
    n_supports: usize,
    /// Per panel with a grain variable: its vertex range, centroid cₖ (m) and
    /// radius Rₖ (m); empty without `optimize_grain`.
    grain: Vec<(Range<usize>, Point2<f64>, f64)>,
    /// Largest panel-triangle aspect ratio a step may create: `max_aspect`, or a
    /// quarter above the start's worst when that is above it already (the
    /// remesher's slivers), since any step makes a sliver a little worse.
    pub(super) max_aspect: f64,
    diag: f64,
    d0: Unit<Vector3<f64>>,
    base: Params,
}

impl Layout {
    /// The layout of `problem` with variables starting at `base`.
    pub(super) fn new(problem: &Problem, base: &Params, options: &OptimizeOptions) -> Self {
        Self {
            n_panel: base.panel.len(),
            orientation: options.optimize_orientation && problem.opening.is_none(),
            rest: options.optimize_rest_lengths && !base.support_values().is_empty(),
            n_supports: base.support_values().len(),
            grain: if options.optimize_grain {
                grain_frames(&problem.panel_ranges, &base.panel)
            } else {
                Vec::new()
            },
            max_aspect: options.max_aspect.max(1.25 * problem.worst_aspect(base)),
            diag: problem.diag(),
            d0: base.up,
            base: base.clone(),
        }
    }

    fn len(&self) -> usize {
        2 * self.n_panel
            + if self.orientation { 2 } else { 0 }
            + if self.rest { self.n_supports } else { 0 }
            + self.grain.len()
    }

    /// The first slot of φ in the variable vector.
    fn grain_start(&self) -> usize {
        self.len() - self.grain.len()
    }

    pub(super) fn encode(&self, p: &Params) -> Vec<f64> {
        let mut z = Vec::with_capacity(self.len());
        for v in &p.panel {
            z.push(v.x / self.diag);
            z.push(v.y / self.diag);
        }
        if self.orientation {
            // The chart is centred on d₀ and the start is d₀.
            z.extend([0.0, 0.0]);
        }
        if self.rest {
            z.extend(p.support_values().iter().map(|l| l / self.diag));
        }
        // Every panel starts at its own grain: θ = 0.
        z.extend(std::iter::repeat_n(0.0, self.grain.len()));
        z
    }

    pub(super) fn decode(&self, z: &[f64]) -> Params {
        let mut panel: Vec<Point2<f64>> = (0..self.n_panel)
            .map(|i| Point2::new(z[2 * i] * self.diag, z[2 * i + 1] * self.diag))
            .collect();
        let g0 = self.grain_start();
        for (k, (range, c, r)) in self.grain.iter().enumerate() {
            let rot = Rotation2::new(z[g0 + k] * self.diag / r);
            for v in &mut panel[range.clone()] {
                *v = c + rot * (*v - c);
            }
        }
        let mut k = 2 * self.n_panel;
        let up = if self.orientation {
            k += 2;
            chart(&self.d0, z[k - 2], z[k - 1]).0
        } else {
            self.base.up
        };
        let mut params = Params {
            panel,
            up,
            ..self.base.clone()
        };
        if self.rest {
            let s: Vec<f64> = z[k..k + self.n_supports]
                .iter()
                .map(|l| l * self.diag)
                .collect();
            params.set_support_values(&s);
        }
        params
    }

    pub(super) fn gradient(&self, z: &[f64], g: &Gradient) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len());
        let mut panel = g.panel.clone();
        let mut grain = Vec::with_capacity(self.grain.len());
        let g0 = self.grain_start();
        for (k, (range, c, r)) in self.grain.iter().enumerate() {
            let rot = Rotation2::new(z[g0 + k] * self.diag / r);
            let mut dtheta = 0.0;
            for i in range.clone() {
                let x = Point2::new(z[2 * i], z[2 * i + 1]) * self.diag - c;
                let turned = rot * x;
                // R′(θ)x = J R(θ) x, J(x, y) = (−y, x).
                dtheta += panel[i].dot(&Vector2::new(-turned.y, turned.x));
                panel[i] = rot.inverse() * panel[i];
            }
            grain.push(dtheta * self.diag / r);
        }
        for v in &panel {
            out.push(v.x * self.diag);
            out.push(v.y * self.diag);
        }
        let mut k = 2 * self.n_panel;
        if self.orientation {
            let (_, j) = chart(&self.d0, z[k], z[k + 1]);
            out.push(g.up.dot(&j[0]));
            out.push(g.up.dot(&j[1]));
            k += 2;
        }
        if self.rest {
            out.extend(g.support_values().iter().map(|v| v * self.diag));
            k += self.n_supports;
        }
        debug_assert_eq!(k, g0);
        out.extend(grain);
        out
    }

    /// The slots of the orientation chart (a, b) in the variable vector, if d is a
    /// variable.
    pub(super) fn orientation_slots(&self) -> Option<std::ops::Range<usize>> {
        self.orientation
            .then(|| 2 * self.n_panel..2 * self.n_panel + 2)
    }

    /// Largest panel-vertex move of step `dz`, in units of D: at most the largest
    /// move of X̃ plus the largest |Δφ| (a turn by Δθ moves a panel's farthest
    /// vertex by Rₖ|Δθ|/D = |Δφ| to first order).
    pub(super) fn panel_move(&self, dz: &[f64]) -> f64 {
        let g0 = self.grain_start();
        let turn = dz[g0..g0 + self.grain.len()]
            .iter()
            .fold(0.0, |m: f64, d| m.max(d.abs()));
        (0..self.n_panel)
            .map(|i| dz[2 * i].hypot(dz[2 * i + 1]))
            .fold(0.0, f64::max)
            + turn
    }
}

/// Per panel range of `panel` (m): the range, the centroid of its vertices and
/// their largest distance from it (at least 1 µm, so φ stays finite on a
/// degenerate panel).
fn grain_frames(
    ranges: &[Range<usize>],
    panel: &[Point2<f64>],
) -> Vec<(Range<usize>, Point2<f64>, f64)> {
    ranges
        .iter()
        .map(|range| {
            let pts = &panel[range.clone()];
            let n = pts.len().max(1) as f64;
            let c = Point2::from(pts.iter().map(|p| p.coords).sum::<Vector2<f64>>() / n);
            let r = pts.iter().map(|p| (p - c).norm()).fold(1e-6, f64::max);
            (range.clone(), c, r)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two panels (a triangle and a quad) with grain variables and the
    /// orientation chart; no supports; D = 2 m.
    fn layout() -> Layout {
        let panel = vec![
            Point2::new(0.0, 0.0),
            Point2::new(0.3, 0.05),
            Point2::new(0.1, 0.25),
            Point2::new(1.0, 1.0),
            Point2::new(1.4, 1.1),
            Point2::new(1.3, 1.5),
            Point2::new(0.9, 1.4),
        ];
        Layout {
            n_panel: panel.len(),
            orientation: true,
            rest: false,
            n_supports: 0,
            grain: grain_frames(&[0..3, 3..7], &panel),
            max_aspect: 40.0,
            diag: 2.0,
            d0: Vector3::z_axis(),
            base: Params {
                panel,
                up: Vector3::z_axis(),
                rest_lengths: Vec::new(),
                cable_rest_lengths: Vec::new(),
                plane_offsets: Vec::new(),
            },
        }
    }

    /// A smooth objective of the decoded parameters and its gradient:
    /// O = Σᵥ (aᵥ·Xᵥ + ½|Xᵥ − qᵥ|² + ¼|Xᵥ|⁴) + b·d.
    fn objective(p: &Params) -> (f64, Gradient) {
        let b = Vector3::new(0.3, -0.7, 0.2);
        let mut o = b.dot(&p.up);
        let mut panel = Vec::new();
        for (i, x) in p.panel.iter().enumerate() {
            let a = Vector2::new(0.2 * i as f64 - 0.5, 0.1 + 0.05 * i as f64);
            let q = Vector2::new(0.1 * i as f64, 1.0 - 0.1 * i as f64);
            let r = x.coords - q;
            let n2 = x.coords.norm_squared();
            o += a.dot(&x.coords) + 0.5 * r.norm_squared() + 0.25 * n2 * n2;
            panel.push(a + r + n2 * x.coords);
        }
        let up = b - p.up.into_inner() * b.dot(&p.up);
        let g = Gradient {
            panel,
            up,
            rest_lengths: Vec::new(),
            cable_rest_lengths: Vec::new(),
            plane_offsets: Vec::new(),
            adjoint_residual: 0.0,
        };
        (o, g)
    }

    #[test]
    fn the_gradient_in_z_matches_central_differences_at_turned_panels() {
        let l = layout();
        let mut z = l.encode(&l.base);
        assert_eq!(z.len(), 2 * 7 + 2 + 2);
        // Away from the start: panels turned, d off d₀, vertices moved.
        let n = z.len();
        z[n - 2] = 0.3;
        z[n - 1] = -0.2;
        z[14] = 0.05;
        z[15] = -0.1;
        z[3] += 0.01;
        let (_, g) = objective(&l.decode(&z));
        let dz = l.gradient(&z, &g);
        let h = 1e-6;
        for k in 0..n {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[k] += h;
            zm[k] -= h;
            let fd = (objective(&l.decode(&zp)).0 - objective(&l.decode(&zm)).0) / (2.0 * h);
            assert!(
                (fd - dz[k]).abs() <= 1e-6 * (1.0 + fd.abs()),
                "slot {k}: adjoint {} vs central difference {fd}",
                dz[k]
            );
        }
    }

    #[test]
    fn a_grain_turn_is_rigid_about_the_panel_centroid_and_zero_is_the_start() {
        let l = layout();
        let z0 = l.encode(&l.base);
        assert_eq!(l.decode(&z0), l.base);
        let mut z = z0.clone();
        let n = z.len();
        z[n - 1] = 0.4;
        let p = l.decode(&z);
        assert_eq!(p.panel[..3], l.base.panel[..3], "the other panel stays");
        let (_, c, r) = &l.grain[1];
        let centroid = p.panel[3..].iter().map(|q| q.coords).sum::<Vector2<f64>>() / 4.0;
        assert!((centroid - c.coords).norm() < 1e-12);
        for i in 3..7 {
            for j in 3..7 {
                let before = (l.base.panel[i] - l.base.panel[j]).norm();
                let after = (p.panel[i] - p.panel[j]).norm();
                assert!((before - after).abs() < 1e-12);
            }
        }
        // θ = φ D / R.
        let e0 = l.base.panel[3] - c;
        let e1 = p.panel[3] - c;
        let theta = e0.perp(&e1).atan2(e0.dot(&e1));
        assert!((theta - 0.4 * 2.0 / r).abs() < 1e-12);
        // The move bound covers the turn.
        let mut dz = vec![0.0; n];
        dz[n - 1] = 0.4;
        let moved = (0..7)
            .map(|i| (p.panel[i] - l.base.panel[i]).norm() / l.diag)
            .fold(0.0, f64::max);
        assert!(moved <= l.panel_move(&dz) + 1e-12);
    }
}
