#!/usr/bin/env python3
"""Trains the shape head of a CNN part stage (landmarks/cnn_part.h) on
`avatar-eval landmark-crops` output and exports it to ONNX for OpenCV dnn.

    python3 landmarks/cnn/train_shape_head.py CROPS_DIR STAGE.onnx [--epochs E] ...

STAGE.onnx is a point model written by train_part_cnn.py; it stays as it is.
Writes STAGE.shape.onnx beside it and names it in STAGE.onnx.json
("shapeHead": the file, this run's recipe and validation errors).
Needs Debian's python3-torch and python3-onnx; the build does not.

Why: a patch shows a lip edge, not where along the edge its point sits; on
random renders most of the lower lips' error is along the lip. The shape head
sees the whole region: inputs "offsets" (1, 2K), the point heads' offsets
(point i's row i, columns 2i and 2i + 1, in units of sP / 2), and "points"
(1, 2K), the K points the patches are cut at minus their mean, divided by
their RMS distance from it; output (1, 2K) = offsets + an MLP (4K -> H -> H
-> 2K, ReLU) of both: the corrected offsets.

Training: the point model is read back from its ONNX file and kept fixed; its
offsets on every crop are computed once; the MLP learns on whole frames (the
job writes a frame's K patches as consecutive rows), L1 in pixels, hidden
points weigh `--hidden-weight`. Validation: the renders train_part_cnn.py
holds out (same rule and seed), at the estimate, visible points.
"""
import argparse
import hashlib
import json
import math
import os
import sys
import time

import numpy as np
import onnx
import torch
import torch.nn as nn
from onnx import numpy_helper

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from train_part_cnn import (add_shared_options, fmt, held_out, init_torch,  # noqa: E402
                            r4)  # the stage's options, split and formats


class OnnxPatchNet(nn.Module):
    """A point model train_part_cnn.py wrote, read back from its ONNX file (the
    export folds the batch norms into the convolutions): the same function."""

    def __init__(self, path):
        super().__init__()
        m = onnx.load(path)
        w = {i.name: torch.from_numpy(numpy_helper.to_array(i).copy()) for i in m.graph.initializer}
        convs = [n for n in m.graph.node if n.op_type == "Conv"]
        gemms = [n for n in m.graph.node if n.op_type == "Gemm"]

        def attrs(n):
            return {x.name: list(x.ints) if x.ints else x.i for x in n.attribute}

        if (len(m.graph.input) != 1 or len(convs) != 3 or len(gemms) != 2 or
                any(attrs(n).get("strides") != [2, 2] or attrs(n).get("pads") != [1, 1, 1, 1]
                    for n in convs) or any(attrs(n).get("transB") != 1 for n in gemms)):
            raise SystemExit(f"{path}: not a point model written by train_part_cnn.py")
        layers = []
        for n in convs:
            cw = w[n.input[1]]
            c = nn.Conv2d(cw.shape[1], cw.shape[0], 3, 2, 1)
            c.weight.data.copy_(cw)
            c.bias.data.copy_(w[n.input[2]])
            layers += [c, nn.ReLU()]
        self.features = nn.Sequential(*layers)
        lin = []
        for n in gemms:
            gw = w[n.input[1]]
            lin.append(nn.Linear(gw.shape[1], gw.shape[0]))
            lin[-1].weight.data.copy_(gw)
            lin[-1].bias.data.copy_(w[n.input[2]])
        self.head = nn.Sequential(nn.Flatten(), lin[0], nn.ReLU(), lin[1])

    def forward(self, x):
        return self.head(self.features(x - 0.5))


class ShapeHead(nn.Module):
    """(offsets (B, 2K), points (B, 2K)) -> corrected offsets (B, 2K)."""

    def __init__(self, points, hidden):
        super().__init__()
        self.mlp = nn.Sequential(nn.Linear(4 * points, hidden), nn.ReLU(inplace=True),
                                 nn.Linear(hidden, hidden), nn.ReLU(inplace=True),
                                 nn.Linear(hidden, 2 * points))

    def forward(self, offsets, points):
        return offsets + self.mlp(torch.cat([offsets, points], 1))


