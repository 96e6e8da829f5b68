//! Support placement on the supplied meshes (scaled to 0.5 m, hung along +z,
//! fabric cut as the target): prints the deviation with and without supports and
//! checks that placement never makes a converged design worse.

use formwork::mesh::intake::{self, LoadOptions};
use formwork::supports::{place_supports, EquilibriumOnly, SupportOptions};

mod meshes_support;
mod supports_shapes;
use meshes_support::meshes;
use supports_shapes::{hung_cast, summary};

#[test]
fn placement_on_supplied_meshes_never_worsens_a_converged_design() {
    let Some(dir) = meshes() else { return };
    for name in ["eight.off", "hand.off"] {
        let opts = LoadOptions {
            size: Some(0.5),
            ..LoadOptions::default()
        };
        let target = intake::load(&dir.join(name), &opts).unwrap().mesh;
        let band = 0.02 * target.diag();
        let cast = hung_cast(target, band, 1800.0);
        let p = place_supports(
            &cast,
            &SupportOptions::default(),
            &mut EquilibriumOnly::default(),
        )
        .unwrap();
        let f = p.figures(&cast);
        eprintln!(
            "{name}: {} vertices; {}; converged {} → {}",
            cast.target.positions.len(),
            summary(&f),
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
