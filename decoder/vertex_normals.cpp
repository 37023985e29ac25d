#include "decoder/vertex_normals.h"

#include <cmath>

namespace ae {

void AreaWeightedNormals(const std::vector<glm::vec3>& positions,
                         const std::vector<uint32_t>& indices,
                         const std::vector<glm::vec3>& fallback, std::vector<glm::vec3>* normals) {
  normals->assign(positions.size(), glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    const uint32_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
    const glm::vec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
    (*normals)[a] += n;
    (*normals)[b] += n;
    (*normals)[c] += n;
  }
  for (size_t v = 0; v < normals->size(); ++v) {
    const float len = glm::length((*normals)[v]);
    if (len > 0.0f && std::isfinite(len))
      (*normals)[v] /= len;
    else
      (*normals)[v] = v < fallback.size() ? fallback[v] : glm::vec3(0, 0, 1);
  }
}

}  // namespace ae
