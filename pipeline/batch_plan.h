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
  std::string Validate() const;
};

struct BatchPlanResult {
  int sequences = 0, models = 0, shards = 0;
};

// Checks every GT and prediction file exists and has the same length (the
// message names the file); the fragment refers to them by absolute path.
BatchPlanResult RunBatchPlan(const BatchPlanOptions& options);

}  // namespace ae
