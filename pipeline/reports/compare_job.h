// `avatar-eval compare`: paired comparison of two models scored on the same
// sequences: for each metric B - A with the 95% interval of the difference
// from the same bootstrap draws (metrics/summary.h PairedDifference).
#pragma once

#include <string>

namespace ae {

struct CompareJobOptions {
  std::string a;              // results.json of model A (the reference)
  std::string b;              // results.json of model B
  std::string format = "md";  // md or csv
  std::string Validate() const;
};

// The comparison table as text. Throws ae::Error(kInput) when the two were
// not scored on the same sequences, frame ranges and settings, or with
// different region lists.
std::string RunCompareJob(const CompareJobOptions& options);

}  // namespace ae
