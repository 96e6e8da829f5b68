//! `predicted.glb`: the target and the predicted shape as binary glTF 2.0, for
//! Blender, three.js and any glTF viewer.
//!
//! Two nodes, `target` and `predicted`, each with its own mesh of one indexed
//! triangle primitive: `POSITION` and `NORMAL` (float VEC3, area-weighted unit
//! vertex normals), `COLOR_0` (float VEC3, linear RGB: the deviation on the
//! report's colour ramp, 0 to the larger shape's largest deviation) and
//! `_DEVIATION` (float SCALAR, the vertex's distance to the other surface, m),
//! indices unsigned 32-bit. One double-sided, non-metallic material lets the
//! vertex colours show.
//!
//! Units and axes: metres; glTF is y-up, so a point p of the design is written
//! in the rig frame (origin o, axes x, y and z = d, the hanging direction:
//! z up during the cast) turned a quarter turn about x,
//! (X, Y, Z)_glTF = (x_rig, z_rig, −y_rig) — a rotation, so the faces keep
//! their winding. The file is a 12-byte header, a JSON chunk padded with
//! spaces and a BIN chunk padded with zeros, both to 4 bytes; every buffer view
//! starts on a 4-byte boundary and every accessor carries its min and max
//! (computed from the f32 values written, as validators compare them).

use super::frame::ShapeFrame;
use super::shape::{check_mesh, ShapeError};
use formwork_design::render::ramp;
use formwork_mesh::TriMesh;
use serde_json::{json, Value};

/// One shape to write: its mesh (design frame, m) and each vertex's distance
/// to the other shape, m.
#[derive(Clone, Copy, Debug)]
pub struct GltfShape<'a> {
    /// Node and mesh name.
    pub name: &'a str,
    /// The mesh, m.
    pub mesh: &'a TriMesh,
    /// Per-vertex deviation, m.
    pub deviation: &'a [f64],
}

/// Rig-frame coordinates (z up) in glTF's y-up axes: (x, z, −y), a quarter
/// turn about x.
fn y_up([x, y, z]: [f64; 3]) -> [f32; 3] {
    [x as f32, z as f32, -y as f32]
}

/// `buf` padded with `byte` to a multiple of 4 bytes.
fn pad(buf: &mut Vec<u8>, byte: u8) {
    buf.resize(buf.len().next_multiple_of(4), byte);
}

/// sRGB channel (0–255) to linear (0–1), the IEC 61966-2-1 transfer function:
/// glTF vertex colours are linear.
fn srgb_to_linear(c: u8) -> f32 {
    let s = f64::from(c) / 255.0;
    let l = if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    };
    l as f32
}

/// The binary chunk being built and the JSON records that describe it.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    /// Appends one accessor of `count` elements of type `kind` (`VEC3`,
    /// `SCALAR`) and glTF component type `component` (5126 float, 5125
    /// unsigned int), little-endian `bytes`, with its `(min, max)`, in its own
    /// 4-byte aligned buffer view for `target` (34962 vertex attributes, 34963
    /// indices); returns the accessor index.
    fn push(
        &mut self,
        bytes: &[u8],
        count: usize,
        kind: &str,
        (component, target): (u32, u32),
        (min, max): (Vec<Value>, Vec<Value>),
    ) -> usize {
        pad(&mut self.bin, 0);
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": bytes.len(),
            "target": target,
        }));
        self.accessors.push(json!({
            "bufferView": self.views.len() - 1,
            "componentType": component,
            "count": count,
            "type": kind,
            "min": min,
            "max": max,
        }));
        self.accessors.len() - 1
    }

    /// A float accessor of `N`-component elements with their min and max.
    fn floats<const N: usize>(&mut self, values: &[[f32; N]], kind: &str) -> usize {
        let mut lo = [f32::INFINITY; N];
        let mut hi = [f32::NEG_INFINITY; N];
        let mut bytes = Vec::with_capacity(values.len() * N * 4);
        for v in values {
            for k in 0..N {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
                bytes.extend_from_slice(&v[k].to_le_bytes());
            }
        }
        let list = |a: [f32; N]| a.iter().map(|&x| json!(x)).collect::<Vec<_>>();
        self.push(
            &bytes,
            values.len(),
            kind,
            (5126, 34962),
            (list(lo), list(hi)),
        )
    }

    /// The triangle indices as an unsigned-int accessor.
    fn indices(&mut self, faces: &[[usize; 3]]) -> usize {
        let mut bytes = Vec::with_capacity(faces.len() * 12);
        let (mut lo, mut hi) = (u32::MAX, 0u32);
        for &v in faces.iter().flatten() {
            let v = v as u32;
            lo = lo.min(v);
            hi = hi.max(v);
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        self.push(
            &bytes,
            faces.len() * 3,
            "SCALAR",
            (5125, 34963),
            (vec![json!(lo)], vec![json!(hi)]),
        )
    }
}

