"""Writes the two small deformation test models of this folder (run: python3 make.py).

SkinnedStrip.gltf: a 2 x 0.5 strip in z = 0 along x (vertices at x = 0, 1, 2 and
y = +-0.25), skinned to two joints: node 1 (the root joint, at the origin) and node 2
(its child at x = 1). Joint weights (1 - x/2, x/2). Inverse bind matrices: identity and
a translation by -1 along x. Animation 0 turns node 2 about z from 0 to 90 degrees
between t = 0 and t = 1 (LINEAR).

Tentacle.gltf: a cost model of a character: a tapering tube (12 sides, 41 rings, 492
vertices) skinned to a chain of 20 joints 0.25 apart along y, each vertex weighted
between the two nearest joints; animation 0 sways every joint about z (9 LINEAR keys
over 2 s). `cargo run --release --example animated -- Tentacle.gltf --copies 1000`
measures the CPU cost of 1 000 such characters sharing one mesh.

MorphQuad.gltf: a unit quad in z = 0 with one morph target moving vertex 2 (the (1, 1)
corner) by (0, 0.5, 0.25); the mesh's default weight is 0.25; animation 0 moves the
weight from 0 to 1 between t = 0 and t = 1 (LINEAR).
"""
import base64, json, math, struct


def pack(fmt, values):
    return b"".join(struct.pack("<" + fmt, *v) if isinstance(v, tuple) else struct.pack("<" + fmt, v) for v in values)


class Buffer:
    def __init__(self):
        self.data = b""
        self.views = []
        self.accessors = []

    def add(self, raw, count, ctype, atype, **extra):
        while len(self.data) % 4:
            self.data += b"\0"
        self.views.append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)})
        self.data += raw
        acc = {"bufferView": len(self.views) - 1, "componentType": ctype, "count": count, "type": atype}
        acc.update(extra)
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def finish(self, doc):
        doc["bufferViews"] = self.views
        doc["accessors"] = self.accessors
        uri = "data:application/octet-stream;base64," + base64.b64encode(self.data).decode()
        doc["buffers"] = [{"byteLength": len(self.data), "uri": uri}]


FLOAT, U8, U16 = 5126, 5121, 5123


