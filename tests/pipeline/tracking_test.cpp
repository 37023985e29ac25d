// Tracking in `score` (issue 14): frame t is tracked from frame t - 1 and
// found from scratch at multiples of the track interval, so a frame's
// landmarks do not depend on the range it is scored in. Shards cut inside a
// track merge to the whole bit for bit, thread counts give the same bytes,
// and nearly every frame between keyframes keeps its tracked fit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "assets/builtin.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "landmarks/anchors.h"
#include "landmarks/landmarks.h"
#include "metrics/frame_record.h"
#include "metrics/results_io.h"
#include "pipeline/batch/merge_job.h"
#include "pipeline/jobs/landmarks_job.h"
#include "pipeline/scoring/frame_landmarks.h"
#include "pipeline/scoring/score_job.h"
#include "tests/test_dirs.h"
#include "tests/test_folders.h"

namespace ae {
namespace {

std::string Demo(const std::string& rel) { return std::string(AE_ASSET_DIR) + "/demo/" + rel; }

ScoreJobOptions Options(const std::string& dir) {
  ScoreJobOptions o;
  o.avatar = "amara";
  o.gt = Demo("gt/amara_descriptive.npy");
  o.pred = Demo("predictions/delay_80ms/amara_descriptive.npy");
  o.model_name = "delay_80ms";
  o.detector = "image";
  o.use_cache = false;
  o.render.threads = 2;
  o.summary.bootstrap.resamples = 50;
  o.out = dir;
  return o;
}

TEST(Tracking, ShardsCutInsideATrackMergeToTheWholeBitForBit) {
  const std::string dir = test::FreshTmpDir("tracking_shards");
  ScoreJobOptions o = Options(dir + "/whole");
  ASSERT_EQ(o.track_interval, 16);
  o.frames = "1003:1043";  // starts and ends inside tracks
  const ScoreJobResult whole = RunScoreJob(o);
  EXPECT_NE(whole.results.settings.detector_id.find("+track16"), std::string::npos)
      << whole.results.settings.detector_id;
  // Frames 1004..1042 minus the keyframes 1008, 1024, 1040 (and the warm-up
  // before 1003) are tracked; a lost track would lower this.
  EXPECT_GT(whole.timings.tracked_fraction, 0.8);
  o.frames = "1003:1021";
  o.out = dir + "/a";
  RunScoreJob(o);
  o.frames = "1021:1043";
  o.out = dir + "/b";
  RunScoreJob(o);
  MergeJobOptions m;
  m.results = {dir + "/a/results.json", dir + "/b/results.json"};
  m.out = dir + "/merged";
  RunMergeJob(m);
  test::ExpectSameFolder(dir + "/whole", dir + "/merged");
}

TEST(Tracking, ResultsDoNotDependOnTheThreadCount) {
  const std::string dir = test::FreshTmpDir("tracking_threads");
  ScoreJobOptions o = Options(dir + "/1");
  o.frames = "1010:1060";
  o.render.threads = 1;
  RunScoreJob(o);
  o.render.threads = 3;
  o.out = dir + "/3";
  RunScoreJob(o);
  test::ExpectSameFolder(dir + "/1", dir + "/3");
}

TEST(Tracking, TheDetectorIdNamesTheInterval) {
  EXPECT_EQ(TrackIntervalOf("haar+kazemi+parts+cnn+track16"), 16);
  EXPECT_EQ(TrackIntervalOf("haar+kazemi+parts+cnn+ceres+track8"), 8);
  EXPECT_EQ(TrackIntervalOf("haar+kazemi+parts+cnn"), 1);
  EXPECT_EQ(TrackIntervalOf("oracle"), 1);
  EXPECT_THROW(TrackIntervalOf("haar+kazemi+track"), Error);
  EXPECT_THROW(TrackIntervalOf("haar+kazemi+trackx"), Error);
}

TEST(Tracking, IntervalOneDetectsEveryFrameFromScratch) {
  const std::string dir = test::FreshTmpDir("tracking_off");
  ScoreJobOptions o = Options(dir + "/off");
  o.frames = "1000:1020";
  o.track_interval = 1;
  const ScoreJobResult off = RunScoreJob(o);
  EXPECT_EQ(off.timings.tracked_fraction, 0.0);
  EXPECT_EQ(off.results.settings.detector_id.find("+track"), std::string::npos);
  o.track_interval = 0;
  EXPECT_THROW(RunScoreJob(o), Error);
}

// Image landmarks of a sequence against the oracle: RMSE (px) of the
// mouth and of all points over visible oracle points, and closure F1
// (score's LipGap rule).
struct Accuracy {
  double mouth = 0, all = 0, f1 = 0;
  long tracked = 0;
};

Accuracy Measure(const std::string& avatar, const std::string& coeffs, const std::string& frames,
                 int track_interval, const std::string& dir) {
  LandmarksJobOptions o;
  o.avatar = avatar;
  o.coeffs = coeffs;
  o.frames = frames;
  o.render.threads = 2;
  o.detector = "oracle";
  o.out = dir + "/oracle";
  RunLandmarksJob(o);
  o.detector = "image";
  o.track_interval = track_interval;
  o.out = dir + "/image" + std::to_string(track_interval);
  Accuracy acc;
  acc.tracked = RunLandmarksJob(o).tracked;
  const Landmarks oracle = ReadLandmarks(dir + "/oracle");
  const Landmarks image = ReadLandmarks(o.out);
  const std::string path = ResolveAvatar(avatar);
  Avatar a = LoadAvatar(path);
  const LandmarkRegions regions = MetricRegionsOf(ApplyAvatarLandmarks(path, {}, &a).scheme);
  int mouth = -1;
  for (size_t r = 0; r < regions.names.size(); ++r)
    if (regions.names[r] == "mouth") mouth = static_cast<int>(r);
  EXPECT_GE(mouth, 0);
  double sq[2] = {0, 0};
  long n[2] = {0, 0}, tp = 0, fp = 0, fn = 0;
  for (int t = 0; t < oracle.frames; ++t) {
    const LandmarkFrame g{oracle.frame_xy(t), oracle.frame_visibility(t), oracle.found[t] != 0};
    const LandmarkFrame p{image.frame_xy(t), image.frame_visibility(t), image.found[t] != 0};
    FrameRecord rec;
    ScoreLandmarkFrame(regions, g, p, 2.0, &rec);
    const int all = static_cast<int>(regions.names.size()) - 1;
    for (int k = 0; k < 2; ++k) {
      const int r = k == 0 ? mouth : all;
      sq[k] += rec.sq_px2[r];
      n[k] += rec.count[r];
    }
    tp += rec.gt_closed && rec.pred_closed;
    fp += !rec.gt_closed && rec.pred_closed;
    fn += rec.gt_closed && !rec.pred_closed;
  }
  acc.mouth = std::sqrt(sq[0] / n[0]);
  acc.all = std::sqrt(sq[1] / n[1]);
  acc.f1 = tp > 0 ? 2.0 * tp / (2.0 * tp + fp + fn) : 0.0;
  return acc;
}

// Tracking keeps the detector's accuracy: on a capture-like GT sequence and
// on a sequence whose every frame is an independent random expression (the
// hardest case for a track: the previous frame's face says little about
// this one), tracked landmarks are within 0.05 px RMSE and 0.02 closure F1
// of finding every frame from scratch, and nearly every frame between
// keyframes keeps its tracked fit.
TEST(Tracking, KeepsTheDetectorsAccuracyOnRealAndRandomMotion) {
  const std::string dir = test::FreshTmpDir("tracking_accuracy");
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> random(150 * 52);
  for (float& v : random) v = std::pow(u(rng), 3.0f);  // sparse, like expressions
  WriteNpy(dir + "/random.npy", {150, 52}, random.data());
  struct Seq {
    const char* avatar;
    std::string coeffs;
    const char* frames;
  };
  for (const Seq& q : {Seq{"kenji", Demo("gt/kenji_conversation.npy"), "300:450"},
                       Seq{"amara", dir + "/random.npy", ""}}) {
    const std::string sub = dir + "/" + q.avatar;
    const Accuracy scratch = Measure(q.avatar, q.coeffs, q.frames, 1, sub);
    const Accuracy tracked = Measure(q.avatar, q.coeffs, q.frames, 16, sub);
    std::printf(
        "%s %s: mouth %.3f -> %.3f px, all %.3f -> %.3f px, F1 %.3f -> %.3f, %ld of 150 "
        "frames tracked\n",
        q.avatar, q.coeffs.c_str(), scratch.mouth, tracked.mouth, scratch.all, tracked.all,
        scratch.f1, tracked.f1, tracked.tracked);
    EXPECT_EQ(scratch.tracked, 0);
    EXPECT_GE(tracked.tracked, 135) << q.avatar;  // 150 minus 10 keyframes, few lost
    EXPECT_LE(tracked.mouth, scratch.mouth + 0.05) << q.avatar;
    EXPECT_LE(tracked.all, scratch.all + 0.05) << q.avatar;
    EXPECT_GE(tracked.f1, scratch.f1 - 0.02) << q.avatar;
  }
}

}  // namespace
}  // namespace ae
