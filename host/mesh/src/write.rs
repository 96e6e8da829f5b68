//! Writing a [`TriMesh`] in the intake formats (coordinates in metres, as stored);
//! files are replaced atomically through [`formwork_atomic::write_atomic`].

use super::TriMesh;
use std::fmt::Write as _;

/// Output encodings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Wavefront OBJ.
    Obj,
    /// ASCII STL.
    StlAscii,
    /// Binary STL (coordinates rounded to f32).
    StlBinary,
    /// ASCII PLY.
    PlyAscii,
    /// Binary little-endian PLY (f64 coordinates, u32 indices).
    PlyLittle,
    /// Binary big-endian PLY (f64 coordinates, u32 indices).
    PlyBig,
    /// OFF.
    Off,
}

/// Encode `mesh` as the bytes of a file in `enc`. Coordinates in text formats keep
/// full f64 precision (shortest round-trip representation).
pub fn encode(mesh: &TriMesh, enc: Encoding) -> Vec<u8> {
    let mut s = String::new();
    match enc {
        Encoding::Obj => {
            for p in &mesh.positions {
                let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
            }
            for f in &mesh.faces {
                let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
            }
        }
        Encoding::StlAscii => {
            s.push_str("solid formwork\n");
            for f in 0..mesh.faces.len() {
                let n = mesh.face_normal(f);
                let _ = writeln!(s, "facet normal {} {} {}\nouter loop", n.x, n.y, n.z);
                for p in mesh.corners(f) {
                    let _ = writeln!(s, "vertex {} {} {}", p.x, p.y, p.z);
                }
                s.push_str("endloop\nendfacet\n");
            }
            s.push_str("endsolid formwork\n");
        }
        Encoding::StlBinary => {
            let mut b = vec![0u8; 80];
            b[..8].copy_from_slice(b"formwork");
            b.extend((mesh.faces.len() as u32).to_le_bytes());
            for f in 0..mesh.faces.len() {
                let n = mesh.face_normal(f);
                for c in [n.x, n.y, n.z] {
                    b.extend((c as f32).to_le_bytes());
                }
                for p in mesh.corners(f) {
                    for c in [p.x, p.y, p.z] {
                        b.extend((c as f32).to_le_bytes());
                    }
                }
                b.extend([0u8; 2]);
            }
            return b;
        }
        Encoding::PlyAscii | Encoding::PlyLittle | Encoding::PlyBig => {
            let (fmt, scalar) = match enc {
                Encoding::PlyAscii => ("ascii", "float"),
                Encoding::PlyLittle => ("binary_little_endian", "double"),
                _ => ("binary_big_endian", "double"),
            };
            let _ = write!(
                s,
                "ply\nformat {fmt} 1.0\ncomment formwork\nelement vertex {}\n\
                 property {scalar} x\nproperty {scalar} y\nproperty {scalar} z\n\
                 element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
                mesh.positions.len(),
                mesh.faces.len()
            );
            if enc == Encoding::PlyAscii {
                for p in &mesh.positions {
                    let _ = writeln!(s, "{} {} {}", p.x, p.y, p.z);
                }
                for f in &mesh.faces {
                    let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
                }
            } else {
                let big = enc == Encoding::PlyBig;
                let mut b = s.into_bytes();
                for p in &mesh.positions {
                    for c in [p.x, p.y, p.z] {
                        b.extend(if big {
                            c.to_be_bytes()
                        } else {
                            c.to_le_bytes()
                        });
                    }
                }
                for f in &mesh.faces {
                    b.push(3);
                    for &v in f {
                        let v = v as u32;
                        b.extend(if big {
                            v.to_be_bytes()
                        } else {
                            v.to_le_bytes()
                        });
                    }
                }
                return b;
            }
        }
        Encoding::Off => {
            let _ = writeln!(s, "OFF\n{} {} 0", mesh.positions.len(), mesh.faces.len());
            for p in &mesh.positions {
                let _ = writeln!(s, "{} {} {}", p.x, p.y, p.z);
            }
            for f in &mesh.faces {
                let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
            }
        }
    }
    s.into_bytes()
}
