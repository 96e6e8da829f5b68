//! Flat panels sewn together and inflated from a flat start: two square cotton
//! panels lying on each other, joined along their border, under pressure —
//! under both membrane laws. The tension field lets the seam region crimp, as
//! an inextensible bag does, and its volume lands in the known bounds of the
//! "teabag problem" for a square bag of side s: 0.19 s³ (Robin's estimate)
//! to 0.217 s³ (Kepert's upper bound).

use formwork::mesh::primitives::grid_square;
use formwork::physics::{boundary_vertices, Load, Material, MembraneModel, Model, Pressure};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::Vector2;

#[test]
fn sewn_flat_panels_inflate_from_a_flat_start() {
    for law in [MembraneModel::StVK, MembraneModel::TensionField] {
        pillow(law);
    }
}

fn pillow(law: MembraneModel) {
    let (side, n) = (0.3, 12);
    let g = grid_square(side, n);
    let nv = g.positions.len();
    let border = boundary_vertices(nv, &g.faces);
    // The bottom panel: the same grid with its own interior vertices, sharing
    // the border (the seam), faces reversed so its normal points down.
    let mut pos = g.positions.clone();
    let map: Vec<usize> = (0..nv)
        .map(|v| {
            if border.contains(&v) {
                v
            } else {
                pos.push(g.positions[v]);
                pos.len() - 1
            }
        })
        .collect();
    let mut faces = g.faces.clone();
    let mut rest: Vec<[Vector2<f64>; 3]> = g
        .faces
        .iter()
        .map(|f| f.map(|v| g.positions[v].xy().coords))
        .collect();
    for f in &g.faces {
        faces.push([map[f[0]], map[f[2]], map[f[1]]]);
        // Seen from below the panel is mirrored: x ↦ −x keeps it counter-clockwise.
        rest.push([f[0], f[2], f[1]].map(|v| Vector2::new(-g.positions[v].x, g.positions[v].y)));
    }
    let mut m = Model::new_floating(&pos, faces, rest, &Material::cotton()).unwrap();
    m.set_membrane_model(law);
    m.set_load(Load::Pressure(Pressure {
        pressure_pa: 2000.0,
    }))
    .unwrap();
    let eq = Solver::new(&m)
        .unwrap()
        .solve(&m, &pos, &NewtonParams::default())
        .unwrap();
    let top = eq
        .positions
        .iter()
        .map(|p| p.z)
        .fold(f64::NEG_INFINITY, f64::max);
    let bottom = eq
        .positions
        .iter()
        .map(|p| p.z)
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "pillow ({}): residual {:.2e}, {} iterations, {} factorizations, thickness {:.4} m, volume {:.4e} m³",
        law.name(),
        eq.residual_rel,
        eq.stats.iterations,
        eq.stats.factorizations,
        top - bottom,
        m.volume(&eq.positions)
    );
    assert!(
        eq.converged && eq.residual_rel <= 1e-8,
        "residual {}",
        eq.residual_rel
    );
    // A nearly inextensible square pillow inflates to a third to a half of its
    // side (the cross-section tends to circular arcs of the panel's width).
    assert!(
        top - bottom > 0.25 * side && top - bottom < 0.55 * side,
        "thickness {}",
        top - bottom
    );
    let v = m.volume(&eq.positions) / side.powi(3);
    if law == MembraneModel::TensionField {
        assert!((0.19..0.217).contains(&v), "volume {v} s³");
    } else {
        // Compression stiffness keeps the seam from crimping: less volume.
        assert!(v < 0.19, "volume {v} s³");
    }
    // Floating: it may drift rigidly, so judge against the seam's own plane.
    let seam = border.iter().map(|&v| eq.positions[v].z).sum::<f64>() / border.len() as f64;
    let centre = (n / 2) * (n + 1) + n / 2;
    assert!(
        eq.positions[centre].z > seam + 0.1 * side
            && eq.positions[map[centre]].z < seam - 0.1 * side
    );
}
