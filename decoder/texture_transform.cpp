#include "decoder/texture_transform.h"

#include <cmath>

namespace ae {

glm::dvec2 TextureTransform::Apply(const glm::dvec2& uv) const {
  const glm::dvec2 s = uv * scale;
  if (rotation == 0.0) return s + offset;
  const double c = std::cos(rotation), n = std::sin(rotation);
  return glm::dvec2(c * s.x + n * s.y, -n * s.x + c * s.y) + offset;
}

bool TextureTransform::IsIdentity() const {
  return offset == glm::dvec2(0.0) && rotation == 0.0 && scale == glm::dvec2(1.0);
}

}  // namespace ae
