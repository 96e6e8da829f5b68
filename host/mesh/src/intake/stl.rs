//! STL, ASCII and binary.
//!
//! Binary: an 80-byte header, a little-endian u32 triangle count, then 50 bytes per
//! triangle (normal, three vertices as 3 × f32, a u16 attribute). A file whose size is
//! exactly 84 + 50·n for its count is binary even when its header starts with
//! `solid` (many exporters write that); otherwise a file starting with `solid` is
//! ASCII. Facet normals are ignored: orientation comes from the vertex order.

use super::raw::{at_line, number, RawMesh};
use crate::error::{MeshError, IN_MEMORY};

/// Largest triangle count accepted from a binary header (a 1.6 GB file).
pub const MAX_TRIANGLES: u64 = 1 << 25;

/// Read an STL file of either flavour.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, &'static str), MeshError> {
    if let Some(n) = binary_count(bytes) {
        if 84 + 50 * n == bytes.len() as u64 {
            return read_binary(bytes).map(|m| (m, "stl-binary"));
        }
    }
    let head = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    if bytes[head..].starts_with(b"solid") {
        return read_ascii(bytes).map(|m| (m, "stl-ascii"));
    }
    read_binary(bytes).map(|m| (m, "stl-binary"))
}

fn binary_count(bytes: &[u8]) -> Option<u64> {
    let c: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u32::from_le_bytes(c) as u64)
}

/// Read a binary STL; refuses a count above [`MAX_TRIANGLES`] or beyond the file's end
/// before allocating anything for it.
pub fn read_binary(bytes: &[u8]) -> Result<RawMesh, MeshError> {
    let file = || IN_MEMORY.to_string();
    let Some(n) = binary_count(bytes) else {
        return Err(MeshError::Truncated {
            file: file(),
            expected: 84,
            found: bytes.len() as u64,
        });
    };
    if n > MAX_TRIANGLES {
        return Err(MeshError::TooLarge {
            file: file(),
            what: "triangles",
            count: n,
            limit: MAX_TRIANGLES,
        });
    }
    let expected = 84 + 50 * n;
    if (bytes.len() as u64) < expected {
        return Err(MeshError::Truncated {
            file: file(),
            expected,
            found: bytes.len() as u64,
        });
    }
    let n = n as usize;
    let mut raw = RawMesh {
        positions: Vec::with_capacity(3 * n),
        faces: Vec::with_capacity(n),
    };
    for rec in bytes[84..84 + 50 * n].chunks_exact(50) {
        for k in 0..3 {
            let at = 12 + 12 * k;
            let c = |j: usize| {
                let b = [
                    rec[at + 4 * j],
                    rec[at + 4 * j + 1],
                    rec[at + 4 * j + 2],
                    rec[at + 4 * j + 3],
                ];
                f32::from_le_bytes(b) as f64
            };
            raw.positions.push([c(0), c(1), c(2)]);
        }
        let v = raw.positions.len();
        raw.faces.push([v - 3, v - 2, v - 1]);
    }
    Ok(raw)
}

/// Read an ASCII STL (one or more `solid … endsolid` blocks).
pub fn read_ascii(bytes: &[u8]) -> Result<RawMesh, MeshError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        at_line(
            line,
            "not ASCII text (and its size does not match a binary STL)",
        )
    })?;
    let mut raw = RawMesh::default();
    let mut corners: Vec<i64> = Vec::with_capacity(3);
    let mut in_loop = false;
    let mut facets = 0;
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let mut tok = line.split_whitespace();
        match tok.next() {
            Some("vertex") => {
                if !in_loop {
                    return Err(at_line(n, "`vertex` outside `outer loop`"));
                }
                let mut p = [0.0; 3];
                for c in &mut p {
                    let t = tok
                        .next()
                        .ok_or_else(|| at_line(n, "vertex needs 3 coordinates"))?;
                    *c = number(t, n, "vertex coordinate")?;
                }
                corners.push(raw.positions.len() as i64);
                raw.positions.push(p);
            }
            Some("outer") => {
                if in_loop {
                    return Err(at_line(n, "`outer loop` inside another loop"));
                }
                in_loop = true;
                corners.clear();
            }
            Some("endloop") => {
                if !in_loop {
                    return Err(at_line(n, "`endloop` without `outer loop`"));
                }
                in_loop = false;
                raw.push_polygon(&corners, facets).map_err(|_| {
                    at_line(
                        n,
                        format!("facet {facets} has {} vertices, needs 3", corners.len()),
                    )
                })?;
                facets += 1;
            }
            Some("facet" | "endfacet" | "solid" | "endsolid") | None => {}
            Some(other) => return Err(at_line(n, format!("unexpected keyword {other:?}"))),
        }
    }
    if in_loop {
        return Err(at_line(text.lines().count(), "file ends inside a facet"));
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(n_claimed: u32, records: usize) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend(n_claimed.to_le_bytes());
        for t in 0..records {
            b.extend([0u8; 12]);
            for k in 0..3 {
                for c in [t as f32, k as f32, (t * k) as f32] {
                    b.extend(c.to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
        b
    }

    #[test]
    fn huge_claimed_count_is_refused_before_allocation() {
        let e = read(&binary(1 << 31, 1)).unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::TooLarge {
                    count: 2147483648,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn truncated_binary_reports_sizes() {
        let mut b = binary(3, 3);
        b.truncate(84 + 50 * 2 + 7);
        let e = read(&b).unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::Truncated {
                    expected: 234,
                    found: 191,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn binary_with_solid_header_is_binary() {
        let mut b = binary(2, 2);
        b[..5].copy_from_slice(b"solid");
        let (m, kind) = read(&b).unwrap();
        assert_eq!(kind, "stl-binary");
        assert_eq!((m.positions.len(), m.faces.len()), (6, 2));
    }

    #[test]
    fn ascii_errors_name_the_line() {
        let s = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 zero\n";
        let e = read(s.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("line 5"), "{e}");
    }
}
