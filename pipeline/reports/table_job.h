// `avatar-eval table`: renders results.json files as the paper's tables
// (rows = models, columns = per-region landmark MSE and lip-closure F1), from
// the metric values stored in the JSON; nothing is recomputed.
#pragma once

#include <string>
#include <vector>

#include "metrics/table.h"

namespace ae {

struct TableJobOptions {
  std::vector<std::string> results;  // results.json files (one model each)
  // "pooled": one row per file; "task" / "subject": one table per group value
  // (rows = models); "sequence": one row per (model, sequence).
  std::string by = "pooled";
  // Metric names to show; empty = RegionTableColumns() of the results'
  // regions (settings.regions, absent = the paper's five; over several files
  // every region of any of them, in order of first appearance, "all" last).
  std::vector<std::string> columns;
  TableOptions table;  // format, digits, intervals, title (its columns are `columns`)
  std::string out;     // file to write (atomically); empty = return only
  std::string Validate() const;
};

// The rendered text (also written to `out` when set). Throws ae::Error
// (kInput naming the file and field for a malformed results file).
std::string RunTableJob(const TableJobOptions& options);

}  // namespace ae
