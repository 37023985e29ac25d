#include "metrics/summary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "metrics/closure.h"
#include "metrics/sequence_score.h"
#include "metrics_test_util.h"

namespace ae {
namespace {

using test::Get;
using test::kEyes;
using test::kJaw;
using test::kMouth;
using test::kNose;
using test::MakeFrame;
using test::RandomSequence;
using test::SameMetrics;
using test::ScoredSequence;

SummaryOptions WithResamples(int resamples, int block = 50, uint64_t seed = 20210105) {
  SummaryOptions o;
  o.bootstrap.resamples = resamples;
  o.bootstrap.block_frames = block;
  o.bootstrap.seed = seed;
  return o;
}

bool IsError(const MetricValue& m) {
  return m.unit == "px^2" || m.unit == "px" || m.unit == "mm" || m.unit == "mm^2";
}

TEST(Summarize, MetricNamesUnitsAndDirections) {
  const SequenceScore s = RandomSequence("a", 0, 50, 1);
  const std::vector<MetricValue> ms = Summarize({&s}, WithResamples(0));
  std::vector<std::string> expected;
  for (const std::string& r : PaperRegionsWithAll())
    for (const char* stat : {".mse_px2", ".rmse_px", ".mean_dist_px", ".excluded"})
      expected.push_back(r + stat);
  for (const char* n :
       {"lip_closure.f1", "lip_closure.precision", "lip_closure.recall", "lip_closure.event_f1",
        "lip_closure.event_precision", "lip_closure.event_recall", "lip_closure.gt_closed_frames",
        "lip_closure.pred_closed_frames", "geometry.lve_max_sq_mm2", "geometry.lve_max_mm",
        "geometry.lve_centred_max_mm", "geometry.mve_mm", "geometry.fdd_mm", "geometry.fdd_abs_mm",
        "frames.scored", "frames.gt_face_missing", "frames.pred_face_missing"})
    expected.push_back(n);
  ASSERT_EQ(ms.size(), expected.size());
  for (size_t i = 0; i < ms.size(); ++i) {
    EXPECT_EQ(ms[i].name, expected[i]);
    EXPECT_FALSE(ms[i].has_ci) << ms[i].name;
  }
  const auto check = [&](const char* name, const char* unit, const char* better) {
    const MetricValue& m = Get(ms, name);
    EXPECT_EQ(m.unit, unit) << name;
    EXPECT_EQ(m.better, better) << name;
  };
  check("mouth.mse_px2", "px^2", "lower");
  check("mouth.rmse_px", "px", "lower");
  check("jaw.mean_dist_px", "px", "lower");
  check("all.excluded", "landmarks", "none");
  check("lip_closure.f1", "1", "higher");
  check("lip_closure.event_recall", "1", "higher");
  check("lip_closure.gt_closed_frames", "frames", "none");
  check("geometry.lve_max_sq_mm2", "mm^2", "lower");
  check("geometry.lve_centred_max_mm", "mm", "lower");
  check("geometry.fdd_mm", "mm", "zero");
  check("geometry.fdd_abs_mm", "mm", "lower");
  check("frames.scored", "frames", "none");
  EXPECT_EQ(Get(ms, "frames.scored").value, 50.0);
}

TEST(Summarize, PooledDefinitions) {
  const SequenceScore a = RandomSequence("a", 0, 120, 1), b = RandomSequence("b", 0, 80, 2);
  const std::vector<MetricValue> ms = Summarize({&a, &b}, WithResamples(0));
  ExactSum sq, dist, lve;
  long count = 0, excluded = 0, gt_missing = 0, gt_closed = 0;
  ClosureCounts closure;
  for (const SequenceScore* s : {&a, &b})
    for (const FrameRecord& f : s->frames) {
      sq.Add(f.sq_px2[kMouth]);
      dist.Add(f.dist_px[kMouth]);
      count += f.count[kMouth];
      excluded += f.excluded[kMouth];
      lve.Add(f.lve_max_mm);
      gt_missing += f.gt_found ? 0 : 1;
      gt_closed += f.gt_closed;
      closure.Add(f.gt_closed, f.pred_closed);
    }
  const double mse = sq.value() / static_cast<double>(count);
  EXPECT_EQ(Get(ms, "mouth.mse_px2").value, mse);
  EXPECT_EQ(Get(ms, "mouth.rmse_px").value, std::sqrt(mse));
  EXPECT_EQ(Get(ms, "mouth.mean_dist_px").value, dist.value() / static_cast<double>(count));
  EXPECT_EQ(Get(ms, "mouth.excluded").value, static_cast<double>(excluded));
  EXPECT_EQ(Get(ms, "geometry.lve_max_mm").value, lve.value() / 200.0);
  EXPECT_EQ(Get(ms, "frames.gt_face_missing").value, static_cast<double>(gt_missing));
  EXPECT_EQ(Get(ms, "lip_closure.gt_closed_frames").value, static_cast<double>(gt_closed));
  const PrecisionRecall pr = FromCounts(closure.tp, closure.fp, closure.fn);
  EXPECT_EQ(Get(ms, "lip_closure.f1").value, pr.f1);
  EXPECT_EQ(Get(ms, "lip_closure.precision").value, pr.precision);
  EXPECT_EQ(Get(ms, "lip_closure.recall").value, pr.recall);
  // FDD pools the per-sequence values weighted by their frame counts.
  const double fdd = (120 * a.dynamics.Signed() + 80 * b.dynamics.Signed()) / 200;
  EXPECT_NEAR(Get(ms, "geometry.fdd_mm").value, fdd, 1e-12);
  const double fdd_abs = (120 * a.dynamics.Absolute() + 80 * b.dynamics.Absolute()) / 200;
  EXPECT_NEAR(Get(ms, "geometry.fdd_abs_mm").value, fdd_abs, 1e-12);
}

void ExpectPerfect(const std::vector<MetricValue>& ms) {
  for (const MetricValue& m : ms) {
    if (IsError(m)) {
      EXPECT_EQ(m.value, 0.0) << m.name;
      if (m.name != "geometry.fdd_mm" && m.name != "geometry.fdd_abs_mm") {
        EXPECT_TRUE(m.has_ci) << m.name;
      }
      if (m.has_ci) {
        EXPECT_EQ(m.ci_low, 0.0) << m.name;
        EXPECT_EQ(m.ci_high, 0.0) << m.name;
      }
    } else if (m.unit == "1") {
      EXPECT_EQ(m.value, 1.0) << m.name;
      if (m.has_ci) {
        EXPECT_EQ(m.ci_low, 1.0) << m.name;
        EXPECT_EQ(m.ci_high, 1.0) << m.name;
      }
    } else if (m.unit == "landmarks") {
      EXPECT_EQ(m.value, 0.0) << m.name;
    }
  }
}

TEST(Summarize, GroundTruthAgainstItselfIsPerfect) {
  for (bool closures : {true, false}) {
    SCOPED_TRACE(closures ? "with closures" : "without closures");
    const SequenceScore s = ScoredSequence("self", 300, 0, 0, 0, 0, closures);
    const SequenceScore t = ScoredSequence("self2", 77, 0, 0, 0, 0, closures);
    const std::vector<MetricValue> ms = Summarize({&s, &t}, WithResamples(200));
    ExpectPerfect(ms);
    EXPECT_EQ(Get(ms, "frames.scored").value, 377.0);
    const double closed = Get(ms, "lip_closure.gt_closed_frames").value;
    EXPECT_EQ(closed, Get(ms, "lip_closure.pred_closed_frames").value);
    EXPECT_EQ(closed > 0, closures);
  }
}

TEST(Summarize, LargerOffsetsGiveLargerErrors) {
  double last_mse = -1, last_lve = -1;
  for (float d : {0.5f, 1.0f, 2.0f, 4.0f}) {
    const SequenceScore s = ScoredSequence("s", 100, d, 0.5f * d, d, 0);
    const std::vector<MetricValue> ms = Summarize({&s}, WithResamples(0));
    const double mse = Get(ms, "all.mse_px2").value, lve = Get(ms, "geometry.lve_max_mm").value;
    EXPECT_GT(mse, last_mse);
    EXPECT_GT(lve, last_lve);
    last_mse = mse;
    last_lve = lve;
  }
}

TEST(Summarize, ClosureShiftLowersFrameF1AndToleranceRescuesEvents) {
  const SequenceScore s = ScoredSequence("s", 400, 0, 0, 0, 2);
  SummaryOptions o = WithResamples(0);
  o.event_tolerance_frames = 0;
  std::vector<MetricValue> ms = Summarize({&s}, o);
  EXPECT_LT(Get(ms, "lip_closure.f1").value, 1.0);
  EXPECT_GT(Get(ms, "lip_closure.f1").value, 0.0);
  EXPECT_EQ(Get(ms, "lip_closure.event_f1").value, 1.0);  // runs still overlap
  const SequenceScore far = ScoredSequence("s", 400, 0, 0, 0, 10);
  ms = Summarize({&far}, o);
  EXPECT_EQ(Get(ms, "lip_closure.event_f1").value, 0.0);
  o.event_tolerance_frames = 4;  // runs [0, 7) vs [10, 17): nearest frames 4 apart
  ms = Summarize({&far}, o);
  EXPECT_EQ(Get(ms, "lip_closure.event_f1").value, 1.0);
  o.event_tolerance_frames = 3;
  ms = Summarize({&far}, o);
  EXPECT_EQ(Get(ms, "lip_closure.event_f1").value, 0.0);
}

TEST(Summarize, EventRunsDoNotCrossSequences) {
  SequenceScore a = RandomSequence("a", 0, 20, 1), b = RandomSequence("b", 0, 20, 2);
  for (FrameRecord& f : a.frames) f.gt_closed = f.pred_closed = 0;
  for (FrameRecord& f : b.frames) f.gt_closed = f.pred_closed = 0;
  a.frames.back().gt_closed = 1;     // GT closes in a's last frame
  b.frames.front().pred_closed = 1;  // the prediction in b's first frame
  const std::vector<MetricValue> ms = Summarize({&a, &b}, WithResamples(0));
  EXPECT_EQ(Get(ms, "lip_closure.event_recall").value, 0.0);
  EXPECT_EQ(Get(ms, "lip_closure.event_precision").value, 0.0);
}

TEST(Summarize, ShardsMergeBitForBit) {
  const SequenceScore whole = RandomSequence("seq", 0, 1000, 7);
  const SequenceScore other = RandomSequence("other", 0, 333, 8);
  const SequenceScore first = RandomSequence("seq", 0, 400, 7);
  const SequenceScore second = RandomSequence("seq", 400, 1000, 7);
  const SummaryOptions o = WithResamples(300, 37);
  const std::vector<MetricValue> expected = Summarize({&whole, &other}, o);

  const std::vector<SequenceScore> merged = MergeAll({second, other, first});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].id, "seq");
  EXPECT_EQ(merged[0].begin, 0);
  EXPECT_EQ(merged[0].end, 1000);
  EXPECT_EQ(merged[0].dynamics.sums(), whole.dynamics.sums());
  std::string why;
  EXPECT_TRUE(SameMetrics(Summarize({&merged[0], &merged[1]}, o), expected, &why)) << why;
  // Unmerged shards and any sequence order give the same values and intervals.
  EXPECT_TRUE(SameMetrics(Summarize({&other, &second, &first}, o), expected, &why)) << why;
  EXPECT_TRUE(SameMetrics(Summarize({&other, &whole}, o), expected, &why)) << why;
  const SequenceScore pair = MergeShards(first, second);
  EXPECT_TRUE(SameMetrics(Summarize({&pair, &other}, o), expected, &why)) << why;
  EXPECT_TRUE(Get(expected, "mouth.mse_px2").has_ci);
}

