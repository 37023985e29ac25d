// MeshClosestPoint: the k-d tree query is exact (equal to testing every
// triangle), also with a few large triangles among small ones; the point
// is the barycentric mix it reports; errors name the mesh.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "decoder/error.h"
#include "landmarks/mesh_closest_point.h"

namespace ae {
namespace {

TEST(MeshClosestPoint, TreeQueryEqualsTestingEveryTriangle) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<glm::vec3> p;
  std::vector<uint32_t> ix;
  // 2000 small random triangles and 5 large ones.
  for (int t = 0; t < 2005; ++t) {
    const float size = t < 2000 ? 0.05f : 1.5f;
    const glm::vec3 c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      ix.push_back(static_cast<uint32_t>(p.size()));
      p.push_back(c + size * glm::vec3(u(rng), u(rng), u(rng)));
    }
  }
  const MeshClosestPoint mesh(p, ix, "random");
  for (int q = 0; q < 300; ++q) {
    const glm::vec3 x(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const SurfacePoint a = mesh.Closest(x);
    bool found = false;
    const SurfacePoint b = mesh.Closest(
        x, [](uint32_t) { return true; }, &found);
    ASSERT_TRUE(found);
    EXPECT_EQ(a.distance, b.distance) << q;
    EXPECT_EQ(a.triangle, b.triangle) << q;
    glm::vec3 mix(0.0f);
    for (int k = 0; k < 3; ++k) mix += a.barycentric[k] * p[ix[3 * a.triangle + k]];
    EXPECT_NEAR(glm::length(mix - a.point), 0.0f, 1e-5f);
  }
}

TEST(MeshClosestPoint, ClosestPointOnTriangleRegions) {
  const glm::vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  glm::vec3 w;
  EXPECT_EQ(ClosestPointOnTriangle({0.25f, 0.25f, 2}, a, b, c, &w), glm::vec3(0.25f, 0.25f, 0));
  EXPECT_EQ(w, glm::vec3(0.5f, 0.25f, 0.25f));
  EXPECT_EQ(ClosestPointOnTriangle({-1, -1, 0}, a, b, c, &w), a);
  EXPECT_EQ(w, glm::vec3(1, 0, 0));
  EXPECT_EQ(ClosestPointOnTriangle({0.5f, -3, 1}, a, b, c, &w), glm::vec3(0.5f, 0, 0));
  EXPECT_EQ(w, glm::vec3(0.5f, 0.5f, 0));
}

// Weights are never negative, even where rounding takes the interior formula
// below zero: points just inside the face next to a corner get 1 - v - w =
// -3e-9 from v = 1 (6% of these points before the clamp). `anchor` on amara
// itself wrote such a weight, and its own anchors reader refused it.
TEST(MeshClosestPoint, WeightsAreNonNegativeNearCorners) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int t = 0; t < 500; ++t) {
    const glm::vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 200; ++k) {
      const float e = std::pow(10.0f, -3 - 5 * (0.5f + 0.5f * u(rng)));
      const float f = e * (0.5f + 0.5f * u(rng));
      const glm::vec3 p = b + 0.5f * e * glm::normalize(a - b) + 0.5f * f * glm::normalize(c - b) +
                          0.01f * u(rng) * glm::cross(b - a, c - a);
      glm::vec3 w;
      ClosestPointOnTriangle(p, a, b, c, &w);
      ASSERT_TRUE(w.x >= 0 && w.y >= 0 && w.z >= 0)
          << "triangle " << t << " point " << k << ": " << w.x << " " << w.y << " " << w.z;
      ASSERT_NEAR(w.x + w.y + w.z, 1.0f, 1e-6f);
    }
  }
}

TEST(MeshClosestPoint, FilterAndErrors) {
  const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<uint32_t> ix = {0, 1, 2, 0, 3, 1};
  const MeshClosestPoint mesh(p, ix, "two");
  bool found = true;
  mesh.Closest(
      {0, 0, 0}, [](uint32_t) { return false; }, &found);
  EXPECT_FALSE(found);
  const SurfacePoint s = mesh.Closest(
      {0.2f, 0.2f, 0.5f}, [](uint32_t t) { return t == 0; }, &found);
  EXPECT_TRUE(found);
  EXPECT_EQ(s.triangle, 0u);
  EXPECT_EQ(mesh.TriangleNormal(0), glm::vec3(0, 0, 1));
  try {
    MeshClosestPoint bad(p, {0, 1, 7}, "bad.obj");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "bad.obj: index 2 = 7: not below the vertex count 4");
  }
}

}  // namespace
}  // namespace ae
