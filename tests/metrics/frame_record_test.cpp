#include "metrics/frame_record.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "decoder/error.h"
#include "metrics_test_util.h"

namespace ae {
namespace {

using test::MakeFrame;
using test::TestFrame;
using test::TestRegions;

TEST(FrameRecord, RegionNamesInTableOrder) {
  const auto& n = MetricRegionNames();
  EXPECT_EQ(n[kEyebrows], "eyebrows");
  EXPECT_EQ(n[kEyes], "eyes");
  EXPECT_EQ(n[kNose], "nose");
  EXPECT_EQ(n[kMouth], "mouth");
  EXPECT_EQ(n[kJaw], "jaw");
  EXPECT_EQ(n[kAll], "all");
}

TEST(ScoreLandmarkFrame, ExactErrorsPerRegion) {
  const LandmarkRegions regions = TestRegions();
  const TestFrame gt = MakeFrame(true), pred = MakeFrame(false, 3, 4);
  FrameRecord r;
  ScoreLandmarkFrame(regions, gt.view(), pred.view(), 2.0, &r);
  // Every landmark moves by (3, 4) except the lower lip points 6 and 8,
  // which move by (3, 14) because the prediction's mouth is open by 10 px.
  const double lower = 3.0 * 3.0 + 14.0 * 14.0;
  EXPECT_EQ(r.sq_px2[kEyebrows], 50.0);
  EXPECT_EQ(r.dist_px[kEyebrows], 10.0);
  EXPECT_EQ(r.count[kEyebrows], 2);
  EXPECT_EQ(r.excluded[kEyebrows], 0);
  EXPECT_EQ(r.sq_px2[kNose], 25.0);
  EXPECT_EQ(r.count[kNose], 1);
  EXPECT_EQ(r.sq_px2[kMouth], 50.0 + 2 * lower);
  EXPECT_EQ(r.dist_px[kMouth], 10.0 + 2 * std::sqrt(lower));
  EXPECT_EQ(r.count[kMouth], 4);
  EXPECT_EQ(r.sq_px2[kAll], 8 * 25.0 + 2 * lower);
  EXPECT_EQ(r.count[kAll], 10);
  EXPECT_EQ(r.excluded[kAll], 0);
  EXPECT_EQ(r.gt_found, 1);
  EXPECT_EQ(r.pred_found, 1);
  EXPECT_EQ(r.gt_lip_gap_px, 0.0f);
  EXPECT_EQ(r.pred_lip_gap_px, 10.0f);
  EXPECT_EQ(r.gt_closed, 1);
  EXPECT_EQ(r.pred_closed, 0);
}

TEST(ScoreLandmarkFrame, InvisibleAndNonFinitePointsAreExcluded) {
  const LandmarkRegions regions = TestRegions();
  TestFrame gt = MakeFrame(false), pred = MakeFrame(false, 3, 4);
  pred.visibility[0] = 0;                                        // an eyebrow
  gt.visibility[4] = 0;                                          // the nose
  pred.xy[2 * 9 + 1] = std::numeric_limits<float>::quiet_NaN();  // the jaw
  pred.visibility[5] = 2;                                        // not 1: not visible
  FrameRecord r;
  ScoreLandmarkFrame(regions, gt.view(), pred.view(), 2.0, &r);
  EXPECT_EQ(r.sq_px2[kEyebrows], 25.0);
  EXPECT_EQ(r.count[kEyebrows], 1);
  EXPECT_EQ(r.excluded[kEyebrows], 1);
  EXPECT_EQ(r.sq_px2[kNose], 0.0);
  EXPECT_EQ(r.dist_px[kNose], 0.0);
  EXPECT_EQ(r.count[kNose], 0);
  EXPECT_EQ(r.excluded[kNose], 1);
  EXPECT_EQ(r.count[kJaw], 0);
  EXPECT_EQ(r.excluded[kJaw], 1);
  EXPECT_EQ(r.count[kMouth], 3);
  EXPECT_EQ(r.sq_px2[kMouth], 75.0);
  EXPECT_EQ(r.count[kAll], 6);
  EXPECT_EQ(r.excluded[kAll], 4);
  EXPECT_EQ(r.sq_px2[kAll], 150.0);
  // Point 5 (an upper lip) is invisible in the prediction: closure unknown.
  EXPECT_TRUE(std::isnan(r.pred_lip_gap_px));
  EXPECT_EQ(r.pred_closed, 0);
  // The GT's only reference landmark (the nose) is invisible: no opening
  // direction, so its closure is unknown too.
  EXPECT_TRUE(std::isnan(r.gt_lip_gap_px));
  EXPECT_EQ(r.gt_closed, 0);
  gt.visibility[4] = 1;
  ScoreLandmarkFrame(regions, gt.view(), pred.view(), 2.0, &r);
  EXPECT_EQ(r.gt_lip_gap_px, 10.0f);
}

TEST(ScoreLandmarkFrame, FaceNotFoundExcludesEveryPoint) {
  const LandmarkRegions regions = TestRegions();
  const TestFrame gt = MakeFrame(true);
  TestFrame pred = MakeFrame(true);
  pred.found = false;
  FrameRecord r;
  r.sq_px2[kAll] = 99;  // overwritten
  ScoreLandmarkFrame(regions, gt.view(), pred.view(), 2.0, &r);
  for (int k = 0; k < kMetricRegionCount; ++k) {
    EXPECT_EQ(r.count[k], 0);
    EXPECT_EQ(r.excluded[k], static_cast<int32_t>(regions.indices[k].size()));
    EXPECT_EQ(r.sq_px2[k], 0.0);
  }
  EXPECT_EQ(r.pred_found, 0);
  EXPECT_EQ(r.pred_closed, 0);
  EXPECT_TRUE(std::isnan(r.pred_lip_gap_px));
  EXPECT_EQ(r.gt_closed, 1);

  // A frame without a face needs no positions.
  LandmarkFrame none{nullptr, nullptr, false};
  ScoreLandmarkFrame(regions, gt.view(), none, 2.0, &r);
  EXPECT_EQ(r.count[kAll], 0);
}

TEST(ScoreLandmarkFrame, NullVisibilityMeansEveryPointVisible) {
  const LandmarkRegions regions = TestRegions();
  const TestFrame gt = MakeFrame(false), pred = MakeFrame(false, 0, 1);
  FrameRecord r;
  ScoreLandmarkFrame(regions, {gt.xy.data(), nullptr, true}, {pred.xy.data(), nullptr, true}, 2.0,
                     &r);
  EXPECT_EQ(r.count[kAll], 10);
  EXPECT_EQ(r.sq_px2[kAll], 10.0);
}

TEST(ScoreLandmarkFrame, ClosureThresholdIsInclusive) {
  const LandmarkRegions regions = TestRegions();
  TestFrame f = MakeFrame(true);
  f.xy[2 * 8 + 1] = f.xy[2 * 7 + 1] + 2.0f;  // second pair exactly 2 px apart
  FrameRecord r;
  ScoreLandmarkFrame(regions, f.view(), f.view(), 2.0, &r);
  EXPECT_EQ(r.gt_lip_gap_px, 2.0f);
  EXPECT_EQ(r.gt_closed, 1);
  EXPECT_EQ(r.pred_closed, 1);
  ScoreLandmarkFrame(regions, f.view(), f.view(), 1.999, &r);
  EXPECT_EQ(r.gt_closed, 0);
  // Sliding sideways does not open: the lower points moved 1.5 px left and
  // right (M, so the direction, unchanged) leave the 2 px opening.
  f.xy[2 * 8] = f.xy[2 * 7] + 1.5f;
  f.xy[2 * 6] = f.xy[2 * 5] - 1.5f;
  EXPECT_EQ(LipGap(regions, f.view()), 2.0f);
}

TEST(LipGap, SignedAlongTheOpeningDirection) {
  const LandmarkRegions regions = TestRegions();
  TestFrame f = MakeFrame(false);
  EXPECT_EQ(LipGap(regions, f.view()), 10.0f);
  // Crossed lips: both lower points 3 px above their upper points.
  f = MakeFrame(true);
  f.xy[2 * 6 + 1] -= 3.0f;
  f.xy[2 * 8 + 1] -= 3.0f;
  EXPECT_EQ(LipGap(regions, f.view()), -3.0f);
  FrameRecord r;
  ScoreLandmarkFrame(regions, f.view(), f.view(), 2.0, &r);
  EXPECT_EQ(r.gt_closed, 1);
  // One pair crossed, the other open 4 px: the largest opening counts.
  f.xy[2 * 8 + 1] = f.xy[2 * 7 + 1] + 4.0f;
  EXPECT_EQ(LipGap(regions, f.view()), 4.0f);
}

TEST(LipGap, FollowsTheFaceNotTheImageAxes) {
  // The open frame turned by 90 degrees (x, y) -> (-y, x) about the origin:
  // the opening is the same although the lips now part along -x.
  const LandmarkRegions regions = TestRegions();
  const TestFrame f = MakeFrame(false);
  TestFrame turned = f;
  for (int i = 0; i < 10; ++i) {
    turned.xy[2 * i] = -f.xy[2 * i + 1];
    turned.xy[2 * i + 1] = f.xy[2 * i];
  }
  EXPECT_EQ(LipGap(regions, turned.view()), 10.0f);
}

TEST(LipGap, UndeterminedCases) {
  LandmarkRegions regions = TestRegions();
  TestFrame f = MakeFrame(true);
  EXPECT_EQ(LipGap(regions, f.view()), 0.0f);
  f.xy[2 * 7] = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(std::isnan(LipGap(regions, f.view())));
  f = MakeFrame(true);
  f.visibility[8] = 0;
  EXPECT_TRUE(std::isnan(LipGap(regions, f.view())));
  // No usable reference landmark, or one at the mouth's centre: no direction.
  f = MakeFrame(true);
  f.visibility[4] = 0;
  EXPECT_TRUE(std::isnan(LipGap(regions, f.view())));
  f = MakeFrame(true);
  f.xy[2 * 4] = 160.0f;
  f.xy[2 * 4 + 1] = 200.0f;
  EXPECT_TRUE(std::isnan(LipGap(regions, f.view())));
  f = MakeFrame(true);
  regions.opening_reference.clear();
  EXPECT_TRUE(std::isnan(LipGap(regions, f.view())));
  regions = TestRegions();
  regions.inner_lip_pairs.clear();
  EXPECT_TRUE(std::isnan(LipGap(regions, f.view())));
}

TEST(ScoreLandmarkFrame, RejectsBadIndicesAndThresholds) {
  LandmarkRegions regions = TestRegions();
  const TestFrame f = MakeFrame(true);
  FrameRecord r;
  regions.indices[kNose] = {10};
  EXPECT_THROW(ScoreLandmarkFrame(regions, f.view(), f.view(), 2.0, &r), Error);
  regions = TestRegions();
  EXPECT_THROW(ScoreLandmarkFrame(regions, f.view(), f.view(), -1.0, &r), Error);
  EXPECT_THROW(ScoreLandmarkFrame(regions, f.view(), f.view(), std::nan(""), &r), Error);
  regions.inner_lip_pairs = {{5, -1}};
  EXPECT_THROW(LipGap(regions, f.view()), Error);
}

}  // namespace
}  // namespace ae
