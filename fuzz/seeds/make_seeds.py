#!/usr/bin/env python3
"""Writes the tiny valid seed files under fuzz/seeds/<target>/.

Run from anywhere: python3 fuzz/seeds/make_seeds.py. The output is
committed; rerun only to change the seeds.
"""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
V = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
T = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def put(target, name, data):
    os.makedirs(os.path.join(HERE, target), exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(HERE, target, name), "wb") as f:
        f.write(data)


# OBJ
put("obj", "tetra.obj", "".join(f"v {x} {y} {z}\n" for x, y, z in V)
    + "".join(f"f {a+1} {b+1} {c+1}\n" for a, b, c in T))
put("obj", "features.obj", """# relative indices, objects, texture and normal indices, w, colours
mtllib none.mtl
v 0 0 0 1
v 2 0 0 2
v 1 1 0 0.5 0.5 0.5
v 0 1 0
vt 0 0
vt 1 0
vn 0 0 1
o square
usemtl red
f -4/1/1 -3/2/1 -2/2/1 -1//1
g other
l 1 2 3
f 1 2 4
""")

# STL
def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = [u[1]*v[2]-u[2]*v[1], u[2]*v[0]-u[0]*v[2], u[0]*v[1]-u[1]*v[0]]
    l = sum(x*x for x in n) ** 0.5 or 1.0
    return [x / l for x in n]


ascii_stl = "solid tetra\n"
binary = b""
for t in T:
    a, b, c = (V[i] for i in t)
    n = normal(a, b, c)
    ascii_stl += "  facet normal %g %g %g\n    outer loop\n" % tuple(n)
    for p in (a, b, c):
        ascii_stl += "      vertex %g %g %g\n" % p
    ascii_stl += "    endloop\n  endfacet\n"
    binary += struct.pack("<3f", *n) + b"".join(struct.pack("<3f", *p) for p in (a, b, c)) + b"\0\0"
ascii_stl += "endsolid tetra\n"
put("stl", "tetra_ascii.stl", ascii_stl)
put("stl", "tetra_binary.stl", b"binary".ljust(80, b" ") + struct.pack("<I", len(T)) + binary)
put("stl", "solid_header_binary.stl", b"solid but binary".ljust(80, b"\0") + struct.pack("<I", len(T)) + binary)

# PLY
def ply_header(fmt, index_type="int"):
    return (f"ply\nformat {fmt} 1.0\ncomment seed\nelement vertex 4\nproperty float x\n"
            "property float y\nproperty double z\nproperty uchar red\nelement edge 1\n"
            "property int vertex1\nproperty list uchar short extra\nelement face 4\n"
            f"property list uchar {index_type} vertex_indices\nend_header\n")


put("ply", "tetra_ascii.ply", ply_header("ascii")
    + "".join(f"{x} {y} {z} 7\n" for x, y, z in V) + "0 2 5 6\n"
    + "".join(f"3 {a} {b} {c}\n" for a, b, c in T))
for fmt, e in (("binary_little_endian", "<"), ("binary_big_endian", ">")):
    body = b"".join(struct.pack(e + "ffdB", x, y, z, 7) for x, y, z in V)
    body += struct.pack(e + "iBhh", 0, 2, 5, 6)
    body += b"".join(struct.pack(e + "BIII", 3, a, b, c) for a, b, c in T)
    put("ply", f"tetra_{fmt}.ply", ply_header(fmt, "uint").encode() + body)
put("ply", "quad.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
    "property double z\nelement face 1\nproperty list uchar int vertex_index\nend_header\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")

# glTF
pos = b"".join(struct.pack("<3f", *p) for p in V)
idx = b"".join(struct.pack("<3H", *t) for t in T)
bin_ = pos + idx


def doc(buffer):
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "translation": [1, 2, 3]},
                  {"mesh": 1, "scale": [-1, 1, 1], "children": [2]},
                  {"mesh": 0, "rotation": [0, 0, 0.7071068, 0.7071068]}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]},
            {"primitives": [{"attributes": {"POSITION": 0}, "mode": 5},
                            {"attributes": {"POSITION": 0}, "mode": 6},
                            {"attributes": {"POSITION": 0}, "mode": 1}]},
        ],
        "buffers": [buffer],
        "bufferViews": [{"buffer": 0, "byteLength": len(pos), "byteStride": 12},
                        {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx)}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"},
        ],
    }


uri = "data:application/octet-stream;base64," + base64.b64encode(bin_).decode()
put("gltf", "tetra.gltf", json.dumps(doc({"byteLength": len(bin_), "uri": uri}), indent=1))
j = json.dumps(doc({"byteLength": len(bin_)})).encode()
j += b" " * (-len(j) % 4)
b = bin_ + b"\0" * (-len(bin_) % 4)
glb = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(j) + 8 + len(b))
glb += struct.pack("<I", len(j)) + b"JSON" + j + struct.pack("<I", len(b)) + b"BIN\0" + b
put("gltf", "tetra.glb", glb)
