//! PLY (Stanford polygon format), ASCII and binary in either byte order.
//!
//! The header declares elements (`element vertex N`, `element face M`, others) and
//! their properties; `vertex` must have `x y z`, `face` a list property named
//! `vertex_indices` (or `vertex_index`). Other elements and properties are skipped.
//! Counts are never trusted for allocation: the body is read element by element
//! and ends in an error where the bytes run out.

use super::raw::{at_byte, at_line, RawMesh};
use crate::error::{MeshError, IN_MEMORY};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar(Scalar, String),
    List(Scalar, Scalar, String),
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

/// Read a PLY file.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, &'static str), MeshError> {
    let (encoding, elements, body) = header(bytes)?;
    let mut raw = RawMesh::default();
    let kind = match encoding {
        Encoding::Ascii => "ply-ascii",
        Encoding::Little => "ply-binary-le",
        Encoding::Big => "ply-binary-be",
    };
    let mut src = match encoding {
        Encoding::Ascii => Source::Ascii(Ascii::new(&bytes[body..], header_lines(&bytes[..body]))),
        e => Source::Binary {
            bytes,
            at: body,
            big: e == Encoding::Big,
        },
    };
    let mut face_index = 0;
    let mut poly = Vec::new();
    for el in &elements {
        for k in 0..el.count {
            let mut p = [0.0; 3];
            for prop in &el.props {
                match prop {
                    Property::Scalar(t, name) => {
                        let v = src.scalar(*t)?;
                        if el.name == "vertex" {
                            match name.as_str() {
                                "x" => p[0] = v,
                                "y" => p[1] = v,
                                "z" => p[2] = v,
                                _ => {}
                            }
                        }
                    }
                    Property::List(ct, it, name) => {
                        let n = src.scalar(*ct)?;
                        if !(0.0..=1e6).contains(&n) || n.fract() != 0.0 {
                            return Err(src.error(format!("{} {k}: list length {n}", el.name)));
                        }
                        let wanted = el.name == "face"
                            && (name == "vertex_indices" || name == "vertex_index");
                        poly.clear();
                        for _ in 0..n as usize {
                            let v = src.scalar(*it)?;
                            if wanted {
                                if v.fract() != 0.0 || !v.is_finite() {
                                    return Err(
                                        src.error(format!("face {k}: index {v} is not an integer"))
                                    );
                                }
                                poly.push(v as i64);
                            }
                        }
                        if wanted {
                            raw.push_polygon(&poly, face_index)?;
                            face_index += 1;
                        }
                    }
                }
            }
            if el.name == "vertex" {
                raw.positions.push(p);
            }
        }
    }
    Ok((raw, kind))
}

/// Number of header lines (for ASCII body line numbers).
fn header_lines(h: &[u8]) -> usize {
    h.iter().filter(|&&b| b == b'\n').count()
}

fn header(bytes: &[u8]) -> Result<(Encoding, Vec<Element>, usize), MeshError> {
    let mut at = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut line_no = 0;
    loop {
        let Some(len) = bytes[at..].iter().position(|&b| b == b'\n') else {
            return Err(at_line(line_no + 1, "header has no end_header line"));
        };
        line_no += 1;
        let raw = &bytes[at..at + len];
        at += len + 1;
        let line = std::str::from_utf8(raw)
            .map_err(|_| at_line(line_no, "header is not ASCII text"))?
            .trim();
        let tok: Vec<&str> = line.split_whitespace().collect();
        match tok.as_slice() {
            ["ply"] if line_no == 1 => {}
            _ if line_no == 1 => return Err(at_line(1, "missing the `ply` magic line")),
            ["format", f, _] => {
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Little,
                    "binary_big_endian" => Encoding::Big,
                    other => return Err(at_line(line_no, format!("unknown format {other:?}"))),
                })
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, n] => {
                let count = n
                    .parse::<usize>()
                    .map_err(|_| at_line(line_no, format!("element count {n:?} is not a count")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            ["property", "list", ct, it, name] => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| at_line(line_no, "property before any element"))?;
                let (Some(c), Some(i)) = (Scalar::parse(ct), Scalar::parse(it)) else {
                    return Err(at_line(line_no, format!("unknown list types {ct} {it}")));
                };
                el.props.push(Property::List(c, i, name.to_string()));
            }
            ["property", t, name] => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| at_line(line_no, "property before any element"))?;
                let t = Scalar::parse(t)
                    .ok_or_else(|| at_line(line_no, format!("unknown property type {t:?}")))?;
                el.props.push(Property::Scalar(t, name.to_string()));
            }
            ["end_header"] => break,
            _ => return Err(at_line(line_no, format!("unexpected header line {line:?}"))),
        }
    }
    let encoding = encoding.ok_or_else(|| at_line(line_no, "header has no format line"))?;
    let vertex = elements.iter().find(|e| e.name == "vertex");
    let has = |n: &str| {
        vertex.is_some_and(|e| {
            e.props
                .iter()
                .any(|p| matches!(p, Property::Scalar(_, m) if m == n))
        })
    };
    if !(has("x") && has("y") && has("z")) {
        return Err(MeshError::Parse {
            file: IN_MEMORY.to_string(),
            at: "header".to_string(),
            message: "no vertex element with x, y and z properties".to_string(),
        });
    }
    Ok((encoding, elements, at))
}

