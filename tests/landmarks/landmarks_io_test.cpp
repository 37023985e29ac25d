// Landmarks .npy + sidecar output and round trip.
#include "landmarks/landmarks.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

Landmarks Example() {
  Landmarks lm;
  lm.Resize(3, 4);
  for (int t = 0; t < 3; ++t) {
    if (t == 1) continue;  // frame 1: face not found
    for (int i = 0; i < 4; ++i) {
      lm.frame_xy(t)[2 * i] = 100.5f + t + 0.25f * i;
      lm.frame_xy(t)[2 * i + 1] = 200.5f - i;
      lm.frame_visibility(t)[i] = (i + t) % 2;
    }
    lm.found[t] = 1;
  }
  return lm;
}

TEST(LandmarksIoTest, ResizeIsMissingNotZero) {
  Landmarks lm;
  lm.Resize(2, 3);
  EXPECT_TRUE(std::isnan(lm.x(1, 2)));
  EXPECT_EQ(lm.found[0], 0);
  lm.frame_xy(0)[0] = 1;
  lm.found[0] = 1;
  lm.SetMissing(0);
  EXPECT_TRUE(std::isnan(lm.x(0, 0)));
  EXPECT_EQ(lm.found[0], 0);
}

TEST(LandmarksIoTest, RoundTripAndSidecar) {
  const std::string dir = test::FreshTmpDir("io_roundtrip");
  const Landmarks lm = Example();
  LandmarksInfo info;
  info.detector = "haar+kazemi";
  info.model_hash = "0123456789abcdef";
  info.source = "test";
  WriteLandmarks(dir + "/LMK", lm, info);

  const NpyArray pts = ReadNpy(dir + "/LMK.npy");
  EXPECT_EQ(pts.shape, (std::vector<size_t>{3, 4, 2}));
  EXPECT_EQ(pts.data[2], lm.xy[2]);

  std::ifstream f(dir + "/LMK.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["schema"], "avatar-eval/landmarks");
  EXPECT_EQ(j["image_width"], 960);
  EXPECT_EQ(j["image_height"], 640);
  EXPECT_EQ(j["frames_found"], 2);
  EXPECT_EQ(j["detector"], "haar+kazemi");
  EXPECT_EQ(j["model_hash"], "0123456789abcdef");
  EXPECT_EQ(j["scheme"], "avatar-eval-100");

  LandmarksInfo back_info;
  const Landmarks back = ReadLandmarks(dir + "/LMK", &back_info);
  EXPECT_EQ(back.frames, 3);
  EXPECT_EQ(back.points, 4);
  EXPECT_EQ(back.visibility, lm.visibility);
  EXPECT_EQ(back.found, lm.found);
  for (size_t k = 0; k < lm.xy.size(); ++k) {
    if (std::isnan(lm.xy[k]))
      EXPECT_TRUE(std::isnan(back.xy[k]));
    else
      EXPECT_EQ(back.xy[k], lm.xy[k]);
  }
  EXPECT_EQ(back_info.model_hash, info.model_hash);
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
}

TEST(LandmarksIoTest, FailedWriteLeavesNothing) {
  const std::string dir = test::FreshTmpDir("io_fail");
  // A folder where the .json should go makes the last rename fail.
  fs::create_directories(dir + "/LMK.json/blocker");
  EXPECT_THROW(WriteLandmarks(dir + "/LMK", Example(), LandmarksInfo{}), Error);
  for (const char* f : {"/LMK.npy", "/LMK_visibility.npy", "/LMK_found.npy", "/LMK.npy.partial",
                        "/LMK_visibility.npy.partial", "/LMK.json.partial"})
    EXPECT_FALSE(fs::exists(dir + f)) << f;
}

TEST(LandmarksIoTest, ShapeMismatchIsAnInputError) {
  const std::string dir = test::FreshTmpDir("io_mismatch");
  WriteLandmarks(dir + "/LMK", Example(), LandmarksInfo{});
  std::vector<float> other(2 * 4 * 2, 1.0f);
  WriteNpy(dir + "/LMK.npy", {2, 4, 2}, other.data());
  try {
    ReadLandmarks(dir + "/LMK");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("LMK.npy: shape"), std::string::npos) << e.what();
  }
}

TEST(LandmarksIoTest, SidecarFieldsOfTheWrongTypeAreInputErrors) {
  const std::string dir = test::FreshTmpDir("io_types");
  LandmarksInfo info;
  WriteLandmarks(dir + "/LMK", Example(), info);
  const std::string side = dir + "/LMK.json";
  nlohmann::json good;
  std::ifstream(side) >> good;
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, nlohmann::json>>{{"frames", "3"},
                                                           {"points", 4.5},
                                                           {"frames", -1},
                                                           {"scheme", 7},
                                                           {"schema", nullptr},
                                                           {"scheme_version", "1"},
                                                           {"image_width", 1e12}}) {
    nlohmann::json bad = good;
    bad[key] = value;
    std::ofstream(side) << bad.dump();
    try {
      ReadLandmarks(dir + "/LMK", &info);
      ADD_FAILURE() << key << " = " << value.dump() << " was read";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
      EXPECT_NE(std::string(e.what()).find(side), std::string::npos) << e.what();
    }
  }
  std::ofstream(side) << "[1, 2]";
  EXPECT_THROW(ReadLandmarks(dir + "/LMK"), Error);
}

}  // namespace
}  // namespace ae
