#include "pipeline/io/frame_range.h"

#include <cerrno>
#include <cstdlib>

#include "decoder/error.h"

namespace ae {
namespace {

bool ParseIndex(const std::string& s, long* out) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  errno = 0;
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = v;
  return true;
}

}  // namespace

FrameRange FrameRange::Parse(const std::string& text, const std::string& flag) {
  const size_t colon = text.find(':');
  const auto bad = [&]() {
    return UsageError(flag + " '" + text +
                      "': expected A:B with non-negative frame indices, A < B (half-open)");
  };
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos) throw bad();
  FrameRange r;
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  if (!a.empty() && !ParseIndex(a, &r.begin)) throw bad();
  if (!b.empty() && !ParseIndex(b, &r.end)) throw bad();
  if (r.end >= 0 && r.end <= r.begin) throw bad();
  return r;
}

FrameRange FrameRange::Resolve(long count, const std::string& sequence) const {
  FrameRange r = *this;
  if (r.end < 0) r.end = count;
  if (r.begin >= count || r.end > count || r.begin >= r.end)
    throw UsageError("--frames " + ToString() + ": outside " + sequence + " with " +
                     std::to_string(count) + " frames");
  return r;
}

std::string FrameRange::ToString() const {
  return std::to_string(begin) + ":" + (end < 0 ? std::string() : std::to_string(end));
}

}  // namespace ae