/// The shapes as one GLB file, in `frame` turned y-up; colours span 0 (blue)
/// to the largest deviation of any shape (yellow).
pub fn shapes_glb(shapes: &[GltfShape], frame: &ShapeFrame) -> Result<Vec<u8>, ShapeError> {
    let vmax = shapes
        .iter()
        .flat_map(|s| s.deviation.iter().copied())
        .fold(0.0, f64::max);
    let mut b = Builder::default();
    let mut meshes = Vec::new();
    for s in shapes {
        check_mesh(s.mesh)?;
        if s.mesh.faces.is_empty() {
            return Err(ShapeError::Empty {
                what: s.name.to_string(),
            });
        }
        let n = s.mesh.positions.len();
        if s.deviation.len() != n {
            return Err(ShapeError::Length {
                what: "deviation",
                found: s.deviation.len(),
                expected: n,
                of: "vertices",
            });
        }
        if let Some(index) = s.deviation.iter().position(|d| !d.is_finite()) {
            return Err(ShapeError::NonFinite {
                what: "deviation",
                index,
            });
        }
        let positions: Vec<[f32; 3]> = s
            .mesh
            .positions
            .iter()
            .map(|p| y_up(frame.point(p)))
            .collect();
        let normals: Vec<[f32; 3]> = s
            .mesh
            .vertex_normals()
            .iter()
            .map(|v| {
                // A vertex on no (or only degenerate) faces has no normal; glTF
                // needs a unit vector all the same.
                let v = if v.norm() > 0.5 { *v } else { frame.z };
                y_up(frame.direction(&v))
            })
            .collect();
        let colours: Vec<[f32; 3]> = s
            .deviation
            .iter()
            .map(|d| ramp(if vmax > 0.0 { d / vmax } else { 0.0 }).map(srgb_to_linear))
            .collect();
        let deviation: Vec<[f32; 1]> = s.deviation.iter().map(|&d| [d as f32]).collect();
        let attributes = json!({
            "POSITION": b.floats(&positions, "VEC3"),
            "NORMAL": b.floats(&normals, "VEC3"),
            "COLOR_0": b.floats(&colours, "VEC3"),
            "_DEVIATION": b.floats(&deviation, "SCALAR"),
        });
        let indices = b.indices(&s.mesh.faces);
        meshes.push(json!({
            "name": s.name,
            "primitives": [{
                "attributes": attributes,
                "indices": indices,
                "material": 0,
                "mode": 4,
            }],
        }));
    }
    pad(&mut b.bin, 0);
    let nodes: Vec<Value> = shapes
        .iter()
        .enumerate()
        .map(|(k, s)| json!({ "name": s.name, "mesh": k }))
        .collect();
    let doc = json!({
        "asset": {
            "version": "2.0",
            "generator": "formwork",
            "extras": {
                "units": "m",
                "axes": "rig frame turned y-up: (X, Y, Z) = (x_rig, z_rig, -y_rig)",
                "_DEVIATION": "distance of each vertex to the other shape, m",
                "colour_scale_max_m": vmax,
            },
        },
        "scene": 0,
        "scenes": [{ "nodes": (0..shapes.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [{
            "name": "deviation",
            "doubleSided": true,
            "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 0.8,
            },
        }],
        "buffers": [{ "byteLength": b.bin.len() }],
        "bufferViews": b.views,
        "accessors": b.accessors,
    });
    let mut text = serde_json::to_vec(&doc).unwrap_or_default();
    pad(&mut text, b' ');
    let total = 12 + 8 + text.len() + 8 + b.bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(b.bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b.bin);
    Ok(out)
}

#[cfg(test)]
mod tests;
