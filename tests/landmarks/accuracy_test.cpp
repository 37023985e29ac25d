// The shipped image landmark model against the oracle on the held-out bench
// sets (`avatar-eval bench-landmarks` defaults: 1,002 renders of all three
// identities per distribution, seeds training does not use), for the default
// detector (Haar + Kazemi in two passes + mouth part model + the mouth's two
// CNN stages, no Ceres refinement): the
// issue-4 bar on the plausible distribution, issue 18's on the realistic one,
// and issue 12's on the random one (see landmarks/README.md). Speed is the
// benchmark's job.
#include <filesystem>

#include <gtest/gtest.h>

#include "pipeline/jobs/bench_landmarks_job.h"
#include "pipeline/jobs/landmarks_job.h"

namespace ae {
namespace {

// The default detector's variant (without the Ceres refinement).
const BenchVariant& Default(const BenchDistribution& d, const std::string& table) {
  for (const BenchVariant& v : d.variants)
    if (v.name.size() < 6 || v.name.compare(v.name.size() - 6, 6, "+ceres") != 0) return v;
  ADD_FAILURE() << "no variant without +ceres\n" << table;
  return d.variants.at(0);
}

BenchLandmarksResult Bench(ExpressionDistribution d) {
  const std::string model = DefaultLandmarkModelPath();
  EXPECT_TRUE(std::filesystem::exists(model))
      << model << " missing: the `landmark_model` build target installs it";
  BenchLandmarksOptions b;
  b.quiet = true;
  b.distributions = {d};
  const BenchLandmarksResult r = RunBenchLandmarksJob(b);
  std::printf("%s", r.table.c_str());
  return r;
}

TEST(LandmarkAccuracyTest, HeldOutBenchMeetsTheBar) {
  const BenchLandmarksResult res = Bench(ExpressionDistribution::kPlausible);
  const BenchDistribution& r = res.Of(ExpressionDistribution::kPlausible);
  ASSERT_GE(r.frames, 1000);
  EXPECT_GE(r.found, 0.99 * r.frames);
  // Both closed and open frames make up at least 20% of the set.
  EXPECT_GE(r.oracle_closed, 0.2 * r.frames);
  EXPECT_GE(r.frames - r.oracle_closed, 0.2 * r.frames);
  const BenchVariant& detector = Default(r, res.table);
  EXPECT_LE(detector.rmse.at("mouth"), 1.5);
  EXPECT_LE(detector.rmse.at("eyes"), 1.0);
  EXPECT_LE(detector.rmse.at("eyebrows"), 1.5);
  EXPECT_LE(detector.rmse.at("nose"), 1.0);
  EXPECT_LE(detector.rmse.at("jaw"), 3.0);
  EXPECT_GE(detector.closure_f1, 0.90);
}

// Issue 12: independent random, noisy and over-driven combinations, mouth <=
// 2.0 and all <= 2.0 px (the shipped detector: 1.86 / 1.87; 2.14 / 1.96 with
// the shape heads of before, 4.01 / 2.74 without the CNN stages, 10.17 / 6.33
// before the mix).
TEST(LandmarkAccuracyTest, RandomDistributionMeetsTheBar) {
  const BenchLandmarksResult res = Bench(ExpressionDistribution::kRandom);
  const BenchDistribution& r = res.Of(ExpressionDistribution::kRandom);
  ASSERT_GE(r.frames, 1000);
  EXPECT_GE(r.found, 0.99 * r.frames);
  const BenchVariant& detector = Default(r, res.table);
  EXPECT_LE(detector.rmse.at("mouth"), 2.0);
  EXPECT_LE(detector.rmse.at("all"), 2.0);
  EXPECT_GE(detector.closure_f1, 0.90);
}

// Issue 18: capture-like motion (the bar is on every built-in avatar; the
// bench pools them).
TEST(LandmarkAccuracyTest, RealisticDistributionMeetsTheBar) {
  const BenchLandmarksResult res = Bench(ExpressionDistribution::kRealistic);
  const BenchDistribution& r = res.Of(ExpressionDistribution::kRealistic);
  ASSERT_GE(r.frames, 1000);
  EXPECT_GE(r.found, 0.99 * r.frames);
  const BenchVariant& detector = Default(r, res.table);
  EXPECT_LE(detector.rmse.at("mouth"), 1.5);
  EXPECT_LE(detector.rmse.at("all"), 1.5);
  EXPECT_GE(detector.closure_f1, 0.90);
}

}  // namespace
}  // namespace ae
