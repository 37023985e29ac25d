// Metrics per the landmark scheme's own regions through every stage: a
// scheme that splits avatar-eval-100 into brow_l, brow_r, eye_l, eye_r,
// nose, lips_outer, lips_inner, jaw, with an anchors sidecar for amara (her
// own anchors written back as triangle + barycentric), scores per custom
// region through the binary (oracle); the table, merge, check and
// worst-frames follow the results' region list. The cases that score
// (SchemeRegionsCli.*) load the avatar several times: slow label.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/anchors.h"
#include "landmarks/scheme.h"
#include "metrics/frame_record.h"
#include "metrics/results_io.h"
#include "pipeline/reports/worst_frames_job.h"
#include "pipeline/scoring/frame_landmarks.h"
#include "tests/pipeline/cli_run.h"
#include "tests/pipeline/scheme_regions_util.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::kAmara;
using test::kSplit;
using test::ReadJson;
using test::Synthetic;
using test::WithAll;
using test::WriteSplitScheme;
using test::WriteSynthetic;

TEST(SchemeRegions, MetricRegionsOfASplitScheme) {
  const std::string dir = test::FreshTmpDir("regions_split");
  WriteSplitScheme(dir);
  const LandmarkScheme s = LoadLandmarkScheme(dir + "/split.json");
  EXPECT_EQ(s.regions, kSplit);
  const LandmarkRegions r = MetricRegionsOf(s);
  EXPECT_EQ(r.names, WithAll(kSplit));
  ASSERT_EQ(r.indices.size(), 9u);
  EXPECT_EQ(r.indices[0].size(), 9u);   // brow_left_0..8
  EXPECT_EQ(r.indices[6].size(), 16u);  // mouth_inner_*
  EXPECT_EQ(r.indices[8].size(), 100u);
  EXPECT_EQ(r.inner_lip_pairs.size(), 7u);
  EXPECT_EQ(r.opening_reference, s.Indices("nose"));
  // The anchors sidecar places it on amara like her own anchors.
  LoadOptions lo;
  lo.load_images = false;
  lo.load_texture_basis = false;
  Avatar amara = LoadAvatar(kAmara, lo);
  const std::vector<LandmarkAnchor> own = amara.landmarks;
  AnchorOptions o;
  o.anchors = dir + "/split.anchors.json";
  const AvatarLandmarks lm = ApplyAvatarLandmarks(kAmara, o, &amara);
  EXPECT_EQ(lm.scheme.name, "avatar-eval-100-split");
  ASSERT_EQ(amara.landmarks.size(), own.size());
  for (size_t i = 0; i < own.size(); ++i) {
    EXPECT_EQ(amara.landmarks[i].triangle, own[i].triangle) << i;
    EXPECT_EQ(amara.landmarks[i].barycentric, own[i].barycentric) << i;
  }
}

TEST(SchemeRegions, WorstFramesTakesARegionOfTheResults) {
  const std::string dir = test::FreshTmpDir("regions_worst");
  WorstFramesOptions o;
  o.results = WriteSynthetic(Synthetic(WithAll(kSplit), "m"), dir + "/c");
  o.out = dir + "/g.png";
  o.n = 2;
  o.metric = "lips_inner";
  const std::vector<WorstFrame> w = SelectWorstFrames(o);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].frame, 9);
  EXPECT_EQ(w[0].error, 7.0 * 10.0);  // k = 6: 2 * 7 * 10 px^2 over 2 landmarks
  o.metric = "mouth";
  try {
    SelectWorstFrames(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
    EXPECT_EQ(std::string(e.what()),
              "--metric = 'mouth': not a region of " + o.results +
                  " ([brow_l, brow_r, eye_l, eye_r, nose, lips_outer, lips_inner, jaw, all])");
  }
}

// ---- through the binary (slow label) ----

const std::string kGt = std::string(AE_ASSET_DIR) + "/demo/gt/amara_descriptive.npy";
const std::string kPred =
    std::string(AE_ASSET_DIR) + "/demo/predictions/noise_0.05/amara_descriptive.npy";
const std::string kFlags = " --detector oracle --bootstrap 0 --no-cache --threads 2";

test::CliRun Score(const std::string& dir, const std::string& pred, const std::string& frames,
                   const std::string& out, bool split = true) {
  return test::RunCli("score --avatar amara" +
                      (split ? " --anchors " + dir + "/split.anchors.json" : std::string()) +
                      " --gt " + kGt + " --pred " + pred + " --frames " + frames + kFlags +
                      " --out " + dir + "/" + out);
}

