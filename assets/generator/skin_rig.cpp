#include "assets/generator/skin_rig.h"

#include <algorithm>
#include <cmath>

#include "assets/arkit.h"
#include "assets/generator/sdf.h"

namespace ae::assets {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kAzimuthSteps = 300;                // even: the grid is mirror-symmetric
constexpr double kJawAngle = 16.0 * kPi / 180.0;  // jawOpen = 1

// Elevations, bottom to top: 0.0075 rad (about 0.7 mm at the face) over the
// face, 0.035 rad elsewhere.
std::vector<double> MakeElevations() {
  std::vector<double> el;
  double e = -kPi / 2 + 0.03;
  while (e < kPi / 2 - 0.03) {
    el.push_back(e);
    const double face = Smoothstep(-1.12, -0.97, e) * (1.0 - Smoothstep(0.5, 0.65, e));
    e += 0.035 + face * (0.0075 - 0.035);
  }
  return el;
}

int Nearest(const std::vector<double>& v, double x) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(v.size()); ++i)
    if (std::abs(v[i] - x) < std::abs(v[best] - x)) best = i;
  return best;
}

// Rotation about the X axis through `pivot` by `angle` (positive: +Z towards -Y).
glm::dvec3 RotateX(const glm::dvec3& p, const glm::dvec3& pivot, double angle) {
  const glm::dvec3 q = p - pivot;
  const double c = std::cos(angle), s = std::sin(angle);
  return pivot + glm::dvec3(q.x, c * q.y - s * q.z, s * q.y + c * q.z);
}

}  // namespace

