#include "pipeline/reports/check/check_job.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "decoder/atomic_file.h"
#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "metrics/frame_record.h"
#include "pipeline/reports/check/verdict.h"

namespace ae {
namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

constexpr const char* kResultsSchema = "avatar-eval/results";
constexpr const char* kTolerancesSchema = "avatar-eval/tolerances";
constexpr int kVersion = 1;

// A JSON value for an error message, shortened.
std::string Show(const Json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// `field` for object keys that are not plain identifiers: metric names hold dots.
std::string Key(const std::string& parent, const std::string& key) {
  return parent + "[\"" + key + "\"]";
}

[[noreturn]] void Bad(const std::string& path, const std::string& field, const std::string& what) {
  throw InputError(path + ": " + field + ": " + what);
}

std::string ReadText(const std::string& path, const char* what) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open " + what);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path + ": cannot read " + what);
  return text;
}

Json ParseJson(const std::string& text, const std::string& path) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, or out_of_range.406 (1e1111)
    throw InputError(path + ": not valid JSON: " + OneLine(e.what()));
  }
}

void CheckHeader(const Json& root, const std::string& path, const char* schema) {
  if (!root.is_object()) Bad(path, "top level", Show(root) + ": must be a JSON object");
  if (!root.contains("schema"))
    Bad(path, "\"schema\"", "missing (expected \"" + std::string(schema) + "\")");
  const Json& s = root["schema"];
  if (!s.is_string() || s.get<std::string>() != schema)
    Bad(path, "\"schema\" = " + Show(s), "expected \"" + std::string(schema) + "\"");
  if (!root.contains("version")) Bad(path, "\"version\"", "missing (expected 1)");
  const Json& v = root["version"];
  if (!v.is_number_integer() || v.get<long long>() != kVersion)
    Bad(path, "\"version\" = " + Show(v), "unsupported (this build reads version 1)");
}

const Json& Member(const Json& obj, const char* key, const std::string& path,
                   const std::string& field) {
  if (!obj.contains(key)) Bad(path, field.empty() ? key : field + "." + key, "missing");
  return obj[key];
}

MetricBetter ParseBetter(const Json& j, const std::string& path, const std::string& field) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "lower") return MetricBetter::kLower;
    if (s == "higher") return MetricBetter::kHigher;
    if (s == "zero") return MetricBetter::kZero;
    if (s == "none") return MetricBetter::kNone;
  }
  Bad(path, field + ".better = " + Show(j), "must be \"lower\", \"higher\", \"zero\" or \"none\"");
}

// Appends the metrics of one `"metrics": {...}` object.
void ParseMetrics(const Json& metrics, const std::string& scope, const std::string& path,
                  const std::string& field, std::vector<FileMetric>* out) {
  if (!metrics.is_object()) Bad(path, field + " = " + Show(metrics), "must be an object");
  for (const auto& [name, m] : metrics.items()) {
    const std::string f = Key(field, name);
    if (name.empty()) Bad(path, f, "empty metric name");
    if (!m.is_object()) Bad(path, f + " = " + Show(m), "must be an object with \"value\"");
    FileMetric r;
    r.scope = scope;
    r.name = name;
    if (!m.contains("value")) Bad(path, f + ".value", "missing");
    const Json& v = m["value"];
    if (v.is_number()) {
      r.value = v.get<double>();
      if (!std::isfinite(*r.value)) Bad(path, f + ".value = " + Show(v), "must be finite");
    } else if (!v.is_null()) {
      Bad(path, f + ".value = " + Show(v), "must be a number or null");
    }
    if (!m.contains("better")) Bad(path, f + ".better", "missing");
    r.better = ParseBetter(m["better"], path, f);
    if (m.contains("unit")) {
      if (!m["unit"].is_string()) Bad(path, f + ".unit = " + Show(m["unit"]), "must be a string");
      r.unit = m["unit"].get<std::string>();
    }
    // An interval with a null end (undefined, like a null value) counts as none.
    const auto has_null = [](const Json& ci) {
      return ci.is_array() && ci.size() == 2 && (ci[0].is_null() || ci[1].is_null());
    };
    if (m.contains("ci95") && !m["ci95"].is_null() && !has_null(m["ci95"])) {
      const Json& ci = m["ci95"];
      if (!ci.is_array() || ci.size() != 2 || !ci[0].is_number() || !ci[1].is_number() ||
          !(ci[0].get<double>() <= ci[1].get<double>()))
        Bad(path, f + ".ci95 = " + Show(ci), "must be [lo, hi] with lo <= hi");
      r.ci95 = std::make_pair(ci[0].get<double>(), ci[1].get<double>());
    }
    out->push_back(std::move(r));
  }
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Signed(double v) { return (v >= 0 ? "+" : "") + Num(v); }

std::string Opt(const std::optional<double>& v, const char* absent) { return v ? Num(*v) : absent; }

std::string Change(const MetricComparison& m) {
  if (!m.base || !m.now) return "";
  const double d = *m.now - *m.base;
  std::string s = Signed(d);
  if (*m.base != 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " (%+.3g%%)", 100.0 * d / std::fabs(*m.base));
    s += buf;
  }
  return s;
}

