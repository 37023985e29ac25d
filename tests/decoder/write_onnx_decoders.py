#!/usr/bin/env python3
"""ONNX decoders for the neural-avatar tests, written with python3-onnx.

  write_onnx_decoders.py linear DIR   # DIR/linear.onnx from the .npy files the
                                      # test wrote (a built-in avatar's linear
                                      # model: MatMul + Add, texture basis
                                      # layers padded into one rectangle)
  write_onnx_decoders.py toy DIR V C  # small decoders for the error cases
  write_onnx_decoders.py offsets DIR  # DIR/offsets.onnx: verts = code @ dpos
                                      # (DIR/dpos.npy, (C, 3V))
  write_onnx_decoders.py dam DIR V    # a decoder of Deep Appearance Model
                                      # size with random weights (speed only)

linear: code (N, C) -> verts (N, 3V) = code @ dpos + x0,
        nrm (N, 3V) = code @ dnrm + n0,
        tex (N, H, W, 3) = tex0 + sum over layers l of
            Pad(Reshape(code[:, c_l] @ delta_l, (N, h_l, w_l, 3)))
        over the union rectangle of the layers (tex.json).
"""
import json
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OPSET = 11


def const(name, array):
    return numpy_helper.from_array(np.ascontiguousarray(array), name)


def save(graph, path):
    model = helper.make_model(graph, producer_name="avatar-eval tests",
                              opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, path)


def linear(d):
    # Constants broadcast over the batch are given without a batch axis:
    # OpenCV 4.6 does not broadcast a (1, K) constant over N > 1 rows.
    x0 = np.load(os.path.join(d, "x0.npy")).reshape(-1).astype(np.float32)
    dpos = np.load(os.path.join(d, "dpos.npy")).astype(np.float32)
    n0 = np.load(os.path.join(d, "n0.npy")).reshape(-1).astype(np.float32)
    dnrm = np.load(os.path.join(d, "dnrm.npy")).astype(np.float32)
    c = dpos.shape[0]
    with open(os.path.join(d, "tex.json")) as f:
        tex = json.load(f)
    X0, Y0, W, H = tex["union"]
    tex0 = np.load(os.path.join(d, "tex0.npy")).astype(np.float32).reshape(H, W, 3)
    nodes, inits = [], [const("dpos", dpos), const("x0", x0), const("dnrm", dnrm),
                        const("n0", n0), const("tex0", tex0)]
    nodes += [helper.make_node("MatMul", ["code", "dpos"], ["vmul"]),
              helper.make_node("Add", ["vmul", "x0"], ["verts"]),
              helper.make_node("MatMul", ["code", "dnrm"], ["nmul"]),
              helper.make_node("Add", ["nmul", "n0"], ["nrm"])]
    acc = None
    for i, l in enumerate(tex["layers"]):
        x, y, w, h, k = l["x0"], l["y0"], l["width"], l["height"], l["coefficient"]
        delta = np.load(os.path.join(d, l["file"])).astype(np.float32).reshape(1, h * w * 3)
        p = "l%d_" % i
        inits += [const(p + "delta", delta),
                  const(p + "starts", np.array([k], np.int64)),
                  const(p + "ends", np.array([k + 1], np.int64)),
                  const(p + "axes", np.array([1], np.int64)),
                  const(p + "shape", np.array([-1, h, w, 3], np.int64)),
                  const(p + "pads", np.array([0, y - Y0, x - X0, 0,
                                              0, Y0 + H - y - h, X0 + W - x - w, 0], np.int64))]
        nodes += [helper.make_node("Slice", ["code", p + "starts", p + "ends", p + "axes"],
                                   [p + "w"]),
                  helper.make_node("MatMul", [p + "w", p + "delta"], [p + "mul"]),
                  helper.make_node("Reshape", [p + "mul", p + "shape"], [p + "rect"]),
                  helper.make_node("Pad", [p + "rect", p + "pads"], [p + "full"])]
        if acc is None:
            acc = p + "full"
        else:
            nodes.append(helper.make_node("Add", [acc, p + "full"], [p + "sum"]))
            acc = p + "sum"
    nodes.append(helper.make_node("Add", [acc, "tex0"], ["tex"]))
    graph = helper.make_graph(
        nodes, "linear_decoder",
        [helper.make_tensor_value_info("code", TensorProto.FLOAT, ["N", c])],
        [helper.make_tensor_value_info("verts", TensorProto.FLOAT, ["N", x0.shape[0]]),
         helper.make_tensor_value_info("nrm", TensorProto.FLOAT, ["N", n0.shape[0]]),
         helper.make_tensor_value_info("tex", TensorProto.FLOAT, ["N", H, W, 3])],
        inits)
    save(graph, os.path.join(d, "linear.onnx"))


