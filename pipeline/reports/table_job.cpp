#include "pipeline/reports/table_job.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "decoder/atomic_file.h"
#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/json_parse.h"
#include "metrics/frame_record.h"

namespace ae {
namespace {

using nlohmann::json;

json ReadJson(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  json doc = ParseJsonFile(in, path);
  if (!doc.is_object() || !doc.contains("schema") || doc["schema"] != "avatar-eval/results")
    throw InputError(path + ": schema: expected 'avatar-eval/results'");
  if (!doc.contains("version") || doc["version"] != 1)
    throw InputError(
        path + ": version = " + (doc.contains("version") ? doc["version"].dump() : "missing") +
        ": this build reads version 1");
  return doc;
}

std::string StringOr(const json& o, const char* key, const std::string& fallback) {
  return o.is_object() && o.contains(key) && o[key].is_string() ? o[key].get<std::string>()
                                                                : fallback;
}

std::vector<MetricValue> Metrics(const json& block, const std::string& path,
                                 const std::string& where) {
  if (!block.is_object() || !block.contains("metrics") || !block["metrics"].is_object())
    throw InputError(path + ": " + where + ".metrics: missing or not an object");
  std::vector<MetricValue> out;
  for (auto it = block["metrics"].begin(); it != block["metrics"].end(); ++it) {
    const json& m = it.value();
    MetricValue v;
    v.name = it.key();
    if (!m.is_object() || !m.contains("value") || !(m["value"].is_number() || m["value"].is_null()))
      throw InputError(path + ": " + where + ".metrics." + it.key() +
                       ".value: missing or not a number");
    v.value =
        m["value"].is_null() ? std::numeric_limits<double>::quiet_NaN() : m["value"].get<double>();
    v.unit = StringOr(m, "unit", "");
    v.better = StringOr(m, "better", "none");
    if (m.contains("ci95") && m["ci95"].is_array() && m["ci95"].size() == 2 &&
        m["ci95"][0].is_number() && m["ci95"][1].is_number()) {
      v.has_ci = true;
      v.ci_low = m["ci95"][0].get<double>();
      v.ci_high = m["ci95"][1].get<double>();
    }
    out.push_back(v);
  }
  return out;
}

// The region list of a results document (settings.regions + "all"; the
// paper's regions when it records none).
std::vector<std::string> Regions(const json& doc, const std::string& path) {
  if (!doc.contains("settings") || !doc["settings"].is_object() ||
      !doc["settings"].contains("regions"))
    return PaperRegionsWithAll();
  const json& r = doc["settings"]["regions"];
  std::vector<std::string> names;
  if (r.is_array())
    for (const json& e : r)
      if (e.is_string()) names.push_back(e.get<std::string>());
  names.push_back(kAllRegion);
  const std::string problem = r.is_array() && names.size() == r.size() + 1
                                  ? RegionListProblem(names)
                                  : "expected an array of region names";
  if (!problem.empty())
    throw InputError(path + ": settings.regions = " + r.dump() + ": " + problem);
  return names;
}

}  // namespace

std::string TableJobOptions::Validate() const {
  if (results.empty()) return "RESULTS: at least one results.json is required";
  if (by != "pooled" && by != "task" && by != "subject" && by != "sequence")
    return "--by = '" + by + "': must be pooled, task, subject or sequence";
  TableOptions t = table;
  if (!columns.empty()) t.columns = columns;
  return t.Validate();
}

std::string RunTableJob(const TableJobOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  std::vector<std::string> group_order;
  std::map<std::string, std::vector<TableRow>> groups;
  std::vector<TableRow> rows;
  std::vector<std::string> regions;  // every file's, in order of first appearance, "all" last
  for (const std::string& path : o.results) {
    const json doc = ReadJson(path);
    for (const std::string& r : Regions(doc, path))
      if (r != kAllRegion && std::find(regions.begin(), regions.end(), r) == regions.end())
        regions.push_back(r);
    const std::string model =
        StringOr(doc, "model", std::filesystem::path(path).parent_path().string());
    if (o.by == "pooled") {
      rows.push_back(TableRow{
          model, Metrics(doc.contains("pooled") ? doc["pooled"] : json(), path, "pooled")});
    } else if (o.by == "sequence") {
      const json seqs = doc.contains("sequences") && doc["sequences"].is_array() ? doc["sequences"]
                                                                                 : json::array();
      for (size_t i = 0; i < seqs.size(); ++i)
        rows.push_back(TableRow{model + " / " + StringOr(seqs[i], "id", "?"),
                                Metrics(seqs[i], path, "sequences[" + std::to_string(i) + "]")});
    } else {
      const json groups_doc = doc.contains("groups") ? doc["groups"] : json::object();
      const json g =
          groups_doc.is_object() && groups_doc.contains(o.by) && groups_doc[o.by].is_object()
              ? groups_doc[o.by]
              : json::object();
      for (auto it = g.begin(); it != g.end(); ++it) {
        if (!groups.count(it.key())) group_order.push_back(it.key());
        groups[it.key()].push_back(
            TableRow{model, Metrics(it.value(), path, "groups." + o.by + "." + it.key())});
      }
    }
  }
  regions.push_back(kAllRegion);
  TableOptions table = o.table;
  table.columns = o.columns.empty() ? RegionTableColumns(regions) : o.columns;
  std::string text;
  if (o.by == "pooled" || o.by == "sequence") {
    text = RenderTable(rows, table);
  } else {
    for (const std::string& key : group_order) {
      TableOptions t = table;
      t.title = (o.table.title.empty() ? "" : o.table.title + ": ") + o.by + " = " + key;
      text += RenderTable(groups[key], t);
      if (o.table.format != "csv") text += "\n";
    }
  }
  if (!o.out.empty()) WriteFileAtomic(o.out, text);
  return text;
}

}  // namespace ae
