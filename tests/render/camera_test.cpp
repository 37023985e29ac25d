// CameraModel and DefaultCamera: Project is the inverse of Ray, the glTF
// conventions (-Z forward, +Y up, vertical fov), and argument validation.
#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "decoder/error.h"
#include "tests/render/test_scenes.h"

namespace ae {
namespace {

TEST(CameraModelTest, IdentityCameraLooksDownMinusZWithYUp) {
  Camera c;
  c.yfov = 0.8f;
  const CameraModel cam(c, 960, 640);
  glm::vec3 o, d;
  cam.Ray(480.0f, 320.0f, &o, &d);
  EXPECT_EQ(o, glm::vec3(0.0f));
  EXPECT_NEAR(d.x, 0.0f, 1e-7f);
  EXPECT_NEAR(d.y, 0.0f, 1e-7f);
  EXPECT_NEAR(d.z, -1.0f, 1e-7f);
  // Top edge centre: vertical half angle = yfov / 2, pointing up (+Y).
  cam.Ray(480.0f, 0.0f, &o, &d);
  EXPECT_NEAR(std::atan2(d.y, -d.z), 0.4f, 1e-6f);
  // Right edge centre: horizontal half angle from aspect = width / height.
  cam.Ray(960.0f, 320.0f, &o, &d);
  EXPECT_NEAR(d.x / -d.z, std::tan(0.4f) * 1.5f, 1e-6f);
  EXPECT_EQ(cam.forward(), glm::vec3(0, 0, -1));
}

TEST(CameraModelTest, ProjectInvertsRay) {
  Camera c = test::LookAt({0.3f, -0.2f, 1.5f}, {0.05f, 0.1f, -0.1f}, 0.55f, 960, 640);
  const CameraModel cam(c, 960, 640);
  for (int j = 0; j <= 16; ++j) {
    for (int i = 0; i <= 16; ++i) {
      const float px = 960.0f * i / 16.0f, py = 640.0f * j / 16.0f;
      glm::vec3 o, d;
      cam.Ray(px, py, &o, &d);
      EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
      for (float t : {0.1f, 1.0f, 7.5f}) {
        glm::vec2 p;
        float depth = 0;
        ASSERT_TRUE(cam.Project(o + t * d, &p, &depth));
        EXPECT_NEAR(p.x, px, 2e-3f) << "t " << t;
        EXPECT_NEAR(p.y, py, 2e-3f) << "t " << t;
        EXPECT_NEAR(depth, t * glm::dot(d, cam.forward()), 1e-5f * t);
      }
    }
  }
}

TEST(CameraModelTest, ScaleInCameraMatrixIsRemoved) {
  Camera c = test::LookAt({0.0f, 0.0f, 2.0f}, {0.0f, 0.0f, 0.0f}, 0.5f, 100, 100);
  Camera scaled = c;
  scaled.camera_to_world =
      c.camera_to_world * glm::mat4(glm::vec4(2, 0, 0, 0), glm::vec4(0, 3, 0, 0),
                                    glm::vec4(0, 0, 0.5f, 0), glm::vec4(0, 0, 0, 1));
  const CameraModel a(c, 100, 100), b(scaled, 100, 100);
  glm::vec2 pa, pb;
  float da, db;
  ASSERT_TRUE(a.Project({0.1f, 0.2f, 0.0f}, &pa, &da));
  ASSERT_TRUE(b.Project({0.1f, 0.2f, 0.0f}, &pb, &db));
  EXPECT_NEAR(pa.x, pb.x, 1e-4f);
  EXPECT_NEAR(pa.y, pb.y, 1e-4f);
  EXPECT_NEAR(da, 2.0f, 1e-6f);
  EXPECT_NEAR(db, 2.0f, 1e-6f);
}

TEST(CameraModelTest, PointsBehindTheCameraDoNotProject) {
  const CameraModel cam(Camera(), 64, 64);
  glm::vec2 p;
  float depth = 0;
  EXPECT_FALSE(cam.Project({0, 0, 1}, &p, &depth));
  EXPECT_FLOAT_EQ(depth, -1.0f);
  EXPECT_FALSE(cam.Project({0, 0, 0}, &p));
  EXPECT_TRUE(cam.Project({0, 0, -1}, &p));
  EXPECT_FLOAT_EQ(p.x, 32.0f);
  EXPECT_FLOAT_EQ(p.y, 32.0f);
}

TEST(CameraModelTest, RejectsBadSizeAndFov) {
  Camera c;
  try {
    CameraModel(c, 0, 10);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
    EXPECT_NE(std::string(e.what()).find("0x10"), std::string::npos) << e.what();
  }
  c.yfov = 0.0f;
  EXPECT_THROW(CameraModel(c, 10, 10), Error);
  c.yfov = 3.5f;
  EXPECT_THROW(CameraModel(c, 10, 10), Error);
}

TEST(DefaultCameraTest, FramesTheBoundingBoxFromPlusZ) {
  Avatar avatar;
  test::AddSphere(&avatar, {0.1f, 1.6f, -0.05f}, 0.1f, 32, 16);
  const Camera c = DefaultCamera(avatar, 960, 640);
  EXPECT_EQ(c.width, 960);
  EXPECT_EQ(c.height, 640);
  const CameraModel cam(c, 960, 640);
  EXPECT_NEAR(cam.forward().z, -1.0f, 1e-6f);
  EXPECT_GT(cam.position().z, 0.05f);
  glm::vec2 centre;
  ASSERT_TRUE(cam.Project({0.1f, 1.6f, -0.05f}, &centre));
  EXPECT_NEAR(centre.x, 480.0f, 1e-2f);
  EXPECT_NEAR(centre.y, 320.0f, 1e-2f);
  // Every vertex inside the image, and the box fills a good part of it.
  float min_y = 1e9f, max_y = -1e9f;
  for (const glm::vec3& p : avatar.positions) {
    glm::vec2 px;
    ASSERT_TRUE(cam.Project(p, &px));
    EXPECT_GT(px.x, 0.0f);
    EXPECT_LT(px.x, 960.0f);
    EXPECT_GT(px.y, 0.0f);
    EXPECT_LT(px.y, 640.0f);
    min_y = std::min(min_y, px.y);
    max_y = std::max(max_y, px.y);
  }
  EXPECT_GT(max_y - min_y, 0.7f * 640.0f);
}

TEST(DefaultCameraTest, EmptyAvatarIsAnInputError) {
  Avatar avatar;
  avatar.source = "empty.gltf";
  try {
    DefaultCamera(avatar, 960, 640);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("empty.gltf"), std::string::npos);
  }
}

}  // namespace
}  // namespace ae
