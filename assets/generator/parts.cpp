#include "assets/generator/parts.h"

#include <cmath>

#include "assets/arkit.h"
#include "assets/generator/sdf.h"

namespace ae::assets {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kJawAngle = 16.0 * kPi / 180.0;

// Positive angle turns +Z towards -Y (down).
glm::dvec3 RotX(const glm::dvec3& p, const glm::dvec3& c, double a) {
  const glm::dvec3 q = p - c;
  const double cs = std::cos(a), sn = std::sin(a);
  return c + glm::dvec3(q.x, cs * q.y - sn * q.z, sn * q.y + cs * q.z);
}
// Positive angle turns +Z towards +X.
glm::dvec3 RotY(const glm::dvec3& p, const glm::dvec3& c, double a) {
  const glm::dvec3 q = p - c;
  const double cs = std::cos(a), sn = std::sin(a);
  return c + glm::dvec3(cs * q.x + sn * q.z, q.y, -sn * q.x + cs * q.z);
}

// Grid of (rings x segments) over a closed or open parametric patch.
// `at(i, j)` gives the point of ring i, segment j; segments wrap.
template <typename F>
void AddWrappedGrid(Surface* s, int rings, int segments, bool flip, const F& at,
                    const std::vector<int>& ring_material) {
  const uint32_t first = static_cast<uint32_t>(s->positions.size());
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) s->AddVertex(at(i, j), {0.5, 0.5});
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int jn = (j + 1) % segments;
      const uint32_t a = first + i * segments + j, b = first + i * segments + jn;
      const uint32_t c = first + (i + 1) * segments + jn, d = first + (i + 1) * segments + j;
      const int m = ring_material[i];
      // (rings = polar angle, segments = azimuth) of a right-handed sphere
      // parametrisation: this order faces outwards.
      if (flip) {
        s->AddTriangle(a, b, c, m);
        s->AddTriangle(a, c, d, m);
      } else {
        s->AddTriangle(a, c, b, m);
        s->AddTriangle(a, d, c, m);
      }
    }
}

}  // namespace

glm::dvec3 JawPivot() { return {0.0, -0.012, -0.008}; }

Surface MakeEyes(const HeadShape& head) {
  Surface s;
  s.name = "eyes";
  // Rings by polar angle from the gaze axis; band edges are the pupil and
  // limbus (iris radius ~5.8 mm, pupil ~2.3 mm on a 12 mm eyeball).
  std::vector<double> theta;
  std::vector<int> band;
  auto add_band = [&](double a, double b, int n, int m) {
    for (int k = 0; k < n; ++k) {
      theta.push_back(a + (b - a) * k / n);
      band.push_back(m);
    }
  };
  add_band(0.004, 0.19, 5, kPupil);
  add_band(0.19, 0.50, 10, kIris);
  add_band(0.50, kPi - 0.004, 28, kSclera);
  theta.push_back(kPi - 0.004);
  const int segments = 56;
  const double r = HeadShape::kEyeballRadius;
  std::vector<int> sides;
  for (int sign : {-1, 1}) {
    const glm::dvec3 c = head.EyeCentre(sign);
    const uint32_t first = static_cast<uint32_t>(s.positions.size());
    const uint32_t pole = s.AddVertex(c + glm::dvec3(0, 0, r), {0.5, 0.5});
    AddWrappedGrid(
        &s, static_cast<int>(theta.size()), segments, false,
        [&](int i, int j) {
          const double ph = 2.0 * kPi * j / segments;
          return c + r * glm::dvec3(std::sin(theta[i]) * std::cos(ph),
                                    std::sin(theta[i]) * std::sin(ph), std::cos(theta[i]));
        },
        band);
    for (int j = 0; j < segments; ++j)
      s.AddTriangle(pole, pole + 1 + j, pole + 1 + (j + 1) % segments, kPupil);
    for (uint32_t v = first; v < s.positions.size(); ++v) sides.push_back(sign);
  }
  const double a = kGazeAngleDeg * kPi / 180.0;
  FinishSurface(&s, kArkitCount, [&](int coef) {
    std::vector<glm::dvec3> p = s.positions;
    for (size_t v = 0; v < p.size(); ++v) {
      const int sign = sides[v];
      const glm::dvec3 c = head.EyeCentre(sign);
      const bool left = sign > 0;
      if (coef == (left ? kEyeLookUpLeft : kEyeLookUpRight)) p[v] = RotX(p[v], c, -a);
      if (coef == (left ? kEyeLookDownLeft : kEyeLookDownRight)) p[v] = RotX(p[v], c, a);
      // Out = away from the nose: +X for the left eye, -X for the right.
      if (coef == (left ? kEyeLookOutLeft : kEyeLookOutRight)) p[v] = RotY(p[v], c, sign * a);
      if (coef == (left ? kEyeLookInLeft : kEyeLookInRight)) p[v] = RotY(p[v], c, -sign * a);
    }
    return p;
  });
  return s;
}

