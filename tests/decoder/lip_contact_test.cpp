#include "decoder/lip_contact.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "tests/decoder/gltf_builder.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

// ---- the target gap f(g) ------------------------------------------------

TEST(LipContactTargetGap, SealedBelowSealGapIdentityAboveOpenGap) {
  for (double g : {-3.0, -0.1, 0.0, 0.2, 0.5})
    EXPECT_EQ(LipContactTargetGap(g, 0.5, 1.0), 0.0) << g;
  for (double g : {1.0, 1.25, 7.0}) EXPECT_EQ(LipContactTargetGap(g, 0.5, 1.0), g) << g;
  // Hermite midpoint: (3/4 - 1/4) g1 + (1/8 - 1/4) h = 0.5 - 0.0625.
  EXPECT_DOUBLE_EQ(LipContactTargetGap(0.75, 0.5, 1.0), 0.4375);
}

TEST(LipContactTargetGap, MonotoneC1AndBetweenZeroAndG) {
  for (const auto& [g0, g1] :
       {std::pair{0.5, 1.0}, std::pair{0.0, 1.0}, std::pair{2.5e-3, 5e-3}, std::pair{0.9, 1.0}}) {
    const double step = (g1 - g0) / 4000.0;
    double prev = LipContactTargetGap(g0 - step, g0, g1), prev_slope = 0.0;
    for (double g = g0; g <= g1 + step; g += step) {
      const double f = LipContactTargetGap(g, g0, g1);
      EXPECT_GE(f, prev) << g0 << " " << g1 << " at " << g;
      EXPECT_GE(f, 0.0);
      EXPECT_LE(f, std::max(g, 0.0) + 1e-15);
      const double slope = (f - prev) / step;
      // C1: the finite-difference slope changes by at most max|f''| x step
      // (|f''| <= 6 g1 / h^2) from one step to the next; a kink at g0 or g1
      // would jump by up to 1.
      const double h = g1 - g0;
      EXPECT_LT(std::abs(slope - prev_slope), 7.0 * g1 / (h * h) * step)
          << g0 << " " << g1 << " at " << g;
      prev = f;
      prev_slope = slope;
    }
    EXPECT_NEAR(prev_slope, 1.0, 0.01);  // slope 1 past g1
  }
}

// ---- the step on a tiny avatar --------------------------------------------

// Vertices: 0 upper seam, 1 lower seam (both at the origin), 2 above the
// upper (weight 1/2), 3 below the lower (weight 1/2), 4 off the lips.
// Targets: open (lower lip down 1), close (lower lip up 1), side (upper
// seam +z 1/4), raise (upper seam up 1). Seal gap 1/2, open gap 1. Values are
// dyadic so the symmetric cases are exact.
Avatar TinyLips(bool with_contact) {
  Avatar a;
  a.source = "tiny_lips.gltf";
  a.positions = {{0, 0, 0}, {0, 0, 0}, {0, 1, 0}, {0, -1, 0}, {1, 0, 0}};
  a.normals.assign(5, glm::vec3(0, 0, 1));
  a.uvs.assign(5, glm::vec2(0));
  a.indices = {0, 4, 2, 1, 3, 4};
  a.coefficient_names = {"open", "close", "side", "raise"};
  a.targets.resize(4);
  a.targets[0].vertices = {1, 3};
  a.targets[0].d_position = {{0, -1, 0}, {0, -1, 0}};
  a.targets[1].vertices = {1, 3};
  a.targets[1].d_position = {{0, 1, 0}, {0, 1, 0}};
  a.targets[2].vertices = {0};
  a.targets[2].d_position = {{0, 0, 0.25f}};
  a.targets[3].vertices = {0};
  a.targets[3].d_position = {{0, 1, 0}};
  if (with_contact) {
    LipContact lc;
    lc.pairs = {{0, 1}};
    lc.direction = {0, 1, 0};
    lc.seal_gap = 0.5f;
    lc.open_gap = 1.0f;
    lc.influence = {{0, 0, 0, 1.0f}, {1, 0, 1, 1.0f}, {2, 0, 0, 0.5f}, {3, 0, 1, 0.5f}};
    a.lip_contact = lc;
  }
  return a;
}