std::string Allowed(const MetricComparison& m) {
  if (!m.base || !m.now) return "";
  return Num(m.allowed) + (m.tolerance.pattern.empty() ? "" : " (" + m.tolerance.pattern + ")");
}

std::string Ci(const std::optional<std::pair<double, double>>& ci) {
  return ci ? "[" + Num(ci->first) + ", " + Num(ci->second) + "]" : "none";
}

// "regressed: baseline 12.5, new 13.9, change +1.4 (+11.2%), allowed 0.625 (*.mse_px2)"
std::string Describe(const MetricComparison& m) {
  std::string s = std::string(StatusName(m.status)) + ": baseline " + Opt(m.base, "null") +
                  ", new " + Opt(m.now, "absent or null");
  if (m.base && m.now) s += ", change " + Change(m) + ", allowed " + Allowed(m);
  if (m.status == MetricStatus::kWithinNoise)
    s += "; baseline ci95 " + Ci(m.base_ci95) + " and new ci95 " + Ci(m.new_ci95) + " overlap";
  if (m.better == MetricBetter::kNone) s += "; informational metric, never fails";
  return s;
}

int Rank(MetricStatus s) {
  switch (s) {
    case MetricStatus::kRegressed:
      return 0;
    case MetricStatus::kMissing:
      return 1;
    case MetricStatus::kWithinNoise:
      return 2;
    case MetricStatus::kImproved:
      return 3;
    case MetricStatus::kChanged:
      return 4;
    case MetricStatus::kAdded:
      return 5;
    case MetricStatus::kUnchanged:
      return 6;
  }
  return 6;
}

}  // namespace

std::string CheckOptions::Validate() const {
  if (baseline.empty()) return "--baseline: required";
  if (results.empty()) return "--results: required";
  for (const auto& [flag, out] : {std::pair<const char*, const std::string*>{"--junit", &junit},
                                  {"--markdown", &markdown},
                                  {"--json", &json}})
    if (!out->empty() && (*out == baseline || *out == results))
      return std::string(flag) + " = " + *out + ": must not be one of the input files";
  return AllowProblem(allow);
}

std::string FileMetric::FullName() const { return scope.empty() ? name : scope + "/" + name; }
std::string MetricComparison::FullName() const { return scope.empty() ? name : scope + "/" + name; }
std::string MetricComparison::Classname() const { return scope.empty() ? "pooled" : scope; }

