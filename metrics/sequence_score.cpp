#include "metrics/sequence_score.h"

#include <algorithm>
#include <unordered_map>

#include "decoder/error.h"

namespace ae {
namespace {

std::string Range(const SequenceScore& s) {
  return "[" + std::to_string(s.begin) + ", " + std::to_string(s.end) + ")";
}

void CheckShard(const SequenceScore& s) {
  if (s.end < s.begin || static_cast<long>(s.frames.size()) != s.end - s.begin)
    throw InputError("sequence '" + s.id + "' shard " + Range(s) + ": " +
                     std::to_string(s.frames.size()) + " frame records for the range");
}

// Appends shard `b` to `a` after the checks of MergeShards.
void Append(SequenceScore* a, const SequenceScore& b) {
  CheckShard(*a);
  CheckShard(b);
  const std::string ranges = "shards " + Range(*a) + " and " + Range(b);
  if (a->id != b.id)
    throw InputError("cannot merge " + ranges + " of different sequences '" + a->id + "' and '" +
                     b.id + "'");
  if (a->subject != b.subject || a->task != b.task)
    throw InputError("sequence '" + a->id + "': " + ranges + " disagree on subject/task ('" +
                     a->subject + "'/'" + a->task + "' vs '" + b.subject + "'/'" + b.task + "')");
  if (b.begin != a->end)
    throw InputError("sequence '" + a->id + "': " + ranges +
                     " are not adjacent (a gap or an overlap)");
  if (a->dynamics.vertices() != b.dynamics.vertices())
    throw InputError("sequence '" + a->id + "': " + ranges +
                     " have different upper-face vertex sets");
  a->frames.insert(a->frames.end(), b.frames.begin(), b.frames.end());
  a->dynamics.Merge(b.dynamics);
  a->end = b.end;
}

}  // namespace

SequenceScore MergeShards(const SequenceScore& a, const SequenceScore& b) {
  SequenceScore merged = a;
  Append(&merged, b);
  return merged;
}

std::vector<SequenceScore> MergeAll(const std::vector<SequenceScore>& shards) {
  std::vector<std::string> order;
  std::unordered_map<std::string, std::vector<const SequenceScore*>> by_id;
  for (const SequenceScore& s : shards) {
    auto [it, inserted] = by_id.try_emplace(s.id);
    if (inserted) order.push_back(s.id);
    it->second.push_back(&s);
  }
  std::vector<SequenceScore> merged;
  merged.reserve(order.size());
  for (const std::string& id : order) {
    std::vector<const SequenceScore*>& parts = by_id[id];
    std::stable_sort(parts.begin(), parts.end(),
                     [](const SequenceScore* x, const SequenceScore* y) {
                       return x->begin != y->begin ? x->begin < y->begin : x->end < y->end;
                     });
    SequenceScore s = *parts[0];
    CheckShard(s);
    for (size_t i = 1; i < parts.size(); ++i) Append(&s, *parts[i]);
    merged.push_back(std::move(s));
  }
  return merged;
}

}  // namespace ae
