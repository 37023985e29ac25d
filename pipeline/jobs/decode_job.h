// `avatar-eval decode`: a coefficient sequence in, the decoded vertices (and
// optionally a rectangle of a decoded texture) out as NumPy arrays, for
// vertex-model comparisons and for training a neural decoder on an avatar
// (assets/neural/README.md).
#pragma once

#include <string>
#include <vector>

#include "pipeline/io/sequence.h"

namespace ae {

struct DecodeJobOptions {
  std::string avatar;             // built-in name or path; empty = default avatar
  std::string avatar_descriptor;  // template-mesh descriptor (decoder/template_mesh.h)
  std::string coeffs;             // coefficient file (pipeline/io/sequence.h); required
  SequenceOptions sequence;
  std::string frames;  // "A:B" half-open; empty = every frame
  // .npy of vertex indices (int64, as np.array of ints saves; any shape,
  // flattened) to write, in that
  // order; empty = every vertex.
  std::string vertex_list;
  // Texture output: "X,Y,W,H" texel rectangle of texture `texture`; empty =
  // no texture output. `texture_scale` s >= 1 averages s x s blocks (W and
  // H must be multiples of s).
  std::string texture_rect;
  int texture = 0;
  int texture_scale = 1;
  std::string out_dir;

  // Empty when valid, else one line naming the field, value and constraint.
  std::string Validate() const;
};

struct DecodeJobResult {
  long frames = 0;
  long vertices = 0;
  int texture_width = 0, texture_height = 0;  // 0 without texture output
  double seconds = 0;
  std::string warning;  // AvatarSequence::Warning() of `coeffs`, or ""
};

// Writes out_dir/vertices.npy (T, K, 3) float32, world metres (the decoded
// Frame::positions, decoder/frame.h), and with a rectangle
// out_dir/texture.npy (T, H / s, W / s, 3) float32 linear RGB (the decoded
// texture, its own or the avatar's where the basis does not reach). Files
// appear only when every frame has decoded. Throws ae::Error.
DecodeJobResult RunDecodeJob(const DecodeJobOptions& options);

}  // namespace ae
