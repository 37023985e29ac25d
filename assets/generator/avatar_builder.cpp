#include "assets/generator/avatar_builder.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "assets/generator/landmark_scheme.h"
#include "assets/generator/parts.h"

namespace ae::assets {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Lip contact seal / open gaps (metres), measured on the built-ins: see
// decoder/README.md "Lip contact".
constexpr double kLipSealGap = 0.0025;
constexpr double kLipOpenGap = 0.005;

// Rotation taking local -Z to `dir`.
glm::dquat AimNegZ(const glm::dvec3& dir) {
  const glm::dvec3 a(0, 0, -1), b = glm::normalize(dir);
  const glm::dvec3 axis = glm::cross(a, b);
  return glm::normalize(glm::dquat(1.0 + glm::dot(a, b), axis.x, axis.y, axis.z));
}

class Placer {
 public:
  explicit Placer(const BuiltAvatar& a) : a_(a), skin_(a.surfaces[0]), rig_(*a.skin) {
    first_triangle_.assign(skin_.positions.size(), kNone);
    for (size_t t = 0; t < skin_.triangle_count(); ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = skin_.indices[3 * t + k];
        if (first_triangle_[v] == kNone) first_triangle_[v] = static_cast<uint32_t>(t);
      }
  }

  // Anchor exactly on a skin vertex.
  Anchor AtVertex(uint32_t v) const {
    Anchor an;
    an.surface = 0;
    an.triangle = first_triangle_[v];
    if (an.triangle == kNone) throw std::logic_error("landmark vertex without triangle");
    for (int k = 0; k < 3; ++k)
      an.barycentric[k] = skin_.indices[3 * an.triangle + k] == v ? 1.0 : 0.0;
    return an;
  }

  // The grid vertex farthest along the ray (cx, cy) + s (dx, dy) among the
  // camera-facing ones within 1.5 mm of the ray: the face outline there.
  uint32_t Extreme(double cx, double cy, double dx, double dy) const {
    uint32_t best = 0;
    double best_s = -1.0;
    for (int r = 0; r < rig_.rows(); ++r)
      for (int c = 0; c < rig_.columns() - 1; ++c) {
        const uint32_t v = rig_.GridVertex(r, c);
        const glm::dvec3& p = skin_.positions[v];
        if (p.z < 0.0 || skin_.normals[v].z < 0.18) continue;
        // Stay on the face: above an ellipse through the chin (not the neck).
        const double ex = std::min(std::abs(p.x) / a_.identity.face_half_width, 1.0);
        if (p.y < -0.004 - (-0.004 - a_.identity.menton_y + 0.008) * std::sqrt(1.0 - ex * ex))
          continue;
        const double s = (p.x - cx) * dx + (p.y - cy) * dy;
        const double off = std::abs((p.x - cx) * dy - (p.y - cy) * dx);
        if (off < 0.0015 && s > best_s) {
          best_s = s;
          best = v;
        }
      }
    return best;
  }

  // The front-most grid vertex seen at face point (x, y): among the vertices
  // within 1.2 mm (in x, y) of it, the largest z; else the nearest.
  uint32_t Visible(double x, double y) const {
    uint32_t best = 0, nearest = 0;
    double best_z = -1e9, nearest_d = 1e9;
    for (int r = 0; r < rig_.rows(); ++r)
      for (int c = 0; c < rig_.columns() - 1; ++c) {
        const uint32_t v = rig_.GridVertex(r, c);
        const glm::dvec3& p = skin_.positions[v];
        if (p.z < 0.02 || skin_.normals[v].z < 0.2) continue;
        const double d = std::hypot(p.x - x, p.y - y);
        if (d < nearest_d) {
          nearest_d = d;
          nearest = v;
        }
        if (d < 0.0012 && p.z > best_z) {
          best_z = p.z;
          best = v;
        }
      }
    return best_z > -1e9 ? best : nearest;
  }

