#include "metrics/closure.h"

#include <algorithm>

#include "decoder/error.h"

namespace ae {

void ClosureCounts::Add(bool gt_closed, bool pred_closed) {
  if (gt_closed && pred_closed)
    ++tp;
  else if (pred_closed)
    ++fp;
  else if (gt_closed)
    ++fn;
  else
    ++tn;
}

void ClosureCounts::Add(const ClosureCounts& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
  tn += o.tn;
}

PrecisionRecall FromCounts(long tp, long fp, long fn) {
  PrecisionRecall pr;
  pr.precision = tp + fp == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(tp + fp);
  pr.recall = tp + fn == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(tp + fn);
  if (tp > 0)
    pr.f1 = 2.0 * static_cast<double>(tp) / static_cast<double>(2 * tp + fp + fn);
  else if (fp + fn == 0)
    pr.f1 = 1.0;
  else
    pr.f1 = 0.0;
  return pr;
}

std::vector<ClosureRun> ClosureRuns(const std::vector<uint8_t>& closed) {
  std::vector<ClosureRun> runs;
  const long n = static_cast<long>(closed.size());
  for (long t = 0; t < n;) {
    if (!closed[t]) {
      ++t;
      continue;
    }
    const long begin = t;
    while (t < n && closed[t]) ++t;
    runs.push_back({begin, t});
  }
  return runs;
}

void EventCounts::Add(const EventCounts& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
}

EventCounts MatchClosureEvents(const std::vector<ClosureRun>& gt,
                               const std::vector<ClosureRun>& pred, long tolerance_frames) {
  if (tolerance_frames < 0)
    throw InternalError("MatchClosureEvents: tolerance " + std::to_string(tolerance_frames) +
                        " frames: must be >= 0");
  const auto by_time = [](const ClosureRun& a, const ClosureRun& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  };
  std::vector<ClosureRun> g = gt, p = pred;
  std::sort(g.begin(), g.end(), by_time);
  std::sort(p.begin(), p.end(), by_time);

  std::vector<uint8_t> matched(g.size(), 0);
  EventCounts counts;
  size_t first = 0;  // GT runs before `first` are matched or end too early for later runs
  for (const ClosureRun& run : p) {
    const long lo = run.begin - tolerance_frames, hi = run.end + tolerance_frames;
    while (first < g.size() && (matched[first] || g[first].end <= lo)) ++first;
    bool found = false;
    for (size_t j = first; j < g.size() && g[j].begin < hi; ++j) {
      if (matched[j] || g[j].end <= lo) continue;
      matched[j] = 1;
      found = true;
      break;
    }
    if (found)
      ++counts.tp;
    else
      ++counts.fp;
  }
  for (uint8_t m : matched)
    if (!m) ++counts.fn;
  return counts;
}

}  // namespace ae
