//! Notches: matching marks on both sides of every seam so the sewer can align
//! them, and the seam labels (seam A's sides are A1 and A2).
//!
//! Both sides of a seam are walked from the same end (the seam's vertex
//! correspondence pairs side 1's first vertex with side 2's first). With side
//! lengths L₁, L₂ and spacing s, the count of intervals is
//! n = max(1, round(½(L₁+L₂)/s)) and notch k sits at arc length k·Lᵢ/n on side i
//! (k = 0 … n, so both seam ends are notched). The two sides therefore always
//! carry the same number of notches, at matching arc lengths when L₁ = L₂ and
//! with any residual ease spread evenly when they differ slightly.

use formwork_mesh::polygon::{cumulative_length, point_at_length};
use nalgebra::{Point2, Vector2};

/// One notch on a sew line, m (panel coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotchMark {
    /// The point on the sew line.
    pub at: Point2<f64>,
    /// Unit normal pointing out of the panel, into the seam allowance.
    pub outward: Vector2<f64>,
}

/// Number of notch intervals for a seam whose sides measure `len_a`, `len_b`
/// (m) at notch spacing `spacing` (m).
pub fn interval_count(len_a: f64, len_b: f64, spacing: f64) -> usize {
    let mean = 0.5 * (len_a + len_b);
    ((mean / spacing).round() as usize).max(1)
}

/// The notches along one seam side at `intervals` equal arc-length steps.
/// `outward_sign` is +1 when the panel lies to the left of the polyline's
/// direction of travel (its right-hand normal points out of the panel), −1
/// otherwise.
pub fn notches_along(line: &[Point2<f64>], intervals: usize, outward_sign: f64) -> Vec<NotchMark> {
    let cum = cumulative_length(line);
    let total = *cum.last().unwrap_or(&0.0);
    (0..=intervals)
        .map(|k| {
            let (at, t) = point_at_length(line, &cum, total * k as f64 / intervals as f64);
            NotchMark {
                at,
                outward: Vector2::new(t.y, -t.x) * outward_sign,
            }
        })
        .collect()
}

/// The letter code of seam `index`: A … Z, then AA, AB, … (spreadsheet style).
pub fn seam_letter(index: usize) -> String {
    let mut n = index + 1;
    let mut out = Vec::new();
    while n > 0 {
        let r = (n - 1) % 26;
        out.push(b'A' + r as u8);
        n = (n - 1) / 26;
    }
    out.reverse();
    String::from_utf8(out).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn letters_run_like_spreadsheet_columns() {
        assert_eq!(seam_letter(0), "A");
        assert_eq!(seam_letter(25), "Z");
        assert_eq!(seam_letter(26), "AA");
        assert_eq!(seam_letter(27), "AB");
        assert_eq!(seam_letter(26 * 27), "AAA");
    }

    #[test]
    fn both_sides_get_the_same_count_at_matching_lengths() {
        // A straight side and a bent side of equal length 0.23 m.
        let a = [Point2::new(0.0, 0.0), Point2::new(0.23, 0.0)];
        let b = [
            Point2::new(0.0, 1.0),
            Point2::new(0.1, 1.0),
            Point2::new(0.1, 1.13),
        ];
        let n = interval_count(0.23, 0.23, 0.05);
        assert_eq!(n, 5);
        let na = notches_along(&a, n, 1.0);
        let nb = notches_along(&b, n, -1.0);
        assert_eq!(na.len(), 6);
        assert_eq!(na.len(), nb.len());
        assert!((na[0].at - a[0]).norm() < 1e-12 && (na[5].at - a[1]).norm() < 1e-12);
        // Notch 3 at 0.138 m along each side.
        assert!((na[3].at.x - 0.138).abs() < 1e-12);
        assert!((nb[3].at - Point2::new(0.1, 1.038)).norm() < 1e-12);
        assert!((na[1].outward - Vector2::new(0.0, -1.0)).norm() < 1e-12);
        assert!((nb[4].outward - Vector2::new(-1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn a_short_seam_still_has_both_ends_notched() {
        assert_eq!(interval_count(0.01, 0.012, 0.05), 1);
        let a = [Point2::new(0.0, 0.0), Point2::new(0.01, 0.0)];
        assert_eq!(notches_along(&a, 1, 1.0).len(), 2);
    }
}
