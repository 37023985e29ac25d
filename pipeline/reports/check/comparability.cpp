#include "pipeline/reports/check/comparability.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <tuple>

#include "decoder/error.h"
#include "metrics/frame_record.h"

namespace ae {
namespace {

using Json = nlohmann::ordered_json;

std::optional<std::string> At(const Json& root, const std::vector<std::string>& path) {
  const Json* j = &root;
  for (const std::string& key : path) {
    if (!j->is_object() || !j->contains(key)) return std::nullopt;
    j = &(*j)[key];
  }
  if (j->is_null()) return std::nullopt;
  return j->dump();
}

std::string Join(const std::vector<std::string>& path) {
  std::string s;
  for (const std::string& p : path) s += (s.empty() ? "" : ".") + p;
  return s;
}

// Global facts: (category, path in the document, value when absent).
struct GlobalField {
  const char* category;
  std::vector<std::string> path;
  std::optional<std::string> absent;
};

const std::vector<GlobalField>& GlobalFields() {
  static const std::vector<GlobalField> fields = [] {
    std::vector<std::string> paper = PaperRegionNames();
    return std::vector<GlobalField>{
        {"detector", {"settings", "detector"}, std::nullopt},
        {"detector", {"settings", "detector_id"}, std::nullopt},
        {"model-hash", {"settings", "landmark_model_hash"}, std::nullopt},
        {"scheme", {"settings", "scheme"}, std::nullopt},
        {"scheme", {"settings", "regions"}, Json(paper).dump()},
        {"scheme", {"settings", "lip_closure"}, Json("measured").dump()},
        {"scheme", {"settings", "landmark_anchors"}, std::nullopt},
        {"render", {"settings", "width"}, std::nullopt},
        {"render", {"settings", "height"}, std::nullopt},
        {"render", {"settings", "spp"}, std::nullopt},
        {"render", {"settings", "shadows"}, std::nullopt},
        {"fps", {"settings", "fps"}, std::nullopt},
        {"bootstrap", {"settings", "bootstrap"}, std::nullopt},
        {"scoring", {"settings", "closure_threshold_px"}, std::nullopt},
        {"scoring", {"settings", "event_tolerance_frames"}, std::nullopt},
        {"scoring", {"settings", "vertex_sets"}, std::nullopt},
    };
  }();
  return fields;
}

// Per-sequence facts: (category, path in the sequence object).
const std::vector<std::pair<const char*, std::vector<std::string>>>& SequenceFields() {
  static const std::vector<std::pair<const char*, std::vector<std::string>>> fields = {
      {"frames", {"frames"}},
      {"gt-hash", {"gt_hash"}},
      {"gt-input", {"gt_input", "format"}},
      {"gt-input", {"gt_input", "mapping"}},
      {"gt-input", {"gt_input", "columns"}},
      {"gt-input", {"gt_input", "missing"}},
      {"gt-input", {"gt_input", "ignored"}},
      {"gt-input", {"gt_input", "timecode_fps"}},
      {"fps", {"gt_input", "fps"}},
      {"fps", {"gt_input", "resampling"}},
      {"avatar-hash", {"avatar_hash"}},
  };
  return fields;
}

int CategoryRank(const std::string& c) {
  const auto& all = ComparabilityCategories();
  for (size_t i = 0; i < all.size(); ++i)
    if (all[i].first == c) return static_cast<int>(i);
  return static_cast<int>(all.size());
}

std::string Printed(const std::optional<std::string>& v, bool sequence_absent) {
  if (sequence_absent) return "(absent)";
  return v ? *v : "(not recorded)";
}

using Key = std::tuple<std::string, std::string, std::string>;  // category, where, field

std::vector<FactDifference> Diff(const std::vector<EvaluationFact>& base,
                                 const std::vector<EvaluationFact>& now,
                                 const std::set<std::string>& allow) {
  std::map<Key, const EvaluationFact*> in_now;
  for (const EvaluationFact& f : now) in_now[{f.category, f.where, f.field}] = &f;
  std::vector<FactDifference> out;
  std::set<Key> seen;
  auto add = [&](const EvaluationFact& f, const std::optional<std::string>& b,
                 const std::optional<std::string>& n) {
    if (b == n) return;
    out.push_back({f.category, f.where, f.field, Printed(b, false), Printed(n, false),
                   allow.count(f.category) > 0});
  };
  for (const EvaluationFact& f : base) {
    seen.insert({f.category, f.where, f.field});
    const auto it = in_now.find({f.category, f.where, f.field});
    add(f, f.value, it == in_now.end() ? std::nullopt : it->second->value);
  }
  for (const EvaluationFact& f : now)
    if (!seen.count({f.category, f.where, f.field})) add(f, std::nullopt, f.value);
  return out;
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& ComparabilityCategories() {
  static const std::vector<std::pair<std::string, std::string>> categories = {
      {"models", "the models of a folder check"},
      {"sequences", "the sequence ids"},
      {"frames", "each sequence's frame window"},
      {"gt-hash", "each sequence's GT file content"},
      {"gt-input", "how each GT file was read (format, column mapping)"},
      {"avatar-hash", "each sequence's avatar content (files, scheme, anchors)"},
      {"detector", "the landmark detector"},
      {"model-hash", "the landmark model files"},
      {"scheme", "the landmark scheme, its regions, lip closure and anchor origin"},
      {"render", "width, height, samples per pixel, shadows"},
      {"fps", "the scoring rate and the GT's resampling"},
      {"bootstrap", "bootstrap resamples, block length and seed"},
      {"scoring", "closure threshold, event tolerance, vertex sets"},
  };
  return categories;
}

std::string AllowProblem(const std::vector<std::string>& allow) {
  for (const std::string& a : allow) {
    if (CategoryRank(a) < static_cast<int>(ComparabilityCategories().size())) continue;
    std::string names;
    for (const auto& [name, what] : ComparabilityCategories())
      names += (names.empty() ? "" : ", ") + name;
    return "--allow = " + a + ": unknown (expected one of " + names + ")";
  }
  return "";
}

EvaluationFacts ParseEvaluationFacts(const std::string& text, const std::string& path) {
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::exception&) {  // parse_error, or out_of_range.406 (1e1111)
    throw InputError(path + ": not valid JSON");
  }
  EvaluationFacts out;
  for (const GlobalField& g : GlobalFields()) {
    std::optional<std::string> v = At(root, g.path);
    out.facts.push_back({g.category, "", Join(g.path), v ? v : g.absent});
  }
  for (const char* f : {"version", "commit"})
    out.info.push_back({"provenance", "", std::string("tool.") + f, At(root, {"tool", f})});
  out.info.push_back(
      {"provenance", "", "settings.embree_isa", At(root, {"settings", "embree_isa"})});
  if (root.is_object() && root.contains("sequences") && root["sequences"].is_array()) {
    const Json& seqs = root["sequences"];
    for (size_t i = 0; i < seqs.size(); ++i) {
      const Json& s = seqs[i];
      if (!s.is_object() || !s.contains("id") || !s["id"].is_string())
        throw InputError(path + ": sequences[" + std::to_string(i) +
                         "].id: missing or not a string");
      const std::string id = s["id"].get<std::string>();
      out.sequences.push_back(id);
      for (const auto& [category, p] : SequenceFields())
        out.facts.push_back({category, id, Join(p), At(s, p)});
      out.info.push_back({"provenance", id, "command", At(s, {"command"})});
    }
  }
  return out;
}

std::vector<FactDifference> CompareFacts(const EvaluationFacts& baseline,
                                         const EvaluationFacts& results,
                                         const std::set<std::string>& allow) {
  const std::set<std::string> base_ids(baseline.sequences.begin(), baseline.sequences.end());
  const std::set<std::string> new_ids(results.sequences.begin(), results.sequences.end());
  std::vector<FactDifference> out;
  const bool allow_seq = allow.count("sequences") > 0;
  for (const std::string& id : baseline.sequences)
    if (!new_ids.count(id))
      out.push_back({"sequences", id, "id", "present", "(absent)", allow_seq});
  for (const std::string& id : results.sequences)
    if (!base_ids.count(id))
      out.push_back({"sequences", id, "id", "(absent)", "present", allow_seq});
  // Facts of sequences both files have, and global ones.
  auto common = [&](const std::vector<EvaluationFact>& facts) {
    std::vector<EvaluationFact> kept;
    for (const EvaluationFact& f : facts)
      if (f.where.empty() || (base_ids.count(f.where) && new_ids.count(f.where))) kept.push_back(f);
    return kept;
  };
  for (FactDifference& d : Diff(common(baseline.facts), common(results.facts), allow))
    out.push_back(std::move(d));
  std::stable_sort(out.begin(), out.end(), [](const FactDifference& a, const FactDifference& b) {
    return CategoryRank(a.category) < CategoryRank(b.category);
  });
  return out;
}

std::vector<FactDifference> ProvenanceChanges(const EvaluationFacts& baseline,
                                              const EvaluationFacts& results, bool commands) {
  auto pick = [&](const std::vector<EvaluationFact>& info) {
    std::vector<EvaluationFact> kept;
    for (const EvaluationFact& f : info)
      if (commands || f.field != "command") kept.push_back(f);
    return kept;
  };
  return Diff(pick(baseline.info), pick(results.info), {});
}

std::string FormatFactTable(const std::vector<FactDifference>& differences, bool show_allowed) {
  auto shorten = [](const std::string& s) {
    return s.size() <= 60 ? s : s.substr(0, 28) + "..." + s.substr(s.size() - 29);
  };
  std::vector<std::vector<std::string>> rows = {{"what", "where", "field", "baseline", "results"}};
  if (show_allowed) rows[0].push_back("");
  for (const FactDifference& d : differences) {
    rows.push_back({d.category, d.where.empty() ? "-" : d.where, d.field, shorten(d.baseline),
                    shorten(d.results)});
    if (show_allowed) rows.back().push_back(d.allowed ? "allowed" : "");
  }
  std::vector<size_t> width(rows[0].size(), 0);
  for (const auto& row : rows)
    for (size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  std::string out;
  for (const auto& row : rows) {
    std::string line = " ";
    for (size_t i = 0; i < row.size(); ++i)
      line += " " + row[i] + std::string(width[i] - row[i].size(), ' ');
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

std::string DescribeDifference(const FactDifference& d) {
  return d.category + ": " + (d.where.empty() ? "" : d.where + " ") + d.field + " is " +
         d.baseline + " in the baseline, " + d.results + " in the results";
}

std::string SummarizeCategories(const std::vector<FactDifference>& d) {
  std::vector<std::string> order;
  std::map<std::string, std::set<std::string>> where;
  for (const FactDifference& f : d) {
    if (!where.count(f.category)) order.push_back(f.category);
    where[f.category].insert(f.where);
  }
  std::string s;
  for (const std::string& c : order) {
    const std::set<std::string>& w = where[c];
    const size_t n = w.size() - w.count("");
    const char* unit = c == "models" ? " model" : " sequence";
    s += (s.empty() ? "" : ", ") + c;
    if (n > 0) s += " (" + std::to_string(n) + unit + (n == 1 ? ")" : "s)");
  }
  return s;
}

}  // namespace ae
