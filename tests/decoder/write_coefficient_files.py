#!/usr/bin/python3
"""Writes coefficient files the way other tools write them, for the tests:
NumPy (np.save, np.savez, np.savez_compressed), the Live Link Face CSV layout
(its header and 8-decimal numbers) and the audio-to-face JSON export.

usage: write_coefficient_files.py OUT_DIR basic|motion
"""
import json
import sys

import numpy as np

ARKIT = [
    "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft",
    "eyeSquintLeft", "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight",
    "eyeLookOutRight", "eyeLookUpRight", "eyeSquintRight", "eyeWideRight", "jawForward",
    "jawLeft", "jawRight", "jawOpen", "mouthClose", "mouthFunnel", "mouthPucker", "mouthLeft",
    "mouthRight", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft", "mouthFrownRight",
    "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
    "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft",
    "mouthPressRight", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft",
    "mouthUpperUpRight", "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft",
    "browOuterUpRight", "cheekPuff", "cheekSquintLeft", "cheekSquintRight", "noseSneerLeft",
    "noseSneerRight", "tongueOut"]

# Live Link Face's CSV header: its own order (JawRight before JawLeft,
# MouthRight before MouthLeft) and capitalisation, then the rotations.
LLF_SHAPES = [
    "EyeBlinkLeft", "EyeLookDownLeft", "EyeLookInLeft", "EyeLookOutLeft", "EyeLookUpLeft",
    "EyeSquintLeft", "EyeWideLeft", "EyeBlinkRight", "EyeLookDownRight", "EyeLookInRight",
    "EyeLookOutRight", "EyeLookUpRight", "EyeSquintRight", "EyeWideRight", "JawForward",
    "JawRight", "JawLeft", "JawOpen", "MouthClose", "MouthFunnel", "MouthPucker", "MouthRight",
    "MouthLeft", "MouthSmileLeft", "MouthSmileRight", "MouthFrownLeft", "MouthFrownRight",
    "MouthDimpleLeft", "MouthDimpleRight", "MouthStretchLeft", "MouthStretchRight",
    "MouthRollLower", "MouthRollUpper", "MouthShrugLower", "MouthShrugUpper", "MouthPressLeft",
    "MouthPressRight", "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft",
    "MouthUpperUpRight", "BrowDownLeft", "BrowDownRight", "BrowInnerUp", "BrowOuterUpLeft",
    "BrowOuterUpRight", "CheekPuff", "CheekSquintLeft", "CheekSquintRight", "NoseSneerLeft",
    "NoseSneerRight", "TongueOut"]
LLF_ROTATIONS = ["HeadYaw", "HeadPitch", "HeadRoll", "LeftEyeYaw", "LeftEyePitch",
                 "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"]


def timecode(second, frame, fraction, rate):
    s = 10 * 3600 + 20 * 60 + 30 + second + frame // rate  # starts at 10:20:30
    return "%02d:%02d:%02d:%02d.%03d" % (s // 3600, s // 60 % 60, s % 60, frame % rate,
                                         round(fraction * 1000))


def write_llf(path, weights, rate, first_frame=0, rows_per_frame=1, rotations=None,
              rows=None):
    """weights: (T, 52) in ARKIT order; one CSV row per frame."""
    index = {n.lower(): i for i, n in enumerate(ARKIT)}
    lines = ["Timecode,BlendShapeCount," + ",".join(LLF_SHAPES + LLF_ROTATIONS)]
    for t in range(weights.shape[0]):
        f = first_frame + t // rows_per_frame
        frac = (t % rows_per_frame) / rows_per_frame
        tc = timecode(0, f, frac, rate)
        vals = ["%.8f" % weights[t, index[n.lower()]] for n in LLF_SHAPES]
        rot = rotations[t] if rotations is not None else [0.0] * 9
        vals += ["%.8f" % r for r in rot]
        lines.append(tc + ",61," + ",".join(vals))
    if rows is not None:
        lines = rows(lines)
    with open(path, "w", newline="") as f:
        f.write("\r\n".join(lines) + "\r\n")


def write_a2f(path, weights, names, fps):
    doc = {"exportFps": fps, "trackPath": "/World/audio/take1.wav", "numPoses": len(names),
           "numFrames": int(weights.shape[0]), "facsNames": names,
           "weightMat": [[float(v) for v in row] for row in weights]}
    with open(path, "w") as f:
        json.dump(doc, f, indent=2)


