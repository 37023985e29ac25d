// The scores of one sequence (or a frame range of it): per-frame records plus
// the upper-face dynamics accumulator. Everything a summary needs, and exactly
// mergeable: merging the scores of [a, b) and [b, c) equals scoring [a, c).
#pragma once

#include <string>
#include <vector>

#include "metrics/frame_record.h"
#include "metrics/geometry.h"

namespace ae {

struct SequenceScore {
  std::string id;       // sequence id, e.g. "amara_descriptive"
  std::string subject;  // avatar / identity
  std::string task;     // e.g. "descriptive", "conversation"; may be empty
  long begin = 0;       // frame range scored, half-open, in the sequence's frames
  long end = 0;
  std::vector<FrameRecord> frames;  // end - begin records
  UpperFaceDynamics dynamics;
};

// Concatenates shards of one sequence: same id, subject and task,
// `b.begin == a.end`, same upper-face vertices, and `frames.size() == end -
// begin` in each. Throws ae::Error(kInput) naming both ranges otherwise.
SequenceScore MergeShards(const SequenceScore& a, const SequenceScore& b);

// Sorts and merges a list of shards per sequence id (shards of one id must
// tile a contiguous range without gaps or overlaps; throws like MergeShards).
// Sequences are returned in the order of their first appearance.
std::vector<SequenceScore> MergeAll(const std::vector<SequenceScore>& shards);

}  // namespace ae
