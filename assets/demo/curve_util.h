// Small shared helpers for the demo curves (100 Hz frames).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace ae::demo {

// 0 below 0, 1 above 1, 3x^2 - 2x^3 in between.
inline double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// The time frame f stands for, in ms: the centre of its 10 ms interval.
inline double FrameCentreMs(int f) { return f * 10.0 + 5.0; }

// The first frame whose centre is at or after `ms`.
inline int FirstFrameAtOrAfter(double ms) { return static_cast<int>(std::ceil(ms / 10.0 - 0.5)); }

// Normalised Gaussian kernel, radius ceil(3 sigma); edges clamped (the first
// and last samples repeat). sigma <= 0 returns x unchanged.
inline std::vector<float> GaussianSmooth(const std::vector<float>& x, double sigma) {
  if (sigma <= 0.0 || x.empty()) return x;
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> k(2 * r + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += k[i + r] = std::exp(-0.5 * i * i / (sigma * sigma));
  const int n = static_cast<int>(x.size());
  std::vector<float> out(x.size());
  for (int t = 0; t < n; ++t) {
    double acc = 0.0;
    for (int i = -r; i <= r; ++i) acc += k[i + r] * x[std::clamp(t + i, 0, n - 1)];
    out[t] = static_cast<float>(acc / sum);
  }
  return out;
}

}  // namespace ae::demo
