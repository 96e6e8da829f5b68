//! Suspension stability of one hanging orientation (paper §5.2, §6.2, Eq. 10).
//!
//! For an orientation `d` (up during the cast) the *suspension set* Ψ(d) is every
//! vertex within ε of the top, {i : x_i·d > h_max − ε}, h_max = max_i x_i·d. Projected
//! on the suspension plane (⟂ d, spanned by [`tangent_frame`]), Ψ's convex hull is the
//! *suspension polygon* P and the whole model's projected convex hull is H; c is the
//! projection of the solid's centre of mass.
//!
//! Eq. 10 is Φ(d) = min_θ D_in(θ)/D_out(θ). We take D along θ as the signed distance
//! from c to the supporting line with outward normal u(θ), i.e. the support functions
//! D_in(θ) = h_P(u) − c·u and D_out(θ) = h_H(u) − c·u: the lever arm about the edge the
//! model would swing over, negative when c lies outside P (the paper's sign rule), and
//! defined for every θ even then. Between two consecutive edge normals of P or H both
//! support functions have one active vertex, D_in = a·u, D_out = b·u, and
//! d/dθ (a·u)/(b·u) = (a₂b₁ − a₁b₂)/(b·u)² has a constant sign, so the minimum over θ is
//! attained at an edge normal: Φ is computed exactly from |P| + |H| directions.
//!
//! ε is scale-free: ε = `epsilon_rel` × the bounding-box diagonal (default 2 %: 10 mm
//! on a 0.5 m model), so the map of a model does not depend on its units or size.

use super::hull2d::{area_perimeter, convex_hull, hull_candidates, ConvexPolygon};
use super::opening::Opening;
use super::sphere::{tangent_frame, FibonacciSphere};
use formwork_mesh::{MeshError, Topology, TriMesh};
use nalgebra::{Point2, Point3, Unit, Vector3};
use std::f64::consts::PI;

/// Why a mesh cannot be given a stability map.
#[derive(Debug, thiserror::Error)]
pub enum StabilityError {
    /// The mesh has no vertices or no faces.
    #[error("the mesh is empty ({vertices} vertices, {faces} faces)")]
    Empty {
        /// Vertex count.
        vertices: usize,
        /// Face count.
        faces: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {0} has a non-finite coordinate")]
    NonFinite(usize),
    /// The mesh is not an oriented manifold.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The surface encloses no positive volume (open, inverted or flat).
    #[error("the surface encloses no positive volume ({volume:e} m³): is it closed and outward-oriented?")]
    NoVolume {
        /// The signed enclosed volume found, m³.
        volume: f64,
    },
    /// No sampled orientation of an open-top target holds its whole opening
    /// within the suspension band ([`crate::opening`]).
    #[error("no hanging orientation keeps the whole opening on top: along the opening's axis {axis:?} its lowest point is {drop_m:.4} m below the top, more than the suspension band {epsilon_m:.4} m (is the mesh open only at its rim, with nothing above it?)")]
    OpeningOffTop {
        /// The opening's axis (unit, model frame).
        axis: [f64; 3],
        /// The opening's drop below the top along the axis, m.
        drop_m: f64,
        /// The suspension band, m.
        epsilon_m: f64,
    },
    /// A parameter is outside its documented range.
    #[error("parameter {name} = {value} is out of range ({range})")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        range: &'static str,
    },
}

/// The stability of one orientation, with what it was computed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    /// Φ(d) of Eq. 10, dimensionless: > 0 when the projected centre of mass lies inside
    /// the suspension polygon (1 would be: the polygon is the whole silhouette).
    pub phi: f64,
    /// Number of suspension vertices |Ψ(d)|.
    pub suspended: usize,
    /// Area of the suspension polygon, m².
    pub polygon_area: f64,
    /// Compactness of the suspended surface region: L²/(4πA) of the faces whose three
    /// corners are suspended (1 for a disk, larger for elongated or branched regions;
    /// 1 when no face is fully suspended: point or ridge contact).
    pub compactness: f64,
    /// Unit vector in the suspension plane along which the model is least stable
    /// (the minimizing θ of Eq. 10).
    pub weakest: Vector3<f64>,
    /// On an open-top target, the drop s(d) of its opening below the top, m
    /// ([`crate::opening`]); None on a closed one.
    pub opening_drop: Option<f64>,
}