Surface MakeMouthInterior(const HeadShape& head, const SkinRig& skin) {
  const Identity& id = head.identity();
  Surface s;
  s.name = "mouth";
  const double seam_z = skin.Base(skin.GridVertex(skin.mouth().row, skin.columns() / 2)).z;
  const double zf = seam_z - 0.0065;  // front of the upper incisors
  const double my = id.mouth_y;
  std::vector<double> jaw;  // per vertex jaw weight
  std::vector<int> tongue;  // 1 for tongue vertices

  auto add = [&](size_t before, double wj, int is_tongue) {
    for (size_t v = before; v < s.positions.size(); ++v) {
      jaw.push_back(wj);
      tongue.push_back(is_tongue);
    }
  };

  // Teeth: a closed tube around a rectangle swept along the dental arch.
  auto teeth = [&](double y_top, double y_bot, double z_front, double half_span) {
    const int n = 48;
    const double thick = 0.0055;
    const size_t before = s.positions.size();
    // Rings along the arch, 4 corners each: front-top, front-bottom, back-bottom, back-top.
    const uint32_t first = static_cast<uint32_t>(s.positions.size());
    for (int i = 0; i <= n; ++i) {
      const double t = -1.0 + 2.0 * i / n;
      const glm::dvec3 f(half_span * t, 0.0, z_front - 0.014 * t * t);
      const glm::dvec3 tangent = glm::normalize(glm::dvec3(half_span, 0.0, -0.028 * t));
      const glm::dvec3 out = glm::normalize(glm::cross(tangent, glm::dvec3(0, 1, 0)));
      // Slightly scalloped biting edge between teeth.
      const double edge = 0.0006 * std::abs(std::cos(kPi * t * 4.5));
      const glm::dvec3 back = f - out * thick;
      const double yb = y_bot + (y_top > y_bot ? edge : -edge);
      s.AddVertex({f.x, y_top, f.z}, {0.5, 0.5});
      s.AddVertex({f.x, yb, f.z}, {0.5, 0.5});
      s.AddVertex({back.x, yb, back.z}, {0.5, 0.5});
      s.AddVertex({back.x, y_top, back.z}, {0.5, 0.5});
    }
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 4; ++k) {
        const uint32_t a = first + 4 * i + k, b = first + 4 * i + (k + 1) % 4;
        const uint32_t c = first + 4 * (i + 1) + (k + 1) % 4, d = first + 4 * (i + 1) + k;
        // Order so normals face out of the tube for either arch.
        if (y_top > y_bot) {
          s.AddTriangle(a, b, c, kTeeth);
          s.AddTriangle(a, c, d, kTeeth);
        } else {
          s.AddTriangle(a, c, b, kTeeth);
          s.AddTriangle(a, d, c, kTeeth);
        }
      }
    return before;
  };
  add(teeth(my + 0.010, my - 0.0012, zf, 0.021), 0.0, 0);
  add(teeth(my - 0.011, my - 0.0006, zf - 0.0016, 0.0195), 1.0, 0);

  // Tongue: a flattened ellipsoid on the floor of the mouth.
  {
    const size_t before = s.positions.size();
    const glm::dvec3 c(0.0, my - 0.0135, zf - 0.034);
    const glm::dvec3 r(0.0185, 0.0065, 0.025);
    const int rings = 20, seg = 32;
    std::vector<int> mat(rings, kTongue);
    AddWrappedGrid(
        &s, rings, seg, false,
        [&](int i, int j) {
          const double th = kPi * (i + 0.5) / rings;  // from the tip (+Z) backwards
          const double ph = 2.0 * kPi * j / seg;
          return c + r * glm::dvec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                    std::cos(th));
        },
        mat);
    add(before, 1.0, 1);
  }
  // Cavity: the back of an ellipsoid, open towards the lips, seen from inside.
  {
    const size_t before = s.positions.size();
    const glm::dvec3 c(0.0, my - 0.006, 0.060);
    const glm::dvec3 r(0.034, 0.024, 0.034);
    const int rings = 22, seg = 40;
    std::vector<int> mat(rings, kMouthCavity);
    // Mirrored parametrisation (polar axis -Z): the default order faces inwards.
    AddWrappedGrid(
        &s, rings, seg, false,
        [&](int i, int j) {
          const double th = 0.02 + (100.0 * kPi / 180.0) * i / (rings - 1);  // from the back pole
          const double ph = 2.0 * kPi * j / seg;
          return c + r * glm::dvec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                    -std::cos(th));
        },
        mat);
    for (size_t v = before; v < s.positions.size(); ++v) {
      jaw.push_back(Smoothstep(0.006, -0.010, s.positions[v].y - c.y));
      tongue.push_back(0);
    }
  }

  const glm::dvec3 pivot = JawPivot();
  FinishSurface(&s, kArkitCount, [&](int coef) {
    std::vector<glm::dvec3> p = s.positions;
    for (size_t v = 0; v < p.size(); ++v) {
      const double wj = jaw[v];
      if (coef == kJawOpen) p[v] += wj * (RotX(p[v], pivot, kJawAngle) - p[v]);
      if (coef == kJawLeft) p[v].x += wj * 0.006;
      if (coef == kJawRight) p[v].x -= wj * 0.006;
      if (coef == kJawForward) p[v].z += wj * 0.005;
      if (coef == kTongueOut && tongue[v]) {
        // Forward and down; the tip stretches more than the root.
        const double tip = Smoothstep(-0.02, 0.02, p[v].z - (zf - 0.034));
        p[v] += glm::dvec3(0.0, 0.001 + 0.002 * tip, 0.020 + 0.014 * tip);
      }
    }
    return p;
  });
  return s;
}

