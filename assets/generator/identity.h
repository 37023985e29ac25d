// The three built-in identities: face proportions (metres, glTF frame: +Y up,
// face looking +Z, head centre at the origin) and colours (linear RGB).
//
// Proportions follow published adult anthropometry (Farkas 1994; Farkas et
// al. 2005 for the ethnic differences): face height nasion-menton, bizygomatic
// and bigonial widths, intercanthal and palpebral widths, alar width, mouth
// width and vermilion heights. Values are rounded to what a viewer at 960x640
// can tell apart.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ae::assets {

struct Identity {
  std::string name;
  bool female = false;

  // Cranium (half-axes of the skull ellipsoid).
  double head_half_width = 0.075;   // eurion-eurion / 2
  double head_half_height = 0.100;  // vertex above the skull centre
  double head_half_depth = 0.098;   // glabella-opisthocranion / 2
  double neck_radius = 0.056;

  // Face. y = 0 is the eye line (the palpebral slit).
  double face_half_width = 0.067;  // bizygomatic / 2
  double jaw_half_width = 0.049;   // bigonial / 2
  double menton_y = -0.113;        // chin bottom
  double chin_projection = 0.0;    // extra forward chin, metres
  double brow_y = 0.022;           // brow centre line above the eye line
  double brow_ridge = 1.0;         // brow-ridge prominence scale

  double eye_x = 0.031;           // pupil centre, |x|
  double eye_half_width = 0.015;  // palpebral fissure / 2
  double eye_open_up = 0.0052;    // upper margin above the slit at mid-eye
  double eye_open_down = 0.0036;  // lower margin below the slit at mid-eye

  double subnasale_y = -0.047;
  double nose_projection = 0.021;   // tip ahead of the subnasale
  double nose_half_width = 0.0175;  // alar width / 2
  double nose_bridge = 1.0;         // bridge height scale

  double mouth_y = -0.068;           // stomion
  double mouth_half_width = 0.026;   // cheilion-cheilion / 2
  double upper_lip_height = 0.008;   // labrale superius - stomion
  double lower_lip_height = 0.0095;  // stomion - labrale inferius
  double lip_fullness = 1.0;         // forward projection scale

  // Colours, linear RGB.
  glm::dvec3 skin;
  glm::dvec3 lips;
  glm::dvec3 brows;
  glm::dvec3 hair;
  glm::dvec3 iris;
  double hairline_y = 0.068;  // front hairline height
};

// amara, kenji, lukas (in that order).
const std::vector<Identity>& BuiltinIdentities();

// Linear value of an 8-bit sRGB component.
double SrgbToLinear(double srgb8);
glm::dvec3 SrgbColor(int r, int g, int b);

}  // namespace ae::assets
