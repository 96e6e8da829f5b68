//! Deviation by height: the predicted shape's vertices binned by their height
//! along the hanging direction (rig z), with the mean and the largest
//! deviation in each bin — where on the cast the fabric departs, since the
//! plaster's pressure grows with depth below the fill level.

use super::axes::{Frame, Labels};
use std::fmt::Write;

/// Height bins.
const BINS: usize = 16;

/// The plot (SVG) of `deviation_m` against `height_m` (same length, m).
pub fn height_plot(height_m: &[f64], deviation_m: &[f64]) -> String {
    let frame = Frame {
        w: 640.0,
        h: 320.0,
        left: 64.0,
        bottom: 40.0,
        top: 14.0,
        right: 16.0,
    };
    let (left, top) = (frame.left, frame.top);
    let (lo, hi) = height_m
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    let span = (hi - lo).max(1e-9);
    let mut sum = [0.0; BINS];
    let mut max = [0.0f64; BINS];
    let mut count = [0usize; BINS];
    for (&z, &d) in height_m.iter().zip(deviation_m) {
        let k = (((z - lo) / span) * BINS as f64).floor() as usize;
        let k = k.min(BINS - 1);
        sum[k] += d;
        max[k] = max[k].max(d);
        count[k] += 1;
    }
    let dmax = max.iter().copied().fold(0.0, f64::max) * 1e3;
    let dtop = if dmax > 0.0 { dmax } else { 1.0 };
    let (pw, ph) = frame.plot();
    let x = |mm: f64| left + pw * mm / dtop;
    let y = |z: f64| top + ph * (1.0 - (z - lo) / span);
    let mut s = frame.open(None);
    let bh = ph / BINS as f64;
    let mut max_line = Vec::new();
    for k in 0..BINS {
        if count[k] == 0 {
            continue;
        }
        let mean = sum[k] / count[k] as f64 * 1e3;
        let z0 = lo + span * k as f64 / BINS as f64;
        let yb = y(z0) - bh;
        let _ = write!(
            s,
            r##"<rect x="{left}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#3b7dbf"><title>{:.0}–{:.0} mm: mean {mean:.2} mm, max {:.2} mm over {} vertices</title></rect>"##,
            yb + 1.0,
            (x(mean) - left).max(0.5),
            bh - 2.0,
            z0 * 1e3,
            (z0 + span / BINS as f64) * 1e3,
            max[k] * 1e3,
            count[k]
        );
        max_line.push(format!("{:.1},{:.1}", x(max[k] * 1e3), yb + 0.5 * bh));
    }
    let _ = write!(
        s,
        r##"<polyline points="{}" fill="none" stroke="#d62728" stroke-width="2"/>"##,
        max_line.join(" ")
    );
    let (top_mm, hi_mm, lo_mm) = (
        format!("{dtop:.2} mm"),
        format!("{:.0} mm", hi * 1e3),
        format!("{:.0} mm", lo * 1e3),
    );
    frame.close(
        &mut s,
        &Labels {
            x: ("0", &top_mm, "deviation (bars: mean, red: largest)"),
            y: (&lo_mm, &hi_mm, "height along d (rig z)"),
        },
    );
    s
}
