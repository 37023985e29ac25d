#include "landmarks/scheme.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"

namespace ae {
namespace {

using nlohmann::json;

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

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The report order without a "regions" list: the paper's regions present,
// in PaperRegionOrder(), then the others in order of first appearance.
std::vector<std::string> DefaultOrder(const std::vector<std::string>& first_appearance) {
  std::vector<std::string> order;
  for (const std::string& r : PaperRegionOrder())
    if (Contains(first_appearance, r)) order.push_back(r);
  for (const std::string& r : first_appearance)
    if (!Contains(order, r)) order.push_back(r);
  return order;
}

// "regions": names in report order, or the descriptive {name, first, last}
// objects of the shipped schemes (checked, the default order kept).
std::vector<std::string> ParseRegions(const json& j, const LandmarkScheme& s,
                                      const std::vector<std::string>& used,
                                      const std::string& source) {
  if (!j.is_array() || j.empty())
    throw InputError(source + ": regions = " + j.dump() +
                     ": expected an array of region names in report order");
  const bool objects = j[0].is_object();
  std::vector<std::string> listed;
  for (size_t k = 0; k < j.size(); ++k) {
    const std::string f = "regions[" + std::to_string(k) + "]";
    const json& e = j[k];
    if (objects != e.is_object() || (!objects && !e.is_string()) ||
        (objects && (!e.contains("name") || !e["name"].is_string())))
      throw InputError(source + ": " + f + " = " + e.dump() +
                       ": expected a region name (or, in every entry, an object with a string "
                       "\"name\")");
    const std::string name = objects ? e["name"].get<std::string>() : e.get<std::string>();
    if (!Contains(used, name))
      throw InputError(source + ": " + f + " = '" + name +
                       "': no landmark is in this region (regions must list exactly the "
                       "regions the landmarks use: " +
                       Join(used) + ")");
    if (Contains(listed, name))
      throw InputError(source + ": " + f + " = '" + name + "': listed twice");
    if (objects) {
      const std::vector<int> idx = s.Indices(name);
      for (const auto& [key, want] :
           {std::make_pair("first", idx.front()), std::make_pair("last", idx.back())}) {
        if (!e.contains(key)) continue;
        if (!e[key].is_number_integer() || e[key].get<long>() != want)
          throw InputError(source + ": " + f + "." + key + " = " + e[key].dump() + ": region " +
                           name + "'s " + key + " landmark is " + std::to_string(want));
      }
    }
    listed.push_back(name);
  }
  for (const std::string& r : used)
    if (!Contains(listed, r))
      throw InputError(source + ": regions = " + j.dump() + ": region '" + r +
                       "' is used by landmarks but not listed");
  return objects ? DefaultOrder(used) : listed;
}

}  // namespace

const std::vector<std::string>& PaperRegionOrder() {
  static const std::vector<std::string> names = {"eyebrows", "eyes", "nose", "mouth", "jaw"};
  return names;
}

std::string RegionNameProblem(const std::string& name) {
  if (name == "all") return "'all' is the pool of every landmark, not a region";
  // Metric names are "<region>.<statistic>" beside these groups' own.
  for (const char* group : {"lip_closure", "geometry", "frames"})
    if (name == group) return "'" + name + "' names a group of metrics, not a region";
  const bool ok_length = !name.empty() && name.size() <= static_cast<size_t>(kMaxRegionNameLength);
  bool ok_chars = ok_length && name[0] >= 'a' && name[0] <= 'z';
  for (char c : name)
    ok_chars = ok_chars && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
  if (!ok_chars)
    return "a region name is [a-z][a-z0-9_]*, 1 to " + std::to_string(kMaxRegionNameLength) +
           " characters";
  return "";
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
  std::map<std::string, int> names;
  std::vector<std::string> used;  // regions in order of first appearance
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
    if (const std::string why = RegionNameProblem(region); !why.empty())
      throw InputError(source + ": " + f + ".region = '" + region + "': " + why);
    if (!Contains(used, region)) {
      if (static_cast<int>(used.size()) == kMaxSchemeRegions)
        throw InputError(source + ": " + f + ".region = '" + region + "': more than " +
                         std::to_string(kMaxSchemeRegions) + " regions");
      used.push_back(region);
    }
    const std::string name = e["name"].get<std::string>();
    if (name.empty()) throw InputError(source + ": " + f + ".name: empty");
    if (const auto it = names.find(name); it != names.end())
      throw InputError(source + ": " + f + ".name = '" + name + "': also landmarks[" +
                       std::to_string(it->second) + "]");
    names[name] = static_cast<int>(i);
    s.landmark_names.push_back(name);
    s.landmark_regions.push_back(region);
  }
  s.regions =
      j.contains("regions") ? ParseRegions(j["regions"], s, used, source) : DefaultOrder(used);
  const int count = s.size();
  std::vector<int> in_pair(count, 0);
  if (j.contains("innerLipPairs")) {
    if (!j["innerLipPairs"].is_array())
      throw InputError(source + ": innerLipPairs = " + j["innerLipPairs"].dump() +
                       ": expected an array of [upper, lower] pairs");
    for (size_t k = 0; k < j["innerLipPairs"].size(); ++k) {
      const std::string f = "innerLipPairs[" + std::to_string(k) + "]";
      auto p = ParsePair(j["innerLipPairs"][k], source, f, count);
      if (in_pair[p.first]++ || in_pair[p.second]++)
        throw InputError(source + ": " + f + " = " + j["innerLipPairs"][k].dump() +
                         ": a landmark appears in two inner-lip pairs");
      s.inner_lip_pairs.push_back(p);
    }
  }
  const bool nose = Contains(used, "nose");
  if (j.contains("openingReference")) {
    const json& r = j["openingReference"];
    if (nose)
      throw InputError(source + ": openingReference = " + r.dump() +
                       ": the scheme has a nose region, which orients the lips' opening; drop "
                       "openingReference or rename the region");
    if (!r.is_array() || r.empty())
      throw InputError(source + ": openingReference = " + r.dump() +
                       ": expected a non-empty array of landmark names");
    for (size_t k = 0; k < r.size(); ++k) {
      const std::string f = "openingReference[" + std::to_string(k) + "]";
      const auto it = r[k].is_string() ? names.find(r[k].get<std::string>()) : names.end();
      if (it == names.end())
        throw InputError(source + ": " + f + " = " + r[k].dump() +
                         ": not the name of a landmark of the scheme");
      const int i = it->second;
      if (std::find(s.opening_reference.begin(), s.opening_reference.end(), i) !=
          s.opening_reference.end())
        throw InputError(source + ": " + f + " = " + r[k].dump() + ": listed twice");
      if (in_pair[i])
        throw InputError(source + ": " + f + " = " + r[k].dump() +
                         ": an inner-lip landmark cannot orient the lips' opening");
      s.opening_reference.push_back(i);
    }
  } else if (nose) {
    s.opening_reference = s.Indices("nose");
  } else if (!s.inner_lip_pairs.empty()) {
    throw InputError(source +
                     ": openingReference = missing: the scheme has inner-lip pairs but "
                     "no nose region to orient the lips' opening; add \"openingReference\": "
                     "[landmark names above the mouth]");
  }
  std::vector<int> used_in_mirror(count, 0);
  if (j.contains("mirrorPairs")) {
    if (!j["mirrorPairs"].is_array()) throw InputError(source + ": mirrorPairs: not an array");
    for (size_t k = 0; k < j["mirrorPairs"].size(); ++k) {
      const std::string f = "mirrorPairs[" + std::to_string(k) + "]";
      auto p = ParsePair(j["mirrorPairs"][k], source, f, count);
      if (s.landmark_regions[p.first] != s.landmark_regions[p.second])
        throw InputError(source + ": " + f + ": landmarks in different regions (" +
                         s.landmark_regions[p.first] + ", " + s.landmark_regions[p.second] + ")");
      if (used_in_mirror[p.first]++ || used_in_mirror[p.second]++)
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
      if (!Contains(s.regions, it.key()))
        throw InputError(source + ": " + f + ": not a region of the scheme (" + Join(s.regions) +
                         ")");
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
  CheckInputFile(path);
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
