#include "landmarks/scheme.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "decoder/error.h"

namespace ae {
namespace {

using nlohmann::json;

bool IsRegion(const std::string& region) {
  const auto& names = SchemeRegionNames();
  return std::find(names.begin(), names.end(), region) != names.end();
}

std::pair<int, int> ParsePair(const json& j, const std::string& source, const std::string& field,
                              int count) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer())
    throw InputError(source + ": " + field + " = " + j.dump() + ": expected [int, int]");
  const int a = j[0].get<int>(), b = j[1].get<int>();
  if (a < 0 || a >= count || b < 0 || b >= count || a == b)
    throw InputError(source + ": " + field + " = " + j.dump() +
                     ": indices must be distinct and in [0, " + std::to_string(count) + ")");
  return {a, b};
}

}  // namespace

const std::vector<std::string>& SchemeRegionNames() {
  static const std::vector<std::string> names = {"jaw", "eyebrows", "eyes", "nose", "mouth"};
  return names;
}

std::vector<int> LandmarkScheme::Indices(const std::string& region) const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (landmark_regions[i] == region) out.push_back(i);
  return out;
}

std::vector<int> LandmarkScheme::MirrorMap() const {
  std::vector<int> m(size());
  for (int i = 0; i < size(); ++i) m[i] = i;
  for (const auto& [r, l] : mirror_pairs) {
    m[r] = l;
    m[l] = r;
  }
  return m;
}

LandmarkScheme ParseLandmarkScheme(const std::string& json_text, const std::string& source) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw InputError(source + ": JSON parse error: " + what);
  }
  LandmarkScheme s;
  if (!j.is_object()) throw InputError(source + ": top level: expected an object");
  if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty())
    throw InputError(source + ": name = " + (j.contains("name") ? j["name"].dump() : "missing") +
                     ": expected the scheme's name, a non-empty string");
  s.name = j["name"].get<std::string>();
  if (j.contains("version")) {
    if (!j["version"].is_number_integer() || j["version"].get<int>() != 1)
      throw InputError(source + ": version = " + j["version"].dump() + ": must be 1");
  }
  if (!j.contains("landmarks") || !j["landmarks"].is_array())
    throw InputError(source + ": landmarks: missing or not an array");
  const json& lms = j["landmarks"];
  if (lms.empty()) throw InputError(source + ": landmarks: empty, a scheme needs at least one");
  std::map<std::string, int> seen, names;
  for (size_t i = 0; i < lms.size(); ++i) {
    const json& e = lms[i];
    const std::string f = "landmarks[" + std::to_string(i) + "]";
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string() || !e.contains("region") ||
        !e["region"].is_string())
      throw InputError(source + ": " + f + ": needs string fields name and region");
    if (e.contains("index") &&
        (!e["index"].is_number_integer() || e["index"].get<long>() != static_cast<long>(i)))
      throw InputError(source + ": " + f + ".index = " + e["index"].dump() + ": must equal " +
                       std::to_string(i));
    const std::string region = e["region"].get<std::string>();
    if (!IsRegion(region))
      throw InputError(source + ": " + f + ".region = '" + region +
                       "': only the regions jaw, eyebrows, eyes, nose, mouth are supported");
    const std::string name = e["name"].get<std::string>();
    if (name.empty()) throw InputError(source + ": " + f + ".name: empty");
    if (const auto it = names.find(name); it != names.end())
      throw InputError(source + ": " + f + ".name = '" + name + "': also landmarks[" +
                       std::to_string(it->second) + "]");
    names[name] = static_cast<int>(i);
    ++seen[region];
    s.landmark_names.push_back(name);
    s.landmark_regions.push_back(region);
  }
  for (const std::string& region : SchemeRegionNames())
    if (seen[region] == 0)
      throw InputError(source + ": landmarks: region " + region +
                       " has no landmarks (every region is reported: jaw, eyebrows, eyes, nose, "
                       "mouth each need at least one)");
  const int count = s.size();
  if (j.contains("innerLipPairs")) {
    if (!j["innerLipPairs"].is_array())
      throw InputError(source + ": innerLipPairs = " + j["innerLipPairs"].dump() +
                       ": expected an array of [upper, lower] pairs");
    std::vector<int> in_pair(count, 0);
    for (size_t k = 0; k < j["innerLipPairs"].size(); ++k) {
      const std::string f = "innerLipPairs[" + std::to_string(k) + "]";
      auto p = ParsePair(j["innerLipPairs"][k], source, f, count);
      if (s.landmark_regions[p.first] != "mouth" || s.landmark_regions[p.second] != "mouth")
        throw InputError(source + ": " + f + " = " + j["innerLipPairs"][k].dump() +
                         ": both landmarks must be in the mouth region");
      if (in_pair[p.first]++ || in_pair[p.second]++)
        throw InputError(source + ": " + f + " = " + j["innerLipPairs"][k].dump() +
                         ": a landmark appears in two inner-lip pairs");
      s.inner_lip_pairs.push_back(p);
    }
  }
  std::vector<int> used(count, 0);
  if (j.contains("mirrorPairs")) {
    if (!j["mirrorPairs"].is_array()) throw InputError(source + ": mirrorPairs: not an array");
    for (size_t k = 0; k < j["mirrorPairs"].size(); ++k) {
      const std::string f = "mirrorPairs[" + std::to_string(k) + "]";
      auto p = ParsePair(j["mirrorPairs"][k], source, f, count);
      if (s.landmark_regions[p.first] != s.landmark_regions[p.second])
        throw InputError(source + ": " + f + ": landmarks in different regions (" +
                         s.landmark_regions[p.first] + ", " + s.landmark_regions[p.second] + ")");
      if (used[p.first]++ || used[p.second]++)
        throw InputError(source + ": " + f + ": a landmark appears in two mirror pairs");
      s.mirror_pairs.push_back(p);
    }
  }
  if (j.contains("regionWeights")) {
    const json& w = j["regionWeights"];
    if (!w.is_object())
      throw InputError(source + ": regionWeights = " + w.dump() +
                       ": expected an object of region -> weight");
    for (auto it = w.begin(); it != w.end(); ++it) {
      const std::string f = "regionWeights." + it.key();
      if (!IsRegion(it.key()))
        throw InputError(source + ": " + f +
                         ": only the regions jaw, eyebrows, eyes, nose, mouth are supported");
      if (!it.value().is_number() || !std::isfinite(it.value().get<double>()) ||
          it.value().get<double>() <= 0)
        throw InputError(source + ": " + f + " = " + it.value().dump() +
                         ": must be a finite number > 0");
      s.region_weights.emplace_back(it.key(), it.value().get<double>());
    }
  }
  return s;
}

