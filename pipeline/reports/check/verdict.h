// The verdict of `avatar-eval check` for CI systems: a Markdown summary (a
// pull-request comment, a GitHub job summary, a GitLab MR note) and a JSON
// document for scripts. The JUnit XML is check_job.h CheckJUnitSuite.
#pragma once

#include <string>

#include "pipeline/reports/check/check_job.h"

namespace ae {

// Markdown: the verdict in the heading; then what makes the check
// incomparable (a table of differences), or the allowed differences; the
// failing metrics, worst first: grouped by model and scope (pooled, a group
// or a sequence), groups ordered by their worst metric, metrics by how far
// beyond the baseline they moved (|change| / |baseline|; a missing metric
// first), with the 95% intervals of both runs; a table per model; and
// collapsed lists of metrics within noise and improved. At most
// kMarkdownRows rows per table (the rest counted), so the summary fits a
// pull-request comment.
std::string CheckMarkdown(const CheckRun& run);
constexpr int kMarkdownRows = 40;

// {"schema": "avatar-eval/check-verdict", "version": 1, "verdict":
// "pass"|"regressed"|"incomparable", "exit_code": 0|1|2, "baseline", "results",
// "allowed": [...], "models": [{"model", "baseline", "results", "verdict",
// "counts": {...}, "differences": [...], "provenance": [...], "metrics":
// [every metric not unchanged: scope, metric, status, unit, better, baseline,
// new, change, relative_change, allowed, baseline_ci95, new_ci95]}],
// "models_without_results": [...], "models_without_baseline": [...]}.
std::string CheckVerdictJson(const CheckRun& run);

}  // namespace ae
