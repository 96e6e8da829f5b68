//! Seam terms on the flat panels (paper Eqs. 6, 7): M_l, the squared length mismatch of
//! the two sides of every seam, and M_s, the squared deviation of every seam vertex
//! from the midpoint of its two neighbours (sharp corners are hard to sew).
//!
//! Both read the panel (material) coordinates X, m, and return m²; their gradients
//! are with respect to X, m.

use nalgebra::{Point2, Vector2};

/// One seam: two boundary polylines of panel vertices (indices into X) that are sewn
/// together, `a[k]` to `b[k]`. Open polylines run between seam ends; a closed seam
/// (`closed`) also joins its last vertex to its first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Seam {
    /// Panel vertices along the first side.
    pub a: Vec<usize>,
    /// Panel vertices along the second side, in corresponding order.
    pub b: Vec<usize>,
    /// Whether both sides are closed loops.
    pub closed: bool,
}

impl Seam {
    /// The two sides.
    pub fn sides(&self) -> [&[usize]; 2] {
        [&self.a, &self.b]
    }
}

/// Segments (i, j) of a polyline, closing it when `closed`.
fn segments(side: &[usize], closed: bool) -> impl Iterator<Item = (usize, usize)> + '_ {
    let wrap = if closed && side.len() > 2 { 1 } else { 0 };
    (0..(side.len().saturating_sub(1) + wrap)).map(move |k| (side[k], side[(k + 1) % side.len()]))
}

/// Length of a polyline through `x`, m.
pub fn polyline_length(x: &[Point2<f64>], side: &[usize], closed: bool) -> f64 {
    segments(side, closed)
        .map(|(i, j)| (x[j] - x[i]).norm())
        .sum()
}

/// M_l = Σ_seams (L(Γ_a) − L(Γ_b))², m²; adds ∂M_l/∂X to `grad`.
///
/// ∂L/∂x_j over a segment (i, j) is the unit tangent t = (x_j − x_i)/|x_j − x_i| (and
/// −t on x_i), so ∂M_l/∂X = 2 (L_a − L_b)(∂L_a − ∂L_b); a zero-length segment has no
/// tangent and contributes nothing.
pub fn seam_length(x: &[Point2<f64>], seams: &[Seam], grad: &mut [Vector2<f64>]) -> f64 {
    let mut total = 0.0;
    for seam in seams {
        let mismatch =
            polyline_length(x, &seam.a, seam.closed) - polyline_length(x, &seam.b, seam.closed);
        total += mismatch * mismatch;
        for (side, sign) in seam.sides().into_iter().zip([1.0, -1.0]) {
            for (i, j) in segments(side, seam.closed) {
                if let Some(t) = (x[j] - x[i]).try_normalize(0.0) {
                    let g = t * (2.0 * mismatch * sign);
                    grad[j] += g;
                    grad[i] -= g;
                }
            }
        }
    }
    total
}

/// M_s = Σ_seams Σ_sides Σ_k |x_k − ½(x_{k−1} + x_{k+1})|², m², over the vertices with
/// two neighbours on their side (all of them on a closed seam); adds ∂M_s/∂X to `grad`:
/// with r = x_k − ½(x_{k−1} + x_{k+1}), 2r on x_k and −r on each neighbour.
pub fn seam_smoothness(x: &[Point2<f64>], seams: &[Seam], grad: &mut [Vector2<f64>]) -> f64 {
    let mut total = 0.0;
    for seam in seams {
        for side in seam.sides() {
            let n = side.len();
            let interior: Box<dyn Iterator<Item = (usize, usize, usize)>> = if seam.closed && n > 2
            {
                Box::new((0..n).map(move |k| (side[(k + n - 1) % n], side[k], side[(k + 1) % n])))
            } else {
                Box::new((1..n.saturating_sub(1)).map(move |k| (side[k - 1], side[k], side[k + 1])))
            };
            for (prev, me, next) in interior {
                let r = x[me] - (x[prev].coords + x[next].coords) * 0.5;
                total += r.coords.norm_squared();
                grad[me] += r.coords * 2.0;
                grad[prev] -= r.coords;
                grad[next] -= r.coords;
            }
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::fd::check_gradient;

    fn wavy(n: usize) -> Vec<Point2<f64>> {
        (0..n)
            .map(|i| {
                let t = i as f64 * 0.37;
                Point2::new(t.cos() * (1.0 + 0.1 * i as f64), (1.7 * t).sin())
            })
            .collect()
    }

    fn seams() -> Vec<Seam> {
        vec![
            Seam {
                a: vec![0, 1, 2, 3],
                b: vec![7, 6, 5, 4],
                closed: false,
            },
            Seam {
                a: vec![8, 9, 10],
                b: vec![11, 12, 13],
                closed: true,
            },
        ]
    }

    #[test]
    fn straight_equal_seams_cost_nothing() {
        let x: Vec<Point2<f64>> = (0..6)
            .map(|i| Point2::new(i as f64 % 3.0, (i / 3) as f64))
            .collect();
        let s = [Seam {
            a: vec![0, 1, 2],
            b: vec![5, 4, 3],
            closed: false,
        }];
        let mut g = vec![Vector2::zeros(); 6];
        assert_eq!(seam_length(&x, &s, &mut g), 0.0);
        assert_eq!(seam_smoothness(&x, &s, &mut g), 0.0);
        assert!(g.iter().all(|v| v.norm() == 0.0));
    }

    #[test]
    fn seam_length_value_and_gradient() {
        let x = wavy(14);
        let la = polyline_length(&x, &[0, 1, 2, 3], false);
        let lb = polyline_length(&x, &[7, 6, 5, 4], false);
        let lc = polyline_length(&x, &[8, 9, 10], true);
        let ld = polyline_length(&x, &[11, 12, 13], true);
        let mut g = vec![Vector2::zeros(); 14];
        let v = seam_length(&x, &seams(), &mut g);
        assert!((v - (la - lb).powi(2) - (lc - ld).powi(2)).abs() < 1e-12);
        check_gradient(&x, |x, g| seam_length(x, &seams(), g), 1e-7);
    }

    #[test]
    fn seam_smoothness_value_and_gradient() {
        let x = wavy(14);
        let mut g = vec![Vector2::zeros(); 14];
        let v = seam_smoothness(&x, &seams(), &mut g);
        let r = |p: usize, m: usize, n: usize| {
            (x[m].coords - (x[p].coords + x[n].coords) * 0.5).norm_squared()
        };
        let expect = r(0, 1, 2)
            + r(1, 2, 3)
            + r(7, 6, 5)
            + r(6, 5, 4)
            + r(10, 8, 9)
            + r(8, 9, 10)
            + r(9, 10, 8)
            + r(13, 11, 12)
            + r(11, 12, 13)
            + r(12, 13, 11);
        assert!((v - expect).abs() < 1e-12);
        check_gradient(&x, |x, g| seam_smoothness(x, &seams(), g), 1e-7);
    }
}
