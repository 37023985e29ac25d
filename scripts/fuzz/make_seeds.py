#!/usr/bin/env python3
"""Writes the binary seed inputs of the fuzz harnesses (tests/fuzz/corpus/) and the
companion files of the glTF harness (tests/fuzz/companions/gltf/): a textured,
morphing quad as .gltf (data URIs, and external files) and .glb, small
.npy/.npz arrays, texture-basis EXRs (through oiiotool, Debian
openimageio-tools) and a tiny FacemarkKazemi model. Deterministic; the text
seeds (CSV, JSON) are committed as written by hand and not made here.

Usage: scripts/fuzz/make_seeds.py   (from anywhere; writes into the repository)
"""
import base64
import json
import os
import struct
import subprocess
import zipfile
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")
COMPANIONS = os.path.join(ROOT, "tests", "fuzz", "companions", "gltf")


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


# ---- .npy -------------------------------------------------------------------

def npy(descr, shape, payload, fortran=False, version=1):
    shape_text = "(" + ", ".join(str(d) for d in shape) + ("," if len(shape) == 1 else "") + ")"
    d = "{'descr': '%s', 'fortran_order': %s, 'shape': %s, }" % (
        descr, "True" if fortran else "False", shape_text)
    head = 10 if version == 1 else 12
    pad = (64 - (head + len(d) + 1) % 64) % 64
    d = d + " " * pad + "\n"
    if version == 1:
        return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(d)) + d.encode() + payload
    return b"\x93NUMPY" + bytes([version, 0]) + struct.pack("<I", len(d)) + d.encode() + payload


def floats(fmt, values):
    return struct.pack(fmt % len(values), *values)


def strings_u(names, width):
    out = b""
    for n in names:
        out += n.encode("utf-32-le").ljust(4 * width, b"\0")
    return out


NAMES = ["jawOpen", "mouthClose", "eyeBlinkLeft"]


def make_npy():
    d = os.path.join(CORPUS, "npy")
    w = [0.1 * i for i in range(6)]
    write(os.path.join(d, "f4_2x3.npy"), npy("<f4", (2, 3), floats("<%df", w)))
    write(os.path.join(d, "f8_fortran_3x2.npy"), npy("<f8", (3, 2), floats("<%dd", w), True))
    write(os.path.join(d, "f8_be_v2.npy"), npy(">f8", (2, 3), floats(">%dd", w), version=2))
    write(os.path.join(d, "i8_2x2x2.npy"), npy("<i8", (2, 2, 2), struct.pack("<8q", *range(8))))
    write(os.path.join(d, "u1_2x4.npy"), npy("|u1", (2, 4), bytes([0, 1, 1, 0, 1, 0, 0, 1])))
    write(os.path.join(d, "names_u12.npy"), npy("<U12", (3,), strings_u(NAMES, 12)))
    # A shape model: (K + 2, 2L) with L = 3 points, K = 1 mode.
    sm = [0, 1, -1, 0, 1, 0] + [1, 0, 0, 0, 0, 0] + [0.5, 0, 0, 0.5, -0.5, -0.5]
    write(os.path.join(d, "shape_model.npy"), npy("<f4", (3, 6), floats("<%df", sm)))


