//! Glyph outlines for the extruded letters: block letters drawn with a stroke of
//! width w in a W × H box, stars, crosses, arrows, rings and plates with holes, in
//! metres before the corpus scales them.

use crate::field::Region;
use std::f64::consts::TAU;

/// A glyph and the genus of its extrusion (its number of holes).
pub struct Glyph {
    /// The outline and holes.
    pub region: Region,
    /// Holes, hence the genus of the solid.
    pub genus: usize,
}

fn solid(outline: Vec<[f64; 2]>) -> Glyph {
    Glyph {
        region: Region {
            loops: vec![outline],
        },
        genus: 0,
    }
}

/// An ellipse of semi-axes (a, b) about (cx, cy) as a polygon of `n` points.
pub fn ellipse(cx: f64, cy: f64, a: f64, b: f64, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let t = TAU * i as f64 / n as f64;
            [cx + a * t.cos(), cy + b * t.sin()]
        })
        .collect()
}

/// The block letter `c` (one of L T E H U Z) of width `wd`, height `ht` and stroke `w`.
pub fn letter(c: char, wd: f64, ht: f64, w: f64) -> Glyph {
    let (m0, m1) = (0.5 * (ht - w), 0.5 * (ht + w));
    let (c0, c1) = (0.5 * (wd - w), 0.5 * (wd + w));
    solid(match c {
        'L' => vec![[0.0, 0.0], [wd, 0.0], [wd, w], [w, w], [w, ht], [0.0, ht]],
        'T' => vec![
            [c0, 0.0],
            [c1, 0.0],
            [c1, ht - w],
            [wd, ht - w],
            [wd, ht],
            [0.0, ht],
            [0.0, ht - w],
            [c0, ht - w],
        ],
        'E' => vec![
            [0.0, 0.0],
            [wd, 0.0],
            [wd, w],
            [w, w],
            [w, m0],
            [0.8 * wd, m0],
            [0.8 * wd, m1],
            [w, m1],
            [w, ht - w],
            [wd, ht - w],
            [wd, ht],
            [0.0, ht],
        ],
        'H' => vec![
            [0.0, 0.0],
            [w, 0.0],
            [w, m0],
            [wd - w, m0],
            [wd - w, 0.0],
            [wd, 0.0],
            [wd, ht],
            [wd - w, ht],
            [wd - w, m1],
            [w, m1],
            [w, ht],
            [0.0, ht],
        ],
        'U' => vec![
            [0.0, 0.0],
            [wd, 0.0],
            [wd, ht],
            [wd - w, ht],
            [wd - w, w],
            [w, w],
            [w, ht],
            [0.0, ht],
        ],
        _ => vec![
            [0.0, 0.0],
            [wd, 0.0],
            [wd, w],
            [1.6 * w, w],
            [wd, ht - w],
            [wd, ht],
            [0.0, ht],
            [0.0, ht - w],
            [wd - 1.6 * w, ht - w],
            [0.0, w],
        ],
    })
}

/// A star of `points` tips at radius `r` and notches at `ratio`·r.
pub fn star(points: usize, r: f64, ratio: f64) -> Glyph {
    solid(
        (0..2 * points)
            .map(|i| {
                let t = TAU * i as f64 / (2 * points) as f64;
                let rr = if i % 2 == 0 { r } else { ratio * r };
                [rr * t.cos(), rr * t.sin()]
            })
            .collect(),
    )
}

/// A cross of arm length `r` from the centre and arm width `w`.
pub fn cross(r: f64, w: f64) -> Glyph {
    let h = 0.5 * w;
    solid(vec![
        [h, -h],
        [r, -h],
        [r, h],
        [h, h],
        [h, r],
        [-h, r],
        [-h, h],
        [-r, h],
        [-r, -h],
        [-h, -h],
        [-h, -r],
        [h, -r],
    ])
}

/// An arrow of length `len`, shaft width `w` and head width `head`.
pub fn arrow(len: f64, w: f64, head: f64) -> Glyph {
    let hl = 0.35 * len;
    solid(vec![
        [0.0, -0.5 * w],
        [len - hl, -0.5 * w],
        [len - hl, -0.5 * head],
        [len, 0.0],
        [len - hl, 0.5 * head],
        [len - hl, 0.5 * w],
        [0.0, 0.5 * w],
    ])
}

/// A thick arc (the letter C): radii r ± w/2 from angle `gap`/2 to 2π − `gap`/2.
pub fn arc(r: f64, w: f64, gap: f64, n: usize) -> Glyph {
    let at = |rr: f64, i: usize| {
        let t = 0.5 * gap + (TAU - gap) * i as f64 / (n - 1) as f64;
        [rr * t.cos(), rr * t.sin()]
    };
    let mut outline: Vec<[f64; 2]> = (0..n).map(|i| at(r + 0.5 * w, i)).collect();
    outline.extend((0..n).rev().map(|i| at(r - 0.5 * w, i)));
    solid(outline)
}

/// A plate (an ellipse of semi-axes a, b) with `holes` round holes of radius `hr` in a
/// row along its long axis: genus `holes`.
pub fn plate(a: f64, b: f64, holes: usize, hr: f64, n: usize) -> Glyph {
    let mut loops = vec![ellipse(0.0, 0.0, a, b, n)];
    for h in 0..holes {
        let x = if holes == 1 {
            0.0
        } else {
            -0.55 * a + 1.1 * a * h as f64 / (holes - 1) as f64
        };
        loops.push(ellipse(x, 0.0, hr, hr, n / 2));
    }
    Glyph {
        region: Region { loops },
        genus: holes,
    }
}
