//! The shape families, each a random draw from its parameters. Every builder works
//! in a frame about a metre across; the corpus scales the result to its drawn size.

use crate::cells::{surface, Cuboid};
use crate::extrude::prism;
use crate::field::{
    capsule, difference, ellipsoid, rounded_box, rounded_extrusion, smooth_union, sphere, torus,
    union, Field,
};
use crate::glyphs::{self, Glyph};
use crate::vessel::{vessel, Section};
use formwork::mesh::TriMesh;
use nalgebra::{Point3, Rotation3, Unit, Vector3};
use rand::RngExt;
use rand_xorshift::XorShiftRng;

/// A family of shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Smooth unions of random ellipsoids.
    Blob,
    /// Tori, rings, bones and plates with handles: genus 1–3.
    Handle,
    /// Block letters and glyphs extruded with sharp edges.
    Glyph,
    /// The same glyphs with every edge rounded.
    RoundGlyph,
    /// Flat-faced furniture from boxes: chairs, stools, tables, shelves, boxes with openings.
    Furniture,
    /// A body with thin arms, horns and tails.
    Thin,
    /// Smooth solids with concave pockets pressed into them.
    Pocket,
    /// Open-top vessels: their rim is the pour opening.
    Vessel,
}

impl Family {
    /// Every family, in corpus order.
    pub const ALL: [Family; 8] = [
        Family::Blob,
        Family::Handle,
        Family::Glyph,
        Family::RoundGlyph,
        Family::Furniture,
        Family::Thin,
        Family::Pocket,
        Family::Vessel,
    ];

    /// The family's name in file names and tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::Blob => "blob",
            Self::Handle => "handle",
            Self::Glyph => "glyph",
            Self::RoundGlyph => "round_glyph",
            Self::Furniture => "furniture",
            Self::Thin => "thin",
            Self::Pocket => "pocket",
            Self::Vessel => "vessel",
        }
    }
}

/// What a builder makes: an implicit solid still to polygonize, or a mesh.
pub enum Geometry {
    /// f < 0 inside, within the box [lo, hi] (m); `detail` is the smallest feature
    /// the grid must resolve (a thin part's radius, a gap), m.
    Implicit {
        /// The field.
        field: Field,
        /// Lower corner of a box holding the solid, m.
        lo: Point3<f64>,
        /// Upper corner, m.
        hi: Point3<f64>,
        /// Smallest feature size, m.
        detail: f64,
    },
    /// An exact mesh (sharp prisms, box solids, vessels).
    Mesh(TriMesh),
}

/// One drawn shape before scaling: its geometry, the genus it is built to have, and
/// whether it is open at the top.
pub struct Draw {
    /// What to mesh.
    pub geometry: Geometry,
    /// Genus by construction.
    pub genus: usize,
    /// Open (a vessel's rim).
    pub open_top: bool,
    /// A short description of the variant drawn (e.g. "chair", "letter E").
    pub variant: String,
}

fn implicit(field: Field, half: Vector3<f64>, detail: f64, genus: usize, variant: &str) -> Draw {
    let pad = Vector3::repeat(0.1);
    Draw {
        geometry: Geometry::Implicit {
            field,
            lo: Point3::from(-half - pad),
            hi: Point3::from(half + pad),
            detail,
        },
        genus,
        open_top: false,
        variant: variant.to_string(),
    }
}

fn u(rng: &mut XorShiftRng, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..hi)
}

fn unit(rng: &mut XorShiftRng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(u(rng, -1.0, 1.0), u(rng, -1.0, 1.0), u(rng, -1.0, 1.0));
        let n = v.norm();
        if n > 0.2 && n <= 1.0 {
            return v / n;
        }
    }
}

fn rotation(rng: &mut XorShiftRng) -> Rotation3<f64> {
    Rotation3::from_axis_angle(
        &Unit::new_normalize(unit(rng)),
        u(rng, 0.0, std::f64::consts::TAU),
    )
}