enum Source<'a> {
    Ascii(Ascii<'a>),
    Binary {
        bytes: &'a [u8],
        at: usize,
        big: bool,
    },
}

impl Source<'_> {
    fn scalar(&mut self, t: Scalar) -> Result<f64, MeshError> {
        match self {
            Self::Ascii(a) => a.number(),
            Self::Binary { bytes, at, big } => {
                let n = t.size();
                let Some(b) = bytes.get(*at..*at + n) else {
                    return Err(MeshError::Truncated {
                        file: IN_MEMORY.to_string(),
                        expected: (*at + n) as u64,
                        found: bytes.len() as u64,
                    });
                };
                *at += n;
                let mut buf = [0u8; 8];
                buf[..n].copy_from_slice(b);
                if *big {
                    buf[..n].reverse();
                }
                Ok(match t {
                    Scalar::I8 => buf[0] as i8 as f64,
                    Scalar::U8 => buf[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([buf[0], buf[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([buf[0], buf[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(buf),
                })
            }
        }
    }

    fn error(&self, message: String) -> MeshError {
        match self {
            Self::Ascii(a) => at_line(a.line, message),
            Self::Binary { at, .. } => at_byte(*at, message),
        }
    }
}

/// Whitespace-separated numbers of an ASCII body, tracking the line.
struct Ascii<'a> {
    rest: &'a [u8],
    line: usize,
}

impl<'a> Ascii<'a> {
    fn new(rest: &'a [u8], header_lines: usize) -> Self {
        Self {
            rest,
            line: header_lines + 1,
        }
    }

    fn number(&mut self) -> Result<f64, MeshError> {
        while let Some((&b, tail)) = self.rest.split_first() {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.rest = tail;
        }
        let len = self
            .rest
            .iter()
            .position(|b| b.is_ascii_whitespace())
            .unwrap_or(self.rest.len());
        if len == 0 {
            return Err(at_line(
                self.line,
                "file ends before the elements the header declares",
            ));
        }
        let tok = &self.rest[..len];
        self.rest = &self.rest[len..];
        std::str::from_utf8(tok)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| {
                at_line(
                    self.line,
                    format!("{:?} is not a number", String::from_utf8_lossy(tok)),
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                        element face 1\nproperty list uchar int vertex_indices\nend_header\n";

    #[test]
    fn ascii_and_both_binary_orders_agree() {
        let ascii = format!("ply\nformat ascii 1.0\n{HEAD}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        let (a, _) = read(ascii.as_bytes()).unwrap();
        for (fmt, big) in [("binary_little_endian", false), ("binary_big_endian", true)] {
            let mut b = format!("ply\nformat {fmt} 1.0\n{HEAD}").into_bytes();
            for p in &a.positions {
                for c in p {
                    let x = *c as f32;
                    b.extend(if big {
                        x.to_be_bytes()
                    } else {
                        x.to_le_bytes()
                    });
                }
            }
            b.push(3);
            for i in 0..3i32 {
                b.extend(if big {
                    i.to_be_bytes()
                } else {
                    i.to_le_bytes()
                });
            }
            let (m, _) = read(&b).unwrap();
            assert_eq!(m, a);
        }
    }

    #[test]
    fn truncated_binary_and_short_ascii_are_errors() {
        let mut b = format!("ply\nformat binary_little_endian 1.0\n{HEAD}").into_bytes();
        b.extend([0u8; 20]);
        assert!(matches!(read(&b).unwrap_err(), MeshError::Truncated { .. }));
        let s = format!("ply\nformat ascii 1.0\n{HEAD}0 0 0\n1 0 0\n");
        let e = read(s.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("line 12"), "{e}");
    }
}
