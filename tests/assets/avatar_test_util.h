// Shared helpers for the built-in avatar tests.
#pragma once

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "decoder/avatar.h"
#include "decoder/frame.h"
#include "render/image.h"

namespace ae::test {

// assets/landmark_scheme.json, as committed.
inline nlohmann::json LandmarkSchemeFile() {
  std::ifstream f(std::string(AE_SOURCE_DIR) + "/assets/landmark_scheme.json");
  return nlohmann::json::parse(f);
}

inline std::vector<std::pair<int, int>> InnerLipPairsFromScheme() {
  const nlohmann::json scheme = LandmarkSchemeFile();
  std::vector<std::pair<int, int>> p;
  for (const auto& e : scheme["innerLipPairs"]) p.push_back({e[0], e[1]});
  return p;
}

// World position of landmark `i` on a decoded frame.
inline glm::vec3 AnchorPosition(const Avatar& a, const Frame& f, size_t i) {
  const LandmarkAnchor& l = a.landmarks[i];
  glm::vec3 p(0.0f);
  for (int k = 0; k < 3; ++k) p += l.barycentric[k] * f.positions[a.indices[3 * l.triangle + k]];
  return p;
}

// Pixels whose first-sample triangle has a material with one of `names`.
inline int CountMaterialPixels(const Avatar& a, const Image& im,
                               const std::vector<std::string>& names,
                               glm::vec2* centroid = nullptr) {
  int n = 0;
  glm::dvec2 sum(0.0);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const uint32_t t = im.prim_id[static_cast<size_t>(y) * im.width + x];
      if (t == kNoHit) continue;
      const std::string& m = a.materials[a.triangle_material[t]].name;
      for (const auto& name : names)
        if (m == name) {
          ++n;
          sum += glm::dvec2(x + 0.5, y + 0.5);
        }
    }
  if (centroid != nullptr && n > 0) *centroid = glm::vec2(sum / static_cast<double>(n));
  return n;
}

}  // namespace ae::test