def make_npz():
    d = os.path.join(CORPUS, "npz")
    os.makedirs(d, exist_ok=True)
    w = npy("<f4", (2, 3), floats("<%df", [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]))
    names = npy("<U12", (3,), strings_u(NAMES, 12))
    fps = npy("<f8", (), floats("<%dd", [30.0]))
    for name, comp in (("named_stored.npz", zipfile.ZIP_STORED),
                       ("named_deflated.npz", zipfile.ZIP_DEFLATED)):
        with zipfile.ZipFile(os.path.join(d, name), "w", comp) as z:
            for member, data in (("weights.npy", w), ("names.npy", names), ("fps.npy", fps)):
                info = zipfile.ZipInfo(member, date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = comp
                z.writestr(info, data)
    pos = npy("<f4", (2, 2, 3), floats("<%df", [0.01 * i for i in range(12)]))
    with zipfile.ZipFile(os.path.join(d, "positions.npz"), "w", zipfile.ZIP_STORED) as z:
        z.writestr(zipfile.ZipInfo("weights.npy", date_time=(1980, 1, 1, 0, 0, 0)), pos)


# ---- images ----------------------------------------------------------------

def png(width, height, rgb):
    raw = b"".join(b"\0" + bytes(rgb[y * width * 3:(y + 1) * width * 3]) for y in range(height))

    def chunk(kind, data):
        c = kind + data
        return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0,
                                                              0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def exr(path, size, parts, window=None):
    """A multi-part HALF RGB EXR, one part per coefficient name, as
    WriteTextureBasis writes them (display window = the texture)."""
    # No Software / ImageHistory attributes: they would record the command
    # line, output path included.
    args = ["oiiotool", "--nosoftwareattrib"]
    for i, name in enumerate(parts):
        args += ["--create", "%dx%d" % (size, size), "3", "--chnames", "R,G,B",
                 "--fill:color=0.%d,0.2,-0.1" % (i + 1), "0,0,%d,%d" % (size, size)]
        if window:
            args += ["--crop", window, "--fullsize", "%dx%d+0+0" % (size, size)]
        # A fixed DateTime (else the time of the run): reproducible bytes.
        args += ["--attrib", "oiio:subimagename", name, "--eraseattrib", "Software",
                 "--attrib", "DateTime", "2000:01:01 00:00:00"]
    if len(parts) > 1:
        args += ["--siappend"]
    args += ["-d", "half", "--compression", "none", "-o", os.path.basename(path)]
    os.makedirs(os.path.dirname(path), exist_ok=True)
    subprocess.run(args, check=True, cwd=os.path.dirname(path))


def make_exr():
    d = os.path.join(CORPUS, "texture_basis")
    exr(os.path.join(d, "basis_4x4.exr"), 4, ["jawOpen", "mouthClose"])
    exr(os.path.join(d, "basis_16x16_window.exr"), 16, ["jawOpen"], window="4x3+2+5")
    exr(os.path.join(COMPANIONS, "basis.exr"), 4, ["jawOpen"])


# ---- glTF ------------------------------------------------------------------

def quad_buffer():
    pos = [0, 0, 0, 0.1, 0, 0, 0.1, 0.1, 0, 0, 0.1, 0]
    nrm = [0, 0, 1] * 4
    uv = [0, 1, 1, 1, 1, 0, 0, 0]
    idx = [0, 1, 2, 0, 2, 3]
    t0 = [0, -0.01, 0, 0, -0.01, 0, 0, 0, 0, 0, 0, 0]
    t1 = [0, 0, 0.01, 0, 0, 0.01, 0, 0, 0.01, 0, 0, 0.01]
    data = (floats("<%df", pos) + floats("<%df", nrm) + floats("<%df", uv) +
            struct.pack("<6H", *idx) + b"\0" * 4 + floats("<%df", t0) + floats("<%df", t1))
    return data


def quad_doc(buffer_uri, image, basis_uri):
    """The glTF JSON of the quad; `image` is {"uri": ...} or {"bufferView": 6}."""
    views = [(0, 48, 34962), (48, 48, 34962), (96, 32, 34962), (128, 12, 34963), (144, 48, 34962),
             (192, 48, 34962)]
    doc = {
        "asset": {"version": "2.0", "generator": "avatar-eval fuzz seeds"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "face"}],
        "meshes": [{
            "primitives": [{
                "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                "indices": 3,
                "material": 0,
                "targets": [{"POSITION": 4}, {"POSITION": 5}],
            }],
            "weights": [0, 0],
            "extras": {"targetNames": ["jawOpen", "mouthClose"]},
        }],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                "roughnessFactor": 0.6, "metallicFactor": 0}}],
        "textures": [{"source": 0}],
        "images": [image],
        "buffers": [{"byteLength": 240}],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n, "target": t}
                        for o, n, t in views],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [0.1, 0.1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, -0.01, 0], "max": [0, 0, 0]},
            {"bufferView": 5, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0.01], "max": [0, 0, 0.01]},
        ],
        "extras": {"avatar_eval": {
            "version": 1,
            "landmarks": [
                {"node": 0, "primitive": 0, "triangle": 0, "barycentric": [0.2, 0.3, 0.5],
                 "region": "mouth", "name": "mouth_0"},
                {"node": 0, "primitive": 0, "triangle": 1, "barycentric": [1, 0, 0],
                 "region": "jaw", "name": "jaw_0"},
            ],
        }},
    }
    if buffer_uri is not None:
        doc["buffers"][0]["uri"] = buffer_uri
    if basis_uri is not None:
        doc["extras"]["avatar_eval"]["textureBasis"] = {"uri": basis_uri, "texture": 0}
    return doc


