// Degradations of a ground-truth ARKit sequence: the demo "models" whose
// scores show what each metric is sensitive to. Each takes a (T, D) float32
// sequence (ae::NpyArray, C order) and returns a new one of the same shape;
// none changes its input.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "decoder/npy.h"

namespace ae::demo {

// Exact copy.
NpyArray CopySequence(const NpyArray& seq);

// Shifted `frames` later: out[t] = seq[t - frames], the first frame repeated
// for t < frames (frames >= 0).
NpyArray DelaySequence(const NpyArray& seq, int frames);

// Temporal Gaussian smoothing of every column: normalised kernel, radius
// ceil(3 sigma), edges clamped (the first/last frame repeats). A constant is
// unchanged; articulation is muted and short closures are missed.
NpyArray SmoothSequence(const NpyArray& seq, double sigma_frames);

// Adds independent N(0, sigma^2) noise to every value (Box-Muller on
// DemoRng(seed), row-major order), then clamps to [0, 1]. Same seed, same
// output.
NpyArray AddNoise(const NpyArray& seq, double sigma, uint64_t seed);

// Adds independent N(0, (sigma s_c)^2) noise to column c, s_c the column's
// standard deviation over the sequence (Box-Muller on DemoRng(seed),
// row-major order), without clamping: noise in a latent code space, whose
// dimensions have scales of their own and no range.
NpyArray AddRelativeNoise(const NpyArray& seq, double sigma, uint64_t seed);

// Every upper-face coefficient (ARKit names starting "eye" or "brow":
// eyeBlink*, eyeLook*, eyeSquint*, eyeWide*, browDown*, browInnerUp,
// browOuterUp*) held at its per-sequence mean; the rest copied. The mean,
// not the first frame, so this is mean_face restricted to the upper face: it
// differs from copy only above the nose and from mean_face only below.
// Needs the 52 ARKit columns (assets/arkit.h order).
NpyArray FreezeUpperFace(const NpyArray& seq);

// Every coefficient at its per-sequence (column) mean.
NpyArray MeanFace(const NpyArray& seq);

// The columns FreezeUpperFace holds (indices into ArkitNames()).
std::vector<int> UpperFaceColumns();

// The twelve demo models in manifest order: copy, delay_40ms, delay_80ms,
// delay_160ms, smooth_s2, smooth_s4, smooth_s8, noise_0.02, noise_0.05,
// noise_0.10, frozen_upper, mean_face. `apply(seq, sequence_index)`: the
// noise seed depends on the model and the sequence index.
struct DemoModel {
  std::string name;
  std::string description;
  std::function<NpyArray(const NpyArray&, int)> apply;
};
const std::vector<DemoModel>& DemoModels();

// The demo models in a latent code space (the neural demo avatar,
// assets/neural/README.md), in manifest order: copy, delay_40ms, delay_80ms,
// delay_160ms, smooth_s2, smooth_s4, smooth_s8 (as DemoModels at 100 Hz),
// noise_0.25, noise_0.50, noise_1.00 (AddRelativeNoise: sigma in units of
// each code dimension's standard deviation), mean_face. frozen_upper has no
// counterpart: a code has no upper-face columns.
const std::vector<DemoModel>& CodeDemoModels();

}  // namespace ae::demo
