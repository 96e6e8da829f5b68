//! The cut-line offset on axis-aligned outlines whose features are multiples of
//! fractions of the allowance (voxel-like panels, as the slab on legs gives):
//! offset edges then meet exactly, overlap collinearly, or close slots of width
//! exactly 2a, the degenerate cases that once broke the clean-up walk
//! ("walk did not return to its start").

use formwork::mesh::outline::offset_outward;
use formwork::mesh::polygon::{contains, distance_to_boundary, is_simple};
use nalgebra::Point2;

const A: f64 = 0.01;

fn pts(v: &[(f64, f64)]) -> Vec<Point2<f64>> {
    v.iter().map(|&(x, y)| Point2::new(x, y)).collect()
}

/// Offsets `sew` and checks the cut line is simple, holds every sew vertex
/// and keeps at least the allowance from it.
fn check(name: &str, sew: &[Point2<f64>]) {
    let cut = offset_outward(sew, A, 2.0).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(is_simple(&cut), "{name}: cut line crosses itself");
    for p in sew {
        assert!(contains(&cut, p), "{name}: {p:?} outside the cut line");
        let d = distance_to_boundary(&cut, p);
        assert!(
            d >= A * (1.0 - 1e-9),
            "{name}: {p:?} only {d} from the cut line"
        );
    }
}

#[test]
fn slot_exactly_twice_the_allowance_wide_closes_cleanly() {
    check(
        "slot 2a",
        &pts(&[
            (0.0, 0.0),
            (0.1, 0.0),
            (0.1, 0.05),
            (0.06, 0.05),
            (0.06, 0.03),
            (0.04, 0.03),
            (0.04, 0.05),
            (0.0, 0.05),
        ]),
    );
}

/// Skylines: columns of random widths and heights on grids of a/4, a/2 and a
/// (a fixed linear congruential sequence, so the set is the same every run;
/// the walk that followed only crossing pairs failed on some of them).
#[test]
fn grid_skylines_offset_cleanly() {
    let mut seed: u64 = 12345;
    let mut rnd = |n: u64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) % n
    };
    for case in 0..3000 {
        let cols = 2 + rnd(8) as usize;
        let unit = [0.5 * A, A, 0.25 * A][case % 3];
        let mut xs = vec![0.0];
        for _ in 0..cols {
            xs.push(xs[xs.len() - 1] + unit * (1 + rnd(6)) as f64);
        }
        let mut sew = vec![Point2::new(0.0, 0.0), Point2::new(xs[cols], 0.0)];
        for c in (0..cols).rev() {
            let h = unit * (1 + rnd(8)) as f64;
            sew.push(Point2::new(xs[c + 1], h));
            sew.push(Point2::new(xs[c], h));
        }
        check(&format!("skyline {case}"), &sew);
    }
}
