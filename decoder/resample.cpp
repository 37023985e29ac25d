#include "decoder/resample.h"

#include <algorithm>
#include <cmath>

#include "decoder/error.h"

namespace ae {

std::vector<float> ResampleLinear(const std::vector<float>& data, size_t frames, size_t columns,
                                  const std::vector<double>& times, double src_fps, double dst_fps,
                                  size_t* out_frames) {
  if (frames == 0 || data.size() != frames * columns || !(src_fps > 0) || !(dst_fps > 0) ||
      (!times.empty() && times.size() != frames))
    throw InternalError("ResampleLinear: " + std::to_string(frames) + " frames x " +
                        std::to_string(columns) + " columns, " + std::to_string(data.size()) +
                        " values, " + std::to_string(times.size()) + " times");
  auto time_of = [&](size_t i) { return times.empty() ? i / src_fps : times[i]; };
  const double duration = time_of(frames - 1) + 1.0 / src_fps;
  const size_t k_count = std::max<size_t>(1, static_cast<size_t>(std::llround(duration * dst_fps)));
  std::vector<float> out(k_count * columns);
  size_t i = 0;  // source frame at or before t (advances monotonically)
  for (size_t k = 0; k < k_count; ++k) {
    const double t = k / dst_fps;
    while (i + 1 < frames && time_of(i + 1) <= t) ++i;
    const float* a = &data[i * columns];
    float* o = &out[k * columns];
    if (i + 1 >= frames || t <= time_of(i)) {
      std::copy(a, a + columns, o);  // on a sample, before the first or after the last
      continue;
    }
    const float* b = &data[(i + 1) * columns];
    const double w = (t - time_of(i)) / (time_of(i + 1) - time_of(i));
    for (size_t c = 0; c < columns; ++c)
      o[c] = static_cast<float>(a[c] + w * (static_cast<double>(b[c]) - a[c]));
  }
  *out_frames = k_count;
  return out;
}

}  // namespace ae
