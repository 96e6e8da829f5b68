//! The clamped square membrane under pressure against a live CalculiX run on
//! the same mesh (M3D3, NLGEOM): centre deflection within 1.5 %.

use crate::support::physics::calculix;
use formwork::mesh::primitives::grid_square;
use formwork::physics::rest::rest_from_flat;
use formwork::physics::{boundary_vertices, Load, Material, Model, Pressure};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::Point3;

const PRESTRETCH: f64 = 1e-5;

#[test]
fn clamped_square_matches_calculix() {
    if !calculix::available("clamped_square_matches_calculix") {
        return;
    }
    let (e, nu, h, p, n) = (1e9, 0.3, 1e-3, 1e3, 20);
    let mesh = grid_square(1.0, n);
    let (x0, faces) = (mesh.positions, mesh.faces);
    let centre = (n / 2) * (n + 1) + n / 2;
    assert!(x0[centre].coords.norm() < 1e-12);
    let border = boundary_vertices(x0.len(), &faces);
    let dir = tempfile::tempdir().unwrap();
    let deck = calculix::square_deck(&x0, &faces, &border, centre, e, nu, h, p, PRESTRETCH);
    let (u_ccx, _) = calculix::run(dir.path(), &deck).unwrap();

    let rest = rest_from_flat(&x0, &faces).unwrap();
    let mat = Material::isotropic("iso", e, nu, h).unwrap();
    let mut model = Model::new(&x0, faces, rest, &mat, &border).unwrap();
    model
        .set_load(Load::Pressure(Pressure { pressure_pa: p }))
        .unwrap();
    // Same boundary condition as the deck: the border stretched in-plane; the
    // interior starts flat.
    let start: Vec<Point3<f64>> = (0..x0.len())
        .map(|v| {
            if model.fixed[v] {
                Point3::from(x0[v].coords * (1.0 + PRESTRETCH))
            } else {
                x0[v]
            }
        })
        .collect();
    let eq = Solver::new(&model)
        .unwrap()
        .solve(&model, &start, &NewtonParams::default())
        .unwrap();
    assert!(eq.converged, "residual {}", eq.residual_rel);
    assert!(eq.residual_rel <= 1e-8);
    let w = eq.positions[centre].z;
    let w_ccx = u_ccx[2].abs();
    let err = (w - w_ccx).abs() / w_ccx;
    eprintln!(
        "clamped square: formwork {:.4} mm ({} iterations, {} factorizations), CalculiX {:.4} mm, rel diff {err:.2e}",
        w * 1e3,
        eq.stats.iterations,
        eq.stats.factorizations,
        w_ccx * 1e3
    );
    assert!(w > 0.0, "bulges along the outward normal");
    assert!(err < 0.015, "formwork {w} m vs CalculiX {w_ccx} m");
}