bool SameBytes(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec3)) == 0;
}

TEST(LipContactStep, NoDeclarationIsTheMorphSumBitExactly) {
  const Avatar a = TinyLips(false);
  const Frame f = Decoder(a).Decode({0.25f, 0.0f, 0.0f, 0.0f});
  EXPECT_EQ(f.positions[1], glm::vec3(0, -0.25f, 0));  // not sealed: no step
  EXPECT_EQ(f.positions[3], glm::vec3(0, -1.25f, 0));
}

TEST(LipContactStep, OpenLipsAreBitIdenticalToNoStep) {
  const Avatar with = TinyLips(true), without = TinyLips(false);
  for (float open : {1.0f, 1.5f, 3.0f}) {
    const std::vector<float> w = {open, 0.0f, 0.25f, 0.0f};
    const Frame a = Decoder(with).Decode(w), b = Decoder(without).Decode(w);
    EXPECT_TRUE(SameBytes(a.positions, b.positions)) << open;
    EXPECT_TRUE(SameBytes(a.normals, b.normals)) << open;
  }
}

TEST(LipContactStep, BelowSealGapTheLipsMeetExactlyAndNeighboursFollow) {
  const Avatar a = TinyLips(true);
  // Gap 1/4 <= 1/2: sealed symmetrically at -1/8; the perpendicular offset
  // (z 1/4) closes too.
  const Frame f = Decoder(a).Decode({0.25f, 0.0f, 1.0f, 0.0f});
  EXPECT_EQ(f.positions[0], glm::vec3(0, -0.125f, 0.125f));
  EXPECT_EQ(f.positions[1], glm::vec3(0, -0.125f, 0.125f));
  EXPECT_EQ(f.positions[2], glm::vec3(0, 1.0f - 0.0625f, -0.0625f));   // half the upper's motion
  EXPECT_EQ(f.positions[3], glm::vec3(0, -1.25f + 0.0625f, 0.0625f));  // half the lower's
  EXPECT_EQ(f.positions[4], glm::vec3(1, 0, 0));
}

TEST(LipContactStep, BetweenSealAndOpenGapTheGapIsTheHermite) {
  const Avatar a = TinyLips(true);
  const Frame f = Decoder(a).Decode({0.75f, 0.0f, 0.0f, 0.0f});
  EXPECT_FLOAT_EQ(f.positions[0].y - f.positions[1].y, 0.4375f);
  // Symmetric: both lips move by half of 0.75 - 0.4375.
  EXPECT_FLOAT_EQ(f.positions[0].y, -0.15625f);
  EXPECT_FLOAT_EQ(f.positions[1].y, -0.59375f);
}

TEST(LipContactStep, CrossedLipsArePushedBackToContactByTheLipThatMoved) {
  const Avatar a = TinyLips(true);
  for (float close : {0.01f, 0.3f, 0.75f, 2.0f}) {
    const Frame f = Decoder(a).Decode({0.0f, close, 0.0f, 0.0f});
    EXPECT_NEAR(f.positions[0].y - f.positions[1].y, 0.0f, 1e-6f) << close;
    // The upper lip did not move: it keeps (almost) all of its rest place.
    EXPECT_LT(std::abs(f.positions[0].y), 0.01f * close + 1e-4f) << close;
    EXPECT_NEAR(f.positions[3].y, -1.0f + close - 0.5f * close, 1e-4f) << close;
  }
  // Both moved (upper down by raise < 0, lower up): shares in proportion.
  const Frame f = Decoder(a).Decode({0.0f, 0.5f, 0.0f, -0.5f});
  EXPECT_NEAR(f.positions[0].y, 0.0f, 1e-4f);
  EXPECT_NEAR(f.positions[1].y, 0.0f, 1e-4f);
}

