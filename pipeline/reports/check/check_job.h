// `avatar-eval check`: compares a results.json (written by `avatar-eval
// score`) against a baseline and decides whether anything regressed. Meant for
// CI; the exit code follows diff's convention (pipeline/cli/exit_codes.h).
//
// Results files: {"schema": "avatar-eval/results", "version": 1, "model": ...,
// "pooled": {"metrics": M}, "groups": {"task": {"descriptive": {"metrics": M}}},
// "sequences": [{"id": "amara_descriptive", "metrics": M}]}, where M maps a
// metric name to {"value": number|null, "unit": "...", "better":
// "lower"|"higher"|"zero"|"none", "ci95": [lo, hi] (optional)}. "groups" and
// "sequences" are optional. Every metric of the baseline is compared: pooled
// ones by name ("mouth.mse_px2"), group ones as "task=descriptive/<metric>",
// sequence ones as "<id>/<metric>".
//
// Tolerances files: {"schema": "avatar-eval/tolerances", "version": 1,
// "default": {"abs": A, "rel": R}, "metrics": {"<glob>": {"abs": A, "rel": R}}}.
// A glob ('*' = any run of characters) matches the metric name without its
// scope. The most specific matching glob wins: the most characters other than
// '*', then the fewest '*', then the alphabetically first. Fields an entry
// leaves out come from "default" (itself 0/0 when absent).
//
// Decision per metric, with d = new - base, allowed = max(abs, rel * |base|)
// and noise = 1e-12 * max(1, |base|) (it absorbs float rounding, so the
// default 0/0 tolerance means "equal up to rounding", and a change of exactly
// the tolerance stays within it):
//   unchanged     |d| <= allowed + noise ("zero" metrics: d = |new| - |base|)
//   improved      beyond it in the good direction (lower: d < 0, higher: d > 0,
//                 zero: |new| < |base|)
//   regressed     beyond it in the bad direction                       FAILS
//   within_noise  regressed, but both values carry ci95 and the new value lies
//                 inside the baseline's ci95 or the two intervals overlap
//                 (max(lo_b, lo_n) <= min(hi_b, hi_n)); does not fail
//   missing       absent or null in the new results                     FAILS
//   added         only in the new results (or null in the baseline); info
//   changed       a "better": "none" metric beyond tolerance; info
// "better": "none" metrics never fail, not even when missing. A null baseline
// value with a null new value is unchanged.
//
// Regions: a file's regions are its "settings": {"regions": [...]} (the
// landmark scheme's; absent = eyebrows, eyes, nose, mouth, jaw), plus "all".
// Metrics of a region both files have are compared as above; the metrics of
// a region only one file has ("R.mse_px2", ...) are not compared.
//
// Comparability (check/comparability.h): before any metric is judged, the two
// files must describe the same evaluation: the same sequences, frame windows,
// GT and avatar content, detector, landmark model, scheme (regions included),
// render settings, rate, bootstrap and scoring settings. Any difference makes
// the check incomparable (CheckResult::incomparable; the CLI exits 2 with a
// table of what differs) unless its category is allowed (--allow), in which
// case the report states the allowed differences at the top. Provenance
// changes (tool version, commit, Embree kernel set) are listed, never refuse.
//
// Folders: --baseline DIR holds one <model>.json per model (files of another
// schema, e.g. tolerances.json, are skipped); --results DIR holds
// <model>/results.json (the layout of Makefile.eval's models/) or
// <model>.json. Every baseline model must have results (else category
// "models"); results without a baseline are listed and not judged.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/reports/check/comparability.h"
#include "pipeline/reports/check/junit.h"

namespace ae {

struct CheckOptions {
  std::string baseline;    // results.json of the reference run, or a folder (see above)
  std::string results;     // results.json of the run under test, or a folder
  std::string tolerances;  // optional tolerances.json
  std::string junit;       // optional JUnit XML output path
  std::string markdown;    // optional Markdown summary (a pull-request comment, a job summary)
  std::string json;        // optional machine-readable verdict (schema avatar-eval/check-verdict)
  // Comparability categories that may differ (ComparabilityCategories()).
  std::vector<std::string> allow;
  // Only list the differences in test data, instrument and provenance
  // (commands included) per model, judge nothing: `make baseline` prints
  // what a new baseline changes.
  bool changes_only = false;

  // Empty when valid, else one line naming the flag, value and constraint.
  std::string Validate() const;
};

enum class MetricBetter { kLower, kHigher, kZero, kNone };

struct FileMetric {
  std::string scope;  // "" for pooled, "task=descriptive", or a sequence id
  std::string name;   // "mouth.mse_px2"
  std::optional<double> value;
  std::string unit;
  MetricBetter better = MetricBetter::kNone;
  std::optional<std::pair<double, double>> ci95;

