// Coefficient sequences as the pipeline uses them: a (T, D) float32 array
// checked against an avatar before any work starts.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "decoder/avatar.h"
#include "decoder/npy.h"

namespace ae {

// Reads `path` and checks it against `avatar`: D == coefficient count (the
// error names both numbers), at least one frame, every value finite (the
// error names the frame, the column and its coefficient name).
NpyArray LoadSequenceFor(const std::string& path, const Avatar& avatar);

// Named coefficient values ("jawOpen=0.7"); the name must be one of the
// avatar's coefficients and the value finite. Throws ae::Error(kUsage).
std::pair<int, float> ParseCoefficientSetting(const std::string& text, const Avatar& avatar);

// The coefficient frames a job works on: a (T, D) sequence checked with
// LoadSequenceFor (or, without one, a single all-zero frame), a half-open
// frame range of it ("A:B", empty = all) and NAME=VALUE overrides applied to
// every frame. Throws ae::Error (kUsage for a bad range or setting).
class CoefficientFrames {
 public:
  CoefficientFrames(const Avatar& avatar, const std::string& coeffs, const std::string& frames,
                    const std::vector<std::string>& sets);

  long begin() const { return begin_; }
  long end() const { return end_; }
  long size() const { return end_ - begin_; }
  // Where the weights come from, for error messages: the .npy path or "--set".
  const std::string& context() const { return context_; }
  // The weights of frame t (begin() <= t < end()), overrides applied;
  // `weights` is resized to the coefficient count.
  void Weights(long t, std::vector<float>* weights) const;

 private:
  NpyArray seq_;
  std::vector<std::pair<int, float>> overrides_;
  long begin_ = 0, end_ = 1;
  std::string context_;
};

}  // namespace ae