/// Draw variant `k` of `family`.
pub fn draw(family: Family, k: usize, rng: &mut XorShiftRng) -> Draw {
    match family {
        Family::Blob => blob(rng),
        Family::Handle => handle(k, rng),
        Family::Glyph => glyph(k, rng, false),
        Family::RoundGlyph => glyph(k + 2, rng, true),
        Family::Furniture => furniture(k, rng),
        Family::Thin => thin(k, rng),
        Family::Pocket => pocket(k, rng),
        Family::Vessel => vessel_draw(k, rng),
    }
}

/// 3–7 ellipsoids, each grown from an earlier one so that they overlap, blended.
fn blob(rng: &mut XorShiftRng) -> Draw {
    let n = rng.random_range(3..8usize);
    let mut centres = vec![Point3::origin()];
    let mut radii = vec![Vector3::new(
        u(rng, 0.25, 0.4),
        u(rng, 0.2, 0.35),
        u(rng, 0.18, 0.3),
    )];
    for i in 1..n {
        let parent = rng.random_range(0..i);
        let r = Vector3::new(u(rng, 0.1, 0.3), u(rng, 0.1, 0.25), u(rng, 0.08, 0.2));
        let reach = 0.6 * radii[parent].min() + 0.5 * r.min();
        centres.push(centres[parent] + unit(rng) * reach);
        radii.push(r);
    }
    let mut fields = Vec::new();
    for (c, r) in centres.iter().zip(&radii) {
        fields.push(ellipsoid(*c, *r, rotation(rng)));
    }
    let half = centres
        .iter()
        .zip(&radii)
        .fold(Vector3::zeros(), |h: Vector3<f64>, (c, r)| {
            h.sup(&(c.coords.abs() + Vector3::repeat(r.max())))
        });
    let k = u(rng, 0.05, 0.12);
    implicit(smooth_union(fields, k), half, 0.08, 0, "ellipsoids")
}

/// Genus 1–3: tori, a mug, a bone, a double torus, a plate with holes, three rings.
fn handle(k: usize, rng: &mut XorShiftRng) -> Draw {
    let o = Point3::origin();
    match k % 9 {
        0 => {
            let big = u(rng, 0.3, 0.4);
            let r = u(rng, 0.08, 0.15);
            implicit(
                torus(o, unit(rng), big, r),
                Vector3::repeat(0.6),
                r,
                1,
                "torus",
            )
        }
        1 => {
            let body = rounded_box(o, Vector3::new(0.22, 0.22, 0.3), 0.1);
            let handle = torus(
                Point3::new(0.28, 0.0, 0.0),
                Vector3::y(),
                0.17,
                u(rng, 0.04, 0.06),
            );
            implicit(
                smooth_union(vec![body, handle], 0.04),
                Vector3::repeat(0.6),
                0.04,
                1,
                "mug",
            )
        }
        2 => {
            let ring = torus(o, Vector3::z(), 0.3, 0.1);
            let knob = sphere(Point3::new(0.0, 0.32, 0.1), u(rng, 0.1, 0.14));
            implicit(
                smooth_union(vec![ring, knob], 0.05),
                Vector3::repeat(0.6),
                0.1,
                1,
                "ring with a knob",
            )
        }
        3 | 4 => {
            // A bone: a shaft with a ring at each end.
            let len = u(rng, 0.35, 0.45);
            let r = u(rng, 0.05, 0.08);
            let big = u(rng, 0.12, 0.16);
            let fields = vec![
                capsule(
                    Point3::new(-len, 0.0, 0.0),
                    Point3::new(len, 0.0, 0.0),
                    r,
                    r,
                ),
                torus(Point3::new(-len - big, 0.0, 0.0), Vector3::z(), big, r),
                torus(Point3::new(len + big, 0.0, 0.0), Vector3::z(), big, r),
            ];
            implicit(
                smooth_union(fields, 0.04),
                Vector3::new(0.9, 0.4, 0.3),
                r,
                2,
                "bone",
            )
        }
        5 => {
            let big = u(rng, 0.2, 0.25);
            let r = u(rng, 0.07, 0.1);
            let fields = vec![
                torus(Point3::new(-big - 0.5 * r, 0.0, 0.0), Vector3::z(), big, r),
                torus(Point3::new(big + 0.5 * r, 0.0, 0.0), Vector3::z(), big, r),
            ];
            implicit(
                smooth_union(fields, 0.05),
                Vector3::new(0.8, 0.4, 0.3),
                r,
                2,
                "double torus",
            )
        }
        6 | 7 => {
            let holes = 2 + (k % 9 - 6);
            let a = 0.45;
            let g = glyphs::plate(a, u(rng, 0.2, 0.26), holes, u(rng, 0.06, 0.08), 64);
            let field = rounded_extrusion(g.region, u(rng, 0.12, 0.2), 0.04);
            implicit(
                field,
                Vector3::new(0.5, 0.3, 0.15),
                0.05,
                holes,
                "plate with holes",
            )
        }
        _ => {
            let r = u(rng, 0.06, 0.08);
            let fields = (0..3)
                .map(|i| {
                    let t = std::f64::consts::TAU * i as f64 / 3.0;
                    torus(
                        Point3::new(0.26 * t.cos(), 0.26 * t.sin(), 0.0),
                        Vector3::z(),
                        0.2,
                        r,
                    )
                })
                .collect();
            implicit(
                smooth_union(fields, 0.04),
                Vector3::new(0.6, 0.6, 0.2),
                r,
                3,
                "three rings",
            )
        }
    }
}

