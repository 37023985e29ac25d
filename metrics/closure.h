// Lip-closure agreement between the prediction and the GT (paper, section 4):
// frame-level confusion counts and event-level matching of closure runs.
#pragma once

#include <cstdint>
#include <vector>

namespace ae {

// Frame-level confusion of the prediction's closures against the GT's.
struct ClosureCounts {
  long tp = 0, fp = 0, fn = 0, tn = 0;
  void Add(bool gt_closed, bool pred_closed);
  void Add(const ClosureCounts& o);
};

// Precision, recall and F1 from counts. Conventions (no division by zero):
// precision = 1 when nothing was predicted closed (no false positive was
// made), recall = 1 when the GT has no closure, F1 = 2PR / (P + R), 0 when
// P + R = 0 (computed as 2 tp / (2 tp + fp + fn) when tp > 0, the same
// value with one rounding). So agreement without closures scores 1 and the
// mean face (never closed) against a GT with closures scores F1 = 0.
struct PrecisionRecall {
  double precision = 1, recall = 1, f1 = 1;
};
PrecisionRecall FromCounts(long tp, long fp, long fn);

// A run of consecutive closed frames, half-open [begin, end) frame indices.
struct ClosureRun {
  long begin = 0, end = 0;
};
// The maximal runs of non-zero entries, in time order.
std::vector<ClosureRun> ClosureRuns(const std::vector<uint8_t>& closed);

// Event-level matching: a predicted run matches a GT run when the predicted
// run, widened by `tolerance_frames` on both sides, overlaps the GT run, i.e.
// when their nearest frames are at most `tolerance_frames` apart (0 = the
// runs must share a frame). Runs are matched one to one, greedily in time
// order: each predicted run, by begin, takes the earliest (by begin)
// unmatched GT run it can match. tp = matched pairs, fp = unmatched predicted
// runs, fn = unmatched GT runs. Throws ae::Error(kInternal) when the
// tolerance is negative.
struct EventCounts {
  long tp = 0, fp = 0, fn = 0;
  void Add(const EventCounts& o);
};
EventCounts MatchClosureEvents(const std::vector<ClosureRun>& gt,
                               const std::vector<ClosureRun>& pred, long tolerance_frames);

}  // namespace ae
