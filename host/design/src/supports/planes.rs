//! Plane supports (paper §7.0.1): near-planar regions of the target that sag.
//!
//! The target is segmented by the panel stage's VSA with a conservative error
//! bound ([`SupportOptions::plane_vsa_error`]); a region is a candidate when it is
//! flat (every vertex within τ_flat·D of its fitted plane), large (area ≥ τ_A·A)
//! and badly matched on the unsupported shape (Σᵢ |x̄ᵢ − x̂_c|² ≥ N·(τ_e·D)² over its
//! N vertices, the paper's summed Eq. 4 error).
//!
//! The plate lies in the region's fitted plane — area-weighted centroid o and the
//! VSA proxy normal N (outward of the fabric) — and holds the fabric on the side
//! the fabric is on: the support's normal is −N. Only the region's vertices can
//! touch it, so a plate under a table top does not catch the legs that pass its
//! outline.

use nalgebra::{Point2, Point3, Vector3};

use super::cast::Cast;
use super::options::SupportOptions;
use crate::hull2d::convex_hull;
use crate::panels::vsa::{segment, Target, VsaParams};
use formwork_mesh::{Topology, TriMesh};
use formwork_physics::PlaneSupport;

/// A flat region of the target.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarRegion {
    /// Its faces (indices into the target).
    pub faces: Vec<usize>,
    /// Its vertices, ascending.
    pub vertices: Vec<usize>,
    /// Area-weighted centroid, m.
    pub origin: Point3<f64>,
    /// Unit normal, outward of the fabric.
    pub normal: Vector3<f64>,
    /// Area, m².
    pub area_m2: f64,
    /// Largest vertex distance from the plane, m.
    pub flatness_m: f64,
}

/// Largest angle between the normals of two adjacent flat regions that
/// [`planar_regions`] merges: 10°, well below the bend of any edge a plate could
/// not span, well above the scatter of VSA proxies on one flat face.
const MERGE_COS: f64 = 0.984_807_753_012_208;

/// The flat regions of `target` (conservative VSA, then the flatness test), with
/// adjacent flat regions merged while their union stays flat.
///
/// The VSA needs many proxies for the curved parts of a model under its tight
/// error bound, and Lloyd's iteration then shares a large flat face among several
/// of them with the same normal: the face of a letter comes out in pieces of 1 %
/// of the surface each, none of which reaches τ_A. Merging restores the face:
/// adjacent regions whose normals lie within 10° of each other are joined, most
/// parallel first, whenever every vertex of the union stays within the flatness
/// bound of the union's area-weighted plane.
pub fn planar_regions(
    target: &TriMesh,
    topo: &Topology,
    opts: &SupportOptions,
) -> Vec<PlanarRegion> {
    let params = VsaParams {
        target: Target::Error(opts.plane_vsa_error),
        ..VsaParams::default()
    };
    let part = segment(target, topo, &params);
    let tol = opts.plane_flatness * target.diag();
    let mut faces_of = vec![Vec::new(); part.proxies.len()];
    for (f, &l) in part.labels.iter().enumerate() {
        faces_of[l].push(f);
    }
    let mut label = part.labels.clone();
    let mut regions: Vec<Option<PlanarRegion>> = faces_of
        .into_iter()
        .map(|faces| flat_part(target, faces, tol))
        .collect();
    for (l, r) in regions.iter().enumerate() {
        for f in r.iter().flat_map(|r| &r.faces) {
            label[*f] = l;
        }
    }
    for (f, l) in label.iter_mut().enumerate() {
        if regions[*l]
            .as_ref()
            .is_none_or(|r| r.faces.binary_search(&f).is_err())
        {
            *l = usize::MAX;
        }
    }
    while let Some((a, b, merged)) = best_merge(target, topo, &label, &regions, tol) {
        for &f in &merged.faces {
            label[f] = a;
        }
        regions[a] = Some(merged);
        regions[b] = None;
    }
    regions.into_iter().flatten().collect()
}

/// The most parallel pair of adjacent flat regions (labels a < b) whose union is
/// flat, with that union (labelled a).
fn best_merge(
    target: &TriMesh,
    topo: &Topology,
    label: &[usize],
    regions: &[Option<PlanarRegion>],
    tol: f64,
) -> Option<(usize, usize, PlanarRegion)> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for f in 0..label.len() {
        for i in 0..3 {
            let Some(g) = topo.face_neighbor(f, i) else {
                continue;
            };
            let (a, b) = (label[f].min(label[g]), label[f].max(label[g]));
            if a == b || b == usize::MAX {
                continue;
            }
            if let (Some(ra), Some(rb)) = (&regions[a], &regions[b]) {
                let cos = ra.normal.dot(&rb.normal);
                if cos >= MERGE_COS {
                    pairs.push((cos, a, b));
                }
            }
        }
    }
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    pairs.dedup_by(|x, y| x.1 == y.1 && x.2 == y.2);
    pairs.into_iter().find_map(|(_, a, b)| {
        let (ra, rb) = (regions[a].as_ref()?, regions[b].as_ref()?);
        let mut faces: Vec<usize> = ra.faces.iter().chain(&rb.faces).copied().collect();
        faces.sort_unstable();
        let merged = region(target, faces, mean_normal(target, &ra.faces, &rb.faces));
        (merged.flatness_m <= tol).then_some((a, b, merged))
    })
}

