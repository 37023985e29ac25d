// `avatar-eval merge`: combines results of one model (frame-range shards of
// a sequence, and different sequences) into one results folder. Shards are
// concatenated from their exact per-frame arrays, so the merged results are
// bit-identical to scoring the whole range at once. Results of different
// region lists (landmark schemes with other regions) are refused, naming
// both files and both lists.
#pragma once

#include <string>
#include <vector>

namespace ae {

struct MergeJobOptions {
  std::vector<std::string> results;  // results.json files
  std::string out;                   // results folder to write
  std::string model_name;            // override the model label; empty = keep (must agree)
  std::string Validate() const;
};

struct MergeJobResult {
  int sequences = 0;
  long frames = 0;
  std::string results_json;
};

MergeJobResult RunMergeJob(const MergeJobOptions& options);

}  // namespace ae
