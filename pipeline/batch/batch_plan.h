// `avatar-eval plan`: turns a manifest into a Make fragment with one rule per
// GT shard (fill the GT landmark cache), per (model, sequence shard) (score),
// per model (merge) and the variables Makefile.eval builds tables from. Make
// then runs what is missing or stale, in parallel with -j.
#pragma once

#include <string>

namespace ae {

struct BatchPlanOptions {
  std::string manifest;
  std::string out;        // the fragment to write (atomically), e.g. eval/plan.mk
  long shard_frames = 0;  // split sequences into shards of this many frames; 0 = no split
  std::string frames;     // "A:B": score only this range of every sequence; empty = all
  // CSV timecode rate, Hz, of every CSV input (decoder/coefficient_file.h);
  // 0 = inferred. When set, the score and video rules pass it on.
  double timecode_fps = 0;
  std::string Validate() const;
};

struct BatchPlanResult {
  int sequences = 0, models = 0, shards = 0;
};

// Checks every GT and prediction file exists (one prediction per model and
// sequence, any supported format: ManifestModel::PredictionFor) and that
// both have the same length on the scoring axis, i.e. after `score` puts
// them on the GT's rate (the file's own, else the sequence's fps; a
// prediction's own, else the model's fps, else the sequence's) by linear
// resampling; the message names the file. Score rules pass --fps (the
// sequence's) and, when the model states one, --pred-fps (video rules then
// give every prediction its --pred-fps). The fragment
// refers to the files relative to the working folder when under it, else by
// absolute path.
BatchPlanResult RunBatchPlan(const BatchPlanOptions& options);

}  // namespace ae