TEST(Summarize, BootstrapIsSeeded) {
  const SequenceScore s = RandomSequence("s", 0, 2000, 3);
  const std::vector<MetricValue> a = Summarize({&s}, WithResamples(400));
  const std::vector<MetricValue> b = Summarize({&s}, WithResamples(400));
  std::string why;
  EXPECT_TRUE(SameMetrics(a, b, &why)) << why;
  const std::vector<MetricValue> c = Summarize({&s}, WithResamples(400, 50, 12345));
  int differ = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].value, c[i].value);
    if (a[i].has_ci && (a[i].ci_low != c[i].ci_low || a[i].ci_high != c[i].ci_high)) ++differ;
  }
  EXPECT_GT(differ, 10);
}

TEST(Summarize, IntervalsBracketThePointEstimate) {
  const SequenceScore a = RandomSequence("a", 0, 3000, 11), b = RandomSequence("b", 0, 1500, 12);
  const std::vector<MetricValue> ms = Summarize({&a, &b}, WithResamples(1000));
  int with_ci = 0;
  for (const MetricValue& m : ms) {
    if (!m.has_ci) continue;
    ++with_ci;
    EXPECT_LE(m.ci_low, m.value) << m.name;
    EXPECT_GE(m.ci_high, m.value) << m.name;
    EXPECT_LT(m.ci_low, m.ci_high) << m.name;
  }
  // 6 regions x 3 landmark errors, 3 frame-level closure values, 4 geometry.
  EXPECT_EQ(with_ci, 25);
  EXPECT_FALSE(Get(ms, "lip_closure.event_f1").has_ci);
  EXPECT_FALSE(Get(ms, "geometry.fdd_mm").has_ci);
  EXPECT_FALSE(Get(ms, "all.excluded").has_ci);
  // Intervals narrow with more data, roughly as 1/sqrt(frames).
  const SequenceScore small = RandomSequence("a", 0, 300, 11);
  const MetricValue wide = Get(Summarize({&small}, WithResamples(1000)), "all.mse_px2");
  const MetricValue narrow = Get(ms, "all.mse_px2");
  EXPECT_GT(wide.ci_high - wide.ci_low, 2 * (narrow.ci_high - narrow.ci_low));
}