SkinRig::SkinRig(const HeadShape& head) : head_(head), id_(head.identity()) {
  cols_ = kAzimuthSteps + 1;
  az_.resize(cols_);
  for (int i = 0; i < cols_; ++i) {
    const double s = 2.0 * i / kAzimuthSteps - 1.0;
    az_[i] = kPi * (0.4 * s + 0.6 * s * s * s);
  }
  az_[kAzimuthSteps / 2] = 0.0;
  el_ = MakeElevations();
  const int eye_row = Nearest(el_, 0.0);
  el_[eye_row] = 0.0;
  const double el_mouth = std::atan2(id_.mouth_y, head.lip_front_z() - 0.004);
  const int mouth_row = Nearest(el_, el_mouth);
  el_[mouth_row] = el_mouth;

  const int rows = static_cast<int>(el_.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols_; ++c) {
      VertexInfo vi;
      vi.row = r;
      vi.col = c;
      vi.az = az_[c];
      vi.el = el_[r];
      info_.push_back(vi);
      base_.push_back(head.March(vi.az, vi.el));
    }

  // Slit end columns: the grid columns nearest the mouth corners / canthi.
  const int mid = kAzimuthSteps / 2;
  auto column_at_x = [&](int row, double x) {
    int best = mid;
    for (int c = mid; c < cols_ && base_[GridVertex(row, c)].z > 0.0; ++c)  // front half only
      if (std::abs(base_[GridVertex(row, c)].x - x) < std::abs(base_[GridVertex(row, best)].x - x))
        best = c;
    return best;
  };
  const int mc = column_at_x(mouth_row, id_.mouth_half_width);
  mouth_.row = mouth_row;
  mouth_.c0 = kAzimuthSteps - mc;
  mouth_.c1 = mc;
  mouth_hw_ = base_[GridVertex(mouth_row, mc)].x;
  const int en = column_at_x(eye_row, id_.eye_x - id_.eye_half_width);
  const int ex = column_at_x(eye_row, id_.eye_x + id_.eye_half_width);
  x_en_ = base_[GridVertex(eye_row, en)].x;
  x_ex_ = base_[GridVertex(eye_row, ex)].x;
  eye_[0].row = eye_[1].row = eye_row;
  eye_[1].c0 = en;
  eye_[1].c1 = ex;
  eye_[0].c0 = kAzimuthSteps - ex;
  eye_[0].c1 = kAzimuthSteps - en;

  // Vertices: the grid, then the lower copies of the slit interiors, then poles.
  Surface& s = surface_;
  s.name = "head";
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols_; ++c) {
      const uint32_t v =
          s.AddVertex(base_[GridVertex(r, c)],
                      {static_cast<double>(c) / kAzimuthSteps, 1.0 - (r + 1.0) / (rows + 1.0)});
      if (c == cols_ - 1) s.weld[v] = GridVertex(r, 0);
    }
  for (Slit* slit : {&mouth_, &eye_[0], &eye_[1]}) {
    for (int c = slit->c0; c <= slit->c1; ++c) {
      const uint32_t g = GridVertex(slit->row, c);
      slit->upper.push_back(g);
      if (c == slit->c0 || c == slit->c1) {
        slit->lower.push_back(g);
        continue;
      }
      const uint32_t v = s.AddVertex(base_[g], s.uvs[g]);
      VertexInfo vi = info_[g];
      vi.side = -1;
      info_.push_back(vi);
      base_.push_back(base_[g]);
      slit->lower.push_back(v);
    }
  }
  const uint32_t bottom = s.AddVertex(head.March(0.0, -kPi / 2), {0.5, 1.0});
  info_.push_back({-1, 0, 0, 0.0, -kPi / 2});
  base_.push_back(s.positions[bottom]);
  const uint32_t top = s.AddVertex(head.March(0.0, kPi / 2), {0.5, 0.0});
  info_.push_back({rows, 0, 0, 0.0, kPi / 2});
  base_.push_back(s.positions[top]);

  auto lower_copy = [&](int row, int col) -> uint32_t {
    for (const Slit* slit : {&mouth_, &eye_[0], &eye_[1]})
      if (row == slit->row && col >= slit->c0 && col <= slit->c1)
        return slit->lower[col - slit->c0];
    return GridVertex(row, col);
  };
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c < kAzimuthSteps; ++c) {
      const uint32_t v00 = GridVertex(r, c), v01 = GridVertex(r, c + 1);
      const uint32_t v10 = lower_copy(r + 1, c), v11 = lower_copy(r + 1, c + 1);
      // Lip material: triangle centroid inside the vermilion outline.
      const glm::dvec3 ctr = 0.25 * (base_[v00] + base_[v01] + base_[v10] + base_[v11]);
      const double sy = 0.5 * (seam_y(c) + seam_y(c + 1));
      const bool above = r >= mouth_row;
      const double v = ctr.y - sy;
      bool lip = ctr.z > 0.05 && std::abs(ctr.x) < mouth_hw_;
      if (lip) lip = above ? v <= UpperLipHeight(ctr.x) : -v <= LowerLipHeight(ctr.x);
      const int m = lip ? kLips : kSkin;
      // Diagonals mirror at the midline so creases shade the same on both sides.
      if (c >= kAzimuthSteps / 2) {
        s.AddTriangle(v00, v01, v11, m);
        s.AddTriangle(v00, v11, v10, m);
      } else {
        s.AddTriangle(v00, v01, v10, m);
        s.AddTriangle(v01, v11, v10, m);
      }
    }
  for (int c = 0; c < kAzimuthSteps; ++c) {
    s.AddTriangle(bottom, GridVertex(0, c + 1), GridVertex(0, c), kSkin);
    s.AddTriangle(GridVertex(rows - 1, c), GridVertex(rows - 1, c + 1), top, kSkin);
  }

  const double zero[kArkitCount] = {};
  neutral_ = Posed(zero);
  s.positions = neutral_;
}

double SkinRig::UpperLipHeight(double x) const {
  const double t = x / mouth_hw_;
  if (std::abs(t) >= 1.0) return 0.0;
  // Cupid's bow: a dip at the philtrum between two peaks.
  return id_.upper_lip_height * std::pow(1.0 - t * t, 0.45) * (1.0 - 0.2 * Gauss(x, 0.0035)) *
         (1.0 + 0.08 * Gauss(std::abs(x) - 0.006, 0.004));
}

