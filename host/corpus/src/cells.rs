//! Flat-faced solids: constructive geometry of axis-aligned boxes, exact.
//!
//! The box corners' coordinates cut space into a rectilinear grid whose cells are
//! each wholly inside or outside every box, so a cell's membership — the boxes
//! applied in order, each adding or removing its volume — is that of its centre.
//! The surface is every face between an inside cell and an outside one (or the
//! grid's outside), two triangles per face turned to face the outside cell: on the
//! plane normal to axis a the corners run (b, c) = (0,0), (1,0), (1,1), (0,1) with
//! (a, b, c) cyclic, since e_b × e_c = e_a. Faces on one plane share the grid's nodes,
//! so the surface is conforming; it is a manifold when no two inside cells meet
//! only along an edge or at a corner, which the shapes built here avoid.

use formwork::mesh::TriMesh;
use nalgebra::Point3;
use std::collections::HashMap;

/// An axis-aligned box, m, that adds to or removes from the solid.
#[derive(Clone, Copy, Debug)]
pub struct Cuboid {
    /// Lower corner, m.
    pub lo: [f64; 3],
    /// Upper corner, m.
    pub hi: [f64; 3],
    /// True to remove the box's volume.
    pub subtract: bool,
}

impl Cuboid {
    /// A box adding [lo, hi].
    pub fn add(lo: [f64; 3], hi: [f64; 3]) -> Self {
        Self {
            lo,
            hi,
            subtract: false,
        }
    }

    /// A box removing [lo, hi].
    pub fn cut(lo: [f64; 3], hi: [f64; 3]) -> Self {
        Self {
            lo,
            hi,
            subtract: true,
        }
    }

    fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|k| self.lo[k] < p[k] && p[k] < self.hi[k])
    }
}

/// The surface of the boxes' combination (applied in order), as triangles.
pub fn surface(boxes: &[Cuboid]) -> TriMesh {
    let mut grid: [Vec<f64>; 3] = Default::default();
    for (k, g) in grid.iter_mut().enumerate() {
        for b in boxes {
            g.push(b.lo[k]);
            g.push(b.hi[k]);
        }
        g.sort_by(f64::total_cmp);
        g.dedup();
    }
    let cells = [grid[0].len() - 1, grid[1].len() - 1, grid[2].len() - 1];
    let inside = |c: [isize; 3]| -> bool {
        if (0..3).any(|k| c[k] < 0 || c[k] as usize >= cells[k]) {
            return false;
        }
        let centre = [0, 1, 2].map(|k| {
            let i = c[k] as usize;
            0.5 * (grid[k][i] + grid[k][i + 1])
        });
        boxes.iter().fold(
            false,
            |acc, b| {
                if b.contains(centre) {
                    !b.subtract
                } else {
                    acc
                }
            },
        )
    };
    let mut index: HashMap<[usize; 3], usize> = HashMap::new();
    let mut positions = Vec::new();
    let mut node = |n: [usize; 3]| {
        *index.entry(n).or_insert_with(|| {
            positions.push(Point3::new(grid[0][n[0]], grid[1][n[1]], grid[2][n[2]]));
            positions.len() - 1
        })
    };
    let mut faces = Vec::new();
    for i in 0..cells[0] {
        for j in 0..cells[1] {
            for k in 0..cells[2] {
                let c = [i as isize, j as isize, k as isize];
                if !inside(c) {
                    continue;
                }
                for a in 0..3 {
                    for dir in [-1isize, 1] {
                        let mut nb = c;
                        nb[a] += dir;
                        if inside(nb) {
                            continue;
                        }
                        let (b, cc) = ((a + 1) % 3, (a + 2) % 3);
                        let plane = if dir > 0 {
                            c[a] as usize + 1
                        } else {
                            c[a] as usize
                        };
                        let corner = |db: usize, dc: usize| {
                            let mut n = [0usize; 3];
                            n[a] = plane;
                            n[b] = c[b] as usize + db;
                            n[cc] = c[cc] as usize + dc;
                            n
                        };
                        let mut quad = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                        if dir < 0 {
                            quad.reverse();
                        }
                        let q = quad.map(&mut node);
                        faces.push([q[0], q[1], q[2]]);
                        faces.push([q[0], q[2], q[3]]);
                    }
                }
            }
        }
    }
    TriMesh::new(positions, faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork::mesh::Topology;

    #[test]
    fn a_table_is_one_closed_sphere_with_its_volume() {
        let mut boxes = vec![Cuboid::add([0.0, 0.0, 0.7], [1.0, 0.6, 0.75])];
        for (x, y) in [(0.0, 0.0), (0.95, 0.0), (0.0, 0.55), (0.95, 0.55)] {
            boxes.push(Cuboid::add([x, y, 0.0], [x + 0.05, y + 0.05, 0.7]));
        }
        let m = surface(&boxes);
        let topo = Topology::new(&m).unwrap();
        assert!(topo.is_closed());
        assert_eq!((topo.components(), topo.genus()), (1, 0));
        let exact = 1.0 * 0.6 * 0.05 + 4.0 * 0.05 * 0.05 * 0.7;
        assert!((m.volume() - exact).abs() < 1e-12, "{}", m.volume());
    }

    #[test]
    fn a_box_with_a_window_through_it_has_genus_one() {
        let m = surface(&[
            Cuboid::add([0.0, 0.0, 0.0], [0.4, 0.3, 0.3]),
            Cuboid::cut([0.1, -0.1, 0.1], [0.3, 0.4, 0.2]),
        ]);
        let topo = Topology::new(&m).unwrap();
        assert!(topo.is_closed());
        assert_eq!(topo.genus(), 1);
        let exact = 0.4 * 0.3 * 0.3 - 0.2 * 0.3 * 0.1;
        assert!((m.volume() - exact).abs() < 1e-12);
    }
}
