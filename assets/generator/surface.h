// A generated surface (one connected part of the avatar) at the neutral pose,
// with its morph targets. Metres, glTF frame. Triangles are counter-clockwise
// seen from outside.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ae::assets {

// Materials in output order; their glTF names are MaterialName(m).
enum Material : int {
  kSkin = 0,
  kLips,
  kSclera,
  kIris,
  kPupil,
  kTeeth,
  kTongue,
  kMouthCavity,
  kMaterialCount
};
const char* MaterialName(int material);

struct SparseTarget {
  std::vector<uint32_t> vertices;  // ascending
  std::vector<glm::vec3> d_position;
  std::vector<glm::vec3> d_normal;
};

struct Surface {
  std::string name;
  std::vector<glm::dvec3> positions;
  std::vector<glm::dvec2> uvs;
  // Vertices with the same weld id share one smooth normal (texture seams,
  // poles). Vertices that must stay apart (the two sides of the lip seam and
  // the eyelid slits) have different ids.
  std::vector<uint32_t> weld;
  std::vector<uint32_t> indices;
  std::vector<int> triangle_material;

  std::vector<glm::dvec3> normals;    // filled by Finish
  std::vector<SparseTarget> targets;  // one per ARKit coefficient, filled by Finish

  uint32_t AddVertex(const glm::dvec3& p, const glm::dvec2& uv) {
    positions.push_back(p);
    uvs.push_back(uv);
    weld.push_back(static_cast<uint32_t>(weld.size()));
    return static_cast<uint32_t>(positions.size() - 1);
  }
  void AddTriangle(uint32_t a, uint32_t b, uint32_t c, int material) {
    indices.insert(indices.end(), {a, b, c});
    triangle_material.push_back(material);
  }
  size_t triangle_count() const { return indices.size() / 3; }
};

// Smooth area-weighted vertex normals, merged over weld groups.
std::vector<glm::dvec3> ComputeNormals(const Surface& s, const std::vector<glm::dvec3>& positions);

// Computes normals and the sparse targets: `posed(c)` returns all vertex
// positions at coefficient c's full shape. A vertex enters target c when its
// position moves by more than 0.02 mm or its normal by more than 0.002.
void FinishSurface(Surface* s, int coefficient_count,
                   const std::function<std::vector<glm::dvec3>(int)>& posed);

}  // namespace ae::assets