def strip():
    b = Buffer()
    positions = [(x, y, 0.0) for x in (0.0, 1.0, 2.0) for y in (-0.25, 0.25)]
    pos = b.add(pack("fff", positions), 6, FLOAT, "VEC3", min=[0, -0.25, 0], max=[2, 0.25, 0])
    nrm = b.add(pack("fff", [(0.0, 0.0, 1.0)] * 6), 6, FLOAT, "VEC3")
    joints = b.add(pack("BBBB", [(0, 1, 0, 0)] * 6), 6, U8, "VEC4")
    weights = b.add(pack("ffff", [(1 - p[0] / 2, p[0] / 2, 0.0, 0.0) for p in positions]), 6, FLOAT, "VEC4")
    idx = b.add(pack("H", [0, 2, 3, 0, 3, 1, 2, 4, 5, 2, 5, 3]), 12, U16, "SCALAR")
    ibm_values = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,
                  1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1]
    ibm = b.add(pack("f", [float(v) for v in ibm_values]), 2, FLOAT, "MAT4")
    times = b.add(pack("f", [0.0, 1.0]), 2, FLOAT, "SCALAR", min=[0], max=[1])
    s = math.sin(math.pi / 4)
    rots = b.add(pack("ffff", [(0.0, 0.0, 0.0, 1.0), (0.0, 0.0, s, s)]), 2, FLOAT, "VEC4")
    doc = {
        "asset": {"version": "2.0", "generator": "lucent tests/data/gltf-deform/make.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "strip", "mesh": 0, "skin": 0},
            {"name": "root joint", "children": [2]},
            {"name": "elbow", "translation": [1.0, 0.0, 0.0]},
        ],
        "meshes": [{"name": "strip", "primitives": [{"attributes": {
            "POSITION": pos, "NORMAL": nrm, "JOINTS_0": joints, "WEIGHTS_0": weights}, "indices": idx}]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": ibm}],
        "animations": [{"name": "bend", "samplers": [{"input": times, "output": rots, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "rotation"}}]}],
    }
    b.finish(doc)
    return doc


def quad():
    b = Buffer()
    positions = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
    pos = b.add(pack("fff", positions), 4, FLOAT, "VEC3", min=[0, 0, 0], max=[1, 1, 0])
    nrm = b.add(pack("fff", [(0.0, 0.0, 1.0)] * 4), 4, FLOAT, "VEC3")
    idx = b.add(pack("H", [0, 1, 2, 0, 2, 3]), 6, U16, "SCALAR")
    offsets = [(0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.5, 0.25), (0.0, 0.0, 0.0)]
    delta = b.add(pack("fff", offsets), 4, FLOAT, "VEC3", min=[0, 0, 0], max=[0, 0.5, 0.25])
    times = b.add(pack("f", [0.0, 1.0]), 2, FLOAT, "SCALAR", min=[0], max=[1])
    values = b.add(pack("f", [0.0, 1.0]), 2, FLOAT, "SCALAR")
    doc = {
        "asset": {"version": "2.0", "generator": "lucent tests/data/gltf-deform/make.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "quad", "mesh": 0}],
        "meshes": [{"name": "quad", "weights": [0.25], "primitives": [{
            "attributes": {"POSITION": pos, "NORMAL": nrm}, "indices": idx,
            "targets": [{"POSITION": delta}]}]}],
        "animations": [{"name": "raise", "samplers": [{"input": times, "output": values, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]}],
    }
    b.finish(doc)
    return doc


def tentacle(joints=20, sides=12, length=0.25):
    b = Buffer()
    rings = 2 * joints + 1
    positions, normals, jidx, wts = [], [], [], []
    for r in range(rings):
        y = r * length / 2
        radius = 0.1 * (1 - 0.7 * y / (joints * length))
        t = min(y / length, joints - 1)
        a = min(int(t), joints - 1)
        f = t - a
        nxt = min(a + 1, joints - 1)
        for k in range(sides):
            ang = 2 * math.pi * k / sides
            c, s_ = math.cos(ang), math.sin(ang)
            positions.append((radius * c, y, radius * s_))
            normals.append((c, 0.0, s_))
            if nxt == a or f == 0:
                jidx.append((a, 0, 0, 0)); wts.append((1.0, 0.0, 0.0, 0.0))
            else:
                jidx.append((a, nxt, 0, 0)); wts.append((1 - f, f, 0.0, 0.0))
    indices = []
    for r in range(rings - 1):
        for k in range(sides):
            a0, a1 = r * sides + k, r * sides + (k + 1) % sides
            b0, b1 = a0 + sides, a1 + sides
            indices += [a0, b0, b1, a0, b1, a1]
    n = len(positions)
    lo = [min(p[i] for p in positions) for i in range(3)]
    hi = [max(p[i] for p in positions) for i in range(3)]
    pos = b.add(pack("fff", positions), n, FLOAT, "VEC3", min=lo, max=hi)
    nrm = b.add(pack("fff", normals), n, FLOAT, "VEC3")
    ji = b.add(pack("BBBB", jidx), n, U8, "VEC4")
    wi = b.add(pack("ffff", wts), n, FLOAT, "VEC4")
    ii = b.add(pack("H", indices), len(indices), U16, "SCALAR")
    ibm = []
    for j in range(joints):
        ibm += [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -j * length, 0, 1]
    ib = b.add(pack("f", [float(v) for v in ibm]), joints, FLOAT, "MAT4")
    keys = [2.0 * i / 8 for i in range(9)]
    times = b.add(pack("f", keys), 9, FLOAT, "SCALAR", min=[0], max=[2])
    nodes = [{"name": "tentacle", "mesh": 0, "skin": 0}]
    samplers, channels = [], []
    for j in range(joints):
        node = {"name": f"joint {j}"}
        if j > 0:
            node["translation"] = [0.0, length, 0.0]
        if j + 1 < joints:
            node["children"] = [j + 2]
        nodes.append(node)
        rot = []
        for t in keys:
            angle = 0.25 * math.sin(math.pi * t + 0.5 * j)
            rot.append((0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2)))
        out = b.add(pack("ffff", rot), 9, FLOAT, "VEC4")
        samplers.append({"input": times, "output": out, "interpolation": "LINEAR"})
        channels.append({"sampler": j, "target": {"node": j + 1, "path": "rotation"}})
    doc = {
        "asset": {"version": "2.0", "generator": "lucent tests/data/gltf-deform/make.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": nodes,
        "meshes": [{"name": "tentacle", "primitives": [{"attributes": {
            "POSITION": pos, "NORMAL": nrm, "JOINTS_0": ji, "WEIGHTS_0": wi}, "indices": ii}]}],
        "skins": [{"joints": list(range(1, joints + 1)), "inverseBindMatrices": ib}],
        "animations": [{"name": "sway", "samplers": samplers, "channels": channels}],
    }
    b.finish(doc)
    return doc


for name, doc in [("SkinnedStrip.gltf", strip()), ("MorphQuad.gltf", quad()), ("Tentacle.gltf", tentacle())]:
    with open(name, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
