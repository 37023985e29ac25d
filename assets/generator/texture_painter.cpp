#include "assets/generator/texture_painter.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>

#include <OpenImageIO/imageio.h>

#include "assets/arkit.h"
#include "assets/generator/sdf.h"
#include "decoder/error.h"

namespace ae::assets {
namespace {

constexpr double kPi = 3.14159265358979323846;

uint32_t Hash(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B1u;
  h ^= static_cast<uint32_t>(x) * 0x85EBCA77u;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<uint32_t>(y) * 0xC2B2AE3Du;
  h = (h << 17) | (h >> 15);
  h ^= static_cast<uint32_t>(z) * 0x27D4EB2Fu;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}

// Smooth value noise in [0, 1) on a lattice of `cell` metres.
double Noise(const glm::dvec3& p, double cell, uint32_t seed) {
  const glm::dvec3 q = p / cell;
  const glm::dvec3 f = glm::floor(q);
  const glm::dvec3 t = q - f;
  const glm::dvec3 s = t * t * (3.0 - 2.0 * t);
  const int32_t x = static_cast<int32_t>(f.x), y = static_cast<int32_t>(f.y),
                z = static_cast<int32_t>(f.z);
  double c[2][2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) c[i][j][k] = Hash(x + i, y + j, z + k, seed) / 4294967296.0;
  auto lerp = [](double a, double b, double w) { return a + (b - a) * w; };
  const double x00 = lerp(c[0][0][0], c[1][0][0], s.x), x10 = lerp(c[0][1][0], c[1][1][0], s.x);
  const double x01 = lerp(c[0][0][1], c[1][0][1], s.x), x11 = lerp(c[0][1][1], c[1][1][1], s.x);
  return lerp(lerp(x00, x10, s.y), lerp(x01, x11, s.y), s.z);
}

double Segment2(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double t = std::clamp(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
  return std::hypot(px - ax - t * dx, py - ay - t * dy);
}

glm::dvec3 Mix(const glm::dvec3& a, const glm::dvec3& b, double t) { return a + (b - a) * t; }

struct Painter {
  const BuiltAvatar& a;
  const Identity& id;
  const SkinRig& rig;

  double BrowY(double ax) const {
    const double tb = std::clamp((ax - 0.010) / 0.045, 0.0, 1.0);
    return id.brow_y + 0.004 * std::sin(kPi * tb);
  }
  double EyeT(double ax) const {
    return (ax - rig.eye_inner_x()) / (rig.eye_outer_x() - rig.eye_inner_x());
  }
  // Seam height at texture column u, linear between grid columns.
  double SeamY(double u) const {
    const double cf = std::clamp(u, 0.0, 1.0) * (rig.columns() - 1);
    const int c = std::min(static_cast<int>(cf), rig.columns() - 2);
    return rig.seam_y(c) + (cf - c) * (rig.seam_y(c + 1) - rig.seam_y(c));
  }

  // Hair coverage at a base point (0 = skin, 1 = hair).
  double Hair(const glm::dvec3& b) const {
    const double ax = std::abs(b.x);
    double hy = id.hairline_y + 0.010 * Smoothstep(0.01, 0.045, ax) -
                0.055 * Smoothstep(0.045, 0.072, ax) * Smoothstep(0.07, 0.0, b.z);
    // Behind the ears the hair comes down to the nape.
    hy = Mix(glm::dvec3(hy), glm::dvec3(-0.065), Smoothstep(-0.005, -0.06, b.z)).x;
    const double edge = 0.002 + 0.003 * Noise(b, 0.004, 7);
    return Smoothstep(hy - edge, hy + edge, b.y);
  }

  glm::dvec3 Albedo(const glm::dvec3& b, double u) const {
    const double x = b.x, y = b.y, ax = std::abs(x);
    const bool face = b.z > 0.02;
    glm::dvec3 c = id.skin;
    // Mottling, blotches and pores.
    const double blotch = Noise(b, 0.012, 1) - 0.5, mid = Noise(b, 0.004, 2) - 0.5;
    const double pore = Noise(b, 0.0007, 3);
    c *= 1.0 + 0.10 * blotch + 0.07 * mid - 0.12 * Smoothstep(0.72, 0.9, pore);
    c = Mix(c, c * glm::dvec3(1.08, 0.93, 0.93), Smoothstep(0.1, 0.4, blotch + 0.25));
    if (face) {
      // Redder cheeks and nose tip; lighter nose bridge and cheekbones.
      const double cheeks = Gauss(ax - 0.038, 0.014) * Gauss(y + 0.032, 0.014);
      const double tip = Gauss(x, 0.010) * Gauss(y - id.subnasale_y - 0.008, 0.008);
      c = Mix(c, c * glm::dvec3(1.10, 0.88, 0.88), 0.6 * cheeks + 0.5 * tip);
      const double bridge = Gauss(x, 0.005) * Gauss(y + 0.012, 0.018);
      const double bone = Gauss(ax - 0.042, 0.013) * Gauss(y + 0.018, 0.009);
      c *= 1.0 + 0.16 * bridge + 0.10 * bone;
      // Darker eye sockets and a lid crease.
      const double socket = Gauss(ax - id.eye_x, 0.019) * Gauss(y - 0.002, 0.0135);
      c *= 1.0 - 0.36 * socket;
      const double t = EyeT(ax);
      if (t > -0.2 && t < 1.2) {
        const double crease_y = 0.0095 * std::sin(kPi * std::clamp(t, 0.0, 1.0)) + 0.004;
        c *= 1.0 - 0.35 * Gauss(y - crease_y, 0.0012) * Smoothstep(-0.2, 0.2, t) *
                       (1.0 - Smoothstep(0.8, 1.2, t));
        // Lash line (upper margin) and a lighter lower lash line.
        const double in_eye = Smoothstep(-0.05, 0.06, t) * (1.0 - Smoothstep(0.94, 1.08, t));
        const double lash_up = y >= 0.0 ? Smoothstep(0.0024, 0.0012, y) : 0.0;
        const double lash_lo = y < 0.0 ? Smoothstep(-0.0010, -0.0003, y) : 0.0;
        c = Mix(c, id.brows * 0.6, in_eye * (0.95 * lash_up + 0.45 * lash_lo));
        // Outer-corner flick of the lashes.
        c = Mix(c, id.brows * 0.6,
                0.8 * Gauss(t - 1.05, 0.06) * Gauss(y - 0.0008 - 0.004 * (t - 1.0), 0.0009));
      }
      // Brows: thick at the head, thin at the tail, with hair strands.
      {
        const double tb = std::clamp((ax - 0.012) / 0.046, 0.0, 1.0);
        const double half = 0.0038 - 0.0022 * tb;
        const double dy = y - BrowY(ax) - 0.0012 * (1.0 - tb);
        const double along = Smoothstep(0.010, 0.015, ax) * (1.0 - Smoothstep(0.054, 0.060, ax));
        const double strands = 0.65 + 0.35 * Noise(glm::dvec3(x * 0.35, y * 2.0, 0.0), 0.0006, 11);
        const double cover = along * Smoothstep(half, half * 0.55, std::abs(dy)) * strands;
        c = Mix(c, id.brows, std::min(1.0, 1.1 * cover));
      }
      // Nostrils and the alar crease.
      for (int s : {-1, 1}) {
        const double nx = x - s * 0.0062, ny = y - id.subnasale_y - 0.0010;
        const double nostril = Smoothstep(1.0, 0.6, std::hypot(nx / 0.0034, ny / 0.0019));
        c *= 1.0 - 0.8 * nostril;
        const double crease = Gauss(
            std::hypot((x - s * (id.nose_half_width - 0.004)) / 1.0, y - id.subnasale_y - 0.004) -
                0.0055,
            0.0009);
        c *= 1.0 - 0.25 * crease * Smoothstep(0.0, 0.004, s * x);
      }
      // Lips.
      const double hw = rig.mouth_half_width();
      const double v = y - SeamY(u);
      if (ax < hw + 0.004 && std::abs(v) < 0.02) {
        const double h = v >= 0.0 ? rig.UpperLipHeight(x) : rig.LowerLipHeight(x);
        const double inside = h > 0.0 ? Smoothstep(h + 0.0005, h - 0.0006, std::abs(v)) : 0.0;
        glm::dvec3 lip = id.lips * (1.0 + 0.06 * mid);
        lip *= 1.0 - 0.05 * (Noise(glm::dvec3(x * 0.5, y * 2.0, 0.0), 0.0005, 5) - 0.5);
        lip *= 1.0 - 0.45 * Gauss(v, 0.0016);  // the parting line reads dark
        c = Mix(c, lip, inside);
        // Slightly lighter vermilion border and a shadow at the corners.
        c *= 1.0 + 0.08 * Gauss(std::abs(v) - h, 0.0006) * (h > 0.0 ? 1.0 : 0.0);
        c *= 1.0 - 0.5 * Gauss(ax - hw, 0.0022) * Gauss(v, 0.0018);
      }
      // Chin and neck a little darker than the face.
      c *= 1.0 - 0.08 * Smoothstep(id.menton_y + 0.01, id.menton_y - 0.02, y);
    }
    // Hair.
    const double hair = Hair(b);
    if (hair > 0.0) {
      const double strand = Noise(glm::dvec3(b.x * 3.0, b.y * 0.6, b.z * 3.0), 0.0012, 13);
      c = Mix(c, id.hair * (0.75 + 0.5 * strand), hair);
    }
    return glm::clamp(c, 0.0, 1.0);
  }
};

}  // namespace

PaintedTextures PaintTextures(const BuiltAvatar& avatar) {
  PaintedTextures out;
  const int w = out.width, h = out.height;
  const Painter p{avatar, avatar.identity, *avatar.skin};
  const Identity& id = avatar.identity;
  const SkinRig& rig = *avatar.skin;
  out.albedo.resize(static_cast<size_t>(w) * h * 3);
  std::vector<glm::dvec3> base(static_cast<size_t>(w) * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const double u = (i + 0.5) / w, v = (j + 0.5) / h;
      const glm::dvec3 b = rig.BaseAtUv(u, v);
      base[static_cast<size_t>(j) * w + i] = b;
      const glm::dvec3 c = p.Albedo(b, u);
      float* o = &out.albedo[(static_cast<size_t>(j) * w + i) * 3];
      o[0] = static_cast<float>(c.x);
      o[1] = static_cast<float>(c.y);
      o[2] = static_cast<float>(c.z);
    }

  // Texture basis: each layer is a darkening (or, for lip pressure, a
  // blanching) pattern; `pattern(b, u)` returns the linear RGB delta.
  auto add_layer =
      [&](int coef,
          const std::function<glm::dvec3(const glm::dvec3&, double, const glm::dvec3&)>& pattern) {
        int x0 = w, y0 = h, x1 = -1, y1 = -1;
        std::vector<glm::dvec3> d(static_cast<size_t>(w) * h, glm::dvec3(0.0));
        for (int j = 0; j < h; ++j)
          for (int i = 0; i < w; ++i) {
            const size_t k = static_cast<size_t>(j) * w + i;
            if (base[k].z < 0.02) continue;
            const glm::dvec3 alb(out.albedo[3 * k], out.albedo[3 * k + 1], out.albedo[3 * k + 2]);
            const glm::dvec3 dv = pattern(base[k], (i + 0.5) / w, alb);
            if (std::abs(dv.x) + std::abs(dv.y) + std::abs(dv.z) < 2e-4) continue;
            d[k] = dv;
            x0 = std::min(x0, i);
            y0 = std::min(y0, j);
            x1 = std::max(x1, i);
            y1 = std::max(y1, j);
          }
        if (x1 < 0) return;
        ae::TextureBasisLayer l;
        l.coefficient = coef;
        l.texture = 0;
        l.x0 = x0;
        l.y0 = y0;
        l.width = x1 - x0 + 1;
        l.height = y1 - y0 + 1;
        l.delta.resize(static_cast<size_t>(l.width) * l.height * 3);
        for (int j = 0; j < l.height; ++j)
          for (int i = 0; i < l.width; ++i) {
            const glm::dvec3& dv = d[static_cast<size_t>(y0 + j) * w + x0 + i];
            float* o = &l.delta[(static_cast<size_t>(j) * l.width + i) * 3];
            o[0] = static_cast<float>(dv.x);
            o[1] = static_cast<float>(dv.y);
            o[2] = static_cast<float>(dv.z);
          }
        out.basis.push_back(std::move(l));
      };

  const double hw = rig.mouth_half_width();
  for (int side : {1, -1}) {
    const bool left = side > 0;
    // Eyelid shading when closed: the lid skin is darker and pinker.
    add_layer(left ? kEyeBlinkLeft : kEyeBlinkRight, [&](const glm::dvec3& b, double,
                                                         const glm::dvec3& c) {
      if (b.x * side <= 0.0 || b.y < 0.0) return glm::dvec3(0.0);
      const double t = p.EyeT(std::abs(b.x));
      const double m = Smoothstep(-0.1, 0.15, t) * (1.0 - Smoothstep(0.85, 1.1, t)) *
                       (1.0 - Smoothstep(0.006, 0.013, b.y)) * Smoothstep(0.0018, 0.0035, b.y);
      return -m * c * glm::dvec3(0.22, 0.30, 0.30);
    });
    // Squint: crow's feet fanning from the outer canthus.
    add_layer(left ? kEyeSquintLeft : kEyeSquintRight,
              [&](const glm::dvec3& b, double, const glm::dvec3& c) {
                const double ax = b.x * side;
                if (ax <= 0.0) return glm::dvec3(0.0);
                double m = 0.0;
                const double ox = rig.eye_outer_x() + 0.003;
                for (int k = -1; k <= 1; ++k)
                  m += Gauss(Segment2(ax, b.y, ox, 0.0005 * k, ox + 0.011, 0.0045 * k), 0.0006);
                m *= Smoothstep(ox - 0.001, ox + 0.002, ax);
                return -0.4 * std::min(m, 1.0) * c;
              });
    // Smile: the nasolabial fold.
    add_layer(left ? kMouthSmileLeft : kMouthSmileRight, [&](const glm::dvec3& b, double,
                                                             const glm::dvec3& c) {
      const double ax = b.x * side;
      if (ax <= 0.0) return glm::dvec3(0.0);
      const double ay = id.subnasale_y + 0.004, axn = id.nose_half_width + 0.0015;
      const double bx = hw + 0.009, by = id.mouth_y - 0.013;
      // Slight outward bow: offset the segment's midpoint.
      const double d1 = Segment2(ax, b.y, axn, ay, 0.5 * (axn + bx) + 0.004, 0.5 * (ay + by));
      const double d2 = Segment2(ax, b.y, 0.5 * (axn + bx) + 0.004, 0.5 * (ay + by), bx, by);
      const double m = Gauss(std::min(d1, d2), 0.0013);
      return -0.45 * m * c;
    });
    // Lip pressure: the pressed half blanches towards the skin colour.
    add_layer(left ? kMouthPressLeft : kMouthPressRight,
              [&](const glm::dvec3& b, double u, const glm::dvec3& c) {
                const double sx = Smoothstep(-0.004, 0.004, b.x * side);
                const double v = b.y - p.SeamY(u);
                const double hh = v >= 0.0 ? rig.UpperLipHeight(b.x) : rig.LowerLipHeight(b.x);
                if (hh <= 0.0 || sx <= 0.0) return glm::dvec3(0.0);
                const double inside = Smoothstep(hh + 0.0005, hh - 0.0006, std::abs(v));
                return 0.45 * sx * inside * (id.skin - c);
              });
    // Outer brow raise: lateral forehead lines.
    add_layer(left ? kBrowOuterUpLeft : kBrowOuterUpRight, [&](const glm::dvec3& b, double,
                                                               const glm::dvec3& c) {
      const double ax = b.x * side;
      if (ax <= 0.0) return glm::dvec3(0.0);
      double m = 0.0;
      for (int k = 0; k < 3; ++k)
        m += Gauss(b.y - id.brow_y - 0.017 - 0.0075 * k - 0.002 * std::sin(ax * 90.0), 0.0007);
      m *= Gauss(ax - 0.034, 0.012);
      return -0.35 * std::min(m, 1.0) * c;
    });
    // Brow down: a vertical glabellar line above the inner brow.
    add_layer(left ? kBrowDownLeft : kBrowDownRight,
              [&](const glm::dvec3& b, double, const glm::dvec3& c) {
                const double ax = b.x * side;
                if (ax <= 0.0) return glm::dvec3(0.0);
                const double m = Gauss(ax - 0.0048 - 0.05 * (b.y - id.brow_y), 0.0006) *
                                 Smoothstep(id.brow_y - 0.010, id.brow_y - 0.004, b.y) *
                                 (1.0 - Smoothstep(id.brow_y + 0.008, id.brow_y + 0.015, b.y));
                return -0.45 * m * c;
              });
    // Sneer: oblique lines on the side of the nose bridge.
    add_layer(left ? kNoseSneerLeft : kNoseSneerRight, [&](const glm::dvec3& b, double,
                                                           const glm::dvec3& c) {
      const double ax = b.x * side;
      if (ax <= 0.0) return glm::dvec3(0.0);
      double m = 0.0;
      for (int k = 0; k < 2; ++k)
        m += Gauss(Segment2(ax, b.y, 0.003, -0.016 - 0.004 * k, 0.010, -0.012 - 0.004 * k), 0.0006);
      return -0.35 * std::min(m, 1.0) * c;
    });
  }
  // Inner brow raise: central forehead lines.
  add_layer(kBrowInnerUp, [&](const glm::dvec3& b, double, const glm::dvec3& c) {
    double m = 0.0;
    for (int k = 0; k < 3; ++k)
      m += Gauss(b.y - id.brow_y - 0.016 - 0.0075 * k - 0.0015 * std::cos(b.x * 80.0), 0.0007);
    m *= Gauss(b.x, 0.022);
    return -0.35 * std::min(m, 1.0) * c;
  });
  // Order the layers by coefficient so the file does not depend on the loop above.
  std::sort(out.basis.begin(), out.basis.end(),
            [](const ae::TextureBasisLayer& l, const ae::TextureBasisLayer& r) {
              return l.coefficient < r.coefficient;
            });
  return out;
}

void WriteAlbedoPng(const std::string& path, const PaintedTextures& t) {
  std::vector<unsigned char> px(t.albedo.size());
  for (size_t i = 0; i < px.size(); ++i) {
    const double c = std::clamp(static_cast<double>(t.albedo[i]), 0.0, 1.0);
    const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    px[i] = static_cast<unsigned char>(std::lround(s * 255.0));
  }
  const std::string tmp = path + ".tmp.png";
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) throw ae::IoError(path + ": cannot create a PNG writer: " + OIIO::geterror());
  OIIO::ImageSpec spec(t.width, t.height, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()) || !out->close())
    throw ae::IoError(path + ": cannot write PNG: " + out->geterror());
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw ae::IoError(path + ": cannot rename " + tmp + " into place");
}

}  // namespace ae::assets
