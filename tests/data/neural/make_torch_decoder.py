#!/usr/bin/env python3
"""A tiny DAM-style decoder exported by torch.onnx, as users export theirs:
the file neural_decoder_test reads to check that avatar-eval runs a PyTorch
export (Gemm with transB, LeakyRelu, ConvTranspose, bilinear Upsample/Resize,
a Reshape with a dynamic batch) the way PyTorch computes it.

  /usr/bin/python3 make_torch_decoder.py   # (Debian python3-torch, python3-onnx)

writes, beside this script:
  torch_decoder.onnx        code (N, 16) -> offsets (N, 8, 3) m of 8 listed
                            vertices, texture delta (N, 3, 16, 16) linear
  torch_decoder.codes.npy   (3, 16) codes
  torch_decoder.offsets.npy (3, 8, 3) what PyTorch computes for them
  torch_decoder.texture.npy (3, 3, 16, 16)
Made with torch 1.13.1 (Debian 12), seed 5, opset 11.
"""
import os

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F


class Decoder(nn.Module):
    def __init__(self):
        super().__init__()
        self.trunk = nn.Sequential(nn.Linear(16, 32), nn.LeakyReLU(0.2))
        self.geo = nn.Linear(32, 8 * 3)
        self.tex_fc = nn.Linear(32, 8 * 4 * 4)
        self.up = nn.ConvTranspose2d(8, 3, 4, 2, 1)

    def forward(self, code):
        x = self.trunk(code)
        offsets = self.geo(x).view(-1, 8, 3) * 1e-3
        t = self.up(self.tex_fc(x).view(-1, 8, 4, 4))
        return offsets, 0.05 * F.interpolate(t, scale_factor=2, mode="bilinear",
                                             align_corners=False)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    torch.manual_seed(5)
    model = Decoder().eval()
    codes = torch.randn(3, 16)
    with torch.no_grad():
        offsets, texture = model(codes)
    torch.onnx.export(model, codes[:2], os.path.join(here, "torch_decoder.onnx"),
                      input_names=["code"], output_names=["offsets", "texture"],
                      dynamic_axes={"code": {0: "N"}, "offsets": {0: "N"}, "texture": {0: "N"}},
                      opset_version=11)
    np.save(os.path.join(here, "torch_decoder.codes.npy"), codes.numpy())
    np.save(os.path.join(here, "torch_decoder.offsets.npy"), offsets.numpy())
    np.save(os.path.join(here, "torch_decoder.texture.npy"), texture.numpy())


if __name__ == "__main__":
    main()
