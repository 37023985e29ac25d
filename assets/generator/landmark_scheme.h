// The 100-landmark scheme of the built-in avatars (assets/landmark_scheme.json
// is this, serialised by LandmarkSchemeJson). Index ranges: jaw 0-16,
// eyebrows 17-34, eyes 35-54, nose 55-67, mouth 68-99 (outer 68-83, inner
// 84-99). "right"/"left" are the subject's own sides (right = -X = image left).
#pragma once

#include <string>
#include <utility>
#include <vector>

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

}  // namespace ae::assets
