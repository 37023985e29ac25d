#include "pipeline/sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "decoder/error.h"
#include "decoder/npy.h"

namespace fs = std::filesystem;

namespace ae {
namespace {

Avatar ThreeCoefficientAvatar() {
  Avatar a;
  a.source = "test.gltf";
  a.coefficient_names = {"jawOpen", "mouthClose", "eyeBlinkLeft"};
  a.targets.resize(3);
  return a;
}

std::string WriteSeq(const std::string& name, std::vector<size_t> shape,
                     const std::vector<float>& data) {
  fs::create_directories(AE_TEST_TMP_DIR);
  const std::string path = (fs::path(AE_TEST_TMP_DIR) / name).string();
  WriteNpy(path, shape, data.data());
  return path;
}

TEST(Sequence, LoadsMatchingSequence) {
  const std::string p = WriteSeq("ok.npy", {2, 3}, {0, 1, 0.5f, 0.25f, 0, 1});
  NpyArray s = LoadSequenceFor(p, ThreeCoefficientAvatar());
  ASSERT_EQ(s.rows(), 2u);
  ASSERT_EQ(s.cols(), 3u);
  EXPECT_EQ(s.data[2], 0.5f);
  EXPECT_EQ(s.data[3], 0.25f);
}

TEST(Sequence, ColumnMismatchNamesBothNumbers) {
  const std::string p = WriteSeq("d4.npy", {1, 4}, {0, 0, 0, 0});
  try {
    LoadSequenceFor(p, ThreeCoefficientAvatar());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    const std::string m = e.what();
    EXPECT_NE(m.find("d4.npy"), std::string::npos) << m;
    EXPECT_NE(m.find("4 columns"), std::string::npos) << m;
    EXPECT_NE(m.find("has 3 coefficients"), std::string::npos) << m;
  }
}

TEST(Sequence, NonFiniteValueNamesFrameAndColumn) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::string p = WriteSeq("nan.npy", {2, 3}, {0, 0, 0, 0, nan, 0});
  try {
    LoadSequenceFor(p, ThreeCoefficientAvatar());
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("frame 1, column 1 (mouthClose)"), std::string::npos) << m;
  }
}

TEST(Sequence, ParsesSettingsAndRejectsBadOnes) {
  const Avatar a = ThreeCoefficientAvatar();
  auto [index, value] = ParseCoefficientSetting("mouthClose=0.75", a);
  EXPECT_EQ(index, 1);
  EXPECT_EQ(value, 0.75f);
  for (const char* bad : {"jawOpen", "=1", "nope=1", "jawOpen=", "jawOpen=x", "jawOpen=nan"}) {
    try {
      ParseCoefficientSetting(bad, a);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kUsage);
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ae
