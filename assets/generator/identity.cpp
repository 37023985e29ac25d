#include "assets/generator/identity.h"

#include <cmath>

namespace ae::assets {

double SrgbToLinear(double srgb8) {
  const double c = srgb8 / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

glm::dvec3 SrgbColor(int r, int g, int b) {
  return {SrgbToLinear(r), SrgbToLinear(g), SrgbToLinear(b)};
}

namespace {

std::vector<Identity> MakeIdentities() {
  std::vector<Identity> ids;
  {
    // Female, West African descent: wider intercanthal and alar widths,
    // fuller vermilion, shorter face height than the male identities.
    Identity a;
    a.name = "amara";
    a.female = true;
    a.head_half_width = 0.0715;
    a.head_half_height = 0.095;
    a.head_half_depth = 0.096;
    a.neck_radius = 0.050;
    a.face_half_width = 0.065;
    a.jaw_half_width = 0.046;
    a.menton_y = -0.105;
    a.brow_y = 0.023;
    a.brow_ridge = 0.6;
    a.eye_x = 0.0325;
    a.eye_half_width = 0.0150;
    a.eye_open_up = 0.0055;
    a.eye_open_down = 0.0038;
    a.subnasale_y = -0.043;
    a.nose_projection = 0.017;
    a.nose_half_width = 0.0200;
    a.nose_bridge = 0.75;
    a.mouth_y = -0.064;
    a.mouth_half_width = 0.0265;
    a.upper_lip_height = 0.0105;
    a.lower_lip_height = 0.0120;
    a.lip_fullness = 1.35;
    a.skin = SrgbColor(112, 72, 52);
    a.lips = SrgbColor(92, 48, 50);
    a.brows = SrgbColor(22, 16, 14);
    a.hair = SrgbColor(20, 15, 13);
    a.iris = SrgbColor(58, 34, 20);
    a.hairline_y = 0.052;
    ids.push_back(a);
  }
  {
    // Male, East Asian: broad bizygomatic and bigonial widths, low nasal
    // bridge, smaller palpebral opening.
    Identity k;
    k.name = "kenji";
    k.head_half_width = 0.078;
    k.head_half_height = 0.100;
    k.head_half_depth = 0.094;
    k.neck_radius = 0.057;
    k.face_half_width = 0.071;
    k.jaw_half_width = 0.053;
    k.menton_y = -0.108;
    k.brow_y = 0.021;
    k.brow_ridge = 0.7;
    k.eye_x = 0.0310;
    k.eye_half_width = 0.0145;
    k.eye_open_up = 0.0046;
    k.eye_open_down = 0.0034;
    k.subnasale_y = -0.046;
    k.nose_projection = 0.018;
    k.nose_half_width = 0.0190;
    k.nose_bridge = 0.6;
    k.mouth_y = -0.067;
    k.mouth_half_width = 0.0260;
    k.upper_lip_height = 0.0085;
    k.lower_lip_height = 0.0100;
    k.lip_fullness = 1.05;
    k.skin = SrgbColor(214, 170, 138);
    k.lips = SrgbColor(176, 98, 92);
    k.brows = SrgbColor(18, 16, 16);
    k.hair = SrgbColor(14, 12, 12);
    k.iris = SrgbColor(22, 15, 12);
    k.hairline_y = 0.055;
    ids.push_back(k);
  }
  {
    // Male, Northern European: long face, narrow nose with a high bridge,
    // prominent brow ridge and chin, thin lips.
    Identity l;
    l.name = "lukas";
    l.head_half_width = 0.075;
    l.head_half_height = 0.103;
    l.head_half_depth = 0.100;
    l.neck_radius = 0.055;
    l.face_half_width = 0.066;
    l.jaw_half_width = 0.050;
    l.menton_y = -0.117;
    l.chin_projection = 0.004;
    l.brow_y = 0.021;
    l.brow_ridge = 1.2;
    l.eye_x = 0.0310;
    l.eye_half_width = 0.0150;
    l.eye_open_up = 0.0050;
    l.eye_open_down = 0.0035;
    l.subnasale_y = -0.049;
    l.nose_projection = 0.023;
    l.nose_half_width = 0.0165;
    l.nose_bridge = 1.25;
    l.mouth_y = -0.070;
    l.mouth_half_width = 0.0265;
    l.upper_lip_height = 0.0070;
    l.lower_lip_height = 0.0090;
    l.lip_fullness = 0.9;
    l.skin = SrgbColor(232, 190, 166);
    l.lips = SrgbColor(190, 104, 104);
    l.brows = SrgbColor(62, 44, 32);
    l.hair = SrgbColor(78, 56, 38);
    l.iris = SrgbColor(92, 112, 128);
    l.hairline_y = 0.056;
    ids.push_back(l);
  }
  return ids;
}

}  // namespace

const std::vector<Identity>& BuiltinIdentities() {
  static const std::vector<Identity> ids = MakeIdentities();
  return ids;
}

}  // namespace ae::assets
