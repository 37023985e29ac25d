// Golden-image tests: small deterministic in-memory scenes rendered and
// compared to committed PNGs in tests/data/golden/.
//
// Regenerate (after an intended change to the shading, then review the diff):
//   AE_REGENERATE_GOLDEN=1 <build>/tests/render/render_golden_test
// which rewrites tests/data/golden/*.png from the current renderer (and passes).
// On a mismatch the actual render is written next to the test binary as
// tmp/golden_actual_<name>.png for inspection.
//
// Threshold, in 8-bit sRGB code values over all channels: mean |diff| <= 0.1
// and at most 0.2% of the values differ by more than 2 (leaves room for edge
// pixels that flip between triangles on a different Embree ISA or libm).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "render/image_io.h"
#include "render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 240;
constexpr int kHeight = 160;

Avatar SphereOnPlane() {
  Avatar avatar;
  test::AddSphere(&avatar, {0, 0, 0}, 1.0f, 96, 64, 1, 0);
  test::AddQuad(&avatar, -4, -4, 4, 4, -1.1f, 2, 1);
  avatar.textures.push_back(test::Checker(128, 8, {0.8f, 0.25f, 0.1f}, {0.1f, 0.5f, 0.85f}));
  avatar.materials[0].base_color_texture = 0;
  avatar.materials[0].roughness = 0.35f;
  avatar.materials[1].base_color_factor = glm::vec4(0.45f, 0.45f, 0.42f, 1.0f);
  avatar.materials[1].roughness = 0.9f;
  Light key;
  key.direction = glm::normalize(glm::vec3(-0.6f, -0.5f, -1.0f));
  key.intensity = 1.2f;
  Light rim;
  rim.type = Light::Type::kPoint;
  rim.position = {2.0f, 1.5f, 1.0f};
  rim.intensity = 3.0f;
  rim.range = 8.0f;
  rim.color = {0.6f, 0.7f, 1.0f};
  avatar.lights = {key, rim};
  avatar.camera = test::LookAt({0.6f, 0.9f, 4.2f}, {0, -0.1f, 0}, 0.65f, kWidth, kHeight);
  return avatar;
}

Avatar TwoQuadsSpot() {
  Avatar avatar;
  test::AddQuad(&avatar, -1.6f, -1.0f, -0.05f, 1.0f, 0.0f, 0, 0, 0.0f, 0.0f, 2.0f, 2.0f);
  test::AddQuad(&avatar, 0.05f, -1.0f, 1.6f, 1.0f, -0.3f, 1, 1);
  avatar.textures.push_back(test::Checker(16, 4, {1.0f, 1.0f, 1.0f}, {0.05f, 0.05f, 0.05f}));
  avatar.materials[0].base_color_texture = 0;
  avatar.materials[1].base_color_factor = glm::vec4(0.2f, 0.8f, 0.3f, 1.0f);
  avatar.materials[1].metallic = 1.0f;
  avatar.materials[1].roughness = 0.3f;
  Light spot;
  spot.type = Light::Type::kSpot;
  spot.position = {0.0f, 0.3f, 2.0f};
  spot.direction = glm::normalize(glm::vec3(0.0f, -0.15f, -1.0f));
  spot.inner_cone = 0.25f;
  spot.outer_cone = 0.45f;
  spot.intensity = 5.0f;
  avatar.lights = {spot};
  avatar.camera = test::LookAt({0.0f, 0.0f, 3.0f}, {0, 0, 0}, 0.8f, kWidth, kHeight);
  return avatar;
}

void CheckGolden(const std::string& name, const Avatar& avatar, const RenderOptions& options) {
  Renderer renderer(avatar, options);
  Image image;
  renderer.Render(test::RestFrame(avatar), &image);
  const std::string golden = std::string(AE_TEST_DATA_DIR) + "/golden/" + name + ".png";
  const char* regen = std::getenv("AE_REGENERATE_GOLDEN");
  if (regen && std::string(regen) == "1") {
    fs::create_directories(fs::path(golden).parent_path());
    WritePng(golden, image);
    std::printf("regenerated %s\n", golden.c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; regenerate with "
                                  << "AE_REGENERATE_GOLDEN=1 (see the top of this file)";
  const Image want = ReadImage(golden);
  ASSERT_EQ(want.width, image.width);
  ASSERT_EQ(want.height, image.height);
  double sum = 0;
  int max_diff = 0;
  size_t over = 0;
  for (size_t k = 0; k < image.rgb.size(); ++k) {
    const int d = std::abs(int(LinearToSrgb8(image.rgb[k])) - int(LinearToSrgb8(want.rgb[k])));
    sum += d;
    max_diff = std::max(max_diff, d);
    over += d > 2;
  }
  const double mean = sum / image.rgb.size();
  const double over_fraction = double(over) / image.rgb.size();
  const bool ok = mean <= 0.1 && over_fraction <= 0.002;
  if (!ok) {
    fs::create_directories(ae::test::TmpRoot());
    WritePng(ae::test::TmpRoot() + "/golden_actual_" + name + ".png", image);
  }
  EXPECT_TRUE(ok) << name << ": mean |diff| " << mean << " (limit 0.1), max |diff| " << max_diff
                  << ", values with |diff| > 2: " << over << " = " << 100 * over_fraction
                  << "% (limit 0.2%), 8-bit sRGB units; actual written to " << ae::test::TmpRoot();
  // The scene is not trivially uniform (a broken renderer would match a
  // broken golden image only if both were regenerated).
  const auto [lo, hi] = std::minmax_element(image.rgb.begin(), image.rgb.end());
  EXPECT_GT(*hi - *lo, 0.3f) << name;
}

TEST(GoldenTest, TexturedSphereOnPlaneShadows4spp) {
  RenderOptions o;
  o.width = kWidth;
  o.height = kHeight;
  o.spp = 4;
  o.shadows = true;
  o.background[0] = 0.05f;
  o.background[1] = 0.05f;
  o.background[2] = 0.08f;
  CheckGolden("sphere_on_plane_240x160", SphereOnPlane(), o);
}

TEST(GoldenTest, TwoQuadsSpotlightMetal1spp) {
  RenderOptions o;
  o.width = kWidth;
  o.height = kHeight;
  o.spp = 1;
  CheckGolden("two_quads_spot_240x160", TwoQuadsSpot(), o);
}

}  // namespace
}  // namespace ae
