#include "pipeline/reports/check/verdict.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "metrics/table.h"

namespace ae {
namespace {

using Json = nlohmann::ordered_json;

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string OptNum(const std::optional<double>& v) { return v ? Num(*v) : "-"; }

std::string Ci(const std::optional<std::pair<double, double>>& ci) {
  return ci ? "[" + Num(ci->first) + ", " + Num(ci->second) + "]" : "-";
}

// Markdown table cells: pipes and newlines would break the row.
std::string Cell(const std::string& s) { return MdEscape(s); }

std::string Code(const std::string& s) { return "`" + Cell(s) + "`"; }

// How far a failing metric moved beyond its baseline, for ordering: a
// missing metric is the worst; else |change| / |baseline| (|change| when the
// baseline is 0).
double Severity(const MetricComparison& m) {
  if (!m.now || !m.base) return std::numeric_limits<double>::infinity();
  const double d = std::fabs(*m.now - *m.base);
  return *m.base != 0.0 ? d / std::fabs(*m.base) : d;
}

std::string Change(const MetricComparison& m) {
  if (!m.base || !m.now) return "-";
  const double d = *m.now - *m.base;
  std::string s = (d >= 0 ? "+" : "") + Num(d);
  if (*m.base != 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " (%+.3g%%)", 100.0 * d / std::fabs(*m.base));
    s += buf;
  }
  return s;
}

struct Row {
  const ModelCheck* model;
  const MetricComparison* metric;
};

// Rows of `status`, grouped by (model, scope), groups by their worst row.
std::vector<Row> Ordered(const CheckRun& run, bool (*pick)(const MetricComparison&)) {
  std::map<std::pair<const ModelCheck*, std::string>, std::vector<Row>> groups;
  for (const ModelCheck& m : run.models)
    for (const MetricComparison& c : m.result.metrics)
      if (pick(c)) groups[{&m, c.scope}].push_back({&m, &c});
  std::vector<std::vector<Row>> list;
  for (auto& [key, rows] : groups) {
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
      return Severity(*a.metric) > Severity(*b.metric);
    });
    list.push_back(std::move(rows));
  }
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) {
    return Severity(*a.front().metric) > Severity(*b.front().metric);
  });
  std::vector<Row> out;
  for (const auto& rows : list) out.insert(out.end(), rows.begin(), rows.end());
  return out;
}

void MetricTable(std::ostringstream& os, const std::vector<Row>& rows) {
  os << "| model | scope | metric | baseline | new | change | allowed | 95% CI baseline | "
        "95% CI new |\n|---|---|---|---:|---:|---:|---:|---|---|\n";
  int n = 0;
  for (const Row& r : rows) {
    if (++n > kMarkdownRows) break;
    const MetricComparison& c = *r.metric;
    os << "| " << Cell(r.model->model) << " | " << Cell(c.Classname()) << " | " << Code(c.name)
       << " | " << OptNum(c.base) << " | " << (c.now ? Num(*c.now) : "missing") << " | "
       << Change(c) << " | " << (c.base && c.now ? Num(c.allowed) : "-") << " | " << Ci(c.base_ci95)
       << " | " << Ci(c.new_ci95) << " |\n";
  }
  if (rows.size() > static_cast<size_t>(kMarkdownRows))
    os << "\n… and " << rows.size() - kMarkdownRows << " more (the JSON verdict lists all).\n";
}

void FactTable(std::ostringstream& os,
               const std::vector<std::pair<std::string, FactDifference>>& d) {
  os << "| model | what | where | field | baseline | results |\n|---|---|---|---|---|---|\n";
  int n = 0;
  for (const auto& [model, f] : d) {
    if (++n > kMarkdownRows) break;
    os << "| " << Cell(model) << " | " << Code(f.category) << " | " << Cell(f.where) << " | "
       << Code(f.field) << " | " << Code(f.baseline) << " | " << Code(f.results) << " |\n";
  }
  if (d.size() > static_cast<size_t>(kMarkdownRows))
    os << "\n… and " << d.size() - kMarkdownRows << " more (the JSON verdict lists all).\n";
}

