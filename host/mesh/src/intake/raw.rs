//! The triangle soup every reader produces, before welding and validation.

use crate::error::{MeshError, IN_MEMORY};

/// Vertices and triangles exactly as read from a file (units of the file).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex coordinates in the file's units.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions` (polygons already split into fans).
    pub faces: Vec<[usize; 3]>,
}

impl RawMesh {
    /// Append polygon `poly` (vertex indices, as read) split into a triangle fan.
    ///
    /// `face` is the polygon's index in the file, used in the error for an index
    /// out of range or a polygon with fewer than three corners.
    pub fn push_polygon(&mut self, poly: &[i64], face: usize) -> Result<(), MeshError> {
        let nv = self.positions.len();
        if poly.len() < 3 {
            return Err(MeshError::Parse {
                file: IN_MEMORY.to_string(),
                at: format!("face {face}"),
                message: format!("a face needs at least 3 vertices, found {}", poly.len()),
            });
        }
        let mut idx = [0usize; 3];
        for (k, &i) in poly.iter().enumerate() {
            if i < 0 || i as u64 >= nv as u64 {
                return Err(MeshError::BadIndex {
                    file: IN_MEMORY.to_string(),
                    face,
                    index: i,
                    vertices: nv,
                });
            }
            if k < 2 {
                idx[k] = i as usize;
                continue;
            }
            if k == 2 {
                idx[2] = i as usize;
            } else {
                idx = [idx[0], idx[2], i as usize];
            }
            self.faces.push(idx);
        }
        Ok(())
    }

    /// The first vertex with a NaN or infinite coordinate, if any.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.positions
            .iter()
            .position(|p| p.iter().any(|c| !c.is_finite()))
    }
}

/// A parse error at 1-based line `line`.
pub fn at_line(line: usize, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        file: IN_MEMORY.to_string(),
        at: format!("line {line}"),
        message: message.into(),
    }
}

/// A parse error at byte offset `offset`.
pub fn at_byte(offset: usize, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        file: IN_MEMORY.to_string(),
        at: format!("byte {offset}"),
        message: message.into(),
    }
}

/// Parse a decimal number token, naming it in the error.
pub fn number(tok: &str, line: usize, what: &str) -> Result<f64, MeshError> {
    tok.parse::<f64>()
        .map_err(|_| at_line(line, format!("{what}: {tok:?} is not a number")))
}

/// Parse an integer token, naming it in the error.
pub fn integer(tok: &str, line: usize, what: &str) -> Result<i64, MeshError> {
    tok.parse::<i64>()
        .map_err(|_| at_line(line, format!("{what}: {tok:?} is not an integer")))
}

/// Lines of a text file with 1-based numbers, `#` comments stripped, blank lines
/// skipped. Bytes that are not UTF-8 are an error at their line.
pub fn text_lines(bytes: &[u8]) -> impl Iterator<Item = Result<(usize, &str), MeshError>> {
    bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .filter_map(|(i, raw)| {
            let line = match std::str::from_utf8(raw) {
                Ok(s) => s,
                Err(_) => return Some(Err(at_line(i + 1, "not UTF-8 text"))),
            };
            let line = line.split('#').next().unwrap_or("").trim();
            (!line.is_empty()).then_some(Ok((i + 1, line)))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_becomes_fan_and_bad_index_is_named() {
        let mut r = RawMesh {
            positions: vec![[0.0; 3]; 5],
            faces: vec![],
        };
        r.push_polygon(&[0, 1, 2, 3, 4], 0).unwrap();
        assert_eq!(r.faces, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
        let e = r.push_polygon(&[0, 1, 7], 9).unwrap_err();
        assert!(matches!(
            e,
            MeshError::BadIndex {
                face: 9,
                index: 7,
                vertices: 5,
                ..
            }
        ));
        assert!(r.push_polygon(&[0, 1], 3).is_err());
    }
}