double SkinRig::LowerLipHeight(double x) const {
  const double t = x / mouth_hw_;
  if (std::abs(t) >= 1.0) return 0.0;
  return id_.lower_lip_height * std::pow(1.0 - t * t, 0.6);
}

glm::dvec3 SkinRig::BaseAtUv(double u, double v) const {
  const int rows = static_cast<int>(el_.size());
  const double cf = std::clamp(u, 0.0, 1.0) * kAzimuthSteps;
  const double rf = std::clamp((1.0 - v) * (rows + 1.0) - 1.0, 0.0, rows - 1.0);
  const int c = std::min(static_cast<int>(cf), kAzimuthSteps - 1);
  const int r = std::min(static_cast<int>(rf), rows - 2);
  const double fc = cf - c, fr = rf - r;
  const glm::dvec3 a = glm::mix(base_[GridVertex(r, c)], base_[GridVertex(r, c + 1)], fc);
  const glm::dvec3 b = glm::mix(base_[GridVertex(r + 1, c)], base_[GridVertex(r + 1, c + 1)], fc);
  return glm::mix(a, b, fr);
}

std::vector<glm::dvec3> SkinRig::Posed(const double* w) const {
  std::vector<glm::dvec3> out(info_.size());
  for (size_t v = 0; v < info_.size(); ++v) out[v] = Position(static_cast<uint32_t>(v), w);
  return out;
}

