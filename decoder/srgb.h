// The sRGB transfer function (IEC 61966-2-1), decoding: an sRGB-encoded
// value in [0, 1] to linear.
#pragma once

#include <cmath>

namespace ae {

inline float SrgbToLinear(float s) {
  return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}

}  // namespace ae
