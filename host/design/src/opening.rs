//! The pour opening of an open-top target, and which hanging orientations keep
//! it on top.
//!
//! An open vessel is cast through its opening: the fabric's free edge is sewn to
//! a ring of the frame and the liquid is poured in through it, so the whole
//! opening must be held at the top. Any part of it below the top hangs a free
//! edge of fabric under the fill level, where the liquid runs out, and the
//! membrane model (whose load closes the wet surface by the free liquid surface)
//! describes no cast there. With the suspension band ε (the vertices within ε of
//! the top are held), orientation d keeps the opening on top when every opening
//! vertex b lies in the band:
//!
//!   s(d) = max_i x_i·d − min_b x_b·d ≤ ε,
//!
//! s(d) the opening's *drop* (m), i over every vertex of the target.
//!
//! **Axis.** The opening's axis a is the unit normal of the surface's vector area
//! A = Σ_t ½ (x₁ − x₀) × (x₂ − x₀), which by Stokes equals ½ ∮ x × dx around the
//! boundary loops: a closed surface has A = 0, so A is minus the vector area of
//! the caps that would close the openings, and for an outward-oriented surface
//! a = −A/|A| points out of the vessel through its opening. For a planar rim with
//! the body below it, s(a) = 0: a is where the admissible orientations cluster,
//! and the direction a frame ring hangs the vessel along. Openings that enclose no
//! vector area (the two rims of an open tube) get a = +z; no orientation holds
//! them all on top, and s says so.
//!
//! **The closed solid.** Volume and centre of mass of an open surface depend on
//! the point its cones are taken to; the cast is the surface closed by its free
//! liquid surface at the opening, so [`Opening::capped`] closes each loop with a
//! fan to its vertex mean, oriented like the rest.

use formwork_mesh::{MeshError, Topology, TriMesh};
use nalgebra::{Point3, Unit, Vector3};

/// The boundary of an open-top target: its vertices and axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Opening {
    /// Each boundary loop's vertices, following the boundary half-edges (the
    /// surface to their left, seen from outside), longest loop first.
    pub loops: Vec<Vec<usize>>,
    /// The axis a (unit, model frame): out of the vessel through its opening.
    pub axis: Unit<Vector3<f64>>,
}

impl Opening {
    /// The opening of `mesh`, or None for a closed surface.
    pub fn of(mesh: &TriMesh) -> Result<Option<Self>, MeshError> {
        let topology = Topology::new(mesh)?;
        if topology.is_closed() {
            return Ok(None);
        }
        let area: Vector3<f64> = mesh
            .faces
            .iter()
            .map(|&[a, b, c]| {
                let p = &mesh.positions;
                0.5 * (p[b] - p[a]).cross(&(p[c] - p[a]))
            })
            .sum();
        let diag = mesh.diag();
        let axis = if area.norm() > 1e-9 * diag * diag {
            Unit::new_normalize(-area)
        } else {
            Vector3::z_axis()
        };
        Ok(Some(Self {
            loops: topology.boundary_loops().to_vec(),
            axis,
        }))
    }

    /// Every opening vertex, loop after loop.
    pub fn vertices(&self) -> impl Iterator<Item = usize> + '_ {
        self.loops.iter().flatten().copied()
    }

    /// The drop s(d) of the module doc for `positions` hung along the unit `d`:
    /// how far the opening's lowest vertex lies below the top, m.
    pub fn drop(&self, positions: &[Point3<f64>], d: &Vector3<f64>) -> f64 {
        let top = positions
            .iter()
            .map(|p| p.coords.dot(d))
            .fold(f64::NEG_INFINITY, f64::max);
        let low = self
            .vertices()
            .map(|v| positions[v].coords.dot(d))
            .fold(f64::INFINITY, f64::min);
        top - low
    }

    /// Whether hanging along `d` keeps the whole opening within the band
    /// `epsilon` (m) of the top: s(d) ≤ ε.
    pub fn admits(&self, positions: &[Point3<f64>], d: &Vector3<f64>, epsilon: f64) -> bool {
        self.drop(positions, d) <= epsilon
    }

    /// `mesh` closed at every loop by a fan to the loop's vertex mean (one new
    /// vertex per loop, appended), faces oriented like `mesh`'s: a boundary
    /// half-edge runs b_k → b_{k+1} in its face, so the cap runs it back,
    /// [b_{k+1}, b_k, c].
    pub fn capped(&self, mesh: &TriMesh) -> TriMesh {
        let mut out = mesh.clone();
        for lp in &self.loops {
            let c = lp
                .iter()
                .fold(Vector3::zeros(), |s, &v| s + mesh.positions[v].coords)
                / lp.len() as f64;
            let ci = out.positions.len();
            out.positions.push(Point3::from(c));
            for k in 0..lp.len() {
                out.faces.push([lp[(k + 1) % lp.len()], lp[k], ci]);
            }
        }
        out
    }
}

