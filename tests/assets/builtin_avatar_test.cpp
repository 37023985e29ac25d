// The three built-in avatars: names, rig, landmarks, lip closure, blinks and
// gaze, checked on the generated files through the public decoder/renderer.
#include <cstdio>
#include <map>
#include <memory>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "render/renderer.h"
#include "tests/assets/avatar_test_util.h"

namespace ae {
namespace {

class BuiltinAvatarTest : public ::testing::TestWithParam<std::string> {
 protected:
  static const Avatar& Get(const std::string& name) {
    static std::map<std::string, std::unique_ptr<Avatar>> cache;
    auto& slot = cache[name];
    if (!slot) slot = std::make_unique<Avatar>(LoadAvatar(ResolveAvatar(name)));
    return *slot;
  }
  const Avatar& avatar() const { return Get(GetParam()); }

  std::vector<float> Weights(const std::vector<std::pair<std::string, float>>& set) const {
    std::vector<float> w(avatar().coefficient_count(), 0.0f);
    for (const auto& [name, value] : set) {
      const int c = avatar().coefficient_index(name);
      EXPECT_GE(c, 0) << name;
      if (c >= 0) w[c] = value;
    }
    return w;
  }

  // Distances (metres) of the 7 inner-lip pairs at `w`.
  std::vector<float> LipGaps(const std::vector<float>& w) const {
    const Frame f = Decoder(avatar()).Decode(w);
    std::vector<float> d;
    for (const auto& [u, l] : test::InnerLipPairsFromScheme())
      d.push_back(glm::distance(test::AnchorPosition(avatar(), f, u),
                                test::AnchorPosition(avatar(), f, l)));
    return d;
  }