 private:
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  const BuiltAvatar& a_;
  const Surface& skin_;
  const SkinRig& rig_;
  std::vector<uint32_t> first_triangle_;
};

std::vector<Anchor> PlaceLandmarks(const BuiltAvatar& a) {
  const Identity& id = a.identity;
  const SkinRig& rig = *a.skin;
  const Placer pl(a);
  std::vector<Anchor> out;
  auto vis = [&](double x, double y) { out.push_back(pl.AtVertex(pl.Visible(x, y))); };
  auto at = [&](uint32_t v) { out.push_back(pl.AtVertex(v)); };

  // Jaw contour: the edge of the visible face, from the right side at eye
  // level, under the chin, to the left side (rays from a point between the eyes).
  for (int k = 0; k < 17; ++k) {
    const double t = kPi * k / 16.0;
    out.push_back(pl.AtVertex(pl.Extreme(0.0, -0.004, -std::cos(t), -std::sin(t))));
  }
  // Brows: the painted brow centre line (same arch as the rig's brow masks).
  auto brow_y = [&](double ax) {
    const double tb = std::clamp((ax - 0.010) / 0.045, 0.0, 1.0);
    return id.brow_y + 0.004 * std::sin(kPi * tb);
  };
  for (int k = 0; k < 9; ++k) {
    const double ax = 0.056 - 0.042 * k / 8.0;
    vis(-ax, brow_y(ax));
  }
  for (int k = 0; k < 9; ++k) {
    const double ax = 0.014 + 0.042 * k / 8.0;
    vis(ax, brow_y(ax));
  }
  // Eyes: the lid margins (slit vertices), corners shared.
  for (int sign : {-1, 1}) {
    const Slit& s = rig.eye(sign);
    const int n = s.c1 - s.c0;
    auto col = [&](double f) { return static_cast<int>(std::lround(f * n)); };
    const double fr[4] = {0.2, 0.4, 0.6, 0.8};
    at(s.upper[0]);
    for (double f : fr) at(s.upper[col(f)]);
    at(s.upper[n]);
    for (int k = 3; k >= 0; --k) at(s.lower[col(fr[k])]);
  }
  // Nose.
  {
    const double tip_y = id.subnasale_y + 0.007;
    for (int k = 0; k < 5; ++k) vis(0.0, 0.008 + (tip_y + 0.009 - 0.008) * k / 4.0);
    vis(0.0, tip_y);
    vis(-id.nose_half_width * 0.97, id.subnasale_y + 0.0045);
    vis(id.nose_half_width * 0.97, id.subnasale_y + 0.0045);
    for (int k = 0; k < 5; ++k) {
      const double x = (-1.0 + 0.5 * k) * id.nose_half_width * 0.62;
      vis(x, id.subnasale_y + (k == 2 ? 0.0 : 0.0016));
    }
  }
  // Mouth.
  {
    const Slit& s = rig.mouth();
    const double hw = rig.mouth_half_width();
    const double fx[7] = {-0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75};
    auto seam_col = [&](double x) {
      int best = s.c0;
      for (int c = s.c0; c <= s.c1; ++c)
        if (std::abs(rig.Base(s.upper[c - s.c0]).x - x) <
            std::abs(rig.Base(s.upper[best - s.c0]).x - x))
          best = c;
      return best - s.c0;
    };
    const double sy = rig.seam_y(rig.columns() / 2);
    vis(-hw - 0.0015, sy);
    for (double f : fx) vis(f * hw, rig.seam_y(rig.columns() / 2) + rig.UpperLipHeight(f * hw));
    vis(hw + 0.0015, sy);
    for (int k = 6; k >= 0; --k) vis(fx[k] * hw, sy - rig.LowerLipHeight(fx[k] * hw));
    at(s.upper.front());
    for (double f : fx) at(s.upper[seam_col(f * hw)]);
    at(s.upper.back());
    for (int k = 6; k >= 0; --k) at(s.lower[seam_col(fx[k] * hw)]);
  }
  const auto& scheme = LandmarkScheme();
  if (out.size() != scheme.size()) throw std::logic_error("landmark count != scheme");
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].name = scheme[i].name;
    out[i].region = scheme[i].region;
  }
  return out;
}

