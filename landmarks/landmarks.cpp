#include "landmarks/landmarks.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/npy.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) throw IoError(path + ": cannot write");
}

}  // namespace

void Landmarks::Resize(int t, int l) {
  frames = t;
  points = l;
  xy.assign(static_cast<size_t>(t) * l * 2, std::numeric_limits<float>::quiet_NaN());
  visibility.assign(static_cast<size_t>(t) * l, 0);
  found.assign(t, 0);
}

void Landmarks::SetMissing(int t) {
  std::fill_n(frame_xy(t), points * 2, std::numeric_limits<float>::quiet_NaN());
  std::fill_n(frame_visibility(t), points, 0);
  found[t] = 0;
}

void WriteLandmarks(const std::string& prefix, const Landmarks& lm, const LandmarksInfo& info) {
  const size_t t = lm.frames, l = lm.points;
  if (lm.xy.size() != t * l * 2 || lm.visibility.size() != t * l || lm.found.size() != t)
    throw InternalError(prefix + ": Landmarks arrays do not match frames " + std::to_string(t) +
                        " x points " + std::to_string(l));
  const fs::path parent = fs::path(prefix).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw IoError(parent.string() + ": cannot create folder: " + ec.message());
  }
  long n_found = 0;
  for (uint8_t f : lm.found) n_found += f ? 1 : 0;
  json j;
  j["schema"] = "avatar-eval/landmarks";
  j["version"] = 1;
  j["scheme"] = info.scheme;
  j["scheme_version"] = info.scheme_version;
  j["image_width"] = lm.image_width;
  j["image_height"] = lm.image_height;
  j["frames"] = lm.frames;
  j["points"] = lm.points;
  j["frames_found"] = n_found;
  j["detector"] = info.detector;
  j["model_hash"] = info.model_hash;
  j["source"] = info.source;
  j["units"] = "pixels, origin top-left image corner, y down, pixel centre at +0.5";
  j["files"] = {{"points", fs::path(prefix + ".npy").filename().string()},
                {"visibility", fs::path(prefix + "_visibility.npy").filename().string()},
                {"found", fs::path(prefix + "_found.npy").filename().string()}};

  const std::string tag = ".partial";
  const std::vector<std::string> finals = {prefix + ".npy", prefix + "_visibility.npy",
                                           prefix + "_found.npy", prefix + ".json"};
  std::vector<std::string> temps;
  for (const auto& f : finals) temps.push_back(f + tag);
  size_t renamed = 0;
  try {
    WriteNpy(temps[0], {t, l, 2}, lm.xy.data());
    WriteNpyU8(temps[1], {t, l}, lm.visibility.data());
    WriteNpyU8(temps[2], {t}, lm.found.data());
    WriteText(temps[3], j.dump(2) + "\n");
    for (; renamed < finals.size(); ++renamed) {
      std::error_code ec;
      fs::rename(temps[renamed], finals[renamed], ec);
      if (ec) throw IoError(finals[renamed] + ": cannot rename into place: " + ec.message());
    }
  } catch (...) {
    // A set is all or nothing: drop the temporaries and what this call moved.
    std::error_code ec;
    for (const auto& f : temps) fs::remove(f, ec);
    for (size_t k = 0; k < renamed; ++k) fs::remove(finals[k], ec);
    throw;
  }
}

Landmarks ReadLandmarks(const std::string& prefix, LandmarksInfo* info) {
  const std::string side = prefix + ".json";
  CheckInputFile(side);
  std::ifstream f(side, std::ios::binary);
  if (!f) throw IoError(side + ": cannot open the landmark sidecar");
  json j;
  try {
    j = json::parse(f);
  } catch (const json::exception&) {
    throw InputError(side + ": not valid JSON");
  }
  if (!j.is_object()) throw InputError(side + ": not a JSON object");
  // Typed fields; not j.value(key, default), which throws json::type_error
  // (not an ae::Error) when the file's value has another type.
  auto text = [&](const char* key, const std::string& fallback) {
    if (!j.contains(key)) return fallback;
    if (!j[key].is_string())
      throw InputError(side + ": " + key + " = " + j[key].dump() + ": expected a string");
    return j[key].get<std::string>();
  };
  auto integer = [&](const char* key, long long fallback, long long lo, long long hi) {
    if (!j.contains(key)) return fallback;
    if (!j[key].is_number_integer() || j[key].get<long long>() < lo || j[key].get<long long>() > hi)
      throw InputError(side + ": " + key + " = " + j[key].dump() + ": expected an integer in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return j[key].get<long long>();
  };
  const std::string schema = text("schema", "(missing)");
  if (schema != "avatar-eval/landmarks")
    throw InputError(side + ": schema = " + schema + ": expected avatar-eval/landmarks");
  Landmarks lm;
  lm.image_width = static_cast<int>(integer("image_width", 960, 1, 1 << 20));
  lm.image_height = static_cast<int>(integer("image_height", 640, 1, 1 << 20));
  const int t = static_cast<int>(integer("frames", -1, 0, 1 << 30));
  const int l = static_cast<int>(integer("points", -1, 1, 1 << 20));
  if (t < 0 || l <= 0) throw InputError(side + ": frames/points: missing or negative");

  const NpyArray pts = ReadNpy(prefix + ".npy");
  if (pts.shape != std::vector<size_t>{static_cast<size_t>(t), static_cast<size_t>(l), 2})
    throw InputError(prefix + ".npy: shape does not match the sidecar's (" + std::to_string(t) +
                     ", " + std::to_string(l) + ", 2)");
  lm.Resize(t, l);
  lm.xy = pts.data;

  // ReadNpy converts float arrays only; the '|u1' masks (format 1.0, as
  // WriteNpyU8 writes them) are parsed here.
  auto read_u8 = [](const std::string& path, size_t expected) {
    CheckInputFile(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0 || bytes[6] != 1)
      throw InputError(path + ": not a format 1.0 .npy file");
    const size_t hlen = static_cast<unsigned char>(bytes[8]) |
                        (static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    const std::string header = bytes.substr(10, hlen);
    if (header.find("'|u1'") == std::string::npos)
      throw InputError(path + ": descr: expected '|u1'");
    if (bytes.size() != 10 + hlen + expected)
      throw InputError(path + ": " + std::to_string(bytes.size() - 10 - hlen) +
                       " data bytes, expected " + std::to_string(expected));
    return std::vector<uint8_t>(bytes.begin() + 10 + hlen, bytes.end());
  };
  lm.visibility = read_u8(prefix + "_visibility.npy", static_cast<size_t>(t) * l);
  if (fs::exists(prefix + "_found.npy")) {
    lm.found = read_u8(prefix + "_found.npy", t);
  } else {
    for (int k = 0; k < t; ++k) lm.found[k] = std::isnan(lm.x(k, 0)) ? 0 : 1;
  }
  if (info) {
    info->scheme = text("scheme", "");
    info->scheme_version = static_cast<int>(integer("scheme_version", 1, 0, 1 << 20));
    info->detector = text("detector", "");
    info->model_hash = text("model_hash", "");
    info->source = text("source", "");
  }
  return lm;
}

}  // namespace ae
