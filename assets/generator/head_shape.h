// The neutral head of one identity as an implicit surface (skull, face mass,
// jaw, chin, cheekbones, brow ridge, eye sockets and lids, nose with nostrils,
// lips, neck), and the star-shaped parametrisation used to mesh it: a point
// is found on the ray from the origin in direction (azimuth, elevation).
#pragma once

#include <glm/glm.hpp>

#include "assets/generator/identity.h"

namespace ae::assets {

// Unit direction for azimuth `az` (0 = +Z, +pi/2 = +X) and elevation `el`
// (+pi/2 = +Y), radians.
glm::dvec3 Direction(double az, double el);

class HeadShape {
 public:
  explicit HeadShape(const Identity& id);

  // Negative inside, positive outside, metres (a distance bound).
  double Field(const glm::dvec3& p) const;

  // The outermost surface point on the ray from the origin along Direction(az, el).
  glm::dvec3 March(double az, double el) const;

  const Identity& identity() const { return id_; }
  // Eyeball centre of the eye on side `sign` (+1 = subject's left, +X).
  glm::dvec3 EyeCentre(int sign) const { return {sign * id_.eye_x, 0.0, eye_z_}; }
  static constexpr double kEyeballRadius = 0.0120;
  // Lids sit on a sphere this much larger than the eyeball, so a linearly
  // interpolated blink never cuts into the eye.
  static constexpr double kLidRadius = 0.0138;
  double subnasale_z() const { return sn_z_; }
  double lip_front_z() const { return lip_z_; }

 private:
  Identity id_;
  double eye_z_;
  double sn_z_;
  double lip_z_;
};

}  // namespace ae::assets
