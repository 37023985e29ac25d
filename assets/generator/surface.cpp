#include "assets/generator/surface.h"

#include <cmath>

namespace ae::assets {
namespace {

// Smaller changes are invisible at 960x640 (1 px is about 0.4 mm on the face)
// and would make every Gaussian-masked shape dense.
constexpr double kMinMove = 2e-5;          // metres
constexpr double kMinNormalChange = 2e-3;  // unit-normal difference

}  // namespace

const char* MaterialName(int material) {
  static const char* const kNames[kMaterialCount] = {"skin",  "lips",  "sclera", "iris",
                                                     "pupil", "teeth", "tongue", "mouth_cavity"};
  return kNames[material];
}

std::vector<glm::dvec3> ComputeNormals(const Surface& s, const std::vector<glm::dvec3>& positions) {
  std::vector<glm::dvec3> acc(positions.size(), glm::dvec3(0.0));
  for (size_t t = 0; t < s.triangle_count(); ++t) {
    const uint32_t a = s.indices[3 * t], b = s.indices[3 * t + 1], c = s.indices[3 * t + 2];
    const glm::dvec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
    acc[s.weld[a]] += n;
    acc[s.weld[b]] += n;
    acc[s.weld[c]] += n;
  }
  std::vector<glm::dvec3> out(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const glm::dvec3 n = acc[s.weld[i]];
    const double len = glm::length(n);
    out[i] = len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
  }
  return out;
}

void FinishSurface(Surface* s, int coefficient_count,
                   const std::function<std::vector<glm::dvec3>(int)>& posed) {
  s->normals = ComputeNormals(*s, s->positions);
  s->targets.assign(coefficient_count, SparseTarget{});
  for (int c = 0; c < coefficient_count; ++c) {
    const std::vector<glm::dvec3> p = posed(c);
    bool moved = false;
    for (size_t i = 0; i < p.size() && !moved; ++i) moved = p[i] != s->positions[i];
    if (!moved) continue;
    const std::vector<glm::dvec3> n = ComputeNormals(*s, p);
    SparseTarget& t = s->targets[c];
    for (size_t i = 0; i < p.size(); ++i) {
      const glm::dvec3 dp = p[i] - s->positions[i];
      const glm::dvec3 dn = n[i] - s->normals[i];
      if (glm::length(dp) > kMinMove || glm::length(dn) > kMinNormalChange) {
        t.vertices.push_back(static_cast<uint32_t>(i));
        t.d_position.push_back(glm::vec3(dp));
        t.d_normal.push_back(glm::vec3(dn));
      }
    }
  }
}

}  // namespace ae::assets
