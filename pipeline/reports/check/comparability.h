// Whether a baseline and a results file describe the same evaluation, so that
// comparing their metrics means something (`avatar-eval check`, issue 17).
//
// A results.json states its test data (the sequences, each one's frame window,
// GT content and avatar content) and its instrument (detector, landmark model,
// scheme, render, scoring rate, bootstrap, scoring settings). `check` judges
// metrics only when baseline and results agree on every one of these facts;
// each fact belongs to a category, and the user may allow a category to
// differ (`--allow frames`), in which case the report states it at the top.
// The prediction (pred, pred_hash, pred_input) is what is being tested and is
// never compared here. Provenance (tool version and commit, the Embree kernel
// set, the command per sequence) is reported when it changed, never refuses.
//
// A fact absent from both files (older or hand-written files) agrees; absent
// from one of them it differs ("not recorded"). Fields with a documented
// default when absent (settings.regions, settings.lip_closure) read as it.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace ae {

struct EvaluationFact {
  std::string category;              // the --allow name: "frames", "gt-hash", ...
  std::string where;                 // a sequence id, or "" for the whole file
  std::string field;                 // the JSON path: "settings.spp", "frames", ...
  std::optional<std::string> value;  // compact JSON text; nullopt = not recorded
};

struct EvaluationFacts {
  std::vector<std::string> sequences;  // ids, file order
  std::vector<EvaluationFact> facts;   // compared (categories below)
  std::vector<EvaluationFact> info;    // provenance: reported when changed, never refuses
};

// The categories, in report order: (name, what it covers). "models" is the
// set of models of a folder check (a baseline model without results).
const std::vector<std::pair<std::string, std::string>>& ComparabilityCategories();

// "" when every name of `allow` is a category, else "--allow = NAME: unknown
// (expected one of sequences, frames, ...)".
std::string AllowProblem(const std::vector<std::string>& allow);

// Reads the facts of a results document; `path` names it in errors. Throws
// ae::Error(kInput) for a document that is not JSON or a field of the wrong
// type (see check_job.h for the metrics part of the same file).
EvaluationFacts ParseEvaluationFacts(const std::string& text, const std::string& path);

struct FactDifference {
  std::string category, where, field;
  std::string baseline, results;  // printed values: JSON text, "(not recorded)", "(absent)"
  bool allowed = false;           // the category was passed to --allow
};

// Every compared fact that differs, in category order, then file order. A
// sequence only one file has is one "sequences" difference (its other facts
// are not listed).
std::vector<FactDifference> CompareFacts(const EvaluationFacts& baseline,
                                         const EvaluationFacts& results,
                                         const std::set<std::string>& allow);

// Provenance that changed (tool.version, tool.commit, settings.embree_isa;
// with `commands`, also each sequence's command).
std::vector<FactDifference> ProvenanceChanges(const EvaluationFacts& baseline,
                                              const EvaluationFacts& results, bool commands);

// An aligned text table: category, where, field, baseline, results (and, when
// `show_allowed`, whether --allow covers it). Long values are shortened.
std::string FormatFactTable(const std::vector<FactDifference>& differences, bool show_allowed);

// "frames: amara_descriptive frames is [600,650] in the baseline, [600,900]
// in the results".
std::string DescribeDifference(const FactDifference& d);

// "frames (9 sequences), gt-hash (9 sequences)": the categories of `d`.
std::string SummarizeCategories(const std::vector<FactDifference>& d);

}  // namespace ae
