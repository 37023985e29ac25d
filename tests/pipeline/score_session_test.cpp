// A ScoreSession scoring many items gives each the bytes a fresh RunScoreJob
// gives it (whatever it scored before, with fewer or more workers, GT cached
// or not), and refuses an item of other session settings by name.
#include "pipeline/scoring/score_session.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "tests/test_dirs.h"
#include "tests/test_folders.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string Demo(const std::string& rel) { return std::string(AE_ASSET_DIR) + "/demo/" + rel; }

struct Item {
  std::string gt, pred, frames;
  int threads;
};

ScoreJobOptions Options(const std::string& detector, const std::string& cache, const Item& it,
                        const std::string& out) {
  ScoreJobOptions o;
  o.avatar = "kenji";
  o.detector = detector;
  o.gt = Demo("gt/" + it.gt + ".npy");
  o.pred = Demo("predictions/" + it.pred + "/" + it.gt + ".npy");
  o.frames = it.frames;
  o.cache_dir = cache;
  o.render.threads = it.threads;
  o.summary.bootstrap.resamples = 100;
  o.summary.bootstrap.block_frames = 5;
  o.out = out;
  return o;
}

// Items in an order that reuses workers across GTs, ranges and worker
// counts; the same (GT, range) twice, so the second finds the GT cached.
const std::vector<Item> kItems = {
    {"kenji_descriptive", "delay_80ms", "600:616", 2},
    {"kenji_conversation", "noise_0.05", "610:622", 2},
    {"kenji_descriptive", "smooth_s4", "600:616", 2},
    {"kenji_descriptive", "mean_face", "603:606", 2},
};

void ExpectSessionMatchesFreshJobs(const std::string& detector) {
  const std::string dir = test::FreshTmpDir("session_" + detector);
  // Fresh jobs, each with its own cache (the GT computed every time).
  for (size_t i = 0; i < kItems.size(); ++i)
    RunScoreJob(Options(detector, dir + "/cache_fresh_" + std::to_string(i), kItems[i],
                        dir + "/fresh_" + std::to_string(i)));
  ScoreSession session(Options(detector, dir + "/cache", kItems[0], ""));
  for (size_t i = 0; i < kItems.size(); ++i) {
    const ScoreJobResult r = session.Score(
        Options(detector, dir + "/cache", kItems[i], dir + "/session_" + std::to_string(i)));
    EXPECT_EQ(r.gt_from_cache, i == 2) << i;
    test::ExpectSameFolder(dir + "/fresh_" + std::to_string(i),
                           dir + "/session_" + std::to_string(i));
  }
}

TEST(ScoreSession, ItemsAreByteIdenticalToFreshJobsWithTheOracle) {
  ExpectSessionMatchesFreshJobs("oracle");
}

TEST(ScoreSession, ItemsAreByteIdenticalToFreshJobsWithTheImageDetector) {
  ExpectSessionMatchesFreshJobs("image");
}

TEST(ScoreSession, AnItemWithOtherSessionSettingsIsRefusedByName) {
  const std::string dir = test::FreshTmpDir("session_mismatch");
  ScoreSession session(Options("oracle", dir + "/cache", kItems[0], ""));
  ScoreJobOptions o = Options("oracle", dir + "/cache", kItems[1], "");
  EXPECT_EQ(session.Mismatch(o), "");
  o.render.spp = 4;
  EXPECT_EQ(session.Mismatch(o), "--spp: '4' vs the session's '1'");
  try {
    session.Score(o);
    FAIL() << "an item at 4 spp was scored by a 1-spp session";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
    EXPECT_NE(std::string(e.what()).find("--spp"), std::string::npos) << e.what();
  }
  o = Options("oracle", dir + "/cache", kItems[1], "");
  o.avatar = "amara";
  EXPECT_EQ(session.Mismatch(o), "--avatar: 'amara' vs the session's 'kenji'");
}

}  // namespace
}  // namespace ae
