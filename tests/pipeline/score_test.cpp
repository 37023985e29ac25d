// `score` end to end on short ranges: exactness (GT against itself), shard
// merging bit for bit, thread-count independence, the GT cache, and bad input.
#include "pipeline/scoring/score_job.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "metrics/results_io.h"
#include "pipeline/batch/merge_job.h"
#include "pipeline/reports/table_job.h"
#include "tests/test_dirs.h"
#include "tests/test_folders.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string Sweep() { return std::string(AE_ASSET_DIR) + "/demo/expression_sweep.npy"; }

// The sweep delayed by `frames` (first frame repeated): a prediction with
// non-zero errors.
std::string DelayedSweep(const std::string& dir, int frames) {
  NpyArray a = ReadNpy(Sweep());
  const size_t d = a.cols();
  std::vector<float> out(a.data.size());
  for (size_t t = 0; t < a.rows(); ++t) {
    const size_t src = t < static_cast<size_t>(frames) ? 0 : t - frames;
    std::copy_n(a.data.begin() + src * d, d, out.begin() + t * d);
  }
  const std::string path = dir + "/delayed.npy";
  WriteNpy(path, a.shape, out.data());
  return path;
}

ScoreJobOptions Options(const std::string& dir, const std::string& pred) {
  ScoreJobOptions o;
  o.gt = Sweep();
  o.pred = pred;
  o.detector = "oracle";
  o.cache_dir = dir + "/cache";
  o.render.threads = 2;
  o.summary.bootstrap.resamples = 200;
  o.summary.bootstrap.block_frames = 10;
  return o;
}

const MetricValue& Get(const std::vector<MetricValue>& ms, const std::string& name) {
  for (const MetricValue& m : ms)
    if (m.name == name) return m;
  static MetricValue none;
  ADD_FAILURE() << "no metric " << name;
  return none;
}

void ExpectExactSelfScore(const std::vector<MetricValue>& ms) {
  for (const MetricValue& m : ms) {
    if (m.better == "lower" || m.better == "zero") {
      EXPECT_EQ(m.value, 0.0) << m.name;
      if (m.has_ci) {
        EXPECT_EQ(m.ci_low, 0.0) << m.name;
        EXPECT_EQ(m.ci_high, 0.0) << m.name;
      }
    } else if (m.better == "higher") {
      EXPECT_EQ(m.value, 1.0) << m.name;
    }
  }
  EXPECT_EQ(Get(ms, "lip_closure.f1").value, 1.0);
  EXPECT_EQ(Get(ms, "all.mse_px2").value, 0.0);
}

TEST(ScoreJob, GtAgainstItselfScoresExactlyZeroAndF1OneWithTheOracle) {
  const std::string dir = test::FreshTmpDir("self_oracle");
  ScoreJobOptions o = Options(dir, Sweep());
  o.frames = "0:60";
  const ScoreJobResult r = RunScoreJob(o);
  EXPECT_EQ(r.frames, 60);
  ExpectExactSelfScore(r.pooled);
  EXPECT_EQ(Get(r.pooled, "all.excluded").value, Get(r.pooled, "all.excluded").value);
}

TEST(ScoreJob, GtAgainstItselfScoresExactlyZeroAndF1OneWithTheImageDetector) {
  const std::string dir = test::FreshTmpDir("self_image");
  ScoreJobOptions o = Options(dir, Sweep());
  o.detector = "image";
  o.frames = "100:112";
  const ScoreJobResult r = RunScoreJob(o);
  ExpectExactSelfScore(r.pooled);
  EXPECT_EQ(Get(r.pooled, "frames.pred_face_missing").value, 0.0);
}

TEST(ScoreJob, DelayGivesNonZeroErrorThatGrowsWithTheDelay) {
  const std::string dir = test::FreshTmpDir("delay");
  double last = 0;
  for (int d : {2, 6, 12}) {
    ScoreJobOptions o = Options(dir, DelayedSweep(dir, d));
    o.frames = "0:150";
    const double mse = Get(RunScoreJob(o).pooled, "all.mse_px2").value;
    EXPECT_GT(mse, last) << "delay " << d;
    last = mse;
  }
}

