// results.json and its per-frame arrays with the landmark scheme's own
// regions: the list is recorded when it is not the paper's five, read back
// exactly, and results of different lists do not merge.
#include "metrics/results_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "metrics_test_util.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

using nlohmann::json;

std::string TmpDir(const std::string& name) { return test::FreshTmpDir("results_io_" + name); }

// Frames [begin, end) of records with `regions` regions: region r of frame
// t counts r + 1 landmarks with squared error (t + 1) (r + 1) px^2 each,
// so its MSE over frames 0..11 is 78 (r + 1) / 12 px^2.
SequenceScore Sequence(const std::string& id, long begin, long end, int regions) {
  SequenceScore s;
  s.id = id;
  s.subject = "tiny";
  s.task = "test";
  s.begin = begin;
  s.end = end;
  s.dynamics = UpperFaceDynamics({0, 1});
  for (long t = begin; t < end; ++t) {
    FrameRecord f;
    f.ResizeRegions(regions);
    for (int r = 0; r < regions; ++r) {
      f.count[r] = r + 1;
      f.excluded[r] = t % 2;
      f.sq_px2[r] = static_cast<double>((t + 1) * (r + 1) * (r + 1));
      f.dist_px[r] = 0.5 * static_cast<double>(r + 1);
    }
    f.gt_found = f.pred_found = 1;
    f.gt_closed = t % 3 == 0;
    f.pred_closed = t % 4 == 0;
    f.gt_lip_gap_px = 1.5f;
    f.pred_lip_gap_px = 2.5f;
    s.frames.push_back(f);
    const std::vector<glm::vec3> rest(2, glm::vec3(0)), moved(2, glm::vec3(0, 0, 1e-3f * t));
    s.dynamics.AddFrame(rest, moved, rest);
  }
  return s;
}

Results Make(const std::vector<std::string>& regions, long begin = 0, long end = 12) {
  Results r;
  r.model = "m";
  r.settings.detector = "oracle";
  r.settings.detector_id = "oracle";
  r.settings.scheme = "mine";
  r.settings.summary.bootstrap.resamples = 20;
  r.settings.summary.bootstrap.block_frames = 4;
  r.settings.summary.regions = regions;
  r.sequences.push_back(Sequence("seq", begin, end, static_cast<int>(regions.size())));
  SequenceSource src;
  src.avatar = "tiny";
  src.gt = "gt.npy";
  src.pred = "pred.npy";
  r.sources.push_back(src);
  return r;
}

std::string Write(const Results& r, const std::string& dir) {
  WriteResults(r, {"test", ""}, [&](const std::string& name) { return dir + "/" + name; });
  return dir + "/results.json";
}

json ReadJson(const std::string& path) {
  std::ifstream f(path);
  return json::parse(f);
}

const std::vector<std::string> kCustom = {"brow_l", "brow_r", "lips_inner", "all"};

