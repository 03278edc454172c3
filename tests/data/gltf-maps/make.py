"""Writes the small surface-map test models of this folder (run: python3 make.py).

Each is a 2 x 2 quad in z = 0 facing +Z, u along +X and v down the image (glTF's
convention), with embedded buffers and PNG images (written here with zlib):

NormalQuadTangents.gltf: the 4 x 1 normal map BUMPS (nearly flat; tilted 45 degrees
towards +u; towards +b, up the image; towards -u) with TANGENT (1, 0, 0, 1), sampled
NEAREST; a Phong-lit white material (metallic 0, roughness 1).

NormalQuadGenerated.gltf: the same without TANGENT (tangents must be generated).

NormalQuadMirrored.gltf: the same without TANGENT, u running right to left
(mirrored), so the generated tangent is -X with w = -1.

TransformQuad.gltf: an unlit quad whose base colour texture (a 4 x 4 pattern, NEAREST,
REPEAT) reads TEXCOORD_1 = (u/2 + 1/4, v/2 + 1/4) through KHR_texture_transform
(offset (0.1, -0.2), rotation 0.3, scale (1.5, 0.8)); TEXCOORD_0 is a decoy; an
emissive factor of 0.5 with KHR_materials_emissive_strength 2.
"""
import base64, json, struct, zlib

BUMPS = [(128, 128, 255), (218, 128, 218), (128, 218, 218), (38, 128, 218)]


def png(width, height, rgb_rows):
    raw = b"".join(b"\0" + bytes(v for px in row for v in px) for row in rgb_rows)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def data_uri(media, data):
    return "data:%s;base64,%s" % (media, base64.b64encode(data).decode())


def pack(fmt, values):
    return b"".join(struct.pack("<" + fmt, *v) for v in values)


POSITIONS = [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)]
UVS = [(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)]
INDICES = [0, 1, 2, 0, 2, 3]
NEAREST = {"magFilter": 9728, "minFilter": 9728}


def quad(attributes, material, images, textures, samplers, extensions=()):
    data = b""
    views, accessors, attrs = [], [], {}
    for name, (fmt, atype, values) in attributes.items():
        raw = pack(fmt, values)
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(raw)})
        acc = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(values), "type": atype}
        if name == "POSITION":
            acc.update(min=[-1, -1, 0], max=[1, 1, 0])
        accessors.append(acc)
        attrs[name] = len(accessors) - 1
        data += raw
    raw = struct.pack("<6H", *INDICES) + b"\0\0"
    views.append({"buffer": 0, "byteOffset": len(data), "byteLength": 12})
    accessors.append({"bufferView": len(views) - 1, "componentType": 5123, "count": 6, "type": "SCALAR"})
    data += raw
    doc = {
        "asset": {"version": "2.0", "generator": "lucent tests/data/gltf-maps/make.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attrs, "indices": len(accessors) - 1, "material": 0}]}],
        "materials": [material],
        "images": [{"uri": data_uri("image/png", i)} for i in images],
        "textures": textures,
        "samplers": samplers,
        "buffers": [{"byteLength": len(data), "uri": data_uri("application/octet-stream", data)}],
        "bufferViews": views,
        "accessors": accessors,
    }
    if extensions:
        doc["extensionsUsed"] = list(extensions)
    return doc


def normal_quad(tangents, mirrored):
    uvs = [(1.0 - u, v) for (u, v) in UVS] if mirrored else UVS
    attributes = {"POSITION": ("fff", "VEC3", POSITIONS), "NORMAL": ("fff", "VEC3", [(0.0, 0.0, 1.0)] * 4),
                  "TEXCOORD_0": ("ff", "VEC2", uvs)}
    if tangents:
        attributes["TANGENT"] = ("ffff", "VEC4", [(1.0, 0.0, 0.0, 1.0)] * 4)
    material = {"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 1},
                "normalTexture": {"index": 0}}
    return quad(attributes, material, [png(4, 1, [BUMPS])], [{"source": 0, "sampler": 0}], [NEAREST])


def transform_quad():
    pattern = [[(40 + 60 * x, 40 + 60 * y, 230 - 25 * (x + y)) for x in range(4)] for y in range(4)]
    attributes = {"POSITION": ("fff", "VEC3", POSITIONS), "NORMAL": ("fff", "VEC3", [(0.0, 0.0, 1.0)] * 4),
                  "TEXCOORD_0": ("ff", "VEC2", [(0.01, 0.01)] * 4),
                  "TEXCOORD_1": ("ff", "VEC2", [(u / 2 + 0.25, v / 2 + 0.25) for (u, v) in UVS])}
    material = {
        "pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 0, "extensions": {
            "KHR_texture_transform": {"offset": [0.1, -0.2], "rotation": 0.3, "scale": [1.5, 0.8], "texCoord": 1}}}},
        "emissiveFactor": [0.5, 0.25, 0.0],
        "extensions": {"KHR_materials_unlit": {}, "KHR_materials_emissive_strength": {"emissiveStrength": 2.0}},
    }
    return quad(attributes, material, [png(4, 4, pattern)], [{"source": 0, "sampler": 0}],
                [dict(NEAREST, wrapS=10497, wrapT=10497)],
                ["KHR_texture_transform", "KHR_materials_unlit", "KHR_materials_emissive_strength"])


for name, doc in [("NormalQuadTangents", normal_quad(True, False)), ("NormalQuadGenerated", normal_quad(False, False)),
                  ("NormalQuadMirrored", normal_quad(False, True)), ("TransformQuad", transform_quad())]:
    with open(name + ".gltf", "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
