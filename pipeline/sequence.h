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

}  // namespace ae
