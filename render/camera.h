// Pinhole projection and ray generation for an avatar camera.
#pragma once

#include <glm/glm.hpp>

#include "decoder/avatar.h"

namespace ae {

// A camera bound to an image size. glTF convention: the camera looks down its
// local -Z, +Y up; yfov is vertical; the aspect ratio is width / height of the
// image (the glTF aspectRatio is not used, so pixels are square). Image
// coordinates as in render/image.h: origin at the top-left corner, y down.
//
// Any scale or shear in Camera::camera_to_world is removed (its rotation is
// orthonormalised), so depths are metres in world units.
class CameraModel {
 public:
  // Throws ae::Error(kUsage) for a non-positive size or yfov outside (0, pi).
  CameraModel(const Camera& camera, int width, int height);

  // World-space ray through image point (px, py) (continuous pixel units):
  // origin = camera position, direction = unit length. The renderer's primary
  // rays repeat this arithmetic operation for operation (from ray_d0() etc.),
  // so they are the same rays.
  void Ray(float px, float py, glm::vec3* origin, glm::vec3* direction) const {
    *origin = position_;
    *direction = glm::normalize(dir00_ + px * dir_dx_ + py * dir_dy_);
  }

  // Projects a world point to image coordinates (the exact inverse of Ray up
  // to float rounding); returns false when it is not in front of the camera.
  // `depth` receives the distance along the view axis, metres.
  bool Project(const glm::vec3& world, glm::vec2* pixel, float* depth = nullptr) const;

  int width() const { return width_; }
  int height() const { return height_; }
  const glm::vec3& position() const { return position_; }
  // Unit view axis (world space): the camera's local -Z.
  const glm::vec3& forward() const { return forward_; }
  // Ray() before normalisation: direction(px, py) = ray_d0() + px * ray_dpx() + py * ray_dpy().
  const glm::vec3& ray_d0() const { return dir00_; }
  const glm::vec3& ray_dpx() const { return dir_dx_; }
  const glm::vec3& ray_dpy() const { return dir_dy_; }
  float znear() const { return znear_; }
  float zfar() const { return zfar_; }  // 0 = infinite

 private:
  glm::mat4 camera_to_world_;  // rigid (orthonormal rotation + translation)
  glm::mat4 world_to_camera_;
  glm::vec3 position_;
  glm::vec3 forward_;
  // Unnormalised ray direction at pixel (px, py) = dir00_ + px dir_dx_ + py dir_dy_.
  glm::vec3 dir00_;
  glm::vec3 dir_dx_;
  glm::vec3 dir_dy_;
  float tan_half_y_;
  float aspect_;
  float znear_;
  float zfar_;
  int width_;
  int height_;
};

// A frontal camera framing the avatar's bounding box (looking down -Z from +Z,
// +Y up, yfov 0.5 rad) so the whole box fits with a 10% margin, used when the
// glTF has no camera. Throws ae::Error(kInput) for an avatar without vertices.
Camera DefaultCamera(const Avatar& avatar, int width, int height);

}  // namespace ae