def toy(d, v, c):
    """Offsets decoders on a template of V vertices with C coefficients."""
    rng = np.random.default_rng(7)
    w = (rng.standard_normal((c, 3 * v)) * 1e-3).astype(np.float32)
    np.save(os.path.join(d, "w.npy"), w)
    code = helper.make_tensor_value_info("code", TensorProto.FLOAT, ["N", c])

    def offsets(name, out_width, extra_nodes=(), out="verts", extra_inits=()):
        ww = w[:, :out_width]
        nodes = [helper.make_node("MatMul", ["code", "w"], ["mm"])] + list(extra_nodes)
        if not extra_nodes:
            nodes[0].output[0] = out
        graph = helper.make_graph(
            nodes, name, [code],
            [helper.make_tensor_value_info(out, TensorProto.FLOAT, ["N", out_width])],
            [const("w", ww)] + list(extra_inits))
        save(graph, os.path.join(d, name + ".onnx"))

    # Exact offsets decoder: verts = code @ w.
    offsets("offsets", 3 * v)
    # One vertex short.
    offsets("short", 3 * v - 3)
    # NaN where code @ w + 1 < 0: sqrt of it (a frame with a large negative
    # code gives NaN, a small code does not). OpenCV folds the Add into the
    # MatMul's bias; a constant after the Sqrt would not broadcast over N > 1.
    offsets("nan", 3 * v,
            [helper.make_node("Add", ["mm", "one"], ["shifted"]),
             helper.make_node("Sqrt", ["shifted"], ["verts"])],
            extra_inits=[const("one", np.ones(3 * v, np.float32))])
    # verts = code @ w + b with b of shape (1, 3V): OpenCV 4.6 runs it on one
    # row but does not broadcast b over N > 1.
    offsets("batch_one", 3 * v,
            [helper.make_node("Add", ["mm", "b"], ["verts"])],
            extra_inits=[const("b", np.zeros((1, 3 * v), np.float32))])
    # A texture (N, 3, 4, 8) in [-1, 1] (sRGB-encoded) beside the offsets:
    # tex = code @ t, t = 0.25 for coefficient 0 and -0.5 for the others.
    t = np.full((c, 3 * 4 * 8), -0.5, np.float32)
    t[0] = 0.25
    nodes = [helper.make_node("MatMul", ["code", "w"], ["verts"]),
             helper.make_node("MatMul", ["code", "t"], ["tflat"]),
             helper.make_node("Reshape", ["tflat", "tshape"], ["tex"])]
    graph = helper.make_graph(
        nodes, "textured", [code],
        [helper.make_tensor_value_info("verts", TensorProto.FLOAT, ["N", 3 * v]),
         helper.make_tensor_value_info("tex", TensorProto.FLOAT, ["N", 3, 4, 8])],
        [const("w", w), const("t", t), const("tshape", np.array([-1, 3, 4, 8], np.int64))])
    save(graph, os.path.join(d, "textured.onnx"))
    # Offsets of 3 listed vertices, (N, 3, 3) = reshape(code @ w3) with w3 the
    # first 9 columns of w; and a (N, 3, 4, 8) texture delta of 0.25 code[0].
    nodes = [helper.make_node("MatMul", ["code", "w3"], ["flat"]),
             helper.make_node("Reshape", ["flat", "vshape"], ["verts"]),
             helper.make_node("MatMul", ["code", "t"], ["tflat"]),
             helper.make_node("Reshape", ["tflat", "tshape"], ["tex"])]
    t = np.zeros((c, 3 * 4 * 8), np.float32)
    t[0] = 0.25
    graph = helper.make_graph(
        nodes, "listed", [code],
        [helper.make_tensor_value_info("verts", TensorProto.FLOAT, ["N", 3, 3]),
         helper.make_tensor_value_info("tex", TensorProto.FLOAT, ["N", 3, 4, 8])],
        [const("w3", w[:, :9].copy()), const("vshape", np.array([-1, 3, 3], np.int64)),
         const("t", t), const("tshape", np.array([-1, 3, 4, 8], np.int64))])
    save(graph, os.path.join(d, "listed.onnx"))
    # A view-dependent decoder: verts = code @ w + view @ vw, vw putting the
    # view direction (x, y, z) into vertex 0's offset.
    vw = np.zeros((3, 3 * v), np.float32)
    vw[0, 0] = vw[1, 1] = vw[2, 2] = 1.0
    view = helper.make_tensor_value_info("view", TensorProto.FLOAT, ["N", 3])
    nodes = [helper.make_node("MatMul", ["code", "w"], ["a"]),
             helper.make_node("MatMul", ["view", "vw"], ["b"]),
             helper.make_node("Add", ["a", "b"], ["verts"])]
    graph = helper.make_graph(
        nodes, "view", [code, view],
        [helper.make_tensor_value_info("verts", TensorProto.FLOAT, ["N", 3 * v])],
        [const("w", w), const("vw", vw)])
    save(graph, os.path.join(d, "view.onnx"))
    # The offsets decoder with a batch of 4 fixed in the file.
    graph = helper.make_graph(
        [helper.make_node("MatMul", ["code", "w"], ["verts"])], "fixed4",
        [helper.make_tensor_value_info("code", TensorProto.FLOAT, [4, c])],
        [helper.make_tensor_value_info("verts", TensorProto.FLOAT, [4, 3 * v])],
        [const("w", w)])
    save(graph, os.path.join(d, "fixed4.onnx"))
    # The offsets decoder with its weights in an external data file.
    m = onnx.load(os.path.join(d, "offsets.onnx"))
    onnx.save(m, os.path.join(d, "external.onnx"), save_as_external_data=True,
              all_tensors_to_one_file=True, location="external.onnx.data", size_threshold=0)
    # An operator OpenCV 4.6 has no layer for, in front of the same MatMul.
    nodes = [helper.make_node("MatMul", ["code", "w"], ["mm"]),
             helper.make_node("Hardmax", ["mm"], ["verts"], axis=1)]
    graph = helper.make_graph(
        nodes, "unsupported", [code],
        [helper.make_tensor_value_info("verts", TensorProto.FLOAT, ["N", 3 * v])],
        [const("w", w)])
    save(graph, os.path.join(d, "unsupported.onnx"))


