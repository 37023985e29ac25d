"""The avatar_eval Python module against the CLI (issue 15): the same
results.json bytes and metrics bit for bit, arrays in and out, errors as
avatar_eval.Error with the CLI's one-line message.

Run by ctest (tests/python/CMakeLists.txt) with PYTHONPATH=<build>/python,
AE_CLI and AE_ASSET_DIR set.
"""
import json
import os
import subprocess
import tempfile
import time

import numpy as np
import pytest

import avatar_eval

CLI = os.environ["AE_CLI"]
DEMO = os.path.join(os.environ["AE_ASSET_DIR"], "demo")
GT = os.path.join(DEMO, "gt", "kenji_descriptive.npy")
PRED = os.path.join(DEMO, "predictions", "delay_80ms", "kenji_descriptive.npy")


def cli(*args):
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def image_scorer():
    return avatar_eval.Scorer(avatar="kenji", detector="image")


@pytest.mark.slow
def test_score_gives_the_cli_results_json_and_metrics_bit_for_bit(image_scorer, tmp_path):
    cli("score", "--avatar", "kenji", "--gt", GT, "--pred", PRED, "--frames", "600:630",
        "--bootstrap", "200", "--no-cache", "--out", str(tmp_path / "cli"))
    with open(tmp_path / "cli" / "results.json") as f:
        text = f.read()
    # File paths: the very bytes the CLI wrote.
    r = image_scorer.score(GT, PRED, frames="600:630", bootstrap=200)
    assert r["results_json"] == text
    # Arrays: every pooled metric equal, bit for bit.
    a = image_scorer.score(np.load(GT), np.load(PRED), frames="600:630", bootstrap=200)
    expected = json.loads(text)["pooled"]["metrics"]
    assert set(a["metrics"]) == set(expected)
    for name, m in expected.items():
        got = a["metrics"][name]
        if m["value"] is None:
            assert np.isnan(got["value"]), name
        else:
            assert got["value"] == m["value"], name
        if "ci95" in m and m["ci95"] is not None:
            assert got["ci95"] == tuple(m["ci95"]), name
    assert a["frames"] == 30


def test_gt_against_itself_is_exact(image_scorer):
    gt = np.load(GT)
    r = image_scorer.score(gt, gt, frames="600:620", bootstrap=0)
    assert r["metrics"]["all.mse_px2"]["value"] == 0.0
    assert r["metrics"]["lip_closure.f1"]["value"] == 1.0


def test_landmarks_are_the_cli_landmarks(image_scorer, tmp_path):
    cli("landmarks", "--avatar", "kenji", "--coeffs", GT, "--frames", "600:605",
        "--out", str(tmp_path / "lmk"))
    expected = np.load(tmp_path / "lmk.npy")
    got = image_scorer.landmarks(np.load(GT), frames="600:605")
    assert got.shape == expected.shape == (5, 100, 2)
    assert got.dtype == np.float32
    assert np.array_equal(got, expected)


def test_files_numpy_wrote_and_other_array_layouts_score_alike(tmp_path):
    """float64 .npy files written by numpy.save, float64 and Fortran-ordered
    arrays: the same float32 frames, so the same metrics bit for bit."""
    s = avatar_eval.Scorer(avatar="kenji", detector="oracle")
    gt, pred = np.load(GT), np.load(PRED)
    np.save(tmp_path / "gt64.npy", gt.astype(np.float64))
    np.save(tmp_path / "pred64.npy", pred.astype(np.float64))
    ref = s.score(gt, pred, frames="600:640", bootstrap=0)["metrics"]
    for g, p in [(str(tmp_path / "gt64.npy"), str(tmp_path / "pred64.npy")),
                 (gt.astype(np.float64), pred.astype(np.float64)),
                 (np.asfortranarray(gt), np.asfortranarray(pred))]:
        got = s.score(g, p, frames="600:640", bootstrap=0)["metrics"]
        for name, m in ref.items():
            assert got[name]["value"] == m["value"] or (
                np.isnan(got[name]["value"]) and np.isnan(m["value"])), name
    assert ref["mouth.mse_px2"]["value"] > 0


def test_render_is_uint8_frames():
    s = avatar_eval.Scorer(avatar="kenji", detector="oracle")
    gt = np.load(GT)
    im = s.render(gt, frames="600:602")
    assert im.shape == (2, 640, 960, 3) and im.dtype == np.uint8
    assert np.array_equal(im, s.render(gt[600:602]))  # a range or the same rows
    assert im.max() > 100 and im[:, 0, 0].max() < 40  # a lit face on a dark background


def test_bad_input_raises_the_cli_message():
    s = avatar_eval.Scorer(avatar="kenji", detector="oracle")
    gt = np.load(GT)
    with pytest.raises(avatar_eval.Error, match=r"^gt: shape \(3074, 10\): 10 columns, but avatar .* has 52"):
        s.score(gt[:, :10], gt)
    bad = gt.copy()
    bad[7, 3] = np.nan
    with pytest.raises(avatar_eval.Error, match=r"^pred: frame 7, column 3 \(.*\): value nan is not finite"):
        s.score(gt, bad)
    with pytest.raises(avatar_eval.Error, match=r"no-such\.npy"):
        s.score(gt, "no-such.npy")
    with pytest.raises(avatar_eval.Error, match=r"--detector"):
        avatar_eval.Scorer(avatar="kenji", detector="magic")


@pytest.mark.slow
def test_twenty_sequences_in_one_process_match_twenty_cli_calls(tmp_path):
    """Prints both times (the issue-15 comparison); asserts equal metrics."""
    seqs = [(s, w) for s in ("kenji_descriptive", "kenji_conversation")
            for w in range(600, 1100, 50)]
    assert len(seqs) == 20
    t0 = time.monotonic()
    cli_results = []
    for k, (s, w) in enumerate(seqs):
        out = tmp_path / f"cli{k}"
        cli("score", "--avatar", "kenji", "--detector", "oracle", "--gt",
            os.path.join(DEMO, "gt", s + ".npy"), "--pred",
            os.path.join(DEMO, "predictions", "noise_0.05", s + ".npy"),
            "--frames", f"{w}:{w + 20}", "--bootstrap", "0", "--no-cache", "--out", str(out))
        with open(out / "results.json") as f:
            cli_results.append(f.read())
    t_cli = time.monotonic() - t0
    t0 = time.monotonic()
    scorer = avatar_eval.Scorer(avatar="kenji", detector="oracle")
    py_results = [
        scorer.score(os.path.join(DEMO, "gt", s + ".npy"),
                     os.path.join(DEMO, "predictions", "noise_0.05", s + ".npy"),
                     frames=f"{w}:{w + 20}", bootstrap=0)["results_json"]
        for s, w in seqs
    ]
    t_py = time.monotonic() - t0
    print(f"\n20 sequences x 20 frames (oracle): 20 CLI calls {t_cli:.2f} s, "
          f"one Scorer {t_py:.2f} s")
    assert py_results == cli_results