/// The glyph for variant `k`, about a metre high.
fn glyph_outline(k: usize, rng: &mut XorShiftRng) -> (Glyph, String) {
    let w = u(rng, 0.18, 0.28);
    let (wd, ht) = (u(rng, 0.6, 0.85), 1.0);
    match k % 10 {
        i @ 0..=5 => {
            let c = ['L', 'T', 'E', 'H', 'U', 'Z'][i];
            (glyphs::letter(c, wd, ht, w), format!("letter {c}"))
        }
        6 => {
            let points = rng.random_range(5..8usize);
            (
                glyphs::star(points, 0.5, u(rng, 0.45, 0.6)),
                format!("{points}-point star"),
            )
        }
        7 => (glyphs::cross(0.5, w), "cross".to_string()),
        8 => (glyphs::arrow(1.0, w, 2.2 * w), "arrow".to_string()),
        _ => (
            glyphs::arc(0.38, w, u(rng, 0.8, 1.4), 40),
            "letter C".to_string(),
        ),
    }
}

/// An extruded glyph, sharp-edged (an exact prism) or rounded (an implicit offset).
fn glyph(k: usize, rng: &mut XorShiftRng, rounded: bool) -> Draw {
    let (g, name) = glyph_outline(k, rng);
    let thick = u(rng, 0.2, 0.32);
    if rounded {
        let r = u(rng, 0.35, 0.45) * thick;
        let field = rounded_extrusion(g.region.clone(), thick, r);
        let mut d = implicit(
            field,
            Vector3::new(0.0, 0.0, 0.5 * thick),
            0.06,
            g.genus,
            &format!("{name}, rounded"),
        );
        if let Geometry::Implicit { lo, hi, .. } = &mut d.geometry {
            for q in g.region.loops.iter().flatten() {
                for k in 0..2 {
                    lo[k] = lo[k].min(q[k] - 0.1);
                    hi[k] = hi[k].max(q[k] + 0.1);
                }
            }
        }
        d
    } else {
        Draw {
            geometry: Geometry::Mesh(prism(&g.region, thick).expect("glyph outlines are simple")),
            genus: g.genus,
            open_top: false,
            variant: name,
        }
    }
}

