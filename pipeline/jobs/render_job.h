// `avatar-eval render`: a coefficient sequence (or named coefficients) in,
// one image per frame out.
#pragma once

#include <string>
#include <vector>

#include "pipeline/io/sequence.h"
#include "render/renderer.h"

namespace ae {

struct RenderJobOptions {
  std::string avatar;  // built-in name or path to a .gltf/.glb; empty = default avatar
  // --avatar-descriptor: the descriptor of a template-mesh avatar (.obj/.ply,
  // decoder/template_mesh.h); empty = NAME.avatar.json beside it.
  std::string avatar_descriptor;
  // Coefficient file (.npy, .npz, .csv, .json; pipeline/io/sequence.h), rendered
  // frame by frame at its own rate; empty renders one frame from `sets`, or
  // the neutral face (all coefficients 0) without them.
  std::string coeffs;
  SequenceOptions sequence;  // format, rates, --ignore-unknown for `coeffs`
  std::string frames;        // "A:B" half-open; empty = every frame
  // "NAME=VALUE" settings. Without `coeffs` they make the single frame (other
  // coefficients 0); with it they override those columns in every frame.
  std::vector<std::string> sets;
  std::string format = "png";  // "png" (8-bit sRGB) or "exr" (linear + AOVs)
  std::string out_dir;
  RenderOptions render;

  // Empty when valid, else one line naming the field, value and constraint.
  std::string Validate() const;
};

struct RenderJobResult {
  long frames = 0;
  double seconds = 0;
  std::vector<std::string> files;  // final paths, in frame order
  std::string warning;             // AvatarSequence::Warning() of `coeffs`, or ""
};

// Loads, checks every input, then renders. Output files are
// out_dir/frame_NNNNNN.<format> (N = the frame index in the sequence); they
// appear only when every frame has rendered. Throws ae::Error.
RenderJobResult RunRenderJob(const RenderJobOptions& options);

}  // namespace ae
