#include "metrics/closure.h"

#include <gtest/gtest.h>

#include "decoder/error.h"

namespace ae {
namespace {

TEST(ClosureCounts, ConfusionCounts) {
  ClosureCounts c;
  c.Add(true, true);
  c.Add(true, false);
  c.Add(false, true);
  c.Add(false, true);
  c.Add(false, false);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fn, 1);
  EXPECT_EQ(c.fp, 2);
  EXPECT_EQ(c.tn, 1);
  ClosureCounts d;
  d.Add(true, true);
  d.Add(c);
  EXPECT_EQ(d.tp, 2);
  EXPECT_EQ(d.tn, 1);
}

TEST(FromCounts, Conventions) {
  PrecisionRecall pr = FromCounts(0, 0, 0);  // agreement without closures
  EXPECT_EQ(pr.precision, 1.0);
  EXPECT_EQ(pr.recall, 1.0);
  EXPECT_EQ(pr.f1, 1.0);
  pr = FromCounts(0, 0, 5);  // the mean face: never closed
  EXPECT_EQ(pr.precision, 1.0);
  EXPECT_EQ(pr.recall, 0.0);
  EXPECT_EQ(pr.f1, 0.0);
  pr = FromCounts(0, 3, 0);  // closures where the GT has none
  EXPECT_EQ(pr.precision, 0.0);
  EXPECT_EQ(pr.recall, 1.0);
  EXPECT_EQ(pr.f1, 0.0);
  pr = FromCounts(0, 3, 4);
  EXPECT_EQ(pr.f1, 0.0);
  pr = FromCounts(4, 0, 0);
  EXPECT_EQ(pr.f1, 1.0);
  pr = FromCounts(3, 1, 2);
  EXPECT_EQ(pr.precision, 0.75);
  EXPECT_EQ(pr.recall, 0.6);
  EXPECT_DOUBLE_EQ(pr.f1, 2 * 0.75 * 0.6 / (0.75 + 0.6));
  EXPECT_EQ(pr.f1, 6.0 / 9.0);
}

TEST(ClosureRuns, MaximalRunsHalfOpen) {
  EXPECT_TRUE(ClosureRuns({}).empty());
  EXPECT_TRUE(ClosureRuns({0, 0, 0}).empty());
  const std::vector<ClosureRun> runs = ClosureRuns({1, 1, 0, 0, 1, 0, 1, 1, 1});
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].begin, 0);
  EXPECT_EQ(runs[0].end, 2);
  EXPECT_EQ(runs[1].begin, 4);
  EXPECT_EQ(runs[1].end, 5);
  EXPECT_EQ(runs[2].begin, 6);
  EXPECT_EQ(runs[2].end, 9);
  EXPECT_EQ(ClosureRuns({2}).size(), 1u);
}

EventCounts Match(std::vector<ClosureRun> gt, std::vector<ClosureRun> pred, long tol) {
  return MatchClosureEvents(gt, pred, tol);
}

TEST(MatchClosureEvents, ToleranceEdges) {
  // GT closed in frame 10; prediction closed in frame 10 + k.
  for (long tol : {0L, 1L, 3L}) {
    for (long k = 0; k <= tol + 1; ++k) {
      const EventCounts after = Match({{10, 11}}, {{10 + k, 11 + k}}, tol);
      const EventCounts before = Match({{10, 11}}, {{10 - k, 11 - k}}, tol);
      const long expected = k <= tol ? 1 : 0;
      EXPECT_EQ(after.tp, expected) << "tol " << tol << " offset +" << k;
      EXPECT_EQ(before.tp, expected) << "tol " << tol << " offset -" << k;
      EXPECT_EQ(after.fp, 1 - expected);
      EXPECT_EQ(after.fn, 1 - expected);
    }
  }
  // Runs: GT [10, 20), prediction [23, 30): nearest frames 19 and 23, 4 apart.
  EXPECT_EQ(Match({{10, 20}}, {{23, 30}}, 4).tp, 1);
  EXPECT_EQ(Match({{10, 20}}, {{23, 30}}, 3).tp, 0);
  // GT [10, 20), prediction [0, 6): nearest frames 5 and 10, 5 apart.
  EXPECT_EQ(Match({{10, 20}}, {{0, 6}}, 5).tp, 1);
  EXPECT_EQ(Match({{10, 20}}, {{0, 6}}, 4).tp, 0);
  // Overlap matches at tolerance 0.
  EXPECT_EQ(Match({{10, 20}}, {{19, 25}}, 0).tp, 1);
  EXPECT_EQ(Match({{10, 20}}, {{20, 25}}, 0).tp, 0);
}

TEST(MatchClosureEvents, OneToOneGreedyInTimeOrder) {
  // One long predicted run over two GT runs: one match, one miss.
  EventCounts c = Match({{0, 3}, {6, 9}}, {{0, 9}}, 0);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.fn, 1);
  // Two predicted runs near one GT run: one match, one false positive.
  c = Match({{10, 12}}, {{8, 9}, {13, 14}}, 2);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 0);
  // Greedy: the first prediction takes the earliest GT run it can match,
  // the second then takes the next one.
  c = Match({{10, 11}, {14, 15}}, {{12, 13}, {16, 17}}, 2);
  EXPECT_EQ(c.tp, 2);
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.fn, 0);
  // Input order does not matter.
  c = Match({{14, 15}, {10, 11}}, {{16, 17}, {12, 13}}, 2);
  EXPECT_EQ(c.tp, 2);
  // Empty sides.
  c = Match({}, {{1, 2}}, 3);
  EXPECT_EQ(c.fp, 1);
  c = Match({{1, 2}, {5, 6}}, {}, 3);
  EXPECT_EQ(c.fn, 2);
  EXPECT_THROW(Match({}, {}, -1), Error);
}

TEST(EventCounts, Add) {
  EventCounts a{1, 2, 3};
  a.Add({4, 5, 6});
  EXPECT_EQ(a.tp, 5);
  EXPECT_EQ(a.fp, 7);
  EXPECT_EQ(a.fn, 9);
}

}  // namespace
}  // namespace ae
