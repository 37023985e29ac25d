// Oracle exactness and visibility on a small in-memory scene.
#include "landmarks/oracle.h"

#include <cmath>

#include <gtest/gtest.h>

#include "decoder/error.h"

#include "render/renderer.h"
#include "tests/render/test_scenes.h"

namespace ae {
namespace {

// Barycentric weights of `p` (on the plane of the triangle) in triangle k.
bool Barycentric(const Avatar& a, int k, const glm::vec3& p, glm::vec3* w) {
  const glm::vec3 v0 = a.positions[a.indices[3 * k]], v1 = a.positions[a.indices[3 * k + 1]],
                  v2 = a.positions[a.indices[3 * k + 2]];
  const glm::vec3 e1 = v1 - v0, e2 = v2 - v0, d = p - v0;
  const float d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
  const float p1 = glm::dot(d, e1), p2 = glm::dot(d, e2);
  const float den = d11 * d22 - d12 * d12;
  const float b1 = (d22 * p1 - d12 * p2) / den, b2 = (d11 * p2 - d12 * p1) / den;
  *w = glm::vec3(1 - b1 - b2, b1, b2);
  return w->x >= 0 && w->y >= 0 && w->z >= 0;
}

LandmarkAnchor AnchorAt(const Avatar& a, int first_triangle, int count, const glm::vec3& p) {
  for (int k = first_triangle; k < first_triangle + count; ++k) {
    glm::vec3 w;
    if (Barycentric(a, k, p, &w)) return LandmarkAnchor{static_cast<uint32_t>(k), w, "nose", "p"};
  }
  ADD_FAILURE() << "point not on the given triangles";
  return {};
}

class OracleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    test::AddQuad(&avatar_, -1, -1, 1, 1, 0.0f);            // triangles 0, 1: the surface
    test::AddQuad(&avatar_, 0.3f, 0.3f, 0.7f, 0.7f, 1.0f);  // 2, 3: an occluder in front
    avatar_.materials.push_back(Material{});
    avatar_.camera = test::LookAt({0, 0, 5}, {0, 0, 0}, 0.6f, 96, 64);
    avatar_.camera->width = 96;
    avatar_.camera->height = 64;
    // 0: exactly on a vertex of triangle 0; 1: behind the occluder; 2: free.
    avatar_.landmarks.push_back(LandmarkAnchor{0, {1, 0, 0}, "jaw", "vertex"});
    avatar_.landmarks.push_back(AnchorAt(avatar_, 0, 2, {0.5f, 0.5f, 0.0f}));
    avatar_.landmarks.push_back(AnchorAt(avatar_, 0, 2, {-0.5f, -0.4f, 0.0f}));
    frame_ = test::RestFrame(avatar_);
  }
  Avatar avatar_;
  Frame frame_;
};

TEST_F(OracleTest, VertexAnchorProjectsLikeTheCamera) {
  const CameraModel cam(*avatar_.camera, 96, 64);
  float xy[6];
  uint8_t vis[3];
  ProjectOracle(avatar_, frame_, cam, nullptr, OracleOptions{}, xy, vis);
  glm::vec2 expected;
  ASSERT_TRUE(cam.Project(avatar_.positions[avatar_.indices[0]], &expected));
  EXPECT_EQ(xy[0], expected.x);
  EXPECT_EQ(xy[1], expected.y);
  // And the interior anchor is the barycentric mix, projected.
  glm::vec2 p1;
  ASSERT_TRUE(cam.Project({0.5f, 0.5f, 0.0f}, &p1));
  EXPECT_NEAR(xy[2], p1.x, 1e-3);
  EXPECT_NEAR(xy[3], p1.y, 1e-3);
  EXPECT_LT(xy[3], 32.0f);  // +Y world is up, image y is down
}

