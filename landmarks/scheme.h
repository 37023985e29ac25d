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

// The regions of the paper's Table 1 (section 4) plus our jaw contour, in
// report order: eyebrows, eyes, nose, mouth, jaw. A scheme without a
// "regions" list reports those of these it has first, in this order. The
// same list as metrics/frame_record.h PaperRegionNames() (landmarks/ does not
// depend on metrics/; tests/pipeline checks that they agree).
const std::vector<std::string>& PaperRegionOrder();

// Limits on a scheme's regions: names [a-z][a-z0-9_]* of at most
// kMaxRegionNameLength characters, at most kMaxSchemeRegions regions. "all"
// is not a region name (it is the pool of every landmark), nor are the
// metric groups "lip_closure", "geometry" and "frames" (metric names are
// "<region>.<statistic>" beside theirs).
constexpr int kMaxSchemeRegions = 32;
constexpr int kMaxRegionNameLength = 32;

// "" when `name` may name a region, else why not (one clause, e.g. "'all' is
// the pool of every landmark, not a region").
std::string RegionNameProblem(const std::string& name);

struct LandmarkScheme {
  std::string name;  // e.g. "avatar-eval-100"
  int version = 1;
  std::vector<std::string> landmark_names;    // L entries
  std::vector<std::string> landmark_regions;  // L entries, each one of `regions`
  // Every region the landmarks use, once, in report order (metrics, tables,
  // results): the file's "regions" names when it lists them, else those of
  // PaperRegionOrder() present, in that order, then the others in order of
  // first appearance.
  std::vector<std::string> regions;
  std::vector<std::pair<int, int>> inner_lip_pairs;  // (upper, lower) landmark indices
  std::vector<std::pair<int, int>> mirror_pairs;     // (right, left); midline points absent
  // The landmarks that orient the lips' opening direction
  // (metrics/frame_record.h LipGap): the nose region's when the scheme has
  // one, else "openingReference" (landmark names, in the file's order); may
  // be empty only without inner-lip pairs.
  std::vector<int> opening_reference;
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
// an optional "index" that must equal the position), names unique, each
// region a name RegionNameProblem() accepts, at most kMaxSchemeRegions of
// them. "regions" is optional: an array naming every region the landmarks
// use exactly once (the report order), or, in the shipped schemes' older
// descriptive form, one {"name", "first", "last"} object per region with its
// lowest and highest landmark index (checked; the report order stays the
// default). "innerLipPairs" optional (absent or empty: the scheme measures
// no lip closure), each (upper, lower) two distinct landmarks, each landmark
// in one pair; with pairs, a scheme without a nose region needs
// "openingReference" (an array of landmark names outside the pairs), and one
// with a nose region must not give it. Mirror pairs within one region with
// every index used at most once; "regionWeights" optional, an object of
// region of the scheme -> finite number > 0. Throws ae::Error (kIo
// unreadable, kInput otherwise) naming the file, the field and the value.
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
