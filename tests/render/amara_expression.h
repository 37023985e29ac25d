// The default avatar at one expression that exercises the texture basis,
// specular lips and teeth, and the lids: the frame the render tests that
// compare kernels render (AE_ASSET_DIR comes from the test target).
#pragma once

#include <string>
#include <vector>

#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"

namespace ae::test {

inline const Avatar& Amara() {
  static const Avatar a = LoadAvatar(std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf");
  return a;
}

// jawOpen 0.45, mouthSmileLeft 0.6, eyeBlinkRight 0.7, browInnerUp 0.5.
inline Frame AmaraExpression() {
  const Avatar& a = Amara();
  std::vector<float> w(a.coefficient_names.size(), 0.0f);
  auto set = [&](const char* name, float v) {
    for (size_t i = 0; i < w.size(); ++i)
      if (a.coefficient_names[i] == name) w[i] = v;
  };
  set("jawOpen", 0.45f);
  set("mouthSmileLeft", 0.6f);
  set("eyeBlinkRight", 0.7f);
  set("browInnerUp", 0.5f);
  return Decoder(a).Decode(w);
}

}  // namespace ae::test
