#include "metrics/frame_record.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "decoder/error.h"

namespace ae {
namespace {

std::string Text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void CheckIndex(const LandmarkRegions& regions, int i) {
  if (i < 0 || i >= regions.points)
    throw InternalError("landmark regions: index " + std::to_string(i) + " outside [0, " +
                        std::to_string(regions.points) + ")");
}

void CheckFrame(const LandmarkFrame& frame, const char* which) {
  if (frame.found && frame.xy == nullptr)
    throw InternalError(std::string("landmark frame (") + which + "): found but no positions");
}

// A point is usable when the face was found, the point is visible and both
// coordinates are finite.
bool Usable(const LandmarkFrame& f, int i) {
  if (!f.found) return false;
  if (f.visibility != nullptr && f.visibility[i] != 1) return false;
  return std::isfinite(f.xy[2 * i]) && std::isfinite(f.xy[2 * i + 1]);
}

double SquaredDistance(const LandmarkFrame& a, int i, const LandmarkFrame& b, int j) {
  const double dx = static_cast<double>(a.xy[2 * i]) - static_cast<double>(b.xy[2 * j]);
  const double dy = static_cast<double>(a.xy[2 * i + 1]) - static_cast<double>(b.xy[2 * j + 1]);
  return dx * dx + dy * dy;
}

}  // namespace

const std::array<std::string, kMetricRegionCount>& MetricRegionNames() {
  static const std::array<std::string, kMetricRegionCount> names = {"eyebrows", "eyes", "nose",
                                                                    "mouth",    "jaw",  "all"};
  return names;
}

float LipGap(const LandmarkRegions& regions, const LandmarkFrame& frame) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  CheckFrame(frame, "lip gap");
  for (const auto& [upper, lower] : regions.inner_lip_pairs) {
    CheckIndex(regions, upper);
    CheckIndex(regions, lower);
  }
  for (int i : regions.opening_reference) CheckIndex(regions, i);
  if (!frame.found || regions.inner_lip_pairs.empty()) return kNaN;
  double mx = 0, my = 0;
  for (const auto& [upper, lower] : regions.inner_lip_pairs) {
    if (!Usable(frame, upper) || !Usable(frame, lower)) return kNaN;
    mx += 0.5 * (static_cast<double>(frame.xy[2 * upper]) + frame.xy[2 * lower]);
    my += 0.5 * (static_cast<double>(frame.xy[2 * upper + 1]) + frame.xy[2 * lower + 1]);
  }
  const double pairs = static_cast<double>(regions.inner_lip_pairs.size());
  mx /= pairs;
  my /= pairs;
  double rx = 0, ry = 0;
  int used = 0;
  for (int i : regions.opening_reference) {
    if (!Usable(frame, i)) continue;
    rx += frame.xy[2 * i];
    ry += frame.xy[2 * i + 1];
    ++used;
  }
  if (used == 0) return kNaN;
  const double dx = mx - rx / used, dy = my - ry / used;
  const double norm = std::sqrt(dx * dx + dy * dy);
  if (!(norm > 1e-6)) return kNaN;
  double gap = -std::numeric_limits<double>::infinity();
  for (const auto& [upper, lower] : regions.inner_lip_pairs) {
    const double ox = static_cast<double>(frame.xy[2 * lower]) - frame.xy[2 * upper];
    const double oy = static_cast<double>(frame.xy[2 * lower + 1]) - frame.xy[2 * upper + 1];
    gap = std::max(gap, (ox * dx + oy * dy) / norm);
  }
  return static_cast<float>(gap);
}

void ScoreLandmarkFrame(const LandmarkRegions& regions, const LandmarkFrame& gt,
                        const LandmarkFrame& pred, double closure_threshold_px,
                        FrameRecord* record) {
  if (!(closure_threshold_px >= 0) || !std::isfinite(closure_threshold_px))
    throw InternalError("ScoreLandmarkFrame: closure threshold " + Text(closure_threshold_px) +
                        " px: must be finite and >= 0");
  CheckFrame(gt, "gt");
  CheckFrame(pred, "pred");
  for (int r = 0; r < kMetricRegionCount; ++r) {
    const std::vector<int>& indices = regions.indices[r];
    double sq = 0, dist = 0;
    int32_t count = 0;
    for (int i : indices) {
      CheckIndex(regions, i);
      if (!Usable(gt, i) || !Usable(pred, i)) continue;
      const double d2 = SquaredDistance(pred, i, gt, i);
      sq += d2;
      dist += std::sqrt(d2);
      ++count;
    }
    record->sq_px2[r] = sq;
    record->dist_px[r] = dist;
    record->count[r] = count;
    record->excluded[r] = static_cast<int32_t>(indices.size()) - count;
  }
  record->gt_found = gt.found ? 1 : 0;
  record->pred_found = pred.found ? 1 : 0;
  record->gt_lip_gap_px = LipGap(regions, gt);
  record->pred_lip_gap_px = LipGap(regions, pred);
  // NaN compares false: an undetermined frame is not closed.
  record->gt_closed = static_cast<double>(record->gt_lip_gap_px) <= closure_threshold_px ? 1 : 0;
  record->pred_closed =
      static_cast<double>(record->pred_lip_gap_px) <= closure_threshold_px ? 1 : 0;
}

}  // namespace ae
