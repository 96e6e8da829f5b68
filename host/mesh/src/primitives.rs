//! Closed and open test shapes, all outward-oriented (counter-clockwise seen from
//! outside), centred on the origin. Lengths in metres.

use super::TriMesh;
use nalgebra::{Point3, Vector3};
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// Icosahedron subdivided `subdivisions` times (each step splits every triangle in
/// four and projects the new vertices onto the sphere); radius in m.
///
/// Vertex count 10·4ˢ + 2 (12, 42, 162, 642, 2562, …).
pub fn icosphere(radius: f64, subdivisions: usize) -> TriMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut positions: Vec<Point3<f64>> = raw
        .iter()
        .map(|&[x, y, z]| Point3::from(Vector3::new(x, y, z).normalize()))
        .collect();
    let mut faces: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
        let mut midpoint = |a: usize, b: usize, pos: &mut Vec<Point3<f64>>| {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let m = (pos[a].coords + pos[b].coords).normalize();
                pos.push(Point3::from(m));
                pos.len() - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for &[a, b, c] in &faces {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    for p in &mut positions {
        p.coords *= radius;
    }
    TriMesh::new(positions, faces)
}

/// Latitude–longitude sphere of `radius` m with `segments` ≥ 3 meridians and
/// `rings` ≥ 2 latitude bands; one vertex at each pole (z = ±radius).
pub fn uv_sphere(radius: f64, segments: usize, rings: usize) -> TriMesh {
    let (segments, rings) = (segments.max(3), rings.max(2));
    let mut positions = vec![Point3::new(0.0, 0.0, radius)];
    for k in 1..rings {
        let phi = PI * k as f64 / rings as f64;
        for j in 0..segments {
            let theta = TAU * j as f64 / segments as f64;
            positions.push(Point3::new(
                radius * phi.sin() * theta.cos(),
                radius * phi.sin() * theta.sin(),
                radius * phi.cos(),
            ));
        }
    }
    positions.push(Point3::new(0.0, 0.0, -radius));
    let south = positions.len() - 1;
    let ring = |k: usize, j: usize| 1 + (k - 1) * segments + j % segments;
    let mut faces = Vec::new();
    for j in 0..segments {
        faces.push([0, ring(1, j), ring(1, j + 1)]);
        faces.push([south, ring(rings - 1, j + 1), ring(rings - 1, j)]);
    }
    for k in 1..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = (
                ring(k, j),
                ring(k + 1, j),
                ring(k + 1, j + 1),
                ring(k, j + 1),
            );
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    TriMesh::new(positions, faces)
}

/// Box of edge lengths `size` (m) centred on the origin: 8 vertices, 12 triangles.
pub fn cuboid(size: Vector3<f64>) -> TriMesh {
    cuboid_subdivided(size, 1)
}

/// Box of edge lengths `size` (m) centred on the origin, each face an `n × n` grid of
/// quads split into triangles (n ≥ 1); 6n² + 2 vertices. Its sharp edges are what a
/// remesher must keep.
pub fn cuboid_subdivided(size: Vector3<f64>, n: usize) -> TriMesh {
    let n = n.max(1);
    let mut index: HashMap<[usize; 3], usize> = HashMap::new();
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    let mut vertex = |l: [usize; 3], positions: &mut Vec<Point3<f64>>| {
        *index.entry(l).or_insert_with(|| {
            let c = |i: usize, axis: usize| size[axis] * (l[i] as f64 / n as f64 - 0.5);
            positions.push(Point3::new(c(0, 0), c(1, 1), c(2, 2)));
            positions.len() - 1
        })
    };
    // Each face: the fixed axis, its side (0 or n), and the two in-plane axes ordered
    // so that u × v points outward.
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [0, n] {
            let (u, v) = if side == n { (u, v) } else { (v, u) };
            for i in 0..n {
                for j in 0..n {
                    let lat = |di: usize, dj: usize| {
                        let mut l = [0; 3];
                        l[axis] = side;
                        l[u] = i + di;
                        l[v] = j + dj;
                        l
                    };
                    let a = vertex(lat(0, 0), &mut positions);
                    let b = vertex(lat(1, 0), &mut positions);
                    let c = vertex(lat(1, 1), &mut positions);
                    let d = vertex(lat(0, 1), &mut positions);
                    faces.push([a, b, c]);
                    faces.push([a, c, d]);
                }
            }
        }
    }
    TriMesh::new(positions, faces)
}