  // "mouth.mse_px2", "task=descriptive/mouth.mse_px2", "amara_descriptive/..."
  std::string FullName() const;
};

struct MetricsFile {
  std::string path;
  std::string model;
  std::vector<std::string> regions;  // settings.regions (without "all"); absent = the paper's five
  std::vector<FileMetric> metrics;   // pooled, then groups, then sequences
  EvaluationFacts facts;             // what the file says it evaluated
};

// Parses a results document; `path` names it in errors. Throws
// ae::Error(kInput) naming the file, field and value for anything malformed.
MetricsFile ParseMetricsFile(const std::string& text, const std::string& path);
// Reads and parses; a missing or unreadable file is ae::Error(kIo).
MetricsFile ReadMetricsFile(const std::string& path);

struct Tolerance {
  double abs = 0.0;
  double rel = 0.0;
  std::string pattern;  // the glob that supplied it; "" = the default
};

struct ToleranceSet {
  Tolerance fallback;  // "default"
  std::vector<Tolerance> patterns;
  // The most specific matching pattern (see the top of this file), else the default.
  Tolerance For(const std::string& metric_name) const;
};

// '*' matches any run of characters (also none); everything else is literal.
bool GlobMatch(const std::string& pattern, const std::string& text);

ToleranceSet ParseTolerances(const std::string& text, const std::string& path);
ToleranceSet ReadTolerances(const std::string& path);

enum class MetricStatus {
  kUnchanged,
  kImproved,
  kRegressed,
  kWithinNoise,
  kMissing,
  kAdded,
  kChanged
};
const char* StatusName(MetricStatus status);

struct MetricComparison {
  std::string scope;
  std::string name;
  std::string unit;
  MetricBetter better = MetricBetter::kNone;
  std::optional<double> base, now;
  std::optional<std::pair<double, double>> base_ci95, new_ci95;
  Tolerance tolerance;
  double allowed = 0.0;  // max(abs, rel * |base|): the |change| the tolerance allows
  MetricStatus status = MetricStatus::kUnchanged;
  bool fails = false;  // regressed, or missing with a direction

  std::string FullName() const;
  std::string Classname() const;  // JUnit classname: "pooled" or the scope
};

struct CheckResult {
  std::string baseline_model, results_model;
  // Every comparability fact that differs (allowed ones flagged), and the
  // provenance that changed.
  std::vector<FactDifference> differences;
  std::vector<FactDifference> provenance;
  // Non-empty when a difference is not allowed: "differs in frames (9
  // sequences), gt-hash (9 sequences)". Metrics are then not judged
  // (regression stays false).
  std::string incomparable;
  std::vector<MetricComparison> metrics;  // baseline order, then added ones
  int unchanged = 0, improved = 0, regressed = 0, within_noise = 0, missing = 0, added = 0,
      changed = 0;
  bool regression = false;  // any comparison fails -> exit 1
  std::string report;       // table of what moved + one summary line
};

// Compares; the unit and direction of a metric must agree between the files
// (ae::Error(kInput) otherwise). Fills everything but `report`.
CheckResult CompareMetricsFiles(const MetricsFile& baseline, const MetricsFile& results,
                                const ToleranceSet& tolerances,
                                const std::set<std::string>& allow = {});

// The human-readable table of what moved (unchanged metrics only counted) and
// a last summary line "check: PASS|REGRESSED|INCOMPARABLE: ...".
std::string FormatCheckReport(const CheckResult& result, const std::string& baseline_path,
                              const std::string& results_path);

// One testcase per compared (baseline) metric; when incomparable, instead one
// failing testcase per difference (classname "comparability"). `name` names
// the suite ("avatar-eval check" when empty).
JUnitSuite CheckJUnitSuite(const CheckResult& result, const std::string& name = "");

// One model of a check: a file pair, or a model of two folders.
struct ModelCheck {
  std::string model;  // the model name (folder checks: the file's stem)
  std::string baseline_path, results_path;
  CheckResult result;
};

struct CheckRun {
  std::string baseline, results;     // as given
  std::vector<std::string> allowed;  // --allow, sorted
  std::vector<ModelCheck> models;    // baseline order (folder checks: by name)
  // Folder checks: models of the baseline without results (category
  // "models"), and models with results but no baseline (not judged).
  std::vector<FactDifference> model_differences;
  std::vector<std::string> unjudged;
  bool incomparable = false;  // an unallowed difference anywhere -> exit 2
  bool regression = false;    // otherwise, any failing metric -> exit 1
  std::string report;         // the text report of every model + one last summary line
};

// "pass", "regressed" or "incomparable".
const char* VerdictName(const CheckRun& run);

// Reads the files or folders, compares, fills `report`, writes --junit,
// --markdown and --json if asked (each atomically). Throws ae::Error for bad
// options or input (the CLI maps all of them to exit 2).
CheckRun RunCheck(const CheckOptions& options);

}  // namespace ae
