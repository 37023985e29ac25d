#include "metrics/results_io.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "decoder/atomic_file.h"
#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/json_parse.h"
#include "decoder/npy.h"

namespace ae {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kSchema = "avatar-eval/results";
constexpr int kVersion = 1;

json MetricJson(const MetricValue& m) {
  json o;
  o["value"] = std::isfinite(m.value) ? json(m.value) : json(nullptr);
  o["unit"] = m.unit;
  o["better"] = m.better;
  if (m.has_ci) o["ci95"] = json::array({m.ci_low, m.ci_high});
  return o;
}

json MetricsJson(const std::vector<MetricValue>& metrics) {
  json o = json::object();
  for (const MetricValue& m : metrics) o[m.name] = MetricJson(m);
  return o;
}

long FrameCount(const std::vector<const SequenceScore*>& seqs) {
  long n = 0;
  for (const SequenceScore* s : seqs) n += static_cast<long>(s->frames.size());
  return n;
}

json SettingsJson(const ScoreSettings& s) {
  json o;
  o["detector"] = s.detector;
  o["detector_id"] = s.detector_id;
  o["landmark_model_hash"] = s.model_hash;
  o["scheme"] = s.scheme;
  o["width"] = s.width;
  o["height"] = s.height;
  o["spp"] = s.spp;
  o["shadows"] = s.shadows;
  o["embree_isa"] = s.embree_isa;
  o["fps"] = s.fps;
  o["closure_threshold_px"] = s.closure_threshold_px;
  o["event_tolerance_frames"] = s.summary.event_tolerance_frames;
  o["lip_closure"] = s.summary.closure_measured
                         ? std::string("measured")
                         : "not measured: scheme " + s.scheme + " has no inner-lip pairs";
  // The paper's regions are implied (files written before region lists were).
  if (s.summary.regions != PaperRegionsWithAll())
    o["regions"] = std::vector<std::string>(s.summary.regions.begin(), s.summary.regions.end() - 1);
  if (!s.vertex_sets.empty()) o["vertex_sets"] = s.vertex_sets;
  if (!s.landmark_anchors.empty()) o["landmark_anchors"] = s.landmark_anchors;
  if (!s.anchors_file.empty()) o["anchors_file"] = s.anchors_file;
  o["bootstrap"] = {{"resamples", s.summary.bootstrap.resamples},
                    {"block_frames", s.summary.bootstrap.block_frames},
                    {"seed", s.summary.bootstrap.seed}};
  return o;
}

json InputJson(const SequenceInput& in) {
  json o;
  o["format"] = in.format;
  o["fps"] = in.fps;
  o["fps_from"] = in.fps_from_file ? "file" : "option";
  o["resampling"] = in.resampled ? "linear" : "none";
  if (in.format == "csv") o["timecode_fps"] = in.timecode_fps;
  o["mapping"] = in.named ? "names" : "positional";
  o["missing"] = in.missing;
  o["ignored"] = in.ignored;
  json columns = json::array();
  for (const auto& [avatar_name, file_name] : in.columns)
    columns.push_back(json::array({avatar_name, file_name}));
  o["columns"] = columns;
  return o;
}

// Typed field access with errors naming the file and the JSON path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const json& Field(const json& o, const std::string& key, const std::string& where) const {
    if (!o.is_object() || !o.contains(key))
      throw InputError(file_ + ": " + where + key + ": missing");
    return o.at(key);
  }
  std::string String(const json& o, const std::string& key, const std::string& where) const {
    const json& v = Field(o, key, where);
    if (!v.is_string())
      throw InputError(file_ + ": " + where + key + " = " + v.dump() + ": expected a string");
    return v.get<std::string>();
  }
  double Number(const json& o, const std::string& key, const std::string& where) const {
    const json& v = Field(o, key, where);
    if (!v.is_number())
      throw InputError(file_ + ": " + where + key + " = " + v.dump() + ": expected a number");
    return v.get<double>();
  }
  long Integer(const json& o, const std::string& key, const std::string& where) const {
    const json& v = Field(o, key, where);
    if (!v.is_number_integer())
      throw InputError(file_ + ": " + where + key + " = " + v.dump() + ": expected an integer");
    return v.get<long>();
  }
  bool Bool(const json& o, const std::string& key, const std::string& where) const {
    const json& v = Field(o, key, where);
    if (!v.is_boolean())
      throw InputError(file_ + ": " + where + key + " = " + v.dump() + ": expected true/false");
    return v.get<bool>();
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

std::vector<std::string> StringList(const Reader& r, const json& o, const std::string& key,
                                    const std::string& where) {
  const json& v = r.Field(o, key, where);
  std::vector<std::string> out;
  if (!v.is_array())
    throw InputError(r.file() + ": " + where + key + " = " + v.dump() + ": expected an array");
  for (const json& e : v) {
    if (!e.is_string())
      throw InputError(r.file() + ": " + where + key + " = " + v.dump() +
                       ": expected an array of strings");
    out.push_back(e.get<std::string>());
  }
  return out;
}

// Results written before inputs were recorded read as .npy at the scoring rate.
SequenceInput ParseInput(const Reader& r, const json& seq, const std::string& key,
                         const std::string& where, double settings_fps) {
  SequenceInput in;
  in.fps = settings_fps;
  if (!seq.contains(key)) return in;
  const json& o = seq.at(key);
  const std::string w = where + key + ".";
  in.format = r.String(o, "format", w);
  in.fps = r.Number(o, "fps", w);
  const std::string from = r.String(o, "fps_from", w);
  const std::string resampling = r.String(o, "resampling", w);
  const std::string mapping = r.String(o, "mapping", w);
  if (from != "file" && from != "option")
    throw InputError(r.file() + ": " + w + "fps_from = '" + from + "': expected file or option");
  if (resampling != "linear" && resampling != "none")
    throw InputError(r.file() + ": " + w + "resampling = '" + resampling +
                     "': expected linear or none");
  if (mapping != "names" && mapping != "positional")
    throw InputError(r.file() + ": " + w + "mapping = '" + mapping +
                     "': expected names or positional");
  in.fps_from_file = from == "file";
  in.resampled = resampling == "linear";
  if (o.contains("timecode_fps")) {
    in.timecode_fps = r.Number(o, "timecode_fps", w);
    if (!(in.timecode_fps >= 0) || !std::isfinite(in.timecode_fps))
      throw InputError(r.file() + ": " + w + "timecode_fps = " + o["timecode_fps"].dump() +
                       ": must be >= 0 (0 = inferred)");
  }
  in.named = mapping == "names";
  in.missing = StringList(r, o, "missing", w);
  in.ignored = StringList(r, o, "ignored", w);
  const json& columns = r.Field(o, "columns", w);
  if (!columns.is_array())
    throw InputError(r.file() + ": " + w + "columns: expected an array of [avatar, file] names");
  for (const json& c : columns) {
    if (!c.is_array() || c.size() != 2 || !c[0].is_string() || !c[1].is_string())
      throw InputError(r.file() + ": " + w + "columns: " + c.dump() +
                       ": expected [avatar name, file name]");
    in.columns.emplace_back(c[0].get<std::string>(), c[1].get<std::string>());
  }
  return in;
}

ScoreSettings ParseSettings(const Reader& r, const json& o) {
  const std::string w = "settings.";
  ScoreSettings s;
  s.detector = r.String(o, "detector", w);
  s.detector_id = r.String(o, "detector_id", w);
  s.model_hash = r.String(o, "landmark_model_hash", w);
  s.scheme = r.String(o, "scheme", w);
  s.width = static_cast<int>(r.Integer(o, "width", w));
  s.height = static_cast<int>(r.Integer(o, "height", w));
  s.spp = static_cast<int>(r.Integer(o, "spp", w));
  s.shadows = r.Bool(o, "shadows", w);
  if (o.contains("embree_isa")) s.embree_isa = r.String(o, "embree_isa", w);
  s.fps = r.Number(o, "fps", w);
  s.closure_threshold_px = r.Number(o, "closure_threshold_px", w);
  s.summary.event_tolerance_frames = r.Integer(o, "event_tolerance_frames", w);
  if (o.contains("lip_closure"))
    s.summary.closure_measured = r.String(o, "lip_closure", w) == "measured";
  if (o.contains("regions")) {
    s.summary.regions = StringList(r, o, "regions", w);
    s.summary.regions.push_back(kAllRegion);
    if (const std::string p = RegionListProblem(s.summary.regions); !p.empty())
      throw InputError(r.file() + ": settings.regions = " + o.at("regions").dump() + ": " + p +
                       " (\"all\" is implied, last)");
  }
  if (o.contains("vertex_sets")) s.vertex_sets = r.String(o, "vertex_sets", w);
  if (o.contains("landmark_anchors")) s.landmark_anchors = r.String(o, "landmark_anchors", w);
  if (o.contains("anchors_file")) s.anchors_file = r.String(o, "anchors_file", w);
  const json& b = r.Field(o, "bootstrap", w);
  s.summary.bootstrap.resamples = static_cast<int>(r.Integer(b, "resamples", w + "bootstrap."));
  s.summary.bootstrap.block_frames =
      static_cast<int>(r.Integer(b, "block_frames", w + "bootstrap."));
  const json& seed = r.Field(b, "seed", w + "bootstrap.");
  if (!seed.is_number_unsigned() && !seed.is_number_integer())
    throw InputError(r.file() + ": settings.bootstrap.seed = " + seed.dump() +
                     ": expected an integer");
  s.summary.bootstrap.seed = seed.get<uint64_t>();
  return s;
}

// Names the first differing field of two settings, or "" when equal.
std::string SettingsDifference(const ScoreSettings& a, const ScoreSettings& b) {
  const json ja = SettingsJson(a), jb = SettingsJson(b);
  for (auto it = ja.begin(); it != ja.end(); ++it) {
    // Each avatar of a merge may have its own sidecar: provenance, not a
    // setting the scores depend on.
    if (it.key() == "anchors_file") continue;
    if (!jb.contains(it.key()) || jb.at(it.key()) != it.value())
      return "settings." + it.key() + ": " + it.value().dump() + " vs " +
             (jb.contains(it.key()) ? jb.at(it.key()).dump() : "missing");
  }
  return "";
}

std::string ArrayName(const std::string& id, const char* what) { return id + "." + what + ".npy"; }

void CheckShape(const std::string& path, const std::vector<size_t>& shape,
                const std::vector<size_t>& expected) {
  if (shape == expected) return;
  auto str = [](const std::vector<size_t>& s) {
    std::string o = "(";
    for (size_t i = 0; i < s.size(); ++i) o += (i ? ", " : "") + std::to_string(s[i]);
    return o + ")";
  };
  throw InputError(path + ": shape " + str(shape) + ", expected " + str(expected));
}

void WriteSequenceArrays(const SequenceScore& s, size_t r,
                         const std::function<std::string(const std::string&)>& path_of) {
  const size_t t = s.frames.size();
  std::vector<double> sq(t * r), dist(t * r), geo(t * 4);
  std::vector<int64_t> counts(t * 2 * r);
  std::vector<unsigned char> closure(t * 4);
  std::vector<float> gap(t * 2);
  for (size_t f = 0; f < t; ++f) {
    const FrameRecord& fr = s.frames[f];
    if (static_cast<size_t>(fr.regions()) != r || fr.dist_px.size() != r || fr.count.size() != r ||
        fr.excluded.size() != r)
      throw InternalError("WriteResults: sequence '" + s.id + "' frame " +
                          std::to_string(s.begin + static_cast<long>(f)) + ": " +
                          std::to_string(fr.regions()) + " regions, settings list " +
                          std::to_string(r));
    for (size_t k = 0; k < r; ++k) {
      sq[f * r + k] = fr.sq_px2[k];
      dist[f * r + k] = fr.dist_px[k];
      counts[(f * 2) * r + k] = fr.count[k];
      counts[(f * 2 + 1) * r + k] = fr.excluded[k];
    }
    closure[f * 4 + 0] = fr.gt_found;
    closure[f * 4 + 1] = fr.pred_found;
    closure[f * 4 + 2] = fr.gt_closed;
    closure[f * 4 + 3] = fr.pred_closed;
    gap[f * 2] = fr.gt_lip_gap_px;
    gap[f * 2 + 1] = fr.pred_lip_gap_px;
    geo[f * 4 + 0] = fr.lve_max_sq_mm2;
    geo[f * 4 + 1] = fr.lve_max_mm;
    geo[f * 4 + 2] = fr.lve_centred_max_mm;
    geo[f * 4 + 3] = fr.mve_mm;
  }
  WriteNpyF64(path_of(ArrayName(s.id, "landmark_sq_px2")), {t, r}, sq.data());
  WriteNpyF64(path_of(ArrayName(s.id, "landmark_dist_px")), {t, r}, dist.data());
  WriteNpyI64(path_of(ArrayName(s.id, "landmark_counts")), {t, 2, r}, counts.data());
  WriteNpyU8(path_of(ArrayName(s.id, "closure")), {t, 4}, closure.data());
  WriteNpy(path_of(ArrayName(s.id, "lip_gap_px")), {t, 2}, gap.data());
  WriteNpyF64(path_of(ArrayName(s.id, "geometry_mm")), {t, 4}, geo.data());
  const std::vector<uint32_t>& verts = s.dynamics.vertices();
  const std::vector<ExactSum>& sums = s.dynamics.sums();
  std::vector<int64_t> v64(verts.begin(), verts.end()), moments(sums.size() * 2);
  for (size_t i = 0; i < sums.size(); ++i) {
    moments[2 * i] = sums[i].high();
    moments[2 * i + 1] = sums[i].low();
  }
  WriteNpyI64(path_of(ArrayName(s.id, "upper_face_vertices")), {verts.size()}, v64.data());
  WriteNpyI64(path_of(ArrayName(s.id, "upper_face_moments")), {verts.size(), 4, 2}, moments.data());
}

void ReadSequenceArrays(const std::string& dir, size_t r, SequenceScore* s) {
  const size_t t = static_cast<size_t>(s->end - s->begin);
  std::vector<size_t> shape;
  auto path = [&](const char* what) { return (fs::path(dir) / ArrayName(s->id, what)).string(); };
  const std::vector<double> sq = ReadNpyF64(path("landmark_sq_px2"), &shape);
  CheckShape(path("landmark_sq_px2"), shape, {t, r});
  const std::vector<double> dist = ReadNpyF64(path("landmark_dist_px"), &shape);
  CheckShape(path("landmark_dist_px"), shape, {t, r});
  const std::vector<int64_t> counts = ReadNpyI64(path("landmark_counts"), &shape);
  CheckShape(path("landmark_counts"), shape, {t, 2, r});
  const std::vector<unsigned char> closure = ReadNpyU8(path("closure"), &shape);
  CheckShape(path("closure"), shape, {t, 4});
  const NpyArray gap = ReadNpy(path("lip_gap_px"));
  CheckShape(path("lip_gap_px"), gap.shape, {t, 2});
  const std::vector<double> geo = ReadNpyF64(path("geometry_mm"), &shape);
  CheckShape(path("geometry_mm"), shape, {t, 4});
  const std::vector<int64_t> v64 = ReadNpyI64(path("upper_face_vertices"), &shape);
  CheckShape(path("upper_face_vertices"), shape, {v64.size()});
  const std::vector<int64_t> moments = ReadNpyI64(path("upper_face_moments"), &shape);
  CheckShape(path("upper_face_moments"), shape, {v64.size(), 4, 2});

  s->frames.assign(t, FrameRecord{});
  for (size_t f = 0; f < t; ++f) {
    FrameRecord& fr = s->frames[f];
    fr.ResizeRegions(static_cast<int>(r));
    for (size_t k = 0; k < r; ++k) {
      fr.sq_px2[k] = sq[f * r + k];
      fr.dist_px[k] = dist[f * r + k];
      fr.count[k] = static_cast<int32_t>(counts[(f * 2) * r + k]);
      fr.excluded[k] = static_cast<int32_t>(counts[(f * 2 + 1) * r + k]);
    }
    fr.gt_found = closure[f * 4 + 0];
    fr.pred_found = closure[f * 4 + 1];
    fr.gt_closed = closure[f * 4 + 2];
    fr.pred_closed = closure[f * 4 + 3];
    fr.gt_lip_gap_px = gap.data[f * 2];
    fr.pred_lip_gap_px = gap.data[f * 2 + 1];
    fr.lve_max_sq_mm2 = geo[f * 4 + 0];
    fr.lve_max_mm = geo[f * 4 + 1];
    fr.lve_centred_max_mm = geo[f * 4 + 2];
    fr.mve_mm = geo[f * 4 + 3];
  }
  std::vector<uint32_t> verts(v64.size());
  for (size_t i = 0; i < v64.size(); ++i) {
    if (v64[i] < 0 || v64[i] > UINT32_MAX)
      throw InputError(path("upper_face_vertices") + ": [" + std::to_string(i) +
                       "] = " + std::to_string(v64[i]) + ": not a vertex index");
    verts[i] = static_cast<uint32_t>(v64[i]);
  }
  std::vector<ExactSum> sums(v64.size() * 4);
  for (size_t i = 0; i < sums.size(); ++i)
    sums[i] = ExactSum::FromParts(moments[2 * i], moments[2 * i + 1]);
  s->dynamics =
      UpperFaceDynamics::FromSums(std::move(verts), std::move(sums), static_cast<long>(t));
}

json GroupsJson(const Results& results) {
  json groups = json::object();
  for (const char* key : {"task", "subject"}) {
    std::vector<std::string> order;
    std::map<std::string, std::vector<const SequenceScore*>> by;
    for (const SequenceScore& s : results.sequences) {
      const std::string& v = std::string(key) == "task" ? s.task : s.subject;
      if (v.empty()) continue;
      if (!by.count(v)) order.push_back(v);
      by[v].push_back(&s);
    }
    json g = json::object();
    for (const std::string& v : order)
      g[v] = {{"sequences", by[v].size()},
              {"frames", FrameCount(by[v])},
              {"metrics", MetricsJson(Summarize(by[v], results.settings.summary))}};
    groups[key] = g;
  }
  return groups;
}

}  // namespace

