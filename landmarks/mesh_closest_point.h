// Closest points on a triangle mesh: the exact closest point of the surface
// to a query (over every triangle, or over the triangles a filter accepts),
// and the nearest vertex. Used by the anchor fit (landmarks/anchor_fit.h).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ae {

struct SurfacePoint {
  uint32_t triangle = 0;           // index into the mesh's triangle list
  glm::vec3 barycentric{1, 0, 0};  // weights of the triangle's 3 vertices, sum 1
  glm::vec3 point{0.0f};           // the barycentric mix, mesh units
  float distance = 0;              // |query - point|, mesh units
};

class MeshClosestPoint {
 public:
  // Keeps copies of `positions` and `indices` (3 per triangle, each < the
  // vertex count; at least one triangle, else ae::Error(kInput) naming
  // `source`). k-d trees (nanoflann) over surface samples and over
  // vertices are built once.
  MeshClosestPoint(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                   const std::string& source);
  ~MeshClosestPoint();
  MeshClosestPoint(const MeshClosestPoint&) = delete;
  MeshClosestPoint& operator=(const MeshClosestPoint&) = delete;

  // The exact closest surface point: a k-d tree over surface samples (a
  // triangle's centroid, or the centroids of its m x m sub-triangles when it
  // is larger than the median) finds the nearest sample; every triangle with
  // a sample within that distance plus the sample spacing is tested, which
  // bounds the true closest point's triangle. Ties go to the lower triangle
  // index, so the result is deterministic.
  SurfacePoint Closest(const glm::vec3& q) const;
  // The closest point over the triangles `accept` returns true for (brute
  // force, O(triangles)); `found` is false (and the result unset) when it
  // accepts none.
  SurfacePoint Closest(const glm::vec3& q, const std::function<bool(uint32_t)>& accept,
                       bool* found) const;
  // Index of the nearest vertex (ties: the lower index) and its distance.
  uint32_t NearestVertex(const glm::vec3& q, float* distance) const;

  int triangle_count() const;
  // Unit normal of a triangle (counter-clockwise corners; zero when degenerate).
  glm::vec3 TriangleNormal(uint32_t t) const;
  glm::vec3 TriangleCentroid(uint32_t t) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The closest point of triangle (a, b, c) to p with its barycentric weights,
// each >= 0, summing to 1 (Ericson, Real-Time Collision Detection, 5.1.5).
glm::vec3 ClosestPointOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                 const glm::vec3& c, glm::vec3* barycentric);

}  // namespace ae
