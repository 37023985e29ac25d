#!/usr/bin/env python3
"""Trains a CNN part model (landmarks/cnn_part.h) on `avatar-eval landmark-crops`
output and exports it to ONNX for OpenCV dnn.

    python3 landmarks/cnn/train_part_cnn.py CROPS_DIR OUT.onnx [--epochs E] ...

Writes OUT.onnx and OUT.onnx.json (the description the detector reads: region,
points, patch size, passes; plus this run's recipe and validation errors).
Needs Debian's python3-torch and python3-onnx; the build does not.

Input: (K, 3, P, P) float32, point i's patch (BGR bytes / 255) in row i; the
shift to zero mean is the graph's first node. Output: (K, 2K); row i, columns
2i and 2i + 1, is point i's offset from its patch centre in units of P / 2
(a shared trunk, one linear head per point). Loss: L1 in pixels on the
patch's own head; points the oracle marks hidden weigh `--hidden-weight`
(their position is the mesh's, which the pixels only suggest). Validation:
whole renders held out; RMSE over visible points of the patches placed at the
first stages' estimate, next to those stages' own RMSE on the same points.
"""
import argparse
import json
import math
import os
import time

import numpy as np
import torch
import torch.nn as nn


def cbr(cin, cout, stride):
    return [nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True)]


class PatchNet(nn.Module):
    """Three stride-2 3x3 convolutions (P -> P/8), then two linear layers."""

    def __init__(self, patch, points, c):
        super().__init__()
        layers = cbr(3, c[0], 2) + cbr(c[0], c[1], 2) + cbr(c[1], c[2], 2)
        self.features = nn.Sequential(*layers)
        f = patch // 8
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(c[2] * f * f, c[3]),
                                  nn.ReLU(inplace=True), nn.Linear(c[3], 2 * points))

    def forward(self, x):
        return self.head(self.features(x - 0.5))


def add_shared_options(ap):
    """The options a stage and its shape head (train_shape_head.py) share, with
    one default each: --val-fraction and --seed pick the held-out renders, so
    equal defaults validate both on one set."""
    ap.add_argument("--weight-decay", type=float, default=1e-4)
    ap.add_argument("--hidden-weight", type=float, default=0.3)
    ap.add_argument("--val-fraction", type=float, default=0.05)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)


def init_torch(a):
    """Seeds torch and sets its threads from the shared options."""
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    # Debian's oneDNN path is 2-3x slower than the native kernels on these
    # small convolutions (measured), and the native ones are deterministic.
    torch.backends.mkldnn.enabled = False


def held_out(samples, fraction, seed):
    """Per crop row, whether its render is held out for validation: a `fraction`
    of the (avatar, frame) renders, drawn with `seed` (train_shape_head.py uses
    the same rule, so a stage and its shape head are validated on one set)."""
    key = samples[:, 0] * 1000003 + samples[:, 1]
    rng = np.random.RandomState(seed)
    frames = np.unique(key)
    val = set(rng.choice(frames, max(1, int(len(frames) * fraction)), replace=False).tolist())
    return np.isin(key, list(val))


def fmt(r):
    """An RMSE list [all, plausible, random, realistic] for the log."""
    return f"{r[0]:.3f} px (plausible {r[1]:.3f}, random {r[2]:.3f}, realistic {r[3]:.3f})"


