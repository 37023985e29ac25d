// The batch progress line (pipeline/batch/batch_progress.h): counts over the
// items files of a folder, this run's rate and ETA, and one log line a
// minute shared by every process of a run.
#include "pipeline/batch/batch_progress.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/scoring/score_items.h"
#include "tests/test_dirs.h"

namespace fs = std::filesystem;

namespace ae {
namespace {

// A batch folder with `n` items of 50 frames each (two items files).
std::vector<ScoreItem> MakeBatch(const std::string& dir, int n) {
  fs::create_directories(dir + "/batches");
  std::vector<ScoreItem> a, b;
  for (int i = 0; i < n; ++i) {
    ScoreItem it;
    it.avatar = "amara";
    it.gt = "gt.npy";
    it.pred = "pred.npy";
    it.frames = "600:650";
    it.out = dir + "/shards/m/s" + std::to_string(i);
    (i % 2 ? b : a).push_back(it);
  }
  WriteScoreItems(dir + "/batches/avatar-0.items.json", a);
  WriteScoreItems(dir + "/batches/avatar-1.items.json", b);
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void Finish(const ScoreItem& it, std::time_t when) {
  fs::create_directories(it.out);
  const std::string p = it.out + "/results.json";
  std::ofstream(p) << "{}";
  const auto now_sys = std::chrono::system_clock::now();
  const auto now_file = fs::file_time_type::clock::now();
  fs::last_write_time(p, now_file + (std::chrono::system_clock::from_time_t(when) - now_sys));
}

TEST(BatchProgress, CountsShardsThisRunsFramesAndEta) {
  const std::string dir = test::FreshTmpDir("batch_progress_counts");
  const std::vector<ScoreItem> items = MakeBatch(dir, 10);
  const std::time_t start = std::time(nullptr) - 100;
  Finish(items[0], start - 500);  // done by an earlier run
  Finish(items[1], start + 10);
  Finish(items[2], start + 40);
  BatchProgress p(dir + "/batches", start, false);
  const BatchSnapshot s = p.Measure(start + 40);
  EXPECT_EQ(s.total, 10);
  EXPECT_EQ(s.done, 3);
  EXPECT_EQ(s.done_this_run, 2);
  EXPECT_EQ(s.frames_this_run, 100);
  EXPECT_DOUBLE_EQ(s.elapsed_s, 40);
  EXPECT_DOUBLE_EQ(s.eta_s, 20.0 * 7);  // 20 s a shard, 7 to go
  EXPECT_EQ(FormatBatchSnapshot(s),
            "batch: 3/10 shards (30%), 100 frames in 40 s (2.5 frames/s), ETA 2 min 20 s "
            "(1 fresh)");
  BatchSnapshot none;
  none.total = 4;
  none.elapsed_s = 3700;
  EXPECT_EQ(FormatBatchSnapshot(none),
            "batch: 0/4 shards (0%), 0 frames in 1 h 01 min (0.0 frames/s), ETA -");
}

TEST(BatchProgress, LogsTheFirstLineThenOneAMinuteAndTheLastOnce) {
  const std::string dir = test::FreshTmpDir("batch_progress_log");
  const std::vector<ScoreItem> items = MakeBatch(dir, 3);
  const std::time_t start = std::time(nullptr) - 1000;
  // Two processes of one run share the turn.
  BatchProgress a(dir + "/batches", start, false), b(dir + "/batches", start, false);
  EXPECT_TRUE(a.TakeLogTurn(start + 5, false));  // the run's first line
  EXPECT_FALSE(b.TakeLogTurn(start + 30, false));
  EXPECT_FALSE(a.TakeLogTurn(start + 64, false));
  EXPECT_TRUE(b.TakeLogTurn(start + 65, false));  // a minute after the first
  EXPECT_FALSE(a.TakeLogTurn(start + 70, false));
  EXPECT_TRUE(a.TakeLogTurn(start + 71, true));  // the last line: always, once
  EXPECT_FALSE(b.TakeLogTurn(start + 72, true));
  // A new run starts over.
  BatchProgress c(dir + "/batches", start + 500, false);
  EXPECT_TRUE(c.TakeLogTurn(start + 501, false));

  Finish(items[0], start + 600);
  BatchProgress d(dir + "/batches", start + 590, false);
  EXPECT_NE(d.Report(start + 600), "");  // its run's first line
  EXPECT_EQ(d.Report(start + 610), "");
  Finish(items[1], start + 620);
  Finish(items[2], start + 630);
  EXPECT_EQ(d.Report(start + 630),
            "batch: 3/3 shards (100%), 150 frames in 40 s (3.8 frames/s), done");
}

}  // namespace
}  // namespace ae