TEST_F(OracleTest, MovesWithTheFrame) {
  const CameraModel cam(*avatar_.camera, 96, 64);
  float a[6], b[6];
  uint8_t vis[3];
  ProjectOracle(avatar_, frame_, cam, nullptr, OracleOptions{}, a, vis);
  for (glm::vec3& p : frame_.positions) p.x += 0.1f;
  ProjectOracle(avatar_, frame_, cam, nullptr, OracleOptions{}, b, vis);
  EXPECT_GT(b[4] - a[4], 0.5f);
  EXPECT_NEAR(b[5], a[5], 1e-3);
}

TEST_F(OracleTest, OccludedPointIsInvisibleExact) {
  const CameraModel cam(*avatar_.camera, 96, 64);
  float xy[6];
  uint8_t vis[3];
  OracleOptions o;
  o.exact_occlusion = true;
  ProjectOracle(avatar_, frame_, cam, nullptr, o, xy, vis);
  EXPECT_EQ(vis[1], 0);
  EXPECT_EQ(vis[2], 1);
}

TEST_F(OracleTest, OccludedPointIsInvisibleFromAovs) {
  RenderOptions ro;
  ro.width = 96;
  ro.height = 64;
  ro.threads = 1;
  Renderer renderer(avatar_, ro);
  Image image;
  renderer.Render(frame_, &image);
  float xy[6];
  uint8_t vis[3];
  ProjectOracle(avatar_, frame_, renderer.camera(), &image, OracleOptions{}, xy, vis);
  EXPECT_EQ(vis[1], 0);
  EXPECT_EQ(vis[2], 1);
  // Without the occluder the same point is visible.
  Avatar bare = avatar_;
  bare.indices.resize(6);
  bare.triangle_material.resize(2);
  bare.triangle_object.resize(2);
  Renderer r2(bare, ro);
  Frame f2 = test::RestFrame(bare);
  r2.Render(f2, &image);
  ProjectOracle(bare, f2, r2.camera(), &image, OracleOptions{}, xy, vis);
  EXPECT_EQ(vis[1], 1);
}

TEST_F(OracleTest, OccludedPointIsInvisibleByEmbreeRay) {
  RenderOptions ro;
  ro.width = 96;
  ro.height = 64;
  Renderer renderer(avatar_, ro);
  Image image;
  renderer.Render(frame_, &image);
  float xy[6];
  uint8_t vis[3];
  ProjectOracle(avatar_, frame_, renderer, xy, vis);
  EXPECT_EQ(vis[0], 1);  // on the surface's own vertex: its own triangle does not hide it
  EXPECT_EQ(vis[1], 0);  // behind the occluder
  EXPECT_EQ(vis[2], 1);
  // Moving the occluder out of the way in a new frame frees the point.
  Frame moved = frame_;
  for (int v = 4; v < 8; ++v) moved.positions[v].x += 5.0f;
  renderer.Render(moved, &image);
  ProjectOracle(avatar_, moved, renderer, xy, vis);
  EXPECT_EQ(vis[1], 1);
  // The ray test agrees with the brute-force exact test.
  uint8_t exact[3];
  OracleOptions o;
  o.exact_occlusion = true;
  ProjectOracle(avatar_, moved, renderer.camera(), nullptr, o, xy, exact);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(vis[i], exact[i]) << i;
}

TEST_F(OracleTest, BehindTheCameraIsNanAndInvisible) {
  const CameraModel cam(*avatar_.camera, 96, 64);
  for (glm::vec3& p : frame_.positions) p.z += 10.0f;
  float xy[6];
  uint8_t vis[3];
  ProjectOracle(avatar_, frame_, cam, nullptr, OracleOptions{}, xy, vis);
  EXPECT_TRUE(std::isnan(xy[0]));
  EXPECT_EQ(vis[0], 0);
}

TEST_F(OracleTest, BadTriangleIsAnInputError) {
  avatar_.landmarks[2].triangle = 99;
  const CameraModel cam(*avatar_.camera, 96, 64);
  float xy[6];
  uint8_t vis[3];
  EXPECT_THROW(ProjectOracle(avatar_, frame_, cam, nullptr, OracleOptions{}, xy, vis), Error);
}

}  // namespace
}  // namespace ae
