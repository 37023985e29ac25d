#!/usr/bin/env python3
"""Training data for the neural demo avatar (assets/neural/README.md): the
expressions, amara's decoded meshes and textures for them on the vertices of
the simplified template, and the expression sets that are encoded later.

  make_dam_data.py CLI BUILD_ASSETS OUT

CLI is the avatar-eval binary, BUILD_ASSETS the build's assets folder (it
holds avatars/amara and neural/amara_dam/amara_dam.gltf, the template the
build simplifies from amara with gltfpack). OUT receives:
  map.npy            int64 (Vt,)  the amara vertex each template vertex copies
                     (gltfpack -noq keeps the attributes it keeps, bit for bit)
  moving.npy         int64 (K,)   template vertices that move > 0.1 mm
  zero_k/, train/, held/, window/, detector/
                     coeffs.npy (T, 52) ARKit weights, vertices.npy (T, K, 3)
                     m, texture.npy (T, h, w, 3) linear (amara's texture basis
                     rectangle averaged 5 x 5)
The sets (numpy, seeds below; the window is amara_conversation [570, 930),
the demo's, kept out of training):
  train     2,400 mixtures + every 3rd frame of amara_conversation outside
            [540, 960) + every 3rd frame of amara_descriptive
  held      300 fresh mixtures (the reconstruction report)
  window    amara_conversation [570, 930) (the demo GT, encoded)
  detector  1,200 fresh mixtures + 400 + 400 other frames of the two takes
            (encoded; the landmark detector for the avatar trains on them)
"""
import json
import os
import subprocess
import sys

import numpy as np

RECT = "192,99,640,800"  # amara's texture basis rectangle (x, y, w, h), texels
SCALE = 5
WINDOW = (570, 930)


def mixtures(n, rng):
    """ARKit-52 weights: a third all channels at one random overall scale
    (many weak, a few strong), a third 1-5 sparse channels, a third every
    channel independent over the full range (as an untrained model gives)."""
    out = np.zeros((n, 52), np.float32)
    for i in range(n):
        k = i % 3
        if k == 0:
            out[i] = rng.random() * rng.random(52) ** 3
        elif k == 1:
            c = rng.choice(52, rng.integers(1, 6), replace=False)
            out[i, c] = rng.uniform(0.2, 1.0, len(c))
        else:
            out[i] = rng.random(52)
    return out


def primitive_attributes(gltf):
    """POSITION, NORMAL and TEXCOORD_0 (where present) of every primitive in
    file order (the decoder's merged vertex order, decoder/avatar.h), as
    float32 arrays."""
    with open(gltf) as f:
        g = json.load(f)
    folder = os.path.dirname(gltf)
    bufs = []
    for b in g["buffers"]:
        with open(os.path.join(folder, b["uri"]), "rb") as f:
            bufs.append(f.read())

    def accessor(i):
        a = g["accessors"][i]
        v = g["bufferViews"][a["bufferView"]]
        n = {"VEC2": 2, "VEC3": 3}[a["type"]]
        assert a["componentType"] == 5126, "float32 accessors only (gltfpack -noq)"
        stride = v.get("byteStride", 4 * n)
        start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        raw = np.frombuffer(bufs[v["buffer"]], np.uint8, stride * (a["count"] - 1) + 4 * n, start)
        return np.lib.stride_tricks.as_strided(raw.view(np.float32), (a["count"], n),
                                               (stride, 4)).copy()

    return [{k: accessor(p["attributes"][k]) for k in ("POSITION", "NORMAL", "TEXCOORD_0")
             if k in p["attributes"]}
            for m in g["meshes"] for p in m["primitives"]]


def match_vertices(template, amara):
    """The amara vertex each template vertex is a copy of: equal position,
    normal and UV in the same primitive (gltfpack -noq copies them bit for
    bit). Position alone is ambiguous: at rest the upper and lower inner lip
    vertices coincide, and a template upper-lip vertex mapped onto a lower-lip
    one would be taught to move with the lower lip."""
    assert len(template) == len(amara)
    out, a0 = [], 0
    for tp, ap in zip(template, amara):
        keys = [k for k in ("POSITION", "NORMAL", "TEXCOORD_0") if k in tp]
        a_rows = np.ascontiguousarray(np.concatenate([ap[k] for k in keys], 1))
        t_rows = np.ascontiguousarray(np.concatenate([tp[k] for k in keys], 1))
        index = {}
        for i, r in enumerate(a_rows):
            index.setdefault(r.tobytes(), []).append(i)
        for r in t_rows:
            hits = index[r.tobytes()]
            assert len(hits) == 1, "a template vertex matches %d amara vertices" % len(hits)
            out.append(a0 + hits[0])
        a0 += len(a_rows)
    return np.array(out, np.int64)


def decode(cli, coeffs, vertex_list, out):
    os.makedirs(out, exist_ok=True)
    np.save(os.path.join(out, "coeffs.npy"), coeffs.astype(np.float32))
    subprocess.run([cli, "decode", "--avatar", "amara", "--coeffs",
                    os.path.join(out, "coeffs.npy"), "--vertex-list", vertex_list,
                    "--texture-rect", RECT, "--texture-scale", str(SCALE), "--out", out],
                   check=True)


def main():
    cli, assets, out = sys.argv[1:4]
    os.makedirs(out, exist_ok=True)
    tpl = os.path.join(assets, "neural", "amara_dam", "amara_dam.gltf")
    vmap = match_vertices(primitive_attributes(tpl),
                          primitive_attributes(os.path.join(assets, "avatars", "amara", "amara.gltf")))
    np.save(os.path.join(out, "map.npy"), vmap)

    conv = np.load(os.path.join(assets, "demo", "gt", "amara_conversation.npy"))
    desc = np.load(os.path.join(assets, "demo", "gt", "amara_descriptive.npy"))
    keep = np.r_[0:540, 960:len(conv)]
    rng = np.random.default_rng(20261222)
    sets = {
        "train": np.concatenate([mixtures(2400, rng), conv[keep[::3]], desc[::3]]),
        "held": mixtures(300, np.random.default_rng(7)),
        "window": conv[WINDOW[0]:WINDOW[1]],
        "detector": np.concatenate([mixtures(1200, np.random.default_rng(11)),
                                    conv[keep[1::6]][:400], desc[1::6][:400]]),
        "zero_k": np.zeros((1, 52), np.float32),
    }
    full_list = os.path.join(out, "map.npy")
    for name, c in sets.items():
        decode(cli, c, full_list, os.path.join(out, name))
    v = np.load(os.path.join(out, "train", "vertices.npy"), mmap_mode="r")
    v0 = np.load(os.path.join(out, "zero_k", "vertices.npy"))[0]
    motion = np.zeros(len(v0))
    for i in range(0, len(v), 256):
        motion = np.maximum(motion, np.linalg.norm(v[i:i + 256] - v0, axis=2).max(0))
    moving = np.flatnonzero(motion > 1e-4).astype(np.int64)
    np.save(os.path.join(out, "moving.npy"), moving)
    for name in sets:
        p = os.path.join(out, name, "vertices.npy")
        np.save(p, np.ascontiguousarray(np.load(p)[:, moving]))
    print("template vertices %d, moving %d; sets %s" %
          (len(vmap), len(moving), {k: len(c) for k, c in sets.items()}))


if __name__ == "__main__":
    main()
