// `avatar-eval bench-landmarks`: how good the image landmarks are. For each
// expression distribution asked for (plausible, random, realistic:
// assets/expression_distribution.h; all three by default) renders a held-out
// synthetic set (expression and jitter seeds the training default does not
// use, one pair per distribution; all built-in identities), runs the image
// detector with and without the Ceres refinement, and compares both with the
// oracle, per distribution:
//   RMSE per region (px, over found frames and every landmark of the region),
//   lip-closure agreement (closed = the mouth's opening, `score`'s rule:
//   metrics/frame_record.h LipGap <= closure_px; precision / recall / F1 of
//   image closure against oracle closure),
//   the oracle's closed-frame fraction, face-found rate and per-frame cost
//   on one core.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "assets/expression_distribution.h"
#include "landmarks/detector.h"
#include "landmarks/shape_model.h"
#include "pipeline/jobs/train_landmarks_job.h"

namespace ae {

struct BenchLandmarksOptions {
  // Avatars, frames per avatar (per distribution), render and jitter
  // settings. set.mix is not used: each distribution renders alone, with
  // seeds set.expression_seed + k and set.jitter_seed + k for the k-th
  // distribution of the enum (plausible 1001 / 2002 as before the
  // distributions existed, random 1002 / 2003, realistic 1003 / 2004).
  RenderSetOptions set = [] {
    RenderSetOptions s;
    s.frames_per_avatar = 334;  // 3 identities -> 1002 frames
    s.expression_seed = 1001;   // training uses 1 / 2 by default
    s.jitter_seed = 2002;
    return s;
  }();
  // Benched one after the other, in this order; no distribution twice. Not
  // used with set.expressions: its rows are one pass (jitter seed
  // set.jitter_seed).
  std::vector<ExpressionDistribution> distributions = AllExpressionDistributions();
  std::string model;  // empty = LandmarkModelFor(the first avatar)
  FaceFinderOptions face;
  int passes = 2;                    // DetectorOptions::passes
  bool parts = true;                 // use the part models installed beside the model
  bool cnn = true;                   // use the CNN part models installed beside the model
  std::string evaluator = "native";  // DetectorOptions::evaluator
  RefineOptions refine;
  float closure_px = 2.0f;
  bool quiet = false;

  std::string Validate() const;
};

struct BenchVariant {
  std::string name;                    // "haar+kazemi" or "haar+kazemi+ceres"
  std::map<std::string, double> rmse;  // region (and "all") -> RMSE, px
  std::map<std::string, double> mean;  // region -> mean Euclidean distance, px
  double closure_precision = 0, closure_recall = 0, closure_f1 = 0;
  long closure_tp = 0, closure_fp = 0, closure_fn = 0, closure_tn = 0;
  double ms_per_frame = 0;  // detection (+ refinement), one thread
};

// The bench of one distribution (or of the rows of set.expressions).
struct BenchDistribution {
  ExpressionDistribution distribution = ExpressionDistribution::kPlausible;
  std::string name;  // the distribution's name, or "rows of FILE"
  uint64_t expression_seed = 0, jitter_seed = 0;
  long frames = 0;
  long found = 0;
  long oracle_closed = 0;  // frames the oracle calls closed
  // Means over found frames.
  double face_ms = 0, convert_ms = 0, fit_ms = 0, cnn_ms = 0, refine_ms = 0;
  std::vector<BenchVariant> variants;
  // The same variants on each avatar's frames alone, in
  // RenderSetOptions::avatars order (the bars hold per avatar).
  std::vector<std::vector<BenchVariant>> per_avatar;
};

struct BenchLandmarksResult {
  std::vector<BenchDistribution> distributions;  // in BenchLandmarksOptions::distributions order
  std::string table;  // the readable tables (markdown), ends with a newline

  // The bench of `d`; throws ae::Error(kUsage) when it was not benched.
  const BenchDistribution& Of(ExpressionDistribution d) const;
};

BenchLandmarksResult RunBenchLandmarksJob(const BenchLandmarksOptions& options);

}  // namespace ae
