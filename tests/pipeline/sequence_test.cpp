#include "pipeline/io/sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "tests/test_dirs.h"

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
  fs::create_directories(ae::test::TmpRoot());
  const std::string path = (fs::path(ae::test::TmpRoot()) / name).string();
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

// A JSON export as a tool writes it (text, not our writer): names in another
// order and spelling, one the avatar lacks, one avatar coefficient missing.
std::string WriteText(const std::string& name, const std::string& text) {
  fs::create_directories(ae::test::TmpRoot());
  const std::string path = (fs::path(ae::test::TmpRoot()) / name).string();
  std::ofstream(path) << text;
  return path;
}

const char* kExport =
    "{\"exportFps\": 50, \"numPoses\": 3, \"numFrames\": 3,"
    " \"facsNames\": [\"EyeBlink_L\", \"HeadYaw\", \"JawOpen\"],"
    " \"weightMat\": [[1, 9, 0], [0.5, 9, 0.25], [0, 9, 1]]}";

TEST(Sequence, NamedColumnsMapOntoTheAvatar) {
  const std::string p = WriteText("named.json", kExport);
  try {
    LoadAvatarSequence(p, ThreeCoefficientAvatar(), {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("1 columns that avatar test.gltf does not have: HeadYaw"),
              std::string::npos)
        << e.what();
  }
  SequenceOptions o;
  o.ignore_unknown = true;
  const AvatarSequence s = LoadAvatarSequence(p, ThreeCoefficientAvatar(), o);
  EXPECT_TRUE(s.named);
  EXPECT_TRUE(s.fps_from_file);
  EXPECT_EQ(s.fps, 50.0);
  // Avatar order: jawOpen, mouthClose (missing: 0), eyeBlinkLeft.
  EXPECT_EQ(s.seq.data, (std::vector<float>{0, 0, 1, 0.25f, 0, 0.5f, 1, 0, 0}));
  EXPECT_EQ(s.Warning(), p + ": 1 avatar coefficients not in the file are 0 (mouthClose); ignored "
                             "1 columns the avatar lacks (HeadYaw)");
}

TEST(Sequence, ResamplesToTheScoringRate) {
  SequenceOptions o;
  o.ignore_unknown = true;
  AvatarSequence s = LoadAvatarSequence(WriteText("r.json", kExport), ThreeCoefficientAvatar(), o);
  EXPECT_FALSE(ResampleSequence(&s, 50));  // already at 50 Hz
  EXPECT_EQ(s.seq.rows(), 3u);
  EXPECT_TRUE(ResampleSequence(&s, 100));
  EXPECT_EQ(s.resampled_from, 50.0);
  ASSERT_EQ(s.seq.rows(), 6u);  // 3 frames at 50 Hz = 60 ms = 6 frames at 100 Hz
  // jawOpen: 0, 0.25, 1 at 0, 20, 40 ms -> 0, 0.125, 0.25, 0.625, 1, 1 (held).
  const float expected[] = {0, 0.125f, 0.25f, 0.625f, 1, 1};
  for (size_t k = 0; k < 6; ++k) EXPECT_EQ(s.seq.data[k * 3], expected[k]) << k;
}

TEST(Sequence, FileWithoutRateUsesTheOption) {
  const std::string p = WriteSeq("rate.npy", {2, 3}, {0, 1, 0.5f, 0.25f, 0, 1});
  SequenceOptions o;
  o.fps = 30;
  const AvatarSequence s = LoadAvatarSequence(p, ThreeCoefficientAvatar(), o);
  EXPECT_FALSE(s.fps_from_file);
  EXPECT_FALSE(s.named);
  EXPECT_EQ(s.fps, 30.0);
  EXPECT_EQ(s.Warning(), "");
  o.fps = 0;
  EXPECT_THROW(LoadAvatarSequence(p, ThreeCoefficientAvatar(), o), Error);
}

}  // namespace
}  // namespace ae