/// A model prepared for stability evaluation: mesh, adjacency, centre of mass, ε and
/// the vertices that can appear on a silhouette.
#[derive(Clone, Debug)]
pub struct StabilityModel<'a> {
    mesh: &'a TriMesh,
    topology: Topology,
    centroid: Point3<f64>,
    epsilon: f64,
    hull_vertices: Vec<usize>,
    opening: Option<Opening>,
}

impl<'a> StabilityModel<'a> {
    /// Prepares `mesh` (outward, metres; closed, or open-top with its opening as
    /// the boundary, whose solid is then the surface closed there) with
    /// ε = `epsilon_rel` × bbox diagonal.
    pub fn new(mesh: &'a TriMesh, epsilon_rel: f64) -> Result<Self, StabilityError> {
        if mesh.positions.is_empty() || mesh.faces.is_empty() {
            return Err(StabilityError::Empty {
                vertices: mesh.positions.len(),
                faces: mesh.faces.len(),
            });
        }
        if let Some(i) = mesh
            .positions
            .iter()
            .position(|p| !p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(StabilityError::NonFinite(i));
        }
        if !(epsilon_rel > 0.0 && epsilon_rel < 1.0) {
            return Err(StabilityError::Parameter {
                name: "epsilon_rel",
                value: epsilon_rel,
                range: "0 < ε_rel < 1",
            });
        }
        let topology = Topology::new(mesh)?;
        let opening = Opening::of(mesh)?;
        // An open-top target's solid is the surface closed at its opening.
        let solid = opening.as_ref().map(|o| o.capped(mesh));
        let solid = solid.as_ref().unwrap_or(mesh);
        let volume = solid.volume();
        if volume.is_nan() || volume <= 1e-12 * mesh.diag().powi(3) {
            return Err(StabilityError::NoVolume { volume });
        }
        let hull_vertices = hull_vertex_candidates(&mesh.positions, mesh.diag());
        tracing::debug!(
            vertices = mesh.positions.len(),
            silhouette_candidates = hull_vertices.len(),
            "stability model"
        );
        Ok(Self {
            mesh,
            topology,
            centroid: solid.centroid(),
            epsilon: epsilon_rel * mesh.diag(),
            hull_vertices,
            opening,
        })
    }

    /// The target's pour opening when it is open-top.
    pub fn opening(&self) -> Option<&Opening> {
        self.opening.as_ref()
    }

    /// The absolute suspension band ε, m.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The solid's centre of mass, m.
    pub fn centroid(&self) -> Point3<f64> {
        self.centroid
    }

    /// The suspension set Ψ(d) (vertex indices, increasing).
    pub fn suspension_set(&self, d: &Unit<Vector3<f64>>) -> Vec<usize> {
        suspension_set(&self.mesh.positions, d, self.epsilon)
    }

    /// Φ(d) and the quantities behind it (see the module documentation).
    pub fn evaluate(&self, d: &Unit<Vector3<f64>>) -> Stability {
        let positions = &self.mesh.positions;
        let frame = tangent_frame(d);
        let project = |p: &Point3<f64>| Point2::new(p.coords.dot(&frame.0), p.coords.dot(&frame.1));
        let suspended = self.suspension_set(d);
        let sus_pts: Vec<Point2<f64>> = suspended.iter().map(|&i| project(&positions[i])).collect();
        let polygon = ConvexPolygon::new(
            convex_hull(&sus_pts)
                .into_iter()
                .map(|k| sus_pts[k])
                .collect(),
        );
        let outline: Vec<Point2<f64>> = self
            .hull_vertices
            .iter()
            .map(|&i| project(&positions[i]))
            .collect();
        let candidates: Vec<Point2<f64>> = hull_candidates(&outline)
            .into_iter()
            .map(|i| outline[i])
            .collect();
        let silhouette = ConvexPolygon::new(
            convex_hull(&candidates)
                .into_iter()
                .map(|k| candidates[k])
                .collect(),
        );
        let c = project(&self.centroid);

        let mut phi = f64::INFINITY;
        let mut weakest = nalgebra::Vector2::zeros();
        for u in polygon.normals().iter().chain(silhouette.normals()) {
            let d_out = silhouette.support(&c, u);
            if d_out <= 0.0 {
                continue;
            }
            let ratio = polygon.support(&c, u) / d_out;
            if ratio < phi {
                phi = ratio;
                weakest = *u;
            }
        }
        if !phi.is_finite() {
            // A silhouette without area (a planar model seen edge-on): nothing resists.
            phi = 0.0;
        }
        Stability {
            phi,
            suspended: suspended.len(),
            polygon_area: area_perimeter(polygon.vertices()).0,
            compactness: self.compactness(&suspended),
            weakest: frame.0 * weakest.x + frame.1 * weakest.y,
            opening_drop: self.opening.as_ref().map(|o| o.drop(positions, d)),
        }
    }