/// Flat-faced furniture and boxes from axis-aligned boxes.
fn furniture(k: usize, rng: &mut XorShiftRng) -> Draw {
    let t = u(rng, 0.04, 0.07);
    let l = u(rng, 0.05, 0.08);
    let (w, d) = (u(rng, 0.45, 0.6), u(rng, 0.4, 0.55));
    let legs = |boxes: &mut Vec<Cuboid>, w: f64, d: f64, h: f64| {
        for (x, y) in [(0.0, 0.0), (w - l, 0.0), (0.0, d - l), (w - l, d - l)] {
            boxes.push(Cuboid::add([x, y, 0.0], [x + l, y + l, h]));
        }
    };
    let (boxes, genus, name): (Vec<Cuboid>, usize, &str) = match k % 9 {
        0 | 1 => {
            let h = u(rng, 0.4, 0.5);
            let mut b = vec![Cuboid::add([0.0, 0.0, h], [w, d, h + t])];
            legs(&mut b, w, d, h);
            b.push(Cuboid::add(
                [0.0, d - t, h + t],
                [w, d, h + t + u(rng, 0.35, 0.5)],
            ));
            (b, 0, "chair")
        }
        2 => {
            let h = u(rng, 0.45, 0.6);
            let mut b = vec![Cuboid::add([0.0, 0.0, h], [w, d, h + t])];
            legs(&mut b, w, d, h);
            let z = u(rng, 0.12, 0.2);
            b.push(Cuboid::add([l, 0.0, z], [w - l, l, z + l]));
            b.push(Cuboid::add([l, d - l, z], [w - l, d, z + l]));
            (b, 2, "stool with stretchers")
        }
        3 => {
            let (w, d, h) = (u(rng, 0.8, 1.0), u(rng, 0.5, 0.7), u(rng, 0.55, 0.7));
            let mut b = vec![Cuboid::add([0.0, 0.0, h], [w, d, h + t])];
            legs(&mut b, w, d, h);
            (b, 0, "table")
        }
        4 => {
            let (w, h) = (u(rng, 0.8, 1.0), u(rng, 0.35, 0.45));
            let win = u(rng, 0.1, 0.15);
            let b = vec![
                Cuboid::add([0.0, 0.0, h], [w, d, h + t]),
                Cuboid::add([0.0, 0.0, 0.0], [t, d, h]),
                Cuboid::add([w - t, 0.0, 0.0], [w, d, h]),
                Cuboid::cut([-0.1, win, win], [w + 0.1, d - win, h - win]),
            ];
            (b, 2, "bench with windowed ends")
        }
        5 => {
            let (w, h) = (u(rng, 0.4, 0.55), u(rng, 0.3, 0.45));
            let b = vec![
                Cuboid::add([0.0, 0.0, 0.0], [w, d, h]),
                Cuboid::cut([t, -0.1, t], [w - t, d + 0.1, h - t]),
            ];
            (b, 1, "open frame")
        }
        6 => {
            let (w, h) = (u(rng, 0.5, 0.7), u(rng, 0.6, 0.9));
            let mut b = vec![Cuboid::add([0.0, 0.0, 0.0], [w, d, h])];
            let rows = 3;
            let cell = (h - t * (rows as f64 + 1.0)) / rows as f64;
            for r in 0..rows {
                let z = t + r as f64 * (cell + t);
                b.push(Cuboid::cut([t, -0.1, z], [w - t, d - t, z + cell]));
            }
            (b, 0, "shelf with pockets")
        }
        7 => {
            let (w, h) = (u(rng, 0.45, 0.6), u(rng, 0.35, 0.45));
            let o = u(rng, 0.1, 0.14);
            let b = vec![
                Cuboid::add([0.0, 0.0, 0.0], [w, d, h]),
                Cuboid::cut(
                    [-0.1, 0.5 * d - o, 0.5 * h - o],
                    [w + 0.1, 0.5 * d + o, 0.5 * h + o],
                ),
                Cuboid::cut(
                    [0.5 * w - o, -0.1, 0.5 * h - o],
                    [0.5 * w + o, d + 0.1, 0.5 * h + o],
                ),
            ];
            (b, 3, "box with crossing openings")
        }
        _ => {
            let (w, h) = (u(rng, 0.5, 0.7), u(rng, 0.15, 0.25));
            let b = vec![
                Cuboid::add([0.0, 0.0, 0.0], [w, d, h]),
                Cuboid::cut([t, t, t], [w - t, d - t, h + 0.1]),
            ];
            (b, 0, "tray")
        }
    };
    Draw {
        geometry: Geometry::Mesh(surface(&boxes)),
        genus,
        open_top: false,
        variant: name.to_string(),
    }
}