LandmarkScheme LoadLandmarkScheme(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open the landmark scheme");
  std::stringstream ss;
  ss << f.rdbuf();
  return ParseLandmarkScheme(ss.str(), path);
}

void CheckAvatarAgainstScheme(const Avatar& avatar, const LandmarkScheme& scheme,
                              const std::string& anchors_source) {
  const std::string src = !anchors_source.empty() ? anchors_source
                          : avatar.source.empty() ? std::string("avatar")
                                                  : avatar.source;
  if (static_cast<int>(avatar.landmarks.size()) != scheme.size())
    throw InputError(src + ": landmarks: " + std::to_string(avatar.landmarks.size()) +
                     " anchors, scheme " + scheme.name + " has " + std::to_string(scheme.size()));
  for (int i = 0; i < scheme.size(); ++i) {
    const LandmarkAnchor& a = avatar.landmarks[i];
    const std::string f = src + ": landmarks[" + std::to_string(i) + "]";
    if (a.name != scheme.landmark_names[i])
      throw InputError(f + ".name = '" + a.name + "': scheme expects '" + scheme.landmark_names[i] +
                       "'");
    if (a.region != scheme.landmark_regions[i])
      throw InputError(f + ".region = '" + a.region + "': scheme expects '" +
                       scheme.landmark_regions[i] + "'");
    if (a.triangle >= static_cast<uint32_t>(avatar.triangle_count()))
      throw InputError(f + ".triangle = " + std::to_string(a.triangle) + ": mesh has " +
                       std::to_string(avatar.triangle_count()) + " triangles");
  }
}

}  // namespace ae
