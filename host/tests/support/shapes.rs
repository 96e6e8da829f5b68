//! Procedural test shapes for support placement and the cast around them:
//! closed voxel solids (a slab on legs, a post with an overhanging arm) and an
//! hourglass with a neck; the cast of a shape hung as cut; options for one kind of
//! support.
#![allow(dead_code)]

use std::collections::HashMap;

use formwork::mesh::primitives::cylinder;
use formwork::mesh::TriMesh;
use formwork::physics::rest::rest_from_surface;
use formwork::physics::{top_vertices, Hydrostatic, Load, Material, Model, STANDARD_GRAVITY};
use formwork::supports::{Cast, Kind, SupportFigures, SupportOptions};
use nalgebra::{Point3, Unit, Vector3};

/// Plaster density, kg/m³ (the paper's calibration plaster).
pub const PLASTER: f64 = 1130.0;

/// The cast of `target` cut flat triangle by triangle (rest = target), cotton,
/// hung along +z from the vertices within `band` (m) of its top and filled to the
/// top with a liquid of `density` (kg/m³).
pub fn hung_cast(target: TriMesh, band: f64, density: f64) -> Cast {
    let up = Vector3::z();
    let rest = rest_from_surface(&target.positions, &target.faces, &Vector3::x());
    let top = top_vertices(&target.positions, &up, band);
    let mut model = Model::new(
        &target.positions,
        target.faces.clone(),
        rest,
        &Material::cotton(),
        &top,
    )
    .unwrap();
    let fill_level = target
        .positions
        .iter()
        .map(|p| p.z)
        .fold(f64::NEG_INFINITY, f64::max);
    model
        .set_load(Load::Hydrostatic(Hydrostatic {
            density,
            gravity: STANDARD_GRAVITY,
            up,
            fill_level,
        }))
        .unwrap();
    Cast::new(model, target, Unit::new_normalize(up)).unwrap()
}

/// "RMS a → b mm, max c → d mm; p planes, s strings, c cables": the deviation
/// without and with the supports `f` reports, and how many of each it placed.
pub fn summary(f: &SupportFigures) -> String {
    format!(
        "RMS {:.2} → {:.2} mm, max {:.2} → {:.2} mm; {} planes, {} strings, {} cables",
        f.rms_unsupported_m * 1e3,
        f.rms_supported_m * 1e3,
        f.max_unsupported_m * 1e3,
        f.max_supported_m * 1e3,
        f.planes.len(),
        f.strings.len(),
        f.cables.len(),
    )
}

/// Default support options with only `kind` enabled.
pub fn only(kind: Kind) -> SupportOptions {
    SupportOptions {
        planes: kind == Kind::Plane,
        strings: kind == Kind::String,
        cables: kind == Kind::Cable,
        ..SupportOptions::default()
    }
}

/// The closed surface of a union of unit cells `cells` (no two cells may touch
/// only along an edge or a corner), cell size `size` (m), each cell face split
/// into `n`×`n` squares of two triangles, outward counter-clockwise.
pub fn voxels(cells: &[[i64; 3]], size: f64, n: i64) -> TriMesh {
    let filled: std::collections::HashSet<[i64; 3]> = cells.iter().copied().collect();
    let mut index: HashMap<[i64; 3], usize> = HashMap::new();
    let mut positions = Vec::new();
    let mut vertex = |g: [i64; 3]| {
        *index.entry(g).or_insert_with(|| {
            positions.push(Point3::new(g[0] as f64, g[1] as f64, g[2] as f64) * (size / n as f64));
            positions.len() - 1
        })
    };
    let mut faces = Vec::new();
    for c in cells {
        for axis in 0..3 {
            for sign in [-1i64, 1] {
                let mut nb = *c;
                nb[axis] += sign;
                if filled.contains(&nb) {
                    continue;
                }
                let (b, t) = ((axis + 1) % 3, (axis + 2) % 3);
                for u in 0..n {
                    for v in 0..n {
                        let corner = |du: i64, dv: i64| {
                            let mut g = [c[0] * n, c[1] * n, c[2] * n];
                            g[axis] += if sign > 0 { n } else { 0 };
                            g[b] += u + du;
                            g[t] += v + dv;
                            g
                        };
                        let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
                            .map(&mut vertex);
                        if sign > 0 {
                            faces.push([q[0], q[1], q[2]]);
                            faces.push([q[0], q[2], q[3]]);
                        } else {
                            faces.push([q[0], q[2], q[1]]);
                            faces.push([q[0], q[3], q[2]]);
                        }
                    }
                }
            }
        }
    }
    TriMesh::new(positions, faces)
}

/// A 6×6-cell slab one cell thick on four legs three cells long, set in from
/// the edges; 0.5 m wide.
pub fn slab_on_legs() -> TriMesh {
    let mut cells = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            cells.push([i, j, 3]);
        }
    }
    for (i, j) in [(1, 1), (4, 1), (1, 4), (4, 4)] {
        for k in 0..3 {
            cells.push([i, j, k]);
        }
    }
    voxels(&cells, 0.5 / 6.0, 2)
}

/// A post six cells high with an arm three cells long sticking out sideways at
/// mid-height; 0.5 m high.
pub fn post_with_arm() -> TriMesh {
    let mut cells: Vec<[i64; 3]> = (0..6).map(|k| [0, 0, k]).collect();
    for i in 1..4 {
        cells.push([i, 0, 3]);
    }
    voxels(&cells, 0.5 / 6.0, 3)
}

/// An upright hourglass 0.5 m high, radius 0.1 m with a neck narrowed by
/// `depth` (0.55: to 45 %) at z = −0.08 m, a third of its height; flat capped ends.
pub fn hourglass(depth: f64) -> TriMesh {
    let mut m = cylinder(0.1, 0.5, 32, 30, true);
    for p in &mut m.positions {
        let f = 1.0 - depth * (-((p.z + 0.08) / 0.05).powi(2)).exp();
        p.x *= f;
        p.y *= f;
    }
    m
}
