// Shared by the scheme-regions tests: a scheme splitting avatar-eval-100
// into brow_l, brow_r, eye_l, eye_r, nose, lips_outer, lips_inner, jaw with
// an anchors sidecar for amara, and small synthetic results of any region
// list.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/gltf_loader.h"
#include "landmarks/anchors.h"
#include "metrics/results_io.h"
#include "tests/test_dirs.h"

namespace ae::test {

namespace fs = std::filesystem;
using nlohmann::json;

inline const std::string kAmara = std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf";
inline const std::vector<std::string> kSplit = {"brow_l", "brow_r",     "eye_l",      "eye_r",
                                                "nose",   "lips_outer", "lips_inner", "jaw"};

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// The custom region of an avatar-eval-100 landmark, by its name.
inline std::string SplitRegion(const std::string& name, const std::string& region) {
  const auto has = [&](const char* s) { return name.find(s) != std::string::npos; };
  if (region == "eyebrows") return has("_left_") ? "brow_l" : "brow_r";
  if (region == "eyes") return has("_left_") ? "eye_l" : "eye_r";
  if (region == "mouth") return has("_inner_") ? "lips_inner" : "lips_outer";
  return region;
}

// DIR/split.json: avatar-eval-100 with the regions split (mirror pairs that
// now cross regions dropped), its report order given by "regions"; without
// `lips`, no inner-lip pairs. Then DIR/split.anchors.json: amara's own
// anchors under it.
inline void WriteSplitScheme(const std::string& dir, bool lips = true) {
  json s = json::parse(ReadWholeFile(std::string(AE_ASSET_DIR) + "/schemes/avatar-eval-100.json"));
  s["name"] = lips ? "avatar-eval-100-split" : "avatar-eval-100-split-nolips";
  s.erase("description");
  s["regions"] = kSplit;
  for (json& l : s["landmarks"])
    l["region"] = SplitRegion(l["name"].get<std::string>(), l["region"].get<std::string>());
  json mirror = json::array();
  for (const json& p : s["mirrorPairs"])
    if (s["landmarks"][p[0].get<int>()]["region"] == s["landmarks"][p[1].get<int>()]["region"])
      mirror.push_back(p);
  s["mirrorPairs"] = mirror;
  if (!lips) s.erase("innerLipPairs");
  WriteText(dir + "/split.json", s.dump(1));

  LoadOptions lo;
  lo.load_images = false;
  lo.load_texture_basis = false;
  const Avatar amara = LoadAvatar(kAmara, lo);
  const AvatarLandmarks own = ResolveAvatarLandmarks(kAmara, amara, AnchorOptions{});
  json a = {{"schema", "avatar-eval/anchors"}, {"version", 1}, {"scheme", "split.json"}};
  for (const LandmarkAnchor& l : own.anchors)
    a["landmarks"].push_back(
        {{"name", l.name},
         {"triangle", l.triangle},
         {"barycentric", {l.barycentric[0], l.barycentric[1], l.barycentric[2]}}});
  WriteText(dir + "/split.anchors.json", a.dump(1));
}

inline json ReadJson(const std::string& path) { return json::parse(ReadWholeFile(path)); }

// ---- synthetic results (no renders) ----

inline Results Synthetic(const std::vector<std::string>& regions, const std::string& model,
                         long begin = 0, long end = 10) {
  Results r;
  r.model = model;
  r.settings.detector = r.settings.detector_id = "oracle";
  r.settings.scheme = "mine";
  r.settings.summary.bootstrap.resamples = 0;
  r.settings.summary.regions = regions;
  SequenceScore s;
  s.id = "seq";
  s.subject = "amara";
  s.task = "descriptive";
  s.begin = begin;
  s.end = end;
  s.dynamics = UpperFaceDynamics({0});
  for (long t = begin; t < end; ++t) {
    FrameRecord f;
    f.ResizeRegions(static_cast<int>(regions.size()));
    for (size_t k = 0; k < regions.size(); ++k) {
      f.count[k] = 2;
      f.sq_px2[k] = static_cast<double>(2 * (k + 1) * (t + 1));
      f.dist_px[k] = static_cast<double>(k + 1);
    }
    f.gt_found = f.pred_found = 1;
    s.frames.push_back(f);
  }
  r.sequences.push_back(s);
  r.sources.push_back(SequenceSource{});
  return r;
}

inline std::string WriteSynthetic(const Results& r, const std::string& dir) {
  fs::create_directories(dir);
  WriteResults(r, {"test", ""}, [&](const std::string& n) { return dir + "/" + n; });
  return dir + "/results.json";
}

inline std::vector<std::string> WithAll(std::vector<std::string> regions) {
  regions.push_back("all");
  return regions;
}

}  // namespace ae::test
