//! A small software renderer for the report: a triangle mesh drawn as inline
//! SVG polygons, coloured by a per-vertex scalar and Lambert-shaded.
//!
//! Orthographic camera at azimuth φ and elevation θ (radians, design frame,
//! z up): the view direction towards the camera is
//! f = (cos θ cos φ, cos θ sin φ, sin θ), right r = normalize(ẑ × f) and up
//! u = f × r. A point projects to (p·r, p·u) with depth p·f. Faces are drawn
//! back to front by their mean depth (painter's algorithm), which is exact for
//! a convex surface and close enough for a preview elsewhere; back faces are
//! kept and shaded darker so an open mesh's inside reads as inside.

use formwork_design::render::ramp;
use formwork_mesh::TriMesh;
use nalgebra::{Point3, Vector3};
use std::fmt::Write;

/// A view of the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Azimuth about z, rad.
    pub azimuth: f64,
    /// Elevation above the xy-plane, rad.
    pub elevation: f64,
}

/// Renders `mesh` as an `<svg>` element of `width` × `height` px, each face
/// coloured by the mean of `values` at its corners scaled by `1/vmax`.
pub fn render_mesh_svg(
    mesh: &TriMesh,
    values: &[f64],
    vmax: f64,
    view: &View,
    width: f64,
    height: f64,
) -> String {
    let (ce, se) = (view.elevation.cos(), view.elevation.sin());
    let f = Vector3::new(ce * view.azimuth.cos(), ce * view.azimuth.sin(), se);
    let r = Vector3::z()
        .cross(&f)
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::x);
    let u = f.cross(&r);
    let light = (f + u * 0.6 + r * 0.3).normalize();
    let proj: Vec<(f64, f64)> = mesh
        .positions
        .iter()
        .map(|p| (p.coords.dot(&r), p.coords.dot(&u)))
        .collect();
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    );
    if proj.is_empty() || mesh.faces.is_empty() {
        s.push_str("</svg>");
        return s;
    }
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in &proj {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let margin = 8.0;
    let scale = ((width - 2.0 * margin) / (x1 - x0).max(1e-12))
        .min((height - 2.0 * margin) / (y1 - y0).max(1e-12));
    let cx = 0.5 * (width - scale * (x1 - x0)) - scale * x0;
    let cy = 0.5 * (height - scale * (y1 - y0)) + scale * y1;
    let screen = |i: usize| (cx + scale * proj[i].0, cy - scale * proj[i].1);
    let depth = |p: &Point3<f64>| p.coords.dot(&f);
    let mut order: Vec<(f64, usize)> = (0..mesh.faces.len())
        .map(|k| {
            let [a, b, c] = mesh.corners(k);
            ((depth(&a) + depth(&b) + depth(&c)) / 3.0, k)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let inv = if vmax > 0.0 && vmax.is_finite() {
        1.0 / vmax
    } else {
        0.0
    };
    for (_, k) in order {
        let face = mesh.faces[k];
        let n = mesh.face_normal(k);
        let facing = n.dot(&f);
        let lambert = n.dot(&light).abs();
        let shade = if facing >= 0.0 {
            0.35 + 0.65 * lambert
        } else {
            0.25 + 0.25 * lambert
        };
        let mean = face
            .iter()
            .map(|&v| values.get(v).copied().unwrap_or(0.0))
            .sum::<f64>()
            / 3.0;
        let [cr, cg, cb] = ramp(mean * inv).map(|c| (c as f64 * shade).round() as u8);
        let pts: Vec<String> = face
            .iter()
            .map(|&v| {
                let (x, y) = screen(v);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        let _ = write!(
            s,
            "<polygon points=\"{}\" fill=\"#{cr:02x}{cg:02x}{cb:02x}\" stroke=\"#{cr:02x}{cg:02x}{cb:02x}\" stroke-width=\"0.4\"/>",
            pts.join(" ")
        );
    }
    s.push_str("</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_are_drawn_back_to_front() {
        // Two parallel squares' triangles; seen from +x the far one (x = 0) must
        // come first.
        let mesh = TriMesh::new(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(1.0, 1.0, 0.0),
                Point3::new(1.0, 0.0, 1.0),
            ],
            vec![[3, 4, 5], [0, 1, 2]],
        );
        let values = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let view = View {
            azimuth: 0.0,
            elevation: 0.0,
        };
        let svg = render_mesh_svg(&mesh, &values, 1.0, &view, 200.0, 100.0);
        let fills: Vec<[u8; 3]> = svg
            .split("fill=\"#")
            .skip(1)
            .map(|t| [0, 2, 4].map(|i| u8::from_str_radix(&t[i..i + 2], 16).unwrap()))
            .collect();
        assert_eq!(fills.len(), 2);
        assert!(
            fills[0][2] > fills[0][0],
            "far (blue) face first: {fills:?}"
        );
        assert!(fills[1][0] > fills[1][2], "near (red) face last: {fills:?}");
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
    }
}
