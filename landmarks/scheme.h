// The landmark scheme: which landmark index belongs to which region, the
// inner-lip (upper, lower) pairs lip closure is measured on, the (right, left)
// mirror pairs and optional per-region weights. Read from a scheme JSON (the
// shipped ones are assets/schemes/NAME.json, installed as
// AssetDir()/schemes/NAME.json; landmarks/README.md documents the format) and
// checked against an avatar's anchors (landmarks/anchors.h finds both).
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
  // Optional weight per region name ("regionWeights"), each finite and > 0.
  // Recorded with results; no metric reads them (every region is reported
  // on its own, "all" is the unweighted pool).
  std::vector<std::pair<std::string, double>> region_weights;

  int size() const { return static_cast<int>(landmark_names.size()); }
  // Landmark indices of `region`, ascending; empty for an unknown region.
  std::vector<int> Indices(const std::string& region) const;
  // For every landmark its mirror partner (itself on the midline).
  std::vector<int> MirrorMap() const;
};

// Parses and checks a scheme JSON: a string "name", L >= 1 landmarks (with
// an optional "index" that must equal the position), each region one of
// SchemeRegionNames() and every one of them used (the metrics report each;
// any other region name is refused: only these five are supported), names
// unique; "innerLipPairs" optional (absent or empty: the scheme measures no
// lip closure), each (upper, lower) inside the mouth; mirror pairs within one
// region with every index used at most once; "regionWeights" optional, an
// object of region -> finite number > 0. Throws ae::Error (kIo unreadable,
// kInput otherwise) naming the file, the field and the value.
LandmarkScheme LoadLandmarkScheme(const std::string& path);
// Same from text; `source` names it in error messages.
LandmarkScheme ParseLandmarkScheme(const std::string& json_text, const std::string& source);

// Throws ae::Error(kInput) unless the avatar has exactly one anchor per scheme
// landmark with the same name and region, in scheme order, and every anchor's
// triangle exists. The message names the avatar (`anchors_source`, e.g. its
// sidecar file, when not empty), the landmark index and both values.
void CheckAvatarAgainstScheme(const Avatar& avatar, const LandmarkScheme& scheme,
                              const std::string& anchors_source = "");

}  // namespace ae
