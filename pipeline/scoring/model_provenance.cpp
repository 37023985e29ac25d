#include "pipeline/scoring/model_provenance.h"

#include "decoder/neural/neural_model.h"

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "decoder/atomic_file.h"
#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "landmarks/detector.h"

namespace ae {
namespace fs = std::filesystem;
namespace {

constexpr const char* kSchema = "avatar-eval/landmark-model";

std::string Fnv64Hex(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool IsExternalUri(const std::string& uri) { return !uri.empty() && uri.rfind("data:", 0) != 0; }

}  // namespace

std::string ProvenancePath(const std::string& model) { return model + ".json"; }

std::string AvatarContentHash(const std::string& avatar_path) {
  const fs::path path(avatar_path);
  std::vector<fs::path> files = {path};
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (IsNeuralAvatarPath(avatar_path)) {
    // A neural avatar: its descriptor, the ONNX decoder and the template.
    const NeuralModel m = ReadNeuralModel(avatar_path);
    return Fnv64Hex(path.filename().string() + ":" + HashFile(avatar_path) + ";decoder:" +
                    HashFile(m.decoder_path) + ";template:" + AvatarContentHash(m.template_path));
  }
  if (ext == ".gltf") {
    CheckInputFile(avatar_path);
    std::ifstream in(avatar_path);
    if (!in) throw IoError(avatar_path + ": cannot open");
    const nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
    if (doc.is_discarded()) throw InputError(avatar_path + ": not JSON");
    for (const char* key : {"buffers", "images"}) {
      if (!doc.contains(key) || !doc[key].is_array()) continue;
      for (const auto& item : doc[key])
        if (item.is_object() && item.contains("uri") && item["uri"].is_string() &&
            IsExternalUri(item["uri"].get<std::string>()))
          files.push_back(path.parent_path() / item["uri"].get<std::string>());
    }
    // The texture basis (decoder/README.md) is pixels too.
    const nlohmann::json* tb = nullptr;
    if (doc.contains("extras") && doc["extras"].is_object() &&
        doc["extras"].contains("avatar_eval") && doc["extras"]["avatar_eval"].is_object() &&
        doc["extras"]["avatar_eval"].contains("textureBasis"))
      tb = &doc["extras"]["avatar_eval"]["textureBasis"];
    if (tb != nullptr && tb->is_object() && tb->contains("uri") && (*tb)["uri"].is_string() &&
        IsExternalUri((*tb)["uri"].get<std::string>()))
      files.push_back(path.parent_path() / (*tb)["uri"].get<std::string>());
  }
  std::string all;
  for (const fs::path& f : files) all += f.filename().string() + ":" + HashFile(f.string()) + ";";
  return Fnv64Hex(all);
}

void WriteLandmarkModelProvenance(const std::string& model, const LandmarkModelProvenance& p) {
  nlohmann::ordered_json j;
  j["schema"] = kSchema;
  j["version"] = 1;
  j["scheme"] = p.scheme;
  j["points"] = p.points;
  nlohmann::ordered_json avatars = nlohmann::ordered_json::array();
  for (const LandmarkModelAvatar& a : p.avatars)
    avatars.push_back({{"name", a.name}, {"content_hash", a.content_hash}});
  j["avatars"] = avatars;
  j["recipe"] = p.recipe;
  WriteFileAtomic(ProvenancePath(model), j.dump(2) + "\n");
}

std::optional<LandmarkModelProvenance> ReadLandmarkModelProvenance(const std::string& model) {
  const std::string path = ProvenancePath(model);
  if (!fs::exists(path)) return std::nullopt;
  CheckInputFile(path);
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(path + ": not a JSON object");
  // Not j.value(key, default): it throws json::type_error when the file's
  // value has another type than the default.
  if (!j.contains("schema") || j["schema"] != kSchema)
    throw InputError(path + ": schema: expected \"" + std::string(kSchema) + "\"");
  if (!j.contains("version") || j["version"] != 1)
    throw InputError(path + ": version = " +
                     (j.contains("version") ? j["version"].dump() : "missing") + ": expected 1");
  LandmarkModelProvenance p;
  if (!j.contains("scheme") || !j["scheme"].is_string())
    throw InputError(path + ": scheme: missing or not a string");
  p.scheme = j["scheme"].get<std::string>();
  if (!j.contains("points") || !j["points"].is_number_integer() ||
      j["points"].get<long long>() <= 0 || j["points"].get<long long>() > 1000000)
    throw InputError(path + ": points: missing or not an integer in [1, 1000000]");
  p.points = j["points"].get<int>();
  if (!j.contains("avatars") || !j["avatars"].is_array() || j["avatars"].empty())
    throw InputError(path + ": avatars: missing or empty");
  for (size_t i = 0; i < j["avatars"].size(); ++i) {
    const auto& a = j["avatars"][i];
    const std::string field = path + ": avatars[" + std::to_string(i) + "]";
    if (!a.is_object() || !a.contains("name") || !a["name"].is_string() ||
        !a.contains("content_hash") || !a["content_hash"].is_string())
      throw InputError(field + ": needs string name and content_hash");
    p.avatars.push_back({a["name"].get<std::string>(), a["content_hash"].get<std::string>()});
  }
  if (j.contains("recipe")) {
    if (!j["recipe"].is_string())
      throw InputError(path + ": recipe = " + j["recipe"].dump() + ": expected a string");
    p.recipe = j["recipe"].get<std::string>();
  }
  return p;
}

std::string LandmarkModelBeside(const std::string& avatar_path) {
  const fs::path a(avatar_path);
  return (a.parent_path() / (a.stem().string() + ".kazemi.dat")).string();
}

std::string CheckLandmarkModelFor(const std::string& model, bool explicit_model,
                                  const std::string& avatar_path, const std::string& scheme) {
  const bool neural = fs::path(avatar_path).extension() == ".json";
  const std::string train = "train one with `avatar-eval train-landmarks --avatars " + avatar_path +
                            (neural ? " --expressions CODES.npy" : "") + " --out " +
                            LandmarkModelBeside(avatar_path) +
                            "` (used by default there), or use --detector oracle";
  const std::optional<LandmarkModelProvenance> p = ReadLandmarkModelProvenance(model);
  if (!p) {
    if (explicit_model)
      return model + ": no " + ProvenancePath(model) +
             ": cannot check which avatars it was trained for";
    throw InputError(model + ": no " + ProvenancePath(model) +
                     " saying what it was trained for: " + train);
  }
  if (p->scheme != scheme)
    throw InputError(model + ": trained for scheme " + p->scheme + ", the avatar's landmarks are " +
                     scheme + " (pass --scheme " + p->scheme + " or a model for " + scheme + ")");
  const std::string hash = AvatarContentHash(avatar_path);
  std::string names;
  for (const LandmarkModelAvatar& a : p->avatars) {
    if (a.content_hash == hash) return "";
    names += (names.empty() ? "" : ", ") + a.name;
  }
  const std::string what = model + " was trained for " + names + ", not for " + avatar_path +
                           " (content hash " + hash + ")";
  if (explicit_model) return what + ": its landmarks may be off";
  throw InputError(what + ": " + train);
}

}  // namespace ae
