// KHR_texture_transform: the UV transform a textureInfo may carry (spec:
// KhronosGroup/glTF extensions/2.0/Khronos/KHR_texture_transform/README.md).
#pragma once

#include <glm/glm.hpp>

namespace ae {

struct TextureTransform {
  glm::dvec2 offset{0.0, 0.0};
  double rotation = 0.0;  // radians, counter-clockwise in UV space
  glm::dvec2 scale{1.0, 1.0};
  int tex_coord = -1;  // overrides textureInfo.texCoord when >= 0

  // uv' = T(offset) * R(rotation) * S(scale) * uv, with the spec's
  // R = [[cos r, sin r], [-sin r, cos r]] (glTF UV: origin top-left, v down).
  glm::dvec2 Apply(const glm::dvec2& uv) const;
  bool IsIdentity() const;
};

}  // namespace ae
