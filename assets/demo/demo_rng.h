// The one random source of the demo data: std::mt19937_64 with explicit
// mappings (top 53 bits -> [0, 1), Box-Muller for normals), so a seed gives
// the same numbers with every standard library. std::*_distribution is
// implementation-defined and never used.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace ae::demo {

class DemoRng {
 public:
  explicit DemoRng(uint64_t seed) : rng_(seed) {}

  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0); }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal, Box-Muller; the second value of each pair is kept for
  // the next call.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log(u1) is finite
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace ae::demo
