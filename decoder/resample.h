// Linear resampling of a coefficient sequence onto a uniform time axis.
#pragma once

#include <cstddef>
#include <vector>

namespace ae {

// Resamples `data` (frames x columns, row-major) whose frame i was sampled at
// `times[i]` seconds (strictly increasing, times[0] = 0; empty = i / src_fps)
// onto K = round(duration * dst_fps) frames at k / dst_fps, where duration =
// times.back() + 1 / src_fps (each frame lasts one nominal interval). Output
// frame k is the linear interpolation, in double precision, between the two
// source frames around k / dst_fps; before times[0] or after times.back() it
// holds the nearest frame (no extrapolation). A time that equals a source
// time gives that frame's values exactly. `frames` >= 1, rates > 0.
std::vector<float> ResampleLinear(const std::vector<float>& data, size_t frames, size_t columns,
                                  const std::vector<double>& times, double src_fps, double dst_fps,
                                  size_t* out_frames);

}  // namespace ae