std::string ResultsJson(const Results& results, const ToolInfo& tool) {
  if (results.sources.size() != results.sequences.size())
    throw InternalError("ResultsJson: " + std::to_string(results.sources.size()) + " sources for " +
                        std::to_string(results.sequences.size()) + " sequences");
  json doc;
  doc["schema"] = kSchema;
  doc["version"] = kVersion;
  doc["model"] = results.model;
  doc["tool"] = {{"name", "avatar-eval"}, {"version", tool.version}};
  if (!tool.commit.empty()) doc["tool"]["commit"] = tool.commit;
  doc["settings"] = SettingsJson(results.settings);
  std::vector<const SequenceScore*> all;
  for (const SequenceScore& s : results.sequences) all.push_back(&s);
  doc["pooled"] = {{"sequences", all.size()},
                   {"frames", FrameCount(all)},
                   {"metrics", MetricsJson(Summarize(all, results.settings.summary))}};
  doc["groups"] = GroupsJson(results);
  json seqs = json::array();
  for (size_t i = 0; i < results.sequences.size(); ++i) {
    const SequenceScore& s = results.sequences[i];
    const SequenceSource& src = results.sources[i];
    json o;
    o["id"] = s.id;
    o["subject"] = s.subject;
    o["task"] = s.task;
    o["avatar"] = src.avatar;
    if (!src.avatar_hash.empty()) o["avatar_hash"] = src.avatar_hash;
    o["gt"] = src.gt;
    o["pred"] = src.pred;
    o["gt_hash"] = src.gt_hash;
    o["pred_hash"] = src.pred_hash;
    o["total_frames"] = src.total_frames;
    o["gt_input"] = InputJson(src.gt_input);
    o["pred_input"] = InputJson(src.pred_input);
    o["frames"] = json::array({s.begin, s.end});
    if (!src.command.empty()) o["command"] = src.command;
    o["metrics"] = MetricsJson(Summarize({&s}, results.settings.summary));
    seqs.push_back(o);
  }
  doc["sequences"] = seqs;
  return doc.dump(2) + "\n";
}

