#!/usr/bin/env python3
"""A small mesh + texture VAE in the style of Deep Appearance Models
(Lombardi et al. 2018) for one built-in identity, trained on that avatar's
decoded meshes and textures (`avatar-eval decode`), exported to ONNX as a
neural avatar's decoder (decoder/neural/neural_model.h).

  train_dam.py DATA OUT [--epochs N] [--seed S] [--batch B] [--lr L]

DATA is what make_dam_data.py writes:
  zero_k/                     the neutral face
  train/, held/, window/, detector/
                              vertices.npy (T, K, 3) m of the K moving
                              template vertices, texture.npy (T, h, w, 3)
                              linear (the texture-basis rectangle averaged)
OUT receives
  decoder.onnx    code (N, 256) -> offsets (N, K, 3) m, texture delta
                  (N, 3, H, W) linear, H x W = SCALE x (h, w) (opset 11, what
                  OpenCV 4.6 imports)
  encoder.onnx    offsets mm (N, K, 3), texture delta (N, 3, h, w) -> code
                  mean (N, 256) (not shipped: the codes it makes are)
  window_codes.npy, detector_codes.npy, held_codes.npy, zero_k_codes.npy
                  the encoder's means of those sets (float32 (T, 256))
  weights.pt      both networks' weights (torch.save), to encode more later
  report.json     reconstruction errors: held-out mixtures, the demo window
                  (vertices in mm, the low-res texture delta in dB), settings

Architecture:
  encoder  geometry offsets (mm) -> FC on every 8th vertex -> 256; texture
           delta -> 4 stride-2 convs -> FC 256; concat -> FC 512 -> mean,
           log-variance (256)
  decoder  z -> FC 256 -> FC 256 -> geometry: FC -> 48 -> linear basis 3K (no
           bias; initialised to the training offsets' 48 principal
           components); texture: FC -> (64, h/32, w/32) -> 5 transposed convs
           (x2 each) -> (3, h, w) delta -> bilinear x SCALE in the ONNX graph
Loss: L1 on offsets (mm) + 10 x L1 on the texture delta + 1e-4 x KL. Adam
with a one-cycle schedule to --lr; seeded (torch.manual_seed), CPU.
"""
import argparse
import json
import os
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

LATENT = 256
RANK = 48
SCALE = 5  # texture rectangle = SCALE x the averaged training rectangle


