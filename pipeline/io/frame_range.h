// Frame ranges on the command line: "A:B" is the half-open range [A, B) of
// frame indices, as in Python slices; either end may be omitted ("100:", ":50").
#pragma once

#include <string>

namespace ae {

struct FrameRange {
  long begin = 0;
  long end = -1;  // -1 = to the end of the sequence

  // Parses "A:B"; throws ae::Error(kUsage) naming `flag` and the text.
  static FrameRange Parse(const std::string& text, const std::string& flag = "--frames");
  // Clamps `end` to `count` and checks 0 <= begin < end <= count; throws
  // ae::Error(kUsage) naming the sequence and the range otherwise.
  FrameRange Resolve(long count, const std::string& sequence) const;
  long size() const { return end - begin; }
  std::string ToString() const;
};

}  // namespace ae
