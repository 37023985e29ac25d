// Smooth vertex normals of a triangle mesh.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace ae {

// normals[v] = normalize(sum over the triangles using v of
// cross(p1 - p0, p2 - p0)), i.e. area-weighted, summed in triangle order (so
// the result is the same at any thread count). A vertex with no triangle or a
// zero sum takes fallback[v] (or (0, 0, 1) when `fallback` is empty).
// `normals` is resized to positions.size().
void AreaWeightedNormals(const std::vector<glm::vec3>& positions,
                         const std::vector<uint32_t>& indices,
                         const std::vector<glm::vec3>& fallback, std::vector<glm::vec3>* normals);

}  // namespace ae