TEST(LipContactStep, ContinuousInTheWeights) {
  const Avatar a = TinyLips(true);
  const Decoder d(a);
  Frame f;
  const float dw = 1.0f / 1024.0f;
  for (int coefficient : {0, 1}) {
    glm::vec3 prev[5];
    for (int k = 0; k <= 2048; ++k) {
      std::vector<float> w = {0.0f, 0.0f, 0.5f, 0.125f};
      w[coefficient] = k * dw;
      d.Decode(w.data(), w.size(), &f);
      for (int v = 0; v < 5; ++v) {
        if (k > 0) {
          EXPECT_LT(glm::length(f.positions[v] - prev[v]), 4.0f * dw) << coefficient << k;
        }
        prev[v] = f.positions[v];
      }
      const float gap = f.positions[0].y - f.positions[1].y;
      EXPECT_GE(gap, -1e-6f);
    }
  }
}

TEST(LipContactStep, NormalsFollowMovedVerticesOnly) {
  const Avatar a = TinyLips(true);
  const Frame f = Decoder(a).Decode({0.25f, 0.0f, 1.0f, 0.0f});
  EXPECT_EQ(f.normals[4], glm::vec3(0, 0, 1));  // not influenced: decoded normal bit for bit
  for (int v = 0; v < 4; ++v) EXPECT_NEAR(glm::length(f.normals[v]), 1.0f, 1e-6f) << v;
  // Vertex 2's triangle (0, 4, 2) tilted when vertex 0 moved: its normal changed.
  EXPECT_NE(f.normals[2], glm::vec3(0, 0, 1));
}

// ---- loading extras.avatar_eval.lipContact ---------------------------------

std::string Path(const std::string& name) {
  const std::string dir = ae::test::TmpRoot() + "/lip_contact";
  std::filesystem::create_directories(ae::test::TmpRoot());
  ::mkdir(dir.c_str(), 0755);
  return dir + "/" + name;
}

// A unit quad (vertices 0..3, y = 0 at 0, 1 and y = 1 at 2, 3) with `lc` as
// its lipContact.
std::string WriteQuad(const std::string& name, const nlohmann::json& lc) {
  test::GltfBuilder b;
  const int pos = b.AddVec3(test::QuadPositions());
  const int idx = b.AddIndices(test::QuadIndices());
  b.AddNode(b.AddMesh({test::GltfBuilder::Primitive(pos, idx)}));
  b.model().extras = test::ToValue({{"avatar_eval", {{"lipContact", lc}}}});
  const std::string path = Path(name);
  EXPECT_TRUE(b.Write(path, false));
  return path;
}

nlohmann::json GoodContact() {
  return {{"direction", {0, 1, 0}},
          {"sealGap", 0.5},
          {"openGap", 2.0},
          {"pairs", {{3, 0}}},
          {"influence", {{3, 0, 0, 1.0}, {0, 0, 1, 1.0}, {2, 0, 0, 0.5}}}};
}

TEST(LipContactLoader, ReadsTheDeclarationAndTheDecoderAppliesIt) {
  const Avatar a = LoadAvatar(WriteQuad("good.gltf", GoodContact()));
  ASSERT_TRUE(a.lip_contact.has_value());
  const LipContact& lc = *a.lip_contact;
  ASSERT_EQ(lc.pairs.size(), 1u);
  EXPECT_EQ(lc.pairs[0][0], 3u);
  EXPECT_EQ(lc.pairs[0][1], 0u);
  EXPECT_EQ(lc.direction, glm::vec3(0, 1, 0));
  EXPECT_EQ(lc.seal_gap, 0.5f);
  EXPECT_EQ(lc.open_gap, 2.0f);
  ASSERT_EQ(lc.influence.size(), 3u);
  EXPECT_EQ(lc.influence[2].vertex, 2u);
  EXPECT_EQ(lc.influence[2].side, 0);
  EXPECT_EQ(lc.influence[2].weight, 0.5f);
  // The rest gap 1 lies between the seal and open gaps: the neutral face is
  // already corrected to f(1).
  const Frame f = Decoder(a).Decode(std::vector<float>{});
  EXPECT_NEAR(f.positions[3].y - f.positions[0].y, LipContactTargetGap(1.0, 0.5, 2.0), 1e-6);
  EXPECT_EQ(f.positions[1], a.positions[1]);  // not influenced
}

