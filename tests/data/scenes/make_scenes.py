#!/usr/bin/env python3
"""Writes the two glTF test scenes of the "only the effects a scene needs" test:

  mirror_wall.gltf          a diffuse wall (2.4 m x 2.4 m, albedo 1) at z = 2 m and, on the
                            +x side of the beam, a 1.2 m long mirror panel (metallic 1,
                            roughness 0) that folds part of the beam back onto the wall;
  mirror_wall_diffuse.gltf  the same scene with the panel made diffuse (metallic 0).

The luminaire is the node "luminaire" at the origin looking along +z, its light field named
in the node's extras ({"nearfield": {"file": "lamp.nfl"}}, relative to the glTF file).
Units are metres. Run it from anywhere; it writes beside itself (deterministic output).
"""
import base64
import json
import os
import struct


def scene(mirror):
    # Two quads, two triangles each: positions (float32) then indices (uint16).
    wall = [(-1.2, -1.2, 2.0), (1.2, -1.2, 2.0), (1.2, 1.2, 2.0), (-1.2, 1.2, 2.0)]
    # The panel: nearly parallel to the axis, x from 0.20 m (z = 0.4) to 0.30 m (z = 1.6),
    # y within ±0.6 m. Rays leaving at 8°...35° to the axis on the +x side hit it.
    panel = [(0.20, -0.6, 0.4), (0.30, -0.6, 1.6), (0.30, 0.6, 1.6), (0.20, 0.6, 0.4)]
    quad = [0, 1, 2, 0, 2, 3]
    blob = b""
    views, accessors = [], []
    for verts in (wall, panel):
        pos = b"".join(struct.pack("<3f", *v) for v in verts)
        idx = b"".join(struct.pack("<H", i) for i in quad) + b"\0\0"  # pad to 4 bytes
        for data, target in ((pos, 34962), (idx, 34963)):
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
            blob += data
        lo = [min(v[k] for v in verts) for k in range(3)]
        hi = [max(v[k] for v in verts) for k in range(3)]
        accessors.append({"bufferView": len(views) - 2, "componentType": 5126, "count": 4, "type": "VEC3",
                          "min": lo, "max": hi})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5123, "count": 6, "type": "SCALAR"})
    panel_material = {"name": "mirror" if mirror else "panel (diffuse)",
                      "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0],
                                               "metallicFactor": 1.0 if mirror else 0.0,
                                               "roughnessFactor": 0.0 if mirror else 1.0}}
    return {
        "asset": {"version": "2.0", "generator": "nearfield tests/data/scenes/make_scenes.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [{"name": "wall", "mesh": 0},
                  {"name": "panel", "mesh": 1},
                  {"name": "luminaire", "extras": {"nearfield": {"file": "lamp.nfl"}}}],
        "meshes": [{"name": "wall", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
                   {"name": "panel", "primitives": [{"attributes": {"POSITION": 2}, "indices": 3, "material": 1}]}],
        "materials": [{"name": "wall", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0,
                                                               "roughnessFactor": 1.0}},
                      panel_material],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    }


here = os.path.dirname(os.path.abspath(__file__))
for name, mirror in (("mirror_wall.gltf", True), ("mirror_wall_diffuse.gltf", False)):
    with open(os.path.join(here, name), "w") as f:
        json.dump(scene(mirror), f, indent=1)
        f.write("\n")
