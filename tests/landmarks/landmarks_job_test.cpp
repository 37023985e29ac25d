// The landmarks, train-landmarks and bench-landmarks jobs end to end (tiny
// settings: this checks plumbing and outputs, not accuracy).
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "landmarks/landmarks.h"
#include "pipeline/jobs/bench_landmarks_job.h"
#include "pipeline/jobs/landmarks_job.h"
#include "pipeline/jobs/train_landmarks_job.h"
#include "render/image_io.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

TEST(LandmarksJobTest, OracleOnASetWritesArraysSidecarAndOverlay) {
  const std::string dir = test::FreshTmpDir("job_oracle");
  LandmarksJobOptions o;
  o.avatar = "amara";
  o.sets = {"jawOpen=0.3"};
  o.detector = "oracle";
  o.out = dir + "/LMK";
  o.overlay_dir = dir + "/overlay";
  const LandmarksJobResult r = RunLandmarksJob(o);
  EXPECT_EQ(r.frames, 1);
  EXPECT_EQ(r.found, 1);
  LandmarksInfo info;
  const Landmarks lm = ReadLandmarks(dir + "/LMK", &info);
  EXPECT_EQ(lm.points, 100);
  EXPECT_EQ(info.detector, "oracle");
  EXPECT_EQ(info.scheme, "avatar-eval-100");
  for (int i = 0; i < 100; ++i) {
    EXPECT_GT(lm.x(0, i), 100.0f);
    EXPECT_LT(lm.x(0, i), 860.0f);
  }
  EXPECT_TRUE(fs::exists(dir + "/overlay/frame_000000.png"));
  const Image overlay = ReadImage(dir + "/overlay/frame_000000.png");
  // The nose tip dot is magenta.
  const int px = static_cast<int>(lm.x(0, 60)), py = static_cast<int>(lm.y(0, 60));
  const float* c = &overlay.rgb[(static_cast<size_t>(py) * overlay.width + px) * 3];
  EXPECT_GT(c[0], 0.9f);
  EXPECT_LT(c[1], 0.1f);
  EXPECT_GT(c[2], 0.9f);
}

// Without overlays the oracle reads no pixels (positions only and a
// visibility scene); the points and flags are those of the rendering path.
TEST(LandmarksJobTest, OracleWithoutOverlaysGivesTheRenderingPathsBytes) {
  const std::string dir = test::FreshTmpDir("job_oracle_geometry");
  LandmarksJobOptions o;
  o.avatar = "kenji";
  // Demo motion, and the random tail of the demo predictions (noise).
  o.coeffs = std::string(AE_ASSET_DIR) + "/demo/predictions/noise_0.10/kenji_conversation.npy";
  o.frames = "600:640";
  o.detector = "oracle";
  o.out = dir + "/geometry";
  RunLandmarksJob(o);
  o.out = dir + "/rendered";
  o.overlay_dir = dir + "/overlay";
  RunLandmarksJob(o);
  for (const char* f : {".npy", "_visibility.npy", "_found.npy"})
    EXPECT_EQ(test::ReadWholeFile(dir + "/geometry" + f),
              test::ReadWholeFile(dir + "/rendered" + f))
        << f;
}

TEST(LandmarksJobTest, BadOptionsAreUsageErrors) {
  LandmarksJobOptions o;
  o.out = "x";
  EXPECT_NE(o.Validate().find("--coeffs, --set or --images"), std::string::npos);
  o.images = "somewhere";
  o.detector = "oracle";
  EXPECT_NE(o.Validate().find("--images"), std::string::npos);
  o.detector = "magic";
  EXPECT_NE(o.Validate().find("--detector = 'magic'"), std::string::npos);
}

