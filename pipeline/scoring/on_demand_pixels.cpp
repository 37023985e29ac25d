#include "pipeline/scoring/on_demand_pixels.h"

#include <algorithm>

namespace ae {

OnDemandPixels::OnDemandPixels(Renderer& renderer)
    : renderer_(renderer),
      block_stamp_(static_cast<size_t>(renderer.BlocksX()) * renderer.BlocksY(), 0),
      pixel_stamp_(static_cast<size_t>(renderer.options().width) * renderer.options().height, 0),
      count_stamp_(block_stamp_.size(), 0),
      count_(block_stamp_.size(), 0) {}

void OnDemandPixels::Begin(const Frame& frame) {
  renderer_.BeginBlocks(frame, &image_);
  if (++frame_ == 0) {  // wrapped: no pixel may look traced for this frame
    std::fill(block_stamp_.begin(), block_stamp_.end(), 0);
    std::fill(pixel_stamp_.begin(), pixel_stamp_.end(), 0);
    frame_ = 1;
  }
  traced_ = 0;
}

void OnDemandPixels::Need(const PixelRect* rects, size_t count) {
  constexpr int kB = Renderer::kBlockSize;
  const int w = image_.width, h = image_.height;
  const int bw = renderer_.BlocksX(), bh = renderer_.BlocksY();
  if (++request_ == 0) {
    std::fill(count_stamp_.begin(), count_stamp_.end(), 0);
    request_ = 1;
  }
  missing_blocks_.clear();
  queued_.clear();
  missing_pixels_.clear();
  auto add_block = [&](uint32_t b) {
    if (block_stamp_[b] == frame_) return;
    block_stamp_[b] = frame_;
    missing_blocks_.push_back(b);
  };
  for (size_t i = 0; i < count; ++i) {
    const PixelRect& r = rects[i];
    const int x0 = std::max(0, r.x0), y0 = std::max(0, r.y0);
    const int x1 = std::min(w, r.x1), y1 = std::min(h, r.y1);
    if (x1 <= x0 || y1 <= y0) continue;
    if ((x1 - x0) * (y1 - y0) >= kB * kB) {  // a patch: its blocks whole
      const int bx1 = std::min(bw, (x1 + kB - 1) / kB), by1 = std::min(bh, (y1 + kB - 1) / kB);
      for (int by = y0 / kB; by < by1; ++by)
        for (int bx = x0 / kB; bx < bx1; ++bx)
          add_block(static_cast<uint32_t>(by) * static_cast<uint32_t>(bw) + bx);
      continue;
    }
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const uint32_t b = static_cast<uint32_t>(y / kB) * static_cast<uint32_t>(bw) + x / kB;
        const uint32_t p = static_cast<uint32_t>(y) * static_cast<uint32_t>(w) + x;
        if (block_stamp_[b] == frame_ || pixel_stamp_[p] == frame_) continue;
        pixel_stamp_[p] = frame_;
        if (count_stamp_[b] != request_) count_stamp_[b] = request_, count_[b] = 0;
        ++count_[b];
        queued_.push_back(p);
      }
  }
  for (uint32_t p : queued_) {
    const uint32_t x = p % static_cast<uint32_t>(w), y = p / static_cast<uint32_t>(w);
    const uint32_t b = (y / kB) * static_cast<uint32_t>(bw) + x / kB;
    if (count_[b] >= kWholeBlockPixels)
      add_block(b);
    else if (block_stamp_[b] != frame_)
      missing_pixels_.push_back(p);
  }
  if (!missing_blocks_.empty()) {
    renderer_.RenderBlocks(missing_blocks_.data(), missing_blocks_.size());
    for (uint32_t b : missing_blocks_) {
      const int bx = static_cast<int>(b % static_cast<uint32_t>(bw)) * kB;
      const int by = static_cast<int>(b / static_cast<uint32_t>(bw)) * kB;
      traced_ += static_cast<size_t>(std::min(kB, w - bx)) * std::min(kB, h - by);
    }
  }
  if (!missing_pixels_.empty()) {
    renderer_.RenderPixels(missing_pixels_.data(), missing_pixels_.size());
    traced_ += missing_pixels_.size();
  }
}

}  // namespace ae