TEST(SchemeRegionsCli, GtAgainstItselfIsExactlyZeroInEveryCustomRegion) {
  const std::string dir = test::FreshTmpDir("regions_self");
  WriteSplitScheme(dir);
  test::CliRun run = Score(dir, kGt, "50:90", "self");  // closures 50-60, 73-81
  ASSERT_EQ(run.code, 0) << run.err;
  json r = ReadJson(dir + "/self/results.json");
  EXPECT_EQ(r["settings"]["scheme"], "avatar-eval-100-split");
  EXPECT_EQ(r["settings"]["regions"], json(kSplit));
  EXPECT_EQ(r["settings"]["lip_closure"], "measured");
  const json& m = r["pooled"]["metrics"];
  for (const std::string& region : WithAll(kSplit)) {
    EXPECT_EQ(m[region + ".mse_px2"]["value"], 0.0) << region;
    EXPECT_EQ(m[region + ".mean_dist_px"]["value"], 0.0) << region;
  }
  EXPECT_FALSE(m.contains("mouth.mse_px2"));
  EXPECT_EQ(m["lip_closure.f1"]["value"], 1.0);
  EXPECT_EQ(m["lip_closure.event_f1"]["value"], 1.0);
  EXPECT_GT(m["lip_closure.gt_closed_frames"]["value"].get<double>(), 0.0);
  EXPECT_NE(run.out.find("| amara_descriptive | 0 | 0 | 0 | 0 | 0 | 0 | 0 | 0 | 0 | 1 |"),
            std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("\nlips_inner "), std::string::npos) << run.out;

  // Without inner-lip pairs: no closure, and it says so.
  const std::string nolips = dir + "/nolips";
  fs::create_directories(nolips);
  WriteSplitScheme(nolips, false);
  run = Score(nolips, kGt, "50:60", "self");
  ASSERT_EQ(run.code, 0) << run.err;
  r = ReadJson(nolips + "/self/results.json");
  EXPECT_EQ(r["settings"]["lip_closure"],
            "not measured: scheme avatar-eval-100-split-nolips has no inner-lip pairs");
  EXPECT_EQ(r["pooled"]["metrics"]["lips_inner.mse_px2"]["value"], 0.0);
  EXPECT_TRUE(r["pooled"]["metrics"]["lip_closure.f1"]["value"].is_null());
  EXPECT_NE(run.out.find("lip closure: not measured (scheme avatar-eval-100-split-nolips has no "
                         "inner-lip pairs"),
            std::string::npos)
      << run.out;
}

