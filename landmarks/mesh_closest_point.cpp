#include "landmarks/mesh_closest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <nanoflann.hpp>

#include "decoder/error.h"

namespace ae {

namespace {

// nanoflann's dataset adaptor over a vector of points.
struct PointCloud {
  std::vector<glm::vec3> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>,
                                                 PointCloud, 3, uint32_t>;

}  // namespace

glm::vec3 ClosestPointOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                 const glm::vec3& c, glm::vec3* bary) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) {
    *bary = {1, 0, 0};
    return a;
  }
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) {
    *bary = {0, 1, 0};
    return b;
  }
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const float v = d1 / (d1 - d3);
    *bary = {1 - v, v, 0};
    return a + v * ab;
  }
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) {
    *bary = {0, 0, 1};
    return c;
  }
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const float w = d2 / (d2 - d6);
    *bary = {1 - w, 0, w};
    return a + w * ac;
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    *bary = {0, 1 - w, w};
    return b + w * (c - b);
  }
  const float sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate triangle: its first corner
    *bary = {1, 0, 0};
    return a;
  }
  // Inside the face every weight is >= 0 in exact arithmetic; rounding can
  // leave one at -1e-15 near an edge, which an anchors file may not hold
  // (landmarks/anchors.h): clamp and renormalise.
  glm::vec3 u(1 - vb / sum - vc / sum, vb / sum, vc / sum);
  if (u.x < 0 || u.y < 0 || u.z < 0) {
    u = glm::max(u, glm::vec3(0.0f));
    u /= u.x + u.y + u.z;
  }
  *bary = u;
  return a + ab * u.y + ac * u.z;
}

struct MeshClosestPoint::Impl {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  // Points on the surface, each within `spacing` of every point of its
  // triangle's part it stands for (sub-triangle centroids), and their triangles.
  PointCloud samples, vertices;
  std::vector<uint32_t> sample_triangle;
  std::vector<glm::vec3> centroids;
  float spacing = 0;
  std::unique_ptr<Tree> sample_tree, vertex_tree;

  SurfacePoint Test(uint32_t t, const glm::vec3& q) const {
    SurfacePoint s;
    s.triangle = t;
    s.point = ClosestPointOnTriangle(q, positions[indices[3 * t]], positions[indices[3 * t + 1]],
                                     positions[indices[3 * t + 2]], &s.barycentric);
    s.distance = glm::length(q - s.point);
    return s;
  }
};

