//! Deviation by height: the predicted shape's vertices binned by their height
//! along the hanging direction (rig z), with the mean and the largest
//! deviation in each bin — where on the cast the fabric departs, since the
//! plaster's pressure grows with depth below the fill level.

use std::fmt::Write;

/// Height bins.
const BINS: usize = 16;

/// The plot (SVG) of `deviation_m` against `height_m` (same length, m).
pub fn height_plot(height_m: &[f64], deviation_m: &[f64]) -> String {
    let (w, h, left, bottom, top, right) = (640.0, 320.0, 64.0, 40.0, 14.0, 16.0);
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
    let (pw, ph) = (w - left - right, h - top - bottom);
    let x = |mm: f64| left + pw * mm / dtop;
    let y = |z: f64| top + ph * (1.0 - (z - lo) / span);
    let mut s = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-size="12"><rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="#fafafa" stroke="#ccc"/>"##
    );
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
    let _ = write!(
        s,
        r##"<text x="{left}" y="{:.1}">0</text><text x="{:.1}" y="{:.1}" text-anchor="end">{dtop:.2} mm</text><text x="{:.1}" y="{:.1}" text-anchor="middle">deviation (bars: mean, red: largest)</text><text x="{:.1}" y="{:.1}" text-anchor="end">{:.0} mm</text><text x="{:.1}" y="{:.1}" text-anchor="end">{:.0} mm</text><text x="12" y="{:.1}" transform="rotate(-90 12 {:.1})" text-anchor="middle">height along d (rig z)</text></svg>"##,
        h - bottom + 16.0,
        left + pw,
        h - bottom + 16.0,
        left + 0.5 * pw,
        h - 6.0,
        left - 4.0,
        top + 10.0,
        hi * 1e3,
        left - 4.0,
        top + ph,
        lo * 1e3,
        top + 0.5 * ph,
        top + 0.5 * ph,
    );
    s
}
