#include "pipeline/jobs/anchor_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "assets/builtin.h"
#include "decoder/atomic_file.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/anchors.h"
#include "landmarks/oracle.h"
#include "landmarks/overlay.h"
#include "render/image_io.h"
#include "render/renderer.h"

namespace ae {

namespace fs = std::filesystem;

namespace {

// Throws ae::Error(kIo) unless the folder `path` would be written in exists.
void CheckFolder(const std::string& flag, const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw IoError(flag + " " + path + ": folder " + parent.string() + " does not exist");
}

// Per-anchor world points of `anchors` on positions.
std::vector<glm::vec3> Points(const Avatar& a, const std::vector<LandmarkAnchor>& anchors,
                              const std::vector<glm::vec3>& positions) {
  std::vector<glm::vec3> out;
  for (const LandmarkAnchor& l : anchors) {
    glm::vec3 p(0.0f);
    for (int k = 0; k < 3; ++k) p += l.barycentric[k] * positions[a.indices[3 * l.triangle + k]];
    out.push_back(p);
  }
  return out;
}

}  // namespace

std::string AnchorJobOptions::Validate() const {
  if (out.empty()) return "--out: required";
  if (threads < 0) return "--threads = " + std::to_string(threads) + ": must be >= 0";
  return fit.Validate();
}

AnchorJobResult RunAnchorJob(const AnchorJobOptions& o) {
  if (std::string problem = o.Validate(); !problem.empty()) throw UsageError(problem);
  const auto t0 = std::chrono::steady_clock::now();
  CheckFolder("--out", o.out);
  if (!o.overlay.empty()) CheckFolder("--overlay", o.overlay);

  const std::string source_path = ResolveAvatar(o.source);
  LoadOptions slo;
  slo.load_images = false;
  slo.load_texture_basis = false;
  Avatar source = LoadAvatar(source_path, slo);
  AnchorOptions ao;
  ao.scheme = o.scheme;
  const AvatarLandmarks sl = ApplyAvatarLandmarks(source_path, ao, &source);

  const std::string target_path = ResolveAvatar(o.avatar);
  LoadOptions tlo;
  tlo.load_images = !o.overlay.empty();
  tlo.load_texture_basis = false;
  tlo.avatar_descriptor = o.avatar_descriptor;
  Avatar target = LoadAvatar(target_path, tlo);
  if (target.triangle_count() == 0)
    throw InputError(target_path + ": the merged mesh has no triangles: nothing to anchor on");

  // Both heads at their neutral coefficients, in world units.
  const Frame sf = Decoder(source).Decode(source.NeutralCoefficients());
  const Decoder target_decoder(target);
  const Frame tf = target_decoder.Decode(target.NeutralCoefficients());
  FitMesh sm{&sf.positions, &source.indices, source_path};
  FitMesh tm{&tf.positions, &target.indices, target_path};
  AnchorJobResult r;
  r.fit = FitAnchors(sm, sl.anchors, sl.scheme.inner_lip_pairs, tm, o.fit);
  r.scheme = sl.scheme.name;
  r.source_metres_per_unit = 1.0 / r.fit.scale;

  // The sidecar names the scheme by name when it is a shipped one (same
  // landmarks, regions and pairs: the built-ins' extras point at a copy), so
  // the file does not depend on where the build tree is; else by a path
  // relative to the sidecar's folder.
  std::string scheme_ref = sl.scheme.name;
  bool shipped = false;
  try {
    const LandmarkScheme ship = LoadLandmarkScheme(ShippedSchemePath(sl.scheme.name));
    shipped = ship.landmark_names == sl.scheme.landmark_names &&
              ship.landmark_regions == sl.scheme.landmark_regions &&
              ship.regions == sl.scheme.regions &&
              ship.opening_reference == sl.scheme.opening_reference &&
              ship.inner_lip_pairs == sl.scheme.inner_lip_pairs &&
              ship.mirror_pairs == sl.scheme.mirror_pairs;
  } catch (const Error&) {
    shipped = false;
  }
  if (!shipped) {
    const fs::path base = fs::absolute(fs::path(o.out)).parent_path();
    scheme_ref = fs::relative(fs::absolute(sl.scheme_path), base).generic_string();
  }
  nlohmann::ordered_json j;
  j["schema"] = "avatar-eval/anchors";
  j["version"] = 1;
  j["scheme"] = scheme_ref;
  j["landmarks"] = nlohmann::ordered_json::array();
  for (const LandmarkAnchor& a : r.fit.anchors)
    j["landmarks"].push_back(
        {{"name", a.name},
         {"triangle", a.triangle},
         {"barycentric", {a.barycentric.x, a.barycentric.y, a.barycentric.z}}});
  const std::string text = j.dump(1) + "\n";
  // What we write must read back as a valid sidecar for this avatar.
  ParseAnchorsFile(text, o.out, target, fs::path(ShippedSchemePath(sl.scheme.name)).parent_path());
  target.landmarks = r.fit.anchors;

  // Inner-lip gaps at neutral and at jawOpen = 1.
  const std::vector<glm::vec3> rest = Points(target, target.landmarks, tf.positions);
  std::vector<glm::vec3> open;
  const int jaw = target.coefficient_kind == CoefficientKind::kWeights
                      ? target.coefficient_index("jawOpen")
                      : -1;
  if (jaw >= 0) {
    std::vector<float> w = target.NeutralCoefficients();
    w[jaw] = 1.0f;
    open = Points(target, target.landmarks, target_decoder.Decode(w).positions);
  }
  for (const auto& [u, l] : sl.scheme.inner_lip_pairs) {
    r.lip_names.push_back(sl.scheme.landmark_names[u] + "/" + sl.scheme.landmark_names[l]);
    r.lip_rest.push_back(glm::length(rest[u] - rest[l]));
    r.lip_open.push_back(open.empty() ? std::numeric_limits<double>::quiet_NaN()
                                      : glm::length(open[u] - open[l]));
  }
  r.warnings = LipPairWarnings(r);

  if (!o.overlay.empty()) {
    // The overlay is for looking at: a camera whose far plane would clip
    // the head (a file scaled under its camera node, where glTF leaves zfar
    // unscaled) gets it pushed out to twice the farthest vertex.
    if (target.camera && target.camera->zfar > 0) {
      const glm::vec3 eye(target.camera->camera_to_world[3]);
      float far = 0;
      for (const glm::vec3& p : tf.positions) far = std::max(far, glm::length(p - eye));
      if (target.camera->zfar < far) target.camera->zfar = 2 * far;
    }
    RenderOptions ro;
    ro.threads = o.threads;
    ro.aovs = false;
    Renderer renderer(target, ro);
    Image image;
    renderer.Render(tf, &image);
    std::vector<float> xy(2 * target.landmarks.size());
    std::vector<uint8_t> vis(target.landmarks.size());
    ProjectOracle(target, tf, renderer, xy.data(), vis.data());
    DrawLandmarks(sl.scheme, xy.data(), vis.data(), 3.0f, &image);
    WritePng(o.overlay, image);
  }
  WriteFileAtomic(o.out, text);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<std::string> LipPairWarnings(const AnchorJobResult& r) {
  std::vector<double> opens;
  for (double v : r.lip_open)
    if (!std::isnan(v)) opens.push_back(v);
  std::vector<std::string> out;
  if (opens.size() < 2) return out;
  std::nth_element(opens.begin(), opens.begin() + opens.size() / 2, opens.end());
  const double median = opens[opens.size() / 2];
  const double mm = 1000.0 * r.source_metres_per_unit;
  for (size_t k = 0; k < r.lip_names.size(); ++k) {
    if (std::isnan(r.lip_open[k]) || !(r.lip_open[k] < 0.1 * median)) continue;
    char line[320];
    std::snprintf(line, sizeof(line),
                  "inner lip %s: the anchors open only %.3f mm at jawOpen = 1 (the pairs' "
                  "median: %.3f mm), so they sit on one point or one lip and this pair cannot "
                  "show closure; check the overlay, or place them by hand in the sidecar",
                  r.lip_names[k].c_str(), r.lip_open[k] * mm, median * mm);
    out.push_back(line);
  }
  return out;
}

std::string AnchorSummaryText(const AnchorJobResult& r) {
  const double mm = 1000.0 * r.source_metres_per_unit;
  char line[256];
  std::string s;
  auto add = [&](const char* what, double mean, double max) {
    std::snprintf(line, sizeof(line), "%-18s mean %.6g max %.6g (avatar units) = %.3f / %.3f mm\n",
                  what, mean, max, mean * mm, max * mm);
    s += line;
  };
  std::snprintf(line, sizeof(line),
                "similarity         scale %.6g (avatar units per source metre), start %d\n",
                r.fit.scale, r.fit.start);
  s += line;
  add("rigid residual", r.fit.rigid_mean, r.fit.rigid_max);
  add("fit residual", r.fit.residual_mean, r.fit.residual_max);
  add("anchor transfer", r.fit.transfer_mean, r.fit.transfer_max);
  for (size_t k = 0; k < r.lip_names.size(); ++k) {
    char open[32] = "n/a (no jawOpen)";
    if (!std::isnan(r.lip_open[k]))
      std::snprintf(open, sizeof(open), "%.3f mm", r.lip_open[k] * mm);
    std::snprintf(line, sizeof(line), "inner lip %-40s rest %.3f mm, jawOpen=1 %s\n",
                  r.lip_names[k].c_str(), r.lip_rest[k] * mm, open);
    s += line;
  }
  s += "(mm at the source head's scale: avatar units / scale x 1000)\n";
  return s;
}

}  // namespace ae