def offsets_model(d):
    dpos = np.load(os.path.join(d, "dpos.npy")).astype(np.float32)
    graph = helper.make_graph(
        [helper.make_node("MatMul", ["code", "dpos"], ["verts"])], "offsets",
        [helper.make_tensor_value_info("code", TensorProto.FLOAT, ["N", dpos.shape[0]])],
        [helper.make_tensor_value_info("verts", TensorProto.FLOAT, ["N", dpos.shape[1]])],
        [const("dpos", dpos)])
    save(graph, os.path.join(d, "offsets.onnx"))


def dam(d, v):
    """DAM-sized (Lombardi et al. 2018) decoder with seeded random weights, for
    timing only: code (N, 256) -> MLP 256-256-64-3V vertex offsets, and a
    texture decoder FC -> (256, 4, 4) -> six 2x transposed convolutions ->
    (N, 3, 256, 256) in [0, 1] (a sigmoid)."""
    rng = np.random.default_rng(3)
    inits, nodes = [], []

    def fc(x, n_in, n_out, name, act=True, scale=1.0):
        # (out, in) with transB = 1, as torch.onnx exports nn.Linear.
        inits.append(const(name + "_w", (rng.standard_normal((n_out, n_in)) * scale /
                                         np.sqrt(n_in)).astype(np.float32)))
        inits.append(const(name + "_b", np.zeros(n_out, np.float32)))
        nodes.append(helper.make_node("Gemm", [x, name + "_w", name + "_b"], [name + "_y"],
                                      transB=1))
        if not act:
            return name + "_y"
        nodes.append(helper.make_node("LeakyRelu", [name + "_y"], [name + "_a"], alpha=0.2))
        return name + "_a"

    g = fc("code", 256, 256, "g1")
    g = fc(g, 256, 64, "g2")
    out = fc(g, 64, 3 * v, "g3", act=False, scale=1e-3)
    nodes.append(helper.make_node("Identity", [out], ["offsets"]))
    t = fc("code", 256, 256 * 16, "t0")
    inits.append(const("t_shape", np.array([-1, 256, 4, 4], np.int64)))
    nodes.append(helper.make_node("Reshape", [t, "t_shape"], ["t_r"]))
    x, c = "t_r", 256
    for i, c_out in enumerate([128, 64, 32, 16, 8, 3]):
        name = "up%d" % i
        inits.append(const(name + "_w", (rng.standard_normal((c, c_out, 4, 4)) /
                                         np.sqrt(c * 4)).astype(np.float32)))
        inits.append(const(name + "_b", np.zeros(c_out, np.float32)))
        nodes.append(helper.make_node("ConvTranspose", [x, name + "_w", name + "_b"],
                                      [name + "_y"], kernel_shape=[4, 4], strides=[2, 2],
                                      pads=[1, 1, 1, 1]))
        x = name + "_y"
        if c_out != 3:
            nodes.append(helper.make_node("LeakyRelu", [x], [name + "_a"], alpha=0.2))
            x = name + "_a"
        c = c_out
    nodes.append(helper.make_node("Sigmoid", [x], ["texture"]))
    graph = helper.make_graph(
        nodes, "dam_sized",
        [helper.make_tensor_value_info("code", TensorProto.FLOAT, ["N", 256])],
        [helper.make_tensor_value_info("offsets", TensorProto.FLOAT, ["N", 3 * v]),
         helper.make_tensor_value_info("texture", TensorProto.FLOAT, ["N", 3, 256, 256])],
        inits)
    save(graph, os.path.join(d, "dam.onnx"))


if __name__ == "__main__":
    if sys.argv[1] == "linear":
        linear(sys.argv[2])
    elif sys.argv[1] == "offsets":
        offsets_model(sys.argv[2])
    elif sys.argv[1] == "dam":
        dam(sys.argv[2], int(sys.argv[3]))
    elif sys.argv[1] == "toy":
        toy(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    else:
        sys.exit("usage: write_onnx_decoders.py linear DIR | toy DIR V C | offsets DIR | dam DIR V")
