// Writes a BuiltAvatar as glTF 2.0 (.gltf + .bin) with tinygltf: one node and
// mesh per material (skin, lips, sclera, iris, pupil, teeth, tongue,
// mouth_cavity, in that order; the skin mesh carries all 52 targets so the
// coefficient order is the ARKit order), sparse morph targets with POSITION
// and NORMAL, a camera node, KHR_lights_punctual lights, and the
// avatar_eval extras (landmarks, texture basis, scheme).
#pragma once

#include <string>

#include "assets/generator/avatar_builder.h"

namespace ae::assets {

struct ExportStats {
  int triangles = 0;
  int vertices = 0;
  int meshes = 0;
};

// Writes `dir/NAME.gltf` and `dir/NAME.bin`, referencing NAME_albedo.png,
// NAME_basis.exr and ../landmark_scheme.json (written by the caller).
ExportStats WriteAvatarGltf(const std::string& dir, const BuiltAvatar& avatar);

}  // namespace ae::assets