// The 68 iBUG 300-W points on the curves PlaceLandmarks uses: the same jaw
// rays (17, the iBUG count), 5 points per brow on the brow centre line (ends
// as ours), the bridge from the nasion to the tip (4) and the 5 nose-base
// points as ours, 6 per eye on the lid margins (corners, the upper and lower
// margins at 1/3 and 2/3 of the slit), the outer lip at 0, +-0.3 and +-0.6 of
// the mouth half-width plus the corners (12) and the inner lip (seam) at 0
// and +-0.5 plus the corners (8), so (61, 67), (62, 66), (63, 65) share x.
std::vector<Anchor> PlaceIbugLandmarks(const BuiltAvatar& a) {
  const Identity& id = a.identity;
  const SkinRig& rig = *a.skin;
  const Placer pl(a);
  std::vector<Anchor> out;
  auto vis = [&](double x, double y) { out.push_back(pl.AtVertex(pl.Visible(x, y))); };
  auto at = [&](uint32_t v) { out.push_back(pl.AtVertex(v)); };

  for (int k = 0; k < 17; ++k) {
    const double t = kPi * k / 16.0;
    out.push_back(pl.AtVertex(pl.Extreme(0.0, -0.004, -std::cos(t), -std::sin(t))));
  }
  auto brow_y = [&](double ax) {
    const double tb = std::clamp((ax - 0.010) / 0.045, 0.0, 1.0);
    return id.brow_y + 0.004 * std::sin(kPi * tb);
  };
  for (int k = 0; k < 5; ++k) {
    const double ax = 0.056 - 0.042 * k / 4.0;
    vis(-ax, brow_y(ax));
  }
  for (int k = 0; k < 5; ++k) {
    const double ax = 0.014 + 0.042 * k / 4.0;
    vis(ax, brow_y(ax));
  }
  const double tip_y = id.subnasale_y + 0.007;
  for (int k = 0; k < 4; ++k) vis(0.0, 0.008 + (tip_y - 0.008) * k / 3.0);
  for (int k = 0; k < 5; ++k) {
    const double x = (-1.0 + 0.5 * k) * id.nose_half_width * 0.62;
    vis(x, id.subnasale_y + (k == 2 ? 0.0 : 0.0016));
  }
  // Eyes: the right eye's slit runs outer -> inner (image left to right), the
  // left eye's inner -> outer, as iBUG's 36-41 and 42-47 do.
  for (int sign : {-1, 1}) {
    const Slit& s = rig.eye(sign);
    const int n = s.c1 - s.c0;
    auto col = [&](double f) { return static_cast<int>(std::lround(f * n)); };
    at(s.upper[0]);
    at(s.upper[col(1.0 / 3.0)]);
    at(s.upper[col(2.0 / 3.0)]);
    at(s.upper[n]);
    at(s.lower[col(2.0 / 3.0)]);
    at(s.lower[col(1.0 / 3.0)]);
  }
  {
    const Slit& s = rig.mouth();
    const double hw = rig.mouth_half_width();
    const double fo[5] = {-0.6, -0.3, 0.0, 0.3, 0.6};
    const double fi[3] = {-0.5, 0.0, 0.5};
    auto seam_col = [&](double x) {
      int best = s.c0;
      for (int c = s.c0; c <= s.c1; ++c)
        if (std::abs(rig.Base(s.upper[c - s.c0]).x - x) <
            std::abs(rig.Base(s.upper[best - s.c0]).x - x))
          best = c;
      return best - s.c0;
    };
    const double sy = rig.seam_y(rig.columns() / 2);
    vis(-hw - 0.0015, sy);
    for (double f : fo) vis(f * hw, sy + rig.UpperLipHeight(f * hw));
    vis(hw + 0.0015, sy);
    for (int k = 4; k >= 0; --k) vis(fo[k] * hw, sy - rig.LowerLipHeight(fo[k] * hw));
    at(s.upper.front());
    for (double f : fi) at(s.upper[seam_col(f * hw)]);
    at(s.upper.back());
    for (int k = 2; k >= 0; --k) at(s.lower[seam_col(fi[k] * hw)]);
  }
  const auto& scheme = IbugScheme();
  if (out.size() != scheme.size()) throw std::logic_error("iBUG landmark count != scheme");
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].name = scheme[i].name;
    out[i].region = scheme[i].region;
  }
  return out;
}

