//! Symmetries of a surface that carry one direction onto another.
//!
//! The orientation search (design::sampling) asks whether hanging a target
//! along d₂ is the same problem as hanging it along d₁: it is when an isometry
//! fixing the target's centroid maps the surface onto itself and d₁ onto d₂.
//! Only the involutions a letter, a star or a solid of revolution commonly has
//! are tried, each determined by the pair itself:
//!
//! * the mirror in the plane through the centroid normal to d₁ − d₂;
//! * the half turn about the axis through the centroid along d₁ + d₂;
//! * for an antipodal pair (d₂ = −d₁), the point inversion −I.
//!
//! The pair comes from a lattice of directions, so Q·d₁ is only near d₂ and
//! the map it defines is tilted from the true symmetry by up to a lattice
//! spacing (2° at 10 000 samples): enough to move a 0.5 m model's corners
//! 10 mm off its surface. Each candidate is therefore refined first, by
//! iterative closest points with its kind kept (det Q fixed, the centre
//! fixed): map every vertex, pair it with its closest point on the surface,
//! and take the orthogonal Q that best maps the vertices onto those points
//! (the SVD of their cross-covariance). A candidate is accepted when, refined,
//! the vertices x land near the surface — the largest and the root mean
//! square of |c + Q(x − c) − closest| within a [`Tolerance`] — and Q·d₁ is
//! within `max_angle` of d₂. For an involution on a surface sampled densely
//! enough, that is the surface mapped onto itself; only the vertices are
//! sampled, so the test is for a remeshed surface (plan's working mesh, about
//! 3000 vertices), not for an intake mesh whose big faces have vertices only
//! at their corners (H's 24 corners would pass a mirror its crossbar breaks). On a curved part a vertex
//! maps onto the smooth surface, which the chords of a remeshed mesh miss by
//! their sag (4 mm on an ellipsoid of 300 vertices), so the distance counts
//! only beyond the sag of the face it reaches, estimated from the vertex
//! normals as max over its edges of |(n_j − n_i)·(x_j − x_i)|/6: on a sphere
//! of radius r the term is ℓ²/r, and an equilateral face of side ℓ stands
//! ℓ²/6r inside it at its centre, its deepest point; zero on a flat face.
//!
//! Two bounds, because a real asymmetry moves a whole region while a sag
//! estimate off at a sharp edge moves a few vertices. Other rotations (a
//! five-pointed star's fifth turn) are not tried: its tips are also related by
//! the mirrors between them, which are.

use nalgebra::{Matrix3, Point3, Vector3};

use super::{Bvh, TriMesh};

/// Largest |d₁ + d₂| (unit vectors) below which a pair counts as antipodal.
const ANTIPODAL: f64 = 1e-9;

/// The isometries of the module doc that map `a` onto `b` (unit vectors), as
/// linear maps about the centroid: the mirror, the half turn, the inversion.
pub fn pair_maps(a: &Vector3<f64>, b: &Vector3<f64>) -> Vec<Matrix3<f64>> {
    let mut maps = Vec::with_capacity(2);
    let reflect = |n: Vector3<f64>| Matrix3::identity() - 2.0 * n * n.transpose();
    let diff = a - b;
    if diff.norm() > ANTIPODAL {
        maps.push(reflect(diff.normalize()));
    }
    let sum = a + b;
    if sum.norm() > ANTIPODAL {
        let axis = sum.normalize();
        maps.push(2.0 * axis * axis.transpose() - Matrix3::identity());
    } else {
        maps.push(-Matrix3::identity());
    }
    maps
}

/// How near the surface the mapped vertices must land, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// The farthest one, m.
    pub max_m: f64,
    /// Their root mean square, m.
    pub rms_m: f64,
}

/// Refinement steps of a candidate map at most.
const REFINE_STEPS: usize = 30;

/// A surface the maps are tested on, about its centroid.
pub struct Surface {
    mesh: TriMesh,
    bvh: Bvh,
    centre: Point3<f64>,
    /// The chord sag of each face (module doc), m.
    sag: Vec<f64>,
}

