"""Outside-writer files and the reference LVE for vertex_model_test.

  vertex_model_files.py obj POSITIONS.npy FACES.npy OUT.obj
      Writes a template OBJ with NumPy (np.savetxt): `v` lines of the (V, 3)
      positions, 1-based triangle `f` lines of the (F, 3) faces.
  vertex_model_files.py rank3 IN.npy OUT.npy
      Re-saves a (T, V*3) sequence as (T, V, 3) float64.
  vertex_model_files.py lve GT.npy PRED.npy VERTEX_SETS.json
      Prints the lip vertex error as CodeTalker's evaluation computes it
      (Xing et al., CVPR 2023, test script): per frame the max over the lip
      vertices of the squared L2 distance, mean over frames; positions in
      metres, printed in mm^2 with repr (17 significant digits).
"""
import json
import sys

import numpy as np

cmd = sys.argv[1]
if cmd == "obj":
    pos = np.load(sys.argv[2])
    faces = np.load(sys.argv[3])
    with open(sys.argv[4], "w") as f:
        f.write("# template written by numpy\n")
        np.savetxt(f, pos, fmt="v %.9g %.9g %.9g")
        np.savetxt(f, faces + 1, fmt="f %d %d %d")
elif cmd == "rank3":
    a = np.load(sys.argv[2])
    np.save(sys.argv[3], a.reshape(a.shape[0], -1, 3).astype(np.float64))
elif cmd == "lve":
    gt = np.load(sys.argv[2]).astype(np.float64)
    pred = np.load(sys.argv[3]).astype(np.float64)
    gt = gt.reshape(gt.shape[0], -1, 3) * 1000.0  # mm
    pred = pred.reshape(pred.shape[0], -1, 3) * 1000.0
    with open(sys.argv[4]) as f:
        mouth_map = json.load(f)["lips"]
    # CodeTalker: L2_dis_mouth_max = [square(gt[:, v] - pred[:, v]) for v in
    # mouth_map], transposed to (T, L, 3), summed over xyz, max over L.
    l2 = np.array([np.square(gt[:, v, :] - pred[:, v, :]) for v in mouth_map])
    l2 = np.transpose(l2, (1, 0, 2))
    l2 = np.sum(l2, axis=2)
    l2 = np.max(l2, axis=1)
    print(repr(float(np.mean(l2))))
else:
    sys.exit("unknown command " + cmd)
