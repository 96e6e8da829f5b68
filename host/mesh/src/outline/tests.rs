//! The cut line offset from the sew line: square and clipped corners, orientation,
//! narrow slots, concave arcs, and self-crossing outlines refused.

use super::super::polygon::distance_to_boundary;
use super::*;
use proptest::prelude::*;

const A: f64 = 0.01;
const LIMIT: f64 = 2.0;

/// Every point of the cut line keeps at least the allowance from the sew line
/// and no more than the clipped mitre allows (a sew vertex deep in a narrow
/// notch may be farther from the cut line: the notch is bridged).
fn check_offset(sew: &[Point2<f64>], cut: &[Point2<f64>]) {
    assert!(is_simple(cut), "cut line crosses itself");
    assert!(signed_area(cut) > 0.0);
    for p in sew {
        assert!(contains(cut, p));
    }
    let n = cut.len();
    for i in 0..n {
        let (a, b) = (cut[i], cut[(i + 1) % n]);
        for k in 0..=8 {
            let q = a + (b - a) * (k as f64 / 8.0);
            let d = distance_to_boundary(sew, &q);
            assert!(
                d >= A * (1.0 - 1e-7),
                "cut point {q} only {d} from sew line"
            );
            assert!(d <= (LIMIT + 1.0) * A, "cut point {q} {d} from sew line");
        }
    }
}

#[test]
fn square_grows_by_the_allowance_with_square_corners() {
    let sq = vec![
        Point2::new(0.0, 0.0),
        Point2::new(0.2, 0.0),
        Point2::new(0.2, 0.1),
        Point2::new(0.0, 0.1),
    ];
    let cut = offset_outward(&sq, A, LIMIT).unwrap();
    assert_eq!(cut.len(), 4);
    assert!((signed_area(&cut) - 0.22 * 0.12).abs() < 1e-12);
    check_offset(&sq, &cut);
}

#[test]
fn clockwise_input_gives_the_same_cut_line() {
    let mut sq = vec![
        Point2::new(0.0, 0.0),
        Point2::new(0.2, 0.0),
        Point2::new(0.2, 0.1),
        Point2::new(0.0, 0.1),
    ];
    let ccw = offset_outward(&sq, A, LIMIT).unwrap();
    sq.reverse();
    let cw = offset_outward(&sq, A, LIMIT).unwrap();
    assert!((signed_area(&ccw) - signed_area(&cw)).abs() < 1e-15);
}

#[test]
fn sharp_corner_is_clipped_not_spiked() {
    let tri = vec![
        Point2::new(0.0, 0.0),
        Point2::new(0.3, 0.02),
        Point2::new(0.0, 0.04),
    ];
    let cut = offset_outward(&tri, A, LIMIT).unwrap();
    assert_eq!(cut.len(), 4, "the sharp tip becomes two clipped corners");
    check_offset(&tri, &cut);
}

#[test]
fn narrow_slot_closes_without_loops() {
    // A U whose slot (4 mm) is narrower than twice the allowance.
    let u = vec![
        Point2::new(0.0, 0.0),
        Point2::new(0.1, 0.0),
        Point2::new(0.1, 0.1),
        Point2::new(0.052, 0.1),
        Point2::new(0.052, 0.02),
        Point2::new(0.048, 0.02),
        Point2::new(0.048, 0.1),
        Point2::new(0.0, 0.1),
    ];
    let cut = offset_outward(&u, A, LIMIT).unwrap();
    check_offset(&u, &cut);
    assert!(cut
        .iter()
        .all(|p| p.y <= 0.1 + A + 1e-12 && p.y >= -A - 1e-12));
}

#[test]
fn concave_arc_of_short_edges_stays_clean() {
    // A disc with a circular bite whose edges (≈ 1.6 mm) are far shorter
    // than the allowance.
    let mut poly = Vec::new();
    for k in 0..120 {
        let t = std::f64::consts::TAU * k as f64 / 120.0;
        let r = if t > 0.5 && t < 1.5 { 0.06 } else { 0.1 };
        poly.push(Point2::new(r * t.cos(), r * t.sin()));
    }
    let cut = offset_outward(&poly, A, LIMIT).unwrap();
    check_offset(&poly, &cut);
}

#[test]
fn self_crossing_outline_is_refused() {
    let bow = vec![
        Point2::new(0.0, 0.0),
        Point2::new(0.1, 0.1),
        Point2::new(0.1, 0.0),
        Point2::new(0.0, 0.1),
    ];
    assert_eq!(offset_outward(&bow, A, LIMIT), Err(OutlineError::NotSimple));
    let line = vec![Point2::new(0.0, 0.0), Point2::new(0.1, 0.0)];
    assert_eq!(
        offset_outward(&line, A, LIMIT),
        Err(OutlineError::TooFewVertices(2))
    );
    assert!(matches!(
        offset_outward(&bow, f64::NAN, LIMIT),
        Err(OutlineError::Invalid(_))
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Random star-shaped outlines (deeply concave, uneven edge lengths) give a
    /// simple cut line at the allowance.
    #[test]
    fn random_star_outlines_offset_cleanly(
        radii in proptest::collection::vec(0.02f64..0.15, 5..60),
        jitter in proptest::collection::vec(0.0f64..0.9, 60),
    ) {
        let n = radii.len();
        let poly: Vec<Point2<f64>> = radii
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let t = std::f64::consts::TAU * (k as f64 + jitter[k]) / n as f64;
                Point2::new(r * t.cos(), r * t.sin())
            })
            .collect();
        prop_assume!(is_simple(&poly));
        let cut = offset_outward(&poly, A, LIMIT).unwrap();
        check_offset(&poly, &cut);
    }
}