Surface MakeEars(const HeadShape& head, const glm::dvec2& skin_uv) {
  const Identity& id = head.identity();
  Surface s;
  s.name = "ears";
  const int rings = 18, seg = 28;
  std::vector<int> mat(rings, kSkin);
  for (int sign : {-1, 1}) {
    const glm::dvec3 c(sign * (id.head_half_width * 0.955 + 0.004), -0.014, -0.006);
    const glm::dvec3 r(0.0075, 0.031, 0.0185);
    const uint32_t first = static_cast<uint32_t>(s.positions.size());
    AddWrappedGrid(
        &s, rings, seg, sign < 0,
        [&](int i, int j) {
          // Polar axis = +X (outwards); the outer face is dished (the concha).
          const double th = kPi * (i + 0.5) / rings;
          const double ph = 2.0 * kPi * j / seg;
          double lx = std::cos(th);
          const double rad = std::sin(th);
          if (lx > 0.0) lx *= 0.35 + 0.65 * rad * rad;
          glm::dvec3 q(sign * lx * r.x, rad * std::cos(ph) * r.y, rad * std::sin(ph) * r.z);
          // Lean back 12 degrees and flare the top away from the head.
          const double a = 0.21;
          q = glm::dvec3(q.x + sign * 0.12 * q.y, q.y * std::cos(a) + q.z * std::sin(a),
                         -q.y * std::sin(a) + q.z * std::cos(a));
          return c + q;
        },
        mat);
    for (uint32_t v = first; v < s.positions.size(); ++v) s.uvs[v] = skin_uv;
  }
  FinishSurface(&s, kArkitCount, [&](int) { return s.positions; });
  return s;
}

}  // namespace ae::assets
