"""Template meshes written by NumPy (an outside writer) for template_mesh_test.

Usage: write_template_meshes.py OUT_DIR

Writes, for one random-ish mesh of 7 vertices and faces of 3, 4 and 5
corners (vertex order deliberately not the order faces first use them):
  positions.npy        (7, 3) float32, the vertex positions in file order
  ascii.ply            format ascii 1.0, x y z float + nx ny nz + red uchar
  binary_le.ply        binary_little_endian, double x y z, list uchar int
  binary_be.ply        binary_big_endian, float, list int uint, extra element
  numpy.obj            `v` with repr floats, `f` with 1-based indices
  faces.txt            the faces, one per line, 0-based, as written
"""
import os
import sys

import numpy as np

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(12)
pos = (rng.standard_normal((7, 3)) * 0.05).astype(np.float32)
faces = [[6, 0, 3], [2, 5, 1, 4], [0, 1, 2, 3, 6]]
np.save(os.path.join(out, "positions.npy"), pos)
with open(os.path.join(out, "faces.txt"), "w") as f:
    for face in faces:
        f.write(" ".join(str(i) for i in face) + "\n")

# ascii, with per-vertex normals and a colour the reader must skip.
with open(os.path.join(out, "ascii.ply"), "w") as f:
    f.write("ply\nformat ascii 1.0\ncomment written by numpy\n")
    f.write("element vertex %d\n" % len(pos))
    f.write("property float x\nproperty float y\nproperty float z\n")
    f.write("property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n")
    f.write("element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(faces))
    for p in pos:
        f.write("%s %s %s 0 0 1 200\n" % tuple(repr(float(x)) for x in p))
    for face in faces:
        f.write("%d %s\n" % (len(face), " ".join(str(i) for i in face)))

# binary little endian, double coordinates.
with open(os.path.join(out, "binary_le.ply"), "wb") as f:
    f.write(b"ply\nformat binary_little_endian 1.0\n")
    f.write(b"element vertex %d\n" % len(pos))
    f.write(b"property double x\nproperty double y\nproperty double z\n")
    f.write(b"element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(faces))
    f.write(pos.astype("<f8").tobytes())
    for face in faces:
        f.write(np.array([len(face)], dtype="u1").tobytes())
        f.write(np.array(face, dtype="<i4").tobytes())

# binary big endian, float, int counts and uint indices, an element before
# the vertices that must be skipped.
with open(os.path.join(out, "binary_be.ply"), "wb") as f:
    f.write(b"ply\nformat binary_big_endian 1.0\n")
    f.write(b"element camera 1\nproperty float view_px\nproperty list uchar short tags\n")
    f.write(b"element vertex %d\n" % len(pos))
    f.write(b"property float x\nproperty float y\nproperty float z\n")
    f.write(b"element face %d\nproperty list int uint vertex_index\nend_header\n" % len(faces))
    f.write(np.array([1.5], dtype=">f4").tobytes())
    f.write(np.array([2], dtype="u1").tobytes() + np.array([7, -3], dtype=">i2").tobytes())
    f.write(pos.astype(">f4").tobytes())
    for face in faces:
        f.write(np.array([len(face)], dtype=">i4").tobytes())
        f.write(np.array(face, dtype=">u4").tobytes())

with open(os.path.join(out, "numpy.obj"), "w") as f:
    f.write("# written by numpy\n")
    for p in pos:
        f.write("v %s %s %s\n" % tuple(repr(float(x)) for x in p))
    for face in faces:
        f.write("f " + " ".join(str(i + 1) for i in face) + "\n")