    /// L²/(4πA) of the surface region made of the faces whose corners are all in
    /// `suspended` (sorted); its boundary is every region edge whose neighbouring face
    /// is outside the region (or missing).
    fn compactness(&self, suspended: &[usize]) -> f64 {
        let mut mask = vec![false; self.mesh.positions.len()];
        for &v in suspended {
            mask[v] = true;
        }
        let inside = |i: usize| mask[i];
        let mut region: Vec<usize> = suspended
            .iter()
            .flat_map(|&v| self.topology.vertex_faces(v).iter().copied())
            .filter(|&f| self.mesh.faces[f].iter().all(|&i| inside(i)))
            .collect();
        region.sort_unstable();
        region.dedup();
        let area: f64 = region.iter().map(|&f| self.mesh.face_area(f)).sum();
        if area <= 0.0 {
            return 1.0;
        }
        let mut boundary = 0.0;
        for &f in &region {
            let face = self.mesh.faces[f];
            for k in 0..3 {
                let open = match self.topology.face_neighbor(f, k) {
                    Some(g) => region.binary_search(&g).is_err(),
                    None => true,
                };
                if open {
                    boundary += (self.mesh.positions[face[k]]
                        - self.mesh.positions[face[(k + 1) % 3]])
                        .norm();
                }
            }
        }
        boundary * boundary / (4.0 * PI * area)
    }
}

/// The suspension set {i : x_i·d > h_max − ε}, increasing indices (never empty for a
/// non-empty `positions` and ε > 0).
pub fn suspension_set(
    positions: &[Point3<f64>],
    d: &Unit<Vector3<f64>>,
    epsilon: f64,
) -> Vec<usize> {
    let h_max = positions
        .iter()
        .map(|p| p.coords.dot(d))
        .fold(f64::NEG_INFINITY, f64::max);
    (0..positions.len())
        .filter(|&i| positions[i].coords.dot(d) > h_max - epsilon)
        .collect()
}

/// Directions whose extreme vertices span the inscribed polytope of
/// [`hull_vertex_candidates`]; its facets are found among all triples, O(m⁴).
const EXTREME_DIRECTIONS: usize = 96;

/// The vertices that may lie on the 3-D convex hull (a superset, computed once per
/// mesh): Q is the polytope spanned by the extreme vertices along [`EXTREME_DIRECTIONS`] Fibonacci
/// directions, Q ⊂ conv(all); its facets are the triples of those vertices with every
/// other one on one side. A vertex strictly inside every facet plane is interior to
/// the hull, so it is never a vertex of any projected silhouette (a convex body's
/// interior projects into the interior of its shadow) and is dropped.
fn hull_vertex_candidates(positions: &[Point3<f64>], diag: f64) -> Vec<usize> {
    let mut extreme: Vec<usize> = FibonacciSphere::new(EXTREME_DIRECTIONS)
        .directions()
        .iter()
        .map(|d| {
            (0..positions.len())
                .max_by(|&a, &b| {
                    positions[a]
                        .coords
                        .dot(d)
                        .total_cmp(&positions[b].coords.dot(d))
                })
                .unwrap_or(0)
        })
        .collect();
    extreme.sort_unstable();
    extreme.dedup();
    let tol = 1e-9 * diag;
    let q: Vec<Point3<f64>> = extreme.iter().map(|&i| positions[i]).collect();
    let mut planes: Vec<(Vector3<f64>, f64)> = Vec::new();
    for i in 0..q.len() {
        for j in i + 1..q.len() {
            for k in j + 1..q.len() {
                let Some(n) = (q[j] - q[i])
                    .cross(&(q[k] - q[i]))
                    .try_normalize(1e-12 * diag * diag)
                else {
                    continue;
                };
                let side = |p: &Point3<f64>| n.dot(&(p - q[i]));
                let n = if q.iter().all(|p| side(p) <= tol) {
                    n
                } else if q.iter().all(|p| side(p) >= -tol) {
                    -n
                } else {
                    continue;
                };
                planes.push((n, n.dot(&q[i].coords)));
            }
        }
    }
    if planes.len() < 4 {
        return (0..positions.len()).collect();
    }
    (0..positions.len())
        .filter(|&v| {
            !planes
                .iter()
                .all(|(n, off)| n.dot(&positions[v].coords) - off < -tol)
        })
        .collect()
}

#[cfg(test)]
mod tests;
