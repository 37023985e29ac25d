#include "landmarks/overlay.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace ae {

namespace {

// The paper's regions: fixed colours (linear RGB), as they have always been.
bool PaperColor(const std::string& region, float c[3]) {
  const struct {
    const char* name;
    float rgb[3];
  } kFixed[] = {{"jaw", {1, 0.8f, 0}},
                {"eyebrows", {1, 0.25f, 0}},
                {"eyes", {0, 0.9f, 1}},
                {"nose", {1, 0, 1}},
                {"mouth", {0, 1, 0}}};
  for (const auto& f : kFixed)
    if (region == f.name) {
      std::copy(f.rgb, f.rgb + 3, c);
      return true;
    }
  return false;
}

// Other regions, by their place among the scheme's other regions (report
// order): colours apart from each other and from the five above.
constexpr float kPalette[][3] = {
    {0.05f, 0.25f, 1}, {1, 0.02f, 0.15f}, {0.5f, 0.15f, 1},  {0.55f, 1, 0.55f},
    {1, 1, 1},         {0, 0.45f, 0.35f}, {1, 0.45f, 0.45f}, {0.45f, 0.25f, 0.05f}};
constexpr int kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

}  // namespace

void RegionColor(const LandmarkScheme& scheme, const std::string& region, float rgb[3]) {
  if (PaperColor(region, rgb)) return;
  int k = 0;
  float dummy[3];
  for (const std::string& r : scheme.regions) {
    if (r == region) {
      std::copy(kPalette[k % kPaletteSize], kPalette[k % kPaletteSize] + 3, rgb);
      return;
    }
    if (!PaperColor(r, dummy)) ++k;
  }
  rgb[0] = rgb[1] = rgb[2] = 1;  // not a region of the scheme
}

void DrawLandmarks(const LandmarkScheme& scheme, const float* xy, const uint8_t* visibility,
                   float radius, Image* image) {
  std::vector<std::array<float, 3>> colors(scheme.regions.size());
  for (size_t r = 0; r < scheme.regions.size(); ++r)
    RegionColor(scheme, scheme.regions[r], colors[r].data());
  for (int i = 0; i < scheme.size(); ++i) {
    const float px = xy[2 * i], py = xy[2 * i + 1];
    if (!std::isfinite(px) || !std::isfinite(py)) continue;
    float c[3] = {1, 1, 1};
    const auto it =
        std::find(scheme.regions.begin(), scheme.regions.end(), scheme.landmark_regions[i]);
    if (it != scheme.regions.end()) std::copy_n(colors[it - scheme.regions.begin()].data(), 3, c);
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