TEST(LandmarksJobTest, TrainThenDetectOnImagesThenBench) {
  const std::string dir = test::FreshTmpDir("job_train");
  TrainLandmarksOptions t;
  t.set.avatars = {"lukas"};
  t.set.frames_per_avatar = 4;
  t.train.cascades = 2;
  t.train.trees = 2;
  t.train.depth = 2;
  t.train.oversampling = 2;
  t.train.pixels = 40;
  t.shape_modes = 2;
  t.out = dir + "/model.dat";
  t.quiet = true;
  const TrainLandmarksResult tr = RunTrainLandmarksJob(t);
  EXPECT_EQ(tr.renders, 4);
  EXPECT_TRUE(fs::exists(tr.model_path));
  EXPECT_TRUE(fs::exists(tr.shape_model_path));
  EXPECT_EQ(tr.model_hash.size(), 16u);

  // --images: one black frame (no face) and one render.
  fs::create_directories(dir + "/images");
  Image black;
  black.width = 960;
  black.height = 640;
  black.rgb.assign(black.pixel_count() * 3, 0.0f);
  WritePng(dir + "/images/a_black.png", black);
  LandmarksJobOptions r;
  r.avatar = "lukas";
  r.sets = {"jawOpen=0.2"};
  r.detector = "oracle";
  r.out = dir + "/oracle";
  r.overlay_dir = dir + "/render";
  RunLandmarksJob(r);  // the overlay folder gets a render with dots; fine as an input
  fs::copy_file(dir + "/render/frame_000000.png", dir + "/images/b_face.png");

  LandmarksJobOptions d;
  d.images = dir + "/images";
  d.model = tr.model_path;
  d.refine = true;
  d.out = dir + "/LMK";
  const LandmarksJobResult res = RunLandmarksJob(d);
  EXPECT_EQ(res.frames, 2);
  EXPECT_EQ(res.found, 1);
  LandmarksInfo info;
  const Landmarks lm = ReadLandmarks(dir + "/LMK", &info);
  // The mouth part model is trained too; images are a sequence, tracked.
  EXPECT_EQ(info.detector, "haar+kazemi+parts+ceres+track16");
  EXPECT_EQ(info.model_hash.substr(0, 16), tr.model_hash);
  EXPECT_EQ(tr.part_model_paths.size(), 1u);
  EXPECT_EQ(lm.found[0], 0);  // the black frame: missing, not filled
  EXPECT_TRUE(std::isnan(lm.x(0, 0)));
  EXPECT_EQ(lm.frame_visibility(0)[0], 0);
  EXPECT_EQ(lm.found[1], 1);
  EXPECT_TRUE(std::isfinite(lm.x(1, 50)));

  // The default mix (0.4 / 0.3 / 0.3) on 4 frames: 1.6 / 1.2 / 1.2 -> 2 / 1 / 1.
  ASSERT_EQ(tr.renders_per_distribution.size(), 3u);
  EXPECT_EQ(tr.renders_per_distribution[0], std::make_pair(ExpressionDistribution::kPlausible, 2));
  EXPECT_EQ(tr.renders_per_distribution[1], std::make_pair(ExpressionDistribution::kRandom, 1));
  EXPECT_EQ(tr.renders_per_distribution[2], std::make_pair(ExpressionDistribution::kRealistic, 1));

  // The bench: every distribution by default, each with its own seeds.
  BenchLandmarksOptions b;
  b.set.avatars = {"lukas"};
  b.set.frames_per_avatar = 2;
  b.model = tr.model_path;
  b.quiet = true;
  const BenchLandmarksResult br = RunBenchLandmarksJob(b);
  ASSERT_EQ(br.distributions.size(), 3u);
  const char* names[] = {"plausible", "random", "realistic"};
  for (int k = 0; k < 3; ++k) {
    const BenchDistribution& d = br.distributions[k];
    EXPECT_EQ(d.distribution, AllExpressionDistributions()[k]);
    EXPECT_EQ(&br.Of(d.distribution), &d);
    EXPECT_EQ(d.frames, 2);
    EXPECT_EQ(d.expression_seed, 1001u + k);
    EXPECT_EQ(d.jitter_seed, 2002u + k);
    EXPECT_GE(d.oracle_closed, 0);
    EXPECT_LE(d.oracle_closed, 2);
    ASSERT_EQ(d.variants.size(), 2u);
    EXPECT_EQ(d.variants[1].name, "haar+kazemi+parts+ceres");
    // One avatar: its own numbers are the pooled ones.
    ASSERT_EQ(d.per_avatar.size(), 1u);
    ASSERT_EQ(d.per_avatar[0].size(), 2u);
    EXPECT_EQ(d.per_avatar[0][0].rmse, d.variants[0].rmse);
    EXPECT_EQ(d.per_avatar[0][1].closure_f1, d.variants[1].closure_f1);
    if (d.found > 0) {
      EXPECT_GT(d.variants[0].rmse.at("mouth"), 0.0);
    }
    const std::string section = std::string("## ") + names[k] + ": 2 renders (expression seed " +
                                std::to_string(1001 + k) + ", jitter seed " +
                                std::to_string(2002 + k) + ")";
    EXPECT_NE(br.table.find(section), std::string::npos) << br.table;
    // Each distribution's table carries its own issue's bar.
    const char* targets[] = {
        "| target | <= 3.0 | <= 1.5 | <= 1.0 | <= 1.0 | <= 1.5 | | | | >= 0.90 | <= 5 |\n",
        "| target | | | | | <= 2.0 | <= 2.0 | | | | <= 5 |\n",
        "| target | | | | | <= 1.5 | <= 1.5 | | | >= 0.90 | <= 5 |\n"};
    const size_t at = br.table.find(section);
    EXPECT_LT(br.table.find(targets[k], at), br.table.find("mean distance", at)) << br.table;
    EXPECT_NE(br.table.find(std::string("| ") + names[k] + " | haar+kazemi+parts+ceres |"),
              std::string::npos)
        << br.table;
  }
  EXPECT_NE(br.table.find("| haar+kazemi+parts |"), std::string::npos) << br.table;
  // The random and realistic sets are other renders than the plausible one.
  EXPECT_NE(br.distributions[0].variants[0].rmse, br.distributions[1].variants[0].rmse);
  EXPECT_NE(br.distributions[0].variants[0].rmse, br.distributions[2].variants[0].rmse);

  // One distribution alone gives the numbers it has beside the others.
  b.distributions = {ExpressionDistribution::kRealistic};
  const BenchLandmarksResult one = RunBenchLandmarksJob(b);
  ASSERT_EQ(one.distributions.size(), 1u);
  EXPECT_EQ(one.distributions[0].variants[1].rmse, br.distributions[2].variants[1].rmse);
  EXPECT_EQ(one.distributions[0].oracle_closed, br.distributions[2].oracle_closed);
  EXPECT_EQ(one.table.find("## plausible"), std::string::npos) << one.table;
  EXPECT_THROW(one.Of(ExpressionDistribution::kPlausible), Error);

  b.distributions = {ExpressionDistribution::kRandom, ExpressionDistribution::kRandom};
  EXPECT_NE(b.Validate().find("distributions: random appears twice"), std::string::npos);
  b.distributions.clear();
  EXPECT_NE(b.Validate().find("distributions: empty"), std::string::npos);
}

}  // namespace
}  // namespace ae
