// The shipped image landmark model against the oracle on the held-out bench
// set (`avatar-eval bench-landmarks` defaults: 1,002 renders of all three
// identities, seeds training does not use): the issue-4 accuracy bar, for the
// default detector (with the Ceres refinement). Speed is the benchmark's job.
#include <filesystem>

#include <gtest/gtest.h>

#include "pipeline/bench_landmarks_job.h"
#include "pipeline/landmarks_job.h"

namespace ae {
namespace {

TEST(LandmarkAccuracyTest, HeldOutBenchMeetsTheBar) {
  const std::string model = DefaultLandmarkModelPath();
  ASSERT_TRUE(std::filesystem::exists(model))
      << model << " missing: the `landmark_model` build target installs it";
  BenchLandmarksOptions b;
  b.quiet = true;
  const BenchLandmarksResult r = RunBenchLandmarksJob(b);
  std::printf("%s", r.table.c_str());
  ASSERT_GE(r.frames, 1000);
  EXPECT_GE(r.found, 0.99 * r.frames);
  // Both closed and open frames make up at least 20% of the set.
  EXPECT_GE(r.oracle_closed, 0.2 * r.frames);
  EXPECT_GE(r.frames - r.oracle_closed, 0.2 * r.frames);
  const BenchVariant* refined = nullptr;
  for (const BenchVariant& v : r.variants)
    if (v.name.size() > 6 && v.name.compare(v.name.size() - 6, 6, "+ceres") == 0) refined = &v;
  ASSERT_NE(refined, nullptr) << r.table;
  EXPECT_LE(refined->rmse.at("mouth"), 1.5);
  EXPECT_LE(refined->rmse.at("eyes"), 1.0);
  EXPECT_LE(refined->rmse.at("eyebrows"), 1.5);
  EXPECT_LE(refined->rmse.at("nose"), 1.0);
  EXPECT_LE(refined->rmse.at("jaw"), 3.0);
  EXPECT_GE(refined->closure_f1, 0.90);
}

}  // namespace
}  // namespace ae
