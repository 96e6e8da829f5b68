//! Polygonizing an implicit solid: marching tetrahedra on a regular grid.
//!
//! Each grid cube is split into the six tetrahedra of the Kuhn (Freudenthal)
//! triangulation, v₀ = (0,0,0), v₁ = v₀ + e_a, v₂ = v₁ + e_b, v₃ = (1,1,1) for every
//! ordering (a, b, c) of the axes. The split is the same in every cube, so the
//! tetrahedra of neighbouring cubes share their faces, and the zero set of the
//! piecewise-linear interpolant of f over them is a closed 2-manifold whenever no
//! grid value is exactly zero and f > 0 on the grid's boundary. Grid values within
//! 10⁻³ of a cell of zero are moved to +10⁻³ cell so that no surface vertex sits on a
//! grid node (which would make zero-area triangles). In each tetrahedron one inside
//! corner (or one outside) cuts a triangle, two inside corners a quadrilateral (two
//! triangles); each triangle is turned so its normal points from the inside corners
//! to the outside ones. The vertex on a cut edge is f's root on that edge, found by
//! the Illinois variant of regula falsi from the linear estimate, so the surface lies
//! on the true zero set rather than the interpolant's.

use crate::field::Field;
use formwork::mesh::TriMesh;
use nalgebra::{Point3, Vector3};
use std::collections::HashMap;

/// The closed surface f = 0 of `field` inside the box [lo, hi] (m), on a grid of
/// cubes of side `cell` (m). The box should hold the solid with a cell to spare.
pub fn polygonize(field: &Field, lo: Point3<f64>, hi: Point3<f64>, cell: f64) -> TriMesh {
    let n = ((hi - lo) / cell).map(|x| x.ceil() as usize + 1);
    let node =
        |i: usize, j: usize, k: usize| lo + Vector3::new(i as f64, j as f64, k as f64) * cell;
    let index = |i: usize, j: usize, k: usize| (i * (n.y + 1) + j) * (n.z + 1) + k;
    let mut values = vec![0.0; (n.x + 1) * (n.y + 1) * (n.z + 1)];
    for i in 0..=n.x {
        for j in 0..=n.y {
            for k in 0..=n.z {
                let on_boundary = i == 0 || j == 0 || k == 0 || i == n.x || j == n.y || k == n.z;
                let v = field(&node(i, j, k));
                values[index(i, j, k)] = if on_boundary {
                    v.max(1e-3 * cell)
                } else if v.abs() < 1e-3 * cell {
                    1e-3 * cell
                } else {
                    v
                };
            }
        }
    }
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    let mut cut: HashMap<(usize, usize), usize> = HashMap::new();
    const ORDERS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for i in 0..n.x {
        for j in 0..n.y {
            for k in 0..n.z {
                for order in ORDERS {
                    let mut c = [i, j, k];
                    let mut tet = [(0usize, Point3::origin(), 0.0); 4];
                    for (slot, t) in tet.iter_mut().enumerate() {
                        if slot > 0 {
                            c[order[slot - 1]] += 1;
                        }
                        let g = index(c[0], c[1], c[2]);
                        *t = (g, node(c[0], c[1], c[2]), values[g]);
                    }
                    let mut vertex = |a: usize, b: usize| {
                        let (ga, gb) = (tet[a].0, tet[b].0);
                        let key = (ga.min(gb), ga.max(gb));
                        *cut.entry(key).or_insert_with(|| {
                            positions.push(root(field, tet[a], tet[b]));
                            positions.len() - 1
                        })
                    };
                    let inside: Vec<usize> = (0..4).filter(|&s| tet[s].2 < 0.0).collect();
                    let outside: Vec<usize> = (0..4).filter(|&s| tet[s].2 >= 0.0).collect();
                    let tris: Vec<[usize; 3]> = match (inside.as_slice(), outside.as_slice()) {
                        (&[a], &[b, c, d]) | (&[b, c, d], &[a]) => {
                            vec![[vertex(a, b), vertex(a, c), vertex(a, d)]]
                        }
                        (&[a, b], &[c, d]) => {
                            let (ac, ad, bd, bc) =
                                (vertex(a, c), vertex(a, d), vertex(b, d), vertex(b, c));
                            vec![[ac, ad, bd], [ac, bd, bc]]
                        }
                        _ => Vec::new(),
                    };
                    let mean = |s: &[usize]| {
                        s.iter().map(|&v| tet[v].1.coords).sum::<Vector3<f64>>() / s.len() as f64
                    };
                    if tris.is_empty() {
                        continue;
                    }
                    let out = mean(&outside) - mean(&inside);
                    for mut t in tris {
                        let [a, b, c] = t.map(|v| positions[v]);
                        if (b - a).cross(&(c - a)).dot(&out) < 0.0 {
                            t.swap(1, 2);
                        }
                        faces.push(t);
                    }
                }
            }
        }
    }
    TriMesh::new(positions, faces)
}

/// The root of `field` on the segment between two grid nodes of opposite sign:
/// Illinois regula falsi, a few steps from the linear estimate.
fn root(field: &Field, a: (usize, Point3<f64>, f64), b: (usize, Point3<f64>, f64)) -> Point3<f64> {
    let (mut ta, mut fa, mut tb, mut fb) = (0.0, a.2, 1.0, b.2);
    let at = |t: f64| a.1 + (b.1 - a.1) * t;
    let mut side = 0;
    for _ in 0..6 {
        let t = (ta * fb - tb * fa) / (fb - fa);
        let ft = field(&at(t));
        if ft == 0.0 {
            return at(t);
        }
        if (ft < 0.0) == (fa < 0.0) {
            ta = t;
            fa = ft;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            tb = t;
            fb = ft;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    at((ta * fb - tb * fa) / (fb - fa))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::sphere;
    use formwork::mesh::Topology;

    #[test]
    fn a_sphere_polygonizes_closed_with_its_area_and_radius() {
        let f = sphere(Point3::origin(), 0.3);
        let m = polygonize(
            &f,
            Point3::new(-0.35, -0.35, -0.35),
            Point3::new(0.35, 0.35, 0.35),
            0.03,
        );
        let topo = Topology::new(&m).unwrap();
        assert!(topo.is_closed());
        assert_eq!(topo.components(), 1);
        assert_eq!(topo.genus(), 0);
        let worst = m
            .positions
            .iter()
            .map(|p| (p.coords.norm() - 0.3).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "vertex off the sphere by {worst}");
        let exact = 4.0 * std::f64::consts::PI * 0.09;
        assert!((m.area() - exact).abs() < 0.02 * exact, "{}", m.area());
        assert!(m.volume() > 0.0);
    }
}
