// Module-private (pipeline/*.cpp only): the scoring path's pixel source. A
// frame is bound without tracing; the detector's requests trace the 4x4
// blocks they touch, each once per frame (Renderer::RenderBlocks), into an
// image whose other pixels are stale. Every pixel the detector reads is
// therefore the full render's pixel, bit for bit (issue 14).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "decoder/frame.h"
#include "landmarks/pixel_source.h"
#include "render/image.h"
#include "render/renderer.h"

namespace ae {

class OnDemandPixels final : public PixelSource {
 public:
  explicit OnDemandPixels(Renderer& renderer);

  // Refits the renderer to `frame` and forgets the previous frame's blocks.
  // `frame` must outlive the requests of this frame.
  void Begin(const Frame& frame);

  const Image& image() const override { return image_; }
  void Need(const PixelRect* rects, size_t count) override;

  const Renderer& renderer() const { return renderer_; }
  // Blocks traced since Begin, and the image's block count.
  size_t blocks_traced() const { return traced_; }
  size_t blocks_total() const { return stamp_.size(); }

 private:
  Renderer& renderer_;
  Image image_;
  std::vector<uint32_t> stamp_;  // per block: the frame number it was traced for
  uint32_t frame_ = 0;
  size_t traced_ = 0;
  std::vector<uint32_t> missing_;
};

}  // namespace ae
