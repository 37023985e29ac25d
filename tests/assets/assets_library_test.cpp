// ae_assets: built-in names, path resolution and the expression sampler.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/builtin.h"
#include "assets/expression_sampler.h"
#include "decoder/error.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

TEST(Builtin, NamesInOrder) {
  EXPECT_EQ(BuiltinAvatarNames(), (std::vector<std::string>{"amara", "kenji", "lukas"}));
}

TEST(Builtin, ResolvesBuiltinsAndPaths) {
  const std::string p = ResolveAvatar("kenji");
  EXPECT_EQ(std::filesystem::path(p).filename(), "kenji.gltf");
  EXPECT_TRUE(std::filesystem::is_regular_file(p));
  EXPECT_EQ(ResolveAvatar(p), p);  // an existing path is returned as is
}

TEST(Builtin, UnknownNameListsTheBuiltins) {
  try {
    ResolveAvatar("no_such_avatar");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    const std::string m = e.what();
    EXPECT_NE(m.find("no_such_avatar"), std::string::npos) << m;
    EXPECT_NE(m.find("amara, kenji, lukas"), std::string::npos) << m;
  }
}

TEST(Builtin, MissingGeneratedFilesSayWhatToBuild) {
  const std::string empty = ae::test::TmpRoot() + "/empty_asset_dir";
  std::filesystem::create_directories(empty);
  ASSERT_EQ(setenv("AVATAR_EVAL_ASSET_DIR", empty.c_str(), 1), 0);
  EXPECT_EQ(AssetDir(), empty);
  try {
    ResolveAvatar("amara");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find("`avatars` target"), std::string::npos) << e.what();
  }
  unsetenv("AVATAR_EVAL_ASSET_DIR");
  EXPECT_EQ(AssetDir(), AE_ASSET_DIR);
}

TEST(ExpressionSampler, UniformIsTheTop53BitsOfMt19937_64) {
  // 14514284786278117030 is the first output of std::mt19937_64 seeded 5489
  // (the standard's default seed).
  ExpressionSampler s(5489);
  EXPECT_EQ(s.Uniform(), static_cast<double>(14514284786278117030ull >> 11) / 9007199254740992.0);
}

TEST(ExpressionSampler, NormalIsBoxMullerOnTwoUniforms) {
  // std::mt19937_64's outputs are fixed by the standard; the mapping is ours.
  std::mt19937_64 e(5489);
  const double u1 = static_cast<double>(e() >> 11) / 9007199254740992.0;
  const double u2 = static_cast<double>(e() >> 11) / 9007199254740992.0;
  ExpressionSampler s(5489);
  EXPECT_EQ(s.Normal(),
            std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(6.283185307179586476925 * u2));
  double sum = 0, sum2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double g = s.Normal();
    sum += g;
    sum2 += g * g;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

TEST(ExpressionSampler, DeterministicForASeed) {
  ExpressionSampler a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 50; ++i) {
    const std::vector<float> x = a.Next(), y = b.Next(), z = c.Next();
    EXPECT_EQ(x, y);
    differs = differs || x != z;
  }
  EXPECT_TRUE(differs);
}

TEST(ExpressionSampler, PlausibleSparseAndInRange) {
  ExpressionSampler s(7);
  const int n = 2000;
  int nonzero = 0, blinks = 0, open = 0, smiles = 0, gaze = 0;
  for (int i = 0; i < n; ++i) {
    const std::vector<float> w = s.Next();
    ASSERT_EQ(w.size(), 52u);
    for (float v : w) {
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 1.0f);
      nonzero += v > 0.0f;
    }
    using namespace assets;  // NOLINT
    blinks += w[kEyeBlinkLeft] > 0.5f && w[kEyeBlinkRight] > 0.5f;
    open += w[kJawOpen] > 0.2f;
    smiles += w[kMouthSmileLeft] > 0.2f && w[kMouthSmileRight] > 0.2f;
    gaze += w[kEyeLookUpLeft] > 0.0f || w[kEyeLookDownLeft] > 0.0f;
    // Conjugate gaze: both eyes turn the same way.
    EXPECT_EQ(w[kEyeLookOutLeft] > 0.0f, w[kEyeLookInRight] > 0.0f);
  }
  EXPECT_LT(nonzero / static_cast<double>(n), 16.0);  // mostly sparse
  EXPECT_GT(blinks, n / 20);
  EXPECT_GT(open, n / 10);
  EXPECT_GT(smiles, n / 10);
  EXPECT_GT(gaze, n / 2);
}

}  // namespace
}  // namespace ae
