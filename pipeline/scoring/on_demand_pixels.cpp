#include "pipeline/scoring/on_demand_pixels.h"

#include <algorithm>

namespace ae {

OnDemandPixels::OnDemandPixels(Renderer& renderer)
    : renderer_(renderer),
      stamp_(static_cast<size_t>(renderer.BlocksX()) * renderer.BlocksY(), 0) {}

void OnDemandPixels::Begin(const Frame& frame) {
  renderer_.BeginBlocks(frame, &image_);
  if (++frame_ == 0) {  // wrapped: no block may look traced for this frame
    std::fill(stamp_.begin(), stamp_.end(), 0);
    frame_ = 1;
  }
  traced_ = 0;
}

void OnDemandPixels::Need(const PixelRect* rects, size_t count) {
  constexpr int kB = Renderer::kBlockSize;
  const int bw = renderer_.BlocksX(), bh = renderer_.BlocksY();
  missing_.clear();
  for (size_t i = 0; i < count; ++i) {
    const PixelRect& r = rects[i];
    const int x0 = std::max(0, r.x0), y0 = std::max(0, r.y0);
    const int x1 = std::min(image_.width, r.x1), y1 = std::min(image_.height, r.y1);
    if (x1 <= x0 || y1 <= y0) continue;
    const int bx1 = std::min(bw, (x1 + kB - 1) / kB), by1 = std::min(bh, (y1 + kB - 1) / kB);
    for (int by = y0 / kB; by < by1; ++by)
      for (int bx = x0 / kB; bx < bx1; ++bx) {
        const uint32_t b = static_cast<uint32_t>(by) * static_cast<uint32_t>(bw) + bx;
        if (stamp_[b] == frame_) continue;
        stamp_[b] = frame_;
        missing_.push_back(b);
      }
  }
  if (missing_.empty()) return;
  renderer_.RenderBlocks(missing_.data(), missing_.size());
  traced_ += missing_.size();
}

}  // namespace ae
