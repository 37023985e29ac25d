#!/usr/bin/env python3
"""A small mesh + texture VAE in the style of Deep Appearance Models
(Lombardi et al. 2018) for one built-in identity, trained on that avatar's
decoded meshes and textures (`avatar-eval decode`), exported to ONNX as a
neural avatar's decoder (decoder/neural/neural_model.h).

  train_dam.py DATA OUT [--epochs N] [--seed S]

DATA holds what assets/neural/README.md's recipe decodes:
  moving.npy                  int64 (K,)  template vertices the decoder moves
  zero_k/vertices.npy         (1, K, 3)   neutral positions of those vertices, m
  zero_k/texture.npy          (1, h, w, 3) neutral texture rectangle, averaged
  train/, held/               vertices.npy (T, K, 3), texture.npy (T, h, w, 3)
OUT receives decoder.onnx (code (N, 256) -> offsets (N, K, 3) m, texture
delta (N, 3, H, W) linear, H x W = s x (h, w)), encoder.onnx (offsets mm
(N, 3K), texture delta (N, 3, h, w) -> code mean (N, 256)) and report.json
(reconstruction error on the held-out frames: vertices in mm, the low-res
texture delta in dB).

Architecture:
  encoder  geometry offsets (mm) -> FC 3K/8-subsampled -> 256; texture delta
           -> 3 stride-2 convs -> FC 256; concat -> FC 512 -> mean, log-var (256)
  decoder  z -> FC 256 -> FC 256 -> geometry: FC 256 -> 32 -> linear basis 3K
           (no bias: z = 0 gives ~ the neutral face); texture: FC 256 ->
           (64, h/16, w/16) -> 4 transposed convs (x2) -> (3, h, w) delta
           -> bilinear x s in the ONNX graph
Loss: L1 on offsets (mm) + 10 x L1 on the texture delta + 1e-4 x KL.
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
RANK = 32
SCALE = 5  # texture rectangle = SCALE x the averaged training rectangle


class Encoder(nn.Module):
    def __init__(self, k, h, w):
        super().__init__()
        self.sub = 8
        self.geo = nn.Linear(3 * ((k + self.sub - 1) // self.sub), 256)
        self.tex = nn.Sequential(
            nn.Conv2d(3, 16, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.Conv2d(16, 32, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.Conv2d(32, 32, 4, 2, 1), nn.LeakyReLU(0.2))
        self.tex_fc = nn.Linear(32 * (h // 8) * (w // 8), 256)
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
        self.tex_fc = nn.Linear(256, 64 * (h // 16) * (w // 16))
        self.tex = nn.Sequential(
            nn.ConvTranspose2d(64, 32, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.ConvTranspose2d(32, 16, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.ConvTranspose2d(16, 8, 4, 2, 1), nn.LeakyReLU(0.2),
            nn.ConvTranspose2d(8, 3, 4, 2, 1))

    def forward(self, z):  # -> offsets mm (N, K, 3), texture delta (N, 3, h, w)
        x = self.trunk(z)
        geo = self.geo_basis(self.geo_low(x)).view(-1, self.k, 3)
        t = self.tex_fc(x).view(-1, 64, self.h // 16, self.w // 16)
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
    ap.add_argument("--batch", type=int, default=32)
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
    opt = torch.optim.Adam(list(enc.parameters()) + list(dec.parameters()), lr=5e-4)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, a.epochs)
    n = geo.shape[0]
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
            torch.nn.utils.clip_grad_norm_(list(enc.parameters()) + list(dec.parameters()), 10.0)
            opt.step()
            total += loss.item() * len(b)
        sched.step()
        r = evaluate(hgeo, htex)
        print("epoch %d loss %.4f held: %.3f mm mean, %.2f mm max, texture %.1f dB (%.0f s)"
              % (epoch, total / n, r["vertex_mean_mm"], r["vertex_max_mm"],
                 r["texture_delta_psnr_db"], time.time() - t_start), flush=True)

    os.makedirs(a.out, exist_ok=True)
    enc.eval()
    dec.eval()
    report = {"held_out": evaluate(hgeo, htex), "train": evaluate(geo[:300], tex[:300]),
              "epochs": a.epochs, "seed": a.seed, "batch": a.batch, "latent": LATENT,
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
    with open(os.path.join(a.out, "report.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(json.dumps(report["held_out"]))


if __name__ == "__main__":
    main()
