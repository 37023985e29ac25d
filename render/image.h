// A rendered image with its arbitrary output variables (AOVs).
//
// Pixel (x, y) covers [x, x+1) x [y, y+1) in image coordinates, origin at the
// top-left corner, y down; its centre is (x + 0.5, y + 0.5). All arrays are
// row-major, top row first.
#pragma once

#include <cstdint>
#include <vector>

namespace ae {

constexpr uint32_t kNoHit = 0xFFFFFFFFu;

struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // 3 per pixel, linear, the mean over the pixel's samples

  // AOVs, from the pixel's first sample (the one nearest the pixel centre), so
  // they are consistent with each other. Empty when not requested.
  // Camera-space distance along the view axis, metres; +inf = background.
  std::vector<float> depth;
  // 3 per pixel, world-space unit shading normal facing the camera; 0 = background.
  std::vector<float> normal;
  // glTF node index (Avatar::triangle_object); kNoHit = background.
  std::vector<uint32_t> object_id;
  // Triangle index in the merged mesh; kNoHit = background.
  std::vector<uint32_t> prim_id;
  // 2 per pixel: Embree (u, v) on prim_id, hit = (1-u-v) v0 + u v1 + v v2; 0 = background.
  std::vector<float> barycentric;

  size_t pixel_count() const { return static_cast<size_t>(width) * height; }
};

}  // namespace ae
