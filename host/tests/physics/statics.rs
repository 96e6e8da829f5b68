//! The statics of the target (tension-only membrane balance) against closed forms.
//!
//! **Filled sphere hung from its top** (radius R, polar angle β from the bottom pole,
//! c = cos β, fill head H = ηR above the top). The part below the parallel β carries
//! its liquid and the pressure on its cut, so the meridional resultant is
//! N_m = ρgR²·[(1 − c)(2 + c)/(6(1 + c)) + (1 + c)/2] + ρgRH/2, and the normal balance
//! p = (N_m + N_h)/R with p = ρg(R(1 + c) + H) leaves the hoop resultant
//! N_h = ρgR²·(1 + 7c + 4c²)/(6(1 + c)) + ρgRH/2. It is negative (no tension holds the
//! shape) where 4c² + (7 + 3η)c + (1 + 3η) < 0: above the height fraction
//! (1 − c*)/2 with c* the larger root, 0.578 for η = 0, rising with η, and nowhere
//! below a parallel c_f once η ≥ −(1 + 7c_f + 4c_f²)/(3(1 + c_f)).
//!
//! **Vertical capped cylinder hung from its top cap** (radius R). The wall carries
//! N_h = pR around and the weight below in N_z ≥ 0 along: balanced. The flat bottom
//! has no curvature: none of its pressure can be carried in its plane.

use formwork::design::stability::suspension_set;
use formwork::mesh::primitives::icosphere;
use formwork::mesh::TriMesh;
use formwork::physics::statics::{hanging_load, principal};
use formwork::physics::{solve_statics, Statics, StaticsParams, STANDARD_GRAVITY};
use nalgebra::{Point3, Unit, Vector3};
use std::f64::consts::TAU;

const RHO: f64 = 1800.0;

fn hang(mesh: &TriMesh, head: f64) -> Statics {
    let up = Unit::new_normalize(Vector3::z());
    let held = suspension_set(&mesh.positions, &up, 0.02 * mesh.diag());
    let load = hanging_load(mesh, &held, &up, RHO, STANDARD_GRAVITY, head);
    let s = solve_statics(mesh, &held, &load, head, &StaticsParams::default()).unwrap();
    assert!(s.solver.equilibrium_residual < 1e-6, "{:?}", s.solver);
    assert!(s.solver.cone_violation > -1e-6, "{:?}", s.solver);
    assert!(s.solver.primal_residual < 1e-6, "{:?}", s.solver);
    s
}

/// The larger root c* of 4c² + (7 + 3η)c + (1 + 3η): the hoop resultant is negative for c < c*.
fn sphere_hoop_root(eta: f64) -> f64 {
    let b = 7.0 + 3.0 * eta;
    (-b + (b * b - 16.0 * (1.0 + 3.0 * eta)).sqrt()) / 8.0
}

/// The head ratio η that makes the hoop resultant non-negative down from parallel c.
fn sphere_head_to_balance(c: f64) -> f64 {
    -(1.0 + 7.0 * c + 4.0 * c * c) / (3.0 * (1.0 + c))
}

/// Height fraction of the lowest unbalanced vertex and the share of free area above
/// `from` that is unbalanced.
fn lowest_unbalanced(mesh: &TriMesh, s: &Statics, r: f64, from: f64) -> (f64, f64) {
    let flagged = s.unbalanced(&StaticsParams::default());
    let height = |v: usize| (mesh.positions[v].z + r) / (2.0 * r);
    let lowest = (0..flagged.len())
        .filter(|&v| flagged[v])
        .map(height)
        .fold(f64::INFINITY, f64::min);
    let above = |v: &usize| !s.held[*v] && height(*v) >= from;
    let area: f64 = (0..flagged.len())
        .filter(above)
        .map(|v| s.vertex_area[v])
        .sum();
    let hit: f64 = (0..flagged.len())
        .filter(above)
        .filter(|&v| flagged[v])
        .map(|v| s.vertex_area[v])
        .sum();
    (lowest, if area > 0.0 { hit / area } else { 0.0 })
}

#[test]
fn sphere_hung_from_its_top_is_unbalanced_above_58_percent_of_its_height() {
    let r = 0.25;
    let mesh = icosphere(r, 3);
    let s = hang(&mesh, 0.0);
    let bound = (1.0 - sphere_hoop_root(0.0)) / 2.0;
    assert!((bound - 0.578).abs() < 1e-3, "{bound}");
    let (lowest, share) = lowest_unbalanced(&mesh, &s, r, bound + 0.08);
    assert!(
        (lowest - bound).abs() < 0.05,
        "lowest unbalanced vertex at {lowest:.3} of the height, closed form {bound:.3}"
    );
    assert!(
        share > 0.75,
        "only {share:.2} of the area above the bound is unbalanced"
    );
    let fig = s.figures(&StaticsParams::default());
    assert!(fig.unbalanced_load_fraction > 0.05, "{fig:?}");
}