/// The area-weighted mean unit normal of the faces in `a` and `b`.
fn mean_normal(target: &TriMesh, a: &[usize], b: &[usize]) -> Vector3<f64> {
    let sum: Vector3<f64> = a
        .iter()
        .chain(b)
        .map(|&f| target.face_normal(f) * target.face_area(f))
        .sum();
    sum.normalize()
}

/// The flat part of one VSA region: its faces whose corners all lie within half
/// of `tol` of the region's plane (half, so that regions trimmed this way still
/// merge within `tol`), the plane refitted once to them (area-weighted centroid
/// and mean normal), so that the strip where a flat face runs into a fillet does
/// not disqualify the face; None when nothing flat is left.
fn flat_part(target: &TriMesh, faces: Vec<usize>, tol: f64) -> Option<PlanarRegion> {
    let mut faces = faces;
    for _ in 0..2 {
        if faces.is_empty() {
            return None;
        }
        let plane = region(target, faces.clone(), mean_normal(target, &faces, &[]));
        let near = |p: &Point3<f64>| (p - plane.origin).dot(&plane.normal).abs() <= 0.5 * tol;
        faces.retain(|&f| target.corners(f).iter().all(near));
    }
    if faces.is_empty() {
        return None;
    }
    let r = region(target, faces.clone(), mean_normal(target, &faces, &[]));
    (r.flatness_m <= tol).then_some(r)
}

fn region(target: &TriMesh, faces: Vec<usize>, normal: Vector3<f64>) -> PlanarRegion {
    let mut vertices: Vec<usize> = faces.iter().flat_map(|&f| target.faces[f]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    let mut area = 0.0;
    let mut c = Vector3::zeros();
    for &f in &faces {
        let a = target.face_area(f);
        let [p, q, r] = target.corners(f);
        area += a;
        c += (p.coords + q.coords + r.coords) * (a / 3.0);
    }
    let origin = Point3::from(c / area.max(f64::MIN_POSITIVE));
    let flatness_m = vertices
        .iter()
        .map(|&v| (target.positions[v] - origin).dot(&normal).abs())
        .fold(0.0, f64::max);
    PlanarRegion {
        faces,
        vertices,
        origin,
        normal,
        area_m2: area,
        flatness_m,
    }
}

/// A planar region that qualifies for a plate, with its error on the unsupported shape.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneCandidate {
    /// The region.
    pub region: PlanarRegion,
    /// Σᵢ |x̄ᵢ − x̂_c|² over the region's vertices, m².
    pub deviation_m2: f64,
}

/// The regions passing τ_A and τ_e against the deviation `residuals` (x̄ᵢ − x̂_c,
/// m, per vertex), worst first.
pub fn plane_candidates(
    cast: &Cast,
    regions: Vec<PlanarRegion>,
    residuals: &[Vector3<f64>],
    opts: &SupportOptions,
) -> Vec<PlaneCandidate> {
    let area = cast.target.area();
    let scale = opts.plane_min_deviation * cast.diagonal();
    let mut out: Vec<PlaneCandidate> = regions
        .into_iter()
        .filter(|r| r.area_m2 >= opts.plane_min_area * area)
        .map(|region| {
            let deviation_m2 = region
                .vertices
                .iter()
                .map(|&v| residuals[v].norm_squared())
                .sum();
            PlaneCandidate {
                region,
                deviation_m2,
            }
        })
        .filter(|c| c.deviation_m2 >= c.region.vertices.len() as f64 * scale * scale)
        .collect();
    out.sort_by(|a, b| b.deviation_m2.total_cmp(&a.deviation_m2));
    out
}

/// The physics plate of a region: in its plane, holding the fabric's side.
pub fn plane_support(region: &PlanarRegion, stiffness_n_per_m: f64) -> PlaneSupport {
    PlaneSupport {
        origin: region.origin.coords,
        normal: -region.normal,
        stiffness_n_per_m,
        contact: Some(region.vertices.clone()),
    }
}

/// An in-plane unit axis u of a plane with unit `normal`: the normal's
/// least-aligned coordinate axis, made orthogonal (v = normal × u).
pub fn in_plane_axis(normal: &Vector3<f64>) -> Vector3<f64> {
    let k = normal.iamin();
    let mut e = Vector3::zeros();
    e[k] = 1.0;
    (e - normal * normal.dot(&e)).normalize()
}

/// The plate's outline: the convex hull of `vertices` (of `x`) projected into
/// the plane's (u, v) coordinates about `origin`, m, counter-clockwise seen from
/// the `normal` side.
pub fn extent_polygon(
    origin: &Vector3<f64>,
    normal: &Vector3<f64>,
    u: &Vector3<f64>,
    vertices: &[usize],
    x: &[Point3<f64>],
) -> Vec<[f64; 2]> {
    let v = normal.cross(u);
    let pts: Vec<Point2<f64>> = vertices
        .iter()
        .map(|&i| {
            let r = x[i].coords - origin;
            Point2::new(r.dot(u), r.dot(&v))
        })
        .collect();
    convex_hull(&pts)
        .into_iter()
        .map(|i| [pts[i].x, pts[i].y])
        .collect()
}

/// Normal load of a plate on the fabric at positions `x`, N: Σ κ·depth over the
/// contact vertices.
pub fn plane_load(p: &PlaneSupport, x: &[Point3<f64>]) -> f64 {
    x.iter()
        .enumerate()
        .filter(|(v, _)| p.touches(*v))
        .map(|(_, xi)| p.vertex(&xi.coords).1.norm())
        .sum()
}
