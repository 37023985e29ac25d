// Where the image detector reads its pixels. The detector states every
// pixel rectangle before it reads it; a full image has them all, while the
// scoring path traces only what the rectangles touch (4x4 blocks, or single
// pixels), on first use (pipeline/scoring/on_demand_pixels.h). Either way the
// detector reads the same values, so its landmarks are bit-identical (issue 14).
#pragma once

#include <cstddef>

#include "render/image.h"

namespace ae {

// Pixels [x0, x1) x [y0, y1) in image pixels; empty when x1 <= x0 or y1 <= y0.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

class PixelSource {
 public:
  virtual ~PixelSource() = default;
  // The image pixels are read from (linear RGB, render/image.h layout; its
  // width, height and rgb size are fixed for the source's lifetime).
  virtual const Image& image() const = 0;
  // Makes the pixels of `rects` (clipped to the image) readable in image().
  virtual void Need(const PixelRect* rects, size_t count) = 0;
};

// A source over an image that has every pixel (a full render, a PNG).
class FullImageSource final : public PixelSource {
 public:
  explicit FullImageSource(const Image& image) : image_(image) {}
  const Image& image() const override { return image_; }
  void Need(const PixelRect*, size_t) override {}

 private:
  const Image& image_;
};

}  // namespace ae
