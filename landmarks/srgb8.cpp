#include "landmarks/srgb8.h"

#include <cmath>
#include <cstring>

#include "render/image_io.h"

namespace ae {
namespace {

// Smallest float in [0, 1] whose encoding is >= c (LinearToSrgb8 is monotone),
// by bisection on the ordered bit patterns of non-negative floats.
float Threshold(int c) {
  auto bits_to_float = [](uint32_t b) {
    float f;
    std::memcpy(&f, &b, 4);
    return f;
  };
  uint32_t lo = 0, hi = 0x3F800000u;  // 0.0f .. 1.0f
  while (lo < hi) {
    const uint32_t mid = lo + (hi - lo) / 2;
    if (LinearToSrgb8(bits_to_float(mid)) >= c)
      hi = mid;
    else
      lo = mid + 1;
  }
  return bits_to_float(lo);
}

}  // namespace

Srgb8Encoder::Srgb8Encoder() {
  threshold_[0] = 0.0f;
  for (int c = 1; c < 256; ++c) threshold_[c] = Threshold(c);
  for (int b = 0; b <= kBuckets; ++b) {
    // A lower bound for every v with (int)(v * kBuckets) == b, whatever the
    // rounding of that product: the code of the previous bucket's start.
    const float v = static_cast<float>(b > 0 ? b - 1 : 0) / kBuckets;
    int c = 0;
    while (c < 255 && v >= threshold_[c + 1]) ++c;
    lut_[b] = static_cast<uint8_t>(c);
  }
}

const Srgb8Encoder& Srgb8Encoder::Get() {
  static const Srgb8Encoder encoder;
  return encoder;
}

}  // namespace ae