const char* StatusName(MetricStatus status) {
  switch (status) {
    case MetricStatus::kUnchanged:
      return "unchanged";
    case MetricStatus::kImproved:
      return "improved";
    case MetricStatus::kRegressed:
      return "regressed";
    case MetricStatus::kWithinNoise:
      return "within_noise";
    case MetricStatus::kMissing:
      return "missing";
    case MetricStatus::kAdded:
      return "added";
    case MetricStatus::kChanged:
      return "changed";
  }
  return "?";
}

MetricsFile ParseMetricsFile(const std::string& text, const std::string& path) {
  const Json root = ParseJson(text, path);
  CheckHeader(root, path, kResultsSchema);
  MetricsFile file;
  file.path = path;
  file.facts = ParseEvaluationFacts(text, path);
  if (root.contains("model")) {
    if (!root["model"].is_string())
      Bad(path, "\"model\" = " + Show(root["model"]), "must be a string");
    file.model = root["model"].get<std::string>();
  }

  file.regions = PaperRegionNames();
  if (root.contains("settings") && root["settings"].is_object() &&
      root["settings"].contains("regions")) {
    const Json& r = root["settings"]["regions"];
    file.regions.clear();
    if (!r.is_array()) Bad(path, "settings.regions = " + Show(r), "must be an array of names");
    for (const Json& e : r) {
      if (!e.is_string() || e.get<std::string>().empty() || e.get<std::string>() == kAllRegion)
        Bad(path, "settings.regions = " + Show(r),
            "must be an array of region names (\"all\" implied)");
      file.regions.push_back(e.get<std::string>());
    }
  }

  const Json& pooled = Member(root, "pooled", path, "");
  if (!pooled.is_object()) Bad(path, "pooled = " + Show(pooled), "must be an object");
  ParseMetrics(Member(pooled, "metrics", path, "pooled"), "", path, "pooled.metrics",
               &file.metrics);

  if (root.contains("groups") && !root["groups"].is_null()) {
    const Json& groups = root["groups"];
    if (!groups.is_object()) Bad(path, "groups = " + Show(groups), "must be an object");
    for (const auto& [kind, values] : groups.items()) {
      const std::string gf = Key("groups", kind);
      if (!values.is_object()) Bad(path, gf + " = " + Show(values), "must be an object");
      for (const auto& [value, group] : values.items()) {
        const std::string f = Key(gf, value);
        if (!group.is_object()) Bad(path, f + " = " + Show(group), "must be an object");
        ParseMetrics(Member(group, "metrics", path, f), kind + "=" + value, path, f + ".metrics",
                     &file.metrics);
      }
    }
  }

  if (root.contains("sequences") && !root["sequences"].is_null()) {
    const Json& seqs = root["sequences"];
    if (!seqs.is_array()) Bad(path, "sequences = " + Show(seqs), "must be an array");
    std::set<std::string> ids;
    for (size_t i = 0; i < seqs.size(); ++i) {
      const std::string f = "sequences[" + std::to_string(i) + "]";
      const Json& s = seqs[i];
      if (!s.is_object()) Bad(path, f + " = " + Show(s), "must be an object");
      const Json& id = Member(s, "id", path, f);
      if (!id.is_string() || id.get<std::string>().empty())
        Bad(path, f + ".id = " + Show(id), "must be a non-empty string");
      const std::string sid = id.get<std::string>();
      if (!ids.insert(sid).second) Bad(path, f + ".id = " + Show(id), "duplicate sequence id");
      ParseMetrics(Member(s, "metrics", path, f), sid, path, f + ".metrics", &file.metrics);
    }
  }
  return file;
}

MetricsFile ReadMetricsFile(const std::string& path) {
  return ParseMetricsFile(ReadText(path, "results file"), path);
}