glm::dvec3 SkinRig::Position(uint32_t vid, const double* w) const {
  const VertexInfo& vi = info_[vid];
  const glm::dvec3& b = base_[vid];
  const double x = b.x, y = b.y, ax = std::abs(x);
  const double rho = std::max(glm::length(b), 0.01);
  const bool on_face = b.z > 0.03 && vi.row >= 0 && vi.row < static_cast<int>(el_.size());
  const double front = Smoothstep(0.015, 0.045, b.z);
  const int sgn = x >= 0.0 ? 1 : -1;  // +1 = subject's left
  auto W = [&](int left_index, int right_index) {
    return sgn > 0 ? w[left_index] : w[right_index];
  };

  double d_el = 0.0, d_az = 0.0, d_rad = 0.0;

  // --- Eyelids: neutral opening plus blink, squint, wide and gaze follow.
  const double t = (ax - x_en_) / (x_ex_ - x_en_);
  if (on_face && t > 0.0 && t < 1.0 && std::abs(y) < 0.02) {
    const double su = std::sin(kPi * std::pow(t, 0.85));
    const double sl = std::sin(kPi * std::pow(t, 1.1));
    const bool upper = vi.row > eye_[0].row || (vi.row == eye_[0].row && vi.side != -1);
    const double blink = W(kEyeBlinkLeft, kEyeBlinkRight);
    const double squint = W(kEyeSquintLeft, kEyeSquintRight);
    const double wide = W(kEyeWideLeft, kEyeWideRight);
    const double up = W(kEyeLookUpLeft, kEyeLookUpRight);
    const double down = W(kEyeLookDownLeft, kEyeLookDownRight);
    const double in = W(kEyeLookInLeft, kEyeLookInRight);
    const double out = W(kEyeLookOutLeft, kEyeLookOutRight);
    const double cheek = W(kCheekSquintLeft, kCheekSquintRight);
    const double au = id_.eye_open_up * su, al = id_.eye_open_down * sl;
    double m, g;
    if (upper) {
      g = 1.0 - Smoothstep(0.0, 0.013, y);
      // Closed: the upper margin 0.8 mm below the lower one, and in front of it.
      m = au - blink * (au + al + 0.0008 * std::sqrt(sl)) + wide * 0.0025 * su -
          squint * 0.0009 * su + up * 0.0015 * su - down * 0.0028 * su;
      d_rad += blink * 0.0007 * g * std::sqrt(su);
    } else {
      g = 1.0 - Smoothstep(0.0, 0.010, -y);
      m = -al + squint * 0.0022 * sl + cheek * 0.0010 * sl - wide * 0.0008 * sl -
          down * 0.0006 * sl + up * 0.0004 * sl;
    }
    d_el += m * g / rho;
    // Gaze in/out drags the lids sideways a little; "in" is towards the nose.
    d_az += (out - in) * sgn * 0.0009 * g * std::sin(kPi * t) / rho;
  }

  // --- Brows and forehead (shifts along the surface).
  if (on_face && y > 0.0) {
    const double tb = std::clamp((ax - 0.010) / 0.045, 0.0, 1.0);
    const double yb = id_.brow_y + 0.004 * std::sin(kPi * tb);
    const double dy = y - yb;
    const double vert =
        dy > 0.0 ? 1.0 - Smoothstep(0.006, 0.040, dy) : 1.0 - Smoothstep(0.004, 0.0145, -dy);
    const double along = Smoothstep(0.002, 0.012, ax) * (1.0 - Smoothstep(0.052, 0.066, ax));
    const double inner = Gauss(ax - 0.016, 0.010);
    const double outer = Gauss(ax - 0.046, 0.011);
    const double down = W(kBrowDownLeft, kBrowDownRight);
    const double outer_up = W(kBrowOuterUpLeft, kBrowOuterUpRight);
    const double sneer = W(kNoseSneerLeft, kNoseSneerRight);
    d_el += vert * along *
            (w[kBrowInnerUp] * 0.0065 * inner + outer_up * 0.0055 * outer -
             down * 0.0045 * (0.5 + 0.5 * inner) - sneer * 0.0012 * inner) /
            rho;
    d_az -= vert * along * down * sgn * 0.0018 * inner / rho;
  }

  // --- Cheek squint and nose sneer lift the skin below the eye / beside the nose.
  if (on_face) {
    const double cheek = W(kCheekSquintLeft, kCheekSquintRight);
    const double sneer = W(kNoseSneerLeft, kNoseSneerRight);
    const double below_eye = y < 0.0 ? 1.0 - Smoothstep(0.0, 0.004, -y) : 1.0;  // keep the slit
    d_el +=
        (cheek * 0.0032 * Gauss(ax - id_.eye_x, 0.016) * Gauss(y + 0.024, 0.012) *
             (1.0 - below_eye) +
         sneer * 0.0030 * Gauss(ax - 0.012, 0.008) * Gauss(y - id_.subnasale_y - 0.016, 0.012)) /
        rho;
  }

  glm::dvec3 p = d_el == 0.0 && d_az == 0.0 ? b : head_.March(vi.az + d_az, vi.el + d_el);
  if (d_rad != 0.0) p += glm::normalize(p) * d_rad;

  // --- Mouth and jaw displacements (functions of the base point).
  const double hw = mouth_hw_;
  const double u = x / hw, au = std::abs(u);
  const double v = vi.row >= 0 && vi.row < static_cast<int>(el_.size()) ? y - seam_y(vi.col) : -1.0;
  const bool lower = vi.row < mouth_.row || (vi.row == mouth_.row && vi.side == -1);
  const bool in_mouth = au < 1.0;

  // Jaw weight: 1 on the chin and lower lip, tapering to 0.25 at the corners,
  // 0 on the upper lip; the seam is the only discontinuity.
  const double corner = au < 1.0 ? 0.25 : 0.25 * (1.0 - Smoothstep(1.0, 1.8, au));
  const double wl = au < 1.0 ? 1.0 - 0.75 * Smoothstep(0.35, 1.0, au) : corner;
  const double wu = au < 1.0 ? 0.25 * Smoothstep(0.55, 1.0, au) : corner;
  double wj =
      lower ? wl + (1.0 - wl) * Smoothstep(0.0, 0.02, -v) : wu * (1.0 - Smoothstep(0.0, 0.016, v));
  const double jaw_mask =
      (1.0 - Smoothstep(id_.jaw_half_width * 0.9, id_.jaw_half_width * 1.45, ax)) *
      Smoothstep(-0.02, 0.035, b.z) * Smoothstep(id_.menton_y - 0.05, id_.menton_y - 0.015, y);
  wj *= jaw_mask;
  const double wu_m = wu * jaw_mask;
  const glm::dvec3 pivot(0.0, -0.012, -0.008);
  glm::dvec3 d(0.0);
  const glm::dvec3 open = RotateX(p, pivot, kJawAngle) - p;
  d += w[kJawOpen] * wj * open;
  if (lower && in_mouth)
    d -= w[kMouthClose] * w[kJawOpen] * MouthCloseProfile(vid) * (wj - wu_m) * open;
  d += wj * glm::dvec3((w[kJawLeft] - w[kJawRight]) * 0.006, 0.0, w[kJawForward] * 0.005);

  if (front > 0.0) {
    const double mr = front * Gauss(x, 0.034) * Gauss(v, v < 0 ? 0.03 : 0.024);
    const double lip_band = front * Gauss(x, hw * 0.8) * Gauss(v, 0.011);
    const double seam_band =
        front * (in_mouth ? std::pow(1.0 - u * u, 0.7) : 0.0) * Gauss(v, 0.007);
    const double side_l = Smoothstep(-0.008, 0.008, x), side_r = 1.0 - side_l;
    const glm::dvec3 n = glm::normalize(p);
    // Funnel: lips forward, corners in, the centre parts.
    d += w[kMouthFunnel] * (glm::dvec3(-0.2 * x * mr, 0.0, 0.006 * lip_band) +
                            glm::dvec3(0.0, (lower ? -0.0035 : 0.0022) * seam_band, 0.0));
    d += w[kMouthPucker] * glm::dvec3(-0.32 * x * mr, 0.0, 0.009 * lip_band + 0.003 * mr);
    d += (w[kMouthLeft] - w[kMouthRight]) * glm::dvec3(0.008 * mr, 0.0, 0.0);
    for (int side : {1, -1}) {
      const double cx = side * hw;
      const double cb = front * Gauss(x - cx, 0.018) * Gauss(v, 0.016);  // around the corner
      const double cs = front * Gauss(x - cx, 0.010) * Gauss(v, 0.009);  // at the corner
      const double ck =
          front * Gauss(x - side * (hw + 0.010), 0.014) * Gauss(v - 0.022, 0.014);  // cheek
      const double smile = side > 0 ? w[kMouthSmileLeft] : w[kMouthSmileRight];
      const double frown = side > 0 ? w[kMouthFrownLeft] : w[kMouthFrownRight];
      const double dimple = side > 0 ? w[kMouthDimpleLeft] : w[kMouthDimpleRight];
      const double stretch = side > 0 ? w[kMouthStretchLeft] : w[kMouthStretchRight];
      const double sx = side;
      d += smile *
           (cb * glm::dvec3(sx * 0.004, 0.0065, -0.002) + ck * glm::dvec3(0.0, 0.003, 0.002));
      d += frown * cb * glm::dvec3(sx * 0.001, -0.0055, 0.0);
      d += dimple * cs * glm::dvec3(sx * 0.003, 0.0, -0.003);
      d += stretch * cb * glm::dvec3(sx * 0.006, -0.002, -0.001);
    }
    // Rolls: the lip turns in around the (fixed) seam.
    const double lip_l = front * Gauss(x, hw * 0.85) * (lower ? Gauss(v + 0.006, 0.008) : 0.0);
    const double lip_u = front * Gauss(x, hw * 0.85) * (!lower ? Gauss(v - 0.005, 0.007) : 0.0);
    const double away = 1.0 - Gauss(v, 0.003);
    d += w[kMouthRollLower] * lip_l * glm::dvec3(0.0, -0.45 * v, -0.0025 * away);
    d += w[kMouthRollUpper] * lip_u * glm::dvec3(0.0, -0.45 * v, -0.0025 * away);
    d += w[kMouthShrugLower] * front * Gauss(x, 0.026) * Gauss(v + 0.012, 0.014) *
         glm::dvec3(0.0, 0.003, 0.003);
    d += w[kMouthShrugUpper] * front * Gauss(x, 0.026) * Gauss(v - 0.008, 0.012) *
         glm::dvec3(0.0, 0.003, 0.001);
    // Press: lips thin towards the seam.
    const double press = w[kMouthPressLeft] * side_l + w[kMouthPressRight] * side_r;
    d += press * front * Gauss(x, hw * 0.9) * Gauss(v, 0.012) * glm::dvec3(0.0, -0.4 * v, -0.001);
    // Lower down / upper up: one side of the seam only, so the lips part.
    const double lower_down = w[kMouthLowerDownLeft] * side_l + w[kMouthLowerDownRight] * side_r;
    const double upper_up = w[kMouthUpperUpLeft] * side_l + w[kMouthUpperUpRight] * side_r;
    const double part = front * (in_mouth ? std::pow(1.0 - u * u, 0.7) : 0.0);
    if (lower)
      d += lower_down * part * Gauss(v, 0.013) * glm::dvec3(0.0, -0.0055, 0.0005);
    else
      d += upper_up * part * Gauss(v, 0.011) * glm::dvec3(0.0, 0.0045, 0.001);
    // Cheek puff along the surface normal; tongueOut pushes the lower lip.
    const double puff = front * (Gauss(x - 0.040, 0.017) + Gauss(x + 0.040, 0.017)) *
                        Gauss(y - id_.mouth_y - 0.010, 0.018);
    d += w[kCheekPuff] * (0.008 * puff * n + glm::dvec3(0.0, 0.0, 0.002 * mr));
    if (lower) d += w[kTongueOut] * part * Gauss(v, 0.010) * glm::dvec3(0.0, -0.0015, 0.0015);
    const double sneer_l = w[kNoseSneerLeft] * side_l + w[kNoseSneerRight] * side_r;
    d += sneer_l * front * Gauss(ax - 0.013, 0.008) * Gauss(y - id_.subnasale_y - 0.006, 0.008) *
         glm::dvec3(sgn * 0.0008, 0.0018, 0.0008);
  }
  return p + d;
}