TEST(Summarize, ConstantDataGivesZeroWidthIntervals) {
  SequenceScore s = RandomSequence("s", 0, 500, 5);
  for (FrameRecord& f : s.frames) f = s.frames[0];
  s.frames[0].gt_closed = s.frames[0].pred_closed = 1;
  for (FrameRecord& f : s.frames) f = s.frames[0];
  const std::vector<MetricValue> ms = Summarize({&s}, WithResamples(300, 7));
  for (const MetricValue& m : ms) {
    if (!m.has_ci) continue;
    EXPECT_EQ(m.ci_low, m.value) << m.name;
    EXPECT_EQ(m.ci_high, m.value) << m.name;
  }
  EXPECT_TRUE(Get(ms, "mouth.mse_px2").has_ci);
}

TEST(Summarize, UndefinedReplicatesAreSkipped) {
  // Only frame 0 sees the nose: replicates without it have no nose error
  // (about 37% of them) and are skipped; the others all equal frame 0's.
  SequenceScore s = RandomSequence("s", 0, 1000, 5);
  for (size_t t = 1; t < s.frames.size(); ++t) {
    s.frames[t].count[kNose] = 0;
    s.frames[t].sq_px2[kNose] = s.frames[t].dist_px[kNose] = 0;
  }
  const std::vector<MetricValue> ms = Summarize({&s}, WithResamples(200, 10));
  const MetricValue& nose = Get(ms, "nose.mse_px2");
  ExactSum sq;
  sq.Add(s.frames[0].sq_px2[kNose]);
  EXPECT_EQ(nose.value, sq.value() / s.frames[0].count[kNose]);
  ASSERT_TRUE(nose.has_ci);
  EXPECT_EQ(nose.ci_low, nose.value);
  EXPECT_EQ(nose.ci_high, nose.value);
  // A region no frame sees has no value and no interval.
  for (FrameRecord& f : s.frames) f.count[kJaw] = 0, f.sq_px2[kJaw] = f.dist_px[kJaw] = 0;
  const MetricValue jaw = Get(Summarize({&s}, WithResamples(50, 10)), "jaw.mse_px2");
  EXPECT_TRUE(std::isnan(jaw.value));
  EXPECT_FALSE(jaw.has_ci);
}