  Image Render(const std::vector<float>& w) const {
    RenderOptions o;  // 960x640, 1 spp
    Renderer r(avatar(), o);
    Image im;
    r.Render(Decoder(avatar()).Decode(w), &im);
    return im;
  }
};

TEST_P(BuiltinAvatarTest, HasTheArkitCoefficientsInOrder) {
  EXPECT_EQ(avatar().coefficient_names, assets::ArkitNames());
  // Every target is sparse and carries normals.
  for (int c = 0; c < avatar().coefficient_count(); ++c) {
    const MorphTarget& t = avatar().targets[c];
    EXPECT_GT(t.vertices.size(), 0u) << avatar().coefficient_names[c];
    EXPECT_LT(t.vertices.size(), static_cast<size_t>(avatar().vertex_count()) / 2)
        << avatar().coefficient_names[c];
    EXPECT_EQ(t.d_normal.size(), t.vertices.size()) << avatar().coefficient_names[c];
  }
}

TEST_P(BuiltinAvatarTest, MeshMaterialsCameraLights) {
  const Avatar& a = avatar();
  EXPECT_GE(a.triangle_count(), 20000);
  std::vector<std::string> names;
  for (const Material& m : a.materials) names.push_back(m.name);
  for (const char* m :
       {"skin", "lips", "sclera", "iris", "pupil", "teeth", "tongue", "mouth_cavity"})
    EXPECT_NE(std::find(names.begin(), names.end(), m), names.end()) << m;
  ASSERT_TRUE(a.camera.has_value());
  EXPECT_GE(a.lights.size(), 2u);
  ASSERT_EQ(a.textures.size(), 1u);
  EXPECT_EQ(a.textures[0].width, 1024);
  // Texture basis layers for the shapes that change colour.
  std::vector<std::string> layered;
  for (const TextureBasisLayer& l : a.texture_basis)
    layered.push_back(a.coefficient_names[l.coefficient]);
  for (const char* c :
       {"mouthPressLeft", "mouthPressRight", "mouthSmileLeft", "mouthSmileRight", "browInnerUp",
        "browDownLeft", "browOuterUpRight", "eyeBlinkLeft", "eyeBlinkRight", "eyeSquintLeft"})
    EXPECT_NE(std::find(layered.begin(), layered.end(), c), layered.end()) << c;
}

TEST_P(BuiltinAvatarTest, LandmarksFollowTheScheme) {
  const Avatar& a = avatar();
  const nlohmann::json scheme = test::LandmarkSchemeFile();
  ASSERT_EQ(a.landmarks.size(), 100u);
  ASSERT_EQ(scheme["landmarks"].size(), 100u);
  std::map<std::string, int> count;
  for (size_t i = 0; i < a.landmarks.size(); ++i) {
    EXPECT_EQ(a.landmarks[i].name, scheme["landmarks"][i]["name"].get<std::string>()) << i;
    EXPECT_EQ(a.landmarks[i].region, scheme["landmarks"][i]["region"].get<std::string>()) << i;
    ++count[a.landmarks[i].region];
  }
  EXPECT_EQ(count["jaw"], 17);
  EXPECT_EQ(count["eyebrows"], 18);
  EXPECT_EQ(count["eyes"], 20);
  EXPECT_EQ(count["nose"], 13);
  EXPECT_EQ(count["mouth"], 32);
  // Mirror pairs are mirror images at rest (x -> -x), within 1.5 mm.
  const Frame f = Decoder(a).Decode(std::vector<float>(a.coefficient_count(), 0.0f));
  for (const auto& p : scheme["mirrorPairs"]) {
    const glm::vec3 r = test::AnchorPosition(a, f, p[0].get<int>());
    const glm::vec3 l = test::AnchorPosition(a, f, p[1].get<int>());
    EXPECT_LT(r.x, 0.0f) << p;
    EXPECT_LT(glm::distance(r, glm::vec3(-l.x, l.y, l.z)), 0.0015f) << p;
  }
}

TEST_P(BuiltinAvatarTest, LipsMeetAtRestPartWithJawOpenAndCloseWithMouthClose) {
  const std::vector<float> rest = LipGaps(Weights({}));
  const std::vector<float> open = LipGaps(Weights({{"jawOpen", 1.0f}}));
  const std::vector<float> closed = LipGaps(Weights({{"jawOpen", 1.0f}, {"mouthClose", 1.0f}}));
  ASSERT_EQ(rest.size(), 7u);
  float rest_max = 0, open_min = 1, closed_max = 0;
  for (size_t i = 0; i < rest.size(); ++i) {
    EXPECT_LT(rest[i], 0.0005f) << "pair " << i;
    EXPECT_GE(open[i], 0.008f) << "pair " << i;
    EXPECT_LT(closed[i], 0.001f) << "pair " << i;
    rest_max = std::max(rest_max, rest[i]);
    open_min = std::min(open_min, open[i]);
    closed_max = std::max(closed_max, closed[i]);
  }
  std::printf(
      "%s inner-lip gaps: rest max %.4f mm, jawOpen min %.2f mm, jawOpen+mouthClose max %.4f mm\n",
      GetParam().c_str(), rest_max * 1e3, open_min * 1e3, closed_max * 1e3);
}

TEST_P(BuiltinAvatarTest, BlinkHidesIrisAndPupil) {
  const std::vector<std::string> eye = {"iris", "pupil"};
  const int neutral = test::CountMaterialPixels(avatar(), Render(Weights({})), eye);
  const int closed = test::CountMaterialPixels(
      avatar(), Render(Weights({{"eyeBlinkLeft", 1.0f}, {"eyeBlinkRight", 1.0f}})), eye);
  const int left_only =
      test::CountMaterialPixels(avatar(), Render(Weights({{"eyeBlinkLeft", 1.0f}})), eye);
  std::printf("%s iris+pupil pixels: neutral %d, both blinks %d, left blink %d\n",
              GetParam().c_str(), neutral, closed, left_only);
  EXPECT_GT(neutral, 400);
  EXPECT_EQ(closed, 0);
  // One blink hides roughly one eye.
  EXPECT_GT(left_only, neutral / 3);
  EXPECT_LT(left_only, neutral * 2 / 3);
}

TEST_P(BuiltinAvatarTest, GazeMovesTheIris) {
  const std::vector<std::string> iris = {"iris", "pupil"};
  glm::vec2 c0(0.0f), up(0.0f), out_left(0.0f);
  test::CountMaterialPixels(avatar(), Render(Weights({})), iris, &c0);
  test::CountMaterialPixels(
      avatar(), Render(Weights({{"eyeLookUpLeft", 1.0f}, {"eyeLookUpRight", 1.0f}})), iris, &up);
  // Both eyes to the subject's left (+X = image right): left eye out, right eye in.
  test::CountMaterialPixels(avatar(),
                            Render(Weights({{"eyeLookOutLeft", 1.0f}, {"eyeLookInRight", 1.0f}})),
                            iris, &out_left);
  EXPECT_LT(up.y, c0.y - 4.0f);  // image y grows downwards
  EXPECT_GT(out_left.x, c0.x + 4.0f);
}

TEST_P(BuiltinAvatarTest, EveryShapeMovesTheFaceWhereItsNameSays) {
  // Spot checks of direction, on landmark anchors.
  const Avatar& a = avatar();
  const Decoder d(a);
  const Frame rest = d.Decode(Weights({}));
  auto moved = [&](const std::string& coef, int lm) {
    const Frame f = d.Decode(Weights({{coef, 1.0f}}));
    return test::AnchorPosition(a, f, lm) - test::AnchorPosition(a, rest, lm);
  };
  EXPECT_GT(moved("mouthSmileLeft", 76).y, 0.003f);       // left mouth corner up
  EXPECT_GT(moved("mouthSmileLeft", 76).x, 0.0f);         // and out (+X)
  EXPECT_LT(moved("mouthSmileRight", 68).x, 0.0f);        // right corner out (-X)
  EXPECT_LT(moved("mouthFrownLeft", 76).y, -0.003f);      // left corner down
  EXPECT_GT(moved("browInnerUp", 25).y, 0.003f);          // inner end of the right brow up
  EXPECT_LT(moved("browDownLeft", 26).y, -0.002f);        // inner end of the left brow down
  EXPECT_GT(moved("browOuterUpLeft", 34).y, 0.002f);      // outer end of the left brow up
  EXPECT_LT(moved("eyeBlinkLeft", 47).y, -0.006f);        // left upper lid down
  EXPECT_NEAR(moved("eyeBlinkLeft", 37).y, 0.0f, 1e-6f);  // right lid untouched
  EXPECT_LT(moved("jawOpen", 8).y, -0.006f);              // chin down
  EXPECT_GT(moved("jawLeft", 8).x, 0.004f);               // chin to the subject's left
  EXPECT_GT(moved("jawForward", 8).z, 0.003f);            // chin forward
  EXPECT_GT(moved("mouthPucker", 88).z, 0.004f);          // lips forward
  EXPECT_GT(moved("mouthLeft", 88).x, 0.004f);            // mouth to +X
}

INSTANTIATE_TEST_SUITE_P(Identities, BuiltinAvatarTest,
                         ::testing::Values("amara", "kenji", "lukas"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace ae
