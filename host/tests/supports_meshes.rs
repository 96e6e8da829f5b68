//! Support placement on the supplied meshes (scaled to 0.5 m, hung along +z,
//! fabric cut as the target): prints the deviation with and without supports and
//! checks that placement never makes a converged design worse.

use formwork::mesh::intake::{self, LoadOptions};
use formwork::physics::rest::rest_from_surface;
use formwork::physics::{top_vertices, Hydrostatic, Load, Material, Model, STANDARD_GRAVITY};
use formwork::supports::{place_supports, Cast, EquilibriumOnly, SupportOptions};
use nalgebra::{Unit, Vector3};

mod meshes_support;
use meshes_support::meshes;

#[test]
fn placement_on_supplied_meshes_never_worsens_a_converged_design() {
    let Some(dir) = meshes() else { return };
    for name in ["eight.off", "hand.off"] {
        let opts = LoadOptions {
            size: Some(0.5),
            ..LoadOptions::default()
        };
        let target = intake::load(&dir.join(name), &opts).unwrap().mesh;
        let up = Vector3::z();
        let rest = rest_from_surface(&target.positions, &target.faces, &Vector3::x());
        let top = top_vertices(&target.positions, &up, 0.02 * target.diag());
        let mut model = Model::new(
            &target.positions,
            target.faces.clone(),
            rest,
            &Material::cotton(),
            &top,
        )
        .unwrap();
        let fill_level = top
            .iter()
            .map(|&v| target.positions[v].z)
            .fold(f64::NEG_INFINITY, f64::max);
        model
            .set_load(Load::Hydrostatic(Hydrostatic {
                density: 1800.0,
                gravity: STANDARD_GRAVITY,
                up,
                fill_level,
            }))
            .unwrap();
        let cast = Cast::new(model, target, Unit::new_normalize(up)).unwrap();
        let p = place_supports(
            &cast,
            &SupportOptions::default(),
            &mut EquilibriumOnly::default(),
        )
        .unwrap();
        let f = p.figures(&cast);
        eprintln!(
            "{name}: {} vertices; RMS {:.2} → {:.2} mm, max {:.2} → {:.2} mm; {} planes, {} strings, {} cables; converged {} → {}",
            cast.target.positions.len(),
            f.rms_unsupported_m * 1e3,
            f.rms_supported_m * 1e3,
            f.max_unsupported_m * 1e3,
            f.max_supported_m * 1e3,
            f.planes.len(),
            f.strings.len(),
            f.cables.len(),
            p.unsupported.equilibrium.converged,
            p.supported.equilibrium.converged
        );
        if p.unsupported.equilibrium.converged {
            assert!(p.supported.equilibrium.converged, "{name}");
            assert!(
                p.supported.deviation.sum_sq_m2 <= p.unsupported.deviation.sum_sq_m2,
                "{name}"
            );
        }
    }
}
