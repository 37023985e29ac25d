// Random plausible ARKit-52 expressions, for tests and detector training.
//
// Each sample combines a few facial actions the way faces combine them: a
// speech viseme (bilabial closure, open vowel, rounded, spread, labiodental,
// dental), smiles with cheek and eye squint, blinks, brow raises or frowns,
// and conjugate gaze. Most coefficients are 0; all are in [0, 1].
// Deterministic for a seed on every platform: std::mt19937_64 with an
// explicit 53-bit integer -> double mapping (no std::*_distribution).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace ae {

class ExpressionSampler {
 public:
  explicit ExpressionSampler(uint64_t seed) : rng_(seed) {}

  // 52 weights in assets/arkit.h order.
  std::vector<float> Next();

  // Uniform in [0, 1): the top 53 bits of one 64-bit draw.
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0 (rejection-free for the small n used here).
  int Index(int n) { return static_cast<int>(Uniform() * n); }
  // Standard normal from two Uniform() draws (Box-Muller, cosine branch only:
  // sqrt(-2 log(1 - u1)) cos(2 pi u2)). std::log, std::cos and std::sqrt are
  // correctly rounded or within 1 ulp on glibc, so the values agree across
  // machines of the project's kind; no std::*_distribution (implementation-
  // defined) is used.
  double Normal();

 private:
  std::mt19937_64 rng_;
};

}  // namespace ae
