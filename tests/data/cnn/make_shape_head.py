#!/usr/bin/env python3
"""A tiny CNN part stage with a shape head, exported as the training scripts
export theirs (train_part_cnn.py's PatchNet, train_shape_head.py's ShapeHead
and export_shape_head), with seeded untrained weights: the files
landmarks_cnn_part_test reads to check that CnnPartModel runs a stage's point
heads and then its shape head the way PyTorch computes them.

  /usr/bin/python3 make_shape_head.py   # (Debian python3-torch, python3-onnx)

writes, beside this script:
  tiny_k3.onnx        point model: K = 3 points, P = 8, scale 1, widths 4,4,8,8
  tiny_k3.shape.onnx  its shape head, MLP width 16
  tiny_k3.onnx.json   the description (naming the shape head), plus
                      "testReference": the synthetic image's rule, the 3
                      input points and the points PyTorch moves them to
Made with torch 1.13.1 (Debian 12), seed 7, opset 11.
"""
import importlib.util
import json
import os

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))


def script(name):
    path = os.path.join(HERE, "..", "..", "..", "landmarks", "cnn", name + ".py")
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


tp, ts = script("train_part_cnn"), script("train_shape_head")

K, P, W, H = 3, 8, 40, 30
torch.manual_seed(7)
net = tp.PatchNet(P, K, [4, 4, 8, 8])
shape = ts.ShapeHead(K, 16)
for m in list(net.modules()) + list(shape.modules()):  # non-trivial BatchNorm statistics
    if isinstance(m, torch.nn.BatchNorm2d):
        m.running_mean.uniform_(-0.1, 0.1)
        m.running_var.uniform_(0.5, 1.5)
net.eval()
shape.eval()


def value(x, y, c):
    """The image (linear RGB) the test renders: 0 or 1, so its sRGB bytes are 0 or 255."""
    return 1.0 if (7 * x + 3 * y + 5 * c) % 11 < 5 else 0.0


points = np.array([[10.3, 12.2], [20.6, 15.4], [28.1, 9.7]], np.float32)
half = P / 2
corners = np.floor(points + 0.5).astype(int) - P // 2  # lround for these positive values
patches = np.zeros((K, 3, P, P), np.float32)
for i, (x0, y0) in enumerate(corners):
    for y in range(P):
        for x in range(P):
            for c in range(3):  # BGR bytes: channel c of the blob is image channel 2 - c
                patches[i, c, y, x] = value(x0 + x, y0 + y, 2 - c)
pts = torch.from_numpy(ts.normalised_points(points[None]))
with torch.no_grad():
    local = ts.point_offsets(net, torch.from_numpy(patches), K)
    off = shape(local, pts).numpy().reshape(K, 2).astype(np.float32)
moved = (corners.astype(np.float32) + np.float32(half) + off * np.float32(half)).astype(np.float32)

out = os.path.join(HERE, "tiny_k3.onnx")
torch.onnx.export(net, torch.zeros(K, 3, P, P), out, input_names=["patches"],
                  output_names=["offsets"], opset_version=11, do_constant_folding=True)
ts.export_shape_head(shape, K, os.path.join(HERE, "tiny_k3.shape.onnx"))
# The ONNX point model read back gives the same offsets (the export folds the batch norms).
with torch.no_grad():
    back = ts.point_offsets(ts.OnnxPatchNet(out), torch.from_numpy(patches), K)
assert torch.allclose(back, local, atol=1e-5), (back, local)
desc = {"format": "avatar-eval-cnn-part", "version": 1, "region": "mouth", "points": K,
        "patchSize": P, "scale": 1, "passes": 1, "scheme": "test",
        "shapeHead": {"file": "tiny_k3.shape.onnx", "hidden": 16},
        "testReference": {"width": W, "height": H,
                          "image": "rgb(x, y, c) = 1 if (7x + 3y + 5c) % 11 < 5 else 0",
                          "points": points.reshape(-1).tolist(),
                          "moved": moved.reshape(-1).tolist()}}
with open(out + ".json", "w") as f:
    json.dump(desc, f, indent=1)
    f.write("\n")
print("wrote", out, os.path.getsize(out), "bytes and its shape head")
