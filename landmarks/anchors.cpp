#include "landmarks/anchors.h"

#include "decoder/neural/neural_model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "assets/builtin.h"
#include "decoder/error.h"
#include "decoder/input_limits.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kShippedDefault = "avatar-eval-100";

std::string ReadText(const std::string& path, const std::string& what) {
  CheckInputFile(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open the " + what);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool IsSchemePath(const std::string& s) {
  return s.find('/') != std::string::npos ||
         (s.size() >= 5 && s.compare(s.size() - 5, 5, ".json") == 0);
}

std::string SchemeDir(const std::string& scheme_dir) {
  return scheme_dir.empty() ? AssetDir() + "/schemes" : scheme_dir;
}

// The scheme a reference names: a shipped name, or a path relative to `base`.
std::string SchemePathOf(const std::string& ref, const fs::path& base,
                         const std::string& scheme_dir) {
  if (!IsSchemePath(ref)) return ShippedSchemePath(ref, scheme_dir);
  const fs::path p(ref);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

// The first triangle (merged order) using vertex v, and v's corner in it.
std::vector<uint32_t> FirstTriangleOfVertex(const Avatar& avatar) {
  std::vector<uint32_t> first(avatar.positions.size(), UINT32_MAX);
  for (size_t t = avatar.indices.size() / 3; t-- > 0;)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = avatar.indices[3 * t + k];
      if (v < first.size()) first[v] = static_cast<uint32_t>(t);
    }
  return first;
}

LandmarkAnchor ParseAnchor(const json& e, const std::string& f, const Avatar& avatar,
                           const std::vector<uint32_t>& first_triangle) {
  LandmarkAnchor a;
  const bool has_vertex = e.contains("vertex"), has_triangle = e.contains("triangle");
  if (has_vertex == has_triangle)
    throw InputError(f + ": needs either \"vertex\" or \"triangle\" + \"barycentric\"");
  if (has_vertex) {
    const json& v = e["vertex"];
    if (!v.is_number_integer() || v.get<long>() < 0 || v.get<long>() >= avatar.vertex_count())
      throw InputError(f + ".vertex = " + v.dump() + ": must be an integer in [0, " +
                       std::to_string(avatar.vertex_count()) + ")");
    const uint32_t vi = v.get<uint32_t>();
    if (first_triangle[vi] == UINT32_MAX)
      throw InputError(f + ".vertex = " + v.dump() + ": no triangle uses this vertex");
    a.triangle = first_triangle[vi];
    for (int k = 0; k < 3; ++k) a.barycentric[k] = avatar.indices[3 * a.triangle + k] == vi;
    return a;
  }
  const json& t = e["triangle"];
  if (!t.is_number_integer() || t.get<long>() < 0 || t.get<long>() >= avatar.triangle_count())
    throw InputError(f + ".triangle = " + t.dump() + ": must be an integer in [0, " +
                     std::to_string(avatar.triangle_count()) + ")");
  a.triangle = t.get<uint32_t>();
  const json b = e.value("barycentric", json());
  if (!b.is_array() || b.size() != 3 || !b[0].is_number() || !b[1].is_number() || !b[2].is_number())
    throw InputError(f + ".barycentric = " + b.dump() + ": expected [a, b, c]");
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    const double w = b[k].get<double>();
    if (!std::isfinite(w) || w < 0)
      throw InputError(f + ".barycentric = " + b.dump() + ": weights must be finite and >= 0");
    a.barycentric[k] = static_cast<float>(w);
    sum += w;
  }
  if (std::abs(sum - 1.0) > 1e-4)
    throw InputError(f + ".barycentric = " + b.dump() + ": weights must sum to 1");
  return a;
}