double SkinRig::MouthCloseProfile(uint32_t vid) const {
  const VertexInfo& vi = info_[vid];
  if (vi.row < 0 || vi.row >= static_cast<int>(el_.size())) return 0.0;
  const bool lower = vi.row < mouth_.row || (vi.row == mouth_.row && vi.side == -1);
  if (!lower || std::abs(base_[vid].x / mouth_hw_) >= 1.0) return 0.0;
  const double v = base_[vid].y - seam_y(vi.col);
  return 1.0 - Smoothstep(0.0, 0.7 * id_.lower_lip_height + 0.004, -v);
}

Surface SkinRig::Build() {
  Surface s = surface_;
  FinishSurface(&s, kArkitCount, [&](int c) {
    double w[kArkitCount] = {};
    if (c == kMouthClose) {
      // The ARKit corrective: (jawOpen + mouthClose) - jawOpen.
      w[kJawOpen] = 1.0;
      const std::vector<glm::dvec3> open = Posed(w);
      w[kMouthClose] = 1.0;
      std::vector<glm::dvec3> closed = Posed(w);
      for (size_t i = 0; i < closed.size(); ++i) closed[i] = neutral_[i] + (closed[i] - open[i]);
      return closed;
    }
    w[c] = 1.0;
    return Posed(w);
  });
  return s;
}

}  // namespace ae::assets
