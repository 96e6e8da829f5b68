//! Half-edge topology: mutual neighbours, vertex ring order, genus, and non-manifold,
//! bowtie or flipped input rejected.

use super::*;
use crate::primitives::{cuboid, grid_square, icosphere, torus};
use nalgebra::{Point3, Vector3};

#[test]
fn neighbours_are_mutual_on_closed_mesh() {
    let m = icosphere(1.0, 1);
    let t = Topology::new(&m).unwrap();
    for f in 0..m.faces.len() {
        for i in 0..3 {
            let g = t.face_neighbor(f, i).unwrap();
            let [a, b] = [m.faces[f][i], m.faces[f][(i + 1) % 3]];
            assert!(m.faces[g].contains(&a) && m.faces[g].contains(&b));
        }
    }
    for v in 0..m.positions.len() {
        assert_eq!(t.vertex_faces(v).len(), t.vertex_neighbors(v).len());
    }
}

#[test]
fn vertex_ring_is_counter_clockwise_from_outside() {
    let m = icosphere(1.0, 2);
    let t = Topology::new(&m).unwrap();
    let n = m.vertex_normals();
    for (v, nv) in n.iter().enumerate() {
        let r = t.vertex_neighbors(v);
        for k in 0..r.len() {
            let a = m.positions[r[k]] - m.positions[v];
            let b = m.positions[r[(k + 1) % r.len()]] - m.positions[v];
            assert!(a.cross(&b).dot(nv) > 0.0);
        }
    }
}

#[test]
fn boundary_vertex_ring_starts_and_ends_on_boundary() {
    let m = grid_square(1.0, 3);
    let t = Topology::new(&m).unwrap();
    assert!(t.is_boundary_vertex(0));
    assert!(!t.is_boundary_vertex(5));
    let r = t.vertex_neighbors(5);
    assert_eq!(r.len(), 6);
    let lp = &t.boundary_loops()[0];
    assert_eq!(lp.len(), 12);
    // The loop runs counter-clockwise seen from +z (surface on the left).
    let signed: f64 = (0..lp.len())
        .map(|k| {
            let (p, q) = (m.positions[lp[k]], m.positions[lp[(k + 1) % lp.len()]]);
            p.x * q.y - q.x * p.y
        })
        .sum();
    assert!(signed > 0.0);
}

#[test]
fn genus_of_torus_and_two_components() {
    let m = torus(1.0, 0.3, 12, 8);
    assert_eq!(Topology::new(&m).unwrap().genus(), 1);
    let mut two = cuboid(Vector3::new(1.0, 1.0, 1.0));
    let other = icosphere(0.2, 1);
    let off = two.positions.len();
    two.positions
        .extend(other.positions.iter().map(|p| p + Vector3::x() * 3.0));
    two.faces
        .extend(other.faces.iter().map(|f| f.map(|v| v + off)));
    let t = Topology::new(&two).unwrap();
    assert_eq!((t.components(), t.genus()), (2, 0));
}

#[test]
fn rejects_non_manifold_edge() {
    let p = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(0.0, -1.0, 0.0),
        Point3::new(0.0, 0.0, 1.0),
    ];
    let m = TriMesh::new(p, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
    let e = Topology::new(&m).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::NonManifoldEdge {
                a: 0,
                b: 1,
                faces: 3,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn rejects_bowtie_vertex_and_flipped_face() {
    let p = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(1.0, 1.0, 0.0),
        Point3::new(-1.0, 0.0, 0.0),
        Point3::new(-1.0, -1.0, 0.0),
    ];
    let bowtie = TriMesh::new(p.clone(), vec![[0, 1, 2], [0, 3, 4]]);
    let e = Topology::new(&bowtie).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::NonManifoldVertex {
                vertex: 0,
                fans: 2,
                ..
            }
        ),
        "{e}"
    );
    let flipped = TriMesh::new(p, vec![[0, 1, 2], [0, 1, 3]]);
    assert!(matches!(
        Topology::new(&flipped).unwrap_err(),
        MeshError::Orientation { a: 0, b: 1, .. }
    ));
}