// The scheme named by extras.avatar_eval.landmarkScheme of a .gltf, when that
// file exists; else the shipped default.
std::string ExtrasSchemePath(const std::string& gltf_path, const std::string& scheme_dir) {
  const fs::path p(gltf_path);
  if (p.extension() == ".gltf") {
    CheckInputFile(gltf_path);
    std::ifstream f(gltf_path, std::ios::binary);
    try {
      const json j = json::parse(f);
      const auto it = j.find("extras");
      if (it != j.end() && it->is_object() && it->contains("avatar_eval") &&
          (*it)["avatar_eval"].contains("landmarkScheme") &&
          (*it)["avatar_eval"]["landmarkScheme"].is_string()) {
        const fs::path s =
            (p.parent_path() / (*it)["avatar_eval"]["landmarkScheme"].get<std::string>())
                .lexically_normal();
        if (fs::is_regular_file(s)) return s.string();
      }
    } catch (const json::exception&) {
      // The glTF loader reports malformed files; here it only names no scheme.
    }
  }
  return ShippedSchemePath(kShippedDefault, scheme_dir);
}

// The scheme `--scheme` asks for: its name (a path is read for its name).
std::string WantedSchemeName(const AnchorOptions& o) {
  if (o.scheme.empty() || !IsSchemePath(o.scheme)) return o.scheme;
  return LoadLandmarkScheme(o.scheme).name;
}

AvatarLandmarks FromFile(const std::string& path, const Avatar& avatar,
                         const std::string& scheme_dir, const std::string& origin) {
  AvatarLandmarks r =
      ParseAnchorsFile(ReadText(path, "landmark anchors"), path, avatar, scheme_dir);
  r.origin = origin;
  return r;
}

AvatarLandmarks FromExtras(const std::string& avatar_path, const Avatar& avatar,
                           const std::string& scheme_dir) {
  AvatarLandmarks r;
  r.scheme_path = ExtrasSchemePath(avatar_path, scheme_dir);
  r.scheme = LoadLandmarkScheme(r.scheme_path);
  CheckAvatarAgainstScheme(avatar, r.scheme, avatar_path + ": extras.avatar_eval");
  r.anchors = avatar.landmarks;
  r.origin = "extras";
  return r;
}

}  // namespace

std::string ShippedSchemePath(const std::string& name, const std::string& scheme_dir) {
  const std::string dir = SchemeDir(scheme_dir);
  const fs::path p = fs::path(dir) / (name + ".json");
  if (fs::is_regular_file(p)) return p.string();
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw IoError(p.string() + ": no shipped landmark scheme '" + name + "' (shipped: " +
                (list.empty() ? std::string("none; build the avatars target") : list) +
                "; or give a scheme file path)");
}

std::string SchemePath(const std::string& name_or_path, const std::string& scheme_dir) {
  return IsSchemePath(name_or_path) ? name_or_path : ShippedSchemePath(name_or_path, scheme_dir);
}

AvatarLandmarks ParseAnchorsFile(const std::string& json_text, const std::string& source,
                                 const Avatar& avatar, const std::string& scheme_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw InputError(source + ": JSON parse error: " + what);
  }
  if (!j.is_object()) throw InputError(source + ": top level: expected an object");
  if (j.value("schema", json()) != json("avatar-eval/anchors"))
    throw InputError(source + ": schema = " + j.value("schema", json()).dump() +
                     ": expected \"avatar-eval/anchors\"");
  if (j.value("version", json()) != json(1))
    throw InputError(source + ": version = " + j.value("version", json()).dump() + ": must be 1");
  const json ref = j.value("scheme", json());
  if (!ref.is_string() || ref.get<std::string>().empty())
    throw InputError(source + ": scheme = " + ref.dump() +
                     ": expected a shipped scheme name or a path relative to this file");
  AvatarLandmarks r;
  r.anchors_path = source;
  r.scheme_path = SchemePathOf(ref.get<std::string>(), fs::path(source).parent_path(), scheme_dir);
  r.scheme = LoadLandmarkScheme(r.scheme_path);
  if (!j.contains("landmarks") || !j["landmarks"].is_array())
    throw InputError(source + ": landmarks: missing or not an array");
  const json& lms = j["landmarks"];
  if (static_cast<int>(lms.size()) != r.scheme.size())
    throw InputError(source + ": landmarks: " + std::to_string(lms.size()) + " anchors, scheme " +
                     r.scheme.name + " has " + std::to_string(r.scheme.size()));
  const std::vector<uint32_t> first_triangle = FirstTriangleOfVertex(avatar);
  for (size_t i = 0; i < lms.size(); ++i) {
    const std::string f = source + ": landmarks[" + std::to_string(i) + "]";
    const json& e = lms[i];
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string())
      throw InputError(f + ": needs a string field name");
    const std::string name = e["name"].get<std::string>();
    if (name != r.scheme.landmark_names[i])
      throw InputError(f + ".name = '" + name + "': scheme " + r.scheme.name + " expects '" +
                       r.scheme.landmark_names[i] + "'");
    LandmarkAnchor a = ParseAnchor(e, f, avatar, first_triangle);
    a.name = name;
    a.region = r.scheme.landmark_regions[i];
    r.anchors.push_back(a);
  }
  return r;
}