MeshClosestPoint::MeshClosestPoint(const std::vector<glm::vec3>& positions,
                                   const std::vector<uint32_t>& indices, const std::string& source)
    : impl_(std::make_unique<Impl>()) {
  if (indices.size() < 3 || indices.size() % 3 != 0)
    throw InputError(source + ": " + std::to_string(indices.size()) +
                     " triangle indices: the mesh needs at least one triangle");
  for (size_t k = 0; k < indices.size(); ++k)
    if (indices[k] >= positions.size())
      throw InputError(source + ": index " + std::to_string(k) + " = " +
                       std::to_string(indices[k]) + ": not below the vertex count " +
                       std::to_string(positions.size()));
  impl_->positions = positions;
  impl_->indices = indices;
  const size_t n = indices.size() / 3;
  std::vector<float> corner(n);
  impl_->centroids.resize(n);
  for (size_t t = 0; t < n; ++t) {
    const glm::vec3 &a = positions[indices[3 * t]], &b = positions[indices[3 * t + 1]],
                    &c = positions[indices[3 * t + 2]];
    const glm::vec3 m = (a + b + c) / 3.0f;
    impl_->centroids[t] = m;
    corner[t] = std::max({glm::length(a - m), glm::length(b - m), glm::length(c - m)});
  }
  // Spacing: the median centroid-to-corner distance. A triangle up to it is
  // stood for by its centroid; a larger one is cut into m x m similar
  // sub-triangles (corner distance / m <= spacing), one sample each.
  std::vector<float> sorted = corner;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  impl_->spacing = std::max(sorted[n / 2], 1e-30f);
  for (uint32_t t = 0; t < n; ++t) {
    const glm::vec3 &a = positions[indices[3 * t]], &b = positions[indices[3 * t + 1]],
                    &c = positions[indices[3 * t + 2]];
    const int m = std::max(1, static_cast<int>(std::ceil(corner[t] / impl_->spacing)));
    auto add = [&](float u, float v) {
      impl_->samples.pts.push_back(a + u * (b - a) + v * (c - a));
      impl_->sample_triangle.push_back(t);
    };
    for (int i = 0; i < m; ++i)
      for (int j = 0; i + j < m; ++j) {
        add((i + 1.0f / 3) / m, (j + 1.0f / 3) / m);
        if (i + j < m - 1) add((i + 2.0f / 3) / m, (j + 2.0f / 3) / m);
      }
  }
  impl_->vertices.pts = positions;
  impl_->sample_tree =
      std::make_unique<Tree>(3, impl_->samples, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  impl_->sample_tree->buildIndex();
  impl_->vertex_tree =
      std::make_unique<Tree>(3, impl_->vertices, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  impl_->vertex_tree->buildIndex();
}

MeshClosestPoint::~MeshClosestPoint() = default;

int MeshClosestPoint::triangle_count() const { return static_cast<int>(impl_->indices.size() / 3); }

glm::vec3 MeshClosestPoint::TriangleNormal(uint32_t t) const {
  const std::vector<glm::vec3>& p = impl_->positions;
  const std::vector<uint32_t>& i = impl_->indices;
  const glm::vec3 n = glm::cross(p[i[3 * t + 1]] - p[i[3 * t]], p[i[3 * t + 2]] - p[i[3 * t]]);
  const float l = glm::length(n);
  return l > 0 ? n / l : glm::vec3(0.0f);
}

glm::vec3 MeshClosestPoint::TriangleCentroid(uint32_t t) const { return impl_->centroids[t]; }

SurfacePoint MeshClosestPoint::Closest(const glm::vec3& q) const {
  uint32_t nearest = 0;
  float d2 = 0;
  impl_->sample_tree->knnSearch(&q[0], 1, &nearest, &d2);
  // The closest point p* (distance d*) has a sample of its triangle within
  // `spacing`, so that sample is within d* + spacing <= (nearest sample's
  // distance) + spacing: the radius below (squared for L2_Simple, with slack
  // against rounding) reaches every triangle that can hold p*.
  const float r = std::sqrt(d2) + impl_->spacing;
  std::vector<std::pair<uint32_t, float>> hits;
  impl_->sample_tree->radiusSearch(&q[0], r * r * 1.0001f + 1e-30f, hits,
                                   nanoflann::SearchParams(32, 0, false));
  std::vector<uint32_t> tris;
  tris.reserve(hits.size() + 1);
  tris.push_back(impl_->sample_triangle[nearest]);
  for (const auto& h : hits) tris.push_back(impl_->sample_triangle[h.first]);
  std::sort(tris.begin(), tris.end());
  tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
  SurfacePoint best = impl_->Test(tris[0], q);
  for (size_t k = 1; k < tris.size(); ++k) {
    const SurfacePoint s = impl_->Test(tris[k], q);
    if (s.distance < best.distance) best = s;  // ascending order: ties keep the lower index
  }
  return best;
}

SurfacePoint MeshClosestPoint::Closest(const glm::vec3& q,
                                       const std::function<bool(uint32_t)>& accept,
                                       bool* found) const {
  SurfacePoint best;
  *found = false;
  const uint32_t n = static_cast<uint32_t>(impl_->indices.size() / 3);
  for (uint32_t t = 0; t < n; ++t) {
    if (!accept(t)) continue;
    const SurfacePoint s = impl_->Test(t, q);
    if (!*found || s.distance < best.distance) best = s;
    *found = true;
  }
  return best;
}

uint32_t MeshClosestPoint::NearestVertex(const glm::vec3& q, float* distance) const {
  uint32_t nearest = 0;
  float d2 = 0;
  impl_->vertex_tree->knnSearch(&q[0], 1, &nearest, &d2);
  *distance = std::sqrt(d2);
  return nearest;
}

}  // namespace ae
