#include "assets/generator/head_shape.h"

#include <cmath>

#include "assets/generator/sdf.h"

namespace ae::assets {

glm::dvec3 Direction(double az, double el) {
  return {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
}

HeadShape::HeadShape(const Identity& id) : id_(id) {
  eye_z_ = 0.066;
  sn_z_ = 0.097;
  lip_z_ = 0.100 + 0.004 * (id.lip_fullness - 1.0);
}

double HeadShape::Field(const glm::dvec3& p) const {
  const Identity& d = id_;
  const glm::dvec3 q(std::abs(p.x), p.y, p.z);  // mirror-symmetric features

  double f = Ellipsoid(p, {0.0, 0.015, -0.012},
                       {d.head_half_width, d.head_half_height, d.head_half_depth});
  // Face mass: narrows from the cheekbones to the jaw angle.
  {
    const double cy = -0.035;
    const double ry = cy - d.menton_y;
    const double w = Smoothstep(d.menton_y + 0.02, -0.01, p.y);
    const double rx =
        d.jaw_half_width * 1.02 + w * (d.face_half_width * 0.97 - d.jaw_half_width * 1.02);
    f = SmoothMin(f, Ellipsoid(p, {0.0, cy, 0.012}, {rx, ry, 0.078}), 0.03);
  }
  // Neck, clipped above so it only fills below the jaw.
  {
    const double r = std::hypot(p.x, p.z + 0.018) - d.neck_radius;
    const double neck = std::max(r, p.y + 0.03);
    f = SmoothMin(f, neck, 0.025);
  }
  f = SmoothMin(
      f, Ellipsoid(p, {0.0, d.menton_y + 0.015, 0.066 + d.chin_projection}, {0.020, 0.015, 0.015}),
      0.02);
  f = SmoothMin(f, Ellipsoid(p, {0.0, d.mouth_y + 0.004, 0.052}, {0.038, 0.032, 0.042}), 0.025);
  f = SmoothMin(f, Ellipsoid(q, {d.face_half_width - 0.024, -0.014, 0.052}, {0.026, 0.018, 0.024}),
                0.015);
  f = SmoothMin(
      f, Ellipsoid(p, {0.0, d.brow_y + 0.003, 0.070}, {0.055, 0.011, 0.014 + 0.007 * d.brow_ridge}),
      0.012);
  // Eye socket, then the lid sphere around the eyeball.
  f = SmoothMax(f, -Ellipsoid(q, {d.eye_x, 0.001, eye_z_ + 0.020}, {0.021, 0.0165, 0.012}), 0.006);
  // Nose: bridge, tip, alae, then the nostrils.
  {
    const double tip_y = d.subnasale_y + 0.007;
    const double tip_z = sn_z_ + d.nose_projection;
    double n = RoundCone(p, {0.0, 0.006, 0.073 + 0.008 * d.nose_bridge},
                         {0.0, tip_y + 0.004, tip_z - 0.009}, 0.0055, 0.0075);
    n = SmoothMin(n, Sphere(p, {0.0, tip_y, tip_z - 0.0082}, 0.0082), 0.008);
    n = SmoothMin(n,
                  Ellipsoid(q, {d.nose_half_width - 0.0058, d.subnasale_y + 0.0045, sn_z_ - 0.0065},
                            {0.0054, 0.0044, 0.0050}),
                  0.012);
    // Nasal base joining the tip and the alae.
    n = SmoothMin(n,
                  Ellipsoid(p, {0.0, d.subnasale_y + 0.0055, sn_z_ - 0.001},
                            {d.nose_half_width * 0.80, 0.0058, 0.0095}),
                  0.008);
    f = SmoothMin(f, n, 0.008);
    f = SmoothMax(
        f,
        -Ellipsoid(q, {0.0062, d.subnasale_y + 0.0008, sn_z_ + 0.0055}, {0.0038, 0.0022, 0.0055}),
        0.002);
  }
  // Lips: two blobs whose union creases at the stomion.
  {
    const double hu = d.upper_lip_height, hl = d.lower_lip_height;
    const double rz = 0.0075 * d.lip_fullness;
    double l = Ellipsoid(p, {0.0, d.mouth_y + 0.45 * hu, lip_z_ - rz},
                         {d.mouth_half_width * 0.92, 0.62 * hu, rz});
    l = std::min(l, Ellipsoid(p, {0.0, d.mouth_y - 0.45 * hl, lip_z_ - 0.002 - rz},
                              {d.mouth_half_width * 0.86, 0.6 * hl, rz}));
    f = SmoothMin(f, l, 0.006);
  }
  f = SmoothMin(f, Sphere(q, {d.eye_x, 0.0, eye_z_}, kLidRadius), 0.008);
  return std::max(f, -(p.y + 0.24));
}

glm::dvec3 HeadShape::March(double az, double el) const {
  const glm::dvec3 dir = Direction(az, el);
  double r = 0.32;
  double prev = r;
  double f = Field(dir * r);
  for (int i = 0; i < 400 && f > 1e-7; ++i) {
    prev = r;
    r -= std::max(0.8 * f, 2e-4);
    f = Field(dir * r);
  }
  if (f < 0.0) {  // bracketed in [r, prev]: bisect
    double lo = r, hi = prev;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (Field(dir * mid) < 0.0)
        lo = mid;
      else
        hi = mid;
    }
    r = 0.5 * (lo + hi);
  }
  return dir * r;
}

}  // namespace ae::assets
