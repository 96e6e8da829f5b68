//! The GLB is laid out as glTF 2.0 asks: header, padded chunks, aligned views,
//! accessors whose min and max bound the values; and the y-up turn is a
//! rotation that keeps the faces' winding.

use super::*;
use formwork_mesh::primitives::icosphere;
use nalgebra::{Point3, Vector3};

/// The JSON chunk and the BIN chunk of `glb`, after checking the header and
/// the chunk lengths and types.
fn chunks(glb: &[u8]) -> (Value, &[u8]) {
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(word(4), 2);
    assert_eq!(word(8), glb.len());
    let json_len = word(12);
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let doc: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let at = 20 + json_len;
    let bin_len = word(at);
    assert_eq!(&glb[at + 4..at + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0);
    assert_eq!(at + 8 + bin_len, glb.len());
    (doc, &glb[at + 8..])
}

/// Accessor `k`'s floats.
fn floats(doc: &Value, bin: &[u8], k: u64) -> Vec<f32> {
    let a = &doc["accessors"][k as usize];
    let v = &doc["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let off = v["byteOffset"].as_u64().unwrap() as usize;
    let len = v["byteLength"].as_u64().unwrap() as usize;
    assert_eq!(off % 4, 0, "views start on 4 bytes");
    bin[off..off + len]
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn two_shapes_round_trip_with_bounds_and_y_up() {
    let target = icosphere(0.1, 2);
    let mut predicted = target.clone();
    predicted.positions.iter_mut().for_each(|p| p.z *= 0.9);
    let dev_p = crate::shape::surface_deviation(&predicted, &target);
    let dev_t = crate::shape::surface_deviation(&target, &predicted);
    // Hanging along design x: rig z = design x, so glTF Y = design x.
    let frame = ShapeFrame::from_up(Point3::new(0.0, 0.0, 0.05), Vector3::new(2.0, 0.0, 0.0));
    let glb = shapes_glb(
        &[
            GltfShape {
                name: "target",
                mesh: &target,
                deviation: &dev_t,
            },
            GltfShape {
                name: "predicted",
                mesh: &predicted,
                deviation: &dev_p,
            },
        ],
        &frame,
    )
    .unwrap();
    let (doc, bin) = chunks(&glb);
    assert_eq!(doc["asset"]["version"], "2.0");
    assert_eq!(doc["nodes"][0]["name"], "target");
    assert_eq!(doc["nodes"][1]["name"], "predicted");
    assert_eq!(
        doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
        bin.len()
    );
    for (m, mesh) in [&target, &predicted].into_iter().enumerate() {
        let prim = &doc["meshes"][m]["primitives"][0];
        let at = |name: &str| prim["attributes"][name].as_u64().unwrap();
        let pos = floats(&doc, bin, at("POSITION"));
        assert_eq!(pos.len(), 3 * mesh.positions.len());
        let acc = &doc["accessors"][at("POSITION") as usize];
        for k in 0..3 {
            let lo = pos
                .iter()
                .skip(k)
                .step_by(3)
                .copied()
                .fold(f32::INFINITY, f32::min);
            let hi = pos
                .iter()
                .skip(k)
                .step_by(3)
                .copied()
                .fold(f32::NEG_INFINITY, f32::max);
            assert_eq!(acc["min"][k].as_f64().unwrap() as f32, lo);
            assert_eq!(acc["max"][k].as_f64().unwrap() as f32, hi);
        }
        // Vertex 0 of the design: glTF Y is its height along d (design x).
        let p = mesh.positions[0];
        assert!((pos[1] as f64 - p.x).abs() < 1e-6, "{} vs {}", pos[1], p.x);
        assert!((pos[0] as f64 - (p - frame.origin).dot(&frame.x)).abs() < 1e-6);
        // Winding kept: face 0's normal from the written positions points
        // along the written vertex normals.
        let normals = floats(&doc, bin, at("NORMAL"));
        let idx_acc = prim["indices"].as_u64().unwrap() as usize;
        assert_eq!(
            doc["accessors"][idx_acc]["count"].as_u64().unwrap() as usize,
            3 * mesh.faces.len()
        );
        assert_eq!(doc["accessors"][idx_acc]["componentType"], 5125);
        let [a, b, c] = mesh.faces[0];
        let v = |i: usize| {
            Vector3::new(
                pos[3 * i] as f64,
                pos[3 * i + 1] as f64,
                pos[3 * i + 2] as f64,
            )
        };
        let n = (v(b) - v(a)).cross(&(v(c) - v(a)));
        let na = Vector3::new(
            normals[3 * a] as f64,
            normals[3 * a + 1] as f64,
            normals[3 * a + 2] as f64,
        );
        assert!(n.dot(&na) > 0.0);
        assert!((na.norm() - 1.0).abs() < 1e-5);
        let colours = floats(&doc, bin, at("COLOR_0"));
        assert!(colours.iter().all(|c| (0.0..=1.0).contains(c)));
        let dev = floats(&doc, bin, at("_DEVIATION"));
        let devs = if m == 0 { &dev_t } else { &dev_p };
        assert!(dev
            .iter()
            .zip(devs.iter())
            .all(|(a, b)| (*a as f64 - b).abs() < 1e-7));
    }
}

#[test]
fn bad_shapes_are_refused() {
    let mesh = icosphere(0.1, 0);
    let short = vec![0.0; 3];
    let err = shapes_glb(
        &[GltfShape {
            name: "target",
            mesh: &mesh,
            deviation: &short,
        }],
        &ShapeFrame::design(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("deviation has 3 entries"), "{err}");
    let empty = TriMesh::new(vec![Point3::origin()], vec![]);
    let err = shapes_glb(
        &[GltfShape {
            name: "predicted",
            mesh: &empty,
            deviation: &[0.0],
        }],
        &ShapeFrame::design(),
    )
    .unwrap_err();
    assert_eq!(err.to_string(), "predicted has no triangle");
}
