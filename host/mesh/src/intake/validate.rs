//! Validation of a welded mesh: consistent orientation (repaired when possible),
//! manifoldness, one component, closedness, outward orientation.

use crate::error::{MeshError, IN_MEMORY};
use crate::{Topology, TriMesh};
use nalgebra::Point3;

/// Make the orientation of every face agree with its neighbours by flipping faces
/// (breadth-first from the first face of each component). Returns the number of
/// faces flipped.
///
/// Fails on an edge with more than two faces, or when no consistent orientation
/// exists (a non-orientable surface).
pub fn orient_consistently(mesh: &mut TriMesh) -> Result<usize, MeshError> {
    let nf = mesh.faces.len();
    let mut keyed: Vec<(usize, usize, usize)> = Vec::with_capacity(3 * nf);
    for (f, face) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (face[i], face[(i + 1) % 3]);
            keyed.push((a.min(b), a.max(b), f));
        }
    }
    keyed.sort_unstable();
    let mut adj: Vec<Vec<(usize, usize, usize)>> = vec![Vec::new(); nf];
    let mut i = 0;
    while i < keyed.len() {
        let mut j = i + 1;
        while j < keyed.len() && keyed[j].0 == keyed[i].0 && keyed[j].1 == keyed[i].1 {
            j += 1;
        }
        if j - i > 2 {
            return Err(MeshError::NonManifoldEdge {
                file: IN_MEMORY.to_string(),
                a: keyed[i].0,
                b: keyed[i].1,
                faces: j - i,
            });
        }
        if j - i == 2 {
            let (a, b) = (keyed[i].0, keyed[i].1);
            adj[keyed[i].2].push((keyed[i + 1].2, a, b));
            adj[keyed[i + 1].2].push((keyed[i].2, a, b));
        }
        i = j;
    }
    // Does face f traverse a → b (rather than b → a)?
    let forward = |face: &[usize; 3], a: usize, b: usize| {
        (0..3).any(|k| face[k] == a && face[(k + 1) % 3] == b)
    };
    let mut flip = vec![None::<bool>; nf];
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..nf {
        if flip[seed].is_some() {
            continue;
        }
        flip[seed] = Some(false);
        queue.push_back(seed);
        while let Some(f) = queue.pop_front() {
            let ff = flip[f] == Some(true);
            for &(g, a, b) in &adj[f] {
                // After flipping, f runs a → b iff (forward XOR flipped); g must run b → a.
                let f_ab = forward(&mesh.faces[f], a, b) != ff;
                let g_ab_raw = forward(&mesh.faces[g], a, b);
                let need = g_ab_raw == f_ab;
                match flip[g] {
                    None => {
                        flip[g] = Some(need);
                        queue.push_back(g);
                    }
                    Some(x) if x != need => {
                        return Err(MeshError::NonOrientable {
                            file: IN_MEMORY.to_string(),
                            face: g,
                        })
                    }
                    Some(_) => {}
                }
            }
        }
    }
    let mut flipped = 0;
    for (face, fl) in mesh.faces.iter_mut().zip(&flip) {
        if *fl == Some(true) {
            face.swap(1, 2);
            flipped += 1;
        }
    }
    // Report the smaller set as "flipped": which half is original is arbitrary.
    if 2 * flipped > nf {
        mesh.flip();
        flipped = nf - flipped;
    }
    Ok(flipped)
}

/// Signed volume with the boundary loops closed by fans from their centroids
/// (for a closed mesh: the enclosed volume), m³.
pub fn capped_volume(mesh: &TriMesh, loops: &[Vec<usize>]) -> f64 {
    let mut v = mesh.volume();
    let o = {
        let (lo, hi) = mesh.bbox();
        nalgebra::center(&lo, &hi)
    };
    for lp in loops {
        let n = lp.len().max(1) as f64;
        let c = Point3::from(
            lp.iter()
                .map(|&i| mesh.positions[i].coords)
                .sum::<nalgebra::Vector3<f64>>()
                / n,
        );
        // The cap runs against the boundary direction so that it continues the
        // surface's orientation.
        for k in 0..lp.len() {
            let (a, b) = (
                mesh.positions[lp[(k + 1) % lp.len()]],
                mesh.positions[lp[k]],
            );
            v += (a - o).dot(&(b - o).cross(&(c - o))) / 6.0;
        }
    }
    v
}

/// Check one component and closedness (unless `open_top`); returns the topology.
pub fn check_topology(mesh: &TriMesh, open_top: bool) -> Result<Topology, MeshError> {
    let topo = Topology::new(mesh)?;
    if topo.components() > 1 {
        let mut sizes = vec![0usize; topo.components()];
        for &c in topo.face_components() {
            sizes[c] += 1;
        }
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        sizes.truncate(8);
        return Err(MeshError::Components {
            file: IN_MEMORY.to_string(),
            count: topo.components(),
            sizes,
        });
    }
    if !topo.is_closed() && !open_top {
        return Err(MeshError::Open {
            file: IN_MEMORY.to_string(),
            loops: topo.boundary_loops().len(),
            edges: topo.boundary_loops().iter().map(Vec::len).sum(),
        });
    }
    Ok(topo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{cylinder, icosphere};

    #[test]
    fn scrambled_orientation_is_repaired() {
        let mut m = icosphere(1.0, 2);
        for f in (0..m.faces.len()).step_by(3) {
            m.faces[f].swap(0, 1);
        }
        let flipped = orient_consistently(&mut m).unwrap();
        assert_eq!(flipped, m.faces.len().div_ceil(3));
        assert!(Topology::new(&m).is_ok());
    }

    #[test]
    fn capped_volume_of_open_tube_is_the_cylinder() {
        let mut m = cylinder(1.0, 2.0, 64, 4, false);
        let t = Topology::new(&m).unwrap();
        let v = capped_volume(&m, t.boundary_loops());
        let exact = std::f64::consts::PI * 2.0;
        assert!((v - exact).abs() < 0.01 * exact, "{v}");
        m.flip();
        let t = Topology::new(&m).unwrap();
        assert!(capped_volume(&m, t.boundary_loops()) < 0.0);
    }
}
