//! Supports aimed by the statics ([`formwork::supports::aim`]) on shapes whose
//! statics has a closed form (tests/physics_statics.rs): a filled sphere hung from its
//! top falls in above ~58 % of its height, where a string belongs; a capped cylinder
//! hung from its top balances its wall and not its flat bottom, where a plate belongs.

use crate::support::shapes::{hung_cast, PLASTER};
use formwork::mesh::primitives::{cylinder, icosphere};
use formwork::supports::aim::StaticsAim;

#[test]
fn a_hung_sphere_aims_its_string_at_the_upper_part_that_falls_in() {
    let r = 0.2;
    let cast = hung_cast(icosphere(r, 3), 0.01, PLASTER);
    let aim = StaticsAim::of(&cast).expect("statics");
    let x = &cast.target.positions;
    let height = |v: usize| (x[v].z + r) / (2.0 * r);
    let falling: f64 = aim.falling.iter().sum();
    let upper: f64 = (0..x.len())
        .filter(|&v| height(v) > 0.5)
        .map(|v| aim.falling[v])
        .sum();
    assert!(falling > 0.01 * aim.total_load_n, "falling {falling} N");
    assert!(upper >= 0.9 * falling, "upper {upper} of {falling} N");

    let candidates: Vec<usize> = (0..x.len()).filter(|&v| !cast.model.fixed[v]).collect();
    let radius = 0.1 * cast.diagonal();
    let v = aim
        .best_string(&cast, &candidates, &[], radius, 0.01)
        .expect("a string");
    assert!(
        height(v) > 0.58,
        "attachment at {:.2} of the height",
        height(v)
    );
    // Once it is taken its neighbourhood is served: the next one lies beyond it.
    let scores = aim.string_scores(&cast, &[v], &[v], radius);
    assert_eq!(scores, [0.0]);
    if let Some(w) = aim.best_string(&cast, &candidates, &[v], radius, 0.0) {
        assert_ne!(w, v, "a served attachment scores nothing");
    }
    // Nothing reaches a share above the whole load.
    assert_eq!(aim.best_string(&cast, &candidates, &[], radius, 1.01), None);
}

#[test]
fn a_hung_cylinder_aims_its_plate_at_the_flat_bottom() {
    let (r, h) = (0.1, 0.3);
    let cast = hung_cast(cylinder(r, h, 32, 12, true), 0.01, PLASTER);
    let aim = StaticsAim::of(&cast).expect("statics");
    let x = &cast.target.positions;
    let bottom: Vec<usize> = (0..x.len()).filter(|&v| x[v].z < -0.5 * h + 1e-9).collect();
    let wall: Vec<usize> = (0..x.len())
        .filter(|&v| x[v].z.abs() < 0.5 * h - 1e-9)
        .collect();
    let total: f64 = aim.bulging.iter().sum();
    let on_bottom = aim.bulging_over(&bottom);
    assert!(aim.aims(on_bottom, 0.05), "bottom {on_bottom} N");
    assert!(on_bottom >= 0.8 * total, "bottom {on_bottom} of {total} N");
    assert!(
        aim.bulging_over(&wall) <= 0.1 * on_bottom,
        "wall {} N",
        aim.bulging_over(&wall)
    );
}
