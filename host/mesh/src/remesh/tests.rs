//! Every remeshing phase keeps a closed cube closed.

use super::*;
use crate::primitives::cuboid_subdivided;
use nalgebra::Vector3;

fn closed(w: &Work) -> Result<(), String> {
    w.check()?;
    let (p, f, _) = w.compact();
    let m = TriMesh::new(p, f);
    let t = Topology::new(&m).map_err(|e| e.to_string())?;
    if t.is_closed() {
        Ok(())
    } else {
        Err(format!("{} loops", t.boundary_loops().len()))
    }
}

#[test]
fn each_phase_keeps_the_cube_closed() {
    let input = cuboid_subdivided(Vector3::new(0.3, 0.2, 0.1), 1);
    let topo = Topology::new(&input).unwrap();
    let feats = features::detect(&input, &topo, 0.7);
    let bvh = Bvh::new(&input);
    let segs = Segments::new(&input, &feats.edges, 0.02);
    let mut w = Work::new(
        input.positions.clone(),
        &input.faces,
        feats.kinds,
        feats.edges,
    );
    for it in 0..5 {
        split_long(&mut w, 0.027);
        closed(&w).unwrap_or_else(|e| panic!("split {it}: {e}"));
        collapse_short(&mut w, 0.016, 0.027);
        closed(&w).unwrap_or_else(|e| panic!("collapse {it}: {e}"));
        equalize_valences(&mut w);
        closed(&w).unwrap_or_else(|e| panic!("flip {it}: {e}"));
        smooth_and_project(&mut w, &input, &bvh, &segs, 0.5);
    }
}