def normalised_points(pts):
    """(G, K, 2) px -> (G, 2K) float32: minus the mean, over the RMS distance from
    it, in float64 (as landmarks/cnn_part.cpp)."""
    pts = pts.astype(np.float64)
    c = pts - pts.mean(1, keepdims=True)
    r = np.sqrt((c ** 2).sum(-1).mean(1))
    return (c / r[:, None, None]).reshape(len(pts), -1).astype(np.float32)


def point_offsets(net, patches, k):
    """(G*K, 3, P, P) float -> (G, 2K): each patch's own head."""
    g = patches.shape[0] // k
    y = net(patches).view(g, k, k, 2)
    i = torch.arange(k)
    return y[:, i, i, :].reshape(g, 2 * k)


def export_shape_head(shape, k, path):
    shape.eval()
    tmp = path + ".tmp"
    torch.onnx.export(shape, (torch.zeros(1, 2 * k), torch.zeros(1, 2 * k)), tmp,
                      input_names=["offsets", "points"], output_names=["corrected"],
                      opset_version=11, do_constant_folding=True)
    onnx.checker.check_model(onnx.load(tmp))
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("crops", help="folder written by avatar-eval landmark-crops")
    ap.add_argument("stage", help="the stage's point model (ONNX, its .json beside it)")
    ap.add_argument("--epochs", type=int, default=60)
    ap.add_argument("--batch", type=int, default=64, help="frames per step")
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--hidden", type=int, default=256)
    add_shared_options(ap)
    a = ap.parse_args()

    init_torch(a)
    info = json.load(open(os.path.join(a.crops, "crops.json")))
    desc = json.load(open(a.stage + ".json"))
    patches = np.load(os.path.join(a.crops, "patches.npy"), mmap_mode="r")
    offsets = np.load(os.path.join(a.crops, "offsets.npy")).astype(np.float32)
    initial = np.load(os.path.join(a.crops, "initial.npy")).astype(np.float32)
    samples = np.load(os.path.join(a.crops, "samples.npy"))
    pts_path = os.path.join(a.crops, "points.npy")
    if not os.path.exists(pts_path):
        raise SystemExit(f"{pts_path}: missing (crops from an older landmark-crops)")
    n, p = patches.shape[0], patches.shape[1]
    k = len(info["indices"])
    scale = int(info.get("scale", 1))
    half = scale * p / 2
    if (desc.get("points") != k or desc.get("patchSize") != p or desc.get("scale", 1) != scale or
            desc.get("region") != info["region"]):
        raise SystemExit(f"{a.stage}.json: points/patchSize/scale/region differ from {a.crops}")
    if n % k or not (samples[:, 5].reshape(-1, k) == np.arange(k)).all():
        raise SystemExit(f"{a.crops}: rows are not whole frames of {k} points")
    g_count = n // k
    pts = torch.from_numpy(normalised_points(np.load(pts_path).reshape(g_count, k, 2)))
    y = torch.from_numpy(offsets.reshape(g_count, 2 * k))
    visible = (samples[:, 6] > 0).reshape(g_count, k)
    w = torch.from_numpy(np.repeat(np.where(visible, 1.0, a.hidden_weight), 2, 1).astype(np.float32))
    dist = samples[:, 2].reshape(g_count, k)[:, 0]

    is_val = held_out(samples, a.val_fraction, a.seed).reshape(g_count, k)[:, 0]
    tr = np.where(~is_val)[0]
    va = np.where(is_val & (samples[:, 4].reshape(g_count, k)[:, 0] == 0))[0]

    net = OnnxPatchNet(a.stage).eval()
    t0 = time.time()
    local = torch.zeros(g_count, 2 * k)
    with torch.no_grad():
        for b in range(0, g_count, 64):
            rows = slice(b * k, min(b + 64, g_count) * k)
            x = torch.from_numpy(np.ascontiguousarray(patches[rows])).permute(0, 3, 1, 2).float()
            local[b:b + 64] = point_offsets(net, x / 255.0, k)
    print(f"point offsets of {n} patches ({time.time() - t0:.0f} s)", flush=True)

    def rmse(pred, idx):
        err = (pred - y[idx].numpy()).reshape(len(idx), k, 2) * half
        out = []
        for sel in [np.ones(len(idx), bool)] + [dist[idx] == d for d in range(3)]:
            m = visible[idx] & sel[:, None]
            out.append(math.sqrt((err[m] ** 2).sum(-1).mean()) if m.any() else float("nan"))
        return out

    first = rmse(initial.reshape(g_count, 2 * k)[va], va)
    alone = rmse(local[va].numpy(), va)
    print(f"first stages: RMSE {fmt(first)}\npoint heads:  RMSE {fmt(alone)}", flush=True)
    shape = ShapeHead(k, a.hidden)
    opt = torch.optim.AdamW(shape.parameters(), lr=a.lr, weight_decay=a.weight_decay)
    steps = a.epochs * math.ceil(len(tr) / a.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=a.lr, total_steps=steps,
                                                pct_start=0.1)
    g = torch.Generator().manual_seed(a.seed)

    def predict(idx):
        shape.eval()
        with torch.no_grad():
            out = shape(local[idx], pts[idx]).numpy()
        shape.train()
        return out

    t0 = time.time()
    for epoch in range(a.epochs):
        perm = torch.from_numpy(tr[torch.randperm(len(tr), generator=g).numpy()])
        total = 0.0
        for b in range(0, len(perm), a.batch):
            j = perm[b:b + a.batch]
            loss = ((shape(local[j], pts[j]) - y[j]).abs() * w[j]).sum() / (len(j) * k) * half
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss) * len(j)
        if (epoch + 1) % 10 == 0 or epoch + 1 == a.epochs:
            print(f"epoch {epoch + 1}/{a.epochs}: train L1 {total / len(tr):.3f} px per point, "
                  f"validation RMSE {fmt(rmse(predict(va), va))} ({time.time() - t0:.0f} s)",
                  flush=True)

    ev = rmse(predict(va), va)
    base, _ = os.path.splitext(a.stage)
    out = base + ".shape.onnx"
    export_shape_head(shape, k, out)
    desc["shapeHead"] = {
        "file": os.path.basename(out), "hidden": a.hidden,
        "recipe": {
            "crops": dict({kk: info[kk] for kk in ("avatars", "framesPerAvatar", "mix", "expressionSeed",
                                                    "jitterSeed", "jitterCopies", "jitterPx", "mirror",
                                                    "scale", "modelHash")},
                          cnnStages=info.get("cnnStages", 0)),
            "train": {"epochs": a.epochs, "batch": a.batch, "lr": a.lr,
                      "weightDecay": a.weight_decay, "hiddenWeight": a.hidden_weight,
                      "valFraction": a.val_fraction, "threads": a.threads, "seed": a.seed,
                      "torch": torch.__version__,
                      "pointModelSha256": hashlib.sha256(open(a.stage, "rb").read()).hexdigest()},
        },
        "frames": {"train": int(len(tr)), "validation": int(len(va))},
        "validationRmsePx": {"firstStages": r4(first), "pointHeads": r4(alone), "shapeHead": r4(ev)},
        "trainSeconds": round(time.time() - t0),
    }
    with open(a.stage + ".json.tmp", "w") as f:
        json.dump(desc, f, indent=1)
        f.write("\n")
    os.replace(a.stage + ".json.tmp", a.stage + ".json")
    print(f"wrote {out} ({os.path.getsize(out)} bytes), named in {a.stage}.json; "
          f"validation RMSE {fmt(ev)}")


if __name__ == "__main__":
    main()