/// A chain of capsules along the points of `path`, its radius tapering from `r0` to `r1`.
fn chain(path: &[Point3<f64>], r0: f64, r1: f64) -> Vec<Field> {
    let n = path.len() - 1;
    (0..n)
        .map(|i| {
            let ra = r0 + (r1 - r0) * i as f64 / n as f64;
            let rb = r0 + (r1 - r0) * (i + 1) as f64 / n as f64;
            capsule(path[i], path[i + 1], ra, rb)
        })
        .collect()
}

/// A body with arms, horns or a tail: thin tapered limbs blended onto an ellipsoid.
fn thin(k: usize, rng: &mut XorShiftRng) -> Draw {
    let body_r = Vector3::new(u(rng, 0.25, 0.32), u(rng, 0.16, 0.22), u(rng, 0.16, 0.22));
    let mut fields = vec![ellipsoid(Point3::origin(), body_r, Rotation3::identity())];
    let r = u(rng, 0.035, 0.055);
    let name = match k % 4 {
        0 => {
            // Two arms reaching out and up.
            for s in [-1.0, 1.0] {
                let a = Point3::new(0.0, s * 0.8 * body_r.y, 0.3 * body_r.z);
                let b =
                    a + Vector3::new(u(rng, -0.1, 0.1), s * u(rng, 0.2, 0.3), u(rng, 0.0, 0.15));
                let c = b + Vector3::new(u(rng, -0.05, 0.1), s * 0.05, u(rng, 0.15, 0.25));
                fields.extend(chain(&[a, b, c], 1.3 * r, r));
            }
            "arms"
        }
        1 => {
            // Two horns curving up and out from the head end.
            for s in [-1.0, 1.0] {
                let sweep = u(rng, 0.8, 1.3);
                let path: Vec<Point3<f64>> = (0..6)
                    .map(|i| {
                        let t = i as f64 / 5.0 * sweep;
                        Point3::new(
                            0.8 * body_r.x + 0.25 * t.sin(),
                            s * (0.3 * body_r.y + 0.12 * t),
                            0.5 * body_r.z + 0.25 * (1.0 - t.cos()) + 0.05 * t,
                        )
                    })
                    .collect();
                fields.extend(chain(&path, 1.5 * r, 0.6 * r));
            }
            "horns"
        }
        2 => {
            // A long tail curling behind.
            let curl = u(rng, 1.5, 3.0);
            let path: Vec<Point3<f64>> = (0..9)
                .map(|i| {
                    let t = i as f64 / 8.0;
                    let a = curl * t;
                    Point3::new(
                        -0.8 * body_r.x - 0.4 * t,
                        0.15 * a.sin(),
                        0.3 * t * t + 0.05 * a.cos(),
                    )
                })
                .collect();
            fields.extend(chain(&path, 1.6 * r, 0.7 * r));
            "tail"
        }
        _ => {
            // Four legs, a neck and a head: an animal figure.
            for (x, y) in [(0.6, 0.6), (0.6, -0.6), (-0.6, 0.6), (-0.6, -0.6)] {
                let a = Point3::new(x * body_r.x, y * body_r.y, -0.3 * body_r.z);
                let b = Point3::new(
                    x * body_r.x * 1.1,
                    y * body_r.y * 1.1,
                    -body_r.z - u(rng, 0.2, 0.3),
                );
                fields.extend(chain(&[a, b], 1.4 * r, 1.1 * r));
            }
            let neck = Point3::new(0.8 * body_r.x, 0.0, 0.4 * body_r.z);
            let head = neck + Vector3::new(0.15, 0.0, u(rng, 0.15, 0.25));
            fields.extend(chain(&[neck, head], 1.6 * r, 1.3 * r));
            fields.push(sphere(head, u(rng, 0.08, 0.1)));
            "animal"
        }
    };
    implicit(smooth_union(fields, 0.03), Vector3::repeat(0.8), r, 0, name)
}

