#include "landmarks/overlay.h"

#include <algorithm>
#include <cmath>

namespace ae {

void RegionColor(const std::string& region, float rgb[3]) {
  float c[3] = {1, 1, 1};
  if (region == "jaw") c[0] = 1, c[1] = 0.8f, c[2] = 0;
  if (region == "eyebrows") c[0] = 1, c[1] = 0.25f, c[2] = 0;
  if (region == "eyes") c[0] = 0, c[1] = 0.9f, c[2] = 1;
  if (region == "nose") c[0] = 1, c[1] = 0, c[2] = 1;
  if (region == "mouth") c[0] = 0, c[1] = 1, c[2] = 0;
  std::copy(c, c + 3, rgb);
}

void DrawLandmarks(const LandmarkScheme& scheme, const float* xy, const uint8_t* visibility,
                   float radius, Image* image) {
  for (int i = 0; i < scheme.size(); ++i) {
    const float px = xy[2 * i], py = xy[2 * i + 1];
    if (!std::isfinite(px) || !std::isfinite(py)) continue;
    float c[3];
    RegionColor(scheme.landmark_regions[i], c);
    const bool ring = visibility && !visibility[i];
    const int x0 = std::max(0, static_cast<int>(std::floor(px - radius)));
    const int x1 = std::min(image->width - 1, static_cast<int>(std::ceil(px + radius)));
    const int y0 = std::max(0, static_cast<int>(std::floor(py - radius)));
    const int y1 = std::min(image->height - 1, static_cast<int>(std::ceil(py + radius)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const float d = std::hypot(x + 0.5f - px, y + 0.5f - py);
        if (d > radius || (ring && d < radius - 1.0f)) continue;
        float* p = &image->rgb[(static_cast<size_t>(y) * image->width + x) * 3];
        std::copy(c, c + 3, p);
      }
  }
}

}  // namespace ae