class Encoder(nn.Module):
    def __init__(self, k, h, w):
        super().__init__()
        self.sub = 8
        self.geo = nn.Linear(3 * ((k + self.sub - 1) // self.sub), 256)
        self.tex = nn.Sequential(
            nn.Conv2d(3, 16, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.Conv2d(16, 32, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.Conv2d(32, 32, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.Conv2d(32, 32, 4, 2, 1), nn.LeakyReLU(0.2))
        self.tex_fc = nn.Linear(32 * (h // 16) * (w // 16), 256)
        self.fc = nn.Linear(512, 512)
        self.mu = nn.Linear(512, LATENT)
        self.logvar = nn.Linear(512, LATENT)

    def forward(self, geo_mm, tex):  # geo_mm (N, K, 3), tex (N, 3, h, w)
        g = F.leaky_relu(self.geo(geo_mm[:, ::self.sub].reshape(geo_mm.shape[0], -1)), 0.2)
        t = F.leaky_relu(self.tex_fc(self.tex(tex).flatten(1)), 0.2)
        x = F.leaky_relu(self.fc(torch.cat([g, t], 1)), 0.2)
        return self.mu(x), self.logvar(x).clamp(-10, 4)


class Decoder(nn.Module):
    def __init__(self, k, h, w):
        super().__init__()
        self.k, self.h, self.w = k, h, w
        self.trunk = nn.Sequential(nn.Linear(LATENT, 256), nn.LeakyReLU(0.2),
                                   nn.Linear(256, 256), nn.LeakyReLU(0.2))
        self.geo_low = nn.Linear(256, RANK)
        self.geo_basis = nn.Linear(RANK, 3 * k, bias=False)
        self.tex_fc = nn.Linear(256, 64 * (h // 32) * (w // 32))
        self.tex = nn.Sequential(
            nn.ConvTranspose2d(64, 48, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.ConvTranspose2d(48, 32, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.ConvTranspose2d(32, 16, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.ConvTranspose2d(16, 8, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.ConvTranspose2d(8, 3, 4, 2, 1))

    def forward(self, z):  # -> offsets mm (N, K, 3), texture delta (N, 3, h, w)
        x = self.trunk(z)
        geo = self.geo_basis(self.geo_low(x)).view(-1, self.k, 3)
        t = self.tex_fc(x).view(-1, 64, self.h // 32, self.w // 32)
        return geo, self.tex(t) * 0.1


class Export(nn.Module):
    """The decoder as the neural avatar runs it: metres, full-res delta."""

    def __init__(self, dec):
        super().__init__()
        self.dec = dec

    def forward(self, code):
        geo, tex = self.dec(code)
        return geo * 1e-3, F.interpolate(tex, scale_factor=SCALE, mode="bilinear",
                                         align_corners=False)


class ExportEncoder(nn.Module):
    def __init__(self, enc):
        super().__init__()
        self.enc = enc

    def forward(self, geo_mm, tex):
        return self.enc(geo_mm, tex)[0]


def load(d, name, x0, t0):
    v = np.load(os.path.join(d, name, "vertices.npy"))
    t = np.load(os.path.join(d, name, "texture.npy"))
    geo = torch.from_numpy((v - x0) * 1e3).float()                 # mm
    tex = torch.from_numpy(t - t0).float().permute(0, 3, 1, 2)      # (T, 3, h, w)
    return geo, tex


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("data")
    ap.add_argument("out")
    ap.add_argument("--epochs", type=int, default=12)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--lr", type=float, default=1e-3)
    a = ap.parse_args()
    torch.manual_seed(a.seed)
    torch.set_num_threads(int(os.environ.get("TORCH_THREADS", "2")))
    torch.backends.mkldnn.enabled = False
    x0 = np.load(os.path.join(a.data, "zero_k", "vertices.npy"))[0]
    t0 = np.load(os.path.join(a.data, "zero_k", "texture.npy"))[0]
    geo, tex = load(a.data, "train", x0, t0)
    hgeo, htex = load(a.data, "held", x0, t0)
    k, h, w = geo.shape[1], tex.shape[2], tex.shape[3]
    enc, dec = Encoder(k, h, w), Decoder(k, h, w)
    # The geometry basis starts as the training offsets' principal
    # components, scaled to unit-variance coefficients: the network then
    # learns the map from the code to them (rank 48 PCA alone reconstructs the
    # held-out offsets to ~0.02 mm mean) instead of the basis from scratch.
    with torch.no_grad():
        x = geo.reshape(geo.shape[0], -1)
        _, sv, vt = torch.linalg.svd(x, full_matrices=False)
        dec.geo_basis.weight.copy_((vt[:RANK] * (sv[:RANK, None] / np.sqrt(len(x)))).T)
    n = geo.shape[0]
    params = list(enc.parameters()) + list(dec.parameters())
    opt = torch.optim.Adam(params, lr=a.lr)
    steps = a.epochs * ((n + a.batch - 1) // a.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=a.lr, total_steps=steps)
    gen = torch.Generator().manual_seed(a.seed)
    t_start = time.time()

    def evaluate(g, t):
        enc.eval()
        dec.eval()
        with torch.no_grad():
            mu, _ = enc(g, t)
            pg, pt = dec(mu)
        enc.train()
        dec.train()
        vert_mm = (pg - g).norm(dim=2)
        mse = ((pt - t) ** 2).mean().item()
        return {"vertex_mean_mm": vert_mm.mean().item(),
                "vertex_max_mm": vert_mm.max().item(),
                "vertex_p99_mm": torch.quantile(vert_mm.flatten()[::7], 0.99).item(),
                "texture_delta_psnr_db": 10 * np.log10(1.0 / max(mse, 1e-20))}

    for epoch in range(a.epochs):
        perm = torch.randperm(n, generator=gen)
        total = 0.0
        for i in range(0, n, a.batch):
            b = perm[i:i + a.batch]
            mu, logvar = enc(geo[b], tex[b])
            z = mu + torch.randn(mu.shape, generator=gen) * torch.exp(0.5 * logvar)
            pg, pt = dec(z)
            kl = -0.5 * torch.mean(1 + logvar - mu ** 2 - logvar.exp())
            loss = (pg - geo[b]).abs().mean() + 10 * (pt - tex[b]).abs().mean() + 1e-4 * kl
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(params, 10.0)
            opt.step()
            sched.step()
            total += loss.item() * len(b)
        r = evaluate(hgeo, htex)
        print("epoch %d loss %.4f held: %.3f mm mean, %.2f mm max, texture %.1f dB (%.0f s)"
              % (epoch, total / n, r["vertex_mean_mm"], r["vertex_max_mm"],
                 r["texture_delta_psnr_db"], time.time() - t_start), flush=True)

    os.makedirs(a.out, exist_ok=True)
    enc.eval()
    dec.eval()
    report = {"held_out": evaluate(hgeo, htex), "train": evaluate(geo[:300], tex[:300]),
              "epochs": a.epochs, "seed": a.seed, "batch": a.batch, "lr": a.lr, "latent": LATENT,
              "rank": RANK, "vertices": int(k), "texture_lowres": [int(h), int(w)],
              "texture_scale": SCALE, "seconds": time.time() - t_start}
    code = torch.zeros(2, LATENT)
    torch.onnx.export(Export(dec), code, os.path.join(a.out, "decoder.onnx"),
                      input_names=["code"], output_names=["offsets", "texture"],
                      dynamic_axes={"code": {0: "N"}, "offsets": {0: "N"}, "texture": {0: "N"}},
                      opset_version=11)
    torch.onnx.export(ExportEncoder(enc), (geo[:2], tex[:2]), os.path.join(a.out, "encoder.onnx"),
                      input_names=["offsets_mm", "texture_delta"], output_names=["code"],
                      dynamic_axes={"offsets_mm": {0: "N"}, "texture_delta": {0: "N"},
                                    "code": {0: "N"}},
                      opset_version=11)
    # The codes the demo and the avatar's landmark detector use: the
    # encoder's means of the demo window, the detector set and the neutral.
    with torch.no_grad():
        for name in ("window", "detector", "held", "zero_k"):
            g, t = load(a.data, name, x0, t0)
            codes = torch.cat([enc(g[i:i + 256], t[i:i + 256])[0]
                               for i in range(0, len(g), 256)])
            np.save(os.path.join(a.out, name + "_codes.npy"), codes.numpy().astype(np.float32))
            if name == "window":
                report["window"] = evaluate(g, t)
    torch.save({"encoder": enc.state_dict(), "decoder": dec.state_dict()},
               os.path.join(a.out, "weights.pt"))
    with open(os.path.join(a.out, "report.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(json.dumps(report["held_out"]))


if __name__ == "__main__":
    main()
