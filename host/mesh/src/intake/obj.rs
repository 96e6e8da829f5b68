//! Wavefront OBJ through `tobj`: every object and group merged into one soup,
//! polygons triangulated, materials ignored.

use super::raw::RawMesh;
use crate::error::{MeshError, IN_MEMORY};

/// Read an OBJ file.
pub fn read(bytes: &[u8]) -> Result<RawMesh, MeshError> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut reader = std::io::Cursor::new(bytes);
    let (models, _) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed)).map_err(
            |e| MeshError::Parse {
                file: IN_MEMORY.to_string(),
                at: "obj".to_string(),
                message: e.to_string(),
            },
        )?;
    let mut raw = RawMesh::default();
    let mut face = 0;
    for model in &models {
        let m = &model.mesh;
        let base = raw.positions.len() as i64;
        raw.positions
            .extend(m.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        for tri in m.indices.chunks_exact(3) {
            let poly = [
                base + tri[0] as i64,
                base + tri[1] as i64,
                base + tri[2] as i64,
            ];
            raw.push_polygon(&poly, face)?;
            face += 1;
        }
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merges_objects_and_triangulates() {
        let s = "o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf -3 -2 -1\n";
        let m = read(s.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 7);
        assert_eq!(m.faces.len(), 3);
        assert!(m.faces.iter().flatten().all(|&i| i < 7));
    }
}