def basic(out):
    names = ["jawOpen", "eyeBlink_L", "mouthSmile_R", "browInnerUp"]
    w = (np.arange(20, dtype=np.float64).reshape(5, 4) / 16.0).astype(np.float32)
    np.save(out + "/ref.npy", w)
    np.savez(out + "/savez.npz", weights=w, names=np.array(names))
    np.savez_compressed(out + "/compressed.npz", w=w.astype(np.float64),
                        n=np.array([s.encode() for s in names]))
    np.savez(out + "/fps.npz", weights=w, names=np.array(names), fps=np.float64(60.0))
    np.savez(out + "/positional.npz", weights=w)
    np.savez(out + "/intnames.npz", weights=w, names=np.arange(4))
    write_a2f(out + "/a2f.json", w, names, 30.0)

    rng = np.random.default_rng(7)
    motion = rng.random((90, 52)).astype(np.float32)
    np.save(out + "/llf_ref.npy", motion)
    # 90 rows at 60 fps starting at frame 50 of a second: wraps once.
    write_llf(out + "/llf60.csv", motion, 60, first_frame=50)
    # A 30 fps timecode with two rows per timecode frame (sub-frame .500): 60 fps rows.
    write_llf(out + "/llf30x2.csv", motion, 30, first_frame=20, rows_per_frame=2)
    write_llf(out + "/short.csv", motion[:10], 60, first_frame=0)

    def edit(row, col, value):
        def f(lines):
            cells = lines[row].split(",")
            cells[col] = value
            lines[row] = ",".join(cells)
            return lines
        return f
    write_llf(out + "/nan.csv", motion, 60, 50, rows=edit(5, 19, "nan"))
    write_llf(out + "/text.csv", motion, 60, 50, rows=edit(7, 21, "0.5x"))
    write_llf(out + "/inf.csv", motion, 60, 50, rows=edit(8, 3, "inf"))

    def ragged(lines):
        lines[4] = ",".join(lines[4].split(",")[:-2])
        return lines
    write_llf(out + "/ragged.csv", motion, 60, 50, rows=ragged)

    def swap(lines):
        a, b = lines[6].split(",", 1), lines[7].split(",", 1)
        lines[6], lines[7] = b[0] + "," + a[1], a[0] + "," + b[1]
        return lines
    write_llf(out + "/nonmonotonic.csv", motion, 60, 50, rows=swap)

    def gap(lines):
        del lines[30:33]
        return lines
    write_llf(out + "/gap.csv", motion, 60, 50, rows=gap)

    def duplicate(lines):
        lines[0] = lines[0].replace("JawOpen", "EyeBlink_L")
        return lines
    write_llf(out + "/duplicate.csv", motion, 60, 50, rows=duplicate)


def motion(out):
    """One piecewise-linear motion with knots every 50 ms (on both the 60 Hz
    and the 100 Hz grid), so linear resampling between them is exact up to
    float rounding; constant over its last 100 ms. GT: another such motion."""
    rng = np.random.default_rng(11)
    seconds = 2.0
    knots_t = np.arange(0, seconds + 1e-9, 0.05)
    active = [ARKIT.index(n) for n in ["jawOpen", "mouthClose", "mouthSmileLeft",
                                       "mouthSmileRight", "eyeBlinkLeft", "eyeBlinkRight",
                                       "browInnerUp", "mouthPucker", "mouthFunnel"]]

    def curve(seed_rng):
        k = np.zeros((len(knots_t), 52))
        k[:, active] = seed_rng.random((len(knots_t), len(active))) * 0.7
        k[-3:] = k[-3]  # constant from 1.90 s on
        return k

    def sample(k, fps):
        t = np.arange(int(round(seconds * fps))) / fps
        return np.stack([np.interp(t, knots_t, k[:, c]) for c in range(52)], axis=1)

    gt_k, pred_k = curve(rng), curve(rng)
    np.save(out + "/gt.npy", sample(gt_k, 100).astype(np.float32))
    pred100 = sample(pred_k, 100)
    np.save(out + "/pred.npy", pred100.astype(np.float32))
    # Values as float32 first, so .npz and .json carry exactly the .npy's numbers.
    p32 = pred100.astype(np.float32)
    np.savez(out + "/pred.npz", weights=p32, names=np.array(ARKIT))
    write_a2f(out + "/pred.json", p32, ARKIT, 100.0)
    pred60 = sample(pred_k, 60)
    rot = rng.random((pred60.shape[0], 9)) * 0.2 - 0.1
    write_llf(out + "/pred60.csv", pred60, 60, first_frame=0, rotations=rot)
    # The same 60 fps motion as .npy (positional): what --pred-fps 60 resamples.
    np.save(out + "/pred60.npy", pred60.astype(np.float32))
    # eyeBlinkLeft -> eyeBlink_L etc.: the names a third-party rig uses.
    lr = [n[:-4] + "_L" if n.endswith("Left") else n[:-5] + "_R" if n.endswith("Right") else n
          for n in ARKIT]
    write_a2f(out + "/pred_lr.json", p32, lr, 100.0)


if __name__ == "__main__":
    {"basic": basic, "motion": motion}[sys.argv[2]](sys.argv[1])