TEST(SchemeRegionsCli, CustomRegionsSplitTheFiveRegionRun) {
  const std::string dir = test::FreshTmpDir("regions_split_run");
  WriteSplitScheme(dir);
  test::CliRun run = Score(dir, kPred, "100:140", "split");  // GT closed 114-121
  ASSERT_EQ(run.code, 0) << run.err;
  run = Score(dir, kPred, "100:140", "five", false);
  ASSERT_EQ(run.code, 0) << run.err;
  const Results split = ReadResults(dir + "/split/results.json");
  const Results five = ReadResults(dir + "/five/results.json");
  ASSERT_EQ(split.settings.summary.regions, WithAll(kSplit));
  ASSERT_EQ(five.settings.summary.regions, PaperRegionsWithAll());
  // Per frame: counts exactly, squared-error sums to 1e-9 relative.
  const auto near = [](double a, double b) {
    return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b));
  };
  const std::vector<std::pair<std::string, std::vector<int>>> parts = {
      {"eyebrows", {0, 1}}, {"eyes", {2, 3}}, {"nose", {4}},
      {"mouth", {5, 6}},    {"jaw", {7}},     {"all", {8}}};
  const std::vector<FrameRecord>& sf = split.sequences[0].frames;
  const std::vector<FrameRecord>& ff = five.sequences[0].frames;
  ASSERT_EQ(sf.size(), 40u);
  ASSERT_EQ(ff.size(), 40u);
  double mouth_sum = 0;
  for (size_t t = 0; t < ff.size(); ++t)
    for (size_t k = 0; k < parts.size(); ++k) {
      double sq = 0, dist = 0;
      int count = 0, excluded = 0;
      for (int c : parts[k].second) {
        sq += sf[t].sq_px2[c];
        dist += sf[t].dist_px[c];
        count += sf[t].count[c];
        excluded += sf[t].excluded[c];
      }
      EXPECT_EQ(count, ff[t].count[k]) << parts[k].first << " frame " << t;
      EXPECT_EQ(excluded, ff[t].excluded[k]) << parts[k].first << " frame " << t;
      EXPECT_TRUE(near(sq, ff[t].sq_px2[k])) << parts[k].first << " frame " << t;
      EXPECT_TRUE(near(dist, ff[t].dist_px[k])) << parts[k].first << " frame " << t;
      if (parts[k].first == "mouth") mouth_sum += ff[t].sq_px2[k];
    }
  EXPECT_GT(mouth_sum, 0.0);
  // Pooled: "all" and closure are the same numbers; the split regions pool
  // to the paper's.
  const json js = ReadJson(dir + "/split/results.json")["pooled"]["metrics"];
  const json jf = ReadJson(dir + "/five/results.json")["pooled"]["metrics"];
  for (const char* name :
       {"all.mse_px2", "all.excluded", "lip_closure.f1", "lip_closure.gt_closed_frames",
        "lip_closure.pred_closed_frames", "geometry.mve_mm", "nose.mse_px2", "jaw.rmse_px"})
    EXPECT_EQ(js[name], jf[name]) << name;
  EXPECT_GT(jf["lip_closure.gt_closed_frames"]["value"].get<double>(), 0.0);

  // The table shows the custom columns.
  run = test::RunCli("table --no-ci " + dir + "/split/results.json");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.out.substr(0, run.out.find('\n')),
            "|  | brow l (px\u00b2) | brow r (px\u00b2) | eye l (px\u00b2) | eye r (px\u00b2) | "
            "nose (px\u00b2) | lips outer (px\u00b2) | lips inner (px\u00b2) | jaw (px\u00b2) | "
            "all (px\u00b2) | lip closure F1 |");
  // check: another scheme (its regions, and the avatar hash, which covers the
  // scheme file) is not the same evaluation (exit 2, both named); allowed,
  // the regions both have (nose, jaw, all) compare equal.
  run = test::RunCli("check --baseline " + dir + "/five/results.json --results " + dir +
                     "/split/results.json");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.err.find("differs in avatar-hash (1 sequence), scheme"), std::string::npos)
      << run.err;
  EXPECT_NE(run.out.find("settings.regions"), std::string::npos) << run.out;
  run = test::RunCli("check --baseline " + dir + "/five/results.json --results " + dir +
                     "/split/results.json --allow avatar-hash,scheme");
  EXPECT_EQ(run.code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find(" 0 regressed, 0 missing"), std::string::npos) << run.out;
}

TEST(SchemeRegionsCli, ShardsOfCustomRegionsMergeAndFiveRegionsDoNot) {
  const std::string dir = test::FreshTmpDir("regions_merge_cli");
  WriteSplitScheme(dir);
  for (const auto& [frames, out] : {std::pair<const char*, const char*>{"100:110", "a"},
                                    {"110:120", "b"},
                                    {"100:120", "whole"}}) {
    const test::CliRun run = Score(dir, kPred, frames, out);
    ASSERT_EQ(run.code, 0) << run.err;
  }
  test::CliRun run = test::RunCli("merge --out " + dir + "/ab " + dir + "/a/results.json " + dir +
                                  "/b/results.json");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(test::ReadWholeFile(dir + "/ab/results.json"),
            test::ReadWholeFile(dir + "/whole/results.json"));
  for (const char* a : {"landmark_sq_px2", "landmark_counts"})
    EXPECT_EQ(test::ReadWholeFile(dir + "/ab/amara_descriptive." + a + ".npy"),
              test::ReadWholeFile(dir + "/whole/amara_descriptive." + a + ".npy"))
        << a;
  ASSERT_EQ(Score(dir, kPred, "110:120", "five", false).code, 0);
  run = test::RunCli("merge --out " + dir + "/bad " + dir + "/a/results.json " + dir +
                     "/five/results.json");
  EXPECT_EQ(run.code, 3);
  EXPECT_EQ(run.err, "avatar-eval: error: merge: " + dir +
                         "/five/results.json has the regions [eyebrows, eyes, nose, mouth, jaw, "
                         "all], " +
                         dir +
                         "/a/results.json has [brow_l, brow_r, eye_l, eye_r, nose, lips_outer, "
                         "lips_inner, jaw, all]: results of different region lists do not merge\n");
  EXPECT_FALSE(fs::exists(dir + "/bad"));
  // worst-frames draws a custom region's worst frame.
  run = test::RunCli("worst-frames --results " + dir +
                     "/ab/results.json --metric lips_inner "
                     "--n 1 --scale 0.2 --threads 2 --out " +
                     dir + "/worst.png");
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.out.substr(0, run.out.find('\t')), "amara_descriptive");
  EXPECT_TRUE(fs::is_regular_file(dir + "/worst.png"));
}

}  // namespace
}  // namespace ae
