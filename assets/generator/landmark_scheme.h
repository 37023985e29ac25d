// The 100-landmark scheme of the built-in avatars (assets/landmark_scheme.json
// is this, serialised by LandmarkSchemeJson). Index ranges: jaw 0-16,
// eyebrows 17-34, eyes 35-54, nose 55-67, mouth 68-99 (outer 68-83, inner
// 84-99). "right"/"left" are the subject's own sides (right = -X = image left).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

namespace ae::assets {

struct SchemeLandmark {
  std::string name;
  std::string region;  // jaw, eyebrows, eyes, nose, mouth
};

const std::vector<SchemeLandmark>& LandmarkScheme();
// (upper, lower) inner-lip pairs: closure = every pair within tolerance.
std::vector<std::pair<int, int>> InnerLipPairs();
// (right, left) mirror pairs; midline landmarks are absent.
std::vector<std::pair<int, int>> MirrorPairs();
// The scheme as pretty-printed JSON (2-space indent, trailing newline).
std::string LandmarkSchemeJson();

// The 68 landmarks of the iBUG 300-W / dlib layout in its order, named as in
// assets/schemes/ibug-68.json (the committed scheme, name "ibug-68"): jaw
// 0-16, brows 17-26, nose bridge 27-30 and base 31-35, eyes 36-47, outer lip
// 48-59, inner lip 60-67.
const std::vector<SchemeLandmark>& IbugScheme();

// One anchor of an anchors sidecar (landmarks/anchors.h): a triangle of the
// merged triangle list the loader builds and its barycentric weights.
struct SidecarAnchor {
  std::string name;
  uint32_t triangle = 0;
  glm::dvec3 barycentric{1, 0, 0};
};
// {"schema": "avatar-eval/anchors", "version": 1, "scheme", "landmarks"} as
// pretty-printed JSON (2-space indent, trailing newline).
std::string AnchorsSidecarJson(const std::string& scheme,
                               const std::vector<SidecarAnchor>& anchors);

}  // namespace ae::assets
