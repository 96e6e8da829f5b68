//! Rest shapes: each triangle's corners in its panel's 2-D frame (m, x = warp).

use nalgebra::{Point3, Vector2, Vector3};

use super::PhysicsError;

/// Rest corners of a flat mesh lying in z = 0 (one panel, x = warp): the x, y
/// coordinates of each triangle's vertices. Errors when a vertex is off the plane
/// by more than 1e-9 of the mesh size.
pub fn rest_from_flat(
    positions: &[Point3<f64>],
    faces: &[[usize; 3]],
) -> Result<Vec<[Vector2<f64>; 3]>, PhysicsError> {
    let size = positions
        .iter()
        .map(|p| p.coords.abs().max())
        .fold(0.0, f64::max);
    if let Some(v) = positions
        .iter()
        .position(|p| p.z.abs() > 1e-9 * size.max(f64::MIN_POSITIVE))
    {
        return Err(PhysicsError::NotFlat {
            vertex: v,
            z: positions[v].z,
        });
    }
    Ok(faces
        .iter()
        .map(|f| f.map(|v| positions[v].xy().coords))
        .collect())
}

/// Rest corners of a curved surface whose triangles are each cut flat as they
/// are (the unstressed shape is the given one): every triangle is laid into its
/// own plane isometrically, with the 2-D x axis (warp) along `warp` projected
/// onto the triangle (or along its first edge where `warp` is normal to it).
pub fn rest_from_surface(
    positions: &[Point3<f64>],
    faces: &[[usize; 3]],
    warp: &Vector3<f64>,
) -> Vec<[Vector2<f64>; 3]> {
    rest_from_surface_field(positions, faces, |_| *warp)
}

/// As [`rest_from_surface`], with the warp direction a function of the
/// triangle's centroid (m) — e.g. circumferential on a cylinder.
pub fn rest_from_surface_field(
    positions: &[Point3<f64>],
    faces: &[[usize; 3]],
    warp_at: impl Fn(&Point3<f64>) -> Vector3<f64>,
) -> Vec<[Vector2<f64>; 3]> {
    faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| positions[v].coords);
            let warp = warp_at(&Point3::from((a + b + c) / 3.0));
            let n = (b - a)
                .cross(&(c - a))
                .try_normalize(0.0)
                .unwrap_or_else(Vector3::z);
            let e1 = (warp - n * n.dot(&warp))
                .try_normalize(1e-9)
                .or_else(|| (b - a).try_normalize(0.0))
                .unwrap_or_else(Vector3::x);
            let e2 = n.cross(&e1);
            [a, b, c].map(|p| Vector2::new((p - a).dot(&e1), (p - a).dot(&e2)))
        })
        .collect()
}