TEST(Summarize, EmptyInputIsUndefined) {
  const std::vector<MetricValue> ms = Summarize({}, WithResamples(100));
  EXPECT_TRUE(std::isnan(Get(ms, "all.mse_px2").value));
  EXPECT_TRUE(std::isnan(Get(ms, "lip_closure.f1").value));
  EXPECT_TRUE(std::isnan(Get(ms, "lip_closure.event_f1").value));
  EXPECT_TRUE(std::isnan(Get(ms, "geometry.fdd_mm").value));
  EXPECT_EQ(Get(ms, "frames.scored").value, 0.0);
  for (const MetricValue& m : ms) EXPECT_FALSE(m.has_ci) << m.name;
}

TEST(Summarize, RejectsBadRecordsAndOptions) {
  SequenceScore s = RandomSequence("broken", 10, 20, 5);
  s.frames[3].sq_px2[kEyes] = std::nan("");
  try {
    Summarize({&s}, WithResamples(0));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    const std::string what = e.what();
    EXPECT_NE(what.find("'broken' frame 13"), std::string::npos) << what;
    EXPECT_NE(what.find("eyes sq_px2"), std::string::npos) << what;
  }
  s = RandomSequence("short", 0, 20, 5);
  s.end = 21;
  EXPECT_THROW(Summarize({&s}, WithResamples(0)), Error);

  SummaryOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.bootstrap.block_frames = 0;
  EXPECT_EQ(o.Validate(), "bootstrap.block_frames = 0: must be >= 1");
  EXPECT_EQ(o.bootstrap.Validate(), "bootstrap.block_frames = 0: must be >= 1");
  try {
    Summarize({}, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
  }
  o = SummaryOptions();
  o.bootstrap.resamples = -1;
  EXPECT_EQ(o.Validate(), "bootstrap.resamples = -1: must be in [0, 100000]");
  o = SummaryOptions();
  o.event_tolerance_frames = -2;
  EXPECT_EQ(o.Validate(), "event_tolerance_frames = -2: must be >= 0");
}

// `frames` frames scored on `regions`: the prediction's landmarks offset by
// (t % 4, 1 + t % 3) px, its lips open on odd frames.
SequenceScore LandmarkSequence(const LandmarkRegions& regions, long frames) {
  SequenceScore s;
  s.id = "custom";
  s.subject = "tiny";
  s.end = frames;
  s.dynamics = UpperFaceDynamics({0});
  for (long t = 0; t < frames; ++t) {
    const test::TestFrame g = MakeFrame(t % 5 == 0);
    const test::TestFrame p =
        MakeFrame(t % 2 == 0, static_cast<float>(t % 4), static_cast<float>(1 + t % 3));
    FrameRecord r;
    ScoreLandmarkFrame(regions, g.view(), p.view(), 2.0, &r);
    s.frames.push_back(r);
  }
  return s;
}

TEST(Summarize, CustomRegionsNameTheMetricsAndSplitThePapersSums) {
  const LandmarkRegions custom = test::CustomRegions();
  const SequenceScore c = LandmarkSequence(custom, 60);
  const SequenceScore p = LandmarkSequence(test::TestRegions(), 60);
  SummaryOptions o = WithResamples(200, 10);
  o.regions = custom.names;
  const std::vector<MetricValue> mc = Summarize({&c}, o);
  const std::vector<MetricValue> mp = Summarize({&p}, WithResamples(200, 10));
  ASSERT_EQ(mc.size(), 7 * 4 + 17u);
  for (size_t r = 0; r < custom.names.size(); ++r) {
    EXPECT_EQ(mc[4 * r].name, custom.names[r] + ".mse_px2");
    EXPECT_EQ(mc[4 * r + 3].name, custom.names[r] + ".excluded");
  }
  EXPECT_EQ(mc[28].name, "lip_closure.f1");
  EXPECT_EQ(Get(mc, "mouth.mse_px2").name, "missing");
  // Exact sums per region: brow_l + brow_r = eyebrows, lips = mouth.
  ExactSum brows, lips;
  long brow_n = 0, lip_n = 0;
  for (const FrameRecord& f : c.frames) {
    brows.Add(f.sq_px2[0]);
    brows.Add(f.sq_px2[1]);
    lips.Add(f.sq_px2[3]);
    lips.Add(f.sq_px2[4]);
    brow_n += f.count[0] + f.count[1];
    lip_n += f.count[3] + f.count[4];
  }
  EXPECT_EQ(brows.value() / static_cast<double>(brow_n), Get(mp, "eyebrows.mse_px2").value);
  EXPECT_EQ(lips.value() / static_cast<double>(lip_n), Get(mp, "mouth.mse_px2").value);
  EXPECT_EQ(Get(mc, "eyes.mse_px2").value, Get(mp, "eyes.mse_px2").value);
  // "all", closure and their intervals (the same draws) do not depend on the
  // regions, bit for bit.
  std::string why;
  for (const char* name : {"all.mse_px2", "all.rmse_px", "all.excluded", "lip_closure.f1",
                           "lip_closure.event_f1", "frames.scored"}) {
    const MetricValue &x = Get(mc, name), &y = Get(mp, name);
    EXPECT_TRUE(SameMetrics({x}, {y}, &why)) << name << ": " << why;
  }
  EXPECT_TRUE(Get(mc, "all.mse_px2").has_ci);
  // Paired differences follow the same names.
  const std::vector<MetricValue> d = PairedDifference({&c}, {&c}, o);
  EXPECT_EQ(d[0].name, "brow_l.mse_px2");
  EXPECT_EQ(d[0].value, 0.0);
}

TEST(Summarize, RecordsMustHaveTheRegionsOfTheList) {
  const SequenceScore c = LandmarkSequence(test::CustomRegions(), 5);
  try {
    Summarize({&c}, WithResamples(0));  // the paper's six regions
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()),
              "sequence 'custom' frame 0: 7 regions in the record, 6 in the region list");
  }
  SummaryOptions o;
  o.regions = {"mouth", "jaw"};
  EXPECT_EQ(o.Validate(), "regions: the last region must be 'all'");
  EXPECT_THROW(Summarize({}, o), Error);
}