/// A smooth solid with 1–4 pockets pressed in (blended sphere cuts), or bent.
fn pocket(k: usize, rng: &mut XorShiftRng) -> Draw {
    let o = Point3::origin();
    let (base, half, name): (Field, Vector3<f64>, &str) = match k % 3 {
        0 => {
            let r = Vector3::new(u(rng, 0.4, 0.5), u(rng, 0.3, 0.4), u(rng, 0.25, 0.32));
            (
                ellipsoid(o, r, Rotation3::identity()),
                r,
                "ellipsoid with pockets",
            )
        }
        1 => {
            let h = Vector3::new(u(rng, 0.35, 0.45), u(rng, 0.28, 0.35), u(rng, 0.22, 0.3));
            (
                rounded_box(o, h, u(rng, 0.06, 0.12)),
                h,
                "rounded box with pockets",
            )
        }
        _ => {
            let bend = u(rng, 0.6, 1.1);
            let path: Vec<Point3<f64>> = (0..7)
                .map(|i| {
                    let t = -bend + 2.0 * bend * i as f64 / 6.0;
                    Point3::new(0.45 * t.sin(), 0.45 * (1.0 - t.cos()) - 0.2, 0.0)
                })
                .collect();
            let r = u(rng, 0.18, 0.24);
            (
                smooth_union(chain(&path, r, r), 0.05),
                Vector3::new(0.7, 0.6, 0.3),
                "kidney",
            )
        }
    };
    let pockets = rng.random_range(1..5usize);
    let mut cuts = Vec::new();
    for _ in 0..pockets {
        let dir = unit(rng);
        let pr = u(rng, 0.1, 0.16);
        // On the surface of the base along dir, pushed out so the pocket is shallow.
        let mut t = 0.0;
        while base(&(o + dir * t)) < 0.0 {
            t += 0.005;
        }
        cuts.push(sphere(o + dir * (t + 0.55 * pr), pr));
    }
    implicit(difference(base, union(cuts), 0.04), half, 0.06, 0, name)
}

/// An open-top vessel: a pot, vase, bowl or square planter, its rim the opening.
fn vessel_draw(k: usize, rng: &mut XorShiftRng) -> Draw {
    let rb = u(rng, 0.18, 0.3);
    let h = u(rng, 0.5, 0.9);
    let (top, bulge, name) = match k % 4 {
        0 => (u(rng, 0.25, 0.4), u(rng, 0.0, 0.05), "pot"),
        1 => (u(rng, 0.12, 0.18), u(rng, 0.12, 0.2), "vase"),
        2 => (u(rng, 0.45, 0.55), u(rng, 0.0, 0.04), "bowl"),
        _ => (rb * 1.1, 0.0, "planter"),
    };
    let h = if name == "bowl" { 0.5 * h } else { h };
    let section = match k % 4 {
        1 => Section::Lobed {
            k: rng.random_range(4..7),
            a: u(rng, 0.05, 0.12),
        },
        3 => Section::Square {
            n: u(rng, 4.0, 8.0),
        },
        _ => Section::Round,
    };
    let mut profile: Vec<(f64, f64)> = (0..6).map(|i| (rb * i as f64 / 6.0, 0.0)).collect();
    let rings = 24;
    for j in 0..=rings {
        let s = j as f64 / rings as f64;
        let rho = rb + (top - rb) * s + bulge * (std::f64::consts::PI * s).sin();
        profile.push((rho, h * s + 0.02 * (1.0 - (1.0 - s).powi(8))));
    }
    Draw {
        geometry: Geometry::Mesh(vessel(&profile, section, 64)),
        genus: 0,
        open_top: true,
        variant: name.to_string(),
    }
}
