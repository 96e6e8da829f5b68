//! Support placement on the supplied meshes (scaled to 0.5 m, hung along +z,
//! fabric cut as the target): prints the deviation with and without supports and
//! checks that placement never makes a converged design worse.

use formwork::mesh::intake::{self, LoadOptions};
use formwork::supports::{place_supports, EquilibriumOnly, SupportOptions};

use crate::support::meshes::meshes;
use crate::support::shapes::{hung_cast, summary};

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

/// S_round's faces are flat (the letter is an extruded outline with rounded
/// edges), but the conservative VSA shares each face among many proxies: before
/// the merge in `planar_regions` its largest flat region held 1.1 % of the
/// surface and no plate could qualify (τ_A = 4 %). Now each face comes out whole,
/// less the strip where it runs into the fillet.
#[test]
fn the_flat_faces_of_a_rounded_letter_are_found_whole() {
    let Some(dir) = meshes() else { return };
    let opts = LoadOptions {
        units: formwork::mesh::intake::Units::Mm,
        size: Some(0.5),
        ..LoadOptions::default()
    };
    let loaded = intake::load(&dir.join("S_round.stl"), &opts).unwrap().mesh;
    let target = formwork::mesh::remesh::remesh(&loaded, &Default::default())
        .unwrap()
        .mesh;
    let topo = formwork::mesh::Topology::new(&target).unwrap();
    let sopts = SupportOptions::default();
    let regions = formwork::supports::planes::planar_regions(&target, &topo, &sopts);
    let area = target.area();
    let tol = sopts.plane_flatness * target.diag();
    let faces: Vec<f64> = regions
        .iter()
        .filter(|r| r.normal.z.abs() > 0.999)
        .map(|r| r.area_m2 / area)
        .collect();
    eprintln!(
        "S_round: {} flat regions, the face-parallel ones cover {faces:.3?} of the surface",
        regions.len()
    );
    let mut big: Vec<f64> = faces.iter().copied().filter(|&a| a >= 0.05).collect();
    big.sort_by(f64::total_cmp);
    assert_eq!(big.len(), 2, "front and back, each whole: {faces:?}");
    assert!(big[0] >= 0.06, "{faces:?}");
    for r in &regions {
        assert!(r.flatness_m <= tol, "a merged region is not flat: {r:?}");
        let spread = r
            .faces
            .iter()
            .map(|&f| target.face_normal(f).dot(&r.normal))
            .fold(1.0, f64::min);
        assert!(spread > 0.98, "a region bends by more than 10°");
    }
}