void WriteResults(const Results& results, const ToolInfo& tool,
                  const std::function<std::string(const std::string&)>& path_of) {
  std::set<std::string> ids;
  for (const SequenceScore& s : results.sequences) {
    if (!ids.insert(s.id).second)
      throw InternalError("WriteResults: sequence id '" + s.id + "' twice (merge shards first)");
    WriteSequenceArrays(s, results.settings.summary.regions.size(), path_of);
  }
  WriteFileAtomic(path_of("results.json"), ResultsJson(results, tool));
}

Results ReadResults(const std::string& results_json) {
  CheckInputFile(results_json);
  std::ifstream in(results_json, std::ios::binary);
  if (!in) throw IoError(results_json + ": cannot open: " + std::strerror(errno));
  const json doc = ParseJsonFile(in, results_json);
  const Reader r(results_json);
  const std::string schema = r.String(doc, "schema", "");
  if (schema != kSchema)
    throw InputError(results_json + ": schema = '" + schema + "': expected '" + kSchema + "'");
  const long version = r.Integer(doc, "version", "");
  if (version != kVersion)
    throw InputError(results_json + ": version = " + std::to_string(version) +
                     ": this build reads version " + std::to_string(kVersion));
  Results out;
  out.model = r.String(doc, "model", "");
  out.settings = ParseSettings(r, r.Field(doc, "settings", ""));
  const json& seqs = r.Field(doc, "sequences", "");
  if (!seqs.is_array()) throw InputError(results_json + ": sequences: expected an array");
  const std::string dir = fs::path(results_json).parent_path().string();
  for (size_t i = 0; i < seqs.size(); ++i) {
    const std::string w = "sequences[" + std::to_string(i) + "].";
    const json& o = seqs[i];
    SequenceScore s;
    SequenceSource src;
    s.id = r.String(o, "id", w);
    s.subject = r.String(o, "subject", w);
    s.task = r.String(o, "task", w);
    src.avatar = r.String(o, "avatar", w);
    if (o.contains("avatar_hash")) src.avatar_hash = r.String(o, "avatar_hash", w);
    if (o.contains("command")) src.command = r.String(o, "command", w);
    src.gt = r.String(o, "gt", w);
    src.pred = r.String(o, "pred", w);
    src.gt_hash = r.String(o, "gt_hash", w);
    src.pred_hash = r.String(o, "pred_hash", w);
    src.total_frames = r.Integer(o, "total_frames", w);
    src.gt_input = ParseInput(r, o, "gt_input", w, out.settings.fps);
    src.pred_input = ParseInput(r, o, "pred_input", w, out.settings.fps);
    const json& fr = r.Field(o, "frames", w);
    if (!fr.is_array() || fr.size() != 2 || !fr[0].is_number_integer() ||
        !fr[1].is_number_integer() || fr[0].get<long>() < 0 ||
        fr[1].get<long>() < fr[0].get<long>())
      throw InputError(results_json + ": " + w + "frames = " + fr.dump() +
                       ": expected [begin, end] with 0 <= begin <= end");
    s.begin = fr[0].get<long>();
    s.end = fr[1].get<long>();
    ReadSequenceArrays(dir.empty() ? "." : dir, out.settings.summary.regions.size(), &s);
    out.sequences.push_back(std::move(s));
    out.sources.push_back(src);
  }
  return out;
}