TEST(PairedDifference, ModelAgainstItselfIsExactlyZero) {
  const SequenceScore a = RandomSequence("a", 0, 800, 1), b = RandomSequence("b", 0, 500, 2);
  const std::vector<MetricValue> d = PairedDifference({&a, &b}, {&b, &a}, WithResamples(300));
  ASSERT_EQ(d.size(), 25u);
  for (const MetricValue& m : d) {
    EXPECT_EQ(m.value, 0.0) << m.name;
    ASSERT_TRUE(m.has_ci) << m.name;
    EXPECT_EQ(m.ci_low, 0.0) << m.name;
    EXPECT_EQ(m.ci_high, 0.0) << m.name;
  }
  EXPECT_EQ(d[0].name, "eyebrows.mse_px2");
  EXPECT_EQ(d[0].unit, "px^2");
  EXPECT_EQ(d.back().name, "geometry.mve_mm");
}

TEST(PairedDifference, WorseModelHasPositiveDifference) {
  const SequenceScore a = RandomSequence("a", 0, 1000, 1);
  const SequenceScore b = RandomSequence("a", 0, 1000, 1, 0.5);
  const SummaryOptions o = WithResamples(500);
  const std::vector<MetricValue> d = PairedDifference({&a}, {&b}, o);
  const MetricValue& mse = Get(d, "all.mse_px2");
  const double expected =
      Get(Summarize({&b}, o), "all.mse_px2").value - Get(Summarize({&a}, o), "all.mse_px2").value;
  EXPECT_EQ(mse.value, expected);
  ASSERT_TRUE(mse.has_ci);
  EXPECT_GT(mse.ci_low, 0.0);
  EXPECT_LE(mse.ci_low, mse.value);
  EXPECT_GE(mse.ci_high, mse.value);
  // Paired draws: the interval of the difference is much narrower than the
  // models' own intervals.
  const MetricValue own = Get(Summarize({&a}, o), "all.mse_px2");
  EXPECT_LT(mse.ci_high - mse.ci_low, 0.5 * (own.ci_high - own.ci_low));
}