// Lip contact on the mouth slit: one pair per interior seam column (upper =
// grid vertex, lower = its copy; the shared corner vertices never part). Each
// pair moves the grid rows of its own column: above the seam (upper side)
// with a Gaussian falloff of the rest distance from the seam vertex (sigma
// kSigma, truncated below kTruncate), below it (lower side) by the rig's
// mouthClose profile, so the lower lip seals and un-crosses as the rig's own
// closing shape moves it (a narrower falloff leaves the rows below the seam
// of a lower lip pushed through by mouthClose alone inside the upper lip).
LipSeam MakeLipSeam(const SkinRig& rig) {
  constexpr double kSigma = 0.003;  // metres
  constexpr double kTruncate = 1e-3;
  const Slit& s = rig.mouth();
  LipSeam seam;
  // The seam rows are one grid row (constant elevation) and the lips part
  // along +Y (jawOpen, mouthLowerDown, mouthUpperUp), so the opening
  // direction at rest is +Y.
  seam.direction = {0.0, 1.0, 0.0};
  seam.seal_gap = kLipSealGap;
  seam.open_gap = kLipOpenGap;
  for (int c = s.c0 + 1; c < s.c1; ++c) {
    const int pair = static_cast<int>(seam.pairs.size());
    const uint32_t up = s.upper[c - s.c0], lo = s.lower[c - s.c0];
    seam.pairs.push_back({up, lo});
    const glm::dvec3 at = rig.Base(up);
    seam.influence.push_back({up, pair, 0, 1.0});
    seam.influence.push_back({lo, pair, 1, 1.0});
    for (int r = s.row + 1; r < rig.rows(); ++r) {
      const uint32_t v = rig.GridVertex(r, c);
      const double d = glm::length(rig.Base(v) - at);
      const double w = std::exp(-0.5 * d * d / (kSigma * kSigma));
      if (w < kTruncate) break;
      seam.influence.push_back({v, pair, 0, w});
    }
    for (int r = s.row - 1; r >= 0; --r) {
      const uint32_t v = rig.GridVertex(r, c);
      const double w = rig.MouthCloseProfile(v);
      if (w < kTruncate) break;
      seam.influence.push_back({v, pair, 1, w});
    }
  }
  return seam;
}

}  // namespace

BuiltAvatar BuildAvatar(const Identity& id) {
  BuiltAvatar a;
  a.identity = id;
  a.head = std::make_unique<HeadShape>(id);
  a.skin = std::make_unique<SkinRig>(*a.head);
  a.surfaces.push_back(a.skin->Build());
  a.surfaces.push_back(MakeEyes(*a.head));
  a.surfaces.push_back(MakeMouthInterior(*a.head, *a.skin));
  // Ears take the texel of the cheek in front of them (plain skin).
  const uint32_t cheek = a.skin->GridVertex(a.skin->eye(1).row - 8, a.skin->columns() * 3 / 4 - 12);
  a.surfaces.push_back(MakeEars(*a.head, a.surfaces[0].uvs[cheek]));
  a.landmarks = PlaceLandmarks(a);
  a.ibug_landmarks = PlaceIbugLandmarks(a);
  a.lip_seam = MakeLipSeam(*a.skin);

  // Camera: frontal, slightly above eye height, looking slightly down at the
  // face centre; the head fills most of a 960x640 frame.
  const glm::dvec3 target(0.0, -0.036, 0.05);
  const glm::dvec3 eye(0.0, 0.030, 0.60);
  const glm::dvec3 f = glm::normalize(target - eye);
  const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(0, 1, 0)));
  const glm::dvec3 u = glm::cross(r, f);
  a.camera.translation = eye;
  a.camera.rotation = glm::normalize(glm::quat_cast(glm::dmat3(r, u, -f)));
  a.yfov = 2.0 * std::atan(0.104 / glm::length(target - eye));

  // Soft frontal key from above the camera's left, fill from the right.
  BuiltLight key;
  key.name = "key";
  key.pose.rotation = AimNegZ({0.30, -0.38, -0.87});
  key.pose.translation = {-0.4, 0.5, 1.0};
  key.intensity = 0.62;
  key.color = {1.0, 0.97, 0.93};
  BuiltLight fill;
  fill.name = "fill";
  fill.pose.rotation = AimNegZ({-0.50, -0.10, -0.86});
  fill.pose.translation = {0.6, 0.1, 1.0};
  fill.intensity = 0.26;
  fill.color = {0.93, 0.96, 1.0};
  a.lights = {key, fill};
  return a;
}

}  // namespace ae::assets