Results MergeResults(const std::vector<Results>& parts) {
  if (parts.empty()) throw UsageError("merge: no results to merge");
  Results out;
  out.model = parts[0].model;
  out.settings = parts[0].settings;
  std::vector<SequenceScore> shards;
  std::map<std::string, SequenceSource> sources;
  for (size_t p = 0; p < parts.size(); ++p) {
    const Results& r = parts[p];
    if (r.model != out.model)
      throw InputError("merge: part " + std::to_string(p + 1) + ": model '" + r.model +
                       "' differs from part 1's '" + out.model + "'");
    if (r.settings.summary.regions != out.settings.summary.regions)
      throw InputError("merge: part " + std::to_string(p + 1) + ": regions " +
                       RegionListText(r.settings.summary.regions) + " differ from part 1's " +
                       RegionListText(out.settings.summary.regions) +
                       " (results of one region list merge)");
    if (std::string d = SettingsDifference(out.settings, r.settings); !d.empty())
      throw InputError("merge: part " + std::to_string(p + 1) + ": " + d + " (part 1)");
    for (size_t i = 0; i < r.sequences.size(); ++i) {
      const SequenceSource& src = r.sources[i];
      auto it = sources.find(r.sequences[i].id);
      if (it == sources.end()) {
        sources[r.sequences[i].id] = src;
      } else if (it->second.gt_hash != src.gt_hash || it->second.pred_hash != src.pred_hash ||
                 it->second.avatar != src.avatar || it->second.avatar_hash != src.avatar_hash) {
        throw InputError("merge: part " + std::to_string(p + 1) + ": sequence '" +
                         r.sequences[i].id +
                         "': shards come from different GT/prediction files or avatars");
      }
      shards.push_back(r.sequences[i]);
    }
  }
  out.sequences = MergeAll(shards);
  for (const SequenceScore& s : out.sequences) out.sources.push_back(sources.at(s.id));
  return out;
}

}  // namespace ae