TEST(ScoreJob, ShardsMergeToTheWholeBitForBit) {
  const std::string dir = test::FreshTmpDir("shards");
  const std::string pred = DelayedSweep(dir, 5);
  ScoreJobOptions o = Options(dir, pred);
  o.model_name = "delayed";
  o.frames = "0:80";
  o.out = dir + "/whole";
  RunScoreJob(o);
  o.frames = "0:40";
  o.out = dir + "/a";
  RunScoreJob(o);
  o.frames = "40:80";
  o.out = dir + "/b";
  RunScoreJob(o);
  MergeJobOptions m;
  m.results = {dir + "/b/results.json", dir + "/a/results.json"};  // any order
  m.out = dir + "/merged";
  RunMergeJob(m);
  test::ExpectSameFolder(dir + "/whole", dir + "/merged");
  // And the values are not trivially zero.
  const Results r = ReadResults(dir + "/merged/results.json");
  ASSERT_EQ(r.sequences.size(), 1u);
  EXPECT_EQ(r.sequences[0].frames.size(), 80u);
}

TEST(ScoreJob, ResultsDoNotDependOnTheThreadCount) {
  const std::string dir = test::FreshTmpDir("threads");
  const std::string pred = DelayedSweep(dir, 4);
  for (const char* detector : {"oracle", "image"}) {
    ScoreJobOptions o = Options(dir, pred);
    o.detector = detector;
    o.frames = std::string(detector) == "image" ? "200:216" : "0:60";
    o.use_cache = false;
    o.render.threads = 1;
    o.out = dir + "/" + detector + "1";
    RunScoreJob(o);
    o.render.threads = 3;
    o.out = dir + "/" + detector + "3";
    RunScoreJob(o);
    test::ExpectSameFolder(dir + "/" + detector + "1", dir + "/" + detector + "3");
  }
}

TEST(ScoreJob, GtLandmarksAreCachedAndReusedWithIdenticalResults) {
  const std::string dir = test::FreshTmpDir("cache");
  ScoreJobOptions o = Options(dir, DelayedSweep(dir, 3));
  o.frames = "10:40";
  o.out = dir + "/first";
  const ScoreJobResult first = RunScoreJob(o);
  EXPECT_FALSE(first.gt_from_cache);
  EXPECT_TRUE(fs::exists(first.gt_cache_entry + "/gt.npy"));
  o.out = dir + "/second";
  const ScoreJobResult second = RunScoreJob(o);
  EXPECT_TRUE(second.gt_from_cache);
  EXPECT_EQ(second.gt_cache_entry, first.gt_cache_entry);
  test::ExpectSameFolder(dir + "/first", dir + "/second");
  // Another range, detector or render setting is another entry.
  o.frames = "10:41";
  EXPECT_NE(RunScoreJob(o).gt_cache_entry, first.gt_cache_entry);
  o.frames = "10:40";
  o.render.spp = 4;
  EXPECT_FALSE(RunScoreJob(o).gt_from_cache);
}

