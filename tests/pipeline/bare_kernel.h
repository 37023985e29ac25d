// The bare full-frame Embree kernel score_benchmark prints its rows beside
// (issue 14's reference): per frame, refit the BVH of the avatar's mesh to
// the decoded positions and trace every pixel of the 960x640 frame once,
// coherent 16-ray packets over 32x32 tiles, shading = |N.D| of the geometric
// normal; no textures, lights, detector or metrics. Frames are split over
// `workers` threads, each with its own scene (as score's workers).
#pragma once

#include <string>

namespace ae {

struct BareKernelResult {
  long frames = 0;
  double seconds = 0;   // wall clock of the frame loop
  double refit_ms = 0;  // per frame and worker
  double trace_ms = 0;
  double checksum = 0;  // sum of all shaded values (so the work cannot be elided)
};

// Decodes frames [begin, end) of the coefficient file `coeffs` for `avatar`
// (a built-in name or path) once, then times the kernel over them.
BareKernelResult RunBareKernel(const std::string& avatar, const std::string& coeffs, long begin,
                               long end, int workers);

}  // namespace ae
