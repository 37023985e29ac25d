#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "decoder/error.h"

namespace ae {
namespace {

// Gram-Schmidt on the rotation part: keeps the view axis (-Z) exact, then up.
glm::mat4 Rigid(const glm::mat4& m) {
  glm::vec3 z = glm::vec3(m[2]);
  glm::vec3 y = glm::vec3(m[1]);
  if (glm::length(z) == 0.0f || glm::length(y) == 0.0f || !std::isfinite(glm::dot(z, y)))
    throw InputError("camera: camera_to_world has a degenerate or non-finite rotation");
  z = glm::normalize(z);
  y = glm::normalize(y - glm::dot(y, z) * z);
  const glm::vec3 x = glm::cross(y, z);
  glm::mat4 r(1.0f);
  r[0] = glm::vec4(x, 0.0f);
  r[1] = glm::vec4(y, 0.0f);
  r[2] = glm::vec4(z, 0.0f);
  r[3] = glm::vec4(glm::vec3(m[3]), 1.0f);
  return r;
}

}  // namespace

CameraModel::CameraModel(const Camera& camera, int width, int height)
    : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw UsageError("camera: image size " + std::to_string(width) + "x" + std::to_string(height) +
                     ": width and height must be positive");
  if (!(camera.yfov > 0.0f && camera.yfov < 3.14159f))
    throw UsageError("camera: yfov = " + std::to_string(camera.yfov) +
                     ": must be in (0, pi) radians");
  camera_to_world_ = Rigid(camera.camera_to_world);
  world_to_camera_ = glm::inverse(camera_to_world_);
  position_ = glm::vec3(camera_to_world_[3]);
  forward_ = -glm::vec3(camera_to_world_[2]);
  tan_half_y_ = std::tan(0.5f * camera.yfov);
  aspect_ = static_cast<float>(width) / static_cast<float>(height);
  znear_ = std::max(camera.znear, 0.0f);
  zfar_ = camera.zfar > 0.0f ? camera.zfar : 0.0f;
  const glm::vec3 right = glm::vec3(camera_to_world_[0]);
  const glm::vec3 up = glm::vec3(camera_to_world_[1]);
  // Camera-space direction (x, y, -1) with x = (2 px / W - 1) tan aspect and
  // y = (1 - 2 py / H) tan.
  const float sx = tan_half_y_ * aspect_;
  const float sy = tan_half_y_;
  dir00_ = forward_ - sx * right + sy * up;
  dir_dx_ = (2.0f * sx / static_cast<float>(width)) * right;
  dir_dy_ = (-2.0f * sy / static_cast<float>(height)) * up;
}

bool CameraModel::Project(const glm::vec3& world, glm::vec2* pixel, float* depth) const {
  const glm::vec3 c = glm::vec3(world_to_camera_ * glm::vec4(world, 1.0f));
  const float d = -c.z;
  if (depth) *depth = d;
  if (!(d > 0.0f)) return false;
  const float x = c.x / d / (tan_half_y_ * aspect_);
  const float y = c.y / d / tan_half_y_;
  *pixel = glm::vec2((x + 1.0f) * 0.5f * static_cast<float>(width_),
                     (1.0f - y) * 0.5f * static_cast<float>(height_));
  return true;
}

Camera DefaultCamera(const Avatar& avatar, int width, int height) {
  if (avatar.positions.empty())
    throw InputError(avatar.source + ": avatar has no vertices: cannot frame a default camera");
  if (width <= 0 || height <= 0)
    throw UsageError("camera: image size " + std::to_string(width) + "x" + std::to_string(height) +
                     ": width and height must be positive");
  glm::vec3 lo(std::numeric_limits<float>::max());
  glm::vec3 hi(-std::numeric_limits<float>::max());
  for (const glm::vec3& p : avatar.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 centre = 0.5f * (lo + hi);
  const glm::vec3 half = glm::max(0.5f * (hi - lo), glm::vec3(1e-6f));
  Camera camera;
  camera.yfov = 0.5f;
  camera.width = width;
  camera.height = height;
  const float tan_y = std::tan(0.5f * camera.yfov);
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  // Distance from the box's front face at which its front rectangle fits
  // (points further back project smaller).
  const float fit = 1.1f * std::max(half.y / tan_y, half.x / (tan_y * aspect));
  camera.camera_to_world = glm::mat4(1.0f);
  camera.camera_to_world[3] = glm::vec4(centre.x, centre.y, hi.z + fit, 1.0f);
  camera.znear = 0.01f * fit;
  camera.zfar = 0.0f;
  return camera;
}

}  // namespace ae