impl Surface {
    /// `mesh` (m), with its BVH, centroid and chord sags.
    pub fn new(mesh: TriMesh) -> Self {
        let normals = mesh.vertex_normals();
        let sag = mesh
            .faces
            .iter()
            .map(|f| {
                (0..3)
                    .map(|k| {
                        let (i, j) = (f[k], f[(k + 1) % 3]);
                        ((normals[j] - normals[i]).dot(&(mesh.positions[j] - mesh.positions[i])))
                            .abs()
                            / 6.0
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        Self {
            bvh: Bvh::new(&mesh),
            centre: mesh.centroid(),
            mesh,
            sag,
        }
    }

    /// Its bounding-box diagonal, m.
    pub fn diag(&self) -> f64 {
        self.mesh.diag()
    }

    /// The farthest any vertex lands from the surface under `q` beyond the
    /// sag there and the sum of the squares (m, m²), and the closest surface
    /// point of each mapped vertex (relative to the centre).
    fn misfit(&self, q: &Matrix3<f64>) -> (f64, f64, Vec<Vector3<f64>>) {
        let (mut worst, mut squares): (f64, f64) = (0.0, 0.0);
        let closest = self
            .mesh
            .positions
            .iter()
            .map(|x| {
                let y = self.centre + q * (x - self.centre);
                match self.bvh.closest_point(&self.mesh, &y) {
                    Some(c) => {
                        let beyond = (c.distance - self.sag[c.face]).max(0.0);
                        worst = worst.max(beyond);
                        squares += beyond * beyond;
                        c.point - self.centre
                    }
                    None => {
                        worst = f64::INFINITY;
                        y - self.centre
                    }
                }
            })
            .collect();
        (worst, squares, closest)
    }

    /// The orthogonal map with the determinant of `q` that best carries the
    /// vertices onto `targets` (least squares, relative to the centre).
    fn fit(&self, q: &Matrix3<f64>, targets: &[Vector3<f64>]) -> Matrix3<f64> {
        let h: Matrix3<f64> = self
            .mesh
            .positions
            .iter()
            .zip(targets)
            .map(|(x, y)| y * (x - self.centre).transpose())
            .sum();
        let svd = h.svd(true, true);
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            return *q;
        };
        let mut d = Matrix3::identity();
        if (u * v_t).determinant() * q.determinant() < 0.0 {
            d[(2, 2)] = -1.0;
        }
        u * d * v_t
    }

    /// `q` refined as the module doc says (until the vertices are within
    /// `tolerance` or their squared distances stop falling), and whether they
    /// then are.
    pub fn refine(&self, q: &Matrix3<f64>, tolerance: &Tolerance) -> (Matrix3<f64>, bool) {
        let n = self.mesh.positions.len().max(1) as f64;
        let within = |worst: f64, squares: f64| {
            worst <= tolerance.max_m && (squares / n).sqrt() <= tolerance.rms_m
        };
        let mut q = *q;
        let (mut worst, mut squares, mut targets) = self.misfit(&q);
        for _ in 0..REFINE_STEPS {
            if within(worst, squares) {
                break;
            }
            let next = self.fit(&q, &targets);
            let (w, s, t) = self.misfit(&next);
            if s >= squares {
                break;
            }
            (q, worst, squares, targets) = (next, w, s, t);
        }
        (q, within(worst, squares))
    }
}

/// A symmetry of `surface` that maps direction `a` to within `max_angle`
/// (rad) of `b` (unit vectors), if a refined [`pair_maps`] candidate is one
/// within `tolerance`.
pub fn symmetry_between(
    surface: &Surface,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    tolerance: &Tolerance,
    max_angle: f64,
) -> Option<Matrix3<f64>> {
    pair_maps(a, b).into_iter().find_map(|q0| {
        let (q, within) = surface.refine(&q0, tolerance);
        (within && (q * a).angle(b) <= max_angle).then_some(q)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{cuboid_subdivided, icosphere};

    fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z).normalize()
    }

    #[test]
    fn every_pair_map_carries_a_onto_b_and_is_an_involution() {
        let pairs = [
            (unit(1.0, 0.0, 0.0), unit(-1.0, 0.0, 0.0)),
            (unit(1.0, 2.0, 0.5), unit(-0.3, 1.0, 2.0)),
            (unit(0.0, 0.0, 1.0), unit(0.0, 1.0, 0.0)),
        ];
        for (a, b) in pairs {
            let maps = pair_maps(&a, &b);
            assert_eq!(maps.len(), 2);
            for q in maps {
                assert!((q * a - b).norm() < 1e-12, "{q} maps {a} to {}", q * a);
                assert!((q * q - Matrix3::identity()).norm() < 1e-12);
                assert!((q.transpose() * q - Matrix3::identity()).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn a_box_is_its_own_mirror_image_and_a_sheared_one_is_not() {
        let mesh = cuboid_subdivided(Vector3::new(0.4, 0.2, 0.1), 4);
        let c = mesh.centroid();
        let tol = Tolerance {
            max_m: 1e-5,
            rms_m: 1e-5,
        };
        let tilt = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), 0.035);
        let found =
            |s: &Surface, a: Vector3<f64>, d: Vector3<f64>| symmetry_between(s, &a, &d, &tol, 0.1);
        let mut sheared = mesh.clone();
        for p in &mut sheared.positions {
            p.x += 0.5 * (p.y - c.y).max(0.0);
        }
        let (box_, sheared) = (Surface::new(mesh), Surface::new(sheared));
        let mirror_x = found(&box_, Vector3::x(), tilt * -Vector3::x())
            .expect("a box is symmetric across x, seen from a lattice 2° off");
        assert!(
            (mirror_x - Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0))).norm() < 1e-3,
            "refined onto the exact mirror: {mirror_x}"
        );
        assert!(found(&box_, Vector3::z(), -Vector3::z()).is_some());
        assert!(
            found(&box_, Vector3::x(), Vector3::y()).is_none(),
            "the box is longer along x than along y"
        );
        assert!(found(&box_, unit(1.0, 1.0, 0.0), Vector3::x()).is_none());
        assert!(found(&sheared, Vector3::z(), -Vector3::z()).is_some());
        assert!(
            found(&sheared, Vector3::x(), -Vector3::x()).is_none(),
            "one half sheared: no mirror across x"
        );
    }

    /// A coarse sphere's chords miss the sphere by their sag; the estimate
    /// from the vertex normals covers it, so a tilted coarse sphere is still
    /// its own image, and a flat face has none.
    #[test]
    fn the_sag_estimate_covers_the_chords_of_a_coarse_sphere() {
        let r = 0.2;
        let sphere = Surface::new(icosphere(r, 1));
        let exact = sphere
            .mesh
            .faces
            .iter()
            .map(|f| {
                let m = (sphere.mesh.positions[f[0]].coords
                    + sphere.mesh.positions[f[1]].coords
                    + sphere.mesh.positions[f[2]].coords)
                    / 3.0;
                r - m.norm()
            })
            .fold(0.0, f64::max);
        let estimate = sphere.sag.iter().copied().fold(0.0, f64::max);
        assert!(exact > 5e-3, "a coarse sphere's chords sag {exact} m");
        assert!(
            estimate > 0.5 * exact && estimate < 2.0 * exact,
            "{estimate} vs {exact}"
        );
        let tol = Tolerance {
            max_m: 1e-3,
            rms_m: 1e-3,
        };
        let a = unit(0.3, 0.5, 0.8);
        let b = unit(-0.7, 0.1, 0.6);
        assert!(symmetry_between(&sphere, &a, &b, &tol, 0.1).is_some());
        let half = Vector3::new(0.2, 0.1, 0.05);
        let flat = Surface::new(cuboid_subdivided(2.0 * half, 6));
        let on_an_edge = |p: &Point3<f64>| {
            (0..3)
                .filter(|&k| (p[k].abs() - half[k]).abs() < 1e-9)
                .count()
                > 1
        };
        let inner: Vec<f64> = (0..flat.mesh.faces.len())
            .filter(|&f| {
                !flat.mesh.faces[f]
                    .iter()
                    .any(|&v| on_an_edge(&flat.mesh.positions[v]))
            })
            .map(|f| flat.sag[f])
            .collect();
        assert!(
            !inner.is_empty() && inner.iter().all(|&s| s < 1e-12),
            "{inner:?}"
        );
    }
}