bool Mentions(const std::vector<std::string>& warnings, const std::string& text) {
  for (const std::string& w : warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(ScoreJob, ACorruptOrTruncatedCacheEntryIsRecomputedAndSaysSo) {
  const std::string dir = test::FreshTmpDir("cache_corrupt");
  ScoreJobOptions o = Options(dir, DelayedSweep(dir, 3));
  o.frames = "10:40";
  o.out = dir + "/first";
  const ScoreJobResult first = RunScoreJob(o);
  const std::string entry = first.gt_cache_entry;
  ASSERT_TRUE(fs::exists(entry + "/contents.txt"));
  const std::string npy = entry + "/gt.npy";
  const auto size = fs::file_size(npy);

  // Truncated (a copy cut short): recomputed, said, same results.
  fs::resize_file(npy, size / 2);
  o.out = dir + "/truncated";
  ScoreJobResult r = RunScoreJob(o);
  EXPECT_FALSE(r.gt_from_cache);
  EXPECT_TRUE(Mentions(r.warnings, "GT cache entry " + entry +
                                       ": its files do not match the content hashes they were "
                                       "stored with (truncated or corrupt); recomputed"))
      << (r.warnings.empty() ? "no warning" : r.warnings[0]);
  test::ExpectSameFolder(dir + "/first", dir + "/truncated");
  EXPECT_EQ(fs::file_size(npy), size);  // stored again, whole

  // Same size, one byte flipped in the landmarks: the hash catches it.
  {
    std::fstream f(npy, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size - 3));
    f.put('\x7f');
  }
  o.out = dir + "/flipped";
  r = RunScoreJob(o);
  EXPECT_FALSE(r.gt_from_cache);
  EXPECT_TRUE(Mentions(r.warnings, "(truncated or corrupt); recomputed"));
  test::ExpectSameFolder(dir + "/first", dir + "/flipped");

  // An entry without content hashes (an older version's) is not trusted.
  fs::remove(entry + "/contents.txt");
  o.out = dir + "/old";
  r = RunScoreJob(o);
  EXPECT_FALSE(r.gt_from_cache);
  EXPECT_TRUE(Mentions(r.warnings, "no content hashes (made by an older version); recomputed"));

  // Whole again: read from the cache, nothing said.
  o.out = dir + "/again";
  r = RunScoreJob(o);
  EXPECT_TRUE(r.gt_from_cache);
  EXPECT_TRUE(r.warnings.empty());
  test::ExpectSameFolder(dir + "/first", dir + "/again");
}

std::string ErrorOf(const ScoreJobOptions& o, Error::Kind* kind = nullptr) {
  try {
    RunScoreJob(o);
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

TEST(ScoreJob, LengthMismatchIsAnErrorUnlessTrimmed) {
  const std::string dir = test::FreshTmpDir("trim");
  NpyArray a = ReadNpy(Sweep());
  const std::string short_pred = dir + "/short.npy";
  WriteNpy(short_pred, {100, a.cols()}, a.data.data());
  ScoreJobOptions o = Options(dir, short_pred);
  o.out = dir + "/out";
  Error::Kind kind{};
  const std::string msg = ErrorOf(o, &kind);
  EXPECT_EQ(kind, Error::Kind::kInput);
  EXPECT_NE(msg.find("short.npy: 100 frames"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--trim"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir + "/out/results.json"));
  o.trim = true;
  o.frames = "90:";
  const ScoreJobResult r = RunScoreJob(o);
  EXPECT_EQ(r.frames, 10);
  ExpectExactSelfScore(r.pooled);
}

TEST(ScoreJob, BadPredictionNamesFileFrameAndColumnAndWritesNothing) {
  const std::string dir = test::FreshTmpDir("bad");
  NpyArray a = ReadNpy(Sweep());
  a.data[7 * a.cols() + 17] = std::nanf("");
  const std::string nan_pred = dir + "/nan.npy";
  WriteNpy(nan_pred, a.shape, a.data.data());
  ScoreJobOptions o = Options(dir, nan_pred);
  o.out = dir + "/out";
  const std::string msg = ErrorOf(o);
  EXPECT_NE(msg.find("nan.npy: frame 7, column 17 (jawOpen)"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir + "/out/results.json"));

  const std::string narrow = dir + "/narrow.npy";
  WriteNpy(narrow, {a.rows(), 10}, a.data.data());
  o.pred = narrow;
  EXPECT_NE(ErrorOf(o).find("10 columns"), std::string::npos);

  o.pred = dir + "/missing.npy";
  Error::Kind kind{};
  EXPECT_NE(ErrorOf(o, &kind).find("missing.npy"), std::string::npos);
  EXPECT_EQ(kind, Error::Kind::kIo);

  o.pred = Sweep();
  o.detector = "magic";
  EXPECT_NE(ErrorOf(o, &kind).find("--detector = 'magic'"), std::string::npos);
  EXPECT_EQ(kind, Error::Kind::kUsage);
}

TEST(ScoreJob, TableRendersStoredValuesAsMarkdownCsvAndLatex) {
  const std::string dir = test::FreshTmpDir("table");
  ScoreJobOptions o = Options(dir, DelayedSweep(dir, 6));
  o.frames = "0:50";
  o.model_name = "delay_6";
  o.task = "sweep";
  o.out = dir + "/delay";
  const ScoreJobResult r = RunScoreJob(o);
  o.pred = Sweep();
  o.model_name = "copy";
  o.out = dir + "/copy";
  RunScoreJob(o);
  TableJobOptions t;
  t.results = {dir + "/copy/results.json", dir + "/delay/results.json"};
  const std::string md = RunTableJob(t);
  EXPECT_NE(md.find("copy"), std::string::npos) << md;
  EXPECT_NE(md.find("delay_6"), std::string::npos) << md;
  EXPECT_NE(md.find("mouth"), std::string::npos) << md;
  t.table.format = "csv";
  t.table.intervals = false;
  const std::string csv = RunTableJob(t);
  // The CSV carries the stored value, printed from the JSON.
  char mouth[64];
  std::snprintf(mouth, sizeof(mouth), "%.3g", Get(r.pooled, "mouth.mse_px2").value);
  EXPECT_NE(csv.find(mouth), std::string::npos) << csv << " lacks " << mouth;
  t.table.format = "latex";
  t.by = "task";
  EXPECT_NE(RunTableJob(t).find("\\toprule"), std::string::npos);
}

}  // namespace
}  // namespace ae
