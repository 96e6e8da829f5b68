//! The design's structural checks: indices in range, finite coordinates, one owner
//! per sewn face, seams that join matching vertices, a unit orientation, and (in
//! [`super::support_check`]) the supports.

use super::{Design, ModelError};

fn invalid(what: impl Into<String>, at: impl Into<String>) -> ModelError {
    ModelError::Invalid {
        what: what.into(),
        at: at.into(),
    }
}

impl Design {
    /// Checks every structural invariant: indices in range, finite coordinates, each
    /// sewn face owned by exactly one panel triangle with matching corners, ids equal
    /// to positions, seam sides of equal length that map to the same sewn vertices,
    /// and supports that name existing sewn vertices (cables in loops of three or more)
    /// with usable numbers: finite anchors and points, positive rest lengths and
    /// stiffnesses, unit normals.
    pub fn validate(&self) -> Result<(), ModelError> {
        let nv = self.mesh.positions.len();
        let nf = self.mesh.faces.len();
        for (v, p) in self.mesh.positions.iter().enumerate() {
            if p.iter().any(|c| !c.is_finite()) {
                return Err(invalid("non-finite position", format!("sewn vertex {v}")));
            }
        }
        for (f, face) in self.mesh.faces.iter().enumerate() {
            if face.iter().any(|&v| v >= nv) {
                return Err(invalid(
                    "vertex index out of range",
                    format!("sewn face {f}"),
                ));
            }
        }
        let mut owned = vec![false; nf];
        for (i, p) in self.panels.iter().enumerate() {
            let at = |what: &str| format!("panel {i} {what}");
            if p.id != i {
                return Err(invalid(
                    format!("panel id {} at position {i}", p.id),
                    at(""),
                ));
            }
            if p.sewn_vertices.len() != p.vertices_2d.len() {
                return Err(invalid(
                    "sewn_vertices and vertices_2d differ in length",
                    at(""),
                ));
            }
            if p.sewn_faces.len() != p.triangles.len() {
                return Err(invalid("sewn_faces and triangles differ in length", at("")));
            }
            for (k, q) in p.vertices_2d.iter().enumerate() {
                if q.iter().any(|c| !c.is_finite()) {
                    return Err(invalid(
                        "non-finite 2-D coordinate",
                        at(&format!("vertex {k}")),
                    ));
                }
                if p.sewn_vertices[k] >= nv {
                    return Err(invalid(
                        "sewn vertex out of range",
                        at(&format!("vertex {k}")),
                    ));
                }
            }
            for (t, tri) in p.triangles.iter().enumerate() {
                let f = p.sewn_faces[t];
                if tri.iter().any(|&k| k >= p.vertices_2d.len()) || f >= nf {
                    return Err(invalid("index out of range", at(&format!("triangle {t}"))));
                }
                if owned[f] {
                    return Err(invalid("sewn face owned twice", format!("sewn face {f}")));
                }
                owned[f] = true;
                if tri.map(|k| p.sewn_vertices[k]) != self.mesh.faces[f] {
                    return Err(invalid(
                        "corners differ from the sewn face",
                        at(&format!("triangle {t}")),
                    ));
                }
            }
        }
        if let Some(f) = owned.iter().position(|o| !o) {
            return Err(invalid("sewn face in no panel", format!("sewn face {f}")));
        }
        for (i, s) in self.seams.iter().enumerate() {
            let at = |what: &str| format!("seam {i} {what}");
            if s.id != i {
                return Err(invalid(format!("seam id {} at position {i}", s.id), at("")));
            }
            let np = self.panels.len();
            if s.panels[0] >= np || s.panels[1] >= np {
                return Err(invalid("panel index out of range", at("")));
            }
            let n = s.sewn_vertices.len();
            if s.sides[0].len() != n || s.sides[1].len() != n || n < 2 {
                return Err(invalid("sides differ in length or have < 2 points", at("")));
            }
            for side in 0..2 {
                let panel = &self.panels[s.panels[side]];
                for (j, &k) in s.sides[side].iter().enumerate() {
                    if k >= panel.sewn_vertices.len()
                        || panel.sewn_vertices[k] != s.sewn_vertices[j]
                    {
                        return Err(invalid(
                            "side vertex does not map to the seam's sewn vertex",
                            at(&format!("side {side} point {j}")),
                        ));
                    }
                }
            }
        }
        if let Some(o) = &self.orientation {
            let n = o.up.iter().map(|c| c * c).sum::<f64>().sqrt();
            if !n.is_finite() || (n - 1.0).abs() > 1e-6 {
                return Err(invalid("orientation is not a unit vector", "orientation"));
            }
        }
        self.validate_supports()
    }
}
