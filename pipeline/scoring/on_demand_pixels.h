// Module-private (pipeline/*.cpp only): the scoring path's pixel source. A
// frame is bound without tracing; the detector's requests trace what they
// touch, each pixel once per frame, into an image whose other pixels are
// stale: whole 4x4 blocks (Renderer::RenderBlocks) where a request reads
// several pixels of a block, single pixels (Renderer::RenderPixels) where
// it reads a few. Both kernels give the full render's pixel, bit for bit, so
// every pixel the detector reads is the full render's (issue 14).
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
  // A request's block with at least this many untraced pixels in it is
  // traced whole; its other untraced pixels are traced one by one. A block is
  // one coherent 16-ray packet per sample, a single pixel 1/16 of an
  // incoherent one. Requests of single pixels (tree samples) rarely put
  // more than 2 in one block, so 3 to 17 all trace the demo's scoring frames
  // alike (score_benchmark: 103.5, 108.5, 106.5 frames/s at 3, 10, 17).
  static constexpr int kWholeBlockPixels = 6;

  explicit OnDemandPixels(Renderer& renderer);

  // Refits the renderer to `frame` and forgets the previous frame's pixels.
  // `frame` must outlive the requests of this frame.
  void Begin(const Frame& frame);

  const Image& image() const override { return image_; }
  void Need(const PixelRect* rects, size_t count) override;

  const Renderer& renderer() const { return renderer_; }
  // Pixels traced since Begin (in blocks and one by one), and the image's.
  size_t pixels_traced() const { return traced_; }
  size_t pixels_total() const { return pixel_stamp_.size(); }

 private:
  Renderer& renderer_;
  Image image_;
  std::vector<uint32_t> block_stamp_;  // per block: the frame it was traced whole for
  std::vector<uint32_t> pixel_stamp_;  // per pixel: the frame it was traced (or queued) for
  // Per block, within one request: the request number and its queued pixels.
  std::vector<uint32_t> count_stamp_;
  std::vector<uint16_t> count_;
  uint32_t frame_ = 0, request_ = 0;
  size_t traced_ = 0;
  std::vector<uint32_t> missing_blocks_, queued_, missing_pixels_;
};

}  // namespace ae