int ExitCode(const CheckRun& run) { return run.incomparable ? 2 : run.regression ? 1 : 0; }

const char* ModelVerdict(const CheckResult& r) {
  return !r.incomparable.empty() ? "incomparable" : r.regression ? "regressed" : "pass";
}

Json FactJson(const FactDifference& d) {
  return {{"category", d.category}, {"where", d.where},     {"field", d.field},
          {"baseline", d.baseline}, {"results", d.results}, {"allowed", d.allowed}};
}

Json OptJson(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }
Json CiJson(const std::optional<std::pair<double, double>>& ci) {
  return ci ? Json::array({ci->first, ci->second}) : Json(nullptr);
}

const char* BetterName(MetricBetter b) {
  switch (b) {
    case MetricBetter::kLower:
      return "lower";
    case MetricBetter::kHigher:
      return "higher";
    case MetricBetter::kZero:
      return "zero";
    case MetricBetter::kNone:
      return "none";
  }
  return "none";
}

}  // namespace

std::string CheckMarkdown(const CheckRun& run) {
  std::ostringstream os;
  std::string verdict = VerdictName(run);
  std::transform(verdict.begin(), verdict.end(), verdict.begin(), ::toupper);
  const char* mark = run.incomparable ? "⚠️" : run.regression ? "❌" : "✅";
  os << "## " << mark << " avatar-eval check: " << verdict << "\n\n";
  int pass = 0, regressed = 0, incomparable = 0;
  for (const ModelCheck& m : run.models)
    (m.result.incomparable.empty() ? (m.result.regression ? regressed : pass) : incomparable)++;
  os << "Baseline " << Code(run.baseline) << ", results " << Code(run.results) << ": "
     << run.models.size() << (run.models.size() == 1 ? " model" : " models") << ", " << pass
     << " pass, " << regressed << " regressed, " << incomparable << " incomparable";
  if (!run.model_differences.empty())
    os << ", " << run.model_differences.size() << " without results";
  os << ".\n\n";

  std::vector<std::pair<std::string, FactDifference>> refused, allowed;
  for (const FactDifference& d : run.model_differences)
    (d.allowed ? allowed : refused).push_back({d.where, d});
  for (const ModelCheck& m : run.models)
    for (const FactDifference& d : m.result.differences)
      (d.allowed ? allowed : refused).push_back({m.model, d});
  if (!refused.empty()) {
    os << "### Not the same evaluation: no metric was judged\n\n"
       << "Baseline and results describe different test data or instruments. Pass `--allow "
          "CATEGORY` for a difference that is intended, or remake the baseline.\n\n";
    FactTable(os, refused);
    os << "\n";
  }
  if (!allowed.empty()) {
    std::string names;
    for (const std::string& a : run.allowed) names += (names.empty() ? "" : ",") + a;
    os << "> **Allowed differences** (`--allow " << names << "`): the baseline and the results "
       << "differ in these; metrics were compared anyway.\n\n";
    FactTable(os, allowed);
    os << "\n";
  }

  const std::vector<Row> failing = Ordered(run, [](const MetricComparison& c) { return c.fails; });
  if (!failing.empty()) {
    os << "### Regressions, worst first\n\n";
    MetricTable(os, failing);
    os << "\n";
  }

  if (!run.models.empty()) {
    os << "### Models\n\n| model | verdict | regressed | missing | within noise | improved | "
          "unchanged |\n|---|---|---:|---:|---:|---:|---:|\n";
    std::vector<const ModelCheck*> order;
    for (const ModelCheck& m : run.models) order.push_back(&m);
    auto rank = [](const ModelCheck* m) {
      return !m->result.incomparable.empty() ? 0 : m->result.regression ? 1 : 2;
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](const auto* a, const auto* b) { return rank(a) < rank(b); });
    for (const ModelCheck* m : order) {
      const CheckResult& r = m->result;
      os << "| " << Cell(m->model) << " | " << ModelVerdict(r) << " | " << r.regressed << " | "
         << r.missing << " | " << r.within_noise << " | " << r.improved << " | " << r.unchanged
         << " |\n";
    }
    os << "\n";
  }
  for (const std::string& m : run.unjudged)
    os << "Model " << Code(m) << ": results without a baseline, not judged.\n\n";

  const std::vector<Row> noise = Ordered(
      run, [](const MetricComparison& c) { return c.status == MetricStatus::kWithinNoise; });
  if (!noise.empty()) {
    os << "<details><summary>" << noise.size()
       << " worse but within noise (the 95% intervals overlap)</summary>\n\n";
    MetricTable(os, noise);
    os << "\n</details>\n\n";
  }
  const std::vector<Row> better =
      Ordered(run, [](const MetricComparison& c) { return c.status == MetricStatus::kImproved; });
  if (!better.empty()) {
    os << "<details><summary>" << better.size() << " improved</summary>\n\n";
    MetricTable(os, better);
    os << "\n</details>\n\n";
  }
  std::vector<std::pair<std::string, FactDifference>> provenance;
  for (const ModelCheck& m : run.models)
    for (const FactDifference& d : m.result.provenance) provenance.push_back({m.model, d});
  if (!provenance.empty()) {
    os << "<details><summary>Provenance changed (not compared)</summary>\n\n";
    FactTable(os, provenance);
    os << "\n</details>\n";
  }
  return os.str();
}

