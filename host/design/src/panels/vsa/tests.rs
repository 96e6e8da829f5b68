//! Variational shape approximation on a cube and a sphere: the six sides found, the
//! error target, and the error falling with more proxies.

use super::*;
use formwork_mesh::primitives;

#[test]
fn cad_cube_of_twelve_triangles_gives_its_six_sides() {
    let mesh = primitives::cuboid(Vector3::new(0.5, 0.5, 0.5));
    let topo = Topology::new(&mesh).unwrap();
    let params = VsaParams {
        target: Target::Count(6),
        ..VsaParams::default()
    };
    let p = segment(&mesh, &topo, &params);
    assert_eq!(p.proxies.len(), 6);
    assert!(normalized_error(&mesh, &p) < 1e-12);
}

#[test]
fn error_target_on_subdivided_cube_stops_at_six() {
    let mesh = primitives::cuboid_subdivided(Vector3::new(0.4, 0.5, 0.3), 6);
    let topo = Topology::new(&mesh).unwrap();
    let params = VsaParams {
        target: Target::Error(1e-6),
        ..VsaParams::default()
    };
    let p = segment(&mesh, &topo, &params);
    assert_eq!(p.proxies.len(), 6);
    assert!(normalized_error(&mesh, &p) < 1e-12);
}

#[test]
fn more_proxies_lower_the_error_on_a_sphere() {
    let mesh = primitives::icosphere(0.25, 3);
    let topo = Topology::new(&mesh).unwrap();
    let err = |n| {
        let params = VsaParams {
            target: Target::Count(n),
            ..VsaParams::default()
        };
        normalized_error(&mesh, &segment(&mesh, &topo, &params))
    };
    let (e4, e16) = (err(4), err(16));
    assert!(e16 < 0.5 * e4, "ε(4) = {e4}, ε(16) = {e16}");
}
