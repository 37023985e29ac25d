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

const std::vector<std::string>& PaperRegionNames() {
  static const std::vector<std::string> names = {"eyebrows", "eyes", "nose", "mouth", "jaw"};
  return names;
}

const std::vector<std::string>& PaperRegionsWithAll() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = PaperRegionNames();
    n.push_back(kAllRegion);
    return n;
  }();
  return names;
}

std::string RegionListProblem(const std::vector<std::string>& names) {
  if (names.empty() || names.back() != kAllRegion)
    return "the last region must be '" + std::string(kAllRegion) + "'";
  if (names.size() > 33) return std::to_string(names.size()) + " regions: at most 32 and 'all'";
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty() || names[i].size() > 32)
      return "region " + std::to_string(i) + " = '" + names[i] + "': 1 to 32 characters";
    for (size_t j = 0; j < i; ++j)
      if (names[j] == names[i]) return "region '" + names[i] + "' twice";
  }
  return "";
}

std::string RegionListText(const std::vector<std::string>& names) {
  std::string out = "[";
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out + "]";
}

int LandmarkRegions::Find(const std::string& name) const {
  for (int r = 0; r < size(); ++r)
    if (names[r] == name) return r;
  return -1;
}

void FrameRecord::ResizeRegions(int r) {
  const size_t n = static_cast<size_t>(r);
  sq_px2.assign(n, 0.0);
  dist_px.assign(n, 0.0);
  count.assign(n, 0);
  excluded.assign(n, 0);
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
  const int regions_count = regions.size();
  if (static_cast<int>(regions.indices.size()) != regions_count)
    throw InternalError("landmark regions: " + std::to_string(regions_count) + " names, " +
                        std::to_string(regions.indices.size()) + " index lists");
  const size_t n = static_cast<size_t>(regions_count);
  if (record->sq_px2.size() != n || record->dist_px.size() != n || record->count.size() != n ||
      record->excluded.size() != n)
    record->ResizeRegions(regions_count);
  for (int r = 0; r < regions_count; ++r) {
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
