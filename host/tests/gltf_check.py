#!/usr/bin/env python3
"""Independent read of predicted.glb (run by host/tests/export_report.rs).

Loads the file with pygltflib, decodes every node's mesh from the binary
chunk with struct and prints one JSON object: per node its name, vertex and
triangle counts, the bounds of the decoded positions and the accessor's
declared min/max, the largest index, whether every normal is a unit vector and
every colour within [0, 1].
"""
import json
import math
import struct
import sys

from pygltflib import GLTF2


def main():
    gltf = GLTF2().load(sys.argv[1])
    blob = gltf.binary_blob()
    out = {"version": gltf.asset.version, "scene_nodes": gltf.scenes[gltf.scene].nodes, "nodes": []}

    def read(index, fmt, width):
        acc = gltf.accessors[index]
        view = gltf.bufferViews[acc.bufferView]
        offset = (view.byteOffset or 0) + (acc.byteOffset or 0)
        values = struct.unpack_from(f"<{acc.count * width}{fmt}", blob, offset)
        return acc, [values[i * width:(i + 1) * width] for i in range(acc.count)]

    for node in gltf.nodes:
        prim = gltf.meshes[node.mesh].primitives[0]
        pos_acc, pos = read(prim.attributes.POSITION, "f", 3)
        _, normals = read(prim.attributes.NORMAL, "f", 3)
        _, colours = read(prim.attributes.COLOR_0, "f", 3)
        _, indices = read(prim.indices, "I", 1)
        out["nodes"].append({
            "name": node.name,
            "vertices": len(pos),
            "triangles": len(indices) // 3,
            "min": [min(p[k] for p in pos) for k in range(3)],
            "max": [max(p[k] for p in pos) for k in range(3)],
            "accessor_min": pos_acc.min,
            "accessor_max": pos_acc.max,
            "max_index": max(i[0] for i in indices),
            "unit_normals": all(abs(math.hypot(*n) - 1.0) < 1e-3 for n in normals),
            "colours_in_range": all(0.0 <= c <= 1.0 for rgb in colours for c in rgb),
            "mode": prim.mode,
        })
    print(json.dumps(out))


if __name__ == "__main__":
    main()