AvatarLandmarks ResolveAvatarLandmarks(const std::string& given_path, const Avatar& avatar,
                                       const AnchorOptions& o) {
  // A neural avatar's anchors are its template's (same topology).
  const std::string& avatar_path = avatar.neural ? avatar.neural->template_path : given_path;
  const std::string wanted = WantedSchemeName(o);
  const auto check = [&](AvatarLandmarks r) {
    if (!wanted.empty() && r.scheme.name != wanted)
      throw InputError((r.anchors_path.empty() ? avatar_path : r.anchors_path) +
                       ": anchors of scheme " + r.scheme.name + ", but --scheme asks for " +
                       wanted);
    return r;
  };
  if (!o.anchors.empty()) {
    if (!fs::is_regular_file(o.anchors))
      throw IoError(o.anchors + ": --anchors: no such file (the landmark anchors sidecar)");
    return check(FromFile(o.anchors, avatar, o.scheme_dir, "anchors"));
  }
  const fs::path p(avatar_path);
  const fs::path dir = p.parent_path();
  const std::string stem = p.stem().string();
  if (!wanted.empty()) {
    const fs::path named = dir / (stem + "." + wanted + ".anchors.json");
    if (fs::is_regular_file(named))
      return check(FromFile(named.string(), avatar, o.scheme_dir, "sidecar"));
  }
  const fs::path plain = dir / (stem + ".anchors.json");
  if (fs::is_regular_file(plain)) {
    AvatarLandmarks r = FromFile(plain.string(), avatar, o.scheme_dir, "sidecar");
    if (wanted.empty() || r.scheme.name == wanted) return r;
  }
  if (!avatar.landmarks.empty()) {
    AvatarLandmarks r = FromExtras(avatar_path, avatar, o.scheme_dir);
    if (wanted.empty() || r.scheme.name == wanted) return r;
  }
  if (wanted.empty()) {
    std::vector<fs::path> found;
    std::error_code ec;
    const std::string prefix = stem + ".";
    for (const auto& e : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec)) {
      const std::string n = e.path().filename().string();
      if (n.size() > prefix.size() + 13 && n.compare(0, prefix.size(), prefix) == 0 &&
          n.compare(n.size() - 13, 13, ".anchors.json") == 0)
        found.push_back(e.path());
    }
    std::sort(found.begin(), found.end());
    if (found.size() == 1) return FromFile(found[0].string(), avatar, o.scheme_dir, "sidecar");
    if (found.size() > 1) {
      std::string list;
      for (const fs::path& f : found) list += (list.empty() ? "" : ", ") + f.filename().string();
      throw UsageError(avatar_path + ": several landmark anchor sets (" + list +
                       "): pass --scheme NAME or --anchors FILE");
    }
  }
  const std::string which = wanted.empty() ? "" : " for scheme " + wanted;
  throw IoError(avatar_path + ": no landmark anchors" + which + ": pass --anchors FILE or put " +
                stem + (wanted.empty() ? "" : "." + wanted) +
                ".anchors.json beside it (see README \"Any avatar\")");
}

AvatarLandmarks ApplyAvatarLandmarks(const std::string& avatar_path, const AnchorOptions& options,
                                     Avatar* avatar) {
  AvatarLandmarks r = ResolveAvatarLandmarks(avatar_path, *avatar, options);
  avatar->landmarks = r.anchors;
  return r;
}

}  // namespace ae
