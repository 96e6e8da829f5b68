//! OFF (Object File Format), ASCII.
//!
//! `OFF` (or a variant such as `COFF`, `NOFF`), then `nv nf ne`, then `nv` lines
//! starting with x y z (extra colour or normal values ignored), then `nf` lines
//! `n i₁ … iₙ` (extra colour values ignored). `#` starts a comment. The counts may
//! sit on the keyword line.

use super::raw::{at_line, integer, number, text_lines, RawMesh};
use crate::error::MeshError;

/// Read an OFF file.
pub fn read(bytes: &[u8]) -> Result<RawMesh, MeshError> {
    let mut lines = text_lines(bytes);
    let mut next = |what: &str| -> Result<(usize, &str), MeshError> {
        match lines.next() {
            Some(r) => r,
            None => Err(at_line(
                bytes.iter().filter(|&&b| b == b'\n').count() + 1,
                format!("file ends before {what}"),
            )),
        }
    };
    let (n0, first) = next("the OFF keyword")?;
    let Some(rest) = first
        .split_whitespace()
        .next()
        .filter(|k| k.ends_with("OFF"))
        .map(|k| first[first.find(k).unwrap_or(0) + k.len()..].trim())
    else {
        return Err(at_line(n0, "missing the OFF keyword"));
    };
    let (nc, counts) = if rest.is_empty() {
        next("the element counts")?
    } else {
        (n0, rest)
    };
    let mut tok = counts.split_whitespace();
    let mut count = |what: &str| -> Result<usize, MeshError> {
        let t = tok
            .next()
            .ok_or_else(|| at_line(nc, format!("missing the {what} count")))?;
        let v = integer(t, nc, what)?;
        usize::try_from(v).map_err(|_| at_line(nc, format!("negative {what} count {v}")))
    };
    let nv = count("vertex")?;
    let nf = count("face")?;
    // Each element needs at least one line: a count beyond the file's size is a lie,
    // and must not size an allocation.
    let mut raw = RawMesh {
        positions: Vec::with_capacity(nv.min(bytes.len() / 6)),
        faces: Vec::with_capacity(nf.min(bytes.len() / 8)),
    };
    for k in 0..nv {
        let (n, line) = next(&format!("vertex {k} of {nv}"))?;
        let mut t = line.split_whitespace();
        let mut p = [0.0; 3];
        for c in &mut p {
            let s = t
                .next()
                .ok_or_else(|| at_line(n, format!("vertex {k} needs 3 coordinates")))?;
            *c = number(s, n, "vertex coordinate")?;
        }
        raw.positions.push(p);
    }
    let mut poly = Vec::new();
    for f in 0..nf {
        let (n, line) = next(&format!("face {f} of {nf}"))?;
        let mut t = line.split_whitespace();
        let k = integer(t.next().unwrap_or(""), n, "corner count")?;
        if !(3..=1_000_000).contains(&k) {
            return Err(at_line(n, format!("face {f} has {k} corners")));
        }
        poly.clear();
        for _ in 0..k {
            let s = t
                .next()
                .ok_or_else(|| at_line(n, format!("face {f} lists fewer than {k} vertices")))?;
            poly.push(integer(s, n, "vertex index")?);
        }
        raw.push_polygon(&poly, f)?;
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_quads_comments_and_counts_on_keyword_line() {
        let s = "OFF 4 1 0 # a quad\n0 0 0\n1 0 0\n1 1 0 0.5 0.5 0.5\n0 1 0\n\n4 0 1 2 3 255 0 0\n";
        let m = read(s.as_bytes()).unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn lying_counts_are_errors_not_allocations() {
        let e = read(b"OFF\n4000000000 1 0\n0 0 0\n").unwrap_err();
        assert!(e.to_string().contains("file ends before vertex 1"), "{e}");
        let e = read(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::BadIndex {
                    face: 0,
                    index: 3,
                    ..
                }
            ),
            "{e}"
        );
    }
}