/// Cylinder of `radius` and `height` (m) along z, from z = −height/2 to +height/2, with
/// `segments` ≥ 3 around and `rings` ≥ 1 bands along the axis. `capped` closes both
/// ends with a fan around a centre vertex; otherwise the tube is open with two
/// boundary loops.
pub fn cylinder(radius: f64, height: f64, segments: usize, rings: usize, capped: bool) -> TriMesh {
    let (segments, rings) = (segments.max(3), rings.max(1));
    let mut positions = Vec::new();
    for k in 0..=rings {
        let z = height * (k as f64 / rings as f64 - 0.5);
        for j in 0..segments {
            let theta = TAU * j as f64 / segments as f64;
            positions.push(Point3::new(radius * theta.cos(), radius * theta.sin(), z));
        }
    }
    let at = |k: usize, j: usize| k * segments + j % segments;
    let mut faces = Vec::new();
    for k in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (at(k, j), at(k, j + 1), at(k + 1, j + 1), at(k + 1, j));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    if capped {
        positions.push(Point3::new(0.0, 0.0, -height / 2.0));
        let bottom = positions.len() - 1;
        positions.push(Point3::new(0.0, 0.0, height / 2.0));
        let top = positions.len() - 1;
        for j in 0..segments {
            faces.push([bottom, at(0, j + 1), at(0, j)]);
            faces.push([top, at(rings, j), at(rings, j + 1)]);
        }
    }
    TriMesh::new(positions, faces)
}

/// Torus about the z axis with centre-line radius `major` and tube radius `minor`
/// (m), `n` ≥ 3 segments around the axis and `m` ≥ 3 around the tube. Genus 1.
pub fn torus(major: f64, minor: f64, n: usize, m: usize) -> TriMesh {
    let (n, m) = (n.max(3), m.max(3));
    let mut positions = Vec::with_capacity(n * m);
    for i in 0..n {
        let u = TAU * i as f64 / n as f64;
        for j in 0..m {
            let v = TAU * j as f64 / m as f64;
            let r = major + minor * v.cos();
            positions.push(Point3::new(r * u.cos(), r * u.sin(), minor * v.sin()));
        }
    }
    let at = |i: usize, j: usize| (i % n) * m + j % m;
    let mut faces = Vec::with_capacity(2 * n * m);
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    TriMesh::new(positions, faces)
}

/// Flat open square of `side` m in the plane z = 0, centred on the origin, split into
/// `n × n` cells (n ≥ 1) of two triangles; normals +z, one boundary loop.
pub fn grid_square(side: f64, n: usize) -> TriMesh {
    let n = n.max(1);
    let mut positions = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            positions.push(Point3::new(
                side * (i as f64 / n as f64 - 0.5),
                side * (j as f64 / n as f64 - 0.5),
                0.0,
            ));
        }
    }
    let at = |i: usize, j: usize| j * (n + 1) + i;
    let mut faces = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            faces.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            faces.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    TriMesh::new(positions, faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Topology;

    fn check_closed(m: &TriMesh, genus: usize) {
        let t = Topology::new(m).expect("primitive is manifold");
        assert!(t.is_closed());
        assert_eq!(t.components(), 1);
        assert_eq!(t.genus(), genus);
        assert!(m.volume() > 0.0, "outward orientation");
    }

    #[test]
    fn icosphere_counts_and_volume() {
        let m = icosphere(0.5, 2);
        assert_eq!((m.positions.len(), m.faces.len()), (162, 320));
        check_closed(&m, 0);
        let exact = 4.0 / 3.0 * PI * 0.125;
        let fine = icosphere(0.5, 5);
        assert!((fine.volume() - exact).abs() < 2e-3 * exact);
    }

    #[test]
    fn uv_sphere_is_closed_and_outward() {
        let m = uv_sphere(1.0, 24, 12);
        assert_eq!(m.positions.len(), 24 * 11 + 2);
        check_closed(&m, 0);
        assert!((m.volume() - 4.0 / 3.0 * PI).abs() < 0.05 * 4.0);
    }

    #[test]
    fn subdivided_cuboid_is_closed_with_exact_volume() {
        let m = cuboid_subdivided(Vector3::new(0.2, 0.3, 0.4), 5);
        assert_eq!(m.positions.len(), 6 * 25 + 2);
        check_closed(&m, 0);
        assert!((m.volume() - 0.024).abs() < 1e-15);
    }

    #[test]
    fn cylinder_capped_and_open() {
        let c = cylinder(0.042, 0.21, 32, 8, true);
        check_closed(&c, 0);
        let exact = PI * 0.042f64.powi(2) * 0.21;
        assert!((c.volume() - exact).abs() < 0.01 * exact);
        let o = cylinder(0.042, 0.21, 32, 8, false);
        let t = Topology::new(&o).unwrap();
        assert_eq!(t.boundary_loops().len(), 2);
        assert!(t.boundary_loops().iter().all(|l| l.len() == 32));
    }

    #[test]
    fn torus_has_genus_one() {
        let m = torus(0.3, 0.1, 48, 24);
        check_closed(&m, 1);
        let exact = 2.0 * PI * PI * 0.3 * 0.01;
        assert!((m.volume() - exact).abs() < 0.02 * exact);
    }

    #[test]
    fn grid_square_is_flat_open_disk() {
        let m = grid_square(2.0, 4);
        let t = Topology::new(&m).unwrap();
        assert_eq!(t.boundary_loops().len(), 1);
        assert_eq!(t.boundary_loops()[0].len(), 16);
        assert_eq!(t.genus(), 0);
        assert!((m.area() - 4.0).abs() < 1e-12);
        assert!((0..m.faces.len()).all(|f| m.face_normal(f).z > 0.999));
    }
}
