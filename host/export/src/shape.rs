//! The predicted shape: PLY with per-vertex deviation from the target and a
//! per-face wrinkle flag, and plain OBJ, both in metres.
//!
//! Deviation of a vertex is its distance to the other surface (closest point,
//! not the same-index vertex), m. A face is flagged as wrinkled when its
//! smaller principal stretch (square root of the smaller eigenvalue of C = FᵀF,
//! F the deformation gradient from the flat panel) is below 1 − `tolerance`: a
//! membrane cannot carry compression, so a compressed direction buckles into
//! wrinkles (the paper's Fig. 16 predicts wrinkles the same way).

use formwork_mesh::{Bvh, TriMesh};
use std::fmt::Write;

/// Inputs that do not describe one shape.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// A per-vertex or per-face array has the wrong length.
    #[error("{what} has {found} entries for {expected} {of}")]
    Length {
        /// Which array.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The count it must match.
        expected: usize,
        /// "vertices" or "faces".
        of: &'static str,
    },
    /// A coordinate or value is NaN or infinite.
    #[error("non-finite {what} at index {index}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Where.
        index: usize,
    },
    /// A mesh without a triangle.
    #[error("{what} has no triangle")]
    Empty {
        /// Which mesh.
        what: String,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {vertex}, but there are {count} vertices")]
    BadFace {
        /// Face index.
        face: usize,
        /// The index given.
        vertex: usize,
        /// Vertex count.
        count: usize,
    },
}

/// Every position finite and every face on existing vertices.
pub(super) fn check_mesh(mesh: &TriMesh) -> Result<(), ShapeError> {
    if let Some(i) = mesh
        .positions
        .iter()
        .position(|p| !p.coords.iter().all(|c| c.is_finite()))
    {
        return Err(ShapeError::NonFinite {
            what: "position",
            index: i,
        });
    }
    let count = mesh.positions.len();
    for (face, f) in mesh.faces.iter().enumerate() {
        if let Some(&vertex) = f.iter().find(|&&v| v >= count) {
            return Err(ShapeError::BadFace {
                face,
                vertex,
                count,
            });
        }
    }
    Ok(())
}

/// Distance from every vertex of `from` to the surface `to`, m.
pub fn surface_deviation(from: &TriMesh, to: &TriMesh) -> Vec<f64> {
    let bvh = Bvh::new(to);
    from.positions
        .iter()
        .map(|p| {
            bvh.closest_point(to, p)
                .map_or(f64::INFINITY, |c| c.distance)
        })
        .collect()
}

/// The predicted shape as ASCII PLY: vertices with `deviation` (m), faces with
/// `wrinkle` (0/1).
pub fn shape_ply(
    mesh: &TriMesh,
    deviation: &[f64],
    wrinkled: &[bool],
) -> Result<String, ShapeError> {
    check_mesh(mesh)?;
    if deviation.len() != mesh.positions.len() {
        return Err(ShapeError::Length {
            what: "deviation",
            found: deviation.len(),
            expected: mesh.positions.len(),
            of: "vertices",
        });
    }
    if wrinkled.len() != mesh.faces.len() {
        return Err(ShapeError::Length {
            what: "wrinkle flags",
            found: wrinkled.len(),
            expected: mesh.faces.len(),
            of: "faces",
        });
    }
    if let Some(i) = deviation.iter().position(|d| !d.is_finite()) {
        return Err(ShapeError::NonFinite {
            what: "deviation",
            index: i,
        });
    }
    let mut s = String::with_capacity(64 * (mesh.positions.len() + mesh.faces.len()) + 512);
    s.push_str("ply\nformat ascii 1.0\n");
    s.push_str("comment formwork predicted shape; coordinates in metres\n");
    s.push_str("comment deviation: distance to the target surface, metres\n");
    s.push_str("comment wrinkle: 1 when the face's smaller principal stretch is compressive\n");
    let _ = writeln!(s, "element vertex {}", mesh.positions.len());
    s.push_str(
        "property double x\nproperty double y\nproperty double z\nproperty double deviation\n",
    );
    let _ = writeln!(s, "element face {}", mesh.faces.len());
    s.push_str("property list uchar int vertex_indices\nproperty uchar wrinkle\nend_header\n");
    for (p, d) in mesh.positions.iter().zip(deviation) {
        let _ = writeln!(s, "{} {} {} {}", p.x, p.y, p.z, d);
    }
    for (f, w) in mesh.faces.iter().zip(wrinkled) {
        let _ = writeln!(s, "3 {} {} {} {}", f[0], f[1], f[2], u8::from(*w));
    }
    Ok(s)
}

/// The predicted shape as Wavefront OBJ (1-based indices), metres.
pub fn shape_obj(mesh: &TriMesh, name: &str) -> Result<String, ShapeError> {
    check_mesh(mesh)?;
    let mut s = String::with_capacity(40 * (mesh.positions.len() + mesh.faces.len()) + 128);
    s.push_str("# formwork predicted shape; coordinates in metres\n");
    let _ = writeln!(s, "o {}", name.replace(char::is_whitespace, "_"));
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    for f in &mesh.faces {
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    fn tetra() -> TriMesh {
        TriMesh::new(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
    }

    #[test]
    fn ply_header_counts_match_the_body() {
        let m = tetra();
        let ply = shape_ply(
            &m,
            &[0.0, 0.001, 0.002, 0.003],
            &[false, true, false, false],
        )
        .unwrap();
        let (head, body) = ply.split_once("end_header\n").unwrap();
        assert!(head.contains("element vertex 4") && head.contains("element face 4"));
        let lines: Vec<&str> = body.lines().collect();
        assert_eq!(lines.len(), 8);
        assert_eq!(lines[1], "1 0 0 0.001");
        assert_eq!(lines[5], "3 0 1 3 1");
        let obj = shape_obj(&m, "my shape").unwrap();
        assert!(obj.contains("o my_shape\n") && obj.contains("f 2 3 4\n"));
    }

    #[test]
    fn mismatched_or_bad_data_is_refused() {
        let m = tetra();
        let e = shape_ply(&m, &[0.0; 3], &[false; 4]).unwrap_err();
        assert_eq!(e.to_string(), "deviation has 3 entries for 4 vertices");
        let e = shape_ply(&m, &[0.0, f64::NAN, 0.0, 0.0], &[false; 4]).unwrap_err();
        assert_eq!(
            e,
            ShapeError::NonFinite {
                what: "deviation",
                index: 1
            }
        );
        let mut bad = tetra();
        bad.faces[2][1] = 9;
        assert!(matches!(
            shape_obj(&bad, "x"),
            Err(ShapeError::BadFace {
                face: 2,
                vertex: 9,
                ..
            })
        ));
    }

    #[test]
    fn deviation_is_the_distance_to_the_other_surface() {
        let m = tetra();
        let mut moved = tetra();
        for p in &mut moved.positions {
            p.z -= 0.5;
        }
        let d = surface_deviation(&m, &moved);
        // The apex's nearest point on the lowered copy is the lowered apex.
        assert!((d[3] - 0.5).abs() < 1e-12);
        assert!(d.iter().all(|x| x.is_finite() && *x >= 0.0));
        assert!(surface_deviation(&m, &m).iter().all(|x| x.abs() < 1e-12));
    }
}