TEST(PairedDifference, RejectsDifferentSequences) {
  const SequenceScore a = RandomSequence("a", 0, 100, 1), b = RandomSequence("b", 0, 100, 1);
  const SequenceScore shorter = RandomSequence("a", 0, 90, 1);
  EXPECT_THROW(PairedDifference({&a}, {&b}, WithResamples(10)), Error);
  EXPECT_THROW(PairedDifference({&a}, {&shorter}, WithResamples(10)), Error);
  EXPECT_THROW(PairedDifference({&a}, {&a, &b}, WithResamples(10)), Error);
}

TEST(SequenceScore, MergeChecksAdjacencyAndIdentity) {
  const SequenceScore a = RandomSequence("s", 0, 10, 1), b = RandomSequence("s", 10, 25, 1);
  const SequenceScore m = MergeShards(a, b);
  EXPECT_EQ(m.begin, 0);
  EXPECT_EQ(m.end, 25);
  EXPECT_EQ(m.frames.size(), 25u);
  EXPECT_EQ(m.dynamics.frames(), 25);
  try {
    MergeShards(b, a);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    const std::string what = e.what();
    EXPECT_NE(what.find("[10, 25)"), std::string::npos) << what;
    EXPECT_NE(what.find("[0, 10)"), std::string::npos) << what;
  }
  const SequenceScore gap = RandomSequence("s", 11, 20, 1);
  EXPECT_THROW(MergeShards(a, gap), Error);
  const SequenceScore other = RandomSequence("t", 10, 20, 1);
  EXPECT_THROW(MergeShards(a, other), Error);
  SequenceScore different_vertices = b;
  different_vertices.dynamics = UpperFaceDynamics({7});
  EXPECT_THROW(MergeShards(a, different_vertices), Error);
  const SequenceScore overlap = RandomSequence("s", 5, 30, 1);
  EXPECT_THROW(MergeAll({a, b, overlap}), Error);
  EXPECT_THROW(MergeAll({a, gap}), Error);
}

TEST(SequenceScore, MergeAllKeepsFirstAppearanceOrder) {
  const std::vector<SequenceScore> shards = {
      RandomSequence("z", 30, 40, 1), RandomSequence("a", 0, 5, 2), RandomSequence("z", 0, 30, 1),
      RandomSequence("a", 5, 9, 2), RandomSequence("m", 0, 3, 3)};
  const std::vector<SequenceScore> m = MergeAll(shards);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].id, "z");
  EXPECT_EQ(m[0].begin, 0);
  EXPECT_EQ(m[0].end, 40);
  EXPECT_EQ(m[1].id, "a");
  EXPECT_EQ(m[1].end, 9);
  EXPECT_EQ(m[2].id, "m");
  EXPECT_EQ(m[0].dynamics.sums(), RandomSequence("z", 0, 40, 1).dynamics.sums());
}

}  // namespace
}  // namespace ae