#[test]
fn sphere_unbalanced_cap_shrinks_and_vanishes_as_the_fill_head_grows() {
    let r = 0.25;
    let mesh = icosphere(r, 3);
    let mut last_area = f64::INFINITY;
    for eta in [0.0, 0.4, 2.0] {
        let s = hang(&mesh, eta * r);
        let bound = (1.0 - sphere_hoop_root(eta)) / 2.0;
        let (lowest, _) = lowest_unbalanced(&mesh, &s, r, 1.0);
        assert!(
            (lowest - bound).abs() < 0.05,
            "η = {eta}: lowest unbalanced vertex at {lowest:.3}, closed form {bound:.3}"
        );
        let area = s
            .figures(&StaticsParams::default())
            .unbalanced_area_fraction;
        assert!(
            area < last_area,
            "η = {eta}: unbalanced area {area} did not shrink"
        );
        last_area = area;
    }
    // The highest free parallel sets the head that balances everything.
    let probe = hang(&mesh, 0.0);
    let c_free = (0..mesh.positions.len())
        .filter(|&v| !probe.held[v])
        .map(|v| -mesh.positions[v].z / r)
        .fold(f64::INFINITY, f64::min);
    let eta = sphere_head_to_balance(c_free);
    let s = hang(&mesh, 1.2 * eta * r);
    let fig = s.figures(&StaticsParams::default());
    assert_eq!(fig.unbalanced_area_fraction, 0.0, "{fig:?}");
    assert!(fig.unbalanced_load_fraction < 1e-6, "{fig:?}");
}

/// A capped cylinder along z from z = −h/2 to h/2 whose caps are rings of
/// vertices around a centre (so that the flat bottom has interior vertices).
fn ringed_cylinder(
    radius: f64,
    height: f64,
    segments: usize,
    rings: usize,
    cap_rings: usize,
) -> TriMesh {
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    let ring = |positions: &mut Vec<Point3<f64>>, rad: f64, z: f64| {
        let start = positions.len();
        for j in 0..segments {
            let th = TAU * j as f64 / segments as f64;
            positions.push(Point3::new(rad * th.cos(), rad * th.sin(), z));
        }
        start
    };
    // Bottom centre, bottom cap rings, the wall rings, top cap rings, top centre.
    let mut loops = Vec::new();
    for k in 1..=cap_rings {
        loops.push(ring(
            &mut positions,
            radius * k as f64 / cap_rings as f64,
            -height / 2.0,
        ));
    }
    for k in 1..rings {
        loops.push(ring(
            &mut positions,
            radius,
            height * (k as f64 / rings as f64 - 0.5),
        ));
    }
    for k in (1..=cap_rings).rev() {
        loops.push(ring(
            &mut positions,
            radius * k as f64 / cap_rings as f64,
            height / 2.0,
        ));
    }
    let (bottom, top) = (positions.len(), positions.len() + 1);
    positions.push(Point3::new(0.0, 0.0, -height / 2.0));
    positions.push(Point3::new(0.0, 0.0, height / 2.0));
    let at = |start: usize, j: usize| start + j % segments;
    for j in 0..segments {
        faces.push([bottom, at(loops[0], j + 1), at(loops[0], j)]);
        let last = loops[loops.len() - 1];
        faces.push([top, at(last, j), at(last, j + 1)]);
    }
    // Consecutive loops run from the bottom centre outwards, up the wall and in to
    // the top centre: the outward normal is on the left of (next loop − loop) × around.
    for w in loops.windows(2) {
        let (a0, a1) = (w[0], w[1]);
        for j in 0..segments {
            faces.push([at(a0, j), at(a0, j + 1), at(a1, j + 1)]);
            faces.push([at(a0, j), at(a1, j + 1), at(a1, j)]);
        }
    }
    TriMesh::new(positions, faces)
}

#[test]
fn capped_cylinder_balances_its_walls_and_not_its_flat_bottom() {
    let (r, h) = (0.15, 0.4);
    let mesh = ringed_cylinder(r, h, 32, 16, 6);
    assert!(mesh.volume() > 0.0, "outward orientation");
    let s = hang(&mesh, 0.0);
    let u = s.unbalanced_pa();
    let flagged = s.unbalanced(&StaticsParams::default());
    let dz = h / 16.0;
    let mut walls = 0;
    let mut bottoms = 0;
    for v in 0..mesh.positions.len() {
        let p = mesh.positions[v];
        let radial = (p.x * p.x + p.y * p.y).sqrt();
        let on_wall = (radial - r).abs() < 1e-9 && p.z > -h / 2.0 + 1.5 * dz && !s.held[v];
        if on_wall {
            walls += 1;
            assert!(
                !flagged[v],
                "wall vertex {v} at z = {:.3}: {:.1} Pa of {:.1}",
                p.z, u[v], s.pressure[v]
            );
        }
        if (p.z + h / 2.0).abs() < 1e-9 && radial < 0.7 * r {
            bottoms += 1;
            assert!(
                u[v] > 0.5 * s.pressure[v],
                "bottom vertex {v}: {:.1} Pa of {:.1}",
                u[v],
                s.pressure[v]
            );
        }
    }
    assert!(
        walls > 300 && bottoms > 100,
        "{walls} wall and {bottoms} bottom vertices"
    );
    // On the wall the hoop resultant is pR (the larger principal value there).
    let mut checked = 0;
    for (t, face) in mesh.faces.iter().enumerate() {
        let c = face.map(|v| mesh.positions[v]);
        let zc = (c[0].z + c[1].z + c[2].z) / 3.0;
        let on_wall = c
            .iter()
            .all(|p| ((p.x * p.x + p.y * p.y).sqrt() - r).abs() < 1e-9);
        if on_wall && (zc).abs() < h / 4.0 {
            let p = RHO * STANDARD_GRAVITY * (h / 2.0 - zc);
            let hoop = principal(&s.resultants[t])[0];
            assert!(
                (hoop - p * r).abs() < 0.1 * p * r,
                "face {t}: hoop {hoop:.1}, pR {:.1}",
                p * r
            );
            checked += 1;
        }
    }
    assert!(checked > 100);
}