TEST(LipContactLoader, WithoutTheDeclarationThereIsNone) {
  test::GltfBuilder b;
  const int pos = b.AddVec3(test::QuadPositions());
  b.AddNode(b.AddMesh({test::GltfBuilder::Primitive(pos, b.AddIndices(test::QuadIndices()))}));
  ASSERT_TRUE(b.Write(Path("none.gltf"), false));
  EXPECT_FALSE(LoadAvatar(Path("none.gltf")).lip_contact.has_value());
}

std::string LoadError(const std::string& path) {
  try {
    LoadAvatar(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without error";
  return "";
}

TEST(LipContactLoader, BadDeclarationsAreOneLineErrorsNamingTheField) {
  struct Case {
    const char* name;
    nlohmann::json lc;
    const char* expect;
  };
  std::vector<Case> cases;
  auto with = [](const char* key, nlohmann::json v) {
    nlohmann::json j = GoodContact();
    j[key] = std::move(v);
    return j;
  };
  cases.push_back({"vertex.gltf", with("pairs", {{3, 0}, {1, 99999}}),
                   "vertex.gltf: extras.avatar_eval.lipContact.pairs[1][1]: vertex 99999 outside "
                   "[0, 4)"});
  cases.push_back(
      {"same.gltf", with("pairs", {{2, 2}}),
       "extras.avatar_eval.lipContact.pairs[0]: upper and lower are the same vertex 2"});
  cases.push_back(
      {"weight.gltf", with("influence", {{3, 0, 0, 1.5}}),
       "extras.avatar_eval.lipContact.influence[0][3]: weight 1.500000 outside [0, 1]"});
  cases.push_back({"nan.gltf", with("influence", {{3, 0, 0, "x"}}),
                   "extras.avatar_eval.lipContact.influence[0][3] \"x\": not a finite number"});
  cases.push_back({"pair.gltf", with("influence", {{3, 1, 0, 1.0}}),
                   "extras.avatar_eval.lipContact.influence[0][1]: pair 1 outside [0, 1)"});
  cases.push_back({"side.gltf", with("influence", {{3, 0, 2, 1.0}}),
                   "extras.avatar_eval.lipContact.influence[0][2]: side (0 upper, 1 lower) 2 "
                   "outside [0, 2)"});
  cases.push_back({"ivertex.gltf", with("influence", {{-1, 0, 0, 1.0}}),
                   "extras.avatar_eval.lipContact.influence[0][0]: vertex -1 outside [0, 4)"});
  cases.push_back({"gaps.gltf", with("openGap", 0.5),
                   "extras.avatar_eval.lipContact.openGap 0.500000: must be greater than sealGap "
                   "0.500000"});
  cases.push_back({"negative.gltf", with("sealGap", -0.001),
                   "extras.avatar_eval.lipContact.sealGap -0.001000: must be >= 0"});
  cases.push_back({"direction.gltf", with("direction", {0, 2, 0}),
                   "extras.avatar_eval.lipContact.direction [0,2,0]: length 2.000000, expected a "
                   "unit vector"});
  nlohmann::json no_pairs = GoodContact();
  no_pairs.erase("pairs");
  cases.push_back({"nopairs.gltf", no_pairs,
                   "extras.avatar_eval.lipContact.pairs: missing, not an array or empty"});
  nlohmann::json no_seal = GoodContact();
  no_seal.erase("sealGap");
  cases.push_back({"noseal.gltf", no_seal, "extras.avatar_eval.lipContact.sealGap: missing"});
  for (const Case& c : cases) {
    const std::string msg = LoadError(WriteQuad(c.name, c.lc));
    EXPECT_CONTAINS(msg, c.expect);
  }
}

}  // namespace
}  // namespace ae