std::string CheckVerdictJson(const CheckRun& run) {
  Json doc;
  doc["schema"] = "avatar-eval/check-verdict";
  doc["version"] = 1;
  doc["verdict"] = VerdictName(run);
  doc["exit_code"] = ExitCode(run);
  doc["baseline"] = run.baseline;
  doc["results"] = run.results;
  doc["allowed"] = run.allowed;
  Json models = Json::array();
  for (const ModelCheck& m : run.models) {
    const CheckResult& r = m.result;
    Json o;
    o["model"] = m.model;
    o["baseline"] = m.baseline_path;
    o["results"] = m.results_path;
    o["verdict"] = ModelVerdict(r);
    o["counts"] = {{"regressed", r.regressed},       {"missing", r.missing},
                   {"within_noise", r.within_noise}, {"improved", r.improved},
                   {"changed", r.changed},           {"added", r.added},
                   {"unchanged", r.unchanged}};
    Json diffs = Json::array(), prov = Json::array(), metrics = Json::array();
    for (const FactDifference& d : r.differences) diffs.push_back(FactJson(d));
    for (const FactDifference& d : r.provenance) prov.push_back(FactJson(d));
    for (const MetricComparison& c : r.metrics) {
      if (c.status == MetricStatus::kUnchanged) continue;
      Json j;
      j["scope"] = c.Classname();
      j["metric"] = c.name;
      j["status"] = StatusName(c.status);
      j["fails"] = c.fails;
      j["unit"] = c.unit;
      j["better"] = BetterName(c.better);
      j["baseline"] = OptJson(c.base);
      j["new"] = OptJson(c.now);
      j["change"] = c.base && c.now ? Json(*c.now - *c.base) : Json(nullptr);
      j["relative_change"] = c.base && c.now && *c.base != 0.0
                                 ? Json((*c.now - *c.base) / std::fabs(*c.base))
                                 : Json(nullptr);
      j["allowed"] = c.base && c.now ? Json(c.allowed) : Json(nullptr);
      j["baseline_ci95"] = CiJson(c.base_ci95);
      j["new_ci95"] = CiJson(c.new_ci95);
      metrics.push_back(j);
    }
    o["differences"] = diffs;
    o["provenance"] = prov;
    o["metrics"] = metrics;
    models.push_back(o);
  }
  doc["models"] = models;
  Json without = Json::array();
  for (const FactDifference& d : run.model_differences) without.push_back(FactJson(d));
  doc["models_without_results"] = without;
  doc["models_without_baseline"] = run.unjudged;
  return doc.dump(2) + "\n";
}

}  // namespace ae
