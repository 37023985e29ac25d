// The landmark scheme: which landmark index belongs to which region, the
// inner-lip (upper, lower) pairs lip closure is measured on, and the (right,
// left) mirror pairs. Read from the committed JSON (assets landmark_scheme.json,
// as assets/generator/landmark_scheme.cpp writes it) and checked against an
// avatar's anchors.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "decoder/avatar.h"

namespace ae {

// The five regions of the paper's protocol (plus jaw), in scheme order.
// "all" is not a region: it is every landmark.
const std::vector<std::string>& SchemeRegionNames();

struct LandmarkScheme {
  std::string name;  // e.g. "avatar-eval-100"
  int version = 1;
  std::vector<std::string> landmark_names;           // L entries
  std::vector<std::string> landmark_regions;         // L entries, each one of SchemeRegionNames()
  std::vector<std::pair<int, int>> inner_lip_pairs;  // (upper, lower) landmark indices
  std::vector<std::pair<int, int>> mirror_pairs;     // (right, left); midline points absent

  int size() const { return static_cast<int>(landmark_names.size()); }
  // Landmark indices of `region`, ascending; empty for an unknown region.
  std::vector<int> Indices(const std::string& region) const;
  // For every landmark its mirror partner (itself on the midline).
  std::vector<int> MirrorMap() const;
};

// Parses and checks a scheme JSON: L = 100 landmarks with indices 0..L-1 in
// order, region counts jaw 17, eyebrows 18, eyes 20, nose 13, mouth 32, 7
// inner-lip pairs inside the mouth, mirror pairs within one region with every
// index used at most once. Throws ae::Error (kIo unreadable, kInput otherwise)
// naming the file and the field.
LandmarkScheme LoadLandmarkScheme(const std::string& path);
// Same from text; `source` names it in error messages.
LandmarkScheme ParseLandmarkScheme(const std::string& json_text, const std::string& source);

// The scheme file next to an avatar: its glTF extras.avatar_eval.landmarkScheme
// (relative to the glTF folder) when present, else "landmark_scheme.json" in
// the glTF's parent folder (the built-in layout). Does not check existence.
std::string SchemePathForAvatar(const std::string& gltf_path);

// Throws ae::Error(kInput) unless the avatar has exactly one anchor per scheme
// landmark with the same name and region, in scheme order, and every anchor's
// triangle exists. The message names the avatar, the landmark index and both
// values.
void CheckAvatarAgainstScheme(const Avatar& avatar, const LandmarkScheme& scheme);

}  // namespace ae
