#include "pipeline/batch/manifest.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/json_parse.h"

namespace ae {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

bool SafeName(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return true;
}

std::string Resolve(const std::string& dir, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(dir) / p).lexically_normal().string();
}

}  // namespace

std::string ManifestModel::PredictionFor(const ManifestSequence& s) const {
  std::vector<std::string> found;
  for (const char* ext : {"npy", "npz", "csv", "json", "NPY", "NPZ", "CSV", "JSON"}) {
    const std::string p = predictions + "/" + s.id + "." + ext;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    // A case-insensitive file system finds ID.npy as ID.NPY too: one file.
    bool same = false;
    for (const std::string& f : found) same = same || fs::equivalent(f, p, ec);
    if (!same) found.push_back(p);
  }
  if (found.size() > 1)
    throw InputError("model " + name + ", sequence " + s.id + ": " + found[0] + " and " + found[1] +
                     " both exist: keep one prediction per sequence");
  return found.empty() ? predictions + "/" + s.id + ".npy" : found[0];
}

Manifest ReadManifest(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  const json doc = ParseJsonFile(in, path);
  auto str = [&](const json& o, const char* key, const std::string& where, bool required,
                 const std::string& fallback = "") -> std::string {
    if (!o.contains(key)) {
      if (required) throw InputError(path + ": " + where + "." + key + ": missing");
      return fallback;
    }
    if (!o[key].is_string())
      throw InputError(path + ": " + where + "." + key + " = " + o[key].dump() +
                       ": expected a string");
    return o[key].get<std::string>();
  };
  if (!doc.is_object() || !doc.contains("schema") || doc["schema"] != "avatar-eval/manifest")
    throw InputError(path + ": schema: expected 'avatar-eval/manifest'");
  if (!doc.contains("version") || doc["version"] != 1)
    throw InputError(path + ": version = " +
                     (doc.contains("version") ? doc["version"].dump() : std::string("missing")) +
                     ": this build reads version 1");
  Manifest m;
  m.path = path;
  const std::string dir = fs::path(path).parent_path().string();
  if (!doc.contains("sequences") || !doc["sequences"].is_array() || doc["sequences"].empty())
    throw InputError(path + ": sequences: expected a non-empty array");
  if (!doc.contains("models") || !doc["models"].is_array() || doc["models"].empty())
    throw InputError(path + ": models: expected a non-empty array");
  std::set<std::string> ids, names;
  for (size_t i = 0; i < doc["sequences"].size(); ++i) {
    const json& o = doc["sequences"][i];
    const std::string w = "sequences[" + std::to_string(i) + "]";
    if (!o.is_object()) throw InputError(path + ": " + w + ": expected an object");
    ManifestSequence s;
    s.id = str(o, "id", w, true);
    if (!SafeName(s.id))
      throw InputError(path + ": " + w + ".id = '" + s.id + "': use only [A-Za-z0-9_.-]");
    if (!ids.insert(s.id).second)
      throw InputError(path + ": " + w + ".id = '" + s.id + "': used twice");
    s.avatar = str(o, "avatar", w, true);
    s.subject = str(o, "subject", w, false, s.avatar);
    s.task = str(o, "task", w, false);
    s.gt = Resolve(dir, str(o, "gt", w, true));
    s.audio = Resolve(dir, str(o, "audio", w, false));
    if (o.contains("fps")) {
      if (!o["fps"].is_number() || !(o["fps"].get<double>() > 0))
        throw InputError(path + ": " + w + ".fps = " + o["fps"].dump() + ": must be > 0");
      s.fps = o["fps"].get<double>();
    }
    if (s.avatar.find('/') != std::string::npos || s.avatar.find(".gl") != std::string::npos)
      s.avatar = Resolve(dir, s.avatar);
    m.sequences.push_back(s);
  }
  for (size_t i = 0; i < doc["models"].size(); ++i) {
    const json& o = doc["models"][i];
    const std::string w = "models[" + std::to_string(i) + "]";
    if (!o.is_object()) throw InputError(path + ": " + w + ": expected an object");
    ManifestModel mm;
    mm.name = str(o, "name", w, true);
    if (!SafeName(mm.name))
      throw InputError(path + ": " + w + ".name = '" + mm.name + "': use only [A-Za-z0-9_.-]");
    if (!names.insert(mm.name).second)
      throw InputError(path + ": " + w + ".name = '" + mm.name + "': used twice");
    mm.predictions = Resolve(dir, str(o, "predictions", w, true));
    if (o.contains("fps")) {
      if (!o["fps"].is_number() || !(o["fps"].get<double>() > 0))
        throw InputError(path + ": " + w + ".fps = " + o["fps"].dump() + ": must be > 0");
      mm.fps = o["fps"].get<double>();
    }
    m.models.push_back(mm);
  }
  return m;
}

}  // namespace ae
