// What scoring measures on one frame: the per-frame record every statistic is
// computed from (metrics/summary.h) and that results store per frame
// (metrics/results_io.h).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ae {

// The regions of the paper's Table 1 (section 4) plus our jaw contour, in
// report order: eyebrows, eyes, nose, mouth, jaw. Results that record no
// region list (every results file of the shipped schemes, and files written
// before region lists existed) have these, then "all".
const std::vector<std::string>& PaperRegionNames();
// The pool of every landmark: the last region of every LandmarkRegions.
constexpr const char* kAllRegion = "all";
// PaperRegionNames(), then "all": the region list of results that record none.
const std::vector<std::string>& PaperRegionsWithAll();
// "" when `names` is a metric region list (at most 33 names, each non-empty
// and at most 32 characters, unique, "all" once and last), else what is wrong
// (one clause naming the value).
std::string RegionListProblem(const std::vector<std::string>& names);
// A region list for messages: "[eyebrows, eyes, nose, mouth, jaw, all]".
std::string RegionListText(const std::vector<std::string>& names);

// The metric regions of a landmark scheme: names in report order with "all"
// (every landmark) last, each with its landmark indices; the (upper, lower)
// inner-lip pairs lip closure is measured on, and the landmarks above the
// mouth (the nose, in our schemes) that orient the mouth's opening direction
// (LipGap). Built by the caller from the landmark scheme, so metrics/ does
// not depend on landmarks/.
struct LandmarkRegions {
  int points = 0;
  std::vector<std::string> names;         // R entries, names.back() == kAllRegion
  std::vector<std::vector<int>> indices;  // R entries, parallel to `names`
  std::vector<std::pair<int, int>> inner_lip_pairs;
  std::vector<int> opening_reference;

  int size() const { return static_cast<int>(names.size()); }
  // The index of region `name` in `names`, or -1.
  int Find(const std::string& name) const;
};

// One frame's landmarks as the detector or oracle reported them: `points`
// (x, y) pixel pairs and visibility flags (landmarks/landmarks.h; 1 =
// visible, nullptr = every point visible). `found` is false when the detector
// found no face: then no point of the frame is used (`xy` may be nullptr).
struct LandmarkFrame {
  const float* xy = nullptr;
  const uint8_t* visibility = nullptr;
  bool found = true;
};

struct FrameRecord {
  // Landmark error between the prediction's and the GT's render, per region
  // (R entries each, parallel to LandmarkRegions::names), over the region's
  // landmarks visible (and found) in both frames: sum of squared distances
  // (px^2), sum of distances (px), their count; `excluded` counts the
  // region's other landmarks.
  std::vector<double> sq_px2, dist_px;
  std::vector<int32_t> count, excluded;
  int regions() const { return static_cast<int>(sq_px2.size()); }
  // Sizes the four per-region vectors to `r` entries, zeroed.
  void ResizeRegions(int r);

  uint8_t gt_found = 0, pred_found = 0;
  // Lip closure (section 4): every inner-lip pair opened by no more than the
  // threshold, i.e. LipGap <= threshold, compared on the stored float gap. A
  // frame with no face, an invisible or non-finite pair point, or no pairs is
  // not closed.
  uint8_t gt_closed = 0, pred_closed = 0;
  // Largest signed inner-lip opening (LipGap), px; negative when every pair
  // is crossed; NaN when closure is undetermined.
  float gt_lip_gap_px = 0, pred_lip_gap_px = 0;

  // Geometry of the decoded meshes, millimetres (metrics/geometry.h):
  // max over lip vertices of squared L2 (CodeTalker), of L2 (FaceFormer), of
  // L2 after centring each lip on its centroid (MeshTalk); mean L2 over the
  // face vertices.
  double lve_max_sq_mm2 = 0, lve_max_mm = 0, lve_centred_max_mm = 0, mve_mm = 0;
};

// Fills the landmark fields of `record` (sq_px2 .. excluded, sized to
// regions.size(), found flags, closure with `closure_threshold_px`, lip
// gaps), overwriting them; a record already of that size is not
// reallocated. A landmark counts when both frames were found, it is visible
// in both and all four coordinates are finite. Positions in pixels; computed
// in double. Throws ae::Error(kInternal) on an index outside [0,
// regions.points), names and indices of different sizes, or a negative or
// non-finite threshold.
void ScoreLandmarkFrame(const LandmarkRegions& regions, const LandmarkFrame& gt,
                        const LandmarkFrame& pred, double closure_threshold_px,
                        FrameRecord* record);

// The mouth's opening on one frame, px: the largest signed gap over the
// inner-lip pairs, each pair's gap measured along the opening direction,
//   gap = dot(lower - upper, d),  d = unit(M - R),
// with M the centroid of the pairs' midpoints and R the centroid of the
// usable `opening_reference` landmarks (the nose: d points from the nose to
// the mouth, i.e. "down" the face in the image, whatever the head roll).
// This is our reading of the paper's rule (section 4: "the landmarks on the
// inner upper and lower lip match (i.e. when they do not deviate by more
// than two pixels each)"): a lip that slides sideways along the other does
// not open the mouth, and crossed lips (lower above upper, gap < 0) are
// closed, not open. NaN when the face was not found, a pair's point is
// invisible or not finite, there are no pairs, no reference landmark is
// usable, or the reference coincides with M (no direction).
float LipGap(const LandmarkRegions& regions, const LandmarkFrame& frame);

}  // namespace ae
