// Writes the expression sweep: a short ARKit-52 sequence at 100 Hz that
// eases through one expression after another (neutral -> expression ->
// neutral), so a render of it shows every part of the rig at work.
//
// Usage: ae_make_expression_sweep OUT.npy
// Output: float32 (T, 52), T = 50 frames per expression + 50 neutral at the end.
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "assets/arkit.h"
#include "decoder/error.h"
#include "decoder/npy.h"

namespace {

int Index(const std::string& name) {
  const std::vector<std::string>& names = ae::assets::ArkitNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (name == names[i]) return static_cast<int>(i);
  throw ae::InternalError("expression sweep: unknown coefficient " + name);
}

using Expression = std::vector<std::pair<const char*, float>>;

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.npy\n", argv[0]);
    return 2;
  }
  const std::vector<Expression> sweep = {
      {{"jawOpen", 1.0f}},
      {{"jawOpen", 0.8f}, {"mouthClose", 0.8f}},
      {{"mouthSmileLeft", 1.0f},
       {"mouthSmileRight", 1.0f},
       {"cheekSquintLeft", 0.5f},
       {"cheekSquintRight", 0.5f}},
      {{"eyeBlinkLeft", 1.0f}, {"eyeBlinkRight", 1.0f}},
      {{"browInnerUp", 1.0f}, {"browOuterUpLeft", 0.8f}, {"browOuterUpRight", 0.8f}},
      {{"browDownLeft", 1.0f},
       {"browDownRight", 1.0f},
       {"noseSneerLeft", 0.6f},
       {"noseSneerRight", 0.6f}},
      {{"mouthPucker", 1.0f}},
      {{"mouthFunnel", 1.0f}, {"jawOpen", 0.3f}},
      {{"mouthPressLeft", 1.0f}, {"mouthPressRight", 1.0f}},
      {{"eyeLookUpLeft", 1.0f}, {"eyeLookUpRight", 1.0f}},
      {{"eyeLookOutLeft", 1.0f}, {"eyeLookInRight", 1.0f}},
      {{"mouthFrownLeft", 1.0f}, {"mouthFrownRight", 1.0f}, {"mouthShrugLower", 0.6f}},
      {{"jawOpen", 0.5f}, {"tongueOut", 1.0f}},
      {{"cheekPuff", 1.0f}},
  };
  constexpr int kFramesPer = 50;  // 0.5 s at 100 Hz: ease in and out
  const int frames = static_cast<int>(sweep.size()) * kFramesPer + kFramesPer;
  std::vector<float> data(static_cast<size_t>(frames) * ae::assets::kArkitCount, 0.0f);
  try {
    for (size_t e = 0; e < sweep.size(); ++e)
      for (int f = 0; f < kFramesPer; ++f) {
        // sin^2 bump: 0 at both ends, 1 in the middle, smooth in between.
        const double s = std::sin(M_PI * (f + 0.5) / kFramesPer);
        const float w = static_cast<float>(s * s);
        for (const auto& [name, value] : sweep[e])
          data[(e * kFramesPer + f) * ae::assets::kArkitCount + Index(name)] = value * w;
      }
    ae::WriteNpy(argv[1],
                 {static_cast<size_t>(frames), static_cast<size_t>(ae::assets::kArkitCount)},
                 data.data());
  } catch (const ae::Error& err) {
    std::fprintf(stderr, "ae_make_expression_sweep: %s\n", err.what());
    return 4;
  }
  return 0;
}