bool GlobMatch(const std::string& pattern, const std::string& text) {
  size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (p < pattern.size() && pattern[p] == text[t]) {
      ++p;
      ++t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

Tolerance ToleranceSet::For(const std::string& metric_name) const {
  const Tolerance* best = nullptr;
  auto key = [](const Tolerance& t) {
    const long stars = std::count(t.pattern.begin(), t.pattern.end(), '*');
    const long literal = static_cast<long>(t.pattern.size()) - stars;
    return std::make_tuple(-literal, stars, t.pattern);
  };
  for (const Tolerance& t : patterns)
    if (GlobMatch(t.pattern, metric_name) && (!best || key(t) < key(*best))) best = &t;
  return best ? *best : fallback;
}

ToleranceSet ParseTolerances(const std::string& text, const std::string& path) {
  const Json root = ParseJson(text, path);
  CheckHeader(root, path, kTolerancesSchema);
  for (const auto& [key, value] : root.items()) {
    (void)value;
    if (key != "schema" && key != "version" && key != "default" && key != "metrics" &&
        key != "comment")
      Bad(path, "\"" + key + "\"", "unknown key (expected schema, version, default, metrics)");
  }
  // Reads {"abs": A, "rel": R} over `base`.
  auto entry = [&path](const Json& j, const std::string& field, Tolerance base) {
    if (!j.is_object()) Bad(path, field + " = " + Show(j), "must be an object {\"abs\", \"rel\"}");
    for (const auto& [key, v] : j.items()) {
      if (key != "abs" && key != "rel")
        Bad(path, field + "." + key, "unknown key (expected abs, rel)");
      if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
        Bad(path, field + "." + key + " = " + Show(v), "must be a finite number >= 0");
      (key == "abs" ? base.abs : base.rel) = v.get<double>();
    }
    return base;
  };
  ToleranceSet set;
  if (root.contains("default")) set.fallback = entry(root["default"], "default", Tolerance{});
  if (root.contains("metrics")) {
    const Json& metrics = root["metrics"];
    if (!metrics.is_object()) Bad(path, "metrics = " + Show(metrics), "must be an object");
    for (const auto& [pattern, j] : metrics.items()) {
      if (pattern.empty()) Bad(path, "metrics", "empty pattern");
      Tolerance t = entry(j, Key("metrics", pattern), set.fallback);
      t.pattern = pattern;
      set.patterns.push_back(t);
    }
  }
  return set;
}

ToleranceSet ReadTolerances(const std::string& path) {
  return ParseTolerances(ReadText(path, "tolerances file"), path);
}

CheckResult CompareMetricsFiles(const MetricsFile& baseline, const MetricsFile& results,
                                const ToleranceSet& tolerances,
                                const std::set<std::string>& allow) {
  CheckResult out;
  out.baseline_model = baseline.model;
  out.results_model = results.model;
  // Regions only one file has: their metrics are not compared.
  const auto only = [](const std::vector<std::string>& a, const std::vector<std::string>& b) {
    std::vector<std::string> out;
    for (const std::string& r : a)
      if (std::find(b.begin(), b.end(), r) == b.end()) out.push_back(r);
    return out;
  };
  const std::vector<std::string> only_base = only(baseline.regions, results.regions);
  const std::vector<std::string> only_new = only(results.regions, baseline.regions);
  out.differences = CompareFacts(baseline.facts, results.facts, allow);
  out.provenance = ProvenanceChanges(baseline.facts, results.facts, false);
  std::vector<FactDifference> refused;
  for (const FactDifference& d : out.differences)
    if (!d.allowed) refused.push_back(d);
  if (!refused.empty()) {
    out.incomparable = "differs in " + SummarizeCategories(refused);
    return out;  // nothing is judged
  }
  const auto skipped = [&](const FileMetric& m) {
    const std::string region = m.name.substr(0, m.name.find('.'));
    for (const auto* list : {&only_base, &only_new})
      if (std::find(list->begin(), list->end(), region) != list->end()) return true;
    return false;
  };
  std::map<std::pair<std::string, std::string>, const FileMetric*> in_new, in_base;
  for (const FileMetric& m : results.metrics) in_new[{m.scope, m.name}] = &m;
  for (const FileMetric& m : baseline.metrics) in_base[{m.scope, m.name}] = &m;

  for (const FileMetric& b : baseline.metrics) {
    if (skipped(b)) continue;
    MetricComparison c;
    c.scope = b.scope;
    c.name = b.name;
    c.unit = b.unit;
    c.better = b.better;
    c.base = b.value;
    c.base_ci95 = b.ci95;
    c.tolerance = tolerances.For(b.name);
    const auto it = in_new.find({b.scope, b.name});
    const FileMetric* n = it == in_new.end() ? nullptr : it->second;
    if (n) {
      if (n->unit != b.unit)
        Bad(results.path, b.FullName() + ".unit = \"" + n->unit + "\"",
            "differs from the baseline's \"" + b.unit + "\" (" + baseline.path + ")");
      if (n->better != b.better)
        Bad(results.path, b.FullName() + ".better",
            "differs from the baseline's (" + baseline.path + "); values not comparable");
      c.now = n->value;
      c.new_ci95 = n->ci95;
    }
    if (!c.now) {
      if (n && !c.base) {
        c.status = MetricStatus::kUnchanged;  // null before, null now
      } else {
        c.status = MetricStatus::kMissing;
        c.fails = b.better != MetricBetter::kNone;
      }
    } else if (!c.base) {
      c.status = MetricStatus::kAdded;  // null in the baseline, a value now
    } else {
      const double base = *c.base, now = *c.now;
      c.allowed = std::max(c.tolerance.abs, c.tolerance.rel * std::fabs(base));
      const double noise = 1e-12 * std::max(1.0, std::fabs(base));
      const double d =
          b.better == MetricBetter::kZero ? std::fabs(now) - std::fabs(base) : now - base;
      if (std::fabs(d) <= c.allowed + noise) {
        c.status = MetricStatus::kUnchanged;
      } else if (b.better == MetricBetter::kNone) {
        c.status = MetricStatus::kChanged;
      } else {
        const bool worse = b.better == MetricBetter::kHigher ? d < 0 : d > 0;
        if (!worse) {
          c.status = MetricStatus::kImproved;
        } else if (c.base_ci95 && c.new_ci95 &&
                   ((c.base_ci95->first <= now && now <= c.base_ci95->second) ||
                    std::max(c.base_ci95->first, c.new_ci95->first) <=
                        std::min(c.base_ci95->second, c.new_ci95->second))) {
          c.status = MetricStatus::kWithinNoise;
        } else {
          c.status = MetricStatus::kRegressed;
          c.fails = true;
        }
      }
    }
    out.metrics.push_back(std::move(c));
  }

  for (const FileMetric& n : results.metrics) {
    if (in_base.count({n.scope, n.name}) || skipped(n)) continue;
    MetricComparison c;
    c.scope = n.scope;
    c.name = n.name;
    c.unit = n.unit;
    c.better = n.better;
    c.now = n.value;
    c.new_ci95 = n.ci95;
    c.tolerance = tolerances.For(n.name);
    c.status = MetricStatus::kAdded;
    out.metrics.push_back(std::move(c));
  }

  for (const MetricComparison& c : out.metrics) {
    switch (c.status) {
      case MetricStatus::kUnchanged:
        ++out.unchanged;
        break;
      case MetricStatus::kImproved:
        ++out.improved;
        break;
      case MetricStatus::kRegressed:
        ++out.regressed;
        break;
      case MetricStatus::kWithinNoise:
        ++out.within_noise;
        break;
      case MetricStatus::kMissing:
        ++out.missing;
        break;
      case MetricStatus::kAdded:
        ++out.added;
        break;
      case MetricStatus::kChanged:
        ++out.changed;
        break;
    }
    out.regression = out.regression || c.fails;
  }
  return out;
}

std::string FormatCheckReport(const CheckResult& r, const std::string& baseline_path,
                              const std::string& results_path) {
  std::ostringstream os;
  auto model = [](const std::string& m) {
    return m.empty() ? std::string() : " (model " + m + ")";
  };
  os << "baseline: " << baseline_path << model(r.baseline_model) << "\n";
  os << "results:  " << results_path << model(r.results_model) << "\n";
  if (!r.incomparable.empty()) {
    os << "not the same evaluation; no metric was judged:\n"
       << FormatFactTable(r.differences, true)
       << "pass --allow CATEGORY for a difference that is intended, or remake the baseline\n"
       << "check: INCOMPARABLE: " << r.incomparable << "\n";
    return os.str();
  }
  if (!r.differences.empty()) {
    std::set<std::string> categories;
    for (const FactDifference& d : r.differences) categories.insert(d.category);
    std::string names;
    for (const std::string& c : categories) names += (names.empty() ? "" : ",") + c;
    os << "ALLOWED DIFFERENCES (--allow " << names << "): baseline and results differ in "
       << SummarizeCategories(r.differences) << ":\n"
       << FormatFactTable(r.differences, false);
  }
  if (!r.provenance.empty())
    os << "provenance changed (not compared):\n" << FormatFactTable(r.provenance, false);

  std::vector<const MetricComparison*> moved;
  for (const MetricComparison& c : r.metrics)
    if (c.status != MetricStatus::kUnchanged) moved.push_back(&c);
  std::stable_sort(moved.begin(), moved.end(),
                   [](const auto* a, const auto* b) { return Rank(a->status) < Rank(b->status); });

  if (!moved.empty()) {
    std::vector<std::vector<std::string>> rows = {
        {"metric", "baseline", "new", "change", "allowed", "status"}};
    for (const MetricComparison* c : moved) {
      std::string status = StatusName(c->status);
      if (c->status == MetricStatus::kMissing && !c->fails) status += " (info)";
      if (c->status == MetricStatus::kWithinNoise) status += " (ci95 overlap)";
      rows.push_back({c->FullName(), Opt(c->base, c->status == MetricStatus::kAdded ? "-" : "null"),
                      Opt(c->now, c->status == MetricStatus::kMissing ? "-" : "null"), Change(*c),
                      Allowed(*c), status});
    }
    std::vector<size_t> width(rows[0].size(), 0);
    for (const auto& row : rows)
      for (size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
    for (const auto& row : rows) {
      std::string line;
      for (size_t i = 0; i < row.size(); ++i) {
        const bool left = i == 0 || i + 1 == row.size();
        const std::string pad(width[i] - row[i].size(), ' ');
        line += (i ? "  " : "") + (left ? row[i] + pad : pad + row[i]);
      }
      while (!line.empty() && line.back() == ' ') line.pop_back();
      os << line << "\n";
    }
  }
  const int compared = static_cast<int>(r.metrics.size()) - r.added;
  os << r.unchanged << " of " << compared << " compared metrics unchanged\n";
  os << "check: " << (r.regression ? "REGRESSED" : "PASS") << ": " << r.regressed << " regressed, "
     << r.missing << " missing, " << r.within_noise << " within noise, " << r.improved
     << " improved, " << r.changed << " changed (informational), " << r.added << " added, "
     << r.unchanged << " unchanged" << (r.differences.empty() ? "" : " (with allowed differences)")
     << "\n";
  return os.str();
}

JUnitSuite CheckJUnitSuite(const CheckResult& result, const std::string& name) {
  JUnitSuite suite;
  suite.name = name.empty() ? "avatar-eval check" : name;
  if (!result.incomparable.empty()) {
    for (const FactDifference& d : result.differences) {
      if (d.allowed) continue;
      JUnitCase t;
      t.classname = "comparability";
      t.name = d.category + (d.where.empty() ? "" : "/" + d.where) + "/" + d.field;
      t.failed = true;
      t.failure_type = "incomparable";
      t.failure_message = DescribeDifference(d);
      t.failure_text = DescribeDifference(d) + " (--allow " + d.category + " if intended)\n";
      suite.cases.push_back(std::move(t));
    }
    return suite;
  }
  for (const MetricComparison& c : result.metrics) {
    if (c.status == MetricStatus::kAdded) continue;  // not in the baseline: nothing to compare
    JUnitCase t;
    t.classname = c.Classname();
    t.name = c.name;
    if (c.fails) {
      t.failed = true;
      t.failure_type = StatusName(c.status);
      t.failure_message = Describe(c);
      t.failure_text = c.FullName() + ": " + Describe(c) + "\n";
    } else if (c.status != MetricStatus::kUnchanged) {
      t.system_out = Describe(c);
    }
    suite.cases.push_back(std::move(t));
  }
  return suite;
}

const char* VerdictName(const CheckRun& run) {
  return run.incomparable ? "incomparable" : run.regression ? "regressed" : "pass";
}

namespace {

// The model files of a folder: stem -> path. Baseline folders hold
// <model>.json; results folders <model>/results.json or <model>.json. Files
// of another schema (tolerances.json, a verdict) are skipped.
std::map<std::string, std::string> ModelFiles(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    std::string file;
    if (it->is_directory() && fs::is_regular_file(p / "results.json")) {
      file = (p / "results.json").string();
    } else if (it->is_regular_file() && p.extension() == ".json") {
      file = p.string();
    } else {
      continue;
    }
    const std::string text = ReadText(file, "results file");
    Json head;
    try {
      head = Json::parse(text);
    } catch (const Json::exception& e) {  // parse_error, or out_of_range.406 (1e1111)
      throw InputError(file + ": not valid JSON: " + OneLine(e.what()));
    }
    if (!head.is_object() || !head.contains("schema") || head["schema"] != kResultsSchema) continue;
    const std::string model = it->is_directory() ? p.filename().string() : p.stem().string();
    if (out.count(model))
      throw InputError(file + ": model '" + model + "' twice in " + dir + " (also " + out[model] +
                       ")");
    out[model] = file;
  }
  if (ec) throw IoError(dir + ": cannot list the folder: " + ec.message());
  if (out.empty()) throw InputError(dir + ": no results files (schema avatar-eval/results) in it");
  return out;
}

}  // namespace

CheckRun RunCheck(const CheckOptions& options) {
  if (std::string problem = options.Validate(); !problem.empty()) throw UsageError(problem);
  const ToleranceSet tolerances =
      options.tolerances.empty() ? ToleranceSet{} : ReadTolerances(options.tolerances);
  const std::set<std::string> allow(options.allow.begin(), options.allow.end());
  CheckRun run;
  run.baseline = options.baseline;
  run.results = options.results;
  run.allowed.assign(allow.begin(), allow.end());

  const bool base_dir = fs::is_directory(options.baseline);
  const bool new_dir = fs::is_directory(options.results);
  if (base_dir != new_dir)
    throw UsageError(std::string(base_dir ? "--baseline" : "--results") + " = " +
                     (base_dir ? options.baseline : options.results) + " is a folder but " +
                     (base_dir ? "--results" : "--baseline") + " = " +
                     (base_dir ? options.results : options.baseline) +
                     " is not: pass two files or two folders");
  std::vector<std::pair<std::string, std::pair<std::string, std::string>>> pairs;
  if (!base_dir) {
    pairs.push_back({"", {options.baseline, options.results}});
  } else {
    const auto base = ModelFiles(options.baseline), now = ModelFiles(options.results);
    for (const auto& [model, path] : base) {
      const auto it = now.find(model);
      if (it != now.end()) {
        pairs.push_back({model, {path, it->second}});
      } else {
        run.model_differences.push_back(
            {"models", model, "results", path, "(absent)", allow.count("models") > 0});
      }
    }
    for (const auto& [model, path] : now)
      if (!base.count(model)) run.unjudged.push_back(model);
  }
  std::string report;
  for (const auto& [model, files] : pairs) {
    ModelCheck m;
    m.baseline_path = files.first;
    m.results_path = files.second;
    const MetricsFile b = ReadMetricsFile(files.first);
    const MetricsFile n = ReadMetricsFile(files.second);
    m.result = CompareMetricsFiles(b, n, tolerances, allow);
    m.model = model.empty() ? (n.model.empty() ? b.model : n.model) : model;
    if (options.changes_only) {
      const std::vector<FactDifference> prov = ProvenanceChanges(b.facts, n.facts, true);
      std::vector<FactDifference> all = CompareFacts(b.facts, n.facts, {});
      all.insert(all.end(), prov.begin(), prov.end());
      report += m.model + ": " +
                (all.empty() ? std::string("same test data, instrument and provenance\n")
                             : SummarizeCategories(all) + "\n" + FormatFactTable(all, false));
      run.models.push_back(std::move(m));
      continue;
    }
    m.result.report = FormatCheckReport(m.result, files.first, files.second);
    run.incomparable = run.incomparable || !m.result.incomparable.empty();
    run.regression = run.regression || m.result.regression;
    if (base_dir) report += "== " + m.model + "\n";
    report += m.result.report;
    run.models.push_back(std::move(m));
  }
  if (options.changes_only) {
    for (const FactDifference& d : run.model_differences)
      report += d.where + ": only in " + options.baseline + "\n";
    for (const std::string& m : run.unjudged)
      report += m + ": new (only in " + options.results + ")\n";
    run.report = report;
    run.incomparable = run.regression = false;
    return run;
  }
  for (const FactDifference& d : run.model_differences) run.incomparable |= !d.allowed;
  if (run.incomparable) run.regression = false;
  if (base_dir) {
    if (!run.model_differences.empty())
      report += "models of the baseline without results:\n" +
                FormatFactTable(run.model_differences, true);
    for (const std::string& m : run.unjudged)
      report += "model " + m + ": results without a baseline, not judged\n";
    int pass = 0, regressed = 0, incomparable = 0;
    for (const ModelCheck& m : run.models)
      (m.result.incomparable.empty() ? (m.result.regression ? regressed : pass) : incomparable)++;
    report += std::string("check: ") +
              (run.incomparable ? "INCOMPARABLE"
               : run.regression ? "REGRESSED"
                                : "PASS") +
              ": " + std::to_string(run.models.size()) + " models: " + std::to_string(pass) +
              " pass, " + std::to_string(regressed) + " regressed, " +
              std::to_string(incomparable) + " incomparable" +
              (run.model_differences.empty()
                   ? ""
                   : ", " + std::to_string(run.model_differences.size()) + " without results") +
              "\n";
  }
  run.report = report;

  if (!options.junit.empty()) {
    std::vector<JUnitSuite> suites;
    for (const ModelCheck& m : run.models)
      suites.push_back(CheckJUnitSuite(m.result, m.model.empty() ? "" : "check " + m.model));
    if (!run.model_differences.empty()) {
      JUnitSuite s;
      s.name = "check models";
      for (const FactDifference& d : run.model_differences) {
        JUnitCase t;
        t.classname = "comparability";
        t.name = "models/" + d.where;
        t.failed = !d.allowed;
        t.failure_type = "incomparable";
        t.failure_message = "model " + d.where + ": no results (baseline " + d.baseline + ")";
        t.failure_text = t.failure_message + "\n";
        if (!t.failed) t.system_out = t.failure_message + " (allowed)";
        s.cases.push_back(std::move(t));
      }
      suites.push_back(std::move(s));
    }
    WriteJUnit(options.junit, suites);
  }
  if (!options.markdown.empty()) WriteFileAtomic(options.markdown, CheckMarkdown(run));
  if (!options.json.empty()) WriteFileAtomic(options.json, CheckVerdictJson(run));
  return run;
}

}  // namespace ae