def make_gltf():
    buf = quad_buffer()
    assert len(buf) == 240
    tex = png(4, 4, [(37 * i) % 256 for i in range(48)])
    write(os.path.join(COMPANIONS, "buffer.bin"), buf)
    write(os.path.join(COMPANIONS, "texture.png"), tex)
    data_uri = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    png_uri = "data:image/png;base64," + base64.b64encode(tex).decode()
    d = os.path.join(CORPUS, "gltf")
    write(os.path.join(d, "quad_data_uris.gltf"),
          json.dumps(quad_doc(data_uri, {"uri": png_uri}, None), indent=1).encode())
    write(os.path.join(d, "quad_external.gltf"),
          json.dumps(quad_doc("buffer.bin", {"uri": "texture.png"}, "basis.exr"),
                     indent=1).encode())
    # GLB: the PNG in a seventh bufferView after the quad's data.
    bin_chunk = buf + tex
    bin_chunk += b"\0" * ((4 - len(bin_chunk) % 4) % 4)
    doc = quad_doc(None, {"bufferView": 6, "mimeType": "image/png"}, None)
    doc["buffers"][0]["byteLength"] = len(bin_chunk)
    doc["bufferViews"].append({"buffer": 0, "byteOffset": 240, "byteLength": len(tex)})
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * ((4 - len(js) % 4) % 4)
    glb = (struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bin_chunk)) +
           struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(bin_chunk), b"BIN\0") +
           bin_chunk)
    write(os.path.join(CORPUS, "glb", "quad.glb"), glb)


# ---- FacemarkKazemi .dat ---------------------------------------------------

def make_kazemi():
    """cascade_depth 1, 4 sample pixels, 3 mean-shape points, 2 trees of 3
    nodes (a split and two leaves), in the layout KazemiModel reads."""

    def tag(s):
        return struct.pack("<Q", len(s)) + s.encode()

    def pts(values):
        return floats("<%df", values)

    out = tag("cascade_depth") + struct.pack("<Q", 1)
    out += tag("pixel_coordinates") + struct.pack("<Q", 4) + pts([0.1, 0.1, 0.9, 0.1, 0.5, 0.5,
                                                                   0.2, 0.8])
    out += tag("mean_shape") + struct.pack("<Q", 3) + pts([0.3, 0.3, 0.7, 0.3, 0.5, 0.7])
    out += tag("num_trees") + struct.pack("<Q", 2)
    for t in range(2):
        out += tag("num_nodes") + struct.pack("<Q", 3)
        out += tag("split") + struct.pack("<QQfI", t, 3 - t, 1.5, 0)
        for s in (1, -1):
            out += tag("leaf") + struct.pack("<Q", 3) + pts([0.01 * s] * 6)
    write(os.path.join(CORPUS, "kazemi_model", "tiny.dat"), out)


if __name__ == "__main__":
    make_npy()
    make_npz()
    make_exr()
    make_gltf()
    make_kazemi()