/// The lower half (z ≤ 0) of a unit-radius UV sphere: a bowl open at z = 0.
#[cfg(test)]
pub(crate) fn bowl() -> TriMesh {
    let sphere = formwork_mesh::primitives::uv_sphere(1.0, 24, 12);
    let keep: Vec<[usize; 3]> = sphere
        .faces
        .iter()
        .copied()
        .filter(|f| f.iter().all(|&v| sphere.positions[v].z <= 1e-12))
        .collect();
    let mut index = vec![usize::MAX; sphere.positions.len()];
    let mut positions = Vec::new();
    let faces = keep
        .iter()
        .map(|f| {
            f.map(|v| {
                if index[v] == usize::MAX {
                    index[v] = positions.len();
                    positions.push(sphere.positions[v]);
                }
                index[v]
            })
        })
        .collect();
    TriMesh::new(positions, faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_mesh::primitives;

    #[test]
    fn a_bowl_opens_upwards_and_hangs_only_upright() {
        let bowl = bowl();
        let o = Opening::of(&bowl).unwrap().expect("the bowl is open");
        assert_eq!(o.loops.len(), 1);
        assert!(
            (o.axis.into_inner() - Vector3::z()).norm() < 1e-9,
            "{:?}",
            o.axis
        );
        assert!(o.drop(&bowl.positions, &Vector3::z()).abs() < 1e-12);
        assert!((o.drop(&bowl.positions, &-Vector3::z()) - 1.0).abs() < 1e-9);
        assert!(o.admits(&bowl.positions, &Vector3::z(), 0.01));
        let tilted = Vector3::new(0.1f64.sin(), 0.0, 0.1f64.cos());
        // Tilted by 0.1 rad the rim (radius 1) drops 2 sin 0.1 from its high side.
        assert!((o.drop(&bowl.positions, &tilted) - 2.0 * 0.1f64.sin()).abs() < 1e-9);
        assert!(!o.admits(&bowl.positions, &tilted, 0.05));
    }

    #[test]
    fn a_closed_surface_has_no_opening() {
        let s = primitives::uv_sphere(1.0, 12, 6);
        assert_eq!(Opening::of(&s).unwrap(), None);
    }

    #[test]
    fn an_open_tube_keeps_no_rim_on_top() {
        let tube = primitives::cylinder(0.5, 2.0, 16, 4, false);
        let o = Opening::of(&tube).unwrap().expect("the tube is open");
        assert_eq!(o.loops.len(), 2);
        for d in [Vector3::z(), -Vector3::z(), Vector3::x()] {
            assert!(o.drop(&tube.positions, &d) >= 1.0 - 1e-9, "{d:?}");
        }
    }

    #[test]
    fn the_capped_bowl_is_a_closed_half_ball() {
        let bowl = bowl();
        let o = Opening::of(&bowl).unwrap().unwrap();
        let solid = o.capped(&bowl);
        assert!(Topology::new(&solid).unwrap().is_closed());
        // Half the closed sphere it was cut from (mirror-symmetric about z = 0).
        let v = solid.volume();
        let half = 0.5 * primitives::uv_sphere(1.0, 24, 12).volume();
        assert!((v - half).abs() < 1e-12, "{v} against {half}");
        // The half ball's centroid lies 3/8 below the cap, on the axis.
        let c = solid.centroid();
        assert!(c.x.abs() < 1e-9 && c.y.abs() < 1e-9, "{c:?}");
        assert!((c.z + 3.0 / 8.0).abs() < 0.02, "{c:?}");
    }
}
