// Metric values from sequence scores: the numbers of the paper's tables, each
// with its unit, its direction and (optionally) a 95% confidence interval
// from a seeded block bootstrap over time.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "metrics/sequence_score.h"

namespace ae {

struct MetricValue {
  std::string name;  // e.g. "mouth.mse_px2", "lip_closure.f1", "geometry.lve_max_mm"
  double value = std::numeric_limits<double>::quiet_NaN();  // NaN = undefined (no data)
  std::string unit;    // "px^2", "px", "mm", "mm^2", "1", "frames", "landmarks", "events"
  std::string better;  // "lower", "higher", "zero" (|value| lower) or "none" (a count)
  bool has_ci = false;
  double ci_low = 0, ci_high = 0;  // 95% percentile interval, when has_ci
};

// Validate(): "" when valid, else one line naming the field, its value and
// the constraint, e.g. "bootstrap.block_frames = 0: must be >= 1".
struct BootstrapOptions {
  int resamples = 1000;      // 0 = no intervals; at most 100,000
  int block_frames = 100;    // block length (1 s at 100 Hz): keeps the serial
                             // correlation of neighbouring frames
  uint64_t seed = 20210105;  // fixed: same inputs give the same interval
  std::string Validate() const;
};

struct SummaryOptions {
  long event_tolerance_frames = 3;  // closure-run matching tolerance (frames, >= 0)
  // False when the landmark scheme has no inner-lip pairs: every frame is
  // then "not closed" by construction, which is not agreement, so every
  // lip_closure.* metric is NaN (null in results.json) without interval.
  bool closure_measured = true;
  // The regions of the records' per-region entries (FrameRecord::sq_px2 ...;
  // LandmarkRegions::names of the scheme scored), in report order, "all"
  // last: they name the region metrics. Every record must have this many.
  std::vector<std::string> regions = PaperRegionsWithAll();
  BootstrapOptions bootstrap;
  std::string Validate() const;
};

// Pools every frame of every sequence (the paper pools all test frames) and
// returns the metrics in a fixed order:
//   for each region R of options.regions: R.mse_px2, R.rmse_px,
//     R.mean_dist_px, R.excluded (landmarks)
//   lip_closure.f1, .precision, .recall (frame level), .event_f1,
//     .event_precision, .event_recall, .gt_closed_frames, .pred_closed_frames
//   geometry.lve_max_sq_mm2, geometry.lve_max_mm, geometry.lve_centred_max_mm,
//     geometry.mve_mm (frame means), geometry.fdd_mm (signed, better "zero"),
//     geometry.fdd_abs_mm
//   frames.scored, frames.gt_face_missing, frames.pred_face_missing
// Definitions (paper, section 4; geometry per metrics/geometry.h):
// - R.mse_px2 = sum over frames of sq_px2 / sum of count: the mean over
//   frames and landmarks of the squared distance; R.rmse_px = its square
//   root; R.mean_dist_px = sum of dist_px / sum of count; NaN when no
//   landmark of R counted. R.excluded = total excluded landmarks.
// - Frame-level closure from the ClosureCounts of every frame (FromCounts
//   conventions, metrics/closure.h); event-level from closure runs matched
//   within each sequence (runs never cross sequences) with
//   `event_tolerance_frames`, counts summed over sequences. NaN without
//   frames.
// - geometry.* per-frame values averaged over all frames. FDD is a
//   per-sequence statistic (a std over time): fdd_mm and fdd_abs_mm are the
//   frame-weighted means over sequences of UpperFaceDynamics::Signed() and
//   Absolute() (sequences without dynamics frames are left out).
// Sums use ExactSum, so the values do not depend on sequence or shard order.
// Shards of one sequence id in `sequences` are merged first (MergeAll), so
// passing shards or the merged sequence gives identical results.
// Records must hold finite, non-negative values (< 2^80) for
// options.regions.size() regions; otherwise throws ae::Error(kInput) naming
// the sequence, the frame and the field. Invalid
// options throw ae::Error(kUsage) with Validate()'s message.
//
// Intervals (landmark errors, frame-level closure, per-frame geometry; not
// event-level closure, FDD or counts) come from a circular block bootstrap
// (Politis & Romano 1992, "A circular block-resampling procedure for
// stationary data") within each sequence:
// - sequences in canonical order (by id), each of T frames resampled as
//   ceil(T / block_frames) blocks of block_frames consecutive frames, each
//   starting at a uniformly drawn frame, wrapping around the end, the last
//   block truncated so the replicate has exactly T frames of the sequence;
// - draws from splitmix64 seeded with `seed`, a start in [0, T) as the high
//   64 bits of the 128-bit product of a draw and T; replicate-major, then
//   sequence, then block; the same draws serve every metric of a call;
// - a replicate's statistic is computed exactly like the point estimate
//   (ExactSum sums of the resampled frames), so constant data gives a
//   zero-width interval at the value;
// - replicates with an undefined (NaN) statistic are skipped; with fewer
//   than half of them finite there is no interval; otherwise the sorted
//   finite replicates x[0..n-1] give [x[i(0.025)], x[i(0.975)]], with the
//   nearest rank i(q) = floor(q (n - 1) + 0.5).
// Fast: 18,000 frames x 1,000 resamples take tens of milliseconds.
std::vector<MetricValue> Summarize(const std::vector<const SequenceScore*>& sequences,
                                   const SummaryOptions& options);

// Paired comparison of model B against model A on the same sequences (same
// ids, same frame ranges; throws ae::Error(kInput) otherwise): for each metric
// with an interval (in Summarize's order, same name, unit and direction),
// value = B - A, and the interval of the difference from the same bootstrap
// draws applied to both models (replicate differences B_r - A_r).
std::vector<MetricValue> PairedDifference(const std::vector<const SequenceScore*>& a,
                                          const std::vector<const SequenceScore*>& b,
                                          const SummaryOptions& options);

}  // namespace ae
