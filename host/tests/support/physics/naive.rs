//! A naive design for forward-solve tests and the forward bench: a lopsided
//! egg (an icosphere stretched on one side) cut into panels, flattened and
//! sewn back — its rest shapes are the flattening's, so a quarter of the area
//! starts compressed.

use formwork::mesh::primitives;
use formwork::model::Design;
use formwork::panels::{make_panels, vsa::Target, PanelParams};

/// The egg from an icosphere of `subdivisions` (3: 642 vertices) in `panels` panels.
pub fn naive_egg(subdivisions: usize, panels: usize) -> Design {
    let mut mesh = primitives::icosphere(0.1, subdivisions);
    for p in &mut mesh.positions {
        let s = if p.x > 0.0 { 1.0 + 2.0 * p.x } else { 1.0 };
        p.x *= s;
        p.z *= 1.2;
    }
    let mut params = PanelParams::default();
    params.vsa.target = Target::Count(panels);
    make_panels(&mesh, &params).expect("panels").0
}
