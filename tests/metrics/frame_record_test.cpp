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

using test::kAll;
using test::kEyebrows;
using test::kEyes;
using test::kJaw;
using test::kMouth;
using test::kNose;
using test::kTestRegionCount;

TEST(FrameRecord, RegionNamesInTableOrder) {
  const std::vector<std::string> paper = {"eyebrows", "eyes", "nose", "mouth", "jaw"};
  EXPECT_EQ(PaperRegionNames(), paper);
  const std::vector<std::string> with_all = {"eyebrows", "eyes", "nose", "mouth", "jaw", "all"};
  EXPECT_EQ(PaperRegionsWithAll(), with_all);
  EXPECT_EQ(TestRegions().Find("mouth"), kMouth);
  EXPECT_EQ(TestRegions().Find("all"), kAll);
  EXPECT_EQ(TestRegions().Find("lips"), -1);
}

TEST(FrameRecord, RegionListRules) {
  EXPECT_EQ(RegionListProblem(PaperRegionsWithAll()), "");
  EXPECT_EQ(RegionListProblem({"all"}), "");
  EXPECT_EQ(RegionListProblem({"brow_l", "cheeks", "all"}), "");
  EXPECT_EQ(RegionListProblem({"mouth"}), "the last region must be 'all'");
  EXPECT_EQ(RegionListProblem({}), "the last region must be 'all'");
  EXPECT_EQ(RegionListProblem({"eyes", "eyes", "all"}), "region 'eyes' twice");
  EXPECT_EQ(RegionListProblem({"all", "all"}), "region 'all' twice");
  EXPECT_EQ(RegionListProblem({"", "all"}), "region 0 = '': 1 to 32 characters");
  EXPECT_EQ(RegionListText({"a", "all"}), "[a, all]");
}

// The same frames scored on a user's regions: each region sums exactly the
// squared distances of its own landmarks, so regions that split one of the
// paper's add up to it, and "all" is unchanged.
TEST(ScoreLandmarkFrame, CustomRegionsSplitThePapersSums) {
  const LandmarkRegions custom = test::CustomRegions();
  const TestFrame gt = MakeFrame(true), pred = MakeFrame(false, 3, 4);
  FrameRecord r, paper;
  ScoreLandmarkFrame(custom, gt.view(), pred.view(), 2.0, &r);
  ScoreLandmarkFrame(TestRegions(), gt.view(), pred.view(), 2.0, &paper);
  ASSERT_EQ(r.regions(), 7);
  const double lower = 3.0 * 3.0 + 14.0 * 14.0;  // the lower lip points 6, 8 move (3, 14)
  EXPECT_EQ(r.sq_px2[0], 25.0);                  // brow_l
  EXPECT_EQ(r.sq_px2[1], 25.0);                  // brow_r
  EXPECT_EQ(r.sq_px2[0] + r.sq_px2[1], paper.sq_px2[kEyebrows]);
  EXPECT_EQ(r.sq_px2[2], paper.sq_px2[kEyes]);
  EXPECT_EQ(r.sq_px2[3], 50.0);  // lips_outer: the upper points 5, 7
  EXPECT_EQ(r.sq_px2[4], 2 * lower);
  EXPECT_EQ(r.dist_px[4], 2 * std::sqrt(lower));
  EXPECT_EQ(r.sq_px2[3] + r.sq_px2[4], paper.sq_px2[kMouth]);
  EXPECT_EQ(r.sq_px2[5], paper.sq_px2[kNose] + paper.sq_px2[kJaw]);  // cheeks {4, 9}
  EXPECT_EQ(r.count[5], 2);
  EXPECT_EQ(r.sq_px2[6], paper.sq_px2[kAll]);
  EXPECT_EQ(r.count[6], 10);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(r.excluded[k], 0) << k;
  // Closure does not depend on the regions.
  EXPECT_EQ(r.gt_lip_gap_px, paper.gt_lip_gap_px);
  EXPECT_EQ(r.pred_lip_gap_px, 10.0f);
  EXPECT_EQ(r.gt_closed, 1);
  EXPECT_EQ(r.pred_closed, 0);
  // A record of the paper's size is resized to the custom regions.
  ScoreLandmarkFrame(custom, gt.view(), pred.view(), 2.0, &paper);
  EXPECT_EQ(paper.regions(), 7);
  EXPECT_EQ(paper.count.size(), 7u);
  EXPECT_EQ(paper.sq_px2, r.sq_px2);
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
  r.ResizeRegions(kTestRegionCount);
  r.sq_px2[kAll] = 99;  // overwritten
  ScoreLandmarkFrame(regions, gt.view(), pred.view(), 2.0, &r);
  for (int k = 0; k < kTestRegionCount; ++k) {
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
  regions.names.pop_back();  // names and index lists of different sizes
  EXPECT_THROW(ScoreLandmarkFrame(regions, f.view(), f.view(), 2.0, &r), Error);
  regions = TestRegions();
  EXPECT_THROW(ScoreLandmarkFrame(regions, f.view(), f.view(), -1.0, &r), Error);
  EXPECT_THROW(ScoreLandmarkFrame(regions, f.view(), f.view(), std::nan(""), &r), Error);
  regions.inner_lip_pairs = {{5, -1}};
  EXPECT_THROW(LipGap(regions, f.view()), Error);
}

}  // namespace
}  // namespace ae