def r4(r):
    """The same for the .json."""
    return {"all": round(r[0], 4), "plausible": round(r[1], 4), "random": round(r[2], 4),
            "realistic": round(r[3], 4)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("crops", help="folder written by avatar-eval landmark-crops")
    ap.add_argument("out", help="ONNX file to write (its .json beside it)")
    ap.add_argument("--epochs", type=int, default=4)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--lr", type=float, default=3e-3)
    ap.add_argument("--widths", default="16,32,64,128")
    ap.add_argument("--passes", type=int, default=1, help="corrections per frame at run time")
    add_shared_options(ap)
    a = ap.parse_args()

    init_torch(a)
    info = json.load(open(os.path.join(a.crops, "crops.json")))
    patches = np.load(os.path.join(a.crops, "patches.npy"))
    offsets = np.load(os.path.join(a.crops, "offsets.npy")).astype(np.float32)
    initial = np.load(os.path.join(a.crops, "initial.npy")).astype(np.float32)
    samples = np.load(os.path.join(a.crops, "samples.npy"))
    n, p = patches.shape[0], patches.shape[1]
    k = len(info["indices"])
    scale = int(info.get("scale", 1))
    half = scale * p / 2  # offsets are in units of the block's half side
    if p != info["patchSize"] or offsets.shape != (n, 2) or samples.shape != (n, 7):
        raise SystemExit(f"{a.crops}: the arrays do not match crops.json")
    is_val = held_out(samples, a.val_fraction, a.seed)
    tr = np.where(~is_val)[0]
    va = np.where(is_val & (samples[:, 4] == 0))[0]  # at the estimate
    point = torch.from_numpy(samples[:, 5].astype(np.int64))
    visible = samples[:, 6] > 0
    dist = samples[:, 2]
    x_all = torch.from_numpy(patches).permute(0, 3, 1, 2).contiguous()  # uint8 N,3,P,P
    y_all = torch.from_numpy(offsets)
    w_all = torch.from_numpy(np.where(visible, 1.0, a.hidden_weight).astype(np.float32))
    widths = [int(v) for v in a.widths.split(",")]
    net = PatchNet(p, k, widths)
    opt = torch.optim.AdamW(net.parameters(), lr=a.lr, weight_decay=a.weight_decay)
    steps = a.epochs * math.ceil(len(tr) / a.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=a.lr, total_steps=steps,
                                                pct_start=0.1)
    g = torch.Generator().manual_seed(a.seed)

    def rmse(err_px, idx):
        out = []
        for sel in [np.ones(len(idx), bool)] + [dist[idx] == d for d in range(3)]:
            m = sel & visible[idx]
            out.append(math.sqrt((err_px[m] ** 2).sum(-1).mean()) if m.any() else float("nan"))
        return out

    def predict(idx):
        net.eval()
        out = np.zeros((len(idx), 2), np.float32)
        with torch.no_grad():
            for b in range(0, len(idx), 1024):
                j = torch.from_numpy(idx[b:b + 1024])
                o = net(x_all[j].float() / 255.0).view(len(j), k, 2)
                out[b:b + 1024] = o[torch.arange(len(j)), point[j]].numpy()
        net.train()
        return out

    first = rmse((offsets[va] - initial[va]) * half, va)
    print(f"first stages on the validation renders: RMSE {fmt(first)}", flush=True)
    t0 = time.time()
    for epoch in range(a.epochs):
        perm = tr[torch.randperm(len(tr), generator=g).numpy()]
        total, seen = 0.0, 0
        for b in range(0, len(perm), a.batch):
            j = torch.from_numpy(perm[b:b + a.batch])
            x = x_all[j].float() / 255.0
            gain = 1.0 + 0.15 * (torch.rand(len(j), 1, 1, 1, generator=g) * 2 - 1)
            off = 0.05 * (torch.rand(len(j), 1, 1, 1, generator=g) * 2 - 1)
            x = (x * gain + off).clamp(0, 1)
            o = net(x).view(len(j), k, 2)[torch.arange(len(j)), point[j]]
            loss = ((o - y_all[j]).abs().sum(-1) * w_all[j]).mean() * half
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss) * len(j)
            seen += len(j)
        ev = rmse((offsets[va] - predict(va)) * half, va)
        print(f"epoch {epoch + 1}/{a.epochs}: train L1 {total / seen:.3f} px, validation RMSE "
              f"{fmt(ev)} ({time.time() - t0:.0f} s)", flush=True)

    ev = rmse((offsets[va] - predict(va)) * half, va)
    net.eval()
    tmp = a.out + ".tmp"
    torch.onnx.export(net, torch.zeros(k, 3, p, p), tmp, input_names=["patches"],
                      output_names=["offsets"], opset_version=11, do_constant_folding=True)
    import onnx
    onnx.checker.check_model(onnx.load(tmp))
    os.replace(tmp, a.out)
    desc = {
        "format": "avatar-eval-cnn-part", "version": 1,
        "region": info["region"], "points": k, "patchSize": p, "scale": scale, "passes": a.passes,
        "scheme": info["scheme"],
        "recipe": {
            "crops": dict({kk: info[kk] for kk in ("avatars", "framesPerAvatar", "mix", "expressionSeed",
                                                    "jitterSeed", "jitterCopies", "jitterPx", "mirror", "scale",
                                                    "modelHash")},
                          cnnStages=info.get("cnnStages", 0)),
            "train": {"epochs": a.epochs, "batch": a.batch, "lr": a.lr,
                      "weightDecay": a.weight_decay, "widths": widths,
                      "hiddenWeight": a.hidden_weight, "valFraction": a.val_fraction,
                      "threads": a.threads, "seed": a.seed, "torch": torch.__version__},
        },
        "patches": {"train": int(len(tr)), "validation": int(len(va))},
        "validationRmsePx": {"firstStages": r4(first), "cnn": r4(ev)},
        "trainSeconds": round(time.time() - t0),
    }
    with open(a.out + ".json.tmp", "w") as f:
        json.dump(desc, f, indent=1)
        f.write("\n")
    os.replace(a.out + ".json.tmp", a.out + ".json")
    print(f"wrote {a.out} ({os.path.getsize(a.out)} bytes); validation RMSE {fmt(ev)}")


if __name__ == "__main__":
    main()
