// `landmark-crops` (pipeline/jobs/landmark_crops_job.h): the CNN stages' training
// patches, on a few renders of one built-in avatar.
#include "pipeline/jobs/landmark_crops_job.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

LandmarkCropsOptions Small(const std::string& out) {
  LandmarkCropsOptions o;
  o.set.avatars = {"amara"};
  o.set.frames_per_avatar = 2;
  o.out = out;
  o.quiet = true;
  return o;
}

TEST(LandmarkCrops, WritesPatchesCentredOnTheEstimateDeterministically) {
  const std::string dir = test::FreshTmpDir("landmark_crops");
  const LandmarkCropsResult r = RunLandmarkCropsJob(Small(dir + "/a"));
  ASSERT_EQ(r.renders, 2);
  ASSERT_EQ(r.faces_missed, 0);
  ASSERT_EQ(r.points, 32);  // the mouth of avatar-eval-100
  // 2 renders x 2 (mirror) x (1 + 1 jittered copy) x 32 points.
  ASSERT_EQ(r.patches, 2 * 2 * 2 * 32);
  std::vector<size_t> shape;
  const std::vector<unsigned char> patches = ReadNpyU8(dir + "/a/patches.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{256, 32, 32, 3}));
  const NpyArray offsets = ReadNpy(dir + "/a/offsets.npy");
  const NpyArray initial = ReadNpy(dir + "/a/initial.npy");
  EXPECT_EQ(offsets.shape, (std::vector<size_t>{256, 2}));
  EXPECT_EQ(initial.shape, (std::vector<size_t>{256, 2}));
  const NpyArray points = ReadNpy(dir + "/a/points.npy");
  EXPECT_EQ(points.shape, (std::vector<size_t>{256, 2}));
  const std::vector<int64_t> samples = ReadNpyI64(dir + "/a/samples.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{256, 7}));
  const double half = 16.0;  // offsets are in units of P / 2 px
  int at_estimate = 0;
  for (size_t n = 0; n < 256; ++n) {
    const int64_t* s = &samples[7 * n];
    EXPECT_EQ(s[0], 0);
    EXPECT_TRUE(s[3] == 0 || s[3] == 1);
    EXPECT_TRUE(s[4] == 0 || s[4] == 1);
    EXPECT_EQ(s[5], static_cast<int64_t>(n % 32));
    // The patch is cut at its point (the block's centre is the pixel corner
    // nearest it), and the jittered copy's point is not the estimate.
    const size_t at = n / 64 * 64 + n % 32;  // this point's row at the estimate
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(offsets.data[2 * n + c] * half + std::lround(points.data[2 * n + c]),
                  offsets.data[2 * at + c] * half + std::lround(points.data[2 * at + c]), 1e-3)
          << "the oracle point is the same for every copy, n = " << n;
    }
    if (s[4] != 0) {
      EXPECT_NE(points.data[2 * n], points.data[2 * (n - 32)]);
      continue;
    }
    // A patch at the estimate is centred on the pixel corner nearest it.
    ++at_estimate;
    EXPECT_LE(std::fabs(initial.data[2 * n]) * half, 0.5 + 1e-4);
    EXPECT_LE(std::fabs(initial.data[2 * n + 1]) * half, 0.5 + 1e-4);
    // The cascades are within a patch of the oracle on a near-neutral face.
    EXPECT_LT(std::fabs(offsets.data[2 * n]), 1.0f);
    EXPECT_LT(std::fabs(offsets.data[2 * n + 1]), 1.0f);
  }
  EXPECT_EQ(at_estimate, 128);
  // Patches hold the face, not the zero padding.
  double mean = 0;
  for (unsigned char b : patches) mean += b;
  EXPECT_GT(mean / patches.size(), 40.0);

  RunLandmarkCropsJob(Small(dir + "/b"));
  for (const char* f : {"patches.npy", "offsets.npy", "initial.npy", "points.npy", "samples.npy"})
    EXPECT_EQ(test::ReadWholeFile(dir + "/a/" + f), test::ReadWholeFile(dir + "/b/" + f)) << f;
}

// --cnn-stages N places the patches where the first N installed stages put
// the points: the same renders and patches count, other estimates, recorded.
TEST(LandmarkCrops, PlacesPatchesAfterTheFirstCnnStages) {
  const std::string dir = test::FreshTmpDir("landmark_crops_stages");
  LandmarkCropsOptions o = Small(dir + "/cascades");
  o.jitter_copies = 0;
  RunLandmarkCropsJob(o);
  o.out = dir + "/after1";
  o.cnn_stages = 1;
  const LandmarkCropsResult r = RunLandmarkCropsJob(o);
  ASSERT_EQ(r.patches, 2 * 2 * 32);
  const NpyArray before = ReadNpy(dir + "/cascades/offsets.npy");
  const NpyArray after = ReadNpy(dir + "/after1/offsets.npy");
  ASSERT_EQ(before.shape, after.shape);
  // The offsets to the oracle are from other patch centres, and smaller.
  double sum_before = 0, sum_after = 0;
  for (size_t i = 0; i < before.data.size(); ++i) {
    sum_before += before.data[i] * before.data[i];
    sum_after += after.data[i] * after.data[i];
  }
  EXPECT_NE(before.data, after.data);
  EXPECT_LT(sum_after, sum_before);
  EXPECT_NE(test::ReadWholeFile(dir + "/after1/crops.json").find("\"cnnStages\": 1"),
            std::string::npos);

  o.out = dir + "/after3";
  o.cnn_stages = 3;
  try {
    RunLandmarkCropsJob(o);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
    EXPECT_NE(std::string(e.what()).find("mouth.cnn3.onnx does not exist"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir + "/after3"));
}

TEST(LandmarkCrops, RefusesBadOptionsAndLeavesNoOutput) {
  const std::string dir = test::FreshTmpDir("landmark_crops_bad") + "/out";
  LandmarkCropsOptions o = Small(dir);
  o.patch_size = 31;
  EXPECT_NE(o.Validate().find("--patch-size = 31"), std::string::npos);
  try {
    RunLandmarkCropsJob(o);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
  }
  o = Small(dir);
  o.region = "cheeks";
  try {
    RunLandmarkCropsJob(o);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--region = 'cheeks'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir + "/patches.npy"));
  o = Small(dir);
  o.scale = 9;
  EXPECT_NE(o.Validate().find("--scale = 9"), std::string::npos);
}

}  // namespace
}  // namespace ae
