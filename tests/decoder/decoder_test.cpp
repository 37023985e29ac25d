#include "decoder/decoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "decoder/error.h"

namespace ae {
namespace {

// 4 vertices, 3 coefficients. Values are dyadic so every sum is exact.
Avatar SmallAvatar() {
  Avatar a;
  a.source = "small.gltf";
  a.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  a.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  a.uvs.assign(4, glm::vec2(0));
  a.indices = {0, 1, 2, 0, 2, 3};
  a.coefficient_names = {"jawOpen", "smile", "blink"};
  a.targets.resize(3);
  a.targets[0].vertices = {0, 1};
  a.targets[0].d_position = {{0, -0.5f, 0}, {0, -0.25f, 0}};
  a.targets[1].vertices = {1, 2};
  a.targets[1].d_position = {{0.125f, 0, 0}, {0.5f, 0.5f, 0.5f}};
  a.targets[1].d_normal = {{1, 0, 0}, {0, 0, 0}};
  a.targets[2].vertices = {3};
  a.targets[2].d_position = {{0, 0, 2}};
  return a;
}

TEST(Decoder, ZeroWeightsGiveTheBaseMeshBitExactly) {
  const Avatar a = SmallAvatar();
  const Decoder d(a);
  const Frame f = d.Decode({0, 0, 0});
  ASSERT_EQ(f.positions.size(), 4u);
  EXPECT_EQ(std::memcmp(f.positions.data(), a.positions.data(), 4 * sizeof(glm::vec3)), 0);
  EXPECT_EQ(std::memcmp(f.normals.data(), a.normals.data(), 4 * sizeof(glm::vec3)), 0);
  EXPECT_TRUE(f.textures.empty());  // no basis: the avatar's textures are used
}

TEST(Decoder, PositionsAreTheExactLinearCombination) {
  const Avatar a = SmallAvatar();
  const Decoder d(a);
  const Frame f = d.Decode({0.5f, 2.0f, -0.25f});
  EXPECT_EQ(f.positions[0], glm::vec3(0, -0.25f, 0));
  EXPECT_EQ(f.positions[1], glm::vec3(1.25f, -0.125f, 0));
  EXPECT_EQ(f.positions[2], glm::vec3(2, 2, 1));
  EXPECT_EQ(f.positions[3], glm::vec3(0, 1, -0.5f));
}

TEST(Decoder, OnlyTouchedVerticesChange) {
  const Avatar a = SmallAvatar();
  const Decoder d(a);
  const Frame f = d.Decode({0, 0, 3.0f});  // blink moves vertex 3 only
  for (int v = 0; v < 3; ++v) EXPECT_EQ(f.positions[v], a.positions[v]) << v;
  EXPECT_EQ(f.positions[3], glm::vec3(0, 1, 6));
  // blink has no normal deltas: every normal stays bit-exact.
  EXPECT_EQ(std::memcmp(f.normals.data(), a.normals.data(), 4 * sizeof(glm::vec3)), 0);
}

TEST(Decoder, NormalDeltasAreRenormalised) {
  const Avatar a = SmallAvatar();
  const Decoder d(a);
  const Frame f = d.Decode({0, 1.0f, 0});
  // n = normalize((0,0,1) + (1,0,0)).
  EXPECT_NEAR(f.normals[1].x, std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(f.normals[1].z, std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(glm::length(f.normals[1]), 1.0f, 1e-6f);
  EXPECT_EQ(f.normals[0], a.normals[0]);
  EXPECT_EQ(f.normals[3], a.normals[3]);
}

TEST(Decoder, ReusedFrameMatchesAFreshDecode) {
  const Avatar a = SmallAvatar();
  const Decoder d(a);
  Frame reused;
  const std::vector<float> w1 = {1, 1, 1}, w2 = {0, 0.5f, 0};
  d.Decode(w1.data(), w1.size(), &reused);
  d.Decode(w2.data(), w2.size(), &reused);
  const Frame fresh = d.Decode(w2);
  EXPECT_EQ(std::memcmp(reused.positions.data(), fresh.positions.data(), 4 * sizeof(glm::vec3)), 0);
  EXPECT_EQ(std::memcmp(reused.normals.data(), fresh.normals.data(), 4 * sizeof(glm::vec3)), 0);
}

TEST(Decoder, LengthMismatchNamesBothCounts) {
  const Avatar a = SmallAvatar();
  const Decoder d(a);
  const std::vector<float> w = {0, 0};
  Frame f;
  try {
    d.Decode(w.data(), w.size(), &f, "seq.npy", 4);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("seq.npy: frame 4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2 coefficients"), std::string::npos) << msg;
    EXPECT_NE(msg.find("has 3"), std::string::npos) << msg;
  }
}

TEST(Decoder, NonFiniteWeightNamesFrameColumnAndCoefficient) {
  const Avatar a = SmallAvatar();
  const Decoder d(a);
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    const std::vector<float> w = {0, bad, 0};
    Frame f;
    try {
      d.Decode(w.data(), w.size(), &f, "seq.npy", 7);
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      const std::string msg = e.what();
      EXPECT_NE(msg.find("seq.npy: frame 7, column 1 ('smile')"), std::string::npos) << msg;
    }
  }
}

// ---- texture basis ---------------------------------------------------------

Avatar TexturedAvatar() {
  Avatar a = SmallAvatar();
  Texture t;
  t.width = 4;
  t.height = 3;
  t.channels = 4;
  t.data.resize(4 * 3 * 4);
  for (size_t i = 0; i < t.data.size(); ++i)
    t.data[i] = (i % 4 == 3) ? 1.0f : 0.25f + 0.0625f * (i % 5);
  a.textures = {Texture{}, t};  // texture 0 has no basis
  TextureBasisLayer l0;         // jawOpen: 2x2 at (1, 1)
  l0.coefficient = 0;
  l0.texture = 1;
  l0.x0 = 1;
  l0.y0 = 1;
  l0.width = 2;
  l0.height = 2;
  l0.delta.assign(2 * 2 * 3, 0.5f);
  TextureBasisLayer l1;  // blink: 3x1 at (0, 1), overlaps l0 on (1,1), (2,1)
  l1.coefficient = 2;
  l1.texture = 1;
  l1.x0 = 0;
  l1.y0 = 1;
  l1.width = 3;
  l1.height = 1;
  l1.delta.assign(3 * 3, -0.125f);
  a.texture_basis = {l0, l1};
  return a;
}

float Texel(const Texture& t, int x, int y, int c) {
  return t.data[(y * t.width + x) * t.channels + c];
}

TEST(DecoderTexture, LayersAddClampAndUndoToTheBaseExactly) {
  const Avatar a = TexturedAvatar();
  const Decoder d(a);
  const Texture& base = a.textures[1];
  Frame f;
  std::vector<float> w = {1.0f, 0, 0};
  d.Decode(w.data(), w.size(), &f);
  ASSERT_EQ(f.textures.size(), 2u);
  EXPECT_EQ(f.textures[0].width, 0);  // untouched: FrameTexture gives the avatar's
  EXPECT_EQ(&FrameTexture(a, f, 0), &a.textures[0]);
  const Texture& t = f.textures[1];
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      const bool in = x >= 1 && x <= 2 && y >= 1 && y <= 2;
      for (int c = 0; c < 3; ++c) {
        const float want = in ? std::min(1.0f, Texel(base, x, y, c) + 0.5f) : Texel(base, x, y, c);
        EXPECT_EQ(Texel(t, x, y, c), want) << x << "," << y << "," << c;
      }
      EXPECT_EQ(Texel(t, x, y, 3), 1.0f);  // alpha untouched
    }
  }
  // Both layers: the overlap gets both deltas before the clamp.
  w = {2.0f, 0, 1.0f};
  d.Decode(w.data(), w.size(), &f);
  EXPECT_EQ(Texel(f.textures[1], 1, 1, 0),
            std::min(1.0f, std::max(0.0f, Texel(base, 1, 1, 0) + 1.0f - 0.125f)));
  EXPECT_EQ(Texel(f.textures[1], 0, 1, 0), Texel(base, 0, 1, 0) - 0.125f);
  EXPECT_EQ(Texel(f.textures[1], 1, 2, 0), 1.0f);
  // Only blink, negative weight: jawOpen's rectangle is restored.
  w = {0, 0, -2.0f};
  d.Decode(w.data(), w.size(), &f);
  EXPECT_EQ(Texel(f.textures[1], 1, 2, 0), Texel(base, 1, 2, 0));
  EXPECT_EQ(Texel(f.textures[1], 0, 1, 1), Texel(base, 0, 1, 1) + 0.25f);
  // Back to zero: the whole texture equals the base bit for bit.
  w = {0, 0, 0};
  d.Decode(w.data(), w.size(), &f);
  ASSERT_EQ(f.textures[1].data.size(), base.data.size());
  EXPECT_EQ(
      std::memcmp(f.textures[1].data.data(), base.data.data(), base.data.size() * sizeof(float)),
      0);
  EXPECT_TRUE(f.applied_layers.empty());
}

TEST(DecoderTexture, ReusedFrameEqualsFreshDecodeForAnySequence) {
  const Avatar a = TexturedAvatar();
  const Decoder d(a);
  Frame reused;
  const std::vector<std::vector<float>> seq = {
      {1, 0, 0}, {0.5f, 0, 3}, {0, 0, 3}, {0.75f, 1, 0}, {0.75f, 1, 0}};
  for (const auto& w : seq) {
    d.Decode(w.data(), w.size(), &reused);
    const Frame fresh = d.Decode(w);
    ASSERT_EQ(reused.textures[1].data.size(), fresh.textures[1].data.size());
    EXPECT_EQ(std::memcmp(reused.textures[1].data.data(), fresh.textures[1].data.data(),
                          fresh.textures[1].data.size() * sizeof(float)),
              0);
  }
}

}  // namespace
}  // namespace ae
