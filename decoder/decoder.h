// Coefficients -> mesh + textures (the paper's decoder, as blendshapes plus a
// texture basis: x = x0 + sum_c w_c * dx_c, tex = tex0 + sum_c w_c * dtex_c).
#pragma once

#include <cstddef>
#include <string>

#include "decoder/avatar.h"
#include "decoder/frame.h"

namespace ae {

class Decoder {
 public:
  // Keeps a reference: `avatar` must outlive the decoder.
  explicit Decoder(const Avatar& avatar);

  // Decodes one coefficient vector into `frame`, reusing its allocations. Cost
  // grows with the number of non-zero weights (plus an O(changed) undo of the
  // previous frame's texture layers), not with the coefficient count.
  // `count` must equal avatar.coefficient_count(); a mismatch or a non-finite
  // weight throws ae::Error(kInput) naming `context`, the frame and column.
  void Decode(const float* weights, size_t count, Frame* frame,
              const std::string& context = "coefficients", long frame_index = -1) const;

  Frame Decode(const std::vector<float>& weights) const;

  const Avatar& avatar() const { return avatar_; }

 private:
  const Avatar& avatar_;
};

}  // namespace ae
