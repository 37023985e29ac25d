#include "pipeline/batch/merge_job.h"

#include "decoder/error.h"
#include "metrics/frame_record.h"
#include "metrics/results_io.h"
#include "pipeline/io/staged_output.h"
#include "pipeline/io/version.h"

namespace ae {

std::string MergeJobOptions::Validate() const {
  if (results.empty()) return "RESULTS: at least one results.json is required";
  if (out.empty()) return "--out: the results folder is required";
  return "";
}

MergeJobResult RunMergeJob(const MergeJobOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  std::vector<Results> parts;
  for (const std::string& path : o.results) {
    parts.push_back(ReadResults(path));
    if (!o.model_name.empty()) parts.back().model = o.model_name;
  }
  for (size_t i = 1; i < parts.size(); ++i)
    if (parts[i].settings.summary.regions != parts[0].settings.summary.regions)
      throw InputError("merge: " + o.results[i] + " has the regions " +
                       RegionListText(parts[i].settings.summary.regions) + ", " + o.results[0] +
                       " has " + RegionListText(parts[0].settings.summary.regions) +
                       ": results of different region lists do not merge");
  const Results merged = MergeResults(parts);
  StagedOutput staged(o.out);
  WriteResults(merged, {kToolVersion, ToolCommit()},
               [&](const std::string& name) { return staged.Path(name); });
  staged.Commit();
  MergeJobResult r;
  r.sequences = static_cast<int>(merged.sequences.size());
  for (const SequenceScore& s : merged.sequences) r.frames += static_cast<long>(s.frames.size());
  r.results_json = staged.dir() + "/results.json";
  return r;
}

}  // namespace ae