TEST(ResultsIo, CustomRegionsAreRecordedAndReadBackExactly) {
  const std::string dir = TmpDir("custom");
  const Results r = Make(kCustom);
  const std::string path = Write(r, dir);
  const json doc = ReadJson(path);
  EXPECT_EQ(doc["settings"]["regions"], json({"brow_l", "brow_r", "lips_inner"}));
  const json& m = doc["pooled"]["metrics"];
  for (const std::string& region : kCustom)
    for (const char* stat : {".mse_px2", ".rmse_px", ".mean_dist_px", ".excluded"})
      EXPECT_TRUE(m.contains(region + stat)) << region << stat;
  EXPECT_FALSE(m.contains("mouth.mse_px2"));
  EXPECT_EQ(m["brow_r.mse_px2"]["value"], 2.0 * 78.0 / 12.0);
  EXPECT_TRUE(doc["sequences"][0]["metrics"].contains("lips_inner.excluded"));
  EXPECT_TRUE(doc["groups"]["task"]["test"]["metrics"].contains("brow_l.rmse_px"));
  std::vector<size_t> shape;
  ReadNpyF64(dir + "/seq.landmark_sq_px2.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{12, 4}));
  ReadNpyI64(dir + "/seq.landmark_counts.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{12, 2, 4}));

  const Results back = ReadResults(path);
  EXPECT_EQ(back.settings.summary.regions, kCustom);
  ASSERT_EQ(back.sequences.size(), 1u);
  for (size_t t = 0; t < 12; ++t) {
    const FrameRecord &a = r.sequences[0].frames[t], &b = back.sequences[0].frames[t];
    EXPECT_EQ(a.sq_px2, b.sq_px2) << t;
    EXPECT_EQ(a.dist_px, b.dist_px) << t;
    EXPECT_EQ(a.count, b.count) << t;
    EXPECT_EQ(a.excluded, b.excluded) << t;
  }
  // Written again, the same bytes.
  const std::string again = TmpDir("custom_again");
  Write(back, again);
  EXPECT_EQ(test::ReadWholeFile(path), test::ReadWholeFile(again + "/results.json"));
}

TEST(ResultsIo, ThePapersRegionsRecordNoListAndFilesWithoutOneReadAsThem) {
  const std::string dir = TmpDir("paper");
  const std::string path = Write(Make(PaperRegionsWithAll()), dir);
  const json doc = ReadJson(path);
  EXPECT_FALSE(doc["settings"].contains("regions")) << doc["settings"].dump();
  EXPECT_TRUE(doc["pooled"]["metrics"].contains("jaw.mse_px2"));
  std::vector<size_t> shape;
  ReadNpyF64(dir + "/seq.landmark_dist_px.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{12, 6}));
  EXPECT_EQ(ReadResults(path).settings.summary.regions, PaperRegionsWithAll());
}

TEST(ResultsIo, BadRegionListsAndArraysAreOneLineErrors) {
  const std::string dir = TmpDir("bad");
  const std::string path = Write(Make(kCustom), dir);
  const json good = ReadJson(path);
  const auto error_of = [&](const json& doc) {
    std::ofstream(path) << doc.dump();
    try {
      ReadResults(path);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      return std::string(e.what());
    }
    return std::string();
  };
  json doc = good;
  doc["settings"]["regions"] = {"brow_l", "brow_l", "lips_inner"};
  EXPECT_EQ(error_of(doc), path +
                               ": settings.regions = [\"brow_l\",\"brow_l\",\"lips_inner\"]: "
                               "region 'brow_l' twice (\"all\" is implied, last)");
  doc["settings"]["regions"] = "brow_l";
  EXPECT_EQ(error_of(doc), path + ": settings.regions = \"brow_l\": expected an array");
  // A list that does not match the arrays: their shape is named.
  doc["settings"]["regions"] = {"brow_l", "brow_r"};
  EXPECT_EQ(error_of(doc), dir + "/seq.landmark_sq_px2.npy: shape (12, 4), expected (12, 3)");
  doc["settings"].erase("regions");
  EXPECT_EQ(error_of(doc), dir + "/seq.landmark_sq_px2.npy: shape (12, 4), expected (12, 6)");
  EXPECT_EQ(error_of(good), "");
}

TEST(ResultsIo, MergeRefusesDifferentRegionLists) {
  const Results a = Make(kCustom, 0, 6), b = Make(kCustom, 6, 12);
  const Results merged = MergeResults({a, b});
  EXPECT_EQ(merged.settings.summary.regions, kCustom);
  ASSERT_EQ(merged.sequences.size(), 1u);
  EXPECT_EQ(merged.sequences[0].frames.size(), 12u);
  const Results whole = Make(kCustom);
  for (size_t t = 0; t < 12; ++t)
    EXPECT_EQ(merged.sequences[0].frames[t].sq_px2, whole.sequences[0].frames[t].sq_px2);
  const Results paper = Make(PaperRegionsWithAll(), 6, 12);
  try {
    MergeResults({a, paper});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()),
              "merge: part 2: regions [eyebrows, eyes, nose, mouth, jaw, all] differ from part "
              "1's [brow_l, brow_r, lips_inner, all] (results of one region list merge)");
  }
}

}  // namespace
}  // namespace ae
