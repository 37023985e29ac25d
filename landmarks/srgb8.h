// Module-private (landmarks/*.cpp only): linear float RGB -> 8-bit sRGB,
// bit-identical to render/image_io.h LinearToSrgb8 but table-driven, so the
// detector can convert the face region of a render in well under a
// millisecond.
#pragma once

#include <cstdint>

namespace ae {

class Srgb8Encoder {
 public:
  Srgb8Encoder();
  // Equals LinearToSrgb8(v) for every float v (NaN -> 0).
  uint8_t operator()(float v) const {
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return 255;
    int c = lut_[static_cast<int>(v * kBuckets)];
    while (c < 255 && v >= threshold_[c + 1]) ++c;
    return static_cast<uint8_t>(c);
  }
  static const Srgb8Encoder& Get();

 private:
  static constexpr int kBuckets = 8192;
  uint8_t lut_[kBuckets + 1];
  float threshold_[256];  // smallest float encoding to code c
};

}  // namespace ae
